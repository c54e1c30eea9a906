"""The Mocap panel of the Marionette tab. Import and export live in File > Import / Export;
retargeting and reduction add their sub-panels under this one (bl_parent_id)."""
import bpy


class MocapSubPanel:
    """Mixin for a sub-panel of the Mocap panel."""
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Marionette"
    bl_parent_id = "MARIONETTE_PT_mocap"


class MARIONETTE_PT_mocap(bpy.types.Panel):
    bl_label = "Mocap"
    bl_idname = "MARIONETTE_PT_mocap"
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Marionette"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        layout = self.layout
        obj = context.active_object
        if obj is None or obj.type != 'ARMATURE':
            layout.label(text="Select an armature to retarget or reduce", icon='INFO')


classes = (MARIONETTE_PT_mocap,)
register, unregister = bpy.utils.register_classes_factory(classes)
