"""Writing solved joint rotations to pose bones, each in its own rotation_mode.

The native angles are Euler 'YZX' relative to rest, exactly the rotation part of
pose_bone.matrix_basis, so only the representation changes: quaternions keep the
hemisphere of the bone's current value, axis-angle comes from the quaternion in
float64, and Euler angles are mathutils' compatible Euler of the same rotation (the
branch nearest the current value), so consecutive frames key smoothly.
All bones are read and written at once (foreach_get/foreach_set), then the
armature is tagged as an RNA write would.
"""
import numpy as np
from mathutils import Euler

FIELDS = (("rotation_quaternion", 4), ("rotation_euler", 3), ("rotation_axis_angle", 4))
ROTATION_PROPERTY = {'QUATERNION': "rotation_quaternion", 'AXIS_ANGLE': "rotation_axis_angle"}


def rotation_property(pose_bone):
    """The data path of the rotation the bone's rotation_mode uses."""
    return ROTATION_PROPERTY.get(pose_bone.rotation_mode, "rotation_euler")


def read(obj):
    """[quaternions (B, 4), eulers (B, 3), axis-angles (B, 4)] of every pose bone, float32."""
    n, out = len(obj.pose.bones), []
    for name, width in FIELDS:
        buf = np.empty(n * width, np.float32)
        obj.pose.bones.foreach_get(name, buf)
        out.append(buf.reshape(n, width))
    return out


def axis_angle(quaternions):
    """(N, 4) (angle, x, y, z) of (N, 4) unit quaternions (w, x, y, z), in float64: mathutils'
    float32 acos(w) would lose half the digits of small angles. Zero turns get axis +Y."""
    q = np.asarray(quaternions, dtype=np.float64)
    s = np.linalg.norm(q[:, 1:], axis=1)
    out = np.empty_like(q)
    out[:, 0] = 2.0 * np.arctan2(s, q[:, 0])
    safe = np.where(s > 0, s, 1.0)[:, None]
    out[:, 1:] = np.where(s[:, None] > 0, q[:, 1:] / safe, (0.0, 1.0, 0.0))
    return out


def write(obj, indices, angles, quaternions):
    """Set the rotations of pose bones `indices` (into obj.pose.bones) to joint angles
    (N, 3) ('YZX' Euler) = quaternions (N, 4); returns what stored() compares with."""
    arrays = read(obj)
    quat, euler, aa = (a.copy() for a in arrays)
    pose_bones = obj.pose.bones
    modes = [pose_bones[i].rotation_mode for i in indices]
    idx = np.asarray(indices)
    q = np.asarray(quaternions, dtype=np.float64)
    is_q = np.array([m == 'QUATERNION' for m in modes])
    if is_q.any():
        i, qq = idx[is_q], q[is_q]
        flip = (qq * quat[i]).sum(axis=1) < 0  # keep the current hemisphere
        quat[i] = np.where(flip[:, None], -qq, qq)
    is_aa = np.array([m == 'AXIS_ANGLE' for m in modes])
    if is_aa.any():
        aa[idx[is_aa]] = axis_angle(q[is_aa])
    for j, mode in enumerate(modes):
        if mode not in ROTATION_PROPERTY:
            i = indices[j]
            euler[i] = Euler(angles[j], 'YZX').to_matrix().to_euler(mode, Euler(euler[i]))
    changed = False
    for (name, _), old, new in zip(FIELDS, arrays, (quat, euler, aa)):
        if not np.array_equal(old, new):
            pose_bones.foreach_set(name, new.ravel())
            changed = True
    if changed:
        obj.update_tag(refresh={'DATA'})
    return [a[idx] for a in (quat, euler, aa)]  # as stored: foreach_set keeps float32 exactly


def stored(obj, indices):
    """The bones' rotation values, to see later whether they still hold them. (A new
    rotation_mode converts the values, so it shows as well.)"""
    return [a[indices] for a in read(obj)]


def matches(obj, indices, values):
    """Whether the bones still hold what write() stored (not keyed over, undone or edited)."""
    return all(np.array_equal(a, b) for a, b in zip(stored(obj, indices), values))
