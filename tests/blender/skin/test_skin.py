"""The SKIN deformer against Blender's own Armature modifier (fixture twins),
plus invariants, persistence and error reports."""
import math
import os
import tempfile

import bpy
import numpy as np
import pytest
from mathutils import Euler, Matrix, Quaternion, Vector

from conftest import evaluated_in_subprocess, evaluated_positions, make_active, rest_positions

FRAMES = (1, 4, 7, 10)


@pytest.fixture
def skin(open_fixture):
    """Bind test_skin_arm with the given method; returns (mesh, rig)."""
    def _bind(method='LBS', **kwargs):
        open_fixture("skin")
        obj, rig = bpy.data.objects["test_skin_arm"], bpy.data.objects["skin_rig"]
        make_active(obj)
        assert bpy.ops.marionette.skin_add(armature=rig.name, method=method, **kwargs) == {'FINISHED'}
        return obj, rig
    return _bind


def test_lbs_matches_blender_armature_modifier_on_every_frame(skin):
    obj, rig = skin('LBS')
    expected = bpy.data.objects["expected_skin_lbs"]
    assert max(len(v.groups) for v in obj.data.vertices) == 8
    for f in FRAMES:
        bpy.context.scene.frame_set(f)
        want = evaluated_positions(expected)
        got = evaluated_positions(obj)
        assert np.abs(got - want).max() < 1e-5, "frame %d" % f
    assert np.abs(want - rest_positions(obj)).max() > 0.05  # the pose really moves it
    assert obj.marionette.deformers[0].error == ""


def test_dqs_matches_preserve_volume_for_rigid_poses(skin):
    obj, rig = skin('DQS')
    expected = bpy.data.objects["expected_skin_dqs"]
    for f in FRAMES:
        bpy.context.scene.frame_set(f)
        assert np.abs(evaluated_positions(obj) - evaluated_positions(expected)).max() < 1e-4, "frame %d" % f


def test_blend_group_mixes_lbs_and_dqs_per_vertex(skin):
    obj, rig = skin('LBS')
    group = obj.vertex_groups.new(name="dqs_amount")
    factors = np.array([(v.index % 5) / 4.0 for v in obj.data.vertices])
    for v in obj.data.vertices:
        group.add([v.index], factors[v.index], 'REPLACE')
    d = obj.marionette.deformers[0]
    d.skin.blend_vertex_group = "dqs_amount"
    d.skin.method = 'BLEND'
    bpy.context.scene.frame_set(10)
    lbs = evaluated_positions(bpy.data.objects["expected_skin_lbs"])
    dqs = evaluated_positions(bpy.data.objects["expected_skin_dqs"])
    want = (1 - factors[:, None]) * lbs + factors[:, None] * dqs
    assert np.abs(evaluated_positions(obj) - want).max() < 1e-4
    assert d.error == ""


def test_rest_pose_is_the_identity(skin):
    obj, rig = skin('DQS')
    rig.animation_data.action = None
    for pb in rig.pose.bones:
        pb.matrix_basis = Matrix.Identity(4)
    assert np.abs(evaluated_positions(obj) - rest_positions(obj)).max() < 1e-6


def test_unweighted_vertices_stay_at_rest(skin):
    obj, rig = skin('LBS')
    bpy.context.scene.frame_set(10)
    free = [v.index for v in obj.data.vertices if len(v.groups) == 0]
    assert free
    assert np.abs(evaluated_positions(obj)[free] - rest_positions(obj)[free]).max() < 1e-6


def _single_bone_rig(obj, rig):
    for g in list(obj.vertex_groups):
        obj.vertex_groups.remove(g)
    g = obj.vertex_groups.new(name=rig.data.bones[0].name)
    g.add(list(range(len(obj.data.vertices))), 0.4, 'REPLACE')  # normalised to 1


@pytest.mark.parametrize("method", ['LBS', 'DQS'])
def test_one_bone_moves_the_mesh_rigidly(open_fixture, method):
    open_fixture("skin")
    obj, rig = bpy.data.objects["test_skin_arm"], bpy.data.objects["skin_rig"]
    rig.animation_data.action = None
    _single_bone_rig(obj, rig)
    make_active(obj)
    assert bpy.ops.marionette.skin_add(armature=rig.name, method=method) == {'FINISHED'}
    root = rig.pose.bones[0]
    root.rotation_mode = 'XYZ'
    root.rotation_euler = (0.4, -0.7, 1.1)
    root.location = (0.3, -0.2, 0.5)
    bpy.context.view_layer.update()
    # The rigid map in mesh space: Mo^-1 Ao P L^-1 Ao^-1 Mo, by mathutils.
    mo, ao = obj.matrix_world, rig.matrix_world
    m = mo.inverted() @ ao @ root.matrix @ rig.data.bones[0].matrix_local.inverted() @ ao.inverted() @ mo
    want = np.array([m @ Vector(p) for p in rest_positions(obj)])
    assert np.abs(evaluated_positions(obj) - want).max() < 1e-5
    # Normals for exporters: rotated by the same rigid map.
    from marionette.skin.kind import normals
    rest_n = np.array([v.normal[:] for v in obj.data.vertices])
    rot = np.array(m.to_3x3())
    assert np.abs(normals(obj) - rest_n @ rot.T).max() < 1e-5


def _cross_section_radius(positions, centre_axis_point, axis, rest_heights, height):
    ring = np.abs(rest_heights - height) < 1e-4
    p = positions[ring] - centre_axis_point
    radial = p - np.outer(p @ axis, axis)
    return np.linalg.norm(radial, axis=1).mean()


@pytest.mark.parametrize("method,low,high", [('LBS', 0.0, 0.5), ('DQS', 0.98, 1.02)])
def test_180_degree_twist(open_fixture, method, low, high):
    """LBS collapses the middle of a 180 degree twist; DQS keeps its radius within 2%."""
    open_fixture("skin")
    obj, rig = bpy.data.objects["test_skin_twist"], bpy.data.objects["twist_rig"]
    make_active(obj)
    assert bpy.ops.marionette.skin_add(armature=rig.name, method=method) == {'FINISHED'}
    end = rig.pose.bones[1]
    end.rotation_mode = 'QUATERNION'
    end.rotation_quaternion = Quaternion((0, 1, 0), math.radians(179.0))  # about the bone's own axis
    rest = rest_positions(obj)
    got = evaluated_positions(obj)
    radius = _cross_section_radius(got, np.zeros(3), np.array([0, 0, 1.0]), rest[:, 2], 1.0)
    assert low <= radius / 0.2 <= high, "%s radius ratio %.3f" % (method, radius / 0.2)


def test_corrective_shape_follows_the_joint_angle(skin):
    obj, rig = skin('LBS')
    rig.animation_data.action = None
    bone = rig.pose.bones[3]
    bone.rotation_mode = 'XYZ'
    assert bpy.ops.marionette.skin_corrective_add(shape_key="Bulge", bone=bone.name, channel='ROT_X',
                                                   angle_rest=0.0, angle_full=math.radians(60)) == {'FINISHED'}
    expected = bpy.data.objects["expected_skin_lbs"]
    for degrees, beta in ((-20, 0.0), (30, 0.5), (45, 0.75), (90, 1.0)):
        bone.rotation_euler = (math.radians(degrees), 0, 0)
        # Blender's oracle: the twin's own shape key at beta, before its Armature modifier.
        expected.data.shape_keys.key_blocks["Bulge"].value = beta
        got = evaluated_positions(obj)
        assert np.abs(got - evaluated_positions(expected)).max() < 1e-5, degrees
    assert obj.data.shape_keys.key_blocks["Bulge"].value == 0.0


def test_save_reload_and_a_fresh_blender_give_the_same_result(skin, tmp_path):
    obj, rig = skin('DQS')
    bpy.context.scene.frame_set(7)
    before = evaluated_positions(obj)
    path = str(tmp_path / "skinned.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path, load_ui=False)
    obj = bpy.data.objects["test_skin_arm"]
    assert len(obj.marionette.deformers[0].skin.bones) == 8
    assert np.abs(evaluated_positions(obj) - before).max() < 1e-6
    other = evaluated_in_subprocess(path, "test_skin_arm", frame=4, addon=True)
    bpy.context.scene.frame_set(4)
    assert np.abs(other - evaluated_positions(obj)).max() < 1e-6


def test_deleted_armature_is_reported_and_mesh_untouched(skin):
    obj, rig = skin('LBS')
    rest = rest_positions(obj)
    bpy.data.objects.remove(rig)
    got = evaluated_positions(obj)
    assert "armature was deleted" in obj.marionette.deformers[0].error
    assert np.array_equal(got, rest) and np.array_equal(rest_positions(obj), rest)


def test_renamed_bone_is_reported_and_mesh_untouched(skin):
    obj, rig = skin('LBS')
    rest = rest_positions(obj)
    bpy.context.scene.frame_set(10)
    rig.data.bones[2].name = "renamed"
    got = evaluated_positions(obj)
    assert "no longer exists" in obj.marionette.deformers[0].error
    assert np.array_equal(got, rest) and np.array_equal(rest_positions(obj), rest)


def test_group_naming_no_bone_is_reported_at_bind(open_fixture):
    open_fixture("skin")
    obj, rig = bpy.data.objects["test_skin_arm"], bpy.data.objects["skin_rig"]
    obj.vertex_groups.new(name="not_a_bone")
    make_active(obj)
    with pytest.raises(RuntimeError, match="not_a_bone.*refers to no bone"):
        bpy.ops.marionette.skin_add(armature=rig.name)
    assert len(obj.marionette.deformers) == 0 and "Marionette" not in obj.modifiers
    assert bpy.ops.marionette.skin_add(armature=rig.name, ignore_unmatched_groups=True) == {'FINISHED'}


@pytest.mark.parametrize("armature,message", [("nothing", "No object named"), ("test_skin_twist", "not an armature")])
def test_bad_armature_is_reported(open_fixture, armature, message):
    open_fixture("skin")
    obj = bpy.data.objects["test_skin_arm"]
    make_active(obj)
    with pytest.raises(RuntimeError, match=message):
        bpy.ops.marionette.skin_add(armature=armature)
    assert len(obj.marionette.deformers) == 0


def test_mask_and_strength_apply(skin):
    obj, rig = skin('LBS')
    bpy.context.scene.frame_set(10)
    full = evaluated_positions(obj)
    rest = rest_positions(obj)
    d = obj.marionette.deformers[0]
    d.strength = 0.25
    assert np.abs(evaluated_positions(obj) - (rest + 0.25 * (full - rest))).max() < 1e-5


def _segment_distance(points, head, tail):
    axis = tail - head
    t = np.clip((points - head) @ axis / (axis @ axis), 0.0, 1.0)
    return np.linalg.norm(points - (head + t[:, None] * axis), axis=1)


def test_dqs_with_a_scaled_bone_keeps_the_rigid_invariants(open_fixture):
    """With a scaled bone our DQS differs from Blender's Preserve Volume on purpose:
    Blender splits a scaled bone about its rest head and orthogonalises its pose
    matrix, we split M_i = [R_i | t_i] S_i by the polar decomposition (Maya's
    dqsSupportNonRigid). So instead of equality: vertices on the rigidly posed
    bone keep their distance to it, and vertices wholly on the scaled bone
    follow its full matrix exactly."""
    open_fixture("skin")
    obj, rig = bpy.data.objects["test_skin_twist"], bpy.data.objects["twist_rig"]
    make_active(obj)
    assert bpy.ops.marionette.skin_add(armature=rig.name, method='DQS') == {'FINISHED'}
    root, end = rig.pose.bones
    root.rotation_mode = end.rotation_mode = 'XYZ'
    root.rotation_euler, root.location = (0.5, -0.3, 0.8), (0.1, 0.2, -0.1)
    end.rotation_euler, end.scale = (0.0, 0.7, -0.4), (1.4, 1.1, 0.8)
    bpy.context.view_layer.update()
    rest, got = rest_positions(obj), evaluated_positions(obj)
    to_mesh = obj.matrix_world.inverted() @ rig.matrix_world
    weights = np.array([[g.weight for g in v.groups] for v in obj.data.vertices])
    on_root, on_end = weights[:, 0] == 1.0, weights[:, 1] == 1.0
    assert on_root.sum() > 50 and on_end.sum() > 50

    def segment(bone, posed):
        m = to_mesh @ (bone.matrix if posed else bone.bone.matrix_local)
        return np.array(m @ Vector((0, 0, 0))), np.array(m @ Vector((0, bone.bone.length, 0)))
    d_rest = _segment_distance(rest[on_root], *segment(root, False))
    d_posed = _segment_distance(got[on_root], *segment(root, True))
    assert np.abs(d_rest - d_posed).max() < 1e-5
    m = to_mesh @ end.matrix @ end.bone.matrix_local.inverted() @ to_mesh.inverted()
    want = np.array([m @ Vector(p) for p in rest[on_end]])
    assert np.abs(got[on_end] - want).max() < 1e-5


def test_weights_are_reread_after_edits_but_not_for_key_changes(skin, monkeypatch):
    """Blender reports the mesh updated both when its weights are edited and when
    only a shape-key value changes (a slider, or animation); re-reading the
    weights costs seconds at 1M vertices, so only the first re-reads them."""
    obj, rig = skin('LBS')
    from marionette.stack import inputs
    reads = []
    real = inputs.weight_table
    monkeypatch.setattr(inputs, "weight_table", lambda mesh: reads.append(mesh.name) or real(mesh))
    bulge = obj.data.shape_keys.key_blocks["Bulge"]
    bulge.keyframe_insert("value", frame=1)
    bulge.value = 0.5
    bulge.keyframe_insert("value", frame=10)
    for f in FRAMES:
        bpy.context.scene.frame_set(f)
        evaluated_positions(obj)
    bulge.value = 0.25
    evaluated_positions(obj)
    assert reads == []
    # A scripted weight edit, then mesh.update(): re-read, and Blender agrees.
    obj.data.shape_keys.animation_data_clear()
    bulge.value = 0.0
    evaluated_positions(obj)
    assert reads == []
    expected = bpy.data.objects["expected_skin_lbs"]
    for o in (obj, expected):
        o.vertex_groups[3].add(list(range(0, len(o.data.vertices), 3)), 0.9, 'REPLACE')
        o.data.update()
    assert np.abs(evaluated_positions(obj) - evaluated_positions(expected)).max() < 1e-5
    assert reads == [obj.data.name]


def test_undo_and_redo_of_a_bind_keep_mesh_and_weights(open_fixture):
    open_fixture("skin")
    from marionette.stack.inputs import weight_table
    obj, rig = bpy.data.objects["test_skin_arm"], bpy.data.objects["skin_rig"]
    bpy.context.scene.frame_set(10)
    rest, table = rest_positions(obj), weight_table(obj.data)
    bpy.ops.ed.undo_push(message="before bind")
    make_active(obj)
    assert bpy.ops.marionette.skin_add(armature=rig.name) == {'FINISHED'}
    bound = evaluated_positions(obj)
    assert np.abs(bound - rest).max() > 0.05
    bpy.ops.ed.undo_push(message="bound")
    bpy.ops.ed.undo()
    obj = bpy.data.objects["test_skin_arm"]
    assert len(obj.marionette.deformers) == 0
    assert np.array_equal(evaluated_positions(obj), rest) and np.array_equal(rest_positions(obj), rest)
    assert all(np.array_equal(a, b) for a, b in zip(weight_table(obj.data), table))
    bpy.ops.ed.redo()
    obj = bpy.data.objects["test_skin_arm"]
    assert len(obj.marionette.deformers) == 1
    assert np.abs(evaluated_positions(obj) - bound).max() < 1e-6
