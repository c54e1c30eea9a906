"""The retarget bone map: names of the common conventions normalised to (role, side), and
maps found between armatures named in different conventions."""
import os
import sys

import bpy
import pytest

sys.path.insert(0, os.path.dirname(__file__))
import rigs  # noqa: E402
from marionette.mocap import bone_map  # noqa: E402

# name -> (role, side) by hand, from each convention's documentation / files.
CONVENTIONS = {
    # Mixamo (namespace, Left/Right prefixes)
    "mixamorig:Hips": ("hips", ""), "mixamorig:Spine": ("spine", ""), "mixamorig:Spine1": ("spine", ""),
    "mixamorig:Neck": ("neck", ""), "mixamorig:Head": ("head", ""),
    "mixamorig:LeftShoulder": ("shoulder", "L"), "mixamorig:LeftArm": ("upper_arm", "L"),
    "mixamorig:LeftForeArm": ("forearm", "L"), "mixamorig:LeftHand": ("hand", "L"),
    "mixamorig:RightUpLeg": ("thigh", "R"), "mixamorig:RightLeg": ("shin", "R"),
    "mixamorig:RightFoot": ("foot", "R"), "mixamorig:RightToeBase": ("toe", "R"),
    # CMU / Acclaim ASF
    "lhumerus": ("upper_arm", "L"), "rhumerus": ("upper_arm", "R"), "lradius": ("forearm", "L"),
    "lhand": ("hand", "L"), "lclavicle": ("shoulder", "L"), "lfemur": ("thigh", "L"), "rtibia": ("shin", "R"),
    "lfoot": ("foot", "L"), "rtoes": ("toe", "R"), "lowerback": ("spine", ""), "upperback": ("spine", ""),
    "thorax": ("chest", ""), "lowerneck": ("neck", ""), "upperneck": ("neck", ""), "head": ("head", ""),
    # CMU BVH (cgspeed)
    "LeftUpLeg": ("thigh", "L"), "LowerBack": ("spine", ""), "LeftToeBase": ("toe", "L"),
    # Rigify
    "upper_arm.L": ("upper_arm", "L"), "forearm.R": ("forearm", "R"), "hand.L": ("hand", "L"),
    "thigh.R": ("thigh", "R"), "shin.L": ("shin", "L"), "foot.L": ("foot", "L"), "toe.R": ("toe", "R"),
    "shoulder.L": ("shoulder", "L"), "spine": ("spine", ""), "spine.001": ("spine", ""),
    "DEF-upper_arm.L": ("upper_arm", "L"),
    # Unreal / Unity-like and other sides
    "UpperArm_L": ("upper_arm", "L"), "LowerArm_R": ("forearm", "R"), "Thigh_l": ("thigh", "L"),
    "calf_r": ("shin", "R"), "L_UpperArm": ("upper_arm", "L"), "R_Foot": ("foot", "R"),
    "Left_Hand": ("hand", "L"), "hand_right": ("hand", "R"), "Bip01 L UpperArm": ("upper_arm", "L"),
    "Bip01 R Calf": ("shin", "R"), "Pelvis": ("hips", ""), "Chest": ("chest", ""),
}

NO_ROLE = ["root", "lhipjoint", "LHipJoint", "lwrist", "lthumb", "LeftHandIndex1", "HeadTop_End", "Bone",
           "Bone.001", "eye.L", "lowerlip", "leghelper_x", "LeftHip"]


@pytest.mark.parametrize("name", sorted(CONVENTIONS))
def test_conventions_normalise(name):
    assert bone_map.role_of(name) == CONVENTIONS[name]


@pytest.mark.parametrize("name", NO_ROLE)
def test_other_bones_have_no_role(name):
    assert bone_map.role_of(name) is None


def test_chain_indices():
    assert bone_map.canonical("Spine2") == ("spine", "", 2)
    assert bone_map.canonical("spine.003") == ("spine", "", 3)
    assert bone_map.canonical("mixamorig:Neck1") == ("neck", "", 1)


MIXAMO = {"Hips": "mixamorig:Hips", "Spine": "mixamorig:Spine", "Spine1": "mixamorig:Spine1",
          "Neck": "mixamorig:Neck", "Head": "mixamorig:Head"}
CMU = {"Hips": "hips", "Spine": "lowerback", "Spine1": "upperback", "Neck": "lowerneck", "Head": "head"}
for side, s in (("Left", "l"), ("Right", "r")):
    for part in ("Shoulder", "Arm", "ForeArm", "Hand", "UpLeg", "Leg", "Foot", "ToeBase"):
        MIXAMO[side + part] = "mixamorig:" + side + part
    CMU.update({side + "Shoulder": s + "clavicle", side + "Arm": s + "humerus", side + "ForeArm": s + "radius",
                side + "Hand": s + "hand", side + "UpLeg": s + "femur", side + "Leg": s + "tibia",
                side + "Foot": s + "foot", side + "ToeBase": s + "toes"})


def _renamed(names, obj_name):
    rows = [(names[n], p and names[p], h, t, c) for n, p, h, t, c in rigs.BIPED]
    return rigs.armature(obj_name, rows)


@pytest.mark.parametrize("conv_a, conv_b", [(MIXAMO, CMU), (CMU, rigs.RIGIFY), (rigs.RIGIFY, MIXAMO)])
def test_maps_between_conventions(conv_a, conv_b):
    bpy.ops.wm.read_homefile(use_empty=True)
    a, b = _renamed(conv_a, "a"), _renamed(conv_b, "b")
    pairs = bone_map.find_bone_map(a.data.bones, b.data.bones)
    want = {(conv_a[n], conv_b[n]) for n, *_ in rigs.BIPED}
    assert set(pairs) == want
    # Stored on the target by the operator, editable items.
    assert bpy.ops.marionette.retarget_find_bone_map(source="a", target="b") == {'FINISHED'}
    items = b.marionette_retarget.bone_map
    assert {(i.source, i.target) for i in items} == want and all(i.enabled for i in items)
    assert len(a.marionette_retarget.bone_map) == 0


def test_identical_names_win_over_roles():
    bpy.ops.wm.read_homefile(use_empty=True)
    a = rigs.armature("a", [("Hips", None, (0, 0, 1), (0, 0, 1.1), False),
                            ("pelvis", "Hips", (0, 0, 1.1), (0, 0, 1.2), True),
                            ("custom", "pelvis", (0, 0, 1.2), (0, 0, 1.3), True)])
    b = rigs.armature("b", [("pelvis", None, (0, 0, 1), (0, 0, 1.1), False),
                            ("custom", "pelvis", (0, 0, 1.1), (0, 0, 1.2), True)])
    assert bone_map.find_bone_map(a.data.bones, b.data.bones) == [("pelvis", "pelvis"), ("custom", "custom")]


def test_find_bone_map_bad_input():
    bpy.ops.wm.read_homefile(use_empty=True)
    a = rigs.armature("a", [("x1", None, (0, 0, 0), (0, 0, 1), False)])
    rigs.armature("b", [("y1", None, (0, 0, 0), (0, 0, 1), False)])
    for kw in (dict(source="a", target="b"), dict(source="a", target="a"), dict(source="zz", target="b")):
        with pytest.raises(RuntimeError):
            bpy.ops.marionette.retarget_find_bone_map(**kw)
    assert len(a.marionette_retarget.bone_map) == 0
