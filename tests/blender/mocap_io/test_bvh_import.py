"""bpy.ops.marionette.bvh_import against Blender's bundled importer (one root, default axes)
and the generator's numpy forward kinematics (several roots), on every frame."""
import bpy
import numpy as np
import pytest

from mocap_io_common import (assert_same_positions, blender_import, clear_scene, counts,
                             marionette_import, mg, oracle_positions, world_positions)

MODES = ('QUATERNION', 'XYZ', 'XZY', 'YXZ', 'YZX', 'ZXY', 'ZYX', 'NATIVE', 'AXIS_ANGLE')


@pytest.fixture(autouse=True)
def scene():
    clear_scene()
    yield
    clear_scene()


def write(tmp_path, take, name="take"):
    path = str(tmp_path / (name + ".bvh"))
    mg.write_bvh(path, take)
    return path


@pytest.mark.parametrize("orders,positions,end_sites", [
    (None, 'ROOT', True), ('XYZ', 'MIXED', True), ('XZY', 'ALL', False), ('YXZ', 'ROOT', True),
    ('YZX', 'MIXED', False), ('ZXY', 'ROOT', True), ('ZYX', 'ALL', True)])
def test_matches_blenders_importer(tmp_path, rng, orders, positions, end_sites):
    take = mg.random_take(rng, joints=9, frames=24, rotation_orders=orders, positions=positions,
                          end_sites=end_sites)
    path = write(tmp_path, take)
    bpy.ops.object.empty_add()
    ours = marionette_import(path, use_fps='FILE')  # the oracle keys every file frame
    assert ours.name == "take" and ours.data.name == "take" and ours.animation_data.action.name == "take"
    assert bpy.context.view_layer.objects.active == ours and bpy.context.selected_objects == [ours]
    theirs = blender_import(path)
    assert [b.name for b in ours.data.bones] == take['names']
    frames = range(1, 25)
    want = world_positions(theirs, take['names'], frames)
    assert_same_positions(world_positions(ours, take['names'], frames), want)
    # and the oracle itself agrees with the generator's forward kinematics (so it is the file we think)
    assert_same_positions(oracle_positions(take), want, 1e-4)


def test_long_take_matches_blenders_importer(tmp_path, rng):
    take = mg.random_take(rng, joints=20, frames=600, rotation_orders=None, positions='MIXED')
    take['frame_time'] = 1 / 24
    path = write(tmp_path, take, "long")
    theirs = blender_import(path)
    ours = marionette_import(path)
    frames = range(1, 601)
    assert_same_positions(world_positions(ours, take['names'], frames),
                          world_positions(theirs, take['names'], frames))


def test_several_roots_match_forward_kinematics(tmp_path, rng):
    take = mg.random_take(rng, joints=14, frames=30, roots=3, positions='MIXED')
    take['frame_time'] = 1 / 24
    ours = marionette_import(write(tmp_path, take))
    assert sum(b.parent is None for b in ours.data.bones) == 3
    assert_same_positions(world_positions(ours, take['names'], range(1, 31)), oracle_positions(take))


@pytest.mark.parametrize("mode", MODES)
def test_rotation_modes_give_the_same_positions(tmp_path, rng, mode):
    take = mg.random_take(rng, joints=8, frames=20, roots=2, positions='MIXED')
    take['frame_time'] = 1 / 24
    ours = marionette_import(write(tmp_path, take), rotation_mode=mode, scale=0.01)
    want = oracle_positions(take) * 0.01
    assert_same_positions(world_positions(ours, take['names'], range(1, 21)), want)
    expected = {pb.name: mode for pb in ours.pose.bones}
    if mode == 'NATIVE':  # channels Z X Y compose Rz Rx Ry: Blender's YXZ
        expected = {n: ''.join(c[0] for c in ch if c.endswith('rotation'))[::-1]
                    for n, ch in zip(take['names'], take['channels'])}
    assert {pb.name: pb.rotation_mode for pb in ours.pose.bones} == expected


def test_frame_start_and_scale(tmp_path, rng):
    take = mg.random_take(rng, joints=5, frames=10)
    take['frame_time'] = 1 / 24
    ours = marionette_import(write(tmp_path, take), frame_start=-3, scale=2.5)
    action = ours.animation_data.action
    assert tuple(action.frame_range) == (-3.0, 6.0)
    assert_same_positions(world_positions(ours, take['names'], range(-3, 7)), 2.5 * oracle_positions(take))
    assert all(kp.interpolation == 'LINEAR' for c in action.fcurves for kp in c.keyframe_points)


def test_bones_follow_the_hierarchy(tmp_path):
    # Hips: three children (tail at their mean); Spine: one child; Head: an End Site; Hand: none.
    take = {
        'names': ['Hips', 'Spine', 'Head', 'LeftLeg', 'Hand'], 'parents': np.array([-1, 0, 1, 0, 0], np.int32),
        'offsets': np.array([[0, 9, 0], [0, 2, 0], [0, 3, 1], [1, -1, 0], [-2, 0, 0]], float),
        'end_sites': np.array([[np.nan] * 3, [np.nan] * 3, [0, 1, 0], [0, -4, 0], [np.nan] * 3]),
        'channels': [['Xposition', 'Yposition', 'Zposition', 'Zrotation', 'Xrotation', 'Yrotation']]
        + [['Zrotation', 'Xrotation', 'Yrotation']] * 4,
        'channel_start': np.array([0, 6, 9, 12, 15], np.int32), 'axes': np.tile([1.0, 0, 0, 0], (5, 1)),
        'frame_time': 1 / 24, 'motion': np.zeros((2, 18))}
    path = str(tmp_path / "h.bvh")
    mg.write_bvh(path, take)
    bones = marionette_import(path).data.bones
    blender = lambda v: np.array([v[0], -v[2], v[1]], float)  # noqa: E731
    np.testing.assert_allclose(bones['Hips'].head_local, blender([0, 9, 0]), atol=1e-6)
    hips_tail = (np.array([0, 11, 0]) + (1, 8, 0) + (-2, 9, 0)) / 3  # the mean of its children's heads
    np.testing.assert_allclose(bones['Hips'].tail_local, blender(hips_tail), atol=1e-6)
    np.testing.assert_allclose(bones['Spine'].tail_local, blender([0, 14, 1]), atol=1e-6)
    np.testing.assert_allclose(bones['Head'].tail_local, blender([0, 15, 1]), atol=1e-6)
    np.testing.assert_allclose(bones['LeftLeg'].tail_local, blender([1, 4, 0]), atol=1e-6)
    assert bones['Hand'].length > 0  # a leaf without End Site keeps a length
    assert bones['Head'].parent.name == 'Spine' and bones['Spine'].tail_local == bones['Head'].head_local
    assert bones['Head'].use_connect and not bones['Spine'].use_connect
    assert list(bones['Hips']["mocap_channels"]) == take['channels'][0]


def test_native_keys_read_like_the_files_channels_on_an_upright_bone(tmp_path):
    # The roll puts an upright bone's frame on the file's axes, so its NATIVE Euler keys are
    # the file's channel values (radians), whatever the order.
    angles = np.stack([np.linspace(-30, 40, 12), np.linspace(10, -50, 12), np.linspace(5, 60, 12)], 1)
    for order in ('ZXY', 'XZY', 'YXZ'):
        take = {
            'names': ['Root', 'Top'], 'parents': np.array([-1, 0], np.int32),
            'offsets': np.array([[0.0, 0, 0], [0, 2, 0]]), 'end_sites': np.array([[np.nan] * 3, [0, 1, 0]]),
            'channels': [[a + 'rotation' for a in order]] * 2, 'channel_start': np.array([0, 3], np.int32),
            'axes': np.tile([1.0, 0, 0, 0], (2, 1)), 'frame_time': 1 / 24,
            'motion': np.concatenate([angles, angles[::-1]], 1)}
        path = str(tmp_path / ("up_%s.bvh" % order))
        mg.write_bvh(path, take)
        obj = marionette_import(path, rotation_mode='NATIVE')
        from mocap_io_common import curve_values
        for bone, columns in (('Root', angles), ('Top', angles[::-1])):
            euler, _ = curve_values(obj.animation_data.action, bone, 'rotation_euler')
            want = np.zeros_like(euler)
            for k, a in enumerate(order):
                want[:, 'XYZ'.index(a)] = np.radians(columns[:, k])
            np.testing.assert_allclose(euler, want, atol=1e-5)


def test_each_import_adds_one_object_armature_and_action(tmp_path, rng):
    take = mg.random_take(rng, joints=4, frames=5)
    path = write(tmp_path, take)
    before = counts()
    marionette_import(path)
    marionette_import(path)
    assert counts() == tuple(n + 2 for n in before)
