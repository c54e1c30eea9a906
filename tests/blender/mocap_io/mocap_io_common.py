"""Helpers of the mocap_io suite: the generated takes, Blender's own BVH importer as the
oracle (its 'rU' open patched for Python 3.11), world joint positions read from Blender."""

import bpy
import numpy as np

from mocap_testing import SOURCE, TO_BLENDER, blender_import, clear_scene, mg, size  # noqa: F401  (shared)


def counts():
    return len(bpy.data.objects), len(bpy.data.armatures), len(bpy.data.actions)


def marionette_import(path, **options):
    assert bpy.ops.marionette.bvh_import(filepath=path, **options) == {'FINISHED'}
    return bpy.context.active_object


def world_positions(obj, names, frames):
    """(len(frames), len(names), 3) world positions of the named pose bones' heads after frame_set."""
    index = [obj.pose.bones.find(n) for n in names]
    assert min(index) >= 0, "missing bones"
    head = np.empty(len(obj.pose.bones) * 3, dtype=np.float32)
    out = []
    for f in frames:
        bpy.context.scene.frame_set(int(f))
        obj.pose.bones.foreach_get("head", head)
        out.append(head.reshape(-1, 3)[index])
    m = np.array(obj.matrix_world, dtype=np.float64)
    return np.array(out, dtype=np.float64) @ m[:3, :3].T + m[:3, 3]


def oracle_positions(take):
    """The generator's numpy forward kinematics (take.h's formula), in Blender's axes."""
    return mg.world_positions(take) @ TO_BLENDER.T


def assert_same_positions(got, want, relative=1e-5):
    assert got.shape == want.shape
    err = np.abs(got - want).max() / size(want)
    assert err <= relative, "positions differ by %.3g of the skeleton's size (> %g)" % (err, relative)


def curve_values(action, bone, prop):
    """(K, n) key values of pose.bones[bone].prop, and (K,) their frames."""
    path = 'pose.bones["%s"].%s' % (bpy.utils.escape_identifier(bone), prop)
    curves = sorted((c for c in action.fcurves if c.data_path == path), key=lambda c: c.array_index)
    assert curves, "no F-curve %s" % path
    values, frames = [], None
    for c in curves:
        co = np.empty(len(c.keyframe_points) * 2, dtype=np.float32)
        c.keyframe_points.foreach_get("co", co)
        frames = co[0::2].astype(np.float64)
        values.append(co[1::2])
    return np.array(values, dtype=np.float64).T, frames
