"""Keeping IK chains live: depsgraph, frame change, load and undo handlers.

@persistent, so they survive file loads. One re-entrancy guard covers them all,
and solve.py's signatures make an update that changed nothing cost no solve and
no write: our own pose writes tag the armature and come back here once, as a
no-op. On a frame change Blender evaluates again after frame_change_post when a
handler tagged anything, so the written pose is what that frame (and a render,
whose own depsgraph the handler receives) shows.
"""
import bpy
from bpy.app.handlers import persistent

from .. import app_handlers, registry
from ..stack import evaluation_context
from . import solve

_busy = False


rigs = registry.Registry(lambda o: o.type == 'ARMATURE' and len(o.marionette_ik.chains) > 0)  # armatures with chains


def update(scene, depsgraph=None, force=False, known_updates=False):
    """Solve the scene's chains that changed (all of them with force).
    known_updates: depsgraph's updates say what changed (then armatures not in
    them skip re-reading bones)."""
    global _busy
    if _busy or scene is None:
        return
    _busy = True
    try:
        objects = None
        if depsgraph is not None and known_updates:  # what was updated is known
            updated = registry.updated(depsgraph)[0]
            rigs.learn(updated)
            objects = {o.name for o in updated}
        with evaluation_context.using(depsgraph):
            for obj in rigs.members(scene):
                solve.update(obj, force, pose_unchanged=objects is not None and obj.name not in objects)
    finally:
        _busy = False


def request(obj, force=False):
    """Solve obj's chains now (an operator changed them)."""
    if _busy:
        return
    rigs.note(obj)
    bpy.context.view_layer.update()  # targets and parents as they are now
    update(bpy.context.scene, None, force)


@persistent
def on_depsgraph_update(scene, depsgraph):
    update(scene, depsgraph, known_updates=True)


@persistent
def on_frame_change(scene, depsgraph=None):
    # The frame's evaluation is done: its updates say which armatures are animated.
    update(scene, depsgraph, known_updates=depsgraph is not None)


@persistent
def on_load(*_args):
    rigs.forget()
    solve.forget()
    update(bpy.context.scene, None)  # None: the context's depsgraph, which is this scene's


_handlers = app_handlers.live(on_depsgraph_update, on_frame_change, on_load)


def register():
    rigs.forget()
    app_handlers.add(_handlers)


def unregister():
    app_handlers.remove(_handlers)
    solve.forget()
