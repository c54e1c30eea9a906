"""bpy.ops.marionette.keyframe_reduce: fewer keys for a dense (captured) armature action, at
frames shared by every bone (the pose stays coherent: Salient Poses, Roberts et al. 2019),
within a world-space joint-position tolerance on every original frame.

The loop: sample the bones' transform channels at every frame of the range (quaternion signs
and Euler turns made continuous), start with the first and last frames as knots, fit C1 cubic
Hermite curves to every channel by least squares with those shared knots
(marionette.native.hermite_fit), run the armature's forward kinematics on the fitted channels
over every frame, and add, in each segment whose worst joint (head or tail) error exceeds the
tolerance, a knot at its worst frame within its middle half; until no frame exceeds it. Then a
pruning pass drops the knots with the most room left where the fit stays within tolerance.
Each segment is written as Blender's Bezier key pair with handles at 1/3 and 2/3 of it in
time, which fcurve.evaluate reproduces as the same cubic. The result is a new action; the
original keeps its keys and gets a fake user.
"""
import math

import bpy
import numpy as np
from bpy.props import FloatProperty, IntProperty, PointerProperty, StringProperty

from .. import native
from ..util import Progress, matrix_rows
from .ui import MocapSubPanel

SMOOTHING = 1e-6  # hermite_fit's second-derivative jump weight: fixes slopes no frame constrains
TARGET = 0.999  # the loop aims below tolerance by this factor: Blender keeps keys in float32
_ROTATION_PATH = {'QUATERNION': ("rotation_quaternion", 4), 'AXIS_ANGLE': ("rotation_axis_angle", 4)}
# Key fields read and written in bulk. Blender 3.4's foreach_get/foreach_set silently skip
# handle_left_type and handle_right_type (checked: neither reads nor writes), so those go key by key.
_KEY_FIELDS = (("co", 2, np.float32), ("handle_left", 2, np.float32), ("handle_right", 2, np.float32),
               ("interpolation", 1, np.int32), ("easing", 1, np.int32), ("type", 1, np.int32),
               ("back", 1, np.float32), ("amplitude", 1, np.float32), ("period", 1, np.float32))
_HANDLE_TYPES = ("handle_left_type", "handle_right_type")
_CURVE_FIELDS = ("extrapolation", "mute", "hide", "lock", "select", "color_mode", "color", "auto_smoothing")


def _enum_value(prop, item):
    return bpy.types.Keyframe.bl_rna.properties[prop].enum_items[item].value


class Refused(Exception):
    """Bad input: the message is reported and nothing has changed."""


# ---------------------------------------------------------------- channels


def _bone_channels(arm):
    """Per pose bone, its transform channels as (data path, size) in basis order."""
    out = []
    for pb in arm.pose.bones:
        rotation = _ROTATION_PATH.get(pb.rotation_mode, ("rotation_euler", 3))
        prefix = 'pose.bones["%s"].' % bpy.utils.escape_identifier(pb.name)
        out.append([(prefix + "location", 3), (prefix + rotation[0], rotation[1]), (prefix + "scale", 3)])
    return out


def _keys(fc, mask=None):
    """The F-curve's keys (those where mask, or all) as {field: array}: the fields of
    _KEY_FIELDS in bulk, the handle types key by key (only the masked keys are visited)."""
    n = len(fc.keyframe_points)
    keys = {}
    if mask is not None and not mask.any():  # nothing to read (the usual case: the whole action reduced)
        return {**{name: np.empty((0, width) if width > 1 else 0, dtype) for name, width, dtype in _KEY_FIELDS},
                **{name: [] for name in _HANDLE_TYPES}}
    for name, width, dtype in _KEY_FIELDS:
        a = np.empty(n * width, dtype=dtype)
        fc.keyframe_points.foreach_get(name, a)
        keys[name] = a.reshape(n, width) if width > 1 else a
    if mask is not None:
        keys = {k: v[mask] for k, v in keys.items()}
    points = fc.keyframe_points
    index = range(n) if mask is None else np.flatnonzero(mask)
    for name in _HANDLE_TYPES:
        keys[name] = [getattr(points[int(i)], name) for i in index]
    return keys


def _samples(fc, frames):
    """The F-curve's values on every frame: its keys' values when it has one key on each
    frame (dense capture), else fcurve.evaluate at each frame."""
    co = np.empty(2 * len(fc.keyframe_points), dtype=np.float32)
    fc.keyframe_points.foreach_get("co", co)
    x, y = co[0::2].astype(np.float64), co[1::2].astype(np.float64)
    inside = (x >= frames[0] - 1e-4) & (x <= frames[-1] + 1e-4)
    if inside.sum() == len(frames) and np.allclose(x[inside], frames, rtol=0, atol=1e-4):
        return y[inside]
    return np.array([fc.evaluate(f) for f in frames])


class Channels:
    """The channels that place the bones: per bone its (location, rotation, scale) values
    over the frames, from the action's F-curves where they are animated, else the pose
    bone's own value. `curves[c]` is the F-curve of column c of `Y`, or None."""

    def __init__(self, arm, action, frames):
        by_path = {(fc.data_path, fc.array_index): fc for fc in action.fcurves}
        self.layout, self.curves, columns = [], [], []
        for pb, paths in zip(arm.pose.bones, _bone_channels(arm)):
            spans = []
            for path, size in paths:
                start = len(self.curves)
                value = pb.path_resolve(path.rsplit(".", 1)[1])
                for i in range(size):
                    fc = by_path.get((path, i))
                    if fc is not None and (fc.mute or len(fc.keyframe_points) == 0):
                        fc = None  # Blender skips muted curves: the property keeps its value
                    if fc is not None and len(fc.modifiers):
                        raise Refused("F-curve %s[%d] has modifiers: apply them before reducing" % (path, i))
                    self.curves.append(fc)
                    columns.append(_samples(fc, frames) if fc is not None else np.full(len(frames), value[i]))
                spans.append((start, start + size))
            self.layout.append(spans)
        self.Y = np.stack(columns, axis=1) if columns else np.zeros((len(frames), 0))
        self.animated = np.array([fc is not None for fc in self.curves], dtype=bool)
        self._continuous(arm)

    def _continuous(self, arm):
        """The same poses on smooth tracks: a quaternion's sign flips and an Euler angle's whole
        turns between frames are no motion, but a curve fitted across one swings through it."""
        for pb, (_, (r0, r1), _) in zip(arm.pose.bones, self.layout):
            animated = self.animated[r0:r1]
            if pb.rotation_mode == 'QUATERNION' and animated.all():
                q = self.Y[:, r0:r1]
                flips = np.concatenate([[0], np.cumsum((q[1:] * q[:-1]).sum(axis=1) < 0)])
                self.Y[:, r0:r1] = np.where((flips % 2 == 1)[:, None], -q, q)
            elif pb.rotation_mode not in ('QUATERNION', 'AXIS_ANGLE'):
                for c in np.flatnonzero(animated):
                    self.Y[:, r0 + c] = np.unwrap(self.Y[:, r0 + c])


# ---------------------------------------------------------------- forward kinematics


# Frames run along the last axis (structure of arrays): a bone's rotation is 3 x 3 rows of
# (F,) arrays, so each product is a few whole-array multiply-adds (measured at 20,000 frames:
# 0.5 ms a 3x3 product, against 1.6 ms for np.matmul of (F, 3, 3) stacks, 5 ms for einsum).


def _quaternion_matrix(w, x, y, z):
    """3 x 3 nested lists of (F,) arrays from quaternion components, normalised first as
    Blender's pose evaluation does (a zero quaternion becomes (0, 1, 0, 0), as BLI's normalize_qt)."""
    n = np.sqrt(w * w + x * x + y * y + z * z)
    ok = n > 0
    inv = np.where(ok, 1 / np.where(ok, n, 1), 0)
    w, x, y, z = w * inv, np.where(ok, x * inv, 1.0), y * inv, z * inv
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]


def _rotation_matrix(mode, v):
    """The rotation of channel rows v ((size, F)) in Blender's rotation mode, as _quaternion_matrix."""
    if mode == 'QUATERNION':
        return _quaternion_matrix(*v)
    if mode == 'AXIS_ANGLE':  # (angle, x, y, z); a zero axis is no rotation (axis_angle_to_mat3)
        angle, axis = v[0], v[1:]
        n = np.sqrt((axis * axis).sum(axis=0))
        half = np.where(n > 0, angle, 0.0) / 2
        u = axis / np.where(n > 0, n, 1)
        sin = np.sin(half)
        return _quaternion_matrix(np.cos(half), u[0] * sin, u[1] * sin, u[2] * sin)
    q = None  # Euler 'XYZ': X applied first, R = Rz Ry Rx (mathutils' convention), as unit quaternions
    zero = np.zeros(v.shape[1])
    for letter in mode:
        axis = "XYZ".index(letter)
        half = v[axis] / 2
        r = [np.cos(half), zero, zero, zero]
        r[1 + axis] = np.sin(half)
        if q is None:
            q = r
        else:  # q = r * q (Hamilton product)
            (aw, ax, ay, az), (bw, bx, by, bz) = r, q
            q = [aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
                 aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw]
    return _quaternion_matrix(*q)


def _product(A, B):
    """A @ B for 3 x 3 nested lists whose entries are (F,) arrays or numbers."""
    return [[A[i][0] * B[0][k] + A[i][1] * B[1][k] + A[i][2] * B[2][k] for k in range(3)] for i in range(3)]


def _apply(A, v):
    return [A[i][0] * v[0] + A[i][1] * v[1] + A[i][2] * v[2] for i in range(3)]


class Skeleton:
    """What forward kinematics needs of an armature (Blender's default bone inheritance):
    pose_j = pose_parent (rest_parent^-1 rest_j) basis_j, basis = T(location) R S(scale)."""

    def __init__(self, arm):
        bones = arm.data.bones
        for b in bones:
            if not (b.use_inherit_rotation and b.inherit_scale == 'FULL' and b.use_local_location
                    and not b.use_relative_parent):
                raise Refused("bone %s inherits other than Blender's default (rotation, full scale, local "
                              "location): not supported" % b.name)
        index = {b.name: i for i, b in enumerate(bones)}
        self.parents = [index[b.parent.name] if b.parent else -1 for b in bones]
        rest = [matrix_rows(b.matrix_local) for b in bones]
        self.offsets = [rest[j] if p < 0 else np.linalg.solve(rest[p], rest[j]) for j, p in enumerate(self.parents)]
        self.lengths = np.array([b.length for b in bones])
        self.modes = [arm.pose.bones[b.name].rotation_mode for b in bones]
        self.world = matrix_rows(arm.matrix_world)
        self.order = sorted(range(len(bones)), key=lambda j: self._depth(j))

    def _depth(self, j):
        d = 0
        while self.parents[j] >= 0:
            j, d = self.parents[j], d + 1
        return d

    def joints(self, channels, Y):
        """(F, 2J, 3) world-space heads then tails of every bone on every frame of Y."""
        V = np.ascontiguousarray(Y.T)  # channels by frames
        J = len(self.parents)
        linear, origin = [None] * J, [None] * J  # per bone: world 3x3 (rotation and scale), head
        world = self.world[:3, :3].tolist(), list(self.world[:3, 3])
        for j in self.order:
            (l0, l1), (r0, r1), (s0, s1) = channels.layout[j]
            offset, p = self.offsets[j], self.parents[j]
            rotation = _rotation_matrix(self.modes[j], V[r0:r1])
            scaled = [[rotation[i][k] * V[s0 + k] for k in range(3)] for i in range(3)]
            local = _product(offset[:3, :3].tolist(), scaled)
            t = [offset[i, 3] + v for i, v in enumerate(_apply(offset[:3, :3].tolist(), V[l0:l1]))]
            outer, at = world if p < 0 else (linear[p], origin[p])
            linear[j] = _product(outer, local)
            origin[j] = [a + b for a, b in zip(at, _apply(outer, t))]
        F = Y.shape[0]
        out = np.empty((F, 2 * J, 3))
        for j in range(J):
            for i in range(3):
                out[:, j, i] = origin[j][i]
                out[:, J + j, i] = origin[j][i] + linear[j][i][1] * self.lengths[j]
        return out


# ---------------------------------------------------------------- the fit


def _as_stored(frames, knots, values, slopes):
    """The curves as Blender will store them (float32 keys and handles), back in Hermite
    form: values and the right handles' slopes (the left ones differ only by rounding)."""
    t = frames[knots]
    v = values.astype(np.float32).astype(np.float64)
    h = np.diff(t)
    right = (values[:-1] + slopes[:-1] * (h / 3)[:, None]).astype(np.float32).astype(np.float64)
    s = slopes.copy()
    s[:-1] = (right - v[:-1]) * (3 / h)[:, None]
    return t, v, s


class _Fit:
    """Fits of the animated channels on given knots, and their joints' error on every frame."""

    def __init__(self, frames, channels, skeleton):
        self.frames, self.channels, self.skeleton = frames, channels, skeleton
        self.fitted_Y = channels.Y.copy()
        self.original = skeleton.joints(channels, channels.Y)

    def __call__(self, knots):
        """(values, slopes, per-frame worst joint error) of the fit on knots (indices into frames)."""
        frames, animated = self.frames, self.channels.animated
        values, slopes = native.hermite_fit(frames, self.channels.Y[:, animated], frames[knots], SMOOTHING)
        t, v, s = _as_stored(frames, knots, values, slopes)
        self.fitted_Y[:, animated] = native.hermite_evaluate(t, v, s, frames)
        joints = self.skeleton.joints(self.channels, self.fitted_Y)
        return values, slopes, np.sqrt(((joints - self.original) ** 2).sum(axis=2)).max(axis=1)


def _segment_errors(knots, error):
    """Per segment: the worst error of its interior frames (-1 when it has none) and of all its
    frames, its two knots included."""
    interior = error.copy()
    interior[knots] = -1
    segment = np.clip(np.searchsorted(knots, np.arange(len(error)), side='right') - 1, 0, len(knots) - 2)
    seg_interior = np.full(len(knots) - 1, -1.0)
    np.maximum.at(seg_interior, segment, interior)
    return seg_interior, np.maximum(seg_interior, np.maximum(error[knots[:-1]], error[knots[1:]]))


def _non_adjacent(order):
    """Of indices in order of preference, those not next to one taken before."""
    chosen = set()
    for k in order:
        if k - 1 not in chosen and k + 1 not in chosen:
            chosen.add(int(k))
    return sorted(chosen)


def reduce_channels(frames, channels, skeleton, tolerance, progress=None, prune_rounds=6):
    """(knots as indices into frames, values, slopes, worst error) of the shared-knot fit
    whose forward kinematics stays within tolerance of the original's on every frame."""
    fit, limit = _Fit(frames, channels, skeleton), tolerance * TARGET
    knots = np.array([0, len(frames) - 1])
    while True:
        values, slopes, error = fit(knots)
        if progress is not None:
            progress.update(int((error <= limit).sum()), "frames within tolerance, %d keys" % len(knots))
        if error.max() <= limit:
            break
        # A least-squares fit does not interpolate its knots, so a frame that exceeds may be a
        # knot: every segment whose frames, its two knots included, exceed gets one new knot.
        # (Also tried: worst first and never two neighbours in one round; on 1,000 and 5,000
        # frames of the bench's take that ended with more keys, 38 and 156 against 33 and 154.)
        seg_interior, seg_closed = _segment_errors(knots, error)
        bad = np.flatnonzero((seg_closed > limit) & (seg_interior >= 0))
        if len(bad) == 0:  # only knots on consecutive frames exceed: nothing left to add
            return knots, values, slopes, float(error.max())
        new = []
        for k in bad:
            a, b = knots[k], knots[k + 1]  # the worst frame of its middle half: a fit's error peaks
            lo, hi = a + max(1, (b - a) // 4), b - max(1, (b - a) // 4)  # at a long segment's ends,
            new.append(lo + int(np.argmax(error[lo:hi + 1])))  # and a knot beside one would creep
        knots = np.union1d(knots, np.array(new, dtype=np.int64))
    # Then fewer: drop knots whose segments have the most room left (never two neighbours at
    # once); while some frame exceeds, put back the dropped knots of the segments that went
    # over (the fit is least squares, so a put-back can push a neighbour over: a few tries).
    for _ in range(prune_rounds):
        if len(knots) <= 2:
            break
        _, seg_closed = _segment_errors(knots, error)
        room = np.maximum(seg_closed[:-1], seg_closed[1:])  # per interior knot (1 .. K-2)
        dropped = knots[_non_adjacent(1 + np.argsort(room, kind='stable'))]
        trial = np.setdiff1d(knots, dropped)
        for _ in range(4):
            if len(trial) == len(knots):
                break
            v, s, e = fit(trial)
            if e.max() <= limit:
                break
            _, over = _segment_errors(trial, e)
            missing = np.setdiff1d(dropped, trial)
            back = missing[over[np.clip(np.searchsorted(trial, missing) - 1, 0, len(trial) - 2)] > limit]
            if len(back) == 0:
                break
            trial = np.union1d(trial, back)
        if len(trial) == len(knots) or e.max() > limit:
            break
        knots, values, slopes, error = trial, v, s, e
    return knots, values, slopes, float(error.max())


# ---------------------------------------------------------------- writing


def _bezier_keys(t, values, slopes, before, after):
    """Keys (co, handle_left, handle_right as (K, 2)) of one channel's Hermite segments, handles
    at 1/3 and 2/3 of each segment; the outer handles span the neighbouring original key's
    segment (before/after: its frame or None) or mirror the first/last segment."""
    h = np.diff(t)
    h_left = np.concatenate([[t[0] - before if before is not None else h[0]], h])
    h_right = np.concatenate([h, [after - t[-1] if after is not None else h[-1]]])
    co = np.column_stack([t, values])
    left = np.column_stack([t - h_left / 3, values - slopes * h_left / 3])
    right = np.column_stack([t + h_right / 3, values + slopes * h_right / 3])
    return co, left, right


def _refit_curve(new, fc, t, values, slopes, handle_type='ALIGNED'):
    """Replace F-curve fc of action `new` (a copy of the original) by one whose keys inside
    [t[0], t[-1]] are the fitted Bezier keys, and whose keys outside are fc's own."""
    co = np.empty(2 * len(fc.keyframe_points), dtype=np.float32)
    fc.keyframe_points.foreach_get("co", co)
    x = co[0::2]
    lo, hi = x < t[0] - 1e-4, x > t[-1] + 1e-4
    before_keys, after_keys = _keys(fc, lo), _keys(fc, hi)
    before = float(x[lo].max()) if lo.any() else None
    after = float(x[hi].min()) if hi.any() else None
    key_co, left, right = _bezier_keys(t, values, slopes, before, after)
    n = len(t)
    fitted = {"co": key_co, "handle_left": left, "handle_right": right,
              "interpolation": np.full(n, _enum_value("interpolation", 'BEZIER')),
              "easing": np.full(n, _enum_value("easing", 'AUTO')),
              "type": np.full(n, _enum_value("type", 'KEYFRAME')),
              "back": np.full(n, 1.70158), "amplitude": np.full(n, 0.8), "period": np.full(n, 4.1),
              "handle_left_type": [handle_type] * n, "handle_right_type": [handle_type] * n}
    parts = (before_keys, fitted, after_keys)
    settings = {name: getattr(fc, name) for name in _CURVE_FIELDS}
    path, index, group = fc.data_path, fc.array_index, fc.group.name if fc.group else ""
    new.fcurves.remove(fc)
    out = new.fcurves.new(path, index=index, action_group=group)
    for name, value in settings.items():
        setattr(out, name, value)
    points = out.keyframe_points
    points.add(sum(len(p["co"]) for p in parts))
    for name, _, dtype in _KEY_FIELDS:
        points.foreach_set(name, np.concatenate([np.asarray(p[name]) for p in parts]).astype(dtype).ravel())
    for name in _HANDLE_TYPES:
        for point, value in zip(points, (v for p in parts for v in p[name])):
            setattr(point, name, value)
    out.update()
    return out


def write_action(action, name, channels, frames, knots, values, slopes):
    """A new action: a copy of `action` (every F-curve, group and setting) whose fitted
    channels have their keys in the range replaced by the shared-knot Bezier keys."""
    new = action.copy()
    new.name = name
    new.use_fake_user = False
    try:
        t = frames[knots]
        by_path = {(fc.data_path, fc.array_index): fc for fc in new.fcurves}
        for c, fc in enumerate(fc for fc in channels.curves if fc is not None):  # the fit's columns
            _refit_curve(new, by_path[(fc.data_path, fc.array_index)], t, values[:, c], slopes[:, c])
    except Exception:
        bpy.data.actions.remove(new)
        raise
    return new


# ---------------------------------------------------------------- operator and panel


class MARIONETTE_OT_keyframe_reduce(bpy.types.Operator):
    """Fit Bezier keys at frames shared by every bone to the active armature's dense action, so that
    no joint moves more than the tolerance on any frame; the result is a new action"""
    bl_idname = "marionette.keyframe_reduce"
    bl_label = "Reduce Keyframes"
    bl_options = {'REGISTER', 'UNDO'}

    tolerance: FloatProperty(name="Tolerance", default=0.01, soft_min=1e-5, precision=5, unit='LENGTH',
                             description="Largest world-space joint position error on any original frame")
    frame_start: IntProperty(name="Start", default=1, description="First frame (default: the action's)")
    frame_end: IntProperty(name="End", default=250, description="Last frame (default: the action's)")
    name: StringProperty(name="Action", default="", description="The new action's name (default: <action>_reduced)")

    @classmethod
    def poll(cls, context):
        return context.mode in {'OBJECT', 'POSE'}

    def _inputs(self, context):
        arm = context.active_object
        if arm is None or arm.type != 'ARMATURE':
            raise Refused("the active object is not an armature")
        adt = arm.animation_data
        action = adt.action if adt is not None else None
        if action is None:
            raise Refused("armature %s has no action to reduce" % arm.name)
        if not (math.isfinite(self.tolerance) and self.tolerance > 0):
            raise Refused("tolerance must be a positive number, got %r" % self.tolerance)
        lo, hi = action.frame_range
        start = self.frame_start if self.properties.is_property_set("frame_start") else int(math.ceil(lo))
        end = self.frame_end if self.properties.is_property_set("frame_end") else int(math.floor(hi))
        if end <= start:
            raise Refused("frame range %d..%d is empty: it needs at least 2 frames" % (start, end))
        frames = np.arange(start, end + 1, dtype=np.float64)
        skeleton = Skeleton(arm)
        channels = Channels(arm, action, frames)
        if not channels.animated.any():
            raise Refused("action %s animates no bone transform of %s" % (action.name, arm.name))
        if not any(len(_keys_in(fc, start, end)) for fc in channels.curves if fc is not None):
            raise Refused("action %s has no bone keys in frames %d..%d" % (action.name, start, end))
        return arm, action, frames, skeleton, channels

    def execute(self, context):
        try:
            arm, action, frames, skeleton, channels = self._inputs(context)
        except Refused as ex:
            self.report({'ERROR'}, str(ex))
            return {'CANCELLED'}
        lines = 10 if len(frames) >= 5000 else 0  # console lines on long takes only
        with Progress(context, len(frames), "keyframe_reduce", lines=lines) as progress:
            knots, values, slopes, worst = reduce_channels(frames, channels, skeleton, self.tolerance, progress)
        new = write_action(action, self.name or action.name + "_reduced", channels, frames, knots, values, slopes)
        old_keys = sum(len(_keys_in(fc, frames[0], frames[-1])) for fc in channels.curves if fc is not None)
        new_keys = len(knots) * int(channels.animated.sum())
        ratio = old_keys / new_keys
        new["marionette_reduced_from"] = action.name
        new["marionette_tolerance"] = float(self.tolerance)
        new["marionette_worst_error"] = worst
        new["marionette_ratio"] = ratio
        action.use_fake_user = True  # kept when the armature lets go of it
        arm.animation_data.action = new
        self.report({'INFO'}, "%s: %d keys -> %d at %d shared frames of %d (%.1fx), worst joint error %.3g "
                    "(tolerance %.3g)" % (new.name, old_keys, new_keys, len(knots), len(frames), ratio, worst,
                                          self.tolerance))
        return {'FINISHED'}


def _keys_in(fc, start, end):
    co = np.empty(2 * len(fc.keyframe_points), dtype=np.float32)
    fc.keyframe_points.foreach_get("co", co)
    x = co[0::2]
    return x[(x >= start - 1e-4) & (x <= end + 1e-4)]


class MarionetteKeyframeReduceSettings(bpy.types.PropertyGroup):
    tolerance: FloatProperty(name="Tolerance", default=0.01, min=1e-6, soft_min=1e-5, precision=5, unit='LENGTH',
                             description="Largest world-space joint position error on any original frame")


class MARIONETTE_PT_mocap_reduce(MocapSubPanel, bpy.types.Panel):
    bl_label = "Keyframe Reduction"
    bl_idname = "MARIONETTE_PT_mocap_reduce"

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == 'ARMATURE'

    def draw(self, context):
        layout = self.layout
        obj, settings = context.active_object, context.scene.marionette_keyframe_reduce
        action = obj.animation_data.action if obj.animation_data else None
        layout.label(text=action.name if action else "No action", icon='ACTION')
        layout.prop(settings, "tolerance")
        row = layout.row()
        row.enabled = action is not None
        row.operator(MARIONETTE_OT_keyframe_reduce.bl_idname).tolerance = settings.tolerance


classes = (MarionetteKeyframeReduceSettings, MARIONETTE_OT_keyframe_reduce, MARIONETTE_PT_mocap_reduce)
_register, _unregister = bpy.utils.register_classes_factory(classes)


def register():
    _register()
    bpy.types.Scene.marionette_keyframe_reduce = PointerProperty(type=MarionetteKeyframeReduceSettings)


def unregister():
    del bpy.types.Scene.marionette_keyframe_reduce
    _unregister()
