"""Rigs and dense actions for the keyframe reduction suite, made in Python, and Blender's own
measurement of joint positions (frame_set, then the pose bones' heads and tails)."""
import bpy
import numpy as np
from mathutils import Matrix, Vector

MODES = ('QUATERNION', 'XYZ', 'ZXY', 'AXIS_ANGLE', 'YXZ')


def armature(name="mocap", chains=4, chain_length=5, bone=0.35, location=(0.5, -1.0, 0.2)):
    """A hips bone and `chains` chains of `chain_length` bones fanning out of it
    (1 + chains * chain_length bones), made active; rotation modes cycle through MODES."""
    data = bpy.data.armatures.new(name)
    arm = bpy.data.objects.new(name, data)
    bpy.context.scene.collection.objects.link(arm)
    arm.matrix_world = Matrix.Translation(location) @ Matrix.Rotation(0.3, 4, 'Z') @ Matrix.Scale(1.2, 4)
    for o in bpy.context.selected_objects:
        o.select_set(False)
    bpy.context.view_layer.objects.active = arm
    arm.select_set(True)
    bpy.ops.object.mode_set(mode='EDIT')
    hips = data.edit_bones.new("hips")
    hips.head, hips.tail = (0, 0, 1), (0, 0, 1.2)
    for c in range(chains):
        a = 2 * np.pi * c / chains
        d = Vector((np.cos(a), np.sin(a), -0.4 if c % 2 else 0.6)).normalized()
        parent, head = hips, Vector((0, 0, 1.1)) + 0.1 * d
        for k in range(chain_length):
            b = data.edit_bones.new("c%d_%d" % (c, k))
            b.head, b.tail = head, head + d * bone
            b.roll = 0.2 * k + c
            b.parent = parent
            b.use_connect = k > 0
            parent, head = b, b.tail
            d = (d + Vector((0.15, -0.1, 0.05 * c))).normalized()
    bpy.ops.object.mode_set(mode='OBJECT')
    for i, pb in enumerate(arm.pose.bones):
        pb.rotation_mode = MODES[i % len(MODES)]
    return arm


def smooth(rng, frames, amplitude, periods=(120, 400), terms=3):
    """A smooth random signal: a sum of `terms` sines with periods in `periods` frames."""
    y = np.zeros(len(frames))
    for _ in range(terms):
        w = 2 * np.pi / rng.uniform(*periods)
        y += amplitude / terms * np.sin(w * frames + rng.uniform(0, 2 * np.pi))
    return y


def rotation_values(mode, rotvec):
    """(F, size) channel values in `mode` for rotation vectors rotvec (F, 3) (small angles)."""
    if mode in ('XYZ', 'XZY', 'YXZ', 'YZX', 'ZXY', 'ZYX'):
        return rotvec
    angle = np.linalg.norm(rotvec, axis=1)
    axis = rotvec / np.maximum(angle, 1e-12)[:, None]
    if mode == 'AXIS_ANGLE':
        return np.column_stack([angle, axis])
    return np.column_stack([np.cos(angle / 2), axis * np.sin(angle / 2)[:, None]])


def key_dense(action, path, index, frames, values, group):
    fc = action.fcurves.new(path, index=index, action_group=group)
    fc.keyframe_points.add(len(frames))
    fc.keyframe_points.foreach_set("co", np.column_stack([frames, values]).astype(np.float32).ravel())
    fc.update()
    return fc


def dense_action(arm, frames, rng, rotvec_of=None, name="take", scale_bone=3):
    """A dense action (a key on every frame of every channel) of smooth random motion:
    rotation vectors per bone (rotvec_of(j, frames) -> (F, 3) overrides), root location,
    and scale on bone `scale_bone`. Assigned to arm; returns it."""
    frames = np.asarray(frames, dtype=np.float64)
    action = bpy.data.actions.new(name)
    for j, pb in enumerate(arm.pose.bones):
        prefix = 'pose.bones["%s"].' % pb.name
        if rotvec_of is not None and rotvec_of(j, frames) is not None:
            rv = rotvec_of(j, frames)
        else:
            base = rng.normal(size=3)
            base *= 0.9 / np.linalg.norm(base)  # away from 0, so an axis-angle's axis turns smoothly
            rv = base + np.column_stack([smooth(rng, frames, 0.3) for _ in range(3)])
        path = {'QUATERNION': "rotation_quaternion", 'AXIS_ANGLE': "rotation_axis_angle"}.get(pb.rotation_mode,
                                                                                              "rotation_euler")
        values = rotation_values(pb.rotation_mode, rv)
        for i in range(values.shape[1]):
            key_dense(action, prefix + path, i, frames, values[:, i], pb.name)
        if j == 0:
            for i in range(3):
                key_dense(action, prefix + "location", i, frames, smooth(rng, frames, 1.0, (200, 600)), pb.name)
        if j == scale_bone:
            for i in range(3):
                key_dense(action, prefix + "scale", i, frames, 1 + smooth(rng, frames, 0.2), pb.name)
    arm.animation_data_create()
    arm.animation_data.action = action
    return action


def blender_joints(arm, action, frames):
    """(F, 2J, 3) world heads then tails of arm's bones on every frame, with `action`
    assigned, as Blender evaluates them (frame_set). Restores the assigned action."""
    scene, old = bpy.context.scene, arm.animation_data.action
    arm.animation_data.action = action
    out = np.empty((len(frames), 2 * len(arm.pose.bones), 3))
    try:
        for f, frame in enumerate(frames):
            scene.frame_set(int(frame))
            m = arm.matrix_world
            out[f] = [tuple(m @ pb.head) for pb in arm.pose.bones] + [tuple(m @ pb.tail) for pb in arm.pose.bones]
    finally:
        arm.animation_data.action = old
    return out


def key_snapshot(action):
    """Every key's fields of every F-curve, for a bit-for-bit comparison."""
    snap = {}
    for fc in action.fcurves:
        n = len(fc.keyframe_points)
        for name in ("co", "handle_left", "handle_right"):
            a = np.empty(2 * n, dtype=np.float32)
            fc.keyframe_points.foreach_get(name, a)
            snap[(fc.data_path, fc.array_index, name)] = a
        a = np.empty(n, dtype=np.int32)
        fc.keyframe_points.foreach_get("interpolation", a)
        snap[(fc.data_path, fc.array_index, "interpolation")] = a
        # foreach_get skips handle types in Blender 3.4: read them key by key
        snap[(fc.data_path, fc.array_index, "handle_types")] = np.array(
            [(k.handle_left_type, k.handle_right_type) for k in fc.keyframe_points])
    return snap
