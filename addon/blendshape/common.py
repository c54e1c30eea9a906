"""Shared by the blendshape operators: key reading, keyframe writing."""
import bpy
import numpy as np

from ..stack.inputs import key_positions
from ..util import matrix_rows, value_path


def reference_positions(obj):
    """#V by 3 float64 positions of the reference (basis) key."""
    return key_positions(obj.data.shape_keys.reference_key).astype(np.float64)


def evaluated_local_positions(obj, depsgraph):
    """#V by 3 float64 object-space positions of obj's evaluated mesh."""
    ev = obj.evaluated_get(depsgraph)
    mesh = ev.to_mesh()
    try:
        co = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
        mesh.vertices.foreach_get("co", co)
    finally:
        ev.to_mesh_clear()
    return co.reshape(-1, 3).astype(np.float64)


def evaluated_world_positions(obj, depsgraph):
    """#V by 3 float64 world positions of obj's evaluated mesh."""
    m = matrix_rows(obj.evaluated_get(depsgraph).matrix_world)
    return evaluated_local_positions(obj, depsgraph) @ m[:3, :3].T + m[:3, 3]


def to_object_space(obj, world):
    inv = np.linalg.inv(matrix_rows(obj.matrix_world))
    return world @ inv[:3, :3].T + inv[:3, 3]


def keyframe_values(key, blocks, frames, values):
    """Insert keyframes of blocks[i].value = values[f, i] at frames[f] (replacing keys there)."""
    if key.animation_data is None:
        key.animation_data_create()
    ad = key.animation_data
    if ad.action is None:
        ad.action = bpy.data.actions.new(key.name + " Action")
    for i, block in enumerate(blocks):
        path = value_path(block)
        fc = ad.action.fcurves.find(path) or ad.action.fcurves.new(path, action_group="Shape Keys")
        for f, frame in enumerate(frames):
            fc.keyframe_points.insert(float(frame), float(values[f, i]), options={"FAST"})
        fc.update()
    key.update_tag()
