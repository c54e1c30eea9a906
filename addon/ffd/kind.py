"""The FFD deformer kind: a Bernstein (Bezier) volume driven by a Blender Lattice.

Positional like Blender's Lattice modifier: vertices are placed in the
lattice's rest grid through the current lattice and mesh transforms, so a
moved, rotated or scaled lattice works, and moving the lattice object moves
the region it deforms. Degree per axis = points - 1 (Sederberg-Parry).
"""
import numpy as np

from .. import native
from ..stack.evaluation_context import evaluated
from ..stack.kinds import DeformerKind
from ..util import matrix_rows
from .settings import MarionetteFFDSettings

MIN_POINTS, MAX_POINTS = 2, 64


_grid_bounds = {}  # (lattice name_full, points) -> (corners, min, max) of the rest grid, read outside Edit Mode


def grid_bounds(lattice_obj):
    """(min, max) corners of the lattice's rest grid, lattice-local.

    The rest grid is regular and axis-aligned (co = f + i d per axis), so its
    first and last points are opposite corners: two reads, not #P.
    Blender 3.4 returns garbage for LatticePoint.co while the lattice is in
    Edit Mode (its getter indexes the wrong point array), so the bounds are
    read in Object Mode and remembered; Blender spaces new grids one unit
    apart around the origin, which is the fallback."""
    lat = lattice_obj.data
    dims = (lat.points_u, lat.points_v, lat.points_w)
    key = (lat.name_full, dims)
    if not lat.is_editmode:
        points = lat.points
        first, last = points[0].co[:], points[len(points) - 1].co[:]
        corners = (tuple(map(min, first, last)), tuple(map(max, first, last)))
        known = _grid_bounds.get(key)
        if known is None or known[0] != corners:  # arrays made once per change, not per read
            _grid_bounds[key] = (corners, np.array(corners[0], dtype=np.float64),
                                 np.array(corners[1], dtype=np.float64))
    if key not in _grid_bounds:
        half = 0.5 * (np.array(dims, dtype=np.float64) - 1)
        return -half, half
    return _grid_bounds[key][1:]


def deformed_points(lattice_obj):
    """#P by 3 float64 deformed lattice-local points, u fastest, from the
    evaluated lattice: its shape keys and Edit Mode changes count, as for
    Blender's Lattice modifier."""
    points = evaluated(lattice_obj).data.points
    deformed = np.empty(len(points) * 3, dtype=np.float32)
    points.foreach_get("co_deform", deformed)
    return deformed.reshape(-1, 3).astype(np.float64)


def mesh_to_lattice(obj, lattice_obj):
    return matrix_rows(evaluated(lattice_obj).matrix_world.inverted_safe() @ evaluated(obj).matrix_world)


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

    def lattice_state(self, ctx, deformer):
        """(mesh -> lattice matrix, points per axis, grid min, grid max, deformed points),
        read once per evaluation."""
        def read():
            lat_obj = deformer.control
            lat = lat_obj.data
            lo, hi = grid_bounds(lat_obj)
            return (mesh_to_lattice(ctx.obj, lat_obj), (lat.points_u, lat.points_v, lat.points_w), lo, hi,
                    deformed_points(lat_obj))
        return ctx.memo(deformer, read)

    def reads(self, obj, deformer):
        return (deformer.control,) if deformer.control else ()  # its lattice

    def signature(self, ctx, deformer):
        matrix, dims, lo, hi, points = self.lattice_state(ctx, deformer)
        s = self.settings(deformer)
        return (matrix.tobytes(), dims, lo.tobytes(), hi.tobytes(), points.tobytes(), s.outside, s.falloff)

    def deform(self, ctx, deformer, positions, out):
        matrix, dims, lo, hi, points = self.lattice_state(ctx, deformer)
        s = self.settings(deformer)
        native.ffd(positions, matrix, dims, points, lo, hi, outside=s.outside, falloff=s.falloff, out=out)

    def draw(self, layout, deformer):
        s = self.settings(deformer)
        row = layout.row(align=True)
        row.prop(s, "outside", text="")
        row.prop(s, "falloff")


KIND = FFDKind()
