"""Helpers shared by the IK add-on suites: adding chains, settling the depsgraph,
and reading what Blender evaluated (world-space joints of an armature)."""
import os
import sys

import bpy
import numpy as np

from conftest import SOURCE, make_active

sys.path.insert(0, os.path.join(SOURCE, "scripts"))
from fixtures.ik import random_tip as reachable_target  # noqa: E402,F401  (mathutils FK)


def add_chain(obj_name, target, **kw):
    """ik_add on the tip (last) bone of armature obj_name; returns (obj, chain)."""
    obj = bpy.data.objects[obj_name]
    make_active(obj)
    obj.data.bones.active = obj.data.bones[-1]
    assert bpy.ops.marionette.ik_add(target=target, **kw) == {'FINISHED'}
    return obj, obj.marionette_ik.chains[-1]


def settle():
    """One update: the handler solves and writes, and Blender evaluates the written pose
    within the same update (it runs a second pass when a handler tagged anything)."""
    bpy.context.view_layer.update()


def joints(obj):
    """(N + 1, 3) evaluated world-space bone heads, then the tip's tail."""
    e = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    W = e.matrix_world
    pts = [W @ pb.head for pb in e.pose.bones] + [W @ e.pose.bones[-1].tail]
    return np.array([tuple(p) for p in pts], dtype=np.float64)


def target_position(name):
    e = bpy.data.objects[name].evaluated_get(bpy.context.evaluated_depsgraph_get())
    return np.array(e.matrix_world.translation, dtype=np.float64)


def tip_error(obj, target):
    return float(np.linalg.norm(joints(obj)[-1] - target_position(target)))


def reach(obj):
    return sum(b.length for b in obj.data.bones)


def rotations(obj):
    """Every pose bone's rotation values (all modes), to see that nothing changed."""
    return [(pb.rotation_mode, tuple(pb.rotation_quaternion), tuple(pb.rotation_euler),
             tuple(pb.rotation_axis_angle)) for pb in obj.pose.bones]
