"""bpy.ops.marionette.keyframe_reduce on armatures and dense actions made here. Every error is
measured by Blender itself (frame_set, then the pose bones' world heads and tails with the new
action against the original), never by the add-on's forward kinematics."""
import math
import os
import sys

import bpy
import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import reduce_testing as rt  # noqa: E402

TOL = 0.01


def fresh():
    bpy.ops.wm.read_homefile(use_empty=True)  # factory settings would disable the add-on


def blender_error(arm, old, new, frames):
    """Worst and per-frame distance of any head or tail between the two actions (Blender's pose)."""
    d = np.linalg.norm(rt.blender_joints(arm, old, frames) - rt.blender_joints(arm, new, frames), axis=2).max(axis=1)
    return float(d.max()), d


def key_frames(fc):
    co = np.empty(2 * len(fc.keyframe_points), dtype=np.float32)
    fc.keyframe_points.foreach_get("co", co)
    return co[0::2]


@pytest.fixture(scope="module")
def smooth_take():
    """A 21-bone armature (every rotation mode, scale on one bone, root motion), 600 frames of
    smooth random motion, reduced once at TOL."""
    fresh()
    rng = np.random.default_rng(7)
    arm = rt.armature()
    frames = np.arange(1, 601)
    old = rt.dense_action(arm, frames, rng)
    before = rt.key_snapshot(old)
    assert bpy.ops.marionette.keyframe_reduce(tolerance=TOL) == {'FINISHED'}
    new = arm.animation_data.action
    worst, per_frame = blender_error(arm, old, new, frames)
    return dict(arm=arm, old=old, new=new, frames=frames, before=before, worst=worst, per_frame=per_frame)


def test_error_bound_holds_on_every_original_frame(smooth_take):
    t = smooth_take
    assert len(t["arm"].pose.bones) >= 20 and len(t["frames"]) >= 500
    assert t["worst"] <= TOL, "Blender measures %g > tolerance %g" % (t["worst"], TOL)
    # and the error the operator reports is the one Blender measures (float32 keys aside)
    assert abs(t["new"]["marionette_worst_error"] - t["worst"]) < 1e-5


def test_a_smooth_take_reduces_at_least_10x(smooth_take):
    old, new = smooth_take["old"], smooth_take["new"]
    old_keys = sum(len(fc.keyframe_points) for fc in old.fcurves)
    new_keys = sum(len(fc.keyframe_points) for fc in new.fcurves)
    assert old_keys / new_keys >= 10, "%d -> %d keys" % (old_keys, new_keys)
    assert abs(new["marionette_ratio"] - old_keys / new_keys) < 1e-9


def test_keys_sit_on_frames_shared_by_every_channel(smooth_take):
    new = smooth_take["new"]
    frames = [key_frames(fc) for fc in new.fcurves]
    assert len(frames[0]) >= 2 and frames[0][0] == 1 and frames[0][-1] == 600
    for fc, f in zip(new.fcurves, frames):
        assert np.array_equal(f, frames[0]), fc.data_path
        assert set(f) <= set(range(1, 601))


def test_the_original_action_is_untouched_and_kept(smooth_take):
    t = smooth_take
    after = rt.key_snapshot(t["old"])
    assert after.keys() == t["before"].keys()
    for k in after:
        assert np.array_equal(after[k], t["before"][k]), k
    assert t["old"].use_fake_user and t["old"].name == "take"
    assert t["arm"].animation_data.action == t["new"] and t["new"].name == "take_reduced"
    assert {(fc.data_path, fc.array_index) for fc in t["new"].fcurves} == \
        {(fc.data_path, fc.array_index) for fc in t["old"].fcurves}


def test_handles_sit_at_thirds_and_update_keeps_them(smooth_take):
    for fc in smooth_take["new"].fcurves:
        n = len(fc.keyframe_points)
        co, left, right = (np.empty(2 * n, np.float32) for _ in range(3))
        for name, a in (("co", co), ("handle_left", left), ("handle_right", right)):
            fc.keyframe_points.foreach_get(name, a)
        co, left, right = (a.reshape(-1, 2).astype(np.float64) for a in (co, left, right))
        h = np.diff(co[:, 0])
        assert np.allclose(right[:-1, 0], co[:-1, 0] + h / 3, atol=1e-4)
        assert np.allclose(left[1:, 0], co[1:, 0] - h / 3, atol=1e-4)
        # C1: a key's two handles are on one line through it
        dl, dr = co - left, right - co
        cross = dl[:, 0] * dr[:, 1] - dl[:, 1] * dr[:, 0]
        assert np.abs(cross).max() < 1e-4 * (1 + np.abs(dl).max() * np.abs(dr).max())
        assert {(k.handle_left_type, k.handle_right_type) for k in fc.keyframe_points} == {('ALIGNED', 'ALIGNED')}
        assert {k.interpolation for k in fc.keyframe_points} == {'BEZIER'}
        fc.update()
        for name, a in (("handle_left", left), ("handle_right", right)):
            b = np.empty(2 * n, np.float32)
            fc.keyframe_points.foreach_get(name, b)
            assert np.abs(b.reshape(-1, 2) - a).max() < 1e-5, (fc.data_path, name)


def cubic_take(frames, coefficients):
    """A one-bone armature whose root location x follows a cubic (dense keys)."""
    fresh()
    arm = rt.armature(chains=1, chain_length=1)
    action = bpy.data.actions.new("cubic")
    y = np.polyval(coefficients, frames)
    rt.key_dense(action, 'pose.bones["hips"].location', 0, frames, y, "hips")
    arm.animation_data_create()
    arm.animation_data.action = action
    return arm, action


def test_single_segment_fit_agrees_with_numpy_polyfit(native):
    """The course notes' cubic least squares: one Hermite segment is numpy.polyfit's cubic."""
    rng = np.random.default_rng(3)
    t = np.arange(10.0, 71.0)
    y = np.column_stack([np.sin(t / 9) + 0.05 * rng.normal(size=len(t)), np.sqrt(t) + 0.1 * rng.normal(size=len(t))])
    values, slopes = native.hermite_fit(t, y, [10.0, 70.0], smoothing=0.0)
    fitted = native.hermite_evaluate([10.0, 70.0], values, slopes, t)
    for c in range(2):
        p = np.polyfit(t, y[:, c], 3)
        assert np.allclose(fitted[:, c], np.polyval(p, t), atol=1e-9)
        assert np.allclose(values[:, c], np.polyval(p, [10, 70]), atol=1e-9)
        assert np.allclose(slopes[:, c], np.polyval(np.polyder(p), [10, 70]), atol=1e-9)


def test_a_cubic_channel_needs_only_its_end_keys_and_blender_evaluates_the_same_cubic():
    frames = np.arange(1.0, 121.0)
    coefficients = [2e-6, -4e-4, 0.02, 0.1]
    arm, action = cubic_take(frames, coefficients)
    assert bpy.ops.marionette.keyframe_reduce(tolerance=1e-4) == {'FINISHED'}
    fc = arm.animation_data.action.fcurves[0]
    assert list(key_frames(fc)) == [1.0, 120.0]
    sub = np.linspace(1, 120, 357)
    got = np.array([fc.evaluate(x) for x in sub])
    assert np.abs(got - np.polyval(coefficients, sub)).max() < 2e-6  # float32 keys and evaluation


def test_a_sharp_turn_keeps_a_key_near_it():
    fresh()
    rng = np.random.default_rng(11)
    arm = rt.armature(chains=2, chain_length=3)
    frames = np.arange(1, 501)
    kink = 250

    def rotvec_of(j, f):
        if j != 1:
            return None
        angle = np.where(f < kink, 0.004 * (f - kink), -0.006 * (f - kink))  # turns back at the kink
        return np.column_stack([0.9 + angle, 0.1 * np.ones_like(f), np.zeros_like(f)])

    old = rt.dense_action(arm, frames, rng, rotvec_of=rotvec_of)
    assert bpy.ops.marionette.keyframe_reduce(tolerance=0.002) == {'FINISHED'}
    new = arm.animation_data.action
    keys = key_frames(new.fcurves[0])
    assert np.abs(keys - kink).min() <= 2, keys
    assert blender_error(arm, old, new, frames)[0] <= 0.002


def test_a_frame_range_reduces_only_inside_it():
    fresh()
    rng = np.random.default_rng(5)
    arm = rt.armature(chains=2, chain_length=3)
    frames = np.arange(1, 401)
    old = rt.dense_action(arm, frames, rng)
    assert bpy.ops.marionette.keyframe_reduce(tolerance=TOL, frame_start=101, frame_end=300, name="part") == {'FINISHED'}
    new = bpy.data.actions["part"]
    assert arm.animation_data.action == new
    for fc_old in old.fcurves:
        fc_new = new.fcurves.find(fc_old.data_path, index=fc_old.array_index)
        x_old, x_new = key_frames(fc_old), key_frames(fc_new)
        assert np.array_equal(x_new[x_new < 101], x_old[x_old < 101])
        assert np.array_equal(x_new[x_new > 300], x_old[x_old > 300])
        assert 101 in x_new and 300 in x_new and len(x_new) < len(x_old)
    worst, per_frame = blender_error(arm, old, new, frames)
    assert worst <= TOL
    assert per_frame[:100].max() < 1e-6 and per_frame[300:].max() < 1e-6  # keys outside: the same pose


def scene_state():
    return (sorted(a.name for a in bpy.data.actions), sorted(o.name for o in bpy.data.objects),
            {o.name: (o.animation_data.action.name if o.animation_data and o.animation_data.action else None)
             for o in bpy.data.objects},
            {a.name: a.use_fake_user for a in bpy.data.actions})


@pytest.mark.parametrize("case", ["no action", "tolerance 0", "tolerance -1", "tolerance nan", "empty range",
                                  "one frame", "range without keys", "not an armature", "no active object"])
def test_bad_input_reports_and_changes_nothing(case):
    fresh()
    rng = np.random.default_rng(2)
    arm = rt.armature(chains=1, chain_length=2)
    action = rt.dense_action(arm, np.arange(1, 61), rng)
    kwargs = dict(tolerance=TOL)
    if case == "no action":
        arm.animation_data.action = None
    elif case.startswith("tolerance"):
        kwargs["tolerance"] = float(case.split()[1])
    elif case == "empty range":
        kwargs.update(frame_start=40, frame_end=20)
    elif case == "one frame":
        kwargs.update(frame_start=20, frame_end=20)
    elif case == "range without keys":
        kwargs.update(frame_start=200, frame_end=300)
    elif case == "not an armature":
        mesh = bpy.data.objects.new("m", bpy.data.meshes.new("m"))
        bpy.context.scene.collection.objects.link(mesh)
        bpy.context.view_layer.objects.active = mesh
    elif case == "no active object":
        bpy.context.view_layer.objects.active = None
    before, keys = scene_state(), rt.key_snapshot(action)
    with pytest.raises(RuntimeError) as error:
        bpy.ops.marionette.keyframe_reduce(**kwargs)
    assert "Error" in str(error.value)
    assert scene_state() == before
    after = rt.key_snapshot(action)
    assert all(np.array_equal(keys[k], after[k]) for k in keys)


def test_nan_tolerance_reaches_the_check():
    """A NaN tolerance is refused with the tolerance named (not clamped to something valid)."""
    fresh()
    arm = rt.armature(chains=1, chain_length=2)
    rt.dense_action(arm, np.arange(1, 31), np.random.default_rng(1))
    with pytest.raises(RuntimeError, match="tolerance"):
        bpy.ops.marionette.keyframe_reduce(tolerance=math.nan)


def test_binding_refuses_bad_input(native):
    t = np.arange(10.0)
    y = np.ones((10, 2))
    for args in ((t, y, [0.0]), (t, y, [0.0, 5.0, 5.0]), (t, y, [1.0, 9.0]), (t, y[:9], [0.0, 9.0]),
                 (t, np.ones(10), [0.0, 9.0])):
        with pytest.raises(ValueError):
            native.hermite_fit(*args)
    with pytest.raises(ValueError):
        native.hermite_fit(t, y, [0.0, 9.0], smoothing=-1.0)
    bad = y.copy()
    bad[3, 1] = np.nan
    with pytest.raises(ValueError, match="row 3"):
        native.hermite_fit(t, bad, [0.0, 9.0])


def test_quaternion_sign_flips_and_euler_turns_are_not_motion():
    """The same smooth take with every quaternion negated and every Euler angle turned by 2 pi on
    frames 200..399 (the same poses) reduces about as well, within the bound."""
    def take(flipped):
        fresh()
        arm = rt.armature(chains=2, chain_length=3)
        old = rt.dense_action(arm, np.arange(1, 601), np.random.default_rng(9))
        if flipped:
            for fc in old.fcurves:
                mode = fc.data_path.rsplit(".", 1)[1]
                if mode not in ("rotation_quaternion", "rotation_euler"):
                    continue
                co = np.empty(2 * len(fc.keyframe_points), np.float32)
                fc.keyframe_points.foreach_get("co", co)
                y = co[1::2]
                inside = (co[0::2] >= 200) & (co[0::2] < 400)
                y[inside] = -y[inside] if mode == "rotation_quaternion" else y[inside] + 2 * np.pi
                co[1::2] = y
                fc.keyframe_points.foreach_set("co", co)
                fc.update()
        assert bpy.ops.marionette.keyframe_reduce(tolerance=TOL) == {'FINISHED'}
        new = arm.animation_data.action
        return arm, old, new, len(new.fcurves[0].keyframe_points)

    _, _, _, smooth_keys = take(False)
    arm, old, new, flipped_keys = take(True)
    assert flipped_keys <= smooth_keys + 4, (flipped_keys, smooth_keys)
    assert blender_error(arm, old, new, np.arange(1, 601))[0] <= TOL


@pytest.mark.parametrize("rotation_mode", ['QUATERNION', 'NATIVE'])
def test_an_imported_bvh_take_reduces_within_the_bound(tmp_path, rotation_mode):
    """A take from scripts/mocap_generate.py through marionette.bvh_import (its armature and keys
    as an import leaves them): the bound holds on every frame, Blender measuring."""
    sys.path.insert(0, os.path.join(os.environ.get("MARIONETTE_SOURCE", "."), "scripts"))
    import mocap_generate
    fresh()
    take = mocap_generate.random_take(np.random.default_rng(4), joints=12, frames=240)
    path = str(tmp_path / "take.bvh")
    mocap_generate.write_bvh(path, take)
    assert bpy.ops.marionette.bvh_import(filepath=path, scale=0.05, rotation_mode=rotation_mode) == {'FINISHED'}
    arm = bpy.context.active_object
    old = arm.animation_data.action
    lo, hi = (int(round(x)) for x in old.frame_range)
    frames = np.arange(lo, hi + 1)
    size = np.ptp(rt.blender_joints(arm, old, frames[:1])[0], axis=0).max()
    tol = 0.01 * size
    assert bpy.ops.marionette.keyframe_reduce(tolerance=tol) == {'FINISHED'}
    new = arm.animation_data.action
    assert new != old
    assert blender_error(arm, old, new, frames)[0] <= tol
    assert sum(len(fc.keyframe_points) for fc in new.fcurves) < sum(len(fc.keyframe_points) for fc in old.fcurves)
