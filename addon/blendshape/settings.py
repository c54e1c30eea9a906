"""Blendshape settings: per deformer (deformer.blendshape), the sidebar's solve /
PCA / lip-sync inputs (scene.marionette_blendshape) and the editable
phoneme -> shape key mapping (scene.marionette_lipsync_mapping)."""
import bpy
from bpy.props import (CollectionProperty, EnumProperty, FloatProperty, IntProperty,
                       PointerProperty, StringProperty)

from ..util import tag


class MarionetteBlendshapeSettings(bpy.types.PropertyGroup):
    threshold: FloatProperty(
        name="Sparsity Threshold", default=0.0, min=0.0, soft_max=0.01, precision=5, update=tag,
        description="Vertex offsets of a shape key at or below this size (largest component) are dropped; "
                    "0 keeps every vertex that moves, so the mix is exact")


def _mesh_poll(self, obj):
    return obj.type == 'MESH'


class MarionetteBlendshapeScene(bpy.types.PropertyGroup):
    """What the sidebar passes to the operators (operators can't hold object pointers)."""
    target: PointerProperty(name="Target", type=bpy.types.Object, poll=_mesh_poll,
                            description="Mesh with the same vertices to fit the shape keys to")
    markers: PointerProperty(name="Markers", type=bpy.types.Collection,
                             description="Collection of marker empties bound to vertices (see Bind Markers)")
    source: EnumProperty(name="Fit To", default='TARGET',
                         items=[('TARGET', "Target Mesh", "Fit to a mesh with the same topology"),
                                ('MARKERS', "Markers", "Fit to marker empties bound to vertices")])
    frame_start: IntProperty(name="Start", default=1)
    frame_end: IntProperty(name="End", default=1)
    lambda_: FloatProperty(name="Lambda", default=0.0, min=0.0, precision=4,
                           description="Weight of |w|^2 (pulls weights towards zero)")
    mu: FloatProperty(name="Mu", default=0.0, min=0.0, precision=4,
                      description="Weight of |w - w_prev|^2 (temporal smoothness)")
    l1: FloatProperty(name="L1", default=0.0, min=0.0, precision=4,
                      description="Weight of sum |w| (sparse weights)")
    pca_k: IntProperty(name="Components", default=4, min=1)
    pca_source: EnumProperty(name="From", default='KEYS',
                             items=[('KEYS', "Shape Keys", "The object's shape keys are the samples"),
                                    ('ANIMATION', "Animation", "The evaluated mesh at each frame is a sample")])
    lipsync_file: StringProperty(name="Timing File", subtype='FILE_PATH',
                                 description="Phoneme timing: simple TSV (phoneme, start, end) or "
                                             "Rhubarb Lip Sync TSV / JSON")


class MarionetteVisemeMapping(bpy.types.PropertyGroup):
    phoneme: StringProperty(name="Phoneme", description="Phoneme or Rhubarb mouth shape (A-H, X)")
    shape_key: StringProperty(name="Shape Key", description="Shape key that shows it (empty: none)")


classes = (MarionetteBlendshapeScene, MarionetteVisemeMapping)


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.Scene.marionette_blendshape = PointerProperty(type=MarionetteBlendshapeScene)
    bpy.types.Scene.marionette_lipsync_mapping = CollectionProperty(type=MarionetteVisemeMapping)


def unregister():
    del bpy.types.Scene.marionette_lipsync_mapping
    del bpy.types.Scene.marionette_blendshape
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
