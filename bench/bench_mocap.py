"""Motion capture: the native BVH reader, and (added by their helpers) the import,
retargeting and reduction rows.

bvh_read: mn.bvh_read of a generated ~100 MB BVH (31 joints, every rotation order,
repr-precision numbers; ~10 MB with --quick) against what a numpy user would write
for the MOTION section alone: np.loadtxt(skiprows=...) of the frame lines; the row
also carries np.fromstring(text, sep=' ') of the same section (read from the file
and split off the hierarchy inside the timing). Both baselines are checked against
our motion before timing. The files are generated once into build/bench/ by
scripts/mocap_generate.py and reused.

take_world_positions: FK of a 20,000-frame x 31-joint take against the generator's
numpy FK. bvh_write (to ZXY): that take written with every joint re-expressed in ZXY,
against the generator's Python writer (which writes it as it is).
"""
import os
import sys

import numpy as np

from timing import median_ms

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.abspath(os.path.join(HERE, ".."))
BENCH_DIR = os.path.join(os.environ.get("MARIONETTE_BUILD", os.path.join(SOURCE, "build")), "bench")
sys.path.insert(0, os.path.join(SOURCE, "scripts"))
import mocap_generate  # noqa: E402


def generated_bvh(name, joints, frames, seed=13):
    """build/bench/NAME.bvh, a generated take, written once and reused (the file name
    holds the parameters, so another size is another file)."""
    os.makedirs(BENCH_DIR, exist_ok=True)
    path = os.path.join(BENCH_DIR, "%s_%dj_%df_s%d.bvh" % (name, joints, frames, seed))
    if not os.path.exists(path):
        take = mocap_generate.random_take(np.random.default_rng(seed), joints=joints, frames=frames)
        tmp = path + ".part"
        mocap_generate.write_bvh(tmp, take)
        os.replace(tmp, path)
    return path


def _motion_start_line(path):
    """The number of lines before the first frame (HIERARCHY ... Frame Time:)."""
    with open(path) as f:
        for n, line in enumerate(f, 1):
            if line.startswith("Frame Time:"):
                return n
    raise ValueError("no Frame Time: in " + path)


def loadtxt_motion(path, skip):
    return np.loadtxt(path, skiprows=skip, dtype=np.float64)


def fromstring_motion(path, columns):
    with open(path) as f:
        text = f.read()
    body = text[text.index("\n", text.index("Frame Time:")) + 1:]
    return np.fromstring(body, sep=" ").reshape(-1, columns)


def bvh_read_row(ctx, native):
    frames = 5500 if ctx.quick else 55000  # 31 joints: ~10 MB / ~100 MB
    path = generated_bvh("bvh_read", 31, frames)
    size_mb = os.path.getsize(path) / 1e6
    take = native.bvh_read(path)
    skip = _motion_start_line(path)
    columns = take["motion"].shape[1]
    for motion in (loadtxt_motion(path, skip), fromstring_motion(path, columns)):
        assert np.array_equal(motion, take["motion"]), "a baseline disagrees with bvh_read"
    del take
    repeat = 3 if ctx.quick else 5
    ours = median_ms(lambda: native.bvh_read(path), repeat=repeat)
    loadtxt = median_ms(lambda: loadtxt_motion(path, skip), repeat=1 if not ctx.quick else 3, warmup=0)
    fromstring = median_ms(lambda: fromstring_motion(path, columns), repeat=3, warmup=0)
    ctx.record("bvh_read", frames, ours, "numpy.loadtxt (MOTION only)", loadtxt,
               size_mb=round(size_mb, 2), ours_mb_per_s=round(size_mb / (ours / 1e3), 1),
               loadtxt_mb_per_s=round(size_mb / (loadtxt / 1e3), 1),
               fromstring_ms=round(fromstring, 3), fromstring_mb_per_s=round(size_mb / (fromstring / 1e3), 1),
               joints=31, channels=columns)


def bvh_import_row(ctx):
    """BVH import of a generated 20,000-frame x 31-joint take: bpy.ops.marionette.bvh_import
    against Blender's bundled importer (its 'rU' open patched), one run each, ours first, each
    in a fresh scene. Both key every file frame with Euler curves in each joint's channel order
    (ours: use_fps='FILE', rotation_mode='NATIVE'; theirs: its defaults), the same key count.
    default_ms: ours with its defaults (quaternions, resampled at the scene's 24 fps)."""
    import builtins
    import time

    import addon_utils
    import bpy

    import scenes
    frames = 2000 if ctx.quick else 20000
    path = generated_bvh("bvh_import", 31, frames)

    def timed(call):
        scenes.fresh()
        t0 = time.perf_counter()
        assert call() == {'FINISHED'}
        ms = (time.perf_counter() - t0) * 1e3
        action = bpy.context.active_object.animation_data.action
        return ms, sum(len(c.keyframe_points) for c in action.fcurves)

    ours, keys = timed(lambda: bpy.ops.marionette.bvh_import(filepath=path, use_fps='FILE', rotation_mode='NATIVE'))
    floor = keying_floor_ms(bpy.context.active_object)
    # and with the defaults: quaternions, resampled at the 24 fps scene's frames (the file is 120 fps)
    default, default_keys = timed(lambda: bpy.ops.marionette.bvh_import(filepath=path))
    addon_utils.enable("io_anim_bvh", default_set=True)
    from io_anim_bvh import import_bvh
    import_bvh.open = lambda f, mode="r", *a, **k: builtins.open(f, mode.replace("U", ""), *a, **k)
    theirs, their_keys = timed(lambda: bpy.ops.import_anim.bvh(filepath=path))
    scenes.fresh()
    assert keys == their_keys, "the two imports keyed differently (%d, %d keys)" % (keys, their_keys)
    ctx.record("bvh_import (31 joints)", frames, ours, "import_anim.bvh (patched 'rU')", theirs,
               keys=keys, speedup=round(theirs / ours, 2), default_ms=round(default, 1), default_keys=default_keys,
               floor_ms=round(floor, 1), max_speedup=round(theirs / floor, 2))


def keying_floor_ms(arm):
    """What Blender itself costs for the keys any importer keying every frame must make: a new
    action with arm's F-curves (same paths, same key counts) filled in bulk with zeros, updated,
    assigned and evaluated once. No importer through bpy can be faster than this, so the
    importer's time over it bounds the speed-up that is reachable here (issue 13 asked 20x)."""
    import time

    import bpy
    import numpy as np
    curves = [(c.data_path, c.array_index, len(c.keyframe_points)) for c in arm.animation_data.action.fcurves]
    t0 = time.perf_counter()
    action = bpy.data.actions.new("floor")
    for path, index, n in curves:
        c = action.fcurves.new(path, index=index)
        c.keyframe_points.add(n)
        co = np.zeros(2 * n, dtype=np.float32)
        co[0::2] = np.arange(1, n + 1, dtype=np.float32)
        c.keyframe_points.foreach_set("co", co)
        c.update()
    arm.animation_data.action = action
    bpy.context.view_layer.update()
    ms = (time.perf_counter() - t0) * 1e3
    bpy.data.actions.remove(action)
    return ms


def _decimate(action, arm, mode, **settings):
    """Blender's Graph Editor Decimate on every key of a copy of `action`, assigned to arm
    (a Graph Editor area in the startup screen, as a context override; runs in -b).
    Returns (the copy, ms)."""
    import time

    import bpy
    copy = action.copy()
    arm.animation_data.action = copy
    window = bpy.context.window_manager.windows[0]
    area = window.screen.areas[0]
    old_type, area.type = area.type, 'GRAPH_EDITOR'
    area.spaces.active.dopesheet.show_only_selected = False
    region = next(r for r in area.regions if r.type == 'WINDOW')
    try:
        with bpy.context.temp_override(window=window, area=area, region=region):
            t0 = time.perf_counter()
            assert bpy.ops.graph.decimate(mode=mode, **settings) == {'FINISHED'}
            ms = (time.perf_counter() - t0) * 1e3
    finally:
        area.type = old_type
    return copy, ms


def keyframe_reduce_rows(ctx):
    """keyframe_reduce: bpy.ops.marionette.keyframe_reduce(tolerance=0.01) of a smooth random
    take (31 bones in every rotation mode, root motion, one scaled bone, a key on every frame of
    112 channels; tests/blender/keyframe_reduce's builder). At 1,000 frames against Blender's
    Graph Editor Decimate on the same action: mode 'ERROR' with the same 0.01 as its per-curve
    margin, and mode 'RATIO' at our key count (extra fields); every joint error there is Blender's
    (frame_set, world heads and tails, against the dense action). At 20,000 frames x 31 joints
    ours alone, its error the one it reports (its FK is checked against Blender's in the tests):
    Decimate runs at ~16 ms a frame here (16 s for 1,000 frames), ~5 minutes for that take."""
    import time

    import bpy
    import scenes
    sys.path.insert(0, os.path.join(SOURCE, "tests", "blender", "keyframe_reduce"))
    import reduce_testing as rt

    tol = 0.01

    def take(n):
        scenes.fresh()
        arm = rt.armature(chains=5, chain_length=6)
        return arm, rt.dense_action(arm, np.arange(1, n + 1), np.random.default_rng(17))

    def keys(action):
        return sum(len(fc.keyframe_points) for fc in action.fcurves)

    def reduce(arm):
        t0 = time.perf_counter()
        assert bpy.ops.marionette.keyframe_reduce(tolerance=tol) == {'FINISHED'}
        return arm.animation_data.action, (time.perf_counter() - t0) * 1e3

    n = 300 if ctx.quick else 1000
    arm, dense = take(n)
    frames = np.arange(1, n + 1)
    truth = rt.blender_joints(arm, dense, frames)

    def error(action):
        return float(np.linalg.norm(rt.blender_joints(arm, action, frames) - truth, axis=2).max())

    ours, ours_ms = reduce(arm)
    decimated, dec_ms = _decimate(dense, arm, 'ERROR', remove_error_margin=tol)
    matched, _ = _decimate(dense, arm, 'RATIO', factor=1 - keys(ours) / keys(dense))
    ctx.record("keyframe_reduce", n, ours_ms, "graph.decimate ERROR (same 0.01)", dec_ms,
               joints=31, channels=len(dense.fcurves), tolerance=tol, keys=keys(dense), ours_keys=keys(ours),
               ours_ratio=round(keys(dense) / keys(ours), 2), ours_error=round(error(ours), 5),
               decimate_keys=keys(decimated), decimate_error=round(error(decimated), 5),
               decimate_ratio_mode_keys=keys(matched), decimate_ratio_mode_error=round(error(matched), 5))
    if ctx.quick:
        return
    n = 20000
    arm, dense = take(n)
    ours, ours_ms = reduce(arm)
    ctx.record("keyframe_reduce (long take)", n, ours_ms, "none (Decimate not run)", 0,
               joints=31, channels=len(dense.fcurves), tolerance=tol, keys=keys(dense), ours_keys=keys(ours),
               ours_ratio=round(keys(dense) / keys(ours), 2),
               ours_error=round(float(ours["marionette_worst_error"]), 5))


def take_world_positions_row(ctx, native):
    """FK of a 20,000-frame x 31-joint take against the generator's vectorised numpy FK
    (checked equal first)."""
    frames = 2000 if ctx.quick else 20000
    take = native.bvh_read(generated_bvh("take", 31, frames))
    assert np.abs(native.take_world_positions(take) - mocap_generate.world_positions(take)).max() < 1e-9
    ours = median_ms(lambda: native.take_world_positions(take), repeat=5)
    numpy_ms = median_ms(lambda: mocap_generate.world_positions(take), repeat=3)
    ctx.record("take_world_positions", frames, ours, "numpy FK (scripts/mocap_generate.py)", numpy_ms, joints=31)


def bvh_write_row(ctx, native, tmp_dir):
    """Writing the same take with every joint converted to ZXY, against the generator's
    Python writer of the take as it is (repr floats, no conversion)."""
    frames = 2000 if ctx.quick else 20000
    take = native.bvh_read(generated_bvh("take", 31, frames))
    path = os.path.join(tmp_dir, "bench_write.bvh")
    ours = median_ms(lambda: native.bvh_write(path, take, rotation_order="ZXY"), repeat=3)
    python_ms = median_ms(lambda: mocap_generate.write_bvh(path, take), repeat=1, warmup=0)
    os.remove(path)
    ctx.record("bvh_write (to ZXY)", frames, ours, "Python writer, no conversion", python_ms, joints=31)


def run(ctx):
    import marionette.native as native
    bvh_read_row(ctx, native)
    take_world_positions_row(ctx, native)
    bvh_write_row(ctx, native, BENCH_DIR)
    bvh_import_row(ctx)
    keyframe_reduce_rows(ctx)
