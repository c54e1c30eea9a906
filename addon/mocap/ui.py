"""The Mocap panel of the Marionette tab: import and export (also in File > Import / Export);
retargeting and reduction add their sub-panels under this one (bl_parent_id)."""
import bpy

from ..ui import SidebarPanel


class MocapSubPanel(SidebarPanel):
    """Mixin for a sub-panel of the Mocap panel."""
    bl_parent_id = "MARIONETTE_PT_mocap"


class MARIONETTE_PT_mocap(SidebarPanel, bpy.types.Panel):
    bl_label = "Mocap"
    bl_idname = "MARIONETTE_PT_mocap"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        layout = self.layout
        # The File menu's entries, here too: mocap work starts and ends with a file.
        row = layout.row(align=True)
        row.operator("marionette.bvh_import", text="Import BVH", icon='IMPORT')
        row.operator("marionette.asf_import", text="ASF/AMC", icon='IMPORT')
        obj = context.active_object
        if obj is None or obj.type != 'ARMATURE':
            layout.label(text="Select an armature to export, retarget or reduce", icon='INFO')
        else:
            layout.operator("marionette.bvh_export", text="Export BVH", icon='EXPORT')


classes = (MARIONETTE_PT_mocap,)
register, unregister = bpy.utils.register_classes_factory(classes)
