"""The keys themselves: no quaternion sign flips or Euler / axis-angle jumps between frames
(checked against mathutils' compatible Euler conversion), and Frame Time: the scene's rate
set from the file, or the motion resampled at the scene's rate."""
import math

import bpy
import mathutils
import numpy as np
import pytest

from mocap_io_common import (TO_BLENDER, assert_same_positions, clear_scene, curve_values,
                             marionette_import, mg, oracle_positions, world_positions)


@pytest.fixture(autouse=True)
def scene():
    clear_scene()
    yield
    clear_scene()


def tumbling_take(frames=120):
    """A chain whose root turns 2.5 times about the file's Y (and wobbles), its child about X
    and Z past +-180 degrees: quaternions cross w = 0 and Euler angles leave (-180, 180]."""
    t = np.arange(frames, dtype=np.float64)
    root = np.stack([0.1 * t, 10 * np.sin(t / 9), 7.5 * t, 20 * np.cos(t / 13), 900 * t / frames], 1)
    child = np.stack([-6.0 * t, 15 * np.sin(t / 7), 4.0 * t], 1)
    return {
        'names': ['Root', 'Arm', 'Hand'], 'parents': np.array([-1, 0, 1], np.int32),
        'offsets': np.array([[0.0, 1, 0], [1, 0.5, 0], [0, 0, 1]]),
        'end_sites': np.array([[np.nan] * 3, [np.nan] * 3, [0.3, 0, 0]]),
        'channels': [['Xposition', 'Zrotation', 'Yposition', 'Xrotation', 'Yrotation'],
                     ['Zrotation', 'Xrotation', 'Yrotation'], []],
        'channel_start': np.array([0, 5, 8], np.int32), 'axes': np.tile([1.0, 0, 0, 0], (3, 1)),
        'frame_time': 1 / 24, 'motion': np.concatenate([root, child], 1)}


def spinning_take(order, frames=120):
    """An upright chain (its bones' frames are the file's axes) turning 2.5 and 2 times about
    the axis Blender's Euler `order` applies first, wobbling about the others: Euler angles
    past +-180 degrees, far from gimbal lock."""
    t = np.arange(frames, dtype=np.float64)
    channels = [a + 'rotation' for a in order[::-1]]  # file order: last applied first

    def turn(speed, phase):
        return np.stack([20 * np.sin(t / 11 + phase), 15 * np.cos(t / 8 + phase), speed * t], 1)
    return {
        'names': ['Root', 'Arm', 'Hand'], 'parents': np.array([-1, 0, 1], np.int32),
        'offsets': np.array([[0.0, 1, 0], [0, 1, 0], [0, 1, 0]]),
        'end_sites': np.array([[np.nan] * 3, [np.nan] * 3, [0, 0.3, 0]]),
        'channels': [['Xposition', 'Yposition', 'Zposition'] + channels, channels, []],
        'channel_start': np.array([0, 6, 9], np.int32), 'axes': np.tile([1.0, 0, 0, 0], (3, 1)),
        'frame_time': 1 / 24,
        'motion': np.concatenate([np.stack([0.1 * t, 1 + 0 * t, np.sin(t / 5)], 1), turn(7.5, 0), turn(-6, 1)], 1)}


def imported(tmp_path, take, **options):
    path = str(tmp_path / "spin.bvh")
    mg.write_bvh(path, take)
    return marionette_import(path, **options)


def test_quaternion_keys_keep_their_sign(tmp_path):
    take = tumbling_take()
    obj = imported(tmp_path, take)
    assert_same_positions(world_positions(obj, take['names'], range(1, 121)), oracle_positions(take))
    for bone in ('Root', 'Arm'):
        q, frames = curve_values(obj.animation_data.action, bone, 'rotation_quaternion')
        np.testing.assert_array_equal(frames, np.arange(1, 121))
        assert (q[:, 0] < 0).any() and (q[:, 0] > 0).any(), "the test needs w to change sign"
        dots = np.sum(q[1:] * q[:-1], axis=1)
        assert dots.min() > 0.9, "a sign flip between frames (dot %.3f)" % dots.min()
    assert not [c for c in obj.animation_data.action.fcurves if 'Hand' in c.data_path]  # no channels, no keys


@pytest.mark.parametrize("order", ['XYZ', 'XZY', 'YXZ', 'YZX', 'ZXY', 'ZYX'])
def test_euler_keys_are_unwrapped_like_mathutils_compat(tmp_path, order):
    take = spinning_take(order)
    obj = imported(tmp_path, take, rotation_mode=order)
    assert_same_positions(world_positions(obj, take['names'], range(1, 121)), oracle_positions(take))
    for bone in ('Root', 'Arm'):
        euler, _ = curve_values(obj.animation_data.action, bone, 'rotation_euler')
        assert np.abs(euler).max() > math.pi, "the test needs angles past 180 degrees"
        assert np.abs(np.diff(euler, axis=0)).max() < 0.3, "an Euler jump between frames"
        # mathutils, frame by frame, each conversion compatible with the previous frame's
        matrices = [mathutils.Euler(e, order).to_matrix() for e in euler]  # the keyed rotations
        previous, want = mathutils.Euler((0, 0, 0), order), []
        for m in matrices:
            previous = m.to_euler(order, previous)
            want.append(tuple(previous))
        np.testing.assert_allclose(euler, np.array(want), atol=2e-4)


def test_euler_keys_are_mathutils_compat_of_the_files_rotations(tmp_path):
    # Independent of our keys: the rotations from the file, turned into each bone's frame by
    # Blender's own matrices, then to_euler(order, previous) frame by frame.
    take = tumbling_take()
    obj = imported(tmp_path, take, rotation_mode='ZXY')
    bone = obj.data.bones['Arm']
    rest = bone.matrix_local.to_3x3()
    axes = mathutils.Matrix(TO_BLENDER.tolist())
    channels = [c[0] for c in take['channels'][1]]
    euler, _ = curve_values(obj.animation_data.action, 'Arm', 'rotation_euler')
    previous, want = mathutils.Euler((0, 0, 0), 'ZXY'), []
    for row in take['motion'][:, 5:8]:
        r = mathutils.Matrix.Identity(3)
        for axis, angle in zip(channels, row):
            r = r @ mathutils.Matrix.Rotation(math.radians(angle), 3, axis)
        previous = (rest.inverted() @ axes @ r @ axes.inverted() @ rest).to_euler('ZXY', previous)
        want.append(tuple(previous))
    np.testing.assert_allclose(euler, np.array(want), atol=2e-4)


def test_axis_angle_keys_do_not_jump(tmp_path):
    take = tumbling_take()
    obj = imported(tmp_path, take, rotation_mode='AXIS_ANGLE')
    assert_same_positions(world_positions(obj, take['names'], range(1, 121)), oracle_positions(take))
    for bone in ('Root', 'Arm'):
        aa, _ = curve_values(obj.animation_data.action, bone, 'rotation_axis_angle')
        assert np.abs(np.diff(aa, axis=0)).max() < 0.6


def test_use_fps_file_sets_the_scene_rate(tmp_path, rng):
    take = mg.random_take(rng, joints=6, frames=40)
    take['frame_time'] = 1 / 120
    obj = imported(tmp_path, take, use_fps='FILE')
    render = bpy.context.scene.render
    assert render.fps / render.fps_base == pytest.approx(120.0)
    assert tuple(obj.animation_data.action.frame_range) == (1.0, 40.0)
    assert_same_positions(world_positions(obj, take['names'], range(1, 41)), oracle_positions(take))


def test_use_fps_scene_resamples_at_the_scenes_frames(tmp_path, rng):
    # 120 fps into a 24 fps scene: scene frame k is file frame 5k, the source at the same second.
    take = mg.random_take(rng, joints=6, frames=101, positions='MIXED')
    take['frame_time'] = 1 / 120
    obj = imported(tmp_path, take)
    render = bpy.context.scene.render
    assert (render.fps, render.fps_base) == (24, 1.0)
    action = obj.animation_data.action
    assert tuple(action.frame_range) == (1.0, 21.0)
    assert all(len(c.keyframe_points) == 21 for c in action.fcurves)
    assert_same_positions(world_positions(obj, take['names'], range(1, 22)), oracle_positions(take)[::5])


def test_use_fps_scene_interpolates_between_the_files_frames(tmp_path):
    # 30 fps into 24: most scene frames fall between file frames. A constant-speed turn about one
    # axis and a straight walk are exactly what slerp and lerp reproduce, so the source at
    # second s is known in closed form: root at (2s, 1, 0) turned 90 s degrees about Y, the
    # child at its offset (1, 0, 0) from it.
    frames, dt = 31, 1 / 30
    s = np.arange(frames) * dt
    take = {
        'names': ['Root', 'Tip'], 'parents': np.array([-1, 0], np.int32),
        'offsets': np.array([[0.0, 1, 0], [1, 0, 0]]), 'end_sites': np.array([[np.nan] * 3, [0, 0, 0.5]]),
        'channels': [['Xposition', 'Yposition', 'Zposition', 'Yrotation'], ['Zrotation']],
        'channel_start': np.array([0, 4], np.int32), 'axes': np.tile([1.0, 0, 0, 0], (2, 1)),
        'frame_time': dt, 'motion': np.stack([2 * s, np.ones(frames), 0 * s, 90 * s, 0 * s], 1)}
    obj = imported(tmp_path, take)
    k = np.arange(25)  # scene frames 1..25 are seconds 0..1
    sec = k / 24.0
    angle = np.radians(90 * sec)
    root = np.stack([2 * sec, np.ones_like(sec), 0 * sec], 1)
    tip = root + np.stack([np.cos(angle), 0 * sec, -np.sin(angle)], 1)
    want = np.stack([root, tip], 1) @ TO_BLENDER.T
    got = world_positions(obj, take['names'], k + 1)
    np.testing.assert_allclose(got, want, atol=1e-5)
    assert len(obj.animation_data.action.fcurves[0].keyframe_points) == 25


@pytest.mark.parametrize("order", ['XYZ', 'XZY', 'YXZ', 'YZX', 'ZXY', 'ZYX'])
def test_euler_keys_follow_the_middle_angle_past_90_degrees(tmp_path, order):
    # On an upright bone (its frame is the file's axes) the file's own angles are a continuous
    # decomposition; past 90 degrees in the middle axis the principal one (|middle| <= 90) jumps
    # to the other branch, so the keys must be the file's angles, not the principal ones.
    t = np.linspace(0.0, 1.0, 60)
    angles = {order[0]: 25 * np.sin(5 * t), order[1]: 150 * t, order[2]: -20 * np.cos(4 * t)}
    channels = [a + 'rotation' for a in order[::-1]]  # file order: last applied first
    take = {
        'names': ['Root', 'Top'], 'parents': np.array([-1, 0], np.int32),
        'offsets': np.array([[0.0, 0, 0], [0, 2, 0]]), 'end_sites': np.array([[np.nan] * 3, [0, 1, 0]]),
        'channels': [channels, []], 'channel_start': np.array([0, 3], np.int32),
        'axes': np.tile([1.0, 0, 0, 0], (2, 1)), 'frame_time': 1 / 24,
        'motion': np.stack([angles[c[0]] for c in channels], 1)}
    obj = imported(tmp_path, take, rotation_mode=order)
    euler, _ = curve_values(obj.animation_data.action, 'Root', 'rotation_euler')
    want = np.radians(np.stack([angles[a] for a in 'XYZ'], 1))
    np.testing.assert_allclose(euler, want, atol=1e-5)
