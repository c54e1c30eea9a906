"""The LIMB solver on a Blender armature, seen through Blender's evaluated pose bones:
exact against the law of cosines (mathutils), the pole sets the bend plane (and
agrees with Blender's own IK constraint with a pole), stretched and folded limbs."""
import math

import bpy
import numpy as np
import pytest
from mathutils import Vector

from ik_common import add_chain, joints, settle


@pytest.fixture
def limb(open_fixture):
    open_fixture("ik")
    obj, chain = add_chain("test_limb", "target_limb", solver='LIMB', pole="pole_limb", chain_length=2)
    return obj, chain


def _place(name, p):
    bpy.data.objects[name].location = p


def test_reachable_targets_are_exact(limb, rng):
    obj, chain = limb
    l1, l2 = (b.length for b in obj.data.bones)
    root = Vector(joints(obj)[0])
    for _ in range(40):
        d = rng.uniform(abs(l1 - l2) + 0.02, l1 + l2 - 0.02)
        target = root + Vector(rng.normal(size=3)).normalized() * d
        pole = root + Vector(rng.uniform(-3, 3, 3))
        _place("target_limb", target)
        _place("pole_limb", pole)
        settle()
        P = [Vector(p) for p in joints(obj)]
        assert (P[2] - target).length < 1e-6, (P[2] - target).length
        assert chain.error < 1e-6 and not chain.problem
        # The knee angle is the law of cosines' interior angle.
        interior = math.acos((l1 * l1 + l2 * l2 - d * d) / (2 * l1 * l2))
        assert abs((P[0] - P[1]).angle(P[2] - P[1]) - interior) < 1e-4
        # Bone lengths are kept (Blender's pose matrices are rigid here).
        assert abs((P[1] - P[0]).length - l1) < 1e-6 and abs((P[2] - P[1]).length - l2) < 1e-6


def test_pole_sets_bend_plane_and_side(limb, rng):
    obj, _ = limb
    root = Vector(joints(obj)[0])
    for _ in range(30):
        target = root + Vector(rng.normal(size=3)).normalized() * rng.uniform(0.8, 1.6)
        pole = root + Vector(rng.uniform(-3, 3, 3))
        _place("target_limb", target)
        _place("pole_limb", pole)
        settle()
        knee = Vector(joints(obj)[1])
        normal = (target - root).cross(pole - root).normalized()
        assert abs(normal.dot(knee - root)) < 1e-5
        u = (target - root).normalized()
        side = lambda v: (v - root) - u * u.dot(v - root)
        assert side(knee).dot(side(pole)) > 0


def test_agrees_with_blender_ik_constraint_with_pole(limb, rng):
    # Blender's IK constraint on the copy (pole angle 90 degrees, its convention for a
    # knee hinged on X) puts the knee where Marionette does, within Blender's tolerance.
    obj, _ = limb
    theirs = bpy.data.objects["blender_limb"]
    root = Vector(joints(obj)[0])
    for _ in range(8):
        _place("target_limb", root + Vector(rng.normal(size=3)).normalized() * rng.uniform(0.9, 1.7))
        _place("pole_limb", root + Vector(rng.uniform(-3, 3, 3)))
        settle()
        assert np.abs(joints(obj) - joints(theirs)).max() < 1e-3


@pytest.mark.parametrize("distance", [2.5, 10.0, 1e4])
def test_out_of_reach_straightens_toward_target(limb, distance):
    obj, chain = limb
    root = Vector(joints(obj)[0])
    direction = Vector((0.3, -0.5, 0.8)).normalized()
    _place("target_limb", root + direction * distance)
    settle()
    P = [Vector(p) for p in joints(obj)]
    assert np.isfinite(joints(obj)).all()
    assert (P[2] - P[0]).normalized().dot(direction) > 1 - 1e-6
    assert (P[1] - P[0]).angle(P[2] - P[1]) < 1e-3
    assert abs(chain.error - (distance - sum(b.length for b in obj.data.bones))) < 1e-4 * distance


@pytest.mark.parametrize("where", ["root", "near_root", "on_pole_line"])
def test_folded_and_degenerate_give_no_nan(limb, where):
    obj, chain = limb
    root = Vector(joints(obj)[0])
    pole = Vector(bpy.data.objects["pole_limb"].location)
    target = {"root": root, "near_root": root + Vector((1e-9, 0, 0)),
              "on_pole_line": root + (pole - root).normalized() * 1.2}[where]
    _place("target_limb", target)
    settle()
    assert np.isfinite(joints(obj)).all() and math.isfinite(chain.error) and not chain.problem
    for pb in obj.pose.bones:
        assert all(math.isfinite(v) for v in (*pb.rotation_quaternion, *pb.rotation_euler))
