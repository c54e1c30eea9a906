"""Writing solved joint rotations to pose bones, each in its own rotation_mode.

The native angles are Euler 'YZX' relative to rest, exactly the rotation part of
pose_bone.matrix_basis, so only the representation changes: quaternions keep the
hemisphere of the bone's current value and Euler angles the branch nearest to it
(compatible Euler), so consecutive frames key smoothly.
"""
import math

from mathutils import Euler, Quaternion

ROTATION_PROPERTY = {'QUATERNION': "rotation_quaternion", 'AXIS_ANGLE': "rotation_axis_angle"}


def rotation_property(pose_bone):
    """The data path of the rotation the bone's rotation_mode uses."""
    return ROTATION_PROPERTY.get(pose_bone.rotation_mode, "rotation_euler")


def current(pose_bone):
    """The bone's rotation value in its rotation_mode, as a tuple."""
    return tuple(getattr(pose_bone, rotation_property(pose_bone)))


def value(pose_bone, angles, quaternion):
    """The rotation_mode value of joint angles (x, y, z) ('YZX' Euler) / quaternion (w, x, y, z)."""
    mode = pose_bone.rotation_mode
    if mode == 'QUATERNION':
        q = Quaternion(quaternion)
        if q.dot(pose_bone.rotation_quaternion) < 0:
            q.negate()
        return tuple(q)
    if mode == 'AXIS_ANGLE':
        # In float64: mathutils' float32 acos(w) loses half the digits of small angles.
        w, x, y, z = (float(c) for c in quaternion)
        s = math.sqrt(x * x + y * y + z * z)
        if s == 0.0:
            return (0.0, 0.0, 1.0, 0.0)
        return (2.0 * math.atan2(s, w), x / s, y / s, z / s)
    return tuple(Euler(angles, 'YZX').to_matrix().to_euler(mode, pose_bone.rotation_euler))


def write(pose_bones, angles, quaternions):
    """Set each bone's rotation; returns the values as stored (float32), to compare later."""
    stored = []
    for pb, a, q in zip(pose_bones, angles, quaternions):
        prop = rotation_property(pb)
        new = value(pb, a, q)
        if current(pb) != new:
            setattr(pb, prop, new)
        stored.append((pb.rotation_mode, current(pb)))
    return stored


def matches(pose_bones, stored):
    """Whether the bones still hold what write() stored (not keyed over, undone or edited)."""
    return all((pb.rotation_mode, current(pb)) == s for pb, s in zip(pose_bones, stored))
