"""bpy.ops.marionette.retarget: motion onto a target with other proportions, rest pose (A
against T), rolls, rotation modes and bone names; checked against Blender's own evaluation
of both rigs (pose_bone.head/tail after frame_set), never against our own numbers."""
import math
import os
import sys

import bpy
import numpy as np
import pytest
from mathutils import Euler

sys.path.insert(0, os.path.dirname(__file__))
import rigs  # noqa: E402

FRAMES = list(range(1, 41))
MODES = ['QUATERNION', 'XYZ', 'ZXY', 'AXIS_ANGLE', 'YZX', 'ZYX', 'XZY', 'YXZ']


@pytest.fixture
def empty_scene():
    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.context.scene.frame_set(1)


def _pair(rng, scale=1.3, target_name="tgt"):
    """A source biped with fingers and random rolls, randomly animated, and the target: 1.3x,
    Rigify names (fingers keep theirs), A-pose, other random rolls, every rotation mode."""
    bones = rigs.BIPED + rigs.FINGERS
    src = rigs.armature("src", bones, rigs.random_rolls(rng, [b[0] for b in bones]))
    rigs.animate_random(src, rng, FRAMES)
    rows = rigs.target_bones(scale, bones=bones)
    tgt = rigs.armature(target_name, rows, rigs.random_rolls(rng, [b[0] for b in rows]))
    for i, pb in enumerate(tgt.pose.bones):
        pb.rotation_mode = MODES[i % len(MODES)]
    return src, tgt


def _source_names(src):
    return [b.name for b in src.data.bones]


def test_scaled_a_pose_target_gets_the_same_motion(empty_scene, rng):
    src, tgt = _pair(rng)
    before = rigs.action_state(src.animation_data.action)
    source_action = src.animation_data.action
    assert bpy.ops.marionette.retarget(source="src", target="tgt", frame_start=1, frame_end=40,
                                       name="walked") == {'FINISHED'}
    names = _source_names(src)
    ps = rigs.joint_positions(src, FRAMES, names)
    pt = rigs.joint_positions(tgt, FRAMES, [rigs.RIGIFY.get(n, n) for n in names])
    err = np.abs(pt - 1.3 * ps).max()
    assert err <= 1e-4, "target joints differ from 1.3 x the source's by %g" % err
    # The motion is real (the rest pose alone would be far off) ...
    assert np.abs(ps - ps[:1]).max() > 0.2
    # ... and the source is untouched: same action, bit for bit.
    assert src.animation_data.action == source_action
    assert rigs.action_state(source_action) == before
    action = tgt.animation_data.action
    assert action.name == "walked" and action != source_action
    assert len(tgt.marionette_retarget.bone_map) == len(names), "the found map is stored on the target"


def test_twist_follows_the_sources_relative_to_rest(empty_scene, rng):
    """Where the rests point the same way (all but the arms), each bone's twist about its own
    axis relative to its rest (mathutils' swing-twist about Y) is the source's, whatever the
    rolls; the local rotations themselves differ (other rolls), so this is not a copy."""
    src, tgt = _pair(rng)
    assert bpy.ops.marionette.retarget(source="src", target="tgt", frame_start=1, frame_end=40) == {'FINISHED'}
    names = [n for n, *_ in rigs.BIPED if "Arm" not in n and "Hand" not in n]
    differ = 0.0
    for f in FRAMES[::3]:
        bpy.context.scene.frame_set(f)
        for n in names:
            s, t = src.pose.bones[n], tgt.pose.bones[rigs.RIGIFY[n]]
            ls = (s.bone.matrix_local.to_quaternion().inverted() @ s.matrix.to_quaternion())
            lt = (t.bone.matrix_local.to_quaternion().inverted() @ t.matrix.to_quaternion())
            ts, tt = ls.to_swing_twist('Y')[1], lt.to_swing_twist('Y')[1]
            assert abs(math.remainder(ts - tt, 2 * math.pi)) < 1e-4, (n, f, ts, tt)
            differ = max(differ, ls.rotation_difference(lt).angle)
    assert differ > 0.1


def test_keys_follow_each_bone_rotation_mode_without_flips(empty_scene, rng):
    src, tgt = _pair(rng)
    assert bpy.ops.marionette.retarget(source="src", target="tgt", frame_start=1, frame_end=40) == {'FINISHED'}
    action = tgt.animation_data.action
    checked = 0
    for pb in tgt.pose.bones:
        prop = {'QUATERNION': "rotation_quaternion", 'AXIS_ANGLE': "rotation_axis_angle"}.get(pb.rotation_mode,
                                                                                             "rotation_euler")
        path = 'pose.bones["%s"].%s' % (pb.name, prop)
        curves = [action.fcurves.find(path, index=k) for k in range(4 if prop != "rotation_euler" else 3)]
        assert all(c is not None for c in curves), "no %s keys for %s" % (prop, pb.name)
        for other in {"rotation_quaternion", "rotation_euler", "rotation_axis_angle"} - {prop}:
            assert action.fcurves.find('pose.bones["%s"].%s' % (pb.name, other)) is None
        values = np.array([[c.evaluate(f) for c in curves] for f in FRAMES])
        assert all(len(c.keyframe_points) == len(FRAMES) for c in curves)
        if prop == "rotation_quaternion":
            assert (np.sum(values[1:] * values[:-1], -1) > 0).all(), "quaternion sign flips on %s" % pb.name
        elif prop == "rotation_euler":
            # Unwrapped: each frame's angles are the equivalent set nearest the last frame's,
            # as mathutils' to_euler(order, compat) picks it.
            for prev, now in zip(values[:-1], values[1:]):
                rot = Euler(now, pb.rotation_mode).to_matrix()
                nearest = np.array(rot.to_euler(pb.rotation_mode, Euler(prev, pb.rotation_mode)))
                assert np.abs(nearest - now).max() < 1e-3, "Euler jump on %s: %s -> %s" % (pb.name, prev, now)
        checked += 1
    assert checked == len(tgt.pose.bones)


def test_target_placed_elsewhere_keeps_its_place(empty_scene, rng):
    src, tgt = _pair(rng)
    tgt.location = (2.0, -1.0, 0.5)
    bpy.context.view_layer.update()
    assert bpy.ops.marionette.retarget(source="src", target="tgt", frame_start=5, frame_end=30) == {'FINISHED'}
    names = _source_names(src)
    frames = FRAMES[4:30]
    ps = rigs.joint_positions(src, frames, names)
    pt = rigs.joint_positions(tgt, frames, [rigs.RIGIFY.get(n, n) for n in names])
    err = np.abs(pt - (1.3 * ps + np.array([2.0, -1.0, 0.5]))).max()
    assert err <= 1e-4, err
    fc = tgt.animation_data.action.fcurves[0]
    assert tuple(fc.range()) == (5.0, 30.0)
    # Without a range: the source action's.
    bpy.context.scene.frame_set(7)
    assert bpy.ops.marionette.retarget(source="src", target="tgt") == {'FINISHED'}
    assert tuple(tgt.animation_data.action.frame_range) == tuple(src.animation_data.action.frame_range) == (1.0, 40.0)
    assert bpy.context.scene.frame_current == 7, "the current frame is restored"


def test_unmapped_bones_keep_their_rest(empty_scene, rng):
    src, tgt = _pair(rng)
    bpy.ops.marionette.retarget_find_bone_map(source="src", target="tgt")
    items = tgt.marionette_retarget.bone_map
    for item in items:
        if item.target == "forearm.L":
            item.enabled = False
    assert bpy.ops.marionette.retarget(source="src", target="tgt", frame_start=1, frame_end=40) == {'FINISHED'}
    action = tgt.animation_data.action
    assert not [fc for fc in action.fcurves if '"forearm.L"' in fc.data_path]
    for f in (3, 17, 33):
        bpy.context.scene.frame_set(f)
        pb = tgt.pose.bones["forearm.L"]
        parent = pb.parent
        rest_offset = parent.bone.matrix_local.inverted() @ pb.bone.matrix_local
        got = np.array(pb.matrix)
        want = np.array(parent.matrix @ rest_offset)
        assert np.abs(got - want).max() < 1e-5


def test_planted_feet_hold_with_contacts_and_skate_without(empty_scene):
    frames = list(range(1, 81))
    src = rigs.armature("src", rigs.BIPED)
    planted = rigs.animate_walk(src, frames)
    legs = {"LeftUpLeg": 1.25, "RightUpLeg": 1.25, "LeftLeg": 0.9, "RightLeg": 0.9}
    tgt = rigs.armature("tgt", rigs.target_bones(1.0, a_pose=False, segment_scale=legs),
                        rigs.random_rolls(np.random.default_rng(5), rigs.RIGIFY.values()))
    source_walk = rigs.joint_positions(src, frames, ["LeftFoot", "Hips"])
    assert np.abs(source_walk[[f - 1 for f in planted["LeftFoot"][:20]], 0, 0]
                  - source_walk[0, 0, 0]).max() < 1e-5, "the source's foot is planted"

    assert bpy.ops.marionette.retarget(source="src", target="tgt", frame_start=1, frame_end=80) == {'FINISHED'}
    free = rigs.joint_positions(tgt, frames, ["foot.L", "hips", "shin.L"])
    # Root motion: the source's displacement times the ratio of hip-to-ankle lengths.
    ratio = (0.43 * 1.25 + 0.42 * 0.9) / (0.43 + 0.42)
    hips_rest = np.array(tgt.data.bones["hips"].head_local)
    src_rest = np.array(src.data.bones["Hips"].head_local)
    err = np.abs(free[:, 1, 0] - hips_rest - ratio * (source_walk[:, 1, 0] - src_rest)).max()
    assert err < 1e-5, "root motion off by %g" % err

    assert bpy.ops.marionette.retarget(source="src", target="tgt", frame_start=1, frame_end=80,
                                       use_contacts=True) == {'FINISHED'}
    contacts = [(c.bone, c.frame_start, c.frame_end) for c in tgt.marionette_retarget.contacts]
    left = [(a, b) for bone, a, b in contacts if bone == "foot.L"]
    assert len(left) == 2 and {bone for bone, _, _ in contacts} == {"foot.L", "foot.R"}
    held_joints = rigs.joint_positions(tgt, frames, ["foot.L", "shin.L"])
    held = held_joints[:, 0, 0]
    # The IK bends the same knee the same way (no flip: it moves about as far as the foot is
    # corrected), and the foot keeps its retargeted direction.
    assert np.linalg.norm(held_joints[:, 1, 0] - free[:, 2, 0], axis=1).max() < 0.06
    foot_dir = lambda J: J[:, 0, 1] - J[:, 0, 0]  # noqa: E731
    assert np.abs(foot_dir(held_joints) - foot_dir(free)).max() < 1e-5
    planted_runs = [(1, 23), (40, 63)]
    for (a, b), (pa, pb) in zip(left, planted_runs):
        # Detected from speed and height: the planted frames, plus the slow, low start of the swing.
        assert a <= pa and pb <= b <= pb + 3, (a, b)
        seg = held[a - 1:b]
        drift = np.linalg.norm(seg - seg.mean(0), axis=1).max()
        assert drift <= 1e-3, "planted foot moves %g over %d-%d" % (drift, a, b)
        skate = free[pa - 1:pb, 0, 0]
        assert np.linalg.norm(skate - skate.mean(0), axis=1).max() > 5e-3, "without contacts the foot must skate"
    # Outside the contacts and their blend the pose is the plain retarget's.
    outside = [f - 1 for f in frames if all(f < a - 3 or f > b + 3 for _, a, b in contacts if _ == "foot.L")]
    assert outside and np.abs(held[outside] - free[outside, 0, 0]).max() < 1e-5


def test_edited_contacts_are_the_ones_held(empty_scene):
    frames = list(range(1, 81))
    src = rigs.armature("src", rigs.BIPED)
    rigs.animate_walk(src, frames)
    legs = {"LeftUpLeg": 1.25, "RightUpLeg": 1.25, "LeftLeg": 0.9, "RightLeg": 0.9}
    tgt = rigs.armature("tgt", rigs.target_bones(1.0, a_pose=False, segment_scale=legs))
    assert bpy.ops.marionette.retarget_detect_contacts(source="src", target="tgt", frame_start=1,
                                                       frame_end=80) == {'FINISHED'}
    contacts = tgt.marionette_retarget.contacts
    assert len(contacts) >= 4
    for c in contacts:
        c.enabled = c.bone == "foot.L" and c.frame_start > 30
    edited = next(c for c in contacts if c.enabled)
    edited.frame_start, edited.frame_end = 44, 58
    assert bpy.ops.marionette.retarget(source="src", target="tgt", frame_start=1, frame_end=80,
                                       use_contacts=True, contacts_from='STORED') == {'FINISHED'}
    assert [(c.frame_start, c.frame_end) for c in tgt.marionette_retarget.contacts if c.enabled] == [(44, 58)]
    held = rigs.joint_positions(tgt, frames, ["foot.L"])[:, 0, 0]
    seg = held[43:58]
    assert np.linalg.norm(seg - seg.mean(0), axis=1).max() <= 1e-3
    first = held[0:23]  # the first stance was switched off: it skates again
    assert np.linalg.norm(first - first.mean(0), axis=1).max() > 5e-3


def test_bad_input_reports_and_changes_nothing(empty_scene, rng):
    src, tgt = _pair(rng)
    other = rigs.armature("other", [("bone_a", None, (0, 0, 0), (0, 0, 1), False),
                                    ("bone_b", "bone_a", (0, 0, 1), (0, 0, 2), True)])
    mesh = bpy.data.objects.new("mesh", bpy.data.meshes.new("mesh"))
    bpy.context.scene.collection.objects.link(mesh)
    actions = set(bpy.data.actions)
    cases = [dict(source="nope", target="tgt"), dict(source="src", target="nope"), dict(source="src", target="src"),
             dict(source="src", target="mesh"), dict(source="src", target="other"),
             dict(source="src", target="tgt", frame_start=30, frame_end=10)]
    for kw in cases:
        kw.setdefault("frame_start", 1)
        kw.setdefault("frame_end", 40)
        with pytest.raises(RuntimeError):
            bpy.ops.marionette.retarget(**kw)
        assert set(bpy.data.actions) == actions, kw
        assert tgt.animation_data is None and other.animation_data is None
        assert len(tgt.marionette_retarget.bone_map) == 0 and len(other.marionette_retarget.bone_map) == 0
    with pytest.raises(RuntimeError):  # contacts need a foot
        bpy.ops.marionette.retarget(source="src", target="other", use_contacts=True)
    with pytest.raises(RuntimeError):  # stored contacts asked for, none stored
        bpy.ops.marionette.retarget(source="src", target="tgt", use_contacts=True, contacts_from='STORED')
    assert set(bpy.data.actions) == actions and tgt.animation_data is None


def test_cmu_source_with_a_constraint_onto_a_rig_with_a_root_bone(empty_scene, rng):
    """Another pair of conventions (CMU/Acclaim names onto Mixamo's), the source's evaluated pose
    (a Copy Rotation constraint at half influence on top of its keys) and a target whose hips
    hang from an unmapped root bone lying on the ground, turned, away from the origin."""
    from test_bone_map import CMU, MIXAMO
    src = rigs.armature("src", [(CMU[n], p and CMU[p], h, t, c) for n, p, h, t, c in rigs.BIPED],
                        rigs.random_rolls(rng, CMU.values()))
    rigs.animate_random(src, rng, FRAMES)
    c = src.pose.bones["upperback"].constraints.new('COPY_ROTATION')
    c.target, c.subtarget, c.influence = src, "lfemur", 0.5
    rows = [(MIXAMO[n], MIXAMO[p] if p else "root", h, t, c)
            for n, p, h, t, c in rigs.target_bones(1.3, a_pose=True, rename=None)]
    tgt = rigs.armature("tgt", [("root", None, (0.5, 0.3, 0.0), (0.5, 0.8, 0.0), False)] + rows,
                        rigs.random_rolls(rng, ["root"] + [r[0] for r in rows]))
    assert bpy.ops.marionette.retarget(source="src", target="tgt", frame_start=1, frame_end=40) == {'FINISHED'}
    assert not [fc for fc in tgt.animation_data.action.fcurves if '"root"' in fc.data_path]
    names = [CMU[n] for n, *_ in rigs.BIPED]
    ps = rigs.joint_positions(src, FRAMES, names)
    pt = rigs.joint_positions(tgt, FRAMES, [MIXAMO[n] for n, *_ in rigs.BIPED])
    err = np.abs(pt - 1.3 * ps).max()
    assert err <= 1e-4, err
    bpy.context.scene.frame_set(10)
    assert np.abs(np.array(tgt.pose.bones["root"].matrix) - np.array(tgt.data.bones["root"].matrix_local)).max() < 1e-6


class _Layout:
    """A stand-in for a panel's layout (-b has no window to draw in) that checks every item
    it is given as Blender's UI would: properties exist on their data, operators and lists
    are registered, operator properties set exist."""

    def __init__(self):
        self.items = []

    def _sub(self, *a, **k):
        return self

    column = row = box = split = _sub

    def label(self, **k):
        self.items.append(("label", k.get("text")))

    def prop(self, data, name, **k):
        assert name in data.bl_rna.properties, "no property %s on %s" % (name, data)
        self.items.append(("prop", name))

    def prop_search(self, data, name, search_data, search_name, **k):
        assert name in data.bl_rna.properties and search_name in search_data.bl_rna.properties
        self.items.append(("prop_search", name))

    def operator(self, idname, **k):
        module, name = idname.split(".")
        op = getattr(getattr(bpy.ops, module), name)
        props = op.get_rna_type().properties

        class Props:
            def __setattr__(self, key, value):
                assert key in props, "%s has no property %s" % (idname, key)
        self.items.append(("operator", idname))
        return Props()

    def template_list(self, listtype, list_id, data, name, active_data, active_name, **k):
        assert hasattr(bpy.types, listtype), listtype
        assert name in data.bl_rna.properties and active_name in active_data.bl_rna.properties
        self.items.append(("list", listtype))


def test_panel_draws_every_item(empty_scene, rng):
    src, tgt = _pair(rng)
    panel_type = bpy.types.MARIONETTE_PT_mocap_retarget
    picks = bpy.context.scene.marionette_retarget
    layout = _Layout()
    panel_type.draw(type("P", (), {"layout": layout})(), bpy.context)
    assert ("label", "Choose the target armature") in layout.items  # nothing picked yet
    picks.source, picks.target = src, tgt
    bpy.ops.marionette.retarget_find_bone_map()  # the panel's pickers
    assert bpy.ops.marionette.retarget_detect_contacts() == {'FINISHED'}  # none in a random motion
    contact = tgt.marionette_retarget.contacts.add()
    contact.bone, contact.frame_start, contact.frame_end = "foot.L", 3, 9
    layout = _Layout()
    panel_type.draw(type("P", (), {"layout": layout})(), bpy.context)
    kinds = {k for k, _ in layout.items}
    assert {("list", "MARIONETTE_UL_bone_map"), ("list", "MARIONETTE_UL_contacts"),
            ("operator", "marionette.retarget")} <= set(layout.items) and "prop" in kinds
    for ui_list, coll in (("MARIONETTE_UL_bone_map", "bone_map"), ("MARIONETTE_UL_contacts", "contacts")):
        items = getattr(tgt.marionette_retarget, coll)
        assert len(items)
        row = _Layout()
        getattr(bpy.types, ui_list).draw_item(None, bpy.context, row, tgt.marionette_retarget, items[0], 0, None,
                                              "", 0)
        assert row.items
    # The pickers drive the retarget too.
    assert bpy.ops.marionette.retarget(frame_start=1, frame_end=10) == {'FINISHED'}
    assert tgt.animation_data.action is not None


def test_panel_and_operators_are_registered():
    assert bpy.types.MARIONETTE_PT_mocap_retarget.bl_parent_id == "MARIONETTE_PT_mocap"
    assert hasattr(bpy.types, "MARIONETTE_UL_bone_map") and hasattr(bpy.types, "MARIONETTE_UL_contacts")
    for op in ("retarget", "retarget_find_bone_map", "retarget_detect_contacts"):
        assert hasattr(bpy.ops.marionette, op)
