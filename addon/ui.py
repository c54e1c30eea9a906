"""The Marionette tab in the 3D Viewport's sidebar."""
import bpy


class MARIONETTE_PT_main(bpy.types.Panel):
    bl_label = "Marionette"
    bl_idname = "MARIONETTE_PT_main"
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Marionette"

    def draw(self, context):
        from . import native
        layout = self.layout
        layout.label(text="Native core %s" % native.__version__, icon='CHECKMARK')


classes = (MARIONETTE_PT_main,)

register, unregister = bpy.utils.register_classes_factory(classes)
