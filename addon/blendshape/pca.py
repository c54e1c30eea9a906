"""bpy.ops.marionette.blendshape_pca: k principal shape keys from the object's
shape keys or from its animated mesh over a frame range."""
import bpy
import numpy as np
from bpy.props import EnumProperty, IntProperty, StringProperty

from .. import native
from ..stack.inputs import key_positions
from ..util import Progress
from . import kind
from .common import evaluated_world_positions, keyframe_values, to_object_space

SLIDER_LIMIT = 10.0  # Blender's own bound on slider_min / slider_max


def samples_from_keys(obj):
    key = obj.data.shape_keys
    if key is None or len(key.key_blocks) < 3:
        return None, "%s needs a basis and at least two shape keys to analyse" % obj.name
    return np.stack([key_positions(b).reshape(-1) for b in kind.blocks_to_mix(key)]).astype(np.float64), None


def samples_from_animation(context, obj, frames):
    scene, original = context.scene, context.scene.frame_current
    progress = Progress(context, len(frames), "blendshape_pca frame")
    X = []
    try:
        for f, frame in enumerate(frames):
            scene.frame_set(frame)
            world = evaluated_world_positions(obj, context.evaluated_depsgraph_get())
            if len(world) != len(obj.data.vertices):
                return None, "the evaluated mesh changes vertex count at frame %d" % frame
            X.append(to_object_space(obj, world).reshape(-1))
            progress.update(f + 1)
    finally:
        scene.frame_set(original)
        progress.end()
    return np.array(X), None


def reconstruction_errors(basis, X):
    """(largest per-vertex distance, rms per vertex) of rebuilding X from the basis."""
    err = (basis.reconstruct(basis.project(X)) - X).reshape(len(X), -1, 3)
    dist = np.linalg.norm(err, axis=2)
    return float(dist.max()), float(np.sqrt(np.mean(dist ** 2)))


class MARIONETTE_OT_blendshape_pca(bpy.types.Operator):
    """Build k principal shape keys (a mean key and components, one standard deviation each)
    from the active mesh's shape keys, or from its animated mesh over a frame range into a new object"""
    bl_idname = "marionette.blendshape_pca"
    bl_label = "Principal Shape Keys"
    bl_options = {'REGISTER', 'UNDO'}

    k: IntProperty(name="Components", default=4, min=1)
    source: EnumProperty(name="From", default='KEYS',
                         items=[('KEYS', "Shape Keys", "The shape keys (but the basis) are the samples"),
                                ('ANIMATION', "Animation", "The evaluated mesh at each frame is a sample")])
    frame_start: IntProperty(name="Start", default=1)
    frame_end: IntProperty(name="End", default=1)
    prefix: StringProperty(name="Prefix", default="PCA")

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == 'MESH' and obj.mode != 'EDIT'

    def execute(self, context):
        obj = context.active_object
        if self.source == 'KEYS':
            X, problem = samples_from_keys(obj)
        elif self.frame_end <= self.frame_start:
            X, problem = None, "frame range %d..%d has fewer than 2 frames" % (self.frame_start, self.frame_end)
        else:
            X, problem = samples_from_animation(context, obj, range(self.frame_start, self.frame_end + 1))
        if problem is None and not 1 <= self.k <= min(X.shape):
            problem = "k = %d is out of range: %d samples allow 1..%d components" % (self.k, len(X), min(X.shape))
        if problem:
            self.report({'ERROR'}, problem)
            return {'CANCELLED'}
        basis = native.pca(X, self.k)
        max_err, rms = reconstruction_errors(basis, X)
        coeffs = basis.project(X) / np.sqrt(np.maximum(basis.eigenvalues[:self.k], 1e-300))  # in SDs
        holder = obj if self.source == 'KEYS' else self.new_object(context, obj)
        blocks = self.write_keys(holder, basis, coeffs)
        if self.source == 'ANIMATION':
            frames = list(range(self.frame_start, self.frame_end + 1))
            keyframe_values(holder.data.shape_keys, blocks, frames, coeffs)
        holder["marionette_pca_variance_explained"] = basis.variance_explained
        holder["marionette_pca_max_error"] = max_err
        holder["marionette_pca_rms_error"] = rms
        message = ("%d components explain %.2f%% of the variance of %d samples; rebuilding them errs by at most %.3g "
                   "(rms %.3g)" % (self.k, 100 * basis.variance_explained, len(X), max_err, rms))
        print("marionette: blendshape_pca:", message)
        self.report({'INFO'}, message)
        return {'FINISHED'}

    def new_object(self, context, obj):
        mesh = obj.data.copy()
        holder = bpy.data.objects.new(obj.name + " " + self.prefix, mesh)
        holder.matrix_world = obj.matrix_world
        for c in obj.users_collection:
            c.objects.link(holder)
        if mesh.shape_keys is not None:
            holder.shape_key_clear()
        return holder

    def write_keys(self, holder, basis, coeffs):
        """A mean key (value 1) and one key per component, scaled to one standard deviation."""
        if holder.data.shape_keys is None:
            holder.shape_key_add(name="Basis", from_mix=False)
        ref = key_positions(holder.data.shape_keys.reference_key).reshape(-1).astype(np.float64)
        mean = holder.shape_key_add(name=self.prefix + " Mean", from_mix=False)
        mean.data.foreach_set("co", basis.mean.astype(np.float32))
        mean.value = 1.0
        blocks = []
        sd = np.sqrt(np.maximum(basis.eigenvalues[:self.k], 0.0))
        for j in range(self.k):
            b = holder.shape_key_add(name="%s %d" % (self.prefix, j + 1), from_mix=False)
            b.data.foreach_set("co", (ref + sd[j] * basis.components[j]).astype(np.float32))
            lo, hi = float(coeffs[:, j].min()), float(coeffs[:, j].max())
            b.slider_min = max(-SLIDER_LIMIT, min(-3.0, np.floor(lo)))
            b.slider_max = min(SLIDER_LIMIT, max(3.0, np.ceil(hi)))
            b.value = 0.0
            blocks.append(b)
        holder.data.update()
        return blocks


classes = (MARIONETTE_OT_blendshape_pca,)
