"""The deformer stack panel, laid out like Blender's modifier stack."""
import bpy

from . import kinds
from ..ui import SubPanel


class MARIONETTE_MT_deformer_add(bpy.types.Menu):
    bl_label = "Add Deformer"
    bl_idname = "MARIONETTE_MT_deformer_add"

    def draw(self, context):
        for kind in kinds.load().values():
            if kind.add_operator:
                self.layout.operator(kind.add_operator, text=kind.label, icon=kind.icon)


class MARIONETTE_UL_deformers(bpy.types.UIList):
    def draw_item(self, context, layout, data, item, icon, active_data, active_propname, index):
        kind = kinds.get(item.kind)
        row = layout.row(align=True)
        row.prop(item, "name", text="", emboss=False, icon='ERROR' if item.error else kind.icon)
        row.prop(item, "enabled", text="", emboss=False,
                 icon='RESTRICT_VIEW_OFF' if item.enabled else 'RESTRICT_VIEW_ON')


class MARIONETTE_PT_stack(SubPanel, bpy.types.Panel):
    bl_label = "Deformers"
    bl_idname = "MARIONETTE_PT_stack"

    def draw(self, context):
        layout = self.layout
        obj = context.active_object
        stack = obj.marionette
        layout.menu(MARIONETTE_MT_deformer_add.bl_idname, icon='ADD')
        row = layout.row()
        row.template_list("MARIONETTE_UL_deformers", "", stack, "deformers", stack, "active_index", rows=3)
        col = row.column(align=True)
        col.operator("marionette.deformer_remove", icon='REMOVE', text="")
        col.separator()
        col.operator("marionette.deformer_move", icon='TRIA_UP', text="").direction = 'UP'
        col.operator("marionette.deformer_move", icon='TRIA_DOWN', text="").direction = 'DOWN'
        if not 0 <= stack.active_index < len(stack.deformers):
            return
        d = stack.deformers[stack.active_index]
        kind = kinds.get(d.kind)
        box = layout.box()
        if d.error:
            box.label(text=d.error, icon='ERROR')
        box.prop(d, "control")
        box.prop(d, "strength", slider=True)
        row = box.row(align=True)
        row.prop_search(d, "vertex_group", obj, "vertex_groups", text="")
        row.prop(d, "invert_vertex_group", text="", icon='ARROW_LEFTRIGHT')
        kind.draw(box, d)
        row = layout.row(align=True)
        row.operator("marionette.deformer_apply", icon='CHECKMARK')
        if stack.baked:
            row.operator("marionette.deformer_unbake", icon='TRASH')
        else:
            row.operator("marionette.deformer_bake", icon='FILE_CACHE')


classes = (MARIONETTE_MT_deformer_add, MARIONETTE_UL_deformers, MARIONETTE_PT_stack)

register, unregister = bpy.utils.register_classes_factory(classes)
