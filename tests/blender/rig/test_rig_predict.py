"""rig_predict: the world matrices and poses Blender's evaluation of a frame will give,
computed before it evaluates; checked against Blender's own evaluation of random
animated objects and rigs, and declining on everything it does not model."""
import math

import bpy
import numpy as np
import pytest

from conftest import make_active

from marionette import rig_predict

MODES = ('XYZ', 'XZY', 'YXZ', 'YZX', 'ZXY', 'ZYX', 'QUATERNION', 'AXIS_ANGLE')
FRAMES = (1, 13.0, 7.5, 30, 2, 22.25)  # out of order, with subframes


def _close(predicted, blender, what):
    blender = np.array(blender)
    scale = max(1.0, np.abs(blender).max())
    assert np.abs(predicted - blender).max() <= 2e-6 * scale, "%s: off by %g" % (what, np.abs(predicted - blender).max())


def _set_frame(scene, f):
    scene.frame_set(int(math.floor(f)), subframe=f - math.floor(f))


def _key_channels(owner, rng, prefix="", delta=True):
    """Random keys on owner's location, rotation (of its mode) and scale, and deltas."""
    mode = owner.rotation_mode
    rot = {"QUATERNION": "rotation_quaternion", "AXIS_ANGLE": "rotation_axis_angle"}.get(mode, "rotation_euler")
    paths = ["location", rot, "scale"] + (["delta_location", "delta_scale",
                                           "delta_rotation_quaternion" if mode == 'QUATERNION'
                                           else "delta_rotation_euler"] if delta else [])
    for f in (1, 11, 24, 31):
        for path in paths:
            n = len(getattr(owner, path))
            if "scale" in path:
                value = rng.uniform(0.6, 1.5, n)
            elif "quaternion" in path or path == "rotation_axis_angle":
                value = rng.normal(size=n)  # (Blender normalises quaternions and axes)
            else:
                value = rng.uniform(-1.2, 1.2, n)
            setattr(owner, path, value.tolist())
            owner.keyframe_insert(path, frame=f) if not prefix else \
                owner.id_data.keyframe_insert('%s.%s' % (prefix, path), frame=f)


def _empty(name, rng, mode, parent=None):
    e = bpy.data.objects.new(name, None)
    bpy.context.scene.collection.objects.link(e)
    e.rotation_mode = mode
    if parent is not None:
        e.parent = parent
        e.matrix_parent_inverse = bpy.context.scene.objects[parent.name].matrix_world.inverted()
    _key_channels(e, rng)
    return e


def _armature(name, rng, bones=6):
    arm = bpy.data.objects.new(name, bpy.data.armatures.new(name))
    bpy.context.scene.collection.objects.link(arm)
    make_active(arm)
    bpy.ops.object.mode_set(mode='EDIT')
    made = []
    for i in range(bones):
        b = arm.data.edit_bones.new("b%d" % i)
        b.head = rng.uniform(-1, 1, 3).tolist()
        b.tail = (np.array(b.head) + rng.uniform(0.3, 1.0, 3)).tolist()
        b.roll = float(rng.uniform(-3, 3))
        if made:
            b.parent = made[int(rng.integers(len(made)))]
        made.append(b)
    bpy.ops.object.mode_set(mode='OBJECT')
    for i, pb in enumerate(arm.pose.bones):
        pb.rotation_mode = MODES[i % len(MODES)]
        _key_channels(pb, rng, prefix='pose.bones["%s"]' % pb.name, delta=False)
    return arm


def test_world_matrices_are_blenders(rng):
    scene = bpy.context.scene
    objs = []
    for i, mode in enumerate(MODES):
        parent = objs[int(rng.integers(len(objs)))] if objs and i % 2 else None
        objs.append(_empty("e%d" % i, rng, mode, parent))
    static = bpy.data.objects.new("static", None)  # unanimated, parented to an animated one
    scene.collection.objects.link(static)
    static.parent, static.location, static.rotation_euler = objs[3], (0.3, -1, 2), (0.4, 0.1, -0.7)
    objs.append(static)
    for f in FRAMES:
        predicted = {o.name: rig_predict.world(o, f) for o in objs}  # before Blender evaluates f
        _set_frame(scene, f)
        graph = bpy.context.evaluated_depsgraph_get()
        for o in objs:
            _close(predicted[o.name], o.evaluated_get(graph).matrix_world, "%s at %g" % (o.name, f))


def test_poses_are_blenders(rng):
    scene = bpy.context.scene
    mover = _empty("mover", rng, 'YZX')
    arms = [_armature("rig%d" % i, rng) for i in range(3)]
    arms[1].parent = mover
    for f in FRAMES:
        predicted = [(rig_predict.pose(a, f), rig_predict.world(a, f)) for a in arms]
        _set_frame(scene, f)
        graph = bpy.context.evaluated_depsgraph_get()
        for a, (pose, world) in zip(arms, predicted):
            a_e = a.evaluated_get(graph)
            _close(world, a_e.matrix_world, "%s at %g" % (a.name, f))
            for pb in a_e.pose.bones:
                _close(pose[pb.name], pb.matrix, "%s %s at %g" % (a.name, pb.name, f))
    assert set(rig_predict.pose(arms[0], 3, ["b0"])) == {"b0"}  # a root alone: no other bone


def test_poses_follow_edit_mode_changes(rng):
    """The rests are cached per armature: moving, reparenting or renaming bones in Edit Mode
    after a prediction must show in the next one."""
    scene = bpy.context.scene
    arm = _armature("edited", rng)

    def check(f):
        predicted = rig_predict.pose(arm, f, None, {})
        _set_frame(scene, f)
        evaluated = arm.evaluated_get(bpy.context.evaluated_depsgraph_get())
        assert set(predicted) == {pb.name for pb in evaluated.pose.bones}
        for pb in evaluated.pose.bones:
            _close(predicted[pb.name], pb.matrix, "%s at %g" % (pb.name, f))

    check(7.5)
    make_active(arm)
    for edit in range(3):
        bpy.ops.object.mode_set(mode='EDIT')
        bones = arm.data.edit_bones
        if edit == 0:  # move a parent bone's rest
            bones["b0"].head = (np.array(bones["b0"].head) + (0.4, -0.2, 0.3)).tolist()
        elif edit == 1:  # reparent, rests unchanged
            bones["b5"].parent = bones["b1"] if bones["b5"].parent != bones["b1"] else bones["b2"]
        else:  # rename (the action's paths follow the bone)
            bones["b3"].name = "renamed"
        bpy.ops.object.mode_set(mode='OBJECT')
        check(13.0 + edit)


def _declines(fn, *args):
    with pytest.raises(rig_predict.Decline):
        fn(*args)


def test_declines_what_it_does_not_model(rng):
    e = _empty("e", rng, 'XYZ')
    rig_predict.world(e, 3)
    c = e.constraints.new('COPY_LOCATION')
    _declines(rig_predict.world, e, 3)
    e.constraints.remove(c)
    fc = e.driver_add("location", 2)
    fc.driver.expression = "1.0"
    _declines(rig_predict.world, e, 3)
    e.driver_remove("location", 2)
    rig_predict.world(e, 3)
    e.animation_data.action_blend_type = 'ADD'
    _declines(rig_predict.world, e, 3)
    e.animation_data.action_blend_type = 'REPLACE'
    track = e.animation_data.nla_tracks.new()
    _declines(rig_predict.world, e, 3)
    e.animation_data.nla_tracks.remove(track)
    child = _empty("child", rng, 'XYZ', parent=e)
    rig_predict.world(child, 3)
    e.constraints.new('COPY_ROTATION')
    _declines(rig_predict.world, child, 3)  # a parent that can't be predicted

    arm = _armature("rig", rng)
    rig_predict.pose(arm, 3)
    leaf = arm.pose.bones[-1]
    bone = leaf.bone
    for attr, value, back in (("inherit_scale", 'NONE', 'FULL'), ("use_inherit_rotation", False, True),
                              ("use_local_location", False, True), ("use_relative_parent", True, False),
                              ("bbone_segments", 3, 1)):
        setattr(bone, attr, value)
        _declines(rig_predict.pose, arm, 3)
        setattr(bone, attr, back)
    rig_predict.pose(arm, 3)
    c = leaf.constraints.new('COPY_ROTATION')
    _declines(rig_predict.pose, arm, 3)
    leaf.constraints.remove(c)
    arm.data.pose_position = 'REST'
    _declines(rig_predict.pose, arm, 3)
    arm.data.pose_position = 'POSE'
    fc = arm.driver_add('pose.bones["%s"].location' % leaf.name, 0)
    fc.driver.expression = "0.5"
    _declines(rig_predict.pose, arm, 3)
    arm.driver_remove('pose.bones["%s"].location' % leaf.name, 0)
    rig_predict.pose(arm, 3)
    glued = _empty("glued", rng, 'XYZ')
    glued.parent, glued.parent_type, glued.parent_bone = arm, 'BONE', leaf.name
    _declines(rig_predict.world, glued, 3)
