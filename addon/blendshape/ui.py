"""The Blendshapes sub-panel of the Marionette sidebar tab."""
import bpy

from ..ui import SubPanel


class MARIONETTE_UL_visemes(bpy.types.UIList):
    def draw_item(self, context, layout, data, item, icon, active_data, active_propname, index):
        row = layout.row(align=True)
        row.prop(item, "phoneme", text="", emboss=False)
        row.prop_search(item, "shape_key", context.active_object.data.shape_keys, "key_blocks", text="")


class MARIONETTE_PT_blendshapes(SubPanel, bpy.types.Panel):
    bl_label = "Blendshapes"
    bl_idname = "MARIONETTE_PT_blendshapes"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        layout = self.layout
        obj, s = context.active_object, context.scene.marionette_blendshape
        if not any(d.kind == 'BLENDSHAPE' for d in obj.marionette.deformers):
            layout.operator("marionette.blendshape_add", icon='SHAPEKEY_DATA', text="Mix Shape Keys Natively")

        box = layout.box()
        box.label(text="Solve Weights", icon='DRIVER_DISTANCE')
        box.row().prop(s, "source", expand=True)
        if s.source == 'TARGET':
            box.prop(s, "target")
        else:
            row = box.row(align=True)
            row.prop(s, "markers", text="")
            row.operator("marionette.blendshape_bind_markers", text="Bind").markers = s.markers.name if s.markers else ""
        row = box.row(align=True)
        row.prop(s, "frame_start")
        row.prop(s, "frame_end")
        row = box.row(align=True)
        row.prop(s, "lambda_")
        row.prop(s, "mu")
        row.prop(s, "l1")
        op = box.operator("marionette.blendshape_solve", icon='KEYINGSET')
        op.frame_start, op.frame_end, op.lambda_, op.mu, op.l1 = s.frame_start, s.frame_end, s.lambda_, s.mu, s.l1
        if s.source == 'TARGET':
            op.target = s.target.name if s.target else ""
        else:
            op.markers = s.markers.name if s.markers else ""
        if "marionette_fit_rms" in obj:
            box.label(text="Last fit: worst rms %.4g per point" % max(obj["marionette_fit_rms"]))

        box = layout.box()
        box.label(text="Principal Shape Keys", icon='MOD_DATA_TRANSFER')
        row = box.row(align=True)
        row.prop(s, "pca_source", text="")
        row.prop(s, "pca_k")
        op = box.operator("marionette.blendshape_pca")
        op.k, op.source, op.frame_start, op.frame_end = s.pca_k, s.pca_source, s.frame_start, s.frame_end
        if "marionette_pca_variance_explained" in obj:
            box.label(text="Variance explained %.2f%%" % (100 * obj["marionette_pca_variance_explained"]))

        box = layout.box()
        box.label(text="Lip Sync", icon='SPEAKER')
        box.prop(s, "lipsync_file", text="")
        if obj.data.shape_keys is not None:
            row = box.row()
            row.template_list("MARIONETTE_UL_visemes", "", context.scene, "marionette_lipsync_mapping",
                              context.scene, "marionette_lipsync_index", rows=3)
        box.operator("marionette.lipsync_mapping_reset", icon='LOOP_BACK')
        op = box.operator("marionette.lipsync", icon='PLAY_SOUND')
        op.filepath, op.start_frame = s.lipsync_file, context.scene.frame_start


classes = (MARIONETTE_UL_visemes, MARIONETTE_PT_blendshapes)
