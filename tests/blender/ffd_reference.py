"""An independent FFD for the tests: a plain trivariate Bernstein sum in numpy
(scipy's binomials), written without looking at the native kernel."""
import numpy as np
from scipy.special import comb


def bernstein(degree, t):
    i = np.arange(degree + 1)
    return comb(degree, i) * t[:, None] ** i * (1.0 - t[:, None]) ** (degree - i)


def lattice_arrays(lattice_obj, depsgraph):
    ev = lattice_obj.evaluated_get(depsgraph).data
    rest = np.array([p.co[:] for p in lattice_obj.data.points])
    deformed = np.array([p.co_deform[:] for p in ev.points])
    dims = (lattice_obj.data.points_u, lattice_obj.data.points_v, lattice_obj.data.points_w)
    return rest, deformed, dims


def ffd(positions, mesh_obj, lattice_obj, depsgraph):
    """Deform object-space `positions` of mesh_obj by lattice_obj; outside vertices stay."""
    rest, deformed, (nu, nv, nw) = lattice_arrays(lattice_obj, depsgraph)
    to_lat = np.array(lattice_obj.matrix_world.inverted() @ mesh_obj.matrix_world)
    p = positions @ to_lat[:3, :3].T + to_lat[:3, 3]
    lo, hi = rest.min(axis=0), rest.max(axis=0)
    stu = (p - lo) / (hi - lo)
    inside = np.all((stu >= 0) & (stu <= 1), axis=1)
    bu, bv, bw = bernstein(nu - 1, stu[:, 0]), bernstein(nv - 1, stu[:, 1]), bernstein(nw - 1, stu[:, 2])
    grid = deformed.reshape(nw, nv, nu, 3)  # u fastest
    q = np.einsum("ni,nj,nk,kjid->nd", bu, bv, bw, grid)
    q = np.where(inside[:, None], q, p)
    back = np.linalg.inv(to_lat)
    return q @ back[:3, :3].T + back[:3, 3]
