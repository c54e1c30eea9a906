"""The Motion panel of the Marionette tab: the motion-editing operators on named actions."""
import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, PointerProperty, StringProperty

from ..ui import SidebarPanel


class MotionSettings(bpy.types.PropertyGroup):
    """The panel's fields (scene-wide): which actions the buttons edit."""
    action_a: StringProperty(name="Action", description="Action to warp, or the first of a blend")
    action_b: StringProperty(name="Second", description="Second action of a blend")
    factor: FloatProperty(name="Factor", default=1.0, min=0.0, soft_min=0.05, soft_max=20.0,
                          description="Time-warp speed factor")
    alpha: FloatProperty(name="Alpha", default=0.5, min=0.0, max=1.0, description="Blend weight of the second")
    level: EnumProperty(name="Level", items=(('FRAME', "Frames", "Slerp/lerp every frame"),
                                             ('CONTROL_POINTS', "Control Points", "Lerp keys and handles"),
                                             ('KNOTS', "Knots", "Lerp keys paired in order, times too")))
    additive: BoolProperty(name="Additive", default=False, description="Layer: add the second's change")
    align: BoolProperty(name="Align", default=False, description="Frame blend: time-align the second first")
    frames: IntProperty(name="Frames", default=10, min=1, description="Transition length")


class MARIONETTE_PT_motion(SidebarPanel, bpy.types.Panel):
    bl_label = "Motion"
    bl_idname = "MARIONETTE_PT_motion"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        layout = self.layout
        s = context.scene.marionette_motion
        layout.prop_search(s, "action_a", bpy.data, "actions")
        row = layout.row(align=True)
        row.prop(s, "factor")
        op = row.operator("marionette.action_time_warp", text="Warp")
        op.action, op.factor = s.action_a, s.factor
        layout.prop_search(s, "action_b", bpy.data, "actions")
        layout.prop(s, "level", text="")
        row = layout.row(align=True)
        row.prop(s, "alpha")
        if s.level == 'FRAME':
            row.prop(s, "align", text="", icon='TIME')
        op = row.operator("marionette.action_blend", text="Blend")
        op.action_a, op.action_b, op.alpha, op.level = s.action_a, s.action_b, s.alpha, s.level
        op.align = s.align and s.level == 'FRAME'
        row = layout.row(align=True)
        row.prop(s, "additive")
        op = row.operator("marionette.action_layer", text="Layer")
        op.base, op.layer, op.alpha, op.additive = s.action_a, s.action_b, s.alpha, s.additive
        row = layout.row(align=True)
        row.prop(s, "frames")
        op = row.operator("marionette.action_transition", text="Transition")
        op.action_a, op.action_b, op.frames = s.action_a, s.action_b, s.frames


classes = (MotionSettings, MARIONETTE_PT_motion)
_register, _unregister = bpy.utils.register_classes_factory(classes)


def register():
    _register()
    bpy.types.Scene.marionette_motion = PointerProperty(type=MotionSettings)


def unregister():
    del bpy.types.Scene.marionette_motion
    _unregister()
