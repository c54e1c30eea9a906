"""Keeping deformed meshes live: depsgraph, frame, load and undo handlers.

Every handler is @persistent (it survives file loads) and shares one
re-entrancy guard: our own writes tag the offsets holder (output.py), which
triggers another depsgraph update; the guard and the per-object signature
stop that loop, so nothing evaluates when nothing changed. Our writes never
touch the deformed object's own mesh, so any update of that mesh is the
user's: its rest positions or weights may have changed.
"""
import bpy
from bpy.app.handlers import persistent

from .. import app_handlers
from . import evaluate, evaluation_context

_busy = False
_modes = {}  # object name -> mode at the last update, to see Edit Mode exits


def _stack_objects(scene):
    return [o for o in scene.objects if evaluate.has_stack(o)]


def updated_meshes_of(depsgraph):
    return {u.id.original.name for u in depsgraph.updates
            if isinstance(u.id, bpy.types.Mesh) and u.is_updated_geometry}


def _update(scene, depsgraph, force=False, frame_change=False):
    global _busy
    if _busy:
        return
    _busy = True
    try:
        # A frame change animates; it never edits a mesh's own data.
        updated_meshes = updated_meshes_of(depsgraph) if depsgraph is not None and not frame_change else set()
        with evaluation_context.using(depsgraph):
            _evaluate_scene(scene, updated_meshes, force)
    finally:
        _busy = False


def _evaluate_scene(scene, updated_meshes, force):
    for obj in _stack_objects(scene):
        mode, last = obj.mode, _modes.get(obj.name)
        _modes[obj.name] = mode
        if mode == 'EDIT':
            continue
        if last == 'EDIT':
            evaluate.forget(obj)  # the rest, shape keys or topology may all have changed
        elif obj.data.name in updated_meshes:
            evaluate.mesh_changed(obj)
        evaluate.evaluate(obj, force=force)


def request(obj):
    """Re-evaluate obj now (a setting changed); safe from property callbacks."""
    if obj is None or _busy or not evaluate.has_stack(obj):
        return
    scene = bpy.context.scene
    if scene is not None and obj.name in scene.objects:
        _update(scene, None)


@persistent
def on_depsgraph_update(scene, depsgraph):
    _update(scene, depsgraph)


@persistent
def on_frame_change(scene, depsgraph=None):
    _update(scene, depsgraph, frame_change=True)


@persistent
def on_load(*_args):
    evaluate.forget()
    _modes.clear()
    for scene in bpy.data.scenes:
        _update(scene, None, force=True)


_handlers = app_handlers.live(on_depsgraph_update, on_frame_change, on_load)


def register():
    app_handlers.add(_handlers)


def unregister():
    app_handlers.remove(_handlers)
