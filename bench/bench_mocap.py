"""Motion capture: the native BVH reader, and (added by their helpers) the import,
retargeting and reduction rows.

bvh_read: mn.bvh_read of a generated ~100 MB BVH (31 joints, every rotation order,
repr-precision numbers; ~10 MB with --quick) against what a numpy user would write
for the MOTION section alone: np.loadtxt(skiprows=...) of the frame lines; the row
also carries np.fromstring(text, sep=' ') of the same section (read from the file
and split off the hierarchy inside the timing). Both baselines are checked against
our motion before timing. The files are generated once into build/bench/ by
scripts/mocap_generate.py and reused.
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
    (ours: use_fps='FILE', rotation_mode='NATIVE'; theirs: its defaults), the same key count."""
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
    addon_utils.enable("io_anim_bvh", default_set=True)
    from io_anim_bvh import import_bvh
    import_bvh.open = lambda f, mode="r", *a, **k: builtins.open(f, mode.replace("U", ""), *a, **k)
    theirs, their_keys = timed(lambda: bpy.ops.import_anim.bvh(filepath=path))
    scenes.fresh()
    assert keys == their_keys, "the two imports keyed differently (%d, %d keys)" % (keys, their_keys)
    ctx.record("bvh_import (31 joints)", frames, ours, "import_anim.bvh (patched 'rU')", theirs,
               keys=keys, speedup=round(theirs / ours, 2))


def run(ctx):
    import marionette.native as native
    bvh_read_row(ctx, native)
    bvh_import_row(ctx)
