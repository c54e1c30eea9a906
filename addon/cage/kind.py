"""The spline-cage deformer kind: a mesh bound to the smooth surface of a cage.

The control object is a mesh whose faces are the control net: its Catmull-Clark
limit surface (OpenSubdiv, as Blender's Subdivision Surface at infinite level)
or bicubic Bezier patches. Every vertex was bound (marionette.cage_add) to its
closest surface point (face, u, v) with an offset; each evaluation re-evaluates
the surface there for the evaluated cage, placed in the mesh's space through
both objects' matrices, and moves the vertex with its point (binding.py).

Blending across patches: none is needed, and none is done. Each vertex follows
one surface point. Its offset is normal to the surface wherever the closest
point is inside the surface (the closest-point condition); the normal part is
rebuilt along the deformed normal, scaled by the square root of the local area
change (so a uniformly scaled cage scales the mesh, as Green coordinates do),
and tangential parts (beyond open boundaries and sharp creases) are carried by
the surface's differential a Du + b Dv, the same vector whichever face's
parametrisation holds the point. The limit surface and its normal are
continuous across patch boundaries (C2, C1 at extraordinary vertices, G1
through Gregory end caps), so vertices either side of a boundary move
continuously: no seams (tests/blender/cage/test_cage.py, test_no_seams_*).
What is not continuous is the closest point itself across a medial axis
(e.g. over the opening of an open cage): bind meshes that lie on one side of
the surface, as with Blender's Surface Deform.
"""
from ..stack.kinds import DeformerKind
from . import binding, topology
from .settings import MarionetteCageSettings


class CageKind(DeformerKind):
    id = 'CAGE'
    label = "Spline Cage"
    icon = 'MOD_MESHDEFORM'
    add_operator = "marionette.cage_add"
    control_types = ('MESH',)
    settings_attr = "cage"
    Settings = MarionetteCageSettings

    def check(self, obj, deformer):
        problem = super().check(obj, deformer)
        if problem:
            return problem
        if deformer.control == obj:
            return "%s: the cage can't be the deformed mesh itself" % deformer.name
        return binding.problem(obj, deformer)

    def cage_positions(self, ctx, deformer):
        """The evaluated cage in mesh space, read once per evaluation."""
        return ctx.memo(deformer, lambda: binding.cage_positions(ctx.obj, deformer.control))

    def reads(self, obj, deformer):
        return (deformer.control,) if deformer.control else ()  # its cage mesh

    def signature(self, ctx, deformer):
        s = self.settings(deformer)
        record = binding.info(ctx.obj, s)
        try:
            cage = self.cage_positions(ctx, deformer).tobytes()
        except topology.TopologyError as ex:
            cage = str(ex)  # deform() reports it
        return (s.binding, int(record["generation"]), topology.crease_key(*topology.creases(deformer.control.data)),
                s.max_distance, s.falloff, cage)

    def deform(self, ctx, deformer, positions, out):
        try:
            st = binding.state(ctx.obj, deformer)
            controls = topology.controls(self.cage_positions(ctx, deformer), st.patches)
        except topology.TopologyError as ex:
            raise ValueError(str(ex)) from None
        st.deform(controls, positions, out)

    def draw(self, layout, deformer):
        s = self.settings(deformer)
        row = layout.row(align=True)
        row.prop(s, "surface", text="")
        if s.surface == 'CATMULL_CLARK':
            row.prop(s, "boundary_smooth", text="")
        row = layout.row(align=True)
        row.prop(s, "max_distance")
        row.prop(s, "falloff")
        layout.operator("marionette.cage_rebind", icon='FILE_REFRESH')

    def removed(self, obj, deformer):
        binding.remove(obj, self.settings(deformer))


KIND = CageKind()
