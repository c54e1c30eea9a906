"""Retargeting (marionette.retarget) of a long take: 2,000 frames of a 31-bone biped onto a
target 1.3 times its size with an A-pose rest and other bone rolls, against what a user
does without an add-on: a Copy Rotation constraint (world to world) on every target bone,
Copy Location on the hips, and Blender's Bake Action (visual keying) over the same frames.
Both rows record the worst joint error against 1.3 x the source's joints (Blender's
evaluation, on every 50th frame): Copy Rotation copies world rotations, which is wrong
wherever the rests or rolls differ."""
import os
import sys
import time

import bpy
import numpy as np

import scenes

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "blender", "retarget"))
import rigs  # noqa: E402  (the retarget suite's rig builders)


def _scene(frames):
    scenes.fresh()
    rng = np.random.default_rng(13)
    bones = rigs.BIPED + rigs.FINGERS
    src = rigs.armature("bench_src", bones, rigs.random_rolls(rng, [b[0] for b in bones]))
    rigs.animate_random(src, rng, frames)
    rows = rigs.target_bones(1.3, bones=bones, rename=None)
    tgt = rigs.armature("bench_tgt", rows, rigs.random_rolls(rng, [b[0] for b in rows]))
    return src, tgt


def _error(src, tgt, frames):
    names = [b.name for b in src.data.bones]
    check = frames[::50]
    return float(np.abs(rigs.joint_positions(tgt, check, names) - 1.3 * rigs.joint_positions(src, check, names)).max())


def _constraint_bake(src, tgt, first, last):
    for pb in tgt.pose.bones:
        c = pb.constraints.new('COPY_ROTATION')
        c.target, c.subtarget = src, pb.name
        if pb.parent is None:
            c = pb.constraints.new('COPY_LOCATION')
            c.target, c.subtarget = src, pb.name
    for o in bpy.context.selected_objects:
        o.select_set(False)
    bpy.context.view_layer.objects.active = tgt
    tgt.select_set(True)
    bpy.ops.object.mode_set(mode='POSE')
    bpy.ops.pose.select_all(action='SELECT')
    bpy.ops.nla.bake(frame_start=first, frame_end=last, only_selected=True, visual_keying=True,
                     clear_constraints=True, bake_types={'POSE'})
    bpy.ops.object.mode_set(mode='OBJECT')


def _ours(n):
    from marionette.mocap import retarget
    frames = list(range(1, n + 1))
    src, tgt = _scene(frames)
    t0 = time.perf_counter()
    _, info = retarget.retarget(bpy.context, src, tgt, 1, n)
    ms = (time.perf_counter() - t0) * 1e3
    return ms, info["ms"], _error(src, tgt, frames), len(src.data.bones)


def run(ctx):
    # Bake Action keys frame by frame (keyframe_insert), which grows quadratically with the
    # take (2,000 frames: 307 s once, 21 Dec), so the side-by-side row is a shorter take;
    # the long take is ours alone, split into sampling (frame_set), solve and writing.
    n_long, n_both = (200, 100) if ctx.quick else (2000, 400)
    ms, parts, error, bones = _ours(n_long)
    ctx.record("retarget %d frames x %d bones" % (n_long, bones), n_long, ms, "none (no built-in retarget)", 0.0,
               sample_ms=round(parts["sample"], 1), solve_ms=round(parts["solve"], 1),
               write_ms=round(parts["write"], 1), ours_error_m=round(error, 7))
    ours, _, ours_error, _ = _ours(n_both)
    src, tgt = _scene(list(range(1, n_both + 1)))
    t0 = time.perf_counter()
    _constraint_bake(src, tgt, 1, n_both)
    theirs = (time.perf_counter() - t0) * 1e3
    theirs_error = _error(src, tgt, list(range(1, n_both + 1)))
    ctx.record("retarget %d frames x %d bones" % (n_both, bones), n_both, ours,
               "Copy Rotation constraints + Bake Action", theirs,
               ours_error_m=round(ours_error, 7), baseline_error_m=round(theirs_error, 4))
    _contacts(ctx, n_both)


def _contacts(ctx, n):
    """What holding the feet costs: a walk onto legs of other proportions, with contacts
    (detection and limb IK on every planted frame) against without."""
    from marionette.mocap import retarget
    scenes.fresh()
    src = rigs.armature("bench_src", rigs.BIPED)
    rigs.animate_walk(src, list(range(1, n + 1)))
    legs = {"LeftUpLeg": 1.25, "RightUpLeg": 1.25, "LeftLeg": 0.9, "RightLeg": 0.9}
    tgt = rigs.armature("bench_tgt", rigs.target_bones(1.0, a_pose=False, segment_scale=legs))
    t0 = time.perf_counter()
    retarget.retarget(bpy.context, src, tgt, 1, n)
    plain = (time.perf_counter() - t0) * 1e3
    t0 = time.perf_counter()
    _, info = retarget.retarget(bpy.context, src, tgt, 1, n, use_contacts=True)
    held = (time.perf_counter() - t0) * 1e3
    frames = sum(b - a + 1 for _, a, b in info["contacts"])
    ctx.record("retarget %d-frame walk with contacts" % n, n, held, "the same without contacts", plain,
               contacts=len(info["contacts"]), held_frames=frames)
