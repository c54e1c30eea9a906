"""A take (native/include/marionette/mocap/take.h, as the readers' dict) as a Blender armature
object with one action. Shared by the BVH and ASF/AMC importers and the retarget batch path.

Axes: the take's (x, y, z) (Y up) become Blender's (x, -z, y) (Z up), the change A below, as
Blender's BVH importer does with its default axes (forward -Z, up Y). Rest: a bone per joint,
head at the joint, tail at its End Site, its one child, or the mean of its children (as
Blender's importer). Roll: the bone frame nearest the joint's own frame A*C_j (C_j the ASF
axis, identity for BVH): Z along A*C_j's Z seen across the bone (A*C_j's X crossed with the
bone when that Z runs along it). For BVH files this points every Z at the take's +Z (Blender's
-Y, the actor's front), so a spine bone's local axes are the file's and its Euler keys read
like the file's channels.

Pose: take.h gives each joint's rotation Q_j = C_j R_j C_j^-1 about its joint in its parent's
frame; in a bone's own rest frame B_j (the 3x3 of bone.matrix_local) that is
    L_j = B_j^-1 (A Q_j A^-1) B_j
and a joint with position channels moves by B_j^-1 A (t_j - OFFSET_j) from its rest head
(take.h: the channels replace the OFFSET). Both are computed for all frames at once in numpy.
"""
import bpy
import numpy as np

from .. import native
from ..util import Progress

# The take's axes to Blender's: (x, y, z) -> (x, -z, y), a quarter turn about X.
AXES = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
_AXES_Q = np.array([np.sqrt(0.5), np.sqrt(0.5), 0.0, 0.0])  # AXES as (w, x, y, z)

EULER_ORDERS = ('XYZ', 'XZY', 'YXZ', 'YZX', 'ZXY', 'ZYX')
ROTATION_MODES = (
    ('QUATERNION', "Quaternion", "Quaternion keys, sign-continuous from frame to frame"),
    ('NATIVE', "Native", "Each joint's own channel order as its Euler order (BVH ZXY channels, "
                         "R = Rz Rx Ry, are Blender's YXZ)"),
    *((o, o + " Euler", "Euler keys in Blender's %s order, unwrapped" % o) for o in EULER_ORDERS),
    ('AXIS_ANGLE', "Axis Angle", "Axis-angle keys, axis kept on one side, angle unwrapped"),
)
USE_FPS = (
    ('SCENE', "Scene", "Resample the motion at the scene's frame rate (slerp rotations, lerp positions)"),
    ('FILE', "File", "Set the scene's frame rate from the file's Frame Time and key every frame"),
)
_LINEAR = 1  # Keyframe.interpolation's enum value for 'LINEAR' (CONSTANT 0, LINEAR 1, BEZIER 2)
# Blender's rotation orders as (i, j, k, parity), from BLI's RotOrderInfo (math_rotation.c).
_ORDER_INFO = {'XYZ': (0, 1, 2, 0), 'XZY': (0, 2, 1, 1), 'YXZ': (1, 0, 2, 1),
               'YZX': (1, 2, 0, 0), 'ZXY': (2, 0, 1, 0), 'ZYX': (2, 1, 0, 1)}


# ---------------------------------------------------------------- quaternions, vectorised

def quat_multiply(a, b):
    """Hamilton products of (..., 4) (w, x, y, z) arrays, broadcast."""
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack((aw * bw - ax * bx - ay * by - az * bz,
                     aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw), axis=-1)


def quat_conjugate(q):
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def quat_to_matrix(q):
    """(..., 4) unit quaternions to (..., 3, 3) rotation matrices (column vectors)."""
    w, x, y, z = np.moveaxis(q, -1, 0)
    return np.stack((
        np.stack((1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)), -1),
        np.stack((2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)), -1),
        np.stack((2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)), -1)), -2)


def matrix_to_quat(m):
    """(..., 3, 3) rotations to (..., 4) unit quaternions, w >= 0 (Shepperd's method: built from
    the largest of the trace and the diagonal, so nothing divides by a small number)."""
    m = np.asarray(m, dtype=np.float64)
    d = np.stack((m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]), -1)
    tr = d.sum(-1)
    k = np.argmax(np.concatenate((tr[..., None], d), -1), axis=-1)
    s21, s02, s10 = m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]
    a01, a02, a12 = m[..., 0, 1] + m[..., 1, 0], m[..., 0, 2] + m[..., 2, 0], m[..., 1, 2] + m[..., 2, 1]
    candidates = np.stack((np.stack((1 + tr, s21, s02, s10), -1),
                           np.stack((s21, 1 + 2 * d[..., 0] - tr, a01, a02), -1),
                           np.stack((s02, a01, 1 + 2 * d[..., 1] - tr, a12), -1),
                           np.stack((s10, a02, a12, 1 + 2 * d[..., 2] - tr), -1)), -2)
    q = np.take_along_axis(candidates, k[..., None, None], axis=-2)[..., 0, :]
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    return q * np.where(q[..., :1] < 0, -1.0, 1.0)


def quat_continuous(q):
    """(F, ..., 4) with each frame's sign chosen nearest the previous (first frame w >= 0)."""
    q = q * np.where(q[:1, ..., :1] < 0, -1.0, 1.0)
    flip = np.where(np.sum(q[1:] * q[:-1], axis=-1, keepdims=True) < 0, -1.0, 1.0)
    return np.concatenate((q[:1], q[1:] * np.cumprod(flip, axis=0)), axis=0)


def slerp(q0, q1, u):
    """Spherical interpolation of (..., 4) unit quaternions by u (...,), shortest arc."""
    d = np.sum(q0 * q1, axis=-1)
    q1 = q1 * np.where(d < 0, -1.0, 1.0)[..., None]
    theta = np.arccos(np.clip(np.abs(d), -1.0, 1.0))
    s = np.sin(theta)
    small = s < 1e-9
    safe = np.where(small, 1.0, s)
    w0 = np.where(small, 1.0 - u, np.sin((1.0 - u) * theta) / safe)
    w1 = np.where(small, u, np.sin(u * theta) / safe)
    q = w0[..., None] * q0 + w1[..., None] * q1
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


# ---------------------------------------------------------------- Euler and axis-angle keys

def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def _matrix_entry(q, row, col):
    """Entry (row, col) of the rotation matrices of (..., 4) unit quaternions, alone."""
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    v = (x, y, z)
    if row == col:
        a, b = [v[k] for k in range(3) if k != row]
        return 1.0 - 2.0 * (a * a + b * b)
    sign = 1.0 if (col - row) % 3 == 1 else -1.0  # (0,1), (1,2), (2,0): minus w*v[k]
    k = 3 - row - col
    return 2.0 * (v[row] * v[col] - sign * w * v[k])


def euler_compatible(q, order):
    """(F, ..., 4) unit quaternions as (F, ..., 3) Blender Euler angles (x, y, z) in `order`,
    each frame the decomposition nearest the previous one and unwrapped, as mathutils'
    to_euler(order, previous) run frame by frame (the first frame nearest zero).
    Of a matrix's two decompositions (mat3_normalized_to_eulO2) e2 is e1 turned
    (a+pi, pi-b, c+pi), so which is nearer the previous frame's choice does not depend on
    that choice: one cumulative parity per frame decides, with no Python loop."""
    i, j, k, parity = _ORDER_INFO[order]

    def mat(a, b):  # Blender's mat[a][b]: column a, row b
        return _matrix_entry(q, b, a)
    cy = np.hypot(mat(i, i), mat(i, j))
    e1 = np.empty(q.shape[:-1] + (3,))
    e1[..., i] = np.arctan2(mat(j, k), mat(k, k))
    e1[..., j] = np.arctan2(-mat(i, k), cy)
    e1[..., k] = np.arctan2(mat(i, j), mat(i, i))
    locked = cy < 1e-12  # gimbal lock: one angle carries the whole turn about i and k
    if locked.any():
        e1[..., i] = np.where(locked, np.arctan2(-mat(k, j), mat(j, j)), e1[..., i])
        e1[..., k] = np.where(locked, 0.0, e1[..., k])
    if parity:
        e1 = -e1
    e2 = e1.copy()
    e2[..., i] += np.pi
    e2[..., j] = np.pi - e1[..., j]
    e2[..., k] += np.pi
    e2 = _wrap(e2)

    def distance(a, b):
        return np.abs(_wrap(a - b)).sum(axis=-1)
    first = distance(e2[:1], 0.0) < distance(e1[:1], 0.0)
    switch = distance(e2[1:], e1[:-1]) < distance(e1[1:], e1[:-1])
    second = np.concatenate((first, switch), axis=0).cumsum(axis=0) % 2 == 1
    chosen = np.where(second[..., None], e2, e1)
    return np.unwrap(chosen, axis=0)


def axis_angle_continuous(q):
    """(F, ..., 4) unit quaternions as (F, ..., 4) (angle, x, y, z): the axis kept on the side
    of the previous frame's (its angle negated when turned over), the angle unwrapped; an
    identity frame keeps the axis before it."""
    v = q[..., 1:]
    n = np.linalg.norm(v, axis=-1)
    angle = 2.0 * np.arctan2(n, q[..., 0])
    valid = n > 1e-12
    axis = np.where(valid[..., None], v / np.where(valid, n, 1.0)[..., None], 0.0)
    # Forward-fill identity frames from the last valid axis (or +Y, Blender's default).
    frames = np.arange(q.shape[0]).reshape((-1,) + (1,) * (q.ndim - 2))
    last = np.maximum.accumulate(np.where(valid, frames, -1), axis=0)
    filled = np.take_along_axis(axis, np.maximum(last, 0)[..., None], axis=0)
    axis = np.where((last >= 0)[..., None], filled, np.array([0.0, 1.0, 0.0]))
    side = np.where(np.sum(axis[1:] * axis[:-1], axis=-1) < 0, -1.0, 1.0)
    side = np.concatenate((np.ones_like(side[:1]), np.cumprod(side, axis=0)), axis=0)
    angle = np.unwrap(angle * side, axis=0)
    return np.concatenate((angle[..., None], axis * side[..., None]), axis=-1)


def native_order(channels):
    """The Blender Euler order composing a joint's rotation channels the take's way (file order
    on column vectors: Z X Y is Rz Rx Ry, Blender's YXZ); missing axes added as applied last.
    None when the joint has no rotation channels or repeats an axis (no Euler order fits)."""
    letters = [c[0].upper() for c in channels if c.lower().endswith('rotation')]
    if not letters or len(set(letters)) != len(letters):
        return None
    return ''.join(letters[::-1]) + ''.join(a for a in 'XYZ' if a not in letters)


# ---------------------------------------------------------------- rest layout

def rest_layout(take, scale=1.0):
    """Blender-space rest heads and tails (J, 3), roll vectors (J, 3) for EditBone.align_roll,
    and whether each joint's bone can be connected to its parent's."""
    parents = np.asarray(take['parents'], dtype=np.int64)
    J = len(parents)
    offsets = np.asarray(take['offsets'], dtype=np.float64).reshape(J, 3) * scale
    ends = np.asarray(take['end_sites'], dtype=np.float64).reshape(J, 3) * scale
    heads = np.zeros((J, 3))
    for j in range(J):  # parents come before children
        heads[j] = offsets[j] + (heads[parents[j]] if parents[j] >= 0 else 0.0)
    children = [[] for _ in range(J)]
    for j in range(J):
        if parents[j] >= 0:
            children[parents[j]].append(j)
    tails = heads.copy()
    for j in range(J):
        if not np.isnan(ends[j]).any():
            tails[j] = heads[j] + ends[j]
        elif children[j]:
            tails[j] = heads[children[j]].mean(axis=0)
    heads, tails = heads @ AXES.T, tails @ AXES.T
    lengths = np.linalg.norm(tails - heads, axis=1)
    mean = lengths[lengths > 0].mean() if (lengths > 0).any() else scale
    short = lengths < 1e-3 * mean  # Blender deletes zero-length bones: give them a direction
    for j in np.flatnonzero(short):  # parents first, so a parent's direction is final
        p = parents[j]
        direction = (tails[p] - heads[p]) / np.linalg.norm(tails[p] - heads[p]) if p >= 0 else np.array([0.0, 0.0, 1.0])
        tails[j] = heads[j] + 0.5 * mean * direction
    # Roll: the bone's Z nearest the joint frame's Z, A*C_j (ASF axis; identity for BVH).
    frames = AXES @ quat_to_matrix(np.asarray(take['axes'], dtype=np.float64).reshape(J, 4))
    y = (tails - heads) / np.linalg.norm(tails - heads, axis=1, keepdims=True)
    z, x = frames[:, :, 2], frames[:, :, 0]
    along = np.abs(np.sum(z * y, axis=1)) > 0.99
    roll = np.where(along[:, None], np.cross(x, y), z)
    has_position = np.array([any(c.lower().endswith('position') for c in ch) for ch in take['channels']])
    connect = np.array([parents[j] >= 0 and not has_position[j] and not short[parents[j]]
                        and np.allclose(tails[parents[j]], heads[j], rtol=0, atol=1e-9 * max(mean, 1e-30))
                        for j in range(J)], dtype=bool)
    return heads, tails, roll, connect


# ---------------------------------------------------------------- motion

def joint_translations(take, scale=1.0):
    """The joints with position channels (P,) and their t_j of take.h (F, P, 3), file axes, scaled."""
    motion = np.asarray(take['motion'], dtype=np.float64)
    joints, columns = [], []
    for j, channels in enumerate(take['channels']):
        start = int(take['channel_start'][j])
        axes = [(c, 'xyz'.index(name[0].lower())) for c, name in enumerate(channels)
                if name.lower().endswith('position')]
        if axes:
            t = np.zeros((motion.shape[0], 3))
            for c, axis in axes:
                t[:, axis] = motion[:, start + c] * scale
            joints.append(j)
            columns.append(t)
    t = np.stack(columns, axis=1) if columns else np.zeros((motion.shape[0], 0, 3))
    return np.array(joints, dtype=np.int64), t


def resample(q, t, frame_time, fps):
    """The take's rotations (F, J, 4) and translations (F, P, 3) at times k / fps for every
    scene frame k inside the take (slerp and lerp between the file's frames)."""
    F = q.shape[0]
    if frame_time <= 0 or abs(frame_time * fps - 1.0) < 1e-9 or F < 2:
        return q, t
    K = int(np.floor((F - 1) * frame_time * fps + 1e-6)) + 1
    s = np.arange(K) / (fps * frame_time)
    i = np.minimum(np.floor(s + 1e-9).astype(np.int64), F - 2)
    u = np.clip(s - i, 0.0, 1.0)
    qk = slerp(q[i], q[i + 1], np.broadcast_to(u[:, None], (K, q.shape[1])))
    tk = t[i] + u[:, None, None] * (t[i + 1] - t[i])
    return qk, tk


def conjugations(rest):
    """(J, 4, 4) matrices taking a take rotation Q (w, x, y, z) to the bone's own
    L = B^-1 A Q A^-1 B, for rest (J, 3, 3) the bones' rest rotations B: with g the quaternion
    of A^-1 B, L = g* Q g, linear in Q."""
    g = matrix_to_quat(AXES.T @ rest)[:, None, :]
    basis = np.eye(4)[None, :, :]  # basis[:, c] is the c-th unit quaternion
    return np.swapaxes(quat_multiply(quat_multiply(quat_conjugate(g), basis), g), 1, 2)


# ---------------------------------------------------------------- Blender data

class _CurveWriter:
    """F-curves in bulk: keyframe_points.add, foreach_set of 'co' and 'interpolation'
    (LINEAR, as Blender's importer), update(); the key buffers shared by every curve."""

    def __init__(self, action, frames):
        self.action, self.count = action, len(frames)
        self.co = np.empty((self.count, 2), dtype=np.float32)
        self.co[:, 0] = frames
        self.interpolation = np.full(self.count, _LINEAR, dtype=np.int32)

    def write(self, path, group, values):
        """One F-curve per column of values (K, n)."""
        for index in range(values.shape[1]):
            fcurve = self.action.fcurves.new(path, index=index, action_group=group)
            points = fcurve.keyframe_points
            points.add(self.count)
            self.co[:, 1] = values[:, index]
            points.foreach_set('co', self.co.ravel())
            points.foreach_set('interpolation', self.interpolation)
            fcurve.update()


def _path(bone, prop):
    return 'pose.bones["%s"].%s' % (bpy.utils.escape_identifier(bone), prop)


def _rest_rotations(arm, names):
    rest = np.empty((len(names), 3, 3))
    for j, name in enumerate(names):
        m = arm.bones[name].matrix_local
        rest[j] = [m[0][:3], m[1][:3], m[2][:3]]
    u, _, vt = np.linalg.svd(rest)  # float32 storage: the nearest rotation
    return u @ vt


def armature_from_take(context, take, name, scale=1.0, frame_start=1, rotation_mode='QUATERNION',
                       use_fps='SCENE', local_rotations=None):
    """A new armature object called `name` (active, selected, in the active collection) with
    one action holding `take`'s motion. On any error nothing is left behind.
    local_rotations: mn.take_local_rotations(take) if already computed."""
    if rotation_mode not in {m[0] for m in ROTATION_MODES}:
        raise ValueError("unknown rotation mode %r" % rotation_mode)
    names = list(take['names'])
    J = len(names)
    motion = np.asarray(take['motion'], dtype=np.float64)
    F = motion.shape[0] if motion.ndim == 2 else 0
    q = np.asarray(local_rotations if local_rotations is not None
                   else (native.take_local_rotations(take) if F else np.zeros((0, J, 4))), dtype=np.float64)
    moved, t = joint_translations(take, scale)
    offsets = np.asarray(take['offsets'], dtype=np.float64).reshape(J, 3)[moved] * scale
    has_rotation = [any(c.lower().endswith('rotation') for c in ch) for ch in take['channels']]
    heads, tails, roll, connect = rest_layout(take, scale)

    scene = context.scene
    frame_time = float(take['frame_time'])
    if use_fps == 'FILE' and frame_time > 0:
        fps = max(1, int(round(1.0 / frame_time)))
        scene_fps = (fps, fps * frame_time)
        rate = 1.0 / frame_time
    else:
        scene_fps = None
        rate = scene.render.fps / scene.render.fps_base
    if F:
        q, t = resample(q, t, frame_time, rate)

    if context.mode != 'OBJECT' and context.view_layer.objects.active is not None:
        bpy.ops.object.mode_set(mode='OBJECT')
    arm = obj = action = None
    active, selected = context.view_layer.objects.active, list(context.view_layer.objects.selected)
    progress = Progress(context, J + 2, "importing " + name, lines=0)
    try:
        arm = bpy.data.armatures.new(name)
        obj = bpy.data.objects.new(name, arm)
        context.collection.objects.link(obj)
        for other in context.view_layer.objects.selected:
            other.select_set(False)
        obj.select_set(True)
        context.view_layer.objects.active = obj
        bpy.ops.object.mode_set(mode='EDIT')
        edit = []
        for j in range(J):
            bone = arm.edit_bones.new(names[j])
            bone.head, bone.tail = heads[j], tails[j]
            bone.align_roll(roll[j])
            edit.append(bone)
        for j, p in enumerate(take['parents']):
            if p >= 0:
                edit[j].parent = edit[p]
                edit[j].use_connect = bool(connect[j])
        bone_names = [bone.name for bone in edit]  # Blender may shorten names past 63 bytes
        bpy.ops.object.mode_set(mode='OBJECT')
        progress.update(1)
        for j, bone in enumerate(bone_names):
            arm.bones[bone]["mocap_channels"] = list(take['channels'][j])
        arm["mocap_frame_time"] = frame_time

        modes = [(native_order(take['channels'][j]) or 'QUATERNION') if rotation_mode == 'NATIVE'
                 else rotation_mode for j in range(J)]
        for j, bone in enumerate(bone_names):
            obj.pose.bones[bone].rotation_mode = modes[j]
        if F:
            rest = _rest_rotations(arm, bone_names)
            conjugation = conjugations(rest)
            action = bpy.data.actions.new(name)
            obj.animation_data_create().action = action
            curves = _CurveWriter(action, frame_start + np.arange(q.shape[0], dtype=np.float64))
            progress.update(2)
            moved_index = {int(j): p for p, j in enumerate(moved)}
            for j, bone in enumerate(bone_names):
                if j in moved_index:  # B^-1 A (t - OFFSET)
                    p = moved_index[j]
                    curves.write(_path(bone, 'location'), bone, (t[:, p] - offsets[p]) @ (AXES.T @ rest[j]))
                if has_rotation[j]:
                    local = q[:, j] @ conjugation[j].T
                    mode = modes[j]
                    if mode == 'QUATERNION':
                        curves.write(_path(bone, 'rotation_quaternion'), bone, quat_continuous(local))
                    elif mode == 'AXIS_ANGLE':
                        curves.write(_path(bone, 'rotation_axis_angle'), bone, axis_angle_continuous(local))
                    else:
                        curves.write(_path(bone, 'rotation_euler'), bone, euler_compatible(local, mode))
                progress.update(3 + j)
        if scene_fps is not None:
            scene.render.fps, scene.render.fps_base = scene_fps
    except BaseException:
        if obj is not None and obj.mode != 'OBJECT':
            bpy.ops.object.mode_set(mode='OBJECT')
        for block, collection in ((obj, bpy.data.objects), (arm, bpy.data.armatures), (action, bpy.data.actions)):
            if block is not None:
                collection.remove(block)
        for other in selected:
            other.select_set(True)
        context.view_layer.objects.active = active
        raise
    finally:
        progress.end()
    return obj
