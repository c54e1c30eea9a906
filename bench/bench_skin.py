"""Skinning: Marionette LBS and DQS against Blender's Armature modifier (Preserve
Volume off / on), end to end from a pose change to the evaluated mesh (side by
side in one scene, timed in turn), and the
native kernels alone (vertex-influences per second)."""
import time

import bpy
import numpy as np

import scenes
from timing import alternating_ms, median_ms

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


def scene(n, bones, name="grid"):
    obj = scenes.grid(n, name)
    arm, xs = rig(bones)
    arm.name = "rig " + name
    weight(obj, xs)
    return obj, arm


def side_by_side(n, bones, method, preserve_volume):
    """(ours, Blender's, bind) ms: two copies of the mesh and rig in one scene, one
    skinned by Marionette, one by Blender's Armature modifier, timed in turn
    from a pose change to the evaluated mesh."""
    scenes.fresh()
    ours, ours_rig = scene(n, bones, "ours")
    theirs, theirs_rig = scene(n, bones, "theirs")
    mod = theirs.modifiers.new("Armature", 'ARMATURE')
    mod.object, mod.use_deform_preserve_volume = theirs_rig, preserve_volume
    bpy.context.view_layer.objects.active = ours
    t0 = time.perf_counter()
    assert bpy.ops.marionette.skin_add(armature=ours_rig.name, method=method) == {'FINISHED'}
    scenes.evaluated_count(ours)
    bind_ms = (time.perf_counter() - t0) * 1e3
    steps = ([0], [0])
    return (*alternating_ms(lambda: (_poke(ours_rig, steps[0]), scenes.evaluated_count(ours)),
                            lambda: (_poke(theirs_rig, steps[1]), scenes.evaluated_count(theirs)),
                            repeat=9 if n >= 1_000_000 else 15), bind_ms)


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
                ours, theirs, bind_ms = side_by_side(n, bones, method, preserve)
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
