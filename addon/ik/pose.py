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


def read(obj, fields=(0, 1, 2)):
    """[quaternions (B, 4), eulers (B, 3), axis-angles (B, 4)] of every pose bone, float32
    (None for the FIELDS not asked for)."""
    n, out = len(obj.pose.bones), [None, None, None]
    for f in fields:
        name, width = FIELDS[f]
        buf = np.empty(n * width, np.float32)
        obj.pose.bones.foreach_get(name, buf)
        out[f] = buf.reshape(n, width)
    return out


def _modes(obj, indices):
    # Iterating is linear; pose.bones[i] walks the bone list from the start every time.
    every = [pb.rotation_mode for pb in obj.pose.bones]
    return tuple(every[i] for i in indices)


def _fields(modes):
    return tuple(sorted({0 if m == 'QUATERNION' else 2 if m == 'AXIS_ANGLE' else 1 for m in modes}))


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
    (N, 3) ('YZX' Euler) = quaternions (N, 4); returns what matches() compares with."""
    pose_bones = obj.pose.bones
    modes = _modes(obj, indices)
    fields = _fields(modes)
    old = read(obj, fields)
    new = [None if a is None else a.copy() for a in old]
    quat, euler, aa = new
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
    for f in fields:
        if not np.array_equal(old[f], new[f]):
            pose_bones.foreach_set(FIELDS[f][0], new[f].ravel())
            changed = True
    if changed:
        obj.update_tag(refresh={'DATA'})
    # As stored: foreach_set keeps float32 exactly.
    return modes, fields, [new[f][idx] for f in fields]


def matches(obj, indices, stored):
    """Whether the bones still hold what write() stored (not keyed over, undone or edited)."""
    modes, fields, values = stored
    if _modes(obj, indices) != modes:
        return False
    now = read(obj, fields)
    return all(np.array_equal(now[f][indices], v) for f, v in zip(fields, values))
