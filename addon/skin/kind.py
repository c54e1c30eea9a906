"""The skin deformer kind: LBS, DQS or a per-vertex blend of both, driven by
a Blender armature, with corrective shapes driven by joint angles.

Each evaluation computes M_i = H_i B_i^-1 once per bone (binding.py) and the
native kernel evaluates v'' = sum_i w_i M_i v' for the stack's input v' (rest,
shape keys and every deformer above). Correctives are added to v' first, in
the rest frame, so the skin carries them with the bones.
"""
import numpy as np

from .. import native
from ..stack.evaluation_context import EvaluationContext
from ..stack.kinds import DeformerKind
from . import binding, correctives
from .settings import MarionetteSkinBone, MarionetteSkinCorrective, MarionetteSkinSettings


class SkinKind(DeformerKind):
    id = 'SKIN'
    label = "Skin"
    icon = 'MOD_ARMATURE'
    add_operator = "marionette.skin_add"
    control_types = ('ARMATURE',)
    settings_attr = "skin"
    Settings = MarionetteSkinSettings
    nested_settings = (MarionetteSkinBone, MarionetteSkinCorrective)

    def check(self, obj, deformer):
        if deformer.control is None:
            return "%s: its armature was deleted (bind it again with Add Skin)" % deformer.name
        problem = super().check(obj, deformer)
        if problem:
            return problem
        s = self.settings(deformer)
        arm = deformer.control
        if len(s.bones) == 0:
            return "%s: not bound to %s (use Rebind)" % (deformer.name, arm.name)
        present = set(arm.data.bones.keys())  # keys(): one call, not a lookup per bone
        missing = [name for name in s.bones.keys() if name not in present]
        if missing:
            return ("%s: bone %s no longer exists on %s (renamed or deleted?); rename it back, "
                    "or rename its vertex group and Rebind" % (deformer.name, ", ".join(repr(m) for m in missing), arm.name))
        if s.method == 'BLEND' and s.blend_vertex_group not in obj.vertex_groups:
            return "%s: BLEND needs a blend vertex group; %r is not one of %s's groups" % (
                deformer.name, s.blend_vertex_group, obj.name)
        return correctives.check(obj, deformer, s)

    def pose(self, ctx, deformer):
        """(bone names of the bind, #B by 4 by 4 posed H_i), read once per evaluation."""
        def read():
            names = self.settings(deformer).bones.keys()
            return names, binding.pose_matrices(ctx.obj, deformer.control, names)
        return ctx.memo(deformer, read)

    def reads(self, obj, deformer):
        return (deformer.control,) if deformer.control else ()  # its armature (posed by IK, perhaps)

    def signature(self, ctx, deformer):
        s = self.settings(deformer)
        return (self.pose(ctx, deformer)[1].tobytes(), s.method, s.blend_vertex_group,
                correctives.signature(ctx, deformer))

    def matrices(self, ctx, deformer):
        names, pose = self.pose(ctx, deformer)
        return names, native.skin_matrices(pose, binding.stored_inverses(self.settings(deformer)))

    def deform(self, ctx, deformer, positions, out):
        s = self.settings(deformer)
        names, skin = self.matrices(ctx, deformer)
        table = binding.influences(ctx, deformer, names)
        source = correctives.apply(ctx, deformer, positions)
        if s.method == 'LBS':
            native.lbs(source, skin, table, out=out)
        elif s.method == 'DQS':
            native.dqs(source, skin, table, out=out)
        else:
            blend = ctx.inputs.weights_of(ctx.obj, s.blend_vertex_group, False)
            native.skin_blend(source, skin, table, blend, out=out)

    def draw(self, layout, deformer):
        s = self.settings(deformer)
        obj = deformer.id_data
        layout.prop(s, "method")
        if s.method == 'BLEND':
            layout.prop_search(s, "blend_vertex_group", obj, "vertex_groups", text="Blend Group")
        row = layout.row(align=True)
        row.label(text="%d bones bound" % len(s.bones), icon='BONE_DATA')
        row.operator("marionette.skin_rebind", text="Rebind", icon='FILE_REFRESH')
        correctives.draw(layout, obj, deformer, s)


KIND = SkinKind()


def normals(obj, deformer_name=None):
    """Skinned unit vertex normals (#V by 3 float32) of obj's skin deformer, for
    exporters: the rest normals blended as directions by the same weights and
    matrices, then renormalised (LBS by the blended cofactor, DQS by rotation)."""
    stack = obj.marionette.deformers
    deformer = next((d for d in stack if d.kind == 'SKIN' and deformer_name in (None, d.name)), None)
    if deformer is None:
        raise ValueError("%s has no skin deformer%s" % (obj.name, " named %r" % deformer_name if deformer_name else ""))
    problem = KIND.check(obj, deformer)
    if problem:
        raise ValueError(problem)
    mesh = obj.data
    rest = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", rest)
    rest_normals = np.empty_like(rest)
    mesh.vertices.foreach_get("normal", rest_normals)
    ctx = EvaluationContext(obj)  # read the pose as it is now
    names, skin = KIND.matrices(ctx, deformer)
    table = binding.influences(ctx, deformer, names)
    s = KIND.settings(deformer)
    rest, rest_normals = rest.reshape(-1, 3), rest_normals.reshape(-1, 3)
    if s.method == 'LBS':
        return native.lbs(rest, skin, table, normals=rest_normals)[1]
    if s.method == 'DQS':
        return native.dqs(rest, skin, table, normals=rest_normals)[1]
    blend = ctx.inputs.weights_of(obj, s.blend_vertex_group, False)
    return native.skin_blend(rest, skin, table, blend, normals=rest_normals)[1]
