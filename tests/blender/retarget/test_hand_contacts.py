"""Hand contacts: a source whose left hand rests on a table at mid height (well above where it
hangs) while the body sways and turns, the hand placed through Blender's own
pose_bone.matrix; retargeted onto a target with other arm and leg lengths, an A-pose rest and
other rolls. Positions are Blender's evaluation of the keyed target (pose_bone.head after
frame_set), never our own numbers."""
import math
import os
import sys

import bpy
import numpy as np
import pytest
from mathutils import Quaternion, Vector

sys.path.insert(0, os.path.dirname(__file__))
import rigs  # noqa: E402

FRAMES = list(range(1, 61))
REST = (20, 40)              # the hand lies on the table over these frames (inclusive)
TABLE = Vector((0.28, -0.15, 1.05))  # mid height: the hand hangs near z = 0.95 at the lowest
HANG = Vector((0.06, -0.08, -0.48))  # the hanging wrist, from the shoulder
REACH = 8                    # frames to reach the table and to leave it
LIMBS = {"LeftArm": 1.25, "LeftForeArm": 0.8, "RightArm": 1.25, "RightForeArm": 0.8,
         "LeftUpLeg": 1.3, "RightUpLeg": 1.3}
ARM = ["hand.L", "forearm.L", "upper_arm.L"]


@pytest.fixture
def scene_pair():
    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.context.scene.frame_set(1)
    src = rigs.armature("src", rigs.BIPED)
    _animate(src)
    tgt = rigs.armature("tgt", rigs.target_bones(1.0, a_pose=True, segment_scale=LIMBS),
                        rigs.random_rolls(np.random.default_rng(7), rigs.RIGIFY.values()))
    return src, tgt


def _ease(s):
    return (1.0 - math.cos(math.pi * min(max(s, 0.0), 1.0))) / 2.0


def _animate(obj):
    """Key the body swaying and turning on the hips, and the left arm reaching from hanging
    onto TABLE, resting there over REST, and back, by a law-of-cosines arm (elbow back and out)."""
    scene = bpy.context.scene
    pbs = obj.pose.bones
    for pb in pbs:
        pb.rotation_mode = 'QUATERNION'
    rest = obj.data.bones
    hips_rest = rest["Hips"].matrix_local.to_3x3().inverted()
    obj.animation_data_create()
    obj.animation_data.action = bpy.data.actions.new("src_table")
    for f in FRAMES:
        scene.frame_set(f)
        shift = Vector((0.04 * math.sin(2 * math.pi * f / 36), 0.06 * math.sin(2 * math.pi * f / 48),
                        -0.03 + 0.02 * math.cos(2 * math.pi * f / 24)))
        pbs["Hips"].location = hips_rest @ shift
        pbs["Hips"].rotation_quaternion = Quaternion((0, 1, 0), math.radians(8) * math.sin(2 * math.pi * f / 30))
        bpy.context.view_layer.update()
        shoulder = pbs["LeftArm"].head.copy()
        on = _ease((f - REST[0] + REACH) / REACH) if f <= REST[1] else 1.0 - _ease((f - REST[1]) / REACH)
        wrist = (shoulder + HANG).lerp(TABLE, on)
        l1, l2 = rest["LeftArm"].length, rest["LeftForeArm"].length
        d = wrist - shoulder
        assert d.length < 0.98 * (l1 + l2), "out of reach on frame %d" % f
        along = d.normalized()
        pole = Vector((1, 1, 0)).normalized()
        perp = (pole - pole.dot(along) * along).normalized()
        a = math.acos((l1 * l1 + d.length ** 2 - l2 * l2) / (2 * l1 * d.length))
        elbow = shoulder + l1 * (math.cos(a) * along + math.sin(a) * perp)
        pbs["LeftArm"].matrix = rigs._frame_matrix(elbow - shoulder, (0, 0, 1), shoulder)
        bpy.context.view_layer.update()
        pbs["LeftForeArm"].matrix = rigs._frame_matrix(wrist - elbow, (0, 0, 1), elbow)
        bpy.context.view_layer.update()
        M = rest["LeftHand"].matrix_local.copy()
        M.translation = wrist
        pbs["LeftHand"].matrix = M
        bpy.context.view_layer.update()
        for pb in pbs:
            pb.keyframe_insert("rotation_quaternion", frame=f, group=pb.name)
        pbs["Hips"].keyframe_insert("location", frame=f, group="Hips")


def _retarget(**kw):
    assert bpy.ops.marionette.retarget(source="src", target="tgt", frame_start=FRAMES[0], frame_end=FRAMES[-1],
                                       **kw) == {'FINISHED'}
    return rigs.joint_positions(bpy.data.objects["tgt"], FRAMES, ARM)[:, :, 0]  # (F, 3, 3) heads


def _spread(P):
    return float(np.linalg.norm(P - P.mean(0), axis=-1).max())


def _bend(J):
    """Unit offsets (F, 3) of the elbow from the shoulder-wrist line: which way the arm bends."""
    wrist, elbow, shoulder = J[:, 0], J[:, 1], J[:, 2]
    u = (wrist - shoulder) / np.linalg.norm(wrist - shoulder, axis=-1, keepdims=True)
    e = elbow - shoulder
    e -= np.sum(e * u, -1, keepdims=True) * u
    return e / np.linalg.norm(e, axis=-1, keepdims=True)


def test_hand_resting_on_a_table_is_detected_and_held(scene_pair):
    src, tgt = scene_pair
    a, b = REST
    source = rigs.joint_positions(src, FRAMES, ["LeftHand", "Hips"])
    assert np.abs(source[a - 1:b, 0, 0] - np.array(TABLE)).max() < 1e-5, "the source's hand rests on the table"
    assert source[:, 0, 0, 2].min() < TABLE.z - 0.08, "the table is above where the hand hangs"
    assert np.ptp(source[a - 1:b, 1, 0], 0).max() > 0.05, "the body moves while the hand rests"

    free = _retarget()
    assert _spread(free[a - 1:b, 0]) > 5e-3, "without contacts the target's hand must drift"

    held = _retarget(use_contacts=True, use_hands=True)
    # The hanging hand may count too where the swaying body is slow; one contact is the table's.
    found = [(c.frame_start, c.frame_end) for c in tgt.marionette_retarget.contacts if c.bone == "hand.L"]
    table = [(fa, fb) for fa, fb in found if fa <= b and fb >= a]
    assert len(table) == 1, found
    (fa, fb), = table
    assert abs(fa - a) <= 2 and abs(fb - b) <= 2, (fa, fb)
    assert _spread(held[a - 1:b, 0]) <= 1e-3, "held hand moves %g" % _spread(held[a - 1:b, 0])
    # The elbow bends the same way (no flip) and moves about as far as the hand is corrected.
    assert (np.sum(_bend(held) * _bend(free), -1) > 0.9).all()
    assert np.linalg.norm(held[:, 1] - free[:, 1], axis=-1).max() < 0.05
    outside = [f - 1 for f in FRAMES if all(f < ca - 3 or f > cb + 3 for ca, cb in found)]
    assert outside and np.abs(held[outside] - free[outside]).max() < 1e-5


def test_hand_rule_finds_a_raised_rest_and_leaves_out_a_slow_departure():
    """The foot rule (within `height` of the lowest over the take) cannot see a hand resting
    above where it hangs; the hand rule finds it, ending where a slow slide away leaves the
    spot by more than `height` (closed form: 0.05 / 0.008 m a frame = 6 frames on)."""
    from marionette.mocap import contacts
    t = np.arange(60.0)
    p = np.zeros((60, 3))
    p[:, 2] = 0.9 + 0.3 * np.array([_ease((f - 12) / 8) for f in t])  # reaches z = 1.2 on frame 20
    p[41:, 0] = 0.008 * (t[41:] - 40)  # then slides off at 0.19 m/s: slower than 0.5 limb lengths/s
    assert not any(a <= 25 and b >= 35 for a, b in contacts.detect(p, 24, 0.5))
    runs = contacts.detect(p, 24, 0.5, support=True)
    assert any(abs(a - 20) <= 1 and b == 46 for a, b in runs), runs


def test_an_edited_hand_contact_is_the_one_held(scene_pair):
    src, tgt = scene_pair
    free = _retarget()
    assert bpy.ops.marionette.retarget_detect_contacts(source="src", target="tgt", frame_start=FRAMES[0],
                                                       frame_end=FRAMES[-1], use_hands=True) == {'FINISHED'}
    items = tgt.marionette_retarget.contacts
    a, b = REST
    for c in items:  # keep only the table's contact, and move it inside the rest
        c.enabled = c.bone == "hand.L" and c.frame_start <= b and c.frame_end >= a
    assert sum(c.enabled for c in items) == 1
    edited = next(c for c in items if c.enabled)
    edited.frame_start, edited.frame_end = 25, 34
    held = _retarget(use_contacts=True, contacts_from='STORED')
    assert [(c.bone, c.frame_start, c.frame_end) for c in items if c.enabled] == [("hand.L", 25, 34)]
    assert _spread(held[24:34, 0]) <= 1e-3
    # Held at the mean of the plain retarget over the edited range, not over the detected one.
    assert np.linalg.norm(held[24:34, 0].mean(0) - free[24:34, 0].mean(0)) < 1e-4
    kept = [f - 1 for f in FRAMES if f < 22 or f > 37]  # beyond the edit and its 3-frame blend
    assert np.abs(held[kept] - free[kept]).max() < 1e-5
    assert _spread(free[19:40, 0]) > 5e-3  # so frames 20-21 and 38-40, left free, do move
