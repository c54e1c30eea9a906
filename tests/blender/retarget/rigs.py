"""Armatures made in Python for the retarget suite: a biped source, a target in another
naming convention with other proportions, rolls and an A-pose rest, smooth random motion,
and a walk whose feet are exactly planted (posed through Blender's own pose_bone.matrix)."""
import math

import bpy
import numpy as np
from mathutils import Matrix, Quaternion, Vector

# (name, parent, head, tail, connected), Blender axes (Z up, facing -Y), metres.
BIPED = [
    ("Hips", None, (0, 0, 1.0), (0, 0, 1.1), False),
    ("Spine", "Hips", (0, 0, 1.1), (0, 0, 1.3), True),
    ("Spine1", "Spine", (0, 0, 1.3), (0, 0, 1.45), True),
    ("Neck", "Spine1", (0, 0, 1.45), (0, 0, 1.55), True),
    ("Head", "Neck", (0, 0, 1.55), (0, 0, 1.75), True),
    ("LeftShoulder", "Spine1", (0.05, 0, 1.42), (0.18, 0, 1.42), False),
    ("LeftArm", "LeftShoulder", (0.18, 0, 1.42), (0.45, 0, 1.42), True),
    ("LeftForeArm", "LeftArm", (0.45, 0, 1.42), (0.70, 0, 1.42), True),
    ("LeftHand", "LeftForeArm", (0.70, 0, 1.42), (0.80, 0, 1.42), True),
    ("LeftUpLeg", "Hips", (0.1, 0, 0.95), (0.1, 0, 0.52), False),
    ("LeftLeg", "LeftUpLeg", (0.1, 0, 0.52), (0.1, 0.0, 0.1), True),
    ("LeftFoot", "LeftLeg", (0.1, 0, 0.1), (0.1, -0.12, 0.02), True),
    ("LeftToeBase", "LeftFoot", (0.1, -0.12, 0.02), (0.1, -0.2, 0.02), True),
]
BIPED += [(n.replace("Left", "Right"), p and p.replace("Left", "Right"), (-h[0], h[1], h[2]), (-t[0], t[1], t[2]), c)
          for n, p, h, t, c in BIPED if n.startswith("Left")]

# The same bones in Rigify's convention.
RIGIFY = {"Hips": "hips", "Spine": "spine", "Spine1": "spine.001", "Neck": "neck", "Head": "head"}
for side, s in (("Left", "L"), ("Right", "R")):
    RIGIFY.update({side + "Shoulder": "shoulder." + s, side + "Arm": "upper_arm." + s,
                   side + "ForeArm": "forearm." + s, side + "Hand": "hand." + s, side + "UpLeg": "thigh." + s,
                   side + "Leg": "shin." + s, side + "Foot": "foot." + s, side + "ToeBase": "toe." + s})

# Five fingers a hand: the biped grown to 31 bones (the benchmark's take).
FINGERS = [("%sHand%s1" % (side, f), side + "Hand", (sx * 0.80, dy, 1.42), (sx * 0.86, dy, 1.42), False)
           for side, sx in (("Left", 1), ("Right", -1))
           for f, dy in zip(("Thumb", "Index", "Middle", "Ring", "Pinky"), (-0.03, -0.015, 0.0, 0.015, 0.03))]


def armature(name, bones, rolls=None):
    """An armature object from (name, parent, head, tail, connected) rows, rolls {name: radians}."""
    arm = bpy.data.armatures.new(name)
    obj = bpy.data.objects.new(name, arm)
    bpy.context.scene.collection.objects.link(obj)
    bpy.context.view_layer.objects.active = obj
    bpy.ops.object.mode_set(mode='EDIT')
    for n, parent, head, tail, connected in bones:
        b = arm.edit_bones.new(n)
        b.head, b.tail = head, tail
        b.roll = (rolls or {}).get(n, 0.0)
        if parent:
            b.parent = arm.edit_bones[parent]
            b.use_connect = connected
    bpy.ops.object.mode_set(mode='OBJECT')
    return obj


def target_bones(scale=1.3, a_pose=True, segment_scale=None, bones=BIPED, rename=RIGIFY):
    """The biped (`bones`) renamed (to Rigify's convention) and scaled about the origin; arms
    (and all below them) turned 45 degrees down about each shoulder joint (A-pose);
    segment_scale {name: s} lengthens single segments (the bones below move with them)."""
    rows = {n: [p, np.array(h, float), np.array(t, float), c] for n, p, h, t, c in bones}
    for n, s in (segment_scale or {}).items():
        p, h, t, c = rows[n]
        shift = (t - h) * (s - 1.0)
        todo = [k for k in rows if _below(rows, k, n)]
        rows[n][2] = t + shift
        for k in todo:
            rows[k][1] = rows[k][1] + shift
            rows[k][2] = rows[k][2] + shift
    if a_pose:
        for side in ("Left", "Right"):
            pivot = rows[side + "Arm"][1].copy()
            angle = math.radians(45) * (1 if side == "Left" else -1)
            R = np.array(Matrix.Rotation(angle, 3, 'Y'))
            for n in [k for k in rows if k == side + "Arm" or _below(rows, k, side + "Arm")]:
                rows[n][1] = pivot + R @ (rows[n][1] - pivot)
                rows[n][2] = pivot + R @ (rows[n][2] - pivot)
    name = (lambda n: n) if rename is None else (lambda n: rename.get(n, n))
    return [(name(n), name(p) if p else None, tuple(scale * h), tuple(scale * t), c)
            for n, (p, h, t, c) in rows.items()]


def _below(rows, k, n):
    p = rows[k][0]
    while p is not None:
        if p == n:
            return True
        p = rows[p][0]
    return False


def random_rolls(rng, names):
    return {n: float(rng.uniform(-math.pi, math.pi)) for n in names}


def key_bulk(fcurves, path, index, group, frames, values):
    fc = fcurves.new(path, index=index, action_group=group)
    fc.keyframe_points.add(len(frames))
    co = np.empty(2 * len(frames), np.float32)
    co[0::2], co[1::2] = frames, values
    fc.keyframe_points.foreach_set("co", co)
    fc.update()


def animate_random(obj, rng, frames, amplitude=0.7):
    """Smooth random quaternion keys on every bone (sums of sines of a rotation vector) and
    a smooth hips translation: the source's action."""
    action = bpy.data.actions.new(obj.name + "_take")
    obj.animation_data_create()
    obj.animation_data.action = action
    t = np.asarray(frames, float)
    for pb in obj.pose.bones:
        pb.rotation_mode = 'QUATERNION'
        coef = rng.normal(size=(3, 3)) * amplitude / 2
        phase = rng.uniform(0, 2 * math.pi, size=(3, 3))
        rate = rng.uniform(0.05, 0.2, size=(3, 3))
        v = sum(coef[k][None, :] * np.sin(rate[k][None, :] * t[:, None] + phase[k][None, :]) for k in range(3))
        q = np.array([Quaternion(Vector(x).normalized() if np.linalg.norm(x) > 0 else (1, 0, 0),
                                 np.linalg.norm(x))[:] for x in v])
        for k in range(4):
            key_bulk(action.fcurves, 'pose.bones["%s"].rotation_quaternion' % pb.name, k, pb.name, frames, q[:, k])
    loc = 0.2 * np.sin(0.07 * t[:, None] + np.array([0.0, 1.0, 2.0])) + np.array([0.0, -0.01, 0.0]) * t[:, None]
    for k in range(3):
        key_bulk(action.fcurves, 'pose.bones["Hips"].location', k, "Hips", frames, loc[:, k])
    return action


def joint_positions(obj, frames, names=None):
    """(F, J, 2, 3) world heads and tails of the named bones (default: all), as Blender
    evaluates them on each frame."""
    scene = bpy.context.scene
    names = names or [b.name for b in obj.data.bones]
    out = np.empty((len(frames), len(names), 2, 3))
    for i, f in enumerate(frames):
        scene.frame_set(int(f))
        M = obj.matrix_world
        for j, n in enumerate(names):
            pb = obj.pose.bones[n]
            out[i, j, 0], out[i, j, 1] = M @ pb.head, M @ pb.tail
    return out


def action_state(action):
    """Every key's co and handles, per F-curve, to compare bit for bit."""
    out = {}
    for fc in action.fcurves:
        n = len(fc.keyframe_points)
        arrays = []
        for prop in ("co", "handle_left", "handle_right"):
            a = np.empty(2 * n, np.float32)
            fc.keyframe_points.foreach_get(prop, a)
            arrays.append(a.tobytes())
        out[(fc.data_path, fc.array_index)] = b"".join(arrays)
    return out


# ---- a walk with planted feet ----

PERIOD, STANCE, SPEED, LIFT = 40, 0.6, 0.012, 0.06


def foot_track(f, offset):
    """Ankle (y, z) offset of a foot on frame f: planted for STANCE of each PERIOD, then a
    smooth swing one stride ahead. Returns (y, z, planted)."""
    stride = SPEED * PERIOD
    u = ((f + offset) % PERIOD) / PERIOD
    cycle = (f + offset) // PERIOD
    base = -SPEED * (PERIOD * cycle - offset + STANCE * PERIOD / 2)  # under the hip at mid-stance
    if u < STANCE:
        return base, 0.0, True
    s = (u - STANCE) / (1 - STANCE)
    return base - stride * (1 - math.cos(math.pi * s)) / 2, LIFT * math.sin(math.pi * s), False


def _frame_matrix(y_axis, x_axis, head):
    y = Vector(y_axis).normalized()
    x = (Vector(x_axis) - Vector(x_axis).dot(y) * y).normalized()
    z = x.cross(y)
    M = Matrix((x, y, z)).transposed().to_4x4()
    M.translation = head
    return M


def animate_walk(obj, frames):
    """Key a walk on the biped: hips forward at SPEED a frame, 0.08 lower than rest, feet
    planted by a law-of-cosines leg solved here, knees forward, feet level. Returns
    {foot bone: [planted frames]}."""
    scene = bpy.context.scene
    pbs = obj.pose.bones
    for pb in pbs:
        pb.rotation_mode = 'QUATERNION'
    rest = {b.name: b for b in obj.data.bones}
    planted = {"LeftFoot": [], "RightFoot": []}
    obj.animation_data_create()
    obj.animation_data.action = bpy.data.actions.new(obj.name + "_walk")
    for f in frames:
        scene.frame_set(int(f))
        pbs["Hips"].location = (0.0, 0.0, 0.0)
        pbs["Hips"].rotation_quaternion = (1, 0, 0, 0)
        # Hips location is in the bone's rest frame (its Y is world Z for this rig).
        world_shift = Vector((0.0, -SPEED * f, -0.08 + 0.01 * math.cos(2 * math.pi * f / (PERIOD / 2))))
        pbs["Hips"].location = rest["Hips"].matrix_local.to_3x3().inverted() @ world_shift
        bpy.context.view_layer.update()
        legs = {}
        for side, offset in (("Left", 0), ("Right", PERIOD // 2)):
            y, z, down = foot_track(f, offset)
            if down:
                planted[side + "Foot"].append(f)
            hip = pbs[side + "UpLeg"].head.copy()
            ankle = Vector((hip.x, y, rest[side + "Foot"].head_local.z + z))
            l1, l2 = rest[side + "UpLeg"].length, rest[side + "Leg"].length
            d = ankle - hip
            dist = d.length
            assert dist < l1 + l2, "walk out of reach on frame %d" % f
            cos_a = (l1 * l1 + dist * dist - l2 * l2) / (2 * l1 * dist)
            along = d.normalized()
            forward = Vector((0, -1, 0))
            perp = (forward - forward.dot(along) * along).normalized()
            a = math.acos(max(-1.0, min(1.0, cos_a)))
            knee = hip + l1 * (math.cos(a) * along + math.sin(a) * perp)
            legs[side] = (hip, knee, ankle)
        for stage in range(3):
            for side, (hip, knee, ankle) in legs.items():
                if stage == 0:
                    pbs[side + "UpLeg"].matrix = _frame_matrix(knee - hip, (1, 0, 0), hip)
                elif stage == 1:
                    pbs[side + "Leg"].matrix = _frame_matrix(ankle - knee, (1, 0, 0), knee)
                else:
                    M = rest[side + "Foot"].matrix_local.copy()
                    M.translation = ankle
                    pbs[side + "Foot"].matrix = M
            bpy.context.view_layer.update()
        for pb in pbs:
            pb.keyframe_insert("rotation_quaternion", frame=f, group=pb.name)
            if pb.name == "Hips":
                pb.keyframe_insert("location", frame=f, group=pb.name)
    return planted
