"""What a skin is bound to: the bind matrices B_i^-1 taken once by skin_add,
and the vertex -> bone influences read from vertex groups named after bones.

Spaces. Everything is in the mesh's object space, where the stack works:
    B_i^-1 = (Ao L_i)^-1 Mo         at bind time (L_i = bone.matrix_local)
    H_i    = Mo^-1 Ao P_i           each frame   (P_i = pose_bone.matrix)
    M_i    = H_i B_i^-1
With the objects where they were at bind, M_i is exactly the product Blender's
Armature modifier uses (Mo^-1 Ao P_i L_i^-1 Ao^-1 Mo). Moving the armature
object later moves the skin with it, as a skeleton's root does in Maya (a mesh
parented to its armature, the usual rig, behaves the same either way).
"""
import numpy as np

from .. import native
from ..stack.evaluation_context import evaluated
from ..stack.inputs import table_rows
from ..util import matrix_rows


def deform_bones(armature_obj):
    return [b for b in armature_obj.data.bones if b.use_deform]


def bind_inverses(obj, armature_obj, bones):
    """#B by 4 by 4 B_i^-1 for `bones`, from the objects' current placement."""
    arm_world = matrix_rows(evaluated(armature_obj).matrix_world)
    mesh_world = matrix_rows(evaluated(obj).matrix_world)
    return np.array([np.linalg.inv(arm_world @ matrix_rows(b.matrix_local)) @ mesh_world for b in bones])


def bind(obj, settings, armature_obj):
    """Store the bind of obj to armature_obj's deform bones in settings."""
    bones = deform_bones(armature_obj)
    inverses = bind_inverses(obj, armature_obj, bones)
    settings.bones.clear()
    for bone, inverse in zip(bones, inverses):
        item = settings.bones.add()
        item.name = bone.name
        item.bind_inverse = inverse.reshape(-1)


def stored_inverses(settings):
    flat = np.empty(len(settings.bones) * 16, dtype=np.float32)
    settings.bones.foreach_get("bind_inverse", flat)
    return flat.reshape(-1, 4, 4).astype(np.float64)


def pose_matrices(obj, armature_obj, names):
    """#B by 4 by 4 H_i = Mo^-1 Ao P_i of the named bones, from the evaluated pose."""
    arm = evaluated(armature_obj)
    pose_bones = arm.pose.bones
    flat = np.empty(len(pose_bones) * 16, dtype=np.float32)
    pose_bones.foreach_get("matrix", flat)
    # RNA matrices are stored column by column.
    pose = flat.reshape(-1, 4, 4).transpose(0, 2, 1).astype(np.float64)
    pose = pose[_bone_order(pose_bones, names)]
    to_mesh = matrix_rows(evaluated(obj).matrix_world.inverted_safe() @ arm.matrix_world)
    return to_mesh @ pose


_orders = {}  # (pose bone names, bind names) -> their indices; bones are rarely renamed


def _bone_order(pose_bones, names):
    """Indices of `names` in pose_bones; one keys() call when nothing was renamed."""
    key = (tuple(pose_bones.keys()), tuple(names))
    order = _orders.get(key)
    if order is None:
        if len(_orders) > 64:
            _orders.clear()
        at = {name: i for i, name in enumerate(key[0])}
        order = _orders[key] = np.array([at[n] for n in names], dtype=np.intp)
    return order


def unmatched_groups(obj, armature_obj, exempt=()):
    """Names of obj's vertex groups that name no bone of the armature."""
    bones = armature_obj.data.bones
    return [g.name for g in obj.vertex_groups if g.name not in bones and g.name not in exempt]


def influences(ctx, deformer, names):
    """The SkinInfluences of ctx.obj for bones `names` (the bind's order), from
    the vertex groups named after them; normalised as Blender does. Kept in
    the deformer's state until the weights or the bind's bones change."""
    obj = ctx.obj
    table = ctx.inputs.weight_table_of(obj)
    names = tuple(names)
    state = ctx.state(deformer)
    cached = state.get("influences")  # (weight table, bone names, SkinInfluences)
    # The cache holds the table itself: compared by identity, and kept alive
    # so that a new table can never reuse its id.
    if cached is not None and cached[0] is table and cached[1] == names:
        return cached[2]
    slot = {name: i for i, name in enumerate(names)}
    bone_of_group = np.full(max(len(obj.vertex_groups), 1), -1, dtype=np.int32)
    for g in obj.vertex_groups:
        bone_of_group[g.index] = slot.get(g.name, -1)
    offsets, groups, weights = table
    bones = bone_of_group[groups] if len(groups) else groups
    keep = bones >= 0
    rows = table_rows(table)[keep]
    kept_offsets = np.zeros_like(offsets)
    np.cumsum(np.bincount(rows, minlength=len(offsets) - 1), out=kept_offsets[1:])
    result = native.skin_influences(kept_offsets, bones[keep], weights[keep], max(len(names), 1), normalize=True)
    state["influences"] = (table, names, result)
    return result
