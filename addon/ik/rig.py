"""From Blender bones to a native IK chain: which bones, what is wrong, the model.

Chain space is armature space. Bone i > 0 hangs from its parent's tail by the
rest transform T(0, -l_{i-1}, 0) M_{i-1}^-1 M_i T(location_i) (M = bone.matrix_local),
which is how Blender poses a child that inherits its parent's rotation. The root's
frame is its parent's evaluated pose matrix carried to the root's rest head
(P.matrix P.matrix_local^-1 M_0 T(location_0)): it does not depend on the rotations
the solver writes, so a solve never invalidates its own signature. Pose scale on
chain bones is not modelled (lengths are rest lengths).
"""
import numpy as np
from mathutils import Matrix

from .. import native
from ..util import matrix_rows

# A bone this much shorter than the chain's longest is "zero length": Blender
# itself deletes bones under 1e-6 when leaving Edit Mode, but keeps 1e-5.
MIN_LENGTH_RATIO = 1e-4

AXES = "xyz"
IK_SETTINGS = ("lock_ik_%s", "use_ik_limit_%s", "ik_min_%s", "ik_max_%s", "ik_stiffness_%s")


class ChainError(Exception):
    """A chain that cannot be solved; the message says why, for the user."""


def chain_bones(obj, tip, chain_length):
    """The chain's pose bones, root first: tip and chain_length - 1 parents (0: all)."""
    pb = obj.pose.bones.get(tip)
    if pb is None:
        raise ChainError("%s has no bone %r" % (obj.name, tip))
    bones = [pb]
    while (chain_length == 0 or len(bones) < chain_length) and bones[-1].parent is not None:
        bones.append(bones[-1].parent)
    if chain_length and len(bones) < chain_length:
        raise ChainError("chain_length %d is longer than the hierarchy: %s has only %d bone%s from the root"
                         % (chain_length, tip, len(bones), "" if len(bones) == 1 else "s"))
    bones.reverse()
    longest = max(b.bone.length for b in bones)
    for b in bones:
        if b.bone.length <= MIN_LENGTH_RATIO * longest:
            raise ChainError("bone %s has zero length (%.3g): IK cannot turn it toward anything"
                             % (b.name, b.bone.length))
    for b in bones[1:]:  # (inherit_scale does not matter: pose scale is not modelled)
        if not b.bone.use_inherit_rotation:
            raise ChainError("bone %s does not inherit its parent's rotation: "
                             "a chain needs bones that follow each other" % b.name)
    return bones


def same_chain(obj, names, chain_length):
    """Whether the bones `names` (root first) are still a chain: each the parent of the next
    (and with chain_length 0, the root still without a parent)."""
    pb = obj.pose.bones.get(names[-1])
    for name in reversed(names):
        if pb is None or pb.name != name:
            return False
        pb = pb.parent
    return chain_length != 0 or pb is None


def _moves_with(obj, bone_names, pose_bone):
    """Whether pose_bone of obj is one of bone_names or hangs below one."""
    while pose_bone is not None:
        if pose_bone.name in bone_names:
            return True
        pose_bone = pose_bone.parent
    return False


def _check_goal(obj, names, goal, bone, what):
    """Problems with a target or pole (goal object, optional bone) for the chain `names`."""
    if goal.type == 'ARMATURE' and bone:
        pb = goal.pose.bones.get(bone)
        if pb is None:
            raise ChainError("the %s armature %s has no bone %r" % (what, goal.name, bone))
        if goal == obj and _moves_with(obj, names, pb):
            raise ChainError("the %s is bone %s of the chain itself (or moves with it)" % (what, bone))
        return
    if goal == obj:
        raise ChainError("the %s is the armature %s itself: name a target bone outside the chain, "
                         "or use another object" % (what, obj.name))
    parent = goal
    while parent is not None:  # an object parented to a chain bone moves with the chain
        if parent.parent == obj and parent.parent_type == 'BONE' and _moves_with(
                obj, names, obj.pose.bones.get(parent.parent_bone)):
            raise ChainError("the %s %s is parented to bone %s of the chain (it moves with it)"
                             % (what, goal.name, parent.parent_bone))
        parent = parent.parent


def check(obj, chain, need_target=True):
    """The chain's pose bones (root first), or raise ChainError saying what is wrong.
    chain: an IK chain's settings (or anything with its attributes)."""
    bones = chain_bones(obj, chain.tip, chain.chain_length)
    if chain.solver == 'LIMB' and len(bones) != 2:
        raise ChainError("the limb solver takes exactly 2 bones; %s's chain has %d" % (chain.tip, len(bones)))
    check_goals(obj, {b.name for b in bones}, chain, need_target)
    return bones


def check_goals(obj, names, chain, need_target=True):
    """Raise ChainError for a missing target, or a target or pole that moves with the chain."""
    if chain.target is not None:
        _check_goal(obj, names, chain.target, chain.target_bone, "target")
    elif need_target:
        raise ChainError("chain %s has no target" % chain.tip)
    if chain.pole is not None:
        _check_goal(obj, names, chain.pole, chain.pole_bone, "pole")


# The per-update math below stays in mathutils: Blender's own matrices are float32, and
# converting a Matrix to numpy costs more (15 us) than the whole product chain.

def goal_position(arm_eval, goal_eval, bone):
    """A target or pole position in the (evaluated) armature's space, as a tuple (x, y, z)."""
    world = goal_eval.matrix_world
    p = world @ goal_eval.pose.bones[bone].head if goal_eval.type == 'ARMATURE' and bone else world.translation
    return (arm_eval.matrix_world.inverted_safe() @ p)[:]


def root_frame(arm_eval, root, posed):
    """Matrix: the armature-space frame of the root before its own rotation (see the module
    doc); as Blender computes it, so possibly scaled: model() makes it rigid.
    posed: {bone name: ((K, 4, 4) frames, index)}, pose matrices of bones solved in this
    update (an earlier chain the root hangs from, not yet evaluated by Blender)."""
    M = root.bone.matrix_local @ Matrix.Translation(root.location)
    if root.parent is None:
        return M
    return _pose_matrix(arm_eval, root.parent, posed) @ root.parent.bone.matrix_local.inverted() @ M


def _pose_matrix(arm_eval, pose_bone, posed):
    """pose_bone.matrix, from `posed` when it or an ancestor is there (then down through the
    bones between by Blender's formula, P.matrix P.matrix_local^-1 M matrix_basis), else as
    Blender evaluated it."""
    between, b = [], pose_bone
    while b is not None and b.name not in posed:
        between.append(b)
        b = b.parent
    if b is None:
        return arm_eval.pose.bones[pose_bone.name].matrix
    frames, j = posed[b.name]
    M = Matrix(frames[j].tolist())
    for x in reversed(between):
        M = M @ x.parent.bone.matrix_local.inverted() @ x.bone.matrix_local @ x.matrix_basis
    return M


def _rotation(A):
    """The rotation nearest to A (float32 matrices are rigid only to ~1e-7)."""
    if not np.isfinite(A).all():  # (the SVD would raise LinAlgError, not a ValueError)
        raise ChainError("a bone of the chain or the armature has a NaN or infinite transform")
    U, _, Vt = np.linalg.svd(A)
    return U @ np.diag([1.0, 1.0, np.linalg.det(U @ Vt)]) @ Vt


def rest_transforms(bones):
    """(N, 4, 4) parent-relative rest transforms (bone 0's is the identity) and (N,) lengths."""
    n = len(bones)
    rest = np.empty((n, 4, 4))
    rest[0] = np.eye(4)
    lengths = np.array([b.bone.length for b in bones], dtype=np.float64)
    M = [matrix_rows(b.bone.matrix_local) for b in bones]
    for i in range(1, n):
        up = np.eye(4)
        up[1, 3] = -lengths[i - 1]
        loc = np.eye(4)
        loc[:3, 3] = bones[i].location
        rest[i] = up @ np.linalg.inv(M[i - 1]) @ M[i] @ loc
        rest[i, :3, :3] = _rotation(rest[i, :3, :3])
    return rest, lengths


def ik_settings(bones):
    """{setting: (N, 3) array} of Blender's per-bone IK settings."""
    return {s: np.array([[getattr(b, s % a) for a in AXES] for b in bones]) for s in IK_SETTINGS}


_POSE_FIELDS = [("location", 3, np.float32)] + [
    (s % a, 1, bool if s.startswith(("lock", "use")) else np.float32) for s in IK_SETTINGS for a in AXES]


def armature_key(obj):
    """Bytes that change whenever a bone's name, rest, length, pose location or IK setting
    does: one foreach_get per field. Parents are not in it (no foreach_get for them):
    same_chain checks those of a chain's bones."""
    bones, pose_bones = obj.data.bones, obj.pose.bones
    n = len(bones)
    parts = ["|".join(bones.keys()).encode()]
    for coll, name, width, dtype in ((bones, "matrix_local", 16, np.float32), (bones, "length", 1, np.float32),
                                     (bones, "use_inherit_rotation", 1, bool),
                                     *((pose_bones, f, w, t) for f, w, t in _POSE_FIELDS)):
        buf = np.empty(n * width, dtype)
        coll.foreach_get(name, buf)
        parts.append(buf.tobytes())
    return b"".join(parts)


def rigid(M):
    """(4, 4) float64: Matrix M with its 3x3 part made the nearest rotation. A scaled
    parent would scale the chain; the native chain wants a rigid frame."""
    A = matrix_rows(M)
    A[:3, :3] = _rotation(A[:3, :3])
    return A


def model(root_frame_, rest, lengths, settings):
    """The native IKChain: rest transforms with the root frame (a Matrix), Blender's IK settings."""
    rest = rest.copy()
    rest[0] = rigid(root_frame_)
    chain = native.IKChain(rest, lengths)
    chain.locked = settings["lock_ik_%s"].astype(bool)
    chain.limits_min = settings["ik_min_%s"].astype(np.float64)
    chain.limits_max = settings["ik_max_%s"].astype(np.float64)
    chain.limited = settings["use_ik_limit_%s"].astype(bool)
    chain.stiffness = settings["ik_stiffness_%s"].astype(np.float64)
    return chain
