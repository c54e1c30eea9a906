"""Sidebar sub-panel: bind the active mesh to a selected cage, polygonise a cage."""
import bpy

from ..stack import stack_ops
from ..ui import SubPanel


class MARIONETTE_PT_cage(SubPanel, bpy.types.Panel):
    bl_label = "Spline Cage"
    bl_idname = "MARIONETTE_PT_cage"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        layout = self.layout
        obj = context.active_object
        others = [o for o in context.selected_objects if o != obj and o.type == 'MESH']
        col = layout.column(align=True)
        if len(others) == 1:
            col.label(text="Cage: %s" % others[0].name, icon='MOD_MESHDEFORM')
            col.operator("marionette.cage_add", text="Bind %s to Cage" % obj.name)
        else:
            col.label(text="Select the cage, then the mesh (active)", icon='INFO')
        col.separator()
        col.operator("marionette.cage_to_mesh", icon='MESH_GRID').level = 8
        if stack_ops.active_deformer(obj, 'CAGE') is not None:
            col.operator("marionette.cage_rebind", icon='FILE_REFRESH')


classes = (MARIONETTE_PT_cage,)

register, unregister = bpy.utils.register_classes_factory(classes)
