"""The Marionette tab in the 3D Viewport's sidebar."""
import bpy


class SidebarPanel:
    """Mixin for a panel of the Marionette tab in the 3D Viewport's sidebar."""
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Marionette"


class MARIONETTE_PT_main(SidebarPanel, bpy.types.Panel):
    bl_label = "Marionette"
    bl_idname = "MARIONETTE_PT_main"

    def draw(self, context):
        from . import native
        layout = self.layout
        layout.label(text="Native core %s" % native.__version__, icon='CHECKMARK')


class SubPanel(SidebarPanel):
    """Mixin for a sub-panel of the Marionette tab, shown when the active
    object is an `object_type`."""
    bl_parent_id = "MARIONETTE_PT_main"
    object_type = 'MESH'

    @classmethod
    def poll(cls, context):
        return context.active_object is not None and context.active_object.type == cls.object_type


classes = (MARIONETTE_PT_main,)

register, unregister = bpy.utils.register_classes_factory(classes)
