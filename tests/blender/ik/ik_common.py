"""Helpers shared by the IK add-on suites: adding chains, settling the depsgraph,
and reading what Blender evaluated (world-space joints of an armature)."""
import bpy
import numpy as np
from mathutils import Euler, Matrix, Vector

from conftest import make_active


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


def reachable_target(rng, obj, spread=0.5):
    """A world-space point that some pose of obj's chain puts the tip on (FK by mathutils:
    M_i = M_{i-1} (B_{i-1}.matrix_local^-1 B_i.matrix_local) R_i, random R_i)."""
    M, parent = obj.matrix_world.copy(), None
    for b in obj.data.bones:
        local = b.matrix_local if parent is None else parent.matrix_local.inverted() @ b.matrix_local
        M = M @ local @ Euler(rng.uniform(-spread, spread, 3), 'YZX').to_matrix().to_4x4()
        parent = b
    return Vector((M @ Matrix.Translation((0, parent.length, 0))).translation)


def rotations(obj):
    """Every pose bone's rotation values (all modes), to see that nothing changed."""
    return [(pb.rotation_mode, tuple(pb.rotation_quaternion), tuple(pb.rotation_euler),
             tuple(pb.rotation_axis_angle)) for pb in obj.pose.bones]
