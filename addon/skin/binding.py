"""What a skin is bound to: the bind matrices B_i^-1 taken once by skin_add,
and the vertex -> bone influences read from vertex groups named after bones;
and the skinning matrices M_i of each evaluation, in the deformer's bind space.

Spaces. The stack works in the mesh's object space (Mo: the mesh object's
world matrix, Ao the armature object's, P_i = pose_bone.matrix, L_i =
bone.matrix_local, all as evaluated now; a subscript b: at bind time).
    ARMATURE (Blender's Armature modifier, the default): the bones act in the
        armature object's space, C = Ao^-1 Mo taking the mesh there:
            M_i = C^-1 (P_i L_i^-1) C
        P_i L_i^-1 is Blender's own pose_bone.matrix_channel, so the rest pose
        is read live as the modifier reads it, and the stored bind is unused.
        Moving the armature object leaves an unparented mesh where it is.
    WORLD (Maya's skinCluster): the bones act in world space from the bind,
            B_i^-1 = (Ao_b L_i)^-1 Mo_b  (stored),   M_i = Mo^-1 Ao P_i B_i^-1,
        so moving the armature object by T moves the mesh by T in world space.
With the objects where they were at bind the two are the same product, and a
mesh parented to its armature (the usual rig) keeps C, so it agrees either way.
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


def skinning(ctx, deformer, names):
    """(M, frame) for the bind's bones `names`, from the evaluated objects: M the
    #B by 4 by 4 skinning matrices M_i and frame None, M acting in the mesh's
    object space; or, for DQS and BLEND in ARMATURE space when C is not a
    similarity (a non-uniformly scaled or sheared armature or mesh object), M
    the armature-space P_i L_i^-1 and frame C: a dual quaternion blend commutes
    with moving, turning and uniformly scaling its space, not with this, and
    Blender blends in the armature's space."""
    settings = deformer.skin
    arm = ctx.evaluated(deformer.control)
    field = "matrix" if settings.bind_space == 'WORLD' else "matrix_channel"
    return from_pose(settings, _bone_matrices(arm.pose.bones, field, names), arm.matrix_world,
                     ctx.evaluated(ctx.obj).matrix_world)


def from_pose(settings, pose, arm_world, mesh_world):
    """skinning's (M, frame) from #B by 4 by 4 float64 pose matrices (P_i for a WORLD bind,
    else P_i L_i^-1) and the armature's and mesh's world matrices (mathutils Matrices):
    from Blender's evaluation, or from a prediction of it (rig_predict.py)."""
    if settings.bind_space == 'WORLD':
        to_mesh = matrix_rows(mesh_world.inverted_safe() @ arm_world)
        return native.skin_matrices(to_mesh @ pose, stored_inverses(settings)), None
    channels = pose
    to_arm = matrix_rows(arm_world.inverted_safe() @ mesh_world)
    if settings.method != 'LBS' and not _similarity(to_arm):
        return channels, to_arm
    return matrix_rows(mesh_world.inverted_safe() @ arm_world) @ channels @ to_arm, None


def _similarity(m):
    """Whether affine m's 3x3 part is a rotation (or reflection) times a uniform scale."""
    a = m[:3, :3]
    gram = a.T @ a
    scale = np.trace(gram) / 3.0
    return np.abs(gram - scale * np.eye(3)).max() <= 1e-5 * scale


def _bone_matrices(pose_bones, field, names):
    """#B by 4 by 4 float64 matrices `field` of the pose bones `names`, in that order."""
    flat = np.empty(len(pose_bones) * 16, dtype=np.float32)
    pose_bones.foreach_get(field, flat)
    # RNA matrices are stored column by column.
    return flat.reshape(-1, 4, 4).transpose(0, 2, 1).astype(np.float64)[_bone_order(pose_bones, names)]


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
