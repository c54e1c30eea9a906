"""Shared by the blendshape operators: progress, key reading, keyframe writing."""
import bpy
import numpy as np

from ..stack.inputs import key_positions


class Progress:
    """window_manager progress (when there is a window) plus a console line per step."""

    def __init__(self, context, total, what):
        self.wm = context.window_manager if context.window is not None else None
        self.total, self.what = max(int(total), 1), what
        if self.wm is not None:
            self.wm.progress_begin(0, self.total)

    def step(self, i, detail=""):
        if self.wm is not None:
            self.wm.progress_update(i)
        print("marionette: %s %d/%d %s" % (self.what, i, self.total, detail))

    def end(self):
        if self.wm is not None:
            self.wm.progress_end()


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
    m = np.array(obj.evaluated_get(depsgraph).matrix_world, dtype=np.float64)
    return evaluated_local_positions(obj, depsgraph) @ m[:3, :3].T + m[:3, 3]


def to_object_space(obj, world):
    inv = np.linalg.inv(np.array(obj.matrix_world, dtype=np.float64))
    return world @ inv[:3, :3].T + inv[:3, 3]


def keyframe_values(key, blocks, frames, values):
    """Insert keyframes of blocks[i].value = values[f, i] at frames[f] (replacing keys there)."""
    if key.animation_data is None:
        key.animation_data_create()
    ad = key.animation_data
    if ad.action is None:
        ad.action = bpy.data.actions.new(key.name + " Action")
    for i, block in enumerate(blocks):
        path = 'key_blocks["%s"].value' % bpy.utils.escape_identifier(block.name)
        fc = ad.action.fcurves.find(path) or ad.action.fcurves.new(path, action_group="Shape Keys")
        for f, frame in enumerate(frames):
            fc.keyframe_points.insert(float(frame), float(values[f, i]), options={"FAST"})
        fc.update()
    key.update_tag()
