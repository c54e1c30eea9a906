"""What a mesh carries: obj.marionette.deformers, an ordered deformer stack."""
import bpy
from bpy.props import (BoolProperty, CollectionProperty, EnumProperty, FloatProperty,
                       IntProperty, PointerProperty, StringProperty)

from ..util import tag
from . import kinds


def _renamed(self, context):
    # Names stay unique in a stack, as Blender keeps modifier names (a taken
    # name gets .001); the stack's caches go by uid, so a name is only a name.
    from .stack_ops import unique_name
    obj = self.id_data
    if obj is not None and hasattr(obj, "marionette"):
        name = unique_name(obj, self.name, exclude=self)
        if name != self.name:
            self.name = name  # (runs this again, then finds it unique)
            return
    tag(self, context)


def _control_poll(self, obj):
    kind = kinds.get(self.kind)
    return not kind.control_types or obj.type in kind.control_types


class MarionetteDeformer(bpy.types.PropertyGroup):
    # Settings of every kind are added in register() as PointerProperties.
    __annotations__ = {
        "name": StringProperty(name="Name", default="Deformer", update=_renamed),
        # The deformer's identity for the stack's caches (stack/cache.py): set when it is added,
        # kept by undo, save, append and object duplicates (told apart by the object), and
        # renewed when it is missing or taken in its stack (evaluate.signature).
        "uid": IntProperty(name="Identity", default=0, options={'HIDDEN'},
                           description="This deformer's identity in the stack's caches"),
        "kind": EnumProperty(name="Kind", items=kinds.enum_items(), update=tag),
        "enabled": BoolProperty(name="Enabled", default=True, update=tag,
                                description="Evaluate this deformer (viewport and render)"),
        "strength": FloatProperty(name="Strength", default=1.0, min=0.0, max=1.0, subtype='FACTOR',
                                  update=tag, description="Blend between input (0) and deformed (1)"),
        "vertex_group": StringProperty(name="Vertex Group", update=tag,
                                       description="Only vertices in this group are deformed, by their weight"),
        "invert_vertex_group": BoolProperty(name="Invert", update=tag,
                                            description="Use one minus the vertex group weight"),
        "control": PointerProperty(name="Control", type=bpy.types.Object, poll=_control_poll,
                                   update=tag, description="Object that drives this deformer"),
        "show_expanded": BoolProperty(name="Expanded", default=True),
        "error": StringProperty(name="Error", description="Why the last evaluation skipped this deformer"),
    }


class MarionetteObject(bpy.types.PropertyGroup):
    deformers: CollectionProperty(type=MarionetteDeformer)
    active_index: IntProperty(name="Active Deformer", default=0)
    baked: BoolProperty(name="Baked", default=False, update=tag,
                        description="Playing a baked point cache: the live stack is paused")


classes = (MarionetteDeformer, MarionetteObject)


def register():
    for kind in kinds.load().values():
        for cls in kind.nested_settings:
            bpy.utils.register_class(cls)
        bpy.utils.register_class(kind.Settings)
        MarionetteDeformer.__annotations__[kind.settings_attr] = PointerProperty(type=kind.Settings)
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.Object.marionette = PointerProperty(type=MarionetteObject)


def unregister():
    del bpy.types.Object.marionette
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
    for kind in kinds.load().values():
        bpy.utils.unregister_class(kind.Settings)
        for cls in reversed(kind.nested_settings):
            bpy.utils.unregister_class(cls)
