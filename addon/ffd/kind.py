"""The FFD deformer kind: a Bernstein (Bezier) volume driven by a Blender Lattice.

Positional like Blender's Lattice modifier: vertices are placed in the
lattice's rest grid through the current lattice and mesh transforms, so a
moved, rotated or scaled lattice works, and moving the lattice object moves
the region it deforms. Degree per axis = points - 1 (Sederberg-Parry).
"""
import numpy as np

from .. import native
from ..stack.evaluation_context import depsgraph, evaluated
from ..stack.kinds import DeformerKind
from .settings import MarionetteFFDSettings

MIN_POINTS, MAX_POINTS = 2, 64


def lattice_points(lattice_obj):
    """(rest #P by 3, deformed #P by 3) float64 lattice-local points, u fastest.

    The deformed points come from the evaluated lattice, so the lattice's own
    shape keys and Edit Mode changes count, as for Blender's Lattice modifier."""
    evaluated = lattice_obj.evaluated_get(depsgraph()).data
    n = len(evaluated.points)
    rest = np.empty(n * 3, dtype=np.float32)
    deformed = np.empty(n * 3, dtype=np.float32)
    lattice_obj.data.points.foreach_get("co", rest)
    evaluated.points.foreach_get("co_deform", deformed)
    return rest.reshape(-1, 3).astype(np.float64), deformed.reshape(-1, 3).astype(np.float64)


def mesh_to_lattice(obj, lattice_obj):
    return np.array(evaluated(lattice_obj).matrix_world.inverted_safe() @ evaluated(obj).matrix_world,
                    dtype=np.float64)


class FFDKind(DeformerKind):
    id = 'FFD'
    label = "FFD Lattice"
    icon = 'MOD_LATTICE'
    add_operator = "marionette.ffd_add"
    control_types = ('LATTICE',)
    settings_attr = "ffd"
    Settings = MarionetteFFDSettings

    def check(self, obj, deformer):
        problem = super().check(obj, deformer)
        if problem:
            return problem
        lat = deformer.control.data
        dims = (lat.points_u, lat.points_v, lat.points_w)
        if min(dims) < MIN_POINTS or max(dims) > MAX_POINTS:
            return "%s: lattice %s has %dx%dx%d points; each axis needs %d to %d" % (
                deformer.name, deformer.control.name, *dims, MIN_POINTS, MAX_POINTS)
        return None

    def signature(self, obj, deformer):
        lat_obj = deformer.control
        lat = lat_obj.data
        rest, deformed = lattice_points(lat_obj)
        s = self.settings(deformer)
        return (mesh_to_lattice(obj, lat_obj).tobytes(), lat.points_u, lat.points_v, lat.points_w, rest.tobytes(), deformed.tobytes(),
                s.outside, s.falloff)

    def deform(self, obj, deformer, positions, out):
        lat_obj = deformer.control
        lat = lat_obj.data
        rest, deformed = lattice_points(lat_obj)
        s = self.settings(deformer)
        native.ffd(positions, mesh_to_lattice(obj, lat_obj), (lat.points_u, lat.points_v, lat.points_w),
                   deformed, rest.min(axis=0), rest.max(axis=0),
                   outside=s.outside, falloff=s.falloff, out=out)

    def draw(self, layout, deformer):
        s = self.settings(deformer)
        row = layout.row(align=True)
        row.prop(s, "outside", text="")
        row.prop(s, "falloff")


KIND = FFDKind()
