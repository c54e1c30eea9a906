"""Corrective shapes driven by joint angles (the course notes' shape blend).

A corrective links a shape key to one rotation channel of a bone:
    beta = clamp((theta - theta0) / (theta_max - theta0), 0, 1)
and adds beta * (key - its relative key) to the skin's input, in the rest
frame, before skinning, so the bones carry the correction. theta is the
bone's pose rotation relative to its rest (pose_bone.matrix_basis) as Euler
angles in the bone's own Euler order (XYZ for quaternion and axis-angle
bones). The key's own slider still adds on top; leave it at 0 for a purely
driven corrective (corrective_add sets it so).
"""
import math

import numpy as np

from ..stack.evaluation_context import evaluated
from ..stack.inputs import key_positions

_AXIS = {'ROT_X': 0, 'ROT_Y': 1, 'ROT_Z': 2}


def angle(armature_obj, corrective):
    """theta: the channel's Euler angle of the bone's evaluated pose rotation."""
    pose_bone = evaluated(armature_obj).pose.bones[corrective.bone]
    order = pose_bone.rotation_mode if len(pose_bone.rotation_mode) == 3 else 'XYZ'
    return pose_bone.matrix_basis.to_euler(order)[_AXIS[corrective.channel]]


def beta(armature_obj, corrective):
    span = corrective.angle_full - corrective.angle_rest
    return min(max((angle(armature_obj, corrective) - corrective.angle_rest) / span, 0.0), 1.0)


def check(obj, deformer, settings):
    keys = obj.data.shape_keys
    for c in settings.correctives:
        if keys is None or c.shape_key not in keys.key_blocks:
            return "%s: corrective shape key %r does not exist on %s" % (deformer.name, c.shape_key, obj.name)
        if c.bone not in deformer.control.pose.bones:
            return "%s: corrective bone %r does not exist on %s" % (deformer.name, c.bone, deformer.control.name)
        if math.isclose(c.angle_full, c.angle_rest, abs_tol=1e-6):
            return "%s: corrective %r needs different rest and full angles" % (deformer.name, c.shape_key)
    return None


def betas(ctx, deformer):
    """Every corrective's beta, computed once per evaluation."""
    return ctx.memo(deformer, lambda: [beta(deformer.control, c) for c in deformer.skin.correctives], "betas")


def signature(ctx, deformer):
    """The correctives' betas (the pose matrices already cover the angles'
    source, but a changed range or key must re-evaluate too)."""
    return tuple((c.shape_key, c.bone, c.channel, b)
                 for c, b in zip(deformer.skin.correctives, betas(ctx, deformer)))


def delta(ctx, deformer, name):
    """#V by 3 float32 key - its relative key, kept in the deformer's state."""
    obj = ctx.obj
    deltas = ctx.state(deformer).setdefault("corrective deltas", {})  # key name -> delta
    cached = deltas.get(name)
    if cached is None or len(cached) != len(obj.data.vertices):
        block = obj.data.shape_keys.key_blocks[name]
        cached = deltas[name] = key_positions(block) - key_positions(block.relative_key)
    return cached


def apply(ctx, deformer, positions):
    """positions plus every corrective's beta * delta (positions itself when none is on)."""
    out = positions
    for c, b in zip(deformer.skin.correctives, betas(ctx, deformer)):
        if b > 0.0:
            out = out + np.float32(b) * delta(ctx, deformer, c.shape_key)
    return out


def draw(layout, obj, deformer, settings):
    box = layout.box()
    row = box.row()
    row.label(text="Correctives", icon='SHAPEKEY_DATA')
    row.operator("marionette.skin_corrective_add", text="", icon='ADD')
    for i, c in enumerate(settings.correctives):
        col = box.column(align=True)
        row = col.row(align=True)
        if obj.data.shape_keys is not None:
            row.prop_search(c, "shape_key", obj.data.shape_keys, "key_blocks", text="")
        else:
            row.prop(c, "shape_key", text="")
        op = row.operator("marionette.skin_corrective_remove", text="", icon='X')
        op.index = i
        row = col.row(align=True)
        row.prop_search(c, "bone", deformer.control.data, "bones", text="")
        row.prop(c, "channel", text="")
        row = col.row(align=True)
        row.prop(c, "angle_rest")
        row.prop(c, "angle_full")
