"""bpy.ops.marionette.blendshape_add, blendshape_bind_markers and blendshape_solve."""
from typing import NamedTuple

import bpy
import numpy as np
from bpy.props import EnumProperty, FloatProperty, IntProperty, StringProperty

from .. import native
from ..stack import handlers, stack_ops
from ..util import Progress, matrix_rows
from . import kind
from .common import (evaluated_local_positions, evaluated_world_positions, keyframe_values, reference_positions,
                     to_object_space)

MARKER_VERTICES = "marionette_vertices"  # on a marker empty: the mesh vertices it follows
MARKER_WEIGHTS = "marionette_weights"    # ... and their weights (a surface point)
MARKER_MESH = "marionette_mesh"          # ... of which object


def _mesh_with_keys(context):
    obj = context.active_object
    return obj is not None and obj.type == 'MESH' and obj.mode != 'EDIT'


def key_problem(obj):
    """Why obj's shape keys can't be fitted, or None."""
    key = obj.data.shape_keys
    if key is None or len(key.key_blocks) < 2:
        return "%s has no shape keys to solve for (it needs a basis and at least one key)" % obj.name
    if not key.use_relative:
        return "%s uses absolute shape keys; only relative keys can be solved for" % obj.name
    for b in kind.blocks_to_mix(key):
        if not b.slider_min < b.slider_max:
            return "shape key %r has no range (slider min %g = max %g)" % (b.name, b.slider_min, b.slider_max)
    return None


class MARIONETTE_OT_blendshape_add(bpy.types.Operator):
    """Mix the active mesh's shape keys natively: adds a Blendshapes deformer at the top of the
    stack and pins the shape keys so that Blender doesn't mix them too"""
    bl_idname = "marionette.blendshape_add"
    bl_label = "Add Blendshapes"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return _mesh_with_keys(context)

    def execute(self, context):
        obj = context.active_object
        key = obj.data.shape_keys
        if key is None or len(key.key_blocks) < 2:
            self.report({'ERROR'}, "%s has no shape keys to mix" % obj.name)
            return {'CANCELLED'}
        if any(d.kind == 'BLENDSHAPE' for d in obj.marionette.deformers):
            self.report({'ERROR'}, "%s already has a Blendshapes deformer" % obj.name)
            return {'CANCELLED'}
        stack_ops.add_deformer(obj, 'BLENDSHAPE', "Blendshapes")
        if kind.PIN_WAS_ON not in obj:
            obj[kind.PIN_WAS_ON] = obj.show_only_shape_key
        stack = obj.marionette
        stack.deformers.move(len(stack.deformers) - 1, 0)  # shape keys come first, as in Blender
        stack.active_index = 0
        obj.show_only_shape_key = True
        handlers.request(obj)
        self.report({'INFO'}, "Marionette mixes the %d shape keys of %s" % (len(key.key_blocks) - 1, obj.name))
        return {'FINISHED'}


class MARIONETTE_OT_blendshape_bind_markers(bpy.types.Operator):
    """Bind every empty of a collection to the active mesh's nearest basis vertex (world space)"""
    bl_idname = "marionette.blendshape_bind_markers"
    bl_label = "Bind Markers"
    bl_options = {'REGISTER', 'UNDO'}

    markers: StringProperty(name="Markers", description="Collection of marker empties")

    @classmethod
    def poll(cls, context):
        return _mesh_with_keys(context) and context.active_object.data.shape_keys is not None

    def execute(self, context):
        obj = context.active_object
        coll = bpy.data.collections.get(self.markers)
        empties = [o for o in coll.all_objects if o.type == 'EMPTY'] if coll else []
        if not empties:
            self.report({'ERROR'}, "no marker empties in collection %r" % self.markers)
            return {'CANCELLED'}
        m = matrix_rows(obj.matrix_world)
        world = reference_positions(obj) @ m[:3, :3].T + m[:3, 3]
        for e in empties:
            p = np.array(e.matrix_world.translation)
            v = int(np.argmin(np.sum((world - p) ** 2, axis=1)))
            e[MARKER_MESH], e[MARKER_VERTICES], e[MARKER_WEIGHTS] = obj.name, [v], [1.0]
        self.report({'INFO'}, "Bound %d markers to %s" % (len(empties), obj.name))
        return {'FINISHED'}


def marker_rows(obj, coll):
    """(markers, #markers by #V sparse rows as (vertices, weights) lists) bound to obj, or a message."""
    if coll is None:
        return None, "no marker collection given"
    bound = [e for e in coll.all_objects if e.get(MARKER_MESH) == obj.name and MARKER_VERTICES in e]
    if not bound:
        return None, "no marker in %s is bound to %s (run Bind Markers)" % (coll.name, obj.name)
    n = len(obj.data.vertices)
    rows = []
    for e in bound:
        verts = [int(v) for v in e[MARKER_VERTICES]]
        weights = [float(w) for w in e.get(MARKER_WEIGHTS, [1.0] * len(verts))]
        if len(verts) != len(weights) or not all(0 <= v < n for v in verts):
            return None, "marker %s has a bad binding (vertices %s, weights %s)" % (e.name, verts, weights)
        rows.append((verts, weights))
    return (bound, rows), None


def combine(rows, per_vertex):
    """Stack sum_j w_j per_vertex[v_j] over the markers' bindings (per_vertex: #V by 3 by ...)."""
    return np.stack([sum(w * per_vertex[v] for v, w in zip(verts, weights)) for verts, weights in rows])


class MARIONETTE_OT_blendshape_solve(bpy.types.Operator):
    """Find the shape-key weights whose mix best matches a target mesh (same vertices) or bound
    marker empties at every frame of a range, within the keys' slider ranges, and keyframe them"""
    bl_idname = "marionette.blendshape_solve"
    bl_label = "Solve Blendshape Weights"
    bl_options = {'REGISTER', 'UNDO'}

    target: StringProperty(name="Target", description="Mesh object with the same vertex count to fit")
    markers: StringProperty(name="Markers", description="Collection of bound marker empties to fit instead")
    space: EnumProperty(name="Space", default='OBJECT',
                        items=[('OBJECT', "Object", "Compare the target's local vertex coordinates with the mesh's "
                                                    "(a mesh animated beside this one)"),
                               ('WORLD', "World", "Compare world positions (a scan registered in world space)")])
    frame_start: IntProperty(name="Start", default=1)
    frame_end: IntProperty(name="End", default=1)
    lambda_: FloatProperty(name="Lambda", default=0.0, min=0.0, description="Weight of |w|^2")
    mu: FloatProperty(name="Mu", default=0.0, min=0.0, description="Weight of |w - w_prev|^2")
    l1: FloatProperty(name="L1", default=0.0, min=0.0, description="Weight of sum |w|")

    @classmethod
    def poll(cls, context):
        return _mesh_with_keys(context)

    def fail(self, message):
        self.report({'ERROR'}, message)
        return {'CANCELLED'}

    def execute(self, context):
        obj = context.active_object
        source, problem = self.source(obj)
        if problem:
            return self.fail(problem)
        blocks, B, base = fit_model(obj, source.rows)
        lo = np.array([b.slider_min for b in blocks], dtype=np.float64)
        hi = np.array([b.slider_max for b in blocks], dtype=np.float64)
        try:
            solver = native.BlendshapeSolver(B, lo, hi, lambda_=self.lambda_, mu=self.mu, l1=self.l1)
        except ValueError as ex:
            return self.fail(str(ex))
        frames = list(range(self.frame_start, self.frame_end + 1))
        D = self.displacements(context, obj, source, base, frames)
        start = np.clip([b.value for b in blocks], lo, hi)
        weights, residuals, _ = solver.solve_frames(D, start if self.mu > 0 else None)
        keyframe_values(obj.data.shape_keys, blocks, frames, weights)
        rms = store_residuals(obj, frames, residuals, B.shape[0] // 3)
        handlers.request(obj)
        self.report({'INFO'}, "Solved %d keys over %d frames (%s); worst rms %.3g per point" % (
            len(blocks), len(frames), "%d markers" % len(source.markers) if source.markers else source.target.name,
            rms.max()))
        return {'FINISHED'}

    def source(self, obj):
        """(what is fitted: a _Source, None) or (None, why nothing can be)."""
        problem = key_problem(obj)
        if problem:
            return None, problem
        if self.frame_end < self.frame_start:
            return None, "frame range %d..%d is empty" % (self.frame_start, self.frame_end)
        if self.markers:
            found, problem = marker_rows(obj, bpy.data.collections.get(self.markers))
            return (None, problem) if problem else (_Source(None, *found), None)
        target = bpy.data.objects.get(self.target)
        if target is None or target.type != 'MESH':
            return None, "target %r is not a mesh object" % self.target
        if target == obj:
            return None, "the target must be another object than %s" % obj.name
        if len(target.data.vertices) != len(obj.data.vertices):
            return None, "target %s has %d vertices, %s has %d: it needs the same topology" % (
                target.name, len(target.data.vertices), obj.name, len(obj.data.vertices))
        return _Source(target, None, None), None

    def displacements(self, context, obj, source, base, frames):
        """#frames by len(base) rows d_f = what the source shows at frame f, in obj's
        space, minus base; the scene's frame is restored after."""
        scene = context.scene
        original = scene.frame_current
        D = np.empty((len(frames), len(base)))
        with Progress(context, len(frames), "blendshape_solve frame") as progress:
            try:
                for f, frame in enumerate(frames):
                    scene.frame_set(frame)
                    depsgraph = context.evaluated_depsgraph_get()
                    if source.markers is not None:
                        world = np.array([m.evaluated_get(depsgraph).matrix_world.translation
                                          for m in source.markers])
                        D[f] = to_object_space(obj, world).reshape(-1) - base
                    elif self.space == 'WORLD':
                        world = evaluated_world_positions(source.target, depsgraph)
                        D[f] = to_object_space(obj, world).reshape(-1) - base
                    else:
                        D[f] = evaluated_local_positions(source.target, depsgraph).reshape(-1) - base
                    progress.update(f + 1, "read")
            finally:
                scene.frame_set(original)
        return D


class _Source(NamedTuple):
    """What blendshape_solve fits: a target mesh, or markers with their sparse rows."""
    target: object
    markers: list
    rows: list


def fit_model(obj, rows=None):
    """(the keys mixed, B: #P by #K key deltas, base: #P rest values) over obj's
    vertex coordinates, or over the markers' `rows` (marker_rows) when given."""
    blocks = kind.blocks_to_mix(obj.data.shape_keys)
    deltas = kind.key_deltas(obj, 0.0)
    ref = reference_positions(obj)
    dense = np.stack([deltas.dense(i) for i in range(deltas.count)], axis=-1).astype(np.float64)  # V, 3, K
    if rows is not None:
        return blocks, combine(rows, dense).reshape(-1, len(blocks)), combine(rows, ref).reshape(-1)
    return blocks, dense.reshape(-1, len(blocks)), ref.reshape(-1)


def store_residuals(obj, frames, residuals, points):
    """Print and keep on obj each frame's residual and its rms per point; returns the rms."""
    rms = residuals / np.sqrt(max(points, 1))
    for frame, r, e in zip(frames, residuals, rms):
        print("marionette: blendshape_solve frame %d residual %.6g (rms %.6g per point)" % (frame, r, e))
    obj["marionette_fit_frames"] = [frames[0], frames[-1]]
    obj["marionette_fit_residual"] = [float(r) for r in residuals]
    obj["marionette_fit_rms"] = [float(e) for e in rms]
    return rms


classes = (MARIONETTE_OT_blendshape_add, MARIONETTE_OT_blendshape_bind_markers, MARIONETTE_OT_blendshape_solve)
