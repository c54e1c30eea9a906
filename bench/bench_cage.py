"""Spline cage: binding and per-frame deformation, end to end, against
Blender's Surface Deform (bound to the same cage's polygons) and Mesh Deform
(binding only, where practical), on a relief grid inside a ~1k-face box cage.

Per frame = move one cage vertex, then the deformed mesh is evaluated and ready.
"""
import time

import bmesh
import bpy
import numpy as np

import scenes
from timing import median_ms


def box_cage(cuts=12, half=(1.15, 1.15, 0.4)):
    """A closed box of 6 (cuts + 1)^2 quads (1014 for 12 cuts) around the grid."""
    bm = bmesh.new()
    bmesh.ops.create_cube(bm, size=2.0)
    bmesh.ops.subdivide_edges(bm, edges=bm.edges[:], cuts=cuts, use_grid_fill=True)
    for v in bm.verts:
        v.co = (v.co.x * half[0], v.co.y * half[1], v.co.z * half[2])
    mesh = bpy.data.meshes.new("bench_cage")
    bm.to_mesh(mesh)
    bm.free()
    obj = bpy.data.objects.new("bench_cage", mesh)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def _poke(cage, step):
    """Move one top cage vertex (a new position every call) and tag the cage."""
    v = cage.data.vertices[step[1]]
    v.co.z = step[2] + 0.02 * (step[0] % 7 + 1)
    step[0] += 1
    cage.data.update_tag()


def _stepper(cage):
    top = max(range(len(cage.data.vertices)), key=lambda i: cage.data.vertices[i].co.z - 0.01 * abs(
        cage.data.vertices[i].co.x) - 0.01 * abs(cage.data.vertices[i].co.y))
    return [0, top, cage.data.vertices[top].co.z]


def _scene(n):
    scenes.fresh()
    obj = scenes.grid(n)
    cage = box_cage()
    scenes.evaluated_count(obj)  # the new mesh's first evaluation is not part of any bind
    return obj, cage


def _select(obj):
    for o in bpy.context.selected_objects:
        o.select_set(False)
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)


def marionette_cage(n):
    obj, cage = _scene(n)
    _select(obj)
    t0 = time.perf_counter()
    assert bpy.ops.marionette.cage_add(cage=cage.name) == {'FINISHED'}
    scenes.evaluated_count(obj)
    bind_ms = (time.perf_counter() - t0) * 1e3
    step = _stepper(cage)
    frame_ms = median_ms(lambda: (_poke(cage, step), scenes.evaluated_count(obj)), repeat=7, warmup=2)
    return bind_ms, frame_ms


def blender_modifier(n, kind, frames=True):
    obj, cage = _scene(n)
    _select(obj)
    mod = obj.modifiers.new(kind, kind)
    with bpy.context.temp_override(object=obj, active_object=obj):
        if kind == 'SURFACE_DEFORM':
            mod.target = cage
            t0 = time.perf_counter()
            bpy.ops.object.surfacedeform_bind(modifier=mod.name)
        else:
            mod.object = cage
            t0 = time.perf_counter()
            bpy.ops.object.meshdeform_bind(modifier=mod.name)
    scenes.evaluated_count(obj)  # the bind happens in this evaluation
    bind_ms = (time.perf_counter() - t0) * 1e3
    assert mod.is_bound, "%s did not bind" % kind
    if not frames:
        return bind_ms, None
    step = _stepper(cage)
    frame_ms = median_ms(lambda: (_poke(cage, step), scenes.evaluated_count(obj)), repeat=7, warmup=2)
    return bind_ms, frame_ms


def kernel(n):
    """The native kernels alone: bind and deform (no Blender in the loop)."""
    import marionette.native as native
    obj, cage = _scene(n)
    from marionette.cage import topology
    net = topology.Net(cage.data)
    fam, _ = topology.family(net, 'CATMULL_CLARK', 'ALL')
    co = topology.positions(cage.data)
    mesh = topology.positions(obj.data)
    t0 = time.perf_counter()
    b = fam.bind(co, mesh)
    bind_ms = (time.perf_counter() - t0) * 1e3
    moved = co.copy()
    moved[0] += 0.05
    return bind_ms, median_ms(lambda: b.deform(moved), repeat=7), fam.num_faces


def run(ctx):
    sizes = (10_000, 100_000) if ctx.quick else (10_000, 100_000, 1_000_000)
    for n in sizes:
        ours_bind, ours_frame = marionette_cage(n)
        sd_bind, sd_frame = blender_modifier(n, 'SURFACE_DEFORM')
        ctx.record("cage bind (1014-face cage)", n, ours_bind, "blender surface deform bind", sd_bind)
        ctx.record("cage deform end to end (1014-face cage)", n, ours_frame, "blender surface deform", sd_frame)
        if n <= 100_000:
            md_bind, _ = blender_modifier(n, 'MESH_DEFORM', frames=False)
            ctx.record("cage bind (1014-face cage)", n, ours_bind, "blender mesh deform bind (precision 5)", md_bind)
        k_bind, k_deform, faces = kernel(n)
        ctx.record("cage kernel bind (native, %d ptex faces)" % faces, n, k_bind, "blender surface deform bind", sd_bind)
        ctx.record("cage kernel deform (native)", n, k_deform, "blender surface deform", sd_frame,
                   mverts_per_s=round(n / k_deform / 1e3, 1))
