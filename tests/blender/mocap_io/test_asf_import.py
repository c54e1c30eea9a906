"""bpy.ops.marionette.asf_import: a generated ASF/AMC pair against Acclaim's own forward
kinematics (scripts/mocap_generate_asf.py) and against the BVH of the same skeleton and
angles imported the same way; bones' frames on the ASF axes; bad pairs create nothing."""
import re

import bpy
import numpy as np
import pytest

from mocap_io_common import (TO_BLENDER, assert_same_positions, clear_scene, counts,
                             world_positions)
import mocap_generate_asf as ag  # noqa: E402  (scripts/, on the path through mocap_io_common)


@pytest.fixture(autouse=True)
def scene():
    clear_scene()
    yield
    clear_scene()


@pytest.fixture
def pair(tmp_path, rng):
    skeleton = ag.random_skeleton(rng, bones=10)
    motion = ag.random_motion(rng, skeleton, frames=24)
    asf, amc, bvh = (str(tmp_path / ("walk." + e)) for e in ("asf", "amc", "bvh"))
    ag.write_asf_amc(asf, amc, skeleton, motion, bvh_path=bvh, frame_time=1 / 24)
    return skeleton, motion, asf, amc, bvh


def test_asf_amc_matches_acclaim_forward_kinematics(pair):
    skeleton, motion, asf, amc, bvh = pair
    assert bpy.ops.marionette.asf_import(filepath=asf, amc_filepath=amc, amc_fps=24) == {'FINISHED'}
    obj = bpy.context.active_object
    assert obj.name == "walk" and obj.type == 'ARMATURE' and obj.animation_data.action is not None
    names, joints, _ = ag.world_positions(skeleton, motion)
    frames = range(1, 1 + joints.shape[0])
    got = world_positions(obj, names, frames)
    assert_same_positions(got, joints @ TO_BLENDER.T)  # the file's units, as the BVH


def test_asf_amc_matches_the_bvh_of_the_same_motion(pair):
    skeleton, motion, asf, amc, bvh = pair
    assert bpy.ops.marionette.asf_import(filepath=asf, amc_filepath=amc, rotation_mode='NATIVE',
                                         amc_fps=24) == {'FINISHED'}
    ours = bpy.context.active_object
    assert bpy.ops.marionette.bvh_import(filepath=bvh) == {'FINISHED'}
    theirs = bpy.context.active_object
    names = skeleton['names']
    frames = range(1, 25)
    assert_same_positions(world_positions(ours, names, frames), world_positions(theirs, names, frames))


def test_bone_frames_follow_the_asf_axes(pair):
    skeleton, motion, asf, amc, bvh = pair
    assert bpy.ops.marionette.asf_import(filepath=asf) == {'FINISHED'}  # the skeleton alone
    obj = bpy.context.active_object
    assert obj.animation_data is None or obj.animation_data.action is None
    checked = 0
    for j, name in enumerate(skeleton['names'][1:], 1):
        bone = obj.data.bones[name]
        frame = np.array(bone.matrix_local.to_3x3())
        C = TO_BLENDER @ ag.axis_matrix(skeleton['axis'][j], skeleton['axis_orders'][j])
        y = frame[:, 1]
        # the bone's Z is the axis frame's Z seen across the bone, unless that Z runs along it
        z = C[:, 2] - y * (C[:, 2] @ y)
        if np.linalg.norm(z) > 0.2:
            np.testing.assert_allclose(frame[:, 2], z / np.linalg.norm(z), atol=1e-5)
            checked += 1
    assert checked >= len(skeleton['names']) // 2


def test_amc_picked_alone_finds_its_asf(pair):
    skeleton, motion, asf, amc, bvh = pair
    assert bpy.ops.marionette.asf_import(filepath=amc) == {'FINISHED'}
    assert len(bpy.context.active_object.animation_data.action.fcurves) > 0


def test_amc_naming_a_bone_the_asf_lacks_creates_nothing(pair):
    skeleton, motion, asf, amc, bvh = pair
    text = open(amc).read()
    first = re.search(r"^(bone\d+) ", text, re.M).group(1)  # the first bone line of frame 1
    text = text.replace("\n%s " % first, "\nnosuchbone ", 1)
    with open(amc, "w") as f:
        f.write(text)
    before = counts()
    with pytest.raises(RuntimeError, match=r"walk\.amc:\d+"):
        bpy.ops.marionette.asf_import(filepath=asf, amc_filepath=amc)
    assert counts() == before


def test_bad_asf_creates_nothing(pair):
    skeleton, motion, asf, amc, bvh = pair
    with open(asf) as f:
        text = f.read()
    with open(asf, "w") as f:
        f.write(text.replace(":hierarchy", ":hierarchie"))
    before = counts()
    with pytest.raises(RuntimeError, match=r"walk\.asf:\d+"):
        bpy.ops.marionette.asf_import(filepath=asf, amc_filepath=amc)
    assert counts() == before
