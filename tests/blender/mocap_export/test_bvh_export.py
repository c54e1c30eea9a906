"""marionette.bvh_export: an armature's evaluated motion (rolls, a constraint, a driver, an
animated object transform) as Y-up BVH that Blender's own importer reads back to the same
world joint positions; orders, positions, frame time, scale; bad input writes nothing."""
import os

import bpy
import numpy as np
import pytest

from mocap_export_common import (FRAMES, blender_import, build_rig, channels_lines, clear_scene, joint_names,
                                 numpy_positions, size, world_heads)


@pytest.fixture(autouse=True)
def scene():
    clear_scene()
    yield bpy.context.scene
    clear_scene()


def export(path, **options):
    options.setdefault("frame_start", FRAMES[0])
    options.setdefault("frame_end", FRAMES[-1])
    return bpy.ops.marionette.bvh_export(filepath=str(path), **options)


def test_blenders_importer_reads_back_the_rigs_world_joints(tmp_path):
    rig = build_rig()
    want = world_heads(rig)
    path = tmp_path / "rig.bvh"
    assert export(path) == {'FINISHED'}
    imported = blender_import(str(path))
    assert imported != rig
    got = world_heads(imported, names=joint_names(rig))
    err = np.abs(got - want).max() / size(want)
    assert err <= 1e-4, "Blender's importer is %.3g of the rig's size away" % err
    # Standard BVH: 6 channels on the root, 3 rotations elsewhere, ZXY by default.
    ch = channels_lines(str(path))
    assert ch["hips"] == ["Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation"]
    assert all(c == ["Zrotation", "Xrotation", "Yrotation"] for n, c in ch.items() if n != "hips")


@pytest.mark.parametrize("order", ['XYZ', 'XZY', 'YXZ', 'YZX', 'ZXY', 'ZYX'])
def test_every_rotation_order_gives_the_same_joints(tmp_path, order):
    rig = build_rig()
    want = world_heads(rig)
    path = tmp_path / ("rig_%s.bvh" % order)
    assert export(path, rotation_order=order) == {'FINISHED'}
    got, take = numpy_positions(str(path))
    got = got[:, [take['names'].index(n) for n in joint_names(rig)]]
    assert np.abs(got - want).max() / size(want) <= 1e-5
    assert all(c[-3:] == [a + "rotation" for a in order] for c in take['channels'])
    # The rig moves smoothly, so must every angle track (no wraps or gimbal-branch flips).
    rotation = [take['channel_start'][j] + k for j, c in enumerate(take['channels'])
                for k, name in enumerate(c) if name.endswith("rotation")]
    assert np.abs(np.diff(take["motion"][:, rotation], axis=0)).max() < 60.0  # a flip is ~180


@pytest.mark.parametrize("order", ['XYZ', 'XZY', 'YXZ', 'YZX', 'ZXY', 'ZYX'])
def test_euler_tracks_follow_through_gimbal_and_whole_turns(order):
    """Angles that sweep the middle one past 90 degrees and the others past 180 come back as
    they went in, not as the principal solution's jumps; each frame still gives its rotation."""
    from marionette.mocap import bvh_export
    t = np.linspace(0.0, 1.0, 200)[:, None]
    track = np.radians(np.hstack([200.0 * t, 30.0 + 120.0 * t, -250.0 * t]))
    R = np.broadcast_to(np.eye(3), (len(t), 3, 3)).copy()
    for k, axis in enumerate(order):
        a = track[:, k]
        c, s = np.cos(a), np.sin(a)
        m = np.zeros((len(t), 3, 3))
        i = 'XYZ'.index(axis)
        j, l = (i + 1) % 3, (i + 2) % 3
        m[:, i, i], m[:, j, j], m[:, l, l], m[:, l, j], m[:, j, l] = 1, c, c, s, -s
        R = R @ m
    principal = bvh_export.euler_angles(R, order)
    assert np.abs(np.diff(principal, axis=0)).max() > 1.0  # the principal solution jumps
    got = bvh_export.continuous(principal[:, None, :])[:, 0]
    assert np.abs(got - track).max() <= 1e-9


def test_native_order_keeps_what_an_import_recorded(tmp_path):
    rig = build_rig()
    rig.data.bones["spine"]["mocap_channels"] = ["Yrotation", "Xrotation", "Zrotation"]
    rig.data.bones["hips"]["mocap_channels"] = ["Xposition", "Yposition", "Zposition", "Xrotation", "Zrotation",
                                                "Yrotation"]
    want = world_heads(rig)
    path = tmp_path / "native.bvh"
    assert export(path, rotation_order='NATIVE') == {'FINISHED'}
    ch = channels_lines(str(path))
    assert ch["spine"] == ["Yrotation", "Xrotation", "Zrotation"]
    assert ch["hips"][3:] == ["Xrotation", "Zrotation", "Yrotation"]
    assert ch["neck"] == ["Zrotation", "Xrotation", "Yrotation"]  # nothing recorded: ZXY
    got = world_heads(blender_import(str(path)), names=joint_names(rig))
    assert np.abs(got - want).max() / size(want) <= 1e-4


def test_positions_all_keeps_bone_translation(tmp_path):
    rig = build_rig(translate_bone=True)
    want = world_heads(rig)
    path = tmp_path / "all.bvh"
    assert export(path, positions='ALL') == {'FINISHED'}
    assert all(len(c) == 6 for c in channels_lines(str(path)).values())
    got = world_heads(blender_import(str(path)), names=joint_names(rig))
    assert np.abs(got - want).max() / size(want) <= 1e-4
    mine, take = numpy_positions(str(path))
    assert np.abs(mine[:, [take['names'].index(n) for n in joint_names(rig)]] - want).max() / size(want) <= 1e-5
    # Root positions only (the default) cannot hold the sliding arm: the file is a different motion.
    root_only = tmp_path / "root.bvh"
    assert export(root_only) == {'FINISHED'}
    mine, take = numpy_positions(str(root_only))
    assert np.abs(mine[:, [take['names'].index(n) for n in joint_names(rig)]] - want).max() / size(want) > 1e-3


def test_frame_time_scale_range_and_current_frame(tmp_path, scene):
    rig = build_rig()
    scene.render.fps, scene.render.fps_base = 30, 1.001
    scene.frame_set(7)
    path = tmp_path / "scaled.bvh"
    assert export(path, frame_start=3, frame_end=12, scale=2.0) == {'FINISHED'}
    assert scene.frame_current == 7
    umask = os.umask(0)
    os.umask(umask)
    assert os.stat(path).st_mode & 0o777 == 0o666 & ~umask
    text = open(path).read()
    assert "Frames: 10\n" in text
    frame_time = float(text.split("Frame Time:")[1].split()[0])
    assert frame_time == scene.render.fps_base / scene.render.fps  # (fps_base is a float32: 1.00100004...)
    got, take = numpy_positions(str(path))
    want = world_heads(rig, frames=range(3, 13))
    got = got[:, [take['names'].index(n) for n in joint_names(rig)]]
    assert np.abs(got - 2.0 * want).max() / size(want) <= 2e-5


def test_frames_default_to_the_scene_range_and_the_operator_is_in_the_export_menu(tmp_path, scene):
    build_rig()
    scene.frame_start, scene.frame_end = 4, 15
    path = tmp_path / "range.bvh"
    assert bpy.ops.marionette.bvh_export(filepath=str(path)) == {'FINISHED'}
    assert "Frames: 12\n" in open(path).read()
    from marionette.mocap import bvh_export
    assert bvh_export._menu in bpy.types.TOPBAR_MT_file_export._dyn_ui_initialize()


def _no_new_files(folder, before):
    assert sorted(os.listdir(folder)) == before


def test_bad_input_writes_nothing(tmp_path, scene):
    folder = str(tmp_path)
    existing = tmp_path / "keep.bvh"
    existing.write_text("not touched")
    before = sorted(os.listdir(folder))
    # No armature: the operator is unavailable (poll) and says why.
    mesh = bpy.data.objects.new("empty", None)
    scene.collection.objects.link(mesh)
    bpy.context.view_layer.objects.active = mesh
    with pytest.raises(RuntimeError, match="Select an armature"):
        export(tmp_path / "none.bvh")
    _no_new_files(folder, before)
    # An armature with no bones, and one in Edit Mode.
    empty = bpy.data.objects.new("no bones", bpy.data.armatures.new("no bones"))
    scene.collection.objects.link(empty)
    bpy.context.view_layer.objects.active = empty
    with pytest.raises(RuntimeError, match="has no bones"):
        export(tmp_path / "nobones.bvh")
    rig = build_rig()
    bpy.ops.object.mode_set(mode='EDIT')
    with pytest.raises(RuntimeError, match="Leave Edit Mode"):
        export(tmp_path / "edit.bvh")
    bpy.ops.object.mode_set(mode='OBJECT')
    _no_new_files(folder, before)
    scene.frame_set(5)
    # An empty range, a folder that does not exist, a folder as the path.
    with pytest.raises(RuntimeError, match="empty frame range"):
        export(tmp_path / "empty.bvh", frame_start=10, frame_end=9)
    with pytest.raises(RuntimeError, match="cannot write"):
        export(tmp_path / "no" / "such" / "dir.bvh")
    with pytest.raises(RuntimeError, match="cannot write"):
        export(tmp_path)
    # A non-finite pose on one frame: nothing written, the existing file kept, no temporary left.
    rig.pose.bones["thigh"].location = (float("nan"), 0.0, 0.0)  # (not connected: its location counts)
    rig.pose.bones["thigh"].keyframe_insert("location", frame=12)
    with pytest.raises(RuntimeError, match="non-finite pose"):
        export(existing)
    _no_new_files(folder, before)
    assert existing.read_text() == "not touched"
    assert scene.frame_current == 5


def test_marionette_ik_is_baked_in(tmp_path, open_fixture):
    """A chain posed by Marionette's IK (its handler solves on every frame change) exports the
    solved pose, which Blender's importer reads back."""
    open_fixture("ik")
    obj = bpy.data.objects["test_chain10"]
    bpy.context.view_layer.objects.active = obj
    obj.data.bones.active = obj.data.bones[-1]
    assert bpy.ops.marionette.ik_add(target="target_chain10") == {'FINISHED'}
    frames = range(1, 21)
    want = world_heads(obj, frames=frames)
    assert np.abs(want - want[0]).max() > 0.1 * size(want)  # the IK moves the chain
    path = tmp_path / "ik.bvh"
    assert export(path, frame_start=1, frame_end=20) == {'FINISHED'}
    got = world_heads(blender_import(str(path)), frames=frames, names=joint_names(obj))
    assert np.abs(got - want).max() / size(want) <= 1e-4


def test_round_trip_through_marionettes_import_keeps_positions_and_native_orders(tmp_path, scene):
    """BVH (every rotation order) -> bvh_import -> bvh_export NATIVE: each joint keeps its channel
    order and the world joint positions are the original file's (float32 rig: 1e-5 of its size);
    importing the export again gives them once more."""
    import marionette.native as mn
    from mocap_export_common import TO_BLENDER, mg
    rng = np.random.default_rng(5)
    take = mg.random_take(rng, joints=12, frames=30)
    original = tmp_path / "original.bvh"
    mg.write_bvh(str(original), take)
    assert bpy.ops.marionette.bvh_import(filepath=str(original), rotation_mode='NATIVE', use_fps='FILE') == {'FINISHED'}
    rig = bpy.context.active_object
    want = mg.world_positions(take)
    exported = tmp_path / "exported.bvh"
    assert export(exported, frame_start=1, frame_end=30, rotation_order='NATIVE') == {'FINISHED'}
    back = mn.bvh_read(str(exported))
    index = [back['names'].index(n) for n in take['names']]
    for j, k in enumerate(index):
        assert [c for c in back['channels'][k] if c.endswith("rotation")] == \
            [c for c in take['channels'][j] if c.endswith("rotation")]
    got = mg.world_positions(back)[:, index]
    assert np.abs(got - want).max() / size(want) <= 1e-5
    assert abs(back['frame_time'] - take['frame_time']) <= 1e-6 * take['frame_time']
    # And again through the importer: the same joints in Blender's axes.
    assert bpy.ops.marionette.bvh_import(filepath=str(exported), use_fps='FILE') == {'FINISHED'}
    again = bpy.context.active_object
    assert again != rig
    heads = world_heads(again, frames=range(1, 31), names=take['names'])
    assert np.abs(heads - want @ TO_BLENDER.T).max() / size(want) <= 1e-5
