"""The IK sidebar panel: the active armature's chains with solver, error and iterations."""
import bpy

from ..ui import SubPanel


class MARIONETTE_UL_ik_chains(bpy.types.UIList):
    def draw_item(self, context, layout, data, item, icon, active_data, active_propname, index):
        row = layout.row(align=True)
        row.prop(item, "name", text="", emboss=False, icon='ERROR' if item.problem else 'CON_KINEMATIC')
        sub = row.row()
        sub.alignment = 'RIGHT'
        sub.label(text="%s  %.2g  %d it" % (item.solver, item.error, item.iterations_used))
        row.prop(item, "enabled", text="", emboss=False,
                 icon='RESTRICT_VIEW_OFF' if item.enabled else 'RESTRICT_VIEW_ON')


class MARIONETTE_PT_ik(SubPanel, bpy.types.Panel):
    bl_label = "IK Chains"
    bl_idname = "MARIONETTE_PT_ik"
    object_type = 'ARMATURE'

    def draw(self, context):
        layout = self.layout
        obj = context.active_object
        settings = obj.marionette_ik
        row = layout.row()
        row.template_list("MARIONETTE_UL_ik_chains", "", settings, "chains", settings, "active_index", rows=3)
        col = row.column(align=True)
        col.operator("marionette.ik_add", icon='ADD', text="")
        col.operator("marionette.ik_remove", icon='REMOVE', text="")
        if 0 <= settings.active_index < len(settings.chains):
            chain = settings.chains[settings.active_index]
            box = layout.box()
            if chain.problem:
                box.label(text=chain.problem, icon='ERROR')
            box.prop_search(chain, "tip", obj.pose, "bones")
            box.prop(chain, "chain_length")
            box.prop(chain, "target")
            if chain.target is not None and chain.target.type == 'ARMATURE':
                box.prop_search(chain, "target_bone", chain.target.pose, "bones")
            box.prop(chain, "solver")
            if chain.solver == 'LIMB':
                box.prop(chain, "pole")
                if chain.pole is not None and chain.pole.type == 'ARMATURE':
                    box.prop_search(chain, "pole_bone", chain.pole.pose, "bones")
                row = box.row(align=True)
                row.prop(chain, "pole_angle")
                row.prop(chain, "bend_axis", text="")
            else:
                row = box.row(align=True)
                row.prop(chain, "iterations")
                row.prop(chain, "tolerance")
                if chain.solver != 'CCD':
                    box.prop(chain, "rest_pull", slider=True)
            box.label(text="Error %.3g after %d iterations" % (chain.error, chain.iterations_used))
        row = layout.row(align=True)
        row.operator("marionette.ik_bake", icon='KEYTYPE_KEYFRAME_VEC').method = 'LIVE'
        row.operator("marionette.ik_bake", text="Bake Trajectory", icon='IPO_EASE_IN_OUT').method = 'TRAJECTORY'


classes = (MARIONETTE_UL_ik_chains, MARIONETTE_PT_ik)

register, unregister = bpy.utils.register_classes_factory(classes)
