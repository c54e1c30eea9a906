"""Stack operators: remove, move (and grab), duplicate, copy to selected, apply, bake and unbake deformers."""
import os

import bpy
import numpy as np
from bpy.props import BoolProperty, EnumProperty, IntProperty, StringProperty

from ..util import Progress
from . import copying, evaluate, handlers, kinds, output, pointcache, stack_ops
from .inputs import key_positions

CACHE_MODIFIER = "Marionette Cache"


def _active_stack_object(context):
    obj = context.active_object
    return obj if evaluate.has_stack(obj) else None


def _resolve_index(self, obj):
    """The deformer index the operator targets (-1 = the active one), or None after a report."""
    stack = obj.marionette
    index = stack.active_index if self.index < 0 else self.index
    if not 0 <= index < len(stack.deformers):
        self.report({'ERROR'}, "%s has no deformer at index %d (it has %d)" % (obj.name, index, len(stack.deformers)))
        return None
    return index


class _StackOperator:
    bl_options = {'REGISTER', 'UNDO'}
    index: IntProperty(name="Index", default=-1, description="Deformer index; -1 is the active deformer")

    @classmethod
    def poll(cls, context):
        return _active_stack_object(context) is not None


class MARIONETTE_OT_deformer_remove(_StackOperator, bpy.types.Operator):
    """Remove a deformer from the stack (the rest mesh is untouched)"""
    bl_idname = "marionette.deformer_remove"
    bl_label = "Remove Deformer"

    def execute(self, context):
        obj = context.active_object
        index = _resolve_index(self, obj)
        if index is None:
            return {'CANCELLED'}
        stack_ops.remove_deformer(obj, index)
        handlers.request(obj)
        return {'FINISHED'}


class MARIONETTE_OT_deformer_move(_StackOperator, bpy.types.Operator):
    """Move a deformer up or down the stack (Ctrl-click: to the top or bottom)"""
    bl_idname = "marionette.deformer_move"
    bl_label = "Move Deformer"
    direction: EnumProperty(items=[('UP', "Up", "One up"), ('DOWN', "Down", "One down"),
                                   ('TOP', "To Top", "First in the stack"),
                                   ('BOTTOM', "To Bottom", "Last in the stack")], name="Direction")

    def invoke(self, context, event):
        # Blender's UI lists can't drag rows in 3.4 (README, Reordering): Ctrl-click
        # on an arrow moves all the way (what the menu's Move to Top / Bottom do).
        if event.ctrl and self.direction in ('UP', 'DOWN'):
            self.direction = 'TOP' if self.direction == 'UP' else 'BOTTOM'
        return self.execute(context)

    def execute(self, context):
        obj = context.active_object
        index = _resolve_index(self, obj)
        if index is None:
            return {'CANCELLED'}
        stack = obj.marionette
        target = {'UP': index - 1, 'DOWN': index + 1, 'TOP': 0, 'BOTTOM': len(stack.deformers) - 1}[self.direction]
        if not 0 <= target < len(stack.deformers) or target == index:
            return {'CANCELLED'}  # (already there: nothing to undo)
        stack.deformers.move(index, target)
        stack.active_index = target
        handlers.request(obj)
        return {'FINISHED'}


def grab_target(index, count, dy, unit):
    """Where a grabbed deformer goes: one row down per `unit` pixels the mouse went down (dy > 0),
    kept in the stack."""
    rows = int(round(dy / unit)) if unit > 0 else 0
    return min(max(index + rows, 0), count - 1)


def row_height(context):
    """One UI list row's pitch in pixels: Blender's widget unit (round(18 x scale) + 2 x pixel
    size) and the rows' spacing (21 px apart at scale 1, measured in a screenshot)."""
    system = context.preferences.system
    scale = system.ui_scale or 1.0
    return round(18 * scale) + 2 * system.pixel_size + max(1, round(scale))


class MARIONETTE_OT_deformer_grab(_StackOperator, bpy.types.Operator):
    """Move a deformer with the mouse: click, move up or down (it follows row by row), click to
    drop; Esc or right-click puts it back"""
    bl_idname = "marionette.deformer_grab"
    bl_label = "Grab Deformer"
    # The drop, so that redo and scripts do what the mouse did (the modal sets it).
    target: IntProperty(name="Target", default=-1, description="Where the deformer goes; -1: where it is")

    def execute(self, context):
        obj = context.active_object
        index = _resolve_index(self, obj)
        if index is None:
            return {'CANCELLED'}
        stack = obj.marionette
        target = index if self.target < 0 else self.target
        if not 0 <= target < len(stack.deformers):
            self.report({'ERROR'}, "No place %d in a stack of %d" % (target, len(stack.deformers)))
            return {'CANCELLED'}
        if target != index:
            stack.deformers.move(index, target)
        stack.active_index = target
        handlers.request(obj)
        return {'FINISHED'}

    def invoke(self, context, event):
        # A Python list row can't be dragged in 3.4 (README, Reordering): a button runs its
        # operator when released, so this is a grab, as Blender's G is: click, move, click.
        obj = context.active_object
        index = _resolve_index(self, obj)
        if index is None:
            return {'CANCELLED'}
        self._from = self._at = index
        self._start, self._unit = event.mouse_y, row_height(context)
        obj.marionette.active_index = index
        context.window_manager.modal_handler_add(self)
        context.workspace.status_text_set("Move the mouse up or down; click or Enter to drop, Esc or right-click "
                                          "to put it back")
        return {'RUNNING_MODAL'}

    def _go(self, context, target):
        obj = context.active_object
        stack = obj.marionette
        if target != self._at:
            stack.deformers.move(self._at, target)
            self._at = stack.active_index = target
            handlers.request(obj)
        if context.area is not None:
            context.area.tag_redraw()

    def modal(self, context, event):
        if not evaluate.has_stack(context.active_object):
            context.workspace.status_text_set(None)
            return {'CANCELLED'}
        count = len(context.active_object.marionette.deformers)
        if event.type == 'MOUSEMOVE':
            self._go(context, grab_target(self._from, count, self._start - event.mouse_y, self._unit))
        elif event.value == 'PRESS' and event.type in {'LEFTMOUSE', 'RET', 'NUMPAD_ENTER'}:
            context.workspace.status_text_set(None)
            self.index, self.target = self._from, self._at
            return {'FINISHED'} if self._at != self._from else {'CANCELLED'}
        elif event.value == 'PRESS' and event.type in {'RIGHTMOUSE', 'ESC'}:
            self._go(context, self._from)
            context.workspace.status_text_set(None)
            return {'CANCELLED'}
        return {'RUNNING_MODAL'}


class MARIONETTE_OT_deformer_duplicate(_StackOperator, bpy.types.Operator):
    """Duplicate a deformer just below it: its settings and bind, its own identity and state
    (an FFD shares its lattice, as Blender's Duplicate does)"""
    bl_idname = "marionette.deformer_duplicate"
    bl_label = "Duplicate Deformer"

    def execute(self, context):
        obj = context.active_object
        index = _resolve_index(self, obj)
        if index is None:
            return {'CANCELLED'}
        d, problem = copying.duplicate(obj, index)
        if problem:
            self.report({'ERROR'}, "Cannot duplicate: %s" % problem)
            return {'CANCELLED'}
        handlers.request(obj)
        self.report({'INFO'}, "Duplicated %s as %s" % (obj.marionette.deformers[index].name, d.name))
        return {'FINISHED'}


class MARIONETTE_OT_deformer_copy_to_selected(_StackOperator, bpy.types.Operator):
    """Copy a deformer to the other selected objects: each gets its own deformer and bind
    (and an FFD its own lattice, fitted to it)"""
    bl_idname = "marionette.deformer_copy_to_selected"
    bl_label = "Copy to Selected"
    copy_lattice: BoolProperty(name="Copy Lattice", default=True,
                               description="FFD: give each object its own lattice, placed on it as the active "
                                           "object's is on the active object (off: all share this one)")

    @classmethod
    def poll(cls, context):
        obj = _active_stack_object(context)
        return obj is not None and any(o != obj for o in context.selected_objects)

    def execute(self, context):
        obj = context.active_object
        index = _resolve_index(self, obj)
        if index is None:
            return {'CANCELLED'}
        name = obj.marionette.deformers[index].name
        targets = [o for o in context.selected_objects if o != obj]
        if not targets:
            self.report({'ERROR'}, "Select the objects to copy %s to, then %s (active)" % (name, obj.name))
            return {'CANCELLED'}
        copied = []
        for target in targets:
            problem = copying.copy_to(obj, index, target, self.copy_lattice)
            if problem:
                self.report({'WARNING'}, "Cannot copy %s to %s: %s" % (name, target.name, problem))
            else:
                copied.append(target)
                handlers.request(target)
        if not copied:
            self.report({'ERROR'}, "%s was copied to none of the %d selected objects" % (name, len(targets)))
            return {'CANCELLED'}
        self.report({'INFO'}, "Copied %s to %s" % (name, ", ".join(o.name for o in copied)))
        return {'FINISHED'}


class MARIONETTE_OT_deformer_apply(_StackOperator, bpy.types.Operator):
    """Make this deformer's result the new rest shape and remove it, like applying a modifier"""
    bl_idname = "marionette.deformer_apply"
    bl_label = "Apply Deformer"

    def execute(self, context):
        obj = context.active_object
        if obj.mode == 'EDIT':
            self.report({'ERROR'}, "Leave Edit Mode to apply a deformer")
            return {'CANCELLED'}
        index = _resolve_index(self, obj)
        if index is None:
            return {'CANCELLED'}
        d = obj.marionette.deformers[index]
        problem = kinds.get(d.kind).apply_problem
        if problem:
            self.report({'ERROR'}, "Cannot apply %s: %s" % (d.name, problem))
            return {'CANCELLED'}
        cache = evaluate.inputs_of(obj)
        key = obj.data.shape_keys
        # Deform every shape (the rest, or each shape key's absolute positions)
        # before writing any, so a failure leaves the mesh as it was.
        shapes = ([(b, key_positions(b)) for b in key.key_blocks] if key
                  else [(None, cache.rest_of(obj))])
        results = []
        for block, positions in shapes:
            deformed, applied = evaluate.run(obj, positions, [d])
            if not applied:
                self.report({'ERROR'}, "Cannot apply %s: %s" % (d.name, d.error or "it is hidden in the viewport or at zero strength"))
                return {'CANCELLED'}
            results.append((block, deformed))
        for block, deformed in results:
            flat = np.ascontiguousarray(deformed, dtype=np.float32).reshape(-1)
            (block.data if block else obj.data.vertices).foreach_set("co", flat)
        if key:  # the basis key and the vertex positions agree, as after an edit
            obj.data.vertices.foreach_set("co", np.ascontiguousarray(results[0][1], np.float32).reshape(-1))
        obj.data.update()
        if index != 0:
            self.report({'WARNING'}, "Applied deformer was not first, result may not be as expected")
        name = d.name
        stack_ops.remove_deformer(obj, index)
        for user in [o for o in bpy.data.objects if o.data == obj.data]:  # (a mesh shared by several)
            evaluate.forget(user)
            handlers.request(user)
        self.report({'INFO'}, "Applied %s" % name)
        return {'FINISHED'}


def _default_cache_path(obj):
    if not bpy.data.filepath:
        return None
    return "//marionette_cache/%s.pc2" % bpy.path.clean_name(obj.name)


def bake(obj, scene, frame_start, frame_end, filepath, progress=None):
    """Write obj's evaluated positions for frames [start, end] to a PC2 file and
    make Blender's Mesh Cache modifier play it. Returns the absolute path."""
    path = bpy.path.abspath(filepath)
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    old = obj.modifiers.get(CACHE_MODIFIER)
    if old is not None:
        obj.modifiers.remove(old)
    obj.marionette.baked = False
    frame = scene.frame_current
    count = frame_end - frame_start + 1
    try:
        with pointcache.PC2Writer(path, len(obj.data.vertices), float(frame_start)) as writer:
            for i, f in enumerate(range(frame_start, frame_end + 1)):
                scene.frame_set(f)
                writer.write(evaluate.result(obj))
                print("marionette: bake %s frame %d (%d/%d)" % (obj.name, f, i + 1, count), flush=True)
                if progress:
                    progress(i + 1)
    finally:
        scene.frame_set(frame)
    mod = obj.modifiers.new(CACHE_MODIFIER, 'MESH_CACHE')
    mod.cache_format = 'PC2'
    mod.filepath = filepath
    mod.deform_mode = 'OVERWRITE'
    mod.time_mode = 'FRAME'
    mod.play_mode = 'SCENE'
    mod.frame_start = frame_start
    # Sit where the live output sat, ahead of the user's own modifiers.
    live = output.modifier(obj, create=False)
    slot = obj.modifiers.find(live.name) if live else 0
    while obj.modifiers.find(mod.name) > slot:
        with bpy.context.temp_override(object=obj):
            bpy.ops.object.modifier_move_up(modifier=mod.name)
    obj.marionette.baked = True
    evaluate.evaluate(obj, force=True)
    return path


class MARIONETTE_OT_deformer_bake(bpy.types.Operator):
    """Bake the deformed mesh over a frame range to a PC2 point cache played by Blender's Mesh Cache modifier"""
    bl_idname = "marionette.deformer_bake"
    bl_label = "Bake to Mesh Cache"
    bl_options = {'REGISTER', 'UNDO'}

    frame_start: IntProperty(name="Start", default=-1, description="First frame (-1: the scene's)")
    frame_end: IntProperty(name="End", default=-1, description="Last frame (-1: the scene's)")
    filepath: StringProperty(name="File", subtype='FILE_PATH', default="",
                             description="PC2 file to write (empty: //marionette_cache/OBJECT.pc2)")

    @classmethod
    def poll(cls, context):
        return _active_stack_object(context) is not None

    def execute(self, context):
        obj, scene = context.active_object, context.scene
        start = scene.frame_start if self.frame_start < 0 else self.frame_start
        end = scene.frame_end if self.frame_end < 0 else self.frame_end
        if end < start:
            self.report({'ERROR'}, "Frame range %d-%d is empty" % (start, end))
            return {'CANCELLED'}
        filepath = self.filepath or _default_cache_path(obj)
        if not filepath:
            self.report({'ERROR'}, "Save the .blend file first, or give a filepath for the cache")
            return {'CANCELLED'}
        with Progress(context, end - start + 1, "bake", lines=0) as progress:  # bake() prints each frame
            try:
                path = bake(obj, scene, start, end, filepath, progress=progress.update)
            except OSError as ex:
                self.report({'ERROR'}, "Cannot write the cache: %s" % ex)
                return {'CANCELLED'}
        self.report({'INFO'}, "Baked %s frames %d-%d to %s" % (obj.name, start, end, path))
        return {'FINISHED'}


class MARIONETTE_OT_deformer_unbake(bpy.types.Operator):
    """Remove the baked Mesh Cache and resume the live deformer stack"""
    bl_idname = "marionette.deformer_unbake"
    bl_label = "Free Bake"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        obj = _active_stack_object(context)
        return obj is not None and obj.marionette.baked

    def execute(self, context):
        obj = context.active_object
        mod = obj.modifiers.get(CACHE_MODIFIER)
        if mod is not None:
            obj.modifiers.remove(mod)
        obj.marionette.baked = False
        evaluate.evaluate(obj, force=True)
        return {'FINISHED'}


classes = (MARIONETTE_OT_deformer_remove, MARIONETTE_OT_deformer_move, MARIONETTE_OT_deformer_grab,
           MARIONETTE_OT_deformer_duplicate,
           MARIONETTE_OT_deformer_copy_to_selected, MARIONETTE_OT_deformer_apply,
           MARIONETTE_OT_deformer_bake, MARIONETTE_OT_deformer_unbake)

register, unregister = bpy.utils.register_classes_factory(classes)
