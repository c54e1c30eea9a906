"""What Blender's evaluation of a frame will give an object's world matrix and an
armature's pose, computed before it evaluates (frame_change_pre).

A write after Blender's evaluation of a frame makes it evaluate again whatever
depends on it (the 100k-vertex body, a second time); so the IK rigs and the
skin evaluate before, from this prediction, and the pass after Blender checks
the prediction against what Blender evaluated (the guess never decides a result).

Only what is exactly Blender's own evaluation is predicted:
    an object: location / rotation_* / scale and their delta_* channels, each from
        its action's F-curve (fcurve.evaluate(t), Blender's evaluator) or its value,
        composed as BKE_object_to_mat4 does; parented to an object (parentinv)
        predicted the same way, or to nothing
    an armature's pose: each bone's basis from its channels, and
        pose = parent_pose (parent_rest^-1 rest) basis  (root: rest basis),
        Blender's default inheritance
Anything else raises Decline (the caller then evaluates after Blender, as always):
constraints, drivers, NLA tracks or tweak mode, a blended or partial action, parent
types other than OBJECT, bone inheritance other than the default (inherit_scale
FULL, inherit rotation, local location, not relative parent), B-Bones of more than
one segment, an armature shown in its rest position or animated itself.
Results are float64 numpy 4 x 4 arrays; Blender's are float32 (compare with a tolerance).
"""
import math
import re

import numpy as np
from mathutils import Euler, Matrix, Quaternion

from .util import matrix_rows


class Decline(Exception):
    """The prediction could not be Blender's exactly; the message says why."""


_CHANNELS = ("location", "rotation_euler", "rotation_quaternion", "rotation_axis_angle", "scale")
_OBJECT_PATHS = _CHANNELS + tuple("delta_" + c for c in _CHANNELS if c != "rotation_axis_angle")
_BONE_PATH = re.compile(r'^pose\.bones\["((?:[^"\\]|\\.)*)"\]\.(\w+)$')


def _f32(x):
    return float(np.float32(x))  # Blender stores an animated float property in float32


def _curves(id_data, memo=None):
    """{data path: {array index: F-curve}} of id_data's plain action (muted curves left
    out: Blender skips them), or raise Decline."""
    if memo is None:
        return _read_curves(id_data)
    key = ("curves", id_data.name_full)
    found = memo.get(key)
    if found is None:
        found = memo[key] = _read_curves(id_data)
    return found


def _read_curves(id_data):
    adt = id_data.animation_data
    if adt is None:
        return {}
    if len(adt.drivers):
        raise Decline("%s has drivers" % id_data.name)
    if len(adt.nla_tracks) or adt.use_tweak_mode:
        raise Decline("%s has NLA tracks" % id_data.name)
    action = adt.action
    if action is None:
        return {}
    if adt.action_blend_type != 'REPLACE' or adt.action_influence != 1.0:
        raise Decline("%s's action is blended" % id_data.name)
    out = {}
    for fc in action.fcurves:
        if fc.mute or (fc.group is not None and fc.group.mute) or fc.is_empty:
            continue
        if not fc.is_valid:
            raise Decline("%s's F-curve %s is not valid" % (id_data.name, fc.data_path))
        out.setdefault(fc.data_path, {})[fc.array_index] = fc
    return out


def _values(owner, path, curves, time):
    """owner.<path> at time: each animated component from its F-curve (float32 as stored)."""
    value = list(getattr(owner, path))
    for i, fc in curves.get(path, {}).items():
        if i < len(value):
            value[i] = _f32(fc.evaluate(time))
    return value


def _rotation(owner, prefix, curves, time, mode):
    """The 3 x 3 rotation of owner's rotation channels (prefix '' or 'delta_') in mode."""
    if mode == 'QUATERNION':
        q = Quaternion(_values(owner, prefix + "rotation_quaternion", curves, time))
        return _quat_matrix(q)
    if mode == 'AXIS_ANGLE':
        angle, *axis = _values(owner, "rotation_axis_angle", curves, time)
        n = math.sqrt(sum(a * a for a in axis))
        if n == 0.0:
            return np.eye(3)
        return matrix_rows(Matrix.Rotation(angle, 3, [a / n for a in axis]))
    return matrix_rows(Euler(_values(owner, prefix + "rotation_euler", curves, time), mode).to_matrix())


def _quat_matrix(q):
    """Blender normalises a quaternion before taking its matrix (normalize_qt_qt)."""
    w, x, y, z = (float(c) for c in q)
    n = math.sqrt(w * w + x * x + y * y + z * z)
    if n == 0.0:
        return np.eye(3)
    w, x, y, z = w / n, x / n, y / n, z / n
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def _compose(rotation, scale, location):
    m = np.eye(4)
    m[:3, :3] = rotation * np.asarray(scale, dtype=np.float64)[None, :]
    m[:3, 3] = location
    return m


def object_local(obj, time, memo=None):
    """obj's own transform at time (no parent), as BKE_object_to_mat4."""
    curves = _curves(obj, memo)
    for path in curves:
        if path.startswith(("delta_", "location", "rotation", "scale")) and path not in _OBJECT_PATHS:
            raise Decline("%s animates %s" % (obj.name, path))
    mode = obj.rotation_mode
    rot = _rotation(obj, "", curves, time, mode)
    if mode != 'AXIS_ANGLE':  # (RNA has no axis-angle delta: Blender's is the identity)
        rot = _rotation(obj, "delta_", curves, time, mode) @ rot
    scale = np.multiply(_values(obj, "scale", curves, time), _values(obj, "delta_scale", curves, time))
    loc = np.add(_values(obj, "location", curves, time), _values(obj, "delta_location", curves, time))
    return _compose(rot, scale, loc)


def world(obj, time, memo=None, _depth=0):
    """obj's matrix_world at time (float64 4 x 4), or raise Decline. memo: a dict kept for
    one time while nothing it read changes (one pre pass), shared by world() and pose()."""
    key = ("world", obj.name_full)
    found = None if memo is None else memo.get(key)
    if found is not None:
        return found
    if len(obj.constraints):
        raise Decline("%s has constraints" % obj.name)
    local = object_local(obj, time, memo)
    parent = obj.parent
    if parent is not None:
        if obj.parent_type != 'OBJECT' or _depth > 64:
            raise Decline("%s's parent type is %s" % (obj.name, obj.parent_type))
        if parent.type == 'CURVE' and parent.data.use_path:
            raise Decline("%s follows a curve path" % obj.name)
        local = world(parent, time, memo, _depth + 1) @ matrix_rows(obj.matrix_parent_inverse) @ local
    if memo is not None:
        memo[key] = local
    return local


def _bone_basis(pb, curves, time):
    mode = pb.rotation_mode
    return _compose(_rotation(pb, "", curves, time, mode), _values(pb, "scale", curves, time),
                    _values(pb, "location", curves, time))


def pose(arm, time, names=None, memo=None):
    """{bone name: pose matrix (float64 4 x 4, armature space)} of armature object arm at
    time: every bone (names None) or the bones `names` and their parents; raise Decline.
    memo: as world()'s; forget(memo, arm) when arm's pose channels were written."""
    if arm.type != 'ARMATURE':
        raise Decline("%s is not an armature" % arm.name)
    if arm.data.pose_position != 'POSE':
        raise Decline("%s shows its rest position" % arm.name)
    if arm.data.animation_data is not None and (arm.data.animation_data.action is not None
                                                or len(arm.data.animation_data.drivers)):
        raise Decline("%s's armature data is animated" % arm.name)
    by_bone = None if memo is None else memo.get(("bones", arm.name_full))
    if by_bone is None:
        by_bone = {}
        for path, comps in _curves(arm, memo).items():
            m = _BONE_PATH.match(path)
            if m is not None and m.group(2) in _CHANNELS:
                by_bone.setdefault(m.group(1).replace('\\"', '"').replace('\\\\', '\\'), {})[m.group(2)] = comps
        if memo is not None:
            memo[("bones", arm.name_full)] = by_bone
    out = {} if memo is None else memo.setdefault(("pose", arm.name_full), {})
    bones = arm.pose.bones
    rest_of, inv_rest_of = rests(arm, memo)

    def place(pb):
        found = out.get(pb.name)
        if found is not None:
            return found
        b = pb.bone
        if len(pb.constraints):
            raise Decline("bone %s has constraints" % pb.name)
        if b.bbone_segments > 1:
            raise Decline("bone %s is a B-Bone" % pb.name)
        rest = rest_of[pb.name]
        basis = _bone_basis(pb, by_bone.get(pb.name, {}), time)
        parent = pb.parent
        if parent is None:
            m = rest @ basis
        else:
            if b.inherit_scale != 'FULL' or not b.use_inherit_rotation or not b.use_local_location \
                    or b.use_relative_parent:
                raise Decline("bone %s does not inherit as Blender's default does" % pb.name)
            m = place(parent) @ inv_rest_of[parent.name] @ rest @ basis
        out[pb.name] = m
        return m

    for pb in (bones if names is None else (bones[n] for n in names)):
        place(pb)
    return out


_rests = {}  # armature data name_full -> (its bones' names and rest bytes, rests, inverses)


def rests(arm, memo=None):
    """({bone name: rest matrix_local (float64 4 x 4)}, {bone name: its inverse}) of armature
    object arm. They change only in Edit Mode, so they are kept while the bones' names and
    matrix_local floats (one foreach_get, the key) are the same (memo: checked once a pass)."""
    data = arm.data
    found = None if memo is None else memo.get(("rests", data.name_full))
    if found is not None:
        return found
    bones = data.bones
    flat = np.empty(len(bones) * 16, dtype=np.float32)
    bones.foreach_get("matrix_local", flat)
    key = "|".join(bones.keys()).encode() + flat.tobytes()
    kept = _rests.get(data.name_full)
    if kept is None or kept[0] != key:
        rest = {b.name: matrix_rows(b.matrix_local) for b in bones}
        kept = _rests[data.name_full] = (key, rest, {n: np.linalg.inv(m) for n, m in rest.items()})
    found = kept[1:]
    if memo is not None:
        memo[("rests", data.name_full)] = found
    return found


def forget(memo, arm):
    """arm's pose channels were written: its bones' poses in memo are stale."""
    memo.pop(("pose", arm.name_full), None)
