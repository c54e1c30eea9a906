"""Helpers of the mocap_export suite: a hand-built rig whose motion comes from keys, bone rolls,
a Copy Rotation constraint and a driver; its world joint positions as Blender evaluates them;
Blender's own BVH importer (its 'rU' open patched for Python 3.11) as the oracle."""
import math
import re

import bpy
import numpy as np

from mocap_testing import TO_BLENDER, blender_import, mg, size  # noqa: F401  (shared by the mocap suites)
from mocap_testing import clear_scene as _clear_scene

FRAMES = range(1, 25)


def clear_scene():
    _clear_scene(FRAMES)


def _key(pose_bone, prop, frame, value):
    setattr(pose_bone, prop, value)
    pose_bone.keyframe_insert(prop, frame=frame)


def build_rig(translate_bone=False):
    """An armature object (moving, turned, scaled 1.5) with rolled bones: hips > spine > neck,
    spine > upper arm.L > forearm.L (driven) > hand.L (Copy Rotation of an animated empty),
    hips > thigh > shin. translate_bone: the non-connected upper arm also slides (location keys)."""
    scene = bpy.context.scene
    arm = bpy.data.armatures.new("rig")
    obj = bpy.data.objects.new("rig", arm)
    scene.collection.objects.link(obj)
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    obj.rotation_euler = (0.1, 0.2, 0.3)
    obj.scale = (1.5, 1.5, 1.5)
    bpy.ops.object.mode_set(mode='EDIT')

    def bone(name, head, tail, roll, parent=None, connect=False):
        b = arm.edit_bones.new(name)
        b.head, b.tail, b.roll = head, tail, roll
        if parent:
            b.parent = arm.edit_bones[parent]
            b.use_connect = connect

    bone("hips", (0, 0, 1), (0, 0.1, 1.4), 0.5)
    bone("spine", (0, 0.1, 1.4), (0.05, 0, 2.0), -0.7, "hips", True)
    bone("neck", (0.05, 0, 2.0), (0.05, -0.05, 2.3), 2.0, "spine", True)
    bone("upper arm.L", (0.25, 0, 1.9), (0.7, 0.05, 1.8), 1.1, "spine")
    bone("forearm.L", (0.7, 0.05, 1.8), (1.1, -0.1, 1.75), -2.2, "upper arm.L", True)
    bone("hand.L", (1.1, -0.1, 1.75), (1.25, -0.1, 1.7), 0.4, "forearm.L", True)
    bone("thigh", (0.2, 0, 1.0), (0.25, 0.05, 0.5), 1.2, "hips")
    bone("shin", (0.25, 0.05, 0.5), (0.2, -0.05, 0.05), -0.3, "thigh", True)
    bpy.ops.object.mode_set(mode='OBJECT')

    target = bpy.data.objects.new("target", None)
    scene.collection.objects.link(target)
    pb = obj.pose.bones
    pb["spine"].rotation_mode = 'XYZ'
    pb["neck"].rotation_mode = 'ZXY'
    pb["forearm.L"].rotation_mode = 'XYZ'
    for f in (1, 9, 17, 24):
        s = f / 24.0
        obj.location = (0.5 + s, -0.3 + 0.2 * math.sin(f), 0.2)
        obj.keyframe_insert("location", frame=f)
        _key(pb["hips"], "location", f, (0.1 * s, 0.05 * math.cos(f), 0.05 * math.sin(f)))
        _key(pb["hips"], "rotation_quaternion", f, (1, 0.2 * math.sin(f), 0.1 * s, -0.3 * math.cos(f)))
        _key(pb["spine"], "rotation_euler", f, (0.3 * math.sin(f), 0.2, -0.4 * math.cos(f)))
        _key(pb["neck"], "rotation_euler", f, (0.5 * s, -0.3 * math.sin(f), 0.2))
        _key(pb["upper arm.L"], "rotation_quaternion", f, (1, -0.4 * s, 0.3 * math.sin(f), 0.6))
        _key(pb["thigh"], "rotation_quaternion", f, (1, 0.3 * math.sin(f), 0.1, 0.2))
        _key(pb["shin"], "rotation_quaternion", f, (1, -0.5, 0.2 * math.cos(f), 0))
        if translate_bone:
            _key(pb["upper arm.L"], "location", f, (0.05 * math.sin(f), 0.1 * s, -0.04))
        target.rotation_euler = (0.4 * math.sin(f), 0.7 * s, -0.2)
        target.keyframe_insert("rotation_euler", frame=f)
    # A driver (a simple expression, no Python needed) bends the forearm.
    fc = pb["forearm.L"].driver_add("rotation_euler", 0)
    fc.driver.type = 'SCRIPTED'
    fc.driver.expression = "sin(frame / 5) * 0.8"
    constraint = pb["hand.L"].constraints.new('COPY_ROTATION')
    constraint.target = target
    bpy.context.view_layer.objects.active = obj
    return obj


def joint_names(obj):
    return [re.sub(r"\s+", "_", b.name) for b in obj.data.bones]


def world_heads(obj, frames=FRAMES, names=None):
    """(F, B, 3) world positions of the pose bones' heads (armature order, or `names`)."""
    bones = [obj.pose.bones[n] for n in names] if names else list(obj.pose.bones)
    out = []
    for f in frames:
        bpy.context.scene.frame_set(f)
        m = np.array(obj.matrix_world)
        out.append([m[:3, :3] @ np.array(b.head) + m[:3, 3] for b in bones])
    return np.array(out)


def numpy_positions(path):
    """mn.bvh_read's take through the generator's numpy FK, in Blender's axes: (F, J, 3), names."""
    import marionette.native as mn
    take = mn.bvh_read(path)
    return mg.world_positions(take) @ TO_BLENDER.T, take


def channels_lines(path):
    """{joint: [channels]} as the file lists them."""
    out, name = {}, None
    for line in open(path):
        words = line.split()
        if words and words[0] in ("ROOT", "JOINT"):
            name = words[1]
        elif words and words[0] == "CHANNELS":
            out[name] = words[2:]
    return out
