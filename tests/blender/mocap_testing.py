"""What the mocap suites share: the take generator (scripts/mocap_generate.py: an independent
writer and numpy forward kinematics), Blender's own BVH importer as the oracle (its 'rU' open
patched for Python 3.11, as /work/shared platform facts measured), the axis change and a
clean scene."""
import builtins
import os
import sys

import bpy
import numpy as np

SOURCE = os.environ.get("MARIONETTE_SOURCE",
                        os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))
sys.path.insert(0, os.path.join(SOURCE, "scripts"))
import mocap_generate as mg  # noqa: E402

# BVH (x, y, z) -> Blender (x, -z, y): Blender's importer with its default axes (forward -Z, up Y).
TO_BLENDER = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


def clear_scene(frames=None):
    """No objects, armatures or actions; 24 fps; frame 1 (and the scene's range set to frames)."""
    for collection in (bpy.data.objects, bpy.data.armatures, bpy.data.actions):
        for block in list(collection):
            collection.remove(block)
    scene = bpy.context.scene
    scene.render.fps, scene.render.fps_base = 24, 1.0
    if frames is not None:
        scene.frame_start, scene.frame_end = frames[0], frames[-1]
    scene.frame_set(1)


def blender_import(path, **options):
    """The file through Blender's bundled importer (default axes unless options say); returns
    its armature object."""
    import addon_utils
    addon_utils.enable("io_anim_bvh", default_set=True)
    from io_anim_bvh import import_bvh
    import_bvh.open = lambda f, mode="r", *a, **k: builtins.open(f, mode.replace("U", ""), *a, **k)
    assert bpy.ops.import_anim.bvh(filepath=path, **options) == {'FINISHED'}
    return bpy.context.active_object


def size(positions):
    """The skeleton's size: the largest extent of its joints over the take."""
    return float(np.ptp(positions.reshape(-1, 3), axis=0).max())
