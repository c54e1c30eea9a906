"""Skinning: Marionette LBS and DQS against Blender's Armature modifier (Preserve
Volume off / on), end to end from a pose change to the evaluated mesh, and the
native kernels alone (vertex-influences per second)."""
import time

import bpy
import numpy as np

import scenes
from timing import median_ms

RANK_WEIGHTS = (0.4, 0.3, 0.2, 0.1)


def rig(bones):
    """`bones` bones side by side along X across the grid, each 0.2 tall."""
    arm = bpy.data.objects.new("bench_rig", bpy.data.armatures.new("bench_rig"))
    bpy.context.scene.collection.objects.link(arm)
    bpy.context.view_layer.objects.active = arm
    bpy.ops.object.mode_set(mode='EDIT')
    xs = np.linspace(-1, 1, bones)
    for i, x in enumerate(xs):
        b = arm.data.edit_bones.new("b%02d" % i)
        b.head, b.tail = (x, 0, 0), (x, 0, 0.2)
    bpy.ops.object.mode_set(mode='OBJECT')
    for pb in arm.pose.bones:
        pb.rotation_mode = 'XYZ'
    return arm, xs


def weight(obj, xs):
    """4 influences per vertex: the 4 nearest bones along X, weights 0.4..0.1."""
    co = np.empty(len(obj.data.vertices) * 3, np.float32)
    obj.data.vertices.foreach_get("co", co)
    x = co.reshape(-1, 3)[:, 0]
    nearest = np.argsort(np.abs(x[:, None] - xs[None, :]), axis=1)[:, :4]
    groups = [obj.vertex_groups.new(name="b%02d" % i) for i in range(len(xs))]
    for rank, w in enumerate(RANK_WEIGHTS):
        for b in range(len(xs)):
            idx = np.nonzero(nearest[:, rank] == b)[0]
            if len(idx):
                groups[b].add(idx.tolist(), w, 'REPLACE')


def _poke(arm, step):
    pb = arm.pose.bones[step[0] % len(arm.pose.bones)]
    pb.rotation_euler.x = 0.05 * (step[0] % 7 + 1)
    step[0] += 1


def scene(n, bones):
    scenes.fresh()
    obj = scenes.grid(n)
    arm, xs = rig(bones)
    weight(obj, xs)
    return obj, arm


def blender_armature(n, bones, preserve_volume):
    obj, arm = scene(n, bones)
    mod = obj.modifiers.new("Armature", 'ARMATURE')
    mod.object = arm
    mod.use_deform_preserve_volume = preserve_volume
    step = [0]
    return median_ms(lambda: (_poke(arm, step), scenes.evaluated_count(obj)), repeat=7, warmup=2)


def marionette_skin(n, bones, method):
    obj, arm = scene(n, bones)
    bpy.context.view_layer.objects.active = obj
    t0 = time.perf_counter()
    bpy.ops.marionette.skin_add(armature=arm.name, method=method)
    scenes.evaluated_count(obj)
    bind_ms = (time.perf_counter() - t0) * 1e3
    step = [0]
    return median_ms(lambda: (_poke(arm, step), scenes.evaluated_count(obj)), repeat=7, warmup=2), bind_ms


def kernel(native, n, bones, method):
    rng = np.random.default_rng(3)
    rest = rng.uniform(-1, 1, size=(n, 3)).astype(np.float32)
    idx = rng.integers(0, bones, size=(n, 4))
    w = rng.uniform(0.1, 1.0, size=(n, 4)).astype(np.float32)
    table = native.skin_influences(None, idx, w, bones)
    angles = rng.normal(scale=0.3, size=(bones, 3))
    pose = native.euler_to_matrix(angles, "XYZ")
    mats = np.repeat(np.eye(4)[None], bones, axis=0)
    mats[:, :3, :3] = pose
    mats[:, :3, 3] = rng.normal(scale=0.1, size=(bones, 3))
    out = np.empty_like(rest)
    fn = native.lbs if method == 'LBS' else native.dqs
    return median_ms(lambda: fn(rest, mats, table, out=out), repeat=9)


def run(ctx):
    import marionette.native as native
    sizes = (10_000, 100_000) if ctx.quick else (10_000, 100_000, 1_000_000)
    for bones in (4, 64):
        for n in sizes:
            for method, preserve in (('LBS', False), ('DQS', True)):
                ours, bind_ms = marionette_skin(n, bones, method)
                theirs = blender_armature(n, bones, preserve)
                ctx.record("skin %s %d bones end to end" % (method, bones), n, ours,
                           "blender armature modifier%s" % (" preserve volume" if preserve else ""), theirs,
                           bind_ms=round(bind_ms, 1))
                k = kernel(native, n, bones, method)
                ctx.record("skin %s %d bones kernel" % (method, bones), n, k,
                           # An Armature modifier whose groups name no bone is not re-evaluated at
                           # all on a pose change, so Blender's own skinning share can't be isolated
                           # as for the lattice: the baseline is its whole evaluation.
                           "blender armature modifier, whole evaluation", theirs,
                           m_influences_per_s=round(4 * n / k / 1e3, 1))
