"""marionette.native.ffd against Blender's own Lattice modifier.

A 2x2x2 lattice with KEY_LINEAR interpolation is exactly the degree-1 Bernstein
volume (trilinear), so Blender's modifier is an independent oracle for the
kernel: same positional mapping M = lattice.matrix_world^-1 @ mesh.matrix_world,
same normalisation by the rest grid, same deformed-minus-rest displacement.

Outside the lattice Blender clamps the control-point indices, i.e. a vertex takes
the displacement of the closest point of the box (with no falloff): that is our
outside='CLAMPED', falloff=0, so that mode is compared on every vertex, and
'UNAFFECTED' on the vertices inside the box only.

Remark (not a test): for more points per axis Blender's lattice is a piecewise
(KEY_LINEAR: trilinear, KEY_BSPLINE: uniform cubic B-spline) volume, not one
Bezier volume of degree points - 1, so a 4x4x4 KEY_BSPLINE lattice deforms
differently from our tricubic Bernstein kernel by design.
"""
import bpy
import numpy as np
import pytest


def clear_scene():
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    for block in (bpy.data.meshes, bpy.data.lattices):
        for item in list(block):
            block.remove(item)


def positions(mesh):
    co = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    return co.reshape(-1, 3)


def evaluated(obj):
    depsgraph = bpy.context.evaluated_depsgraph_get()
    ev = obj.evaluated_get(depsgraph)
    mesh = ev.to_mesh()
    co = positions(mesh).copy()
    ev.to_mesh_clear()
    return co


@pytest.fixture
def scene(rng):
    """An ico sphere and a 2x2x2 KEY_LINEAR lattice, both rotated, scaled and
    moved, the lattice covering most but not all of the sphere, its points moved."""
    clear_scene()
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=4, radius=1.0)
    obj = bpy.context.active_object
    obj.location = (0.3, -0.2, 0.15)
    obj.rotation_euler = (0.2, 0.45, -0.3)
    obj.scale = (1.1, 0.9, 1.05)

    lat = bpy.data.lattices.new("kernel_lattice")
    lat.points_u, lat.points_v, lat.points_w = 2, 2, 2
    lat.interpolation_type_u = lat.interpolation_type_v = lat.interpolation_type_w = 'KEY_LINEAR'
    lat_obj = bpy.data.objects.new("kernel_lattice", lat)
    bpy.context.scene.collection.objects.link(lat_obj)
    lat_obj.location = (0.2, -0.1, 0.05)
    lat_obj.rotation_euler = (0.35, -0.25, 0.6)
    lat_obj.scale = (1.9, 1.7, 2.3)
    offsets = rng.normal(scale=0.15, size=(len(lat.points), 3))
    for p, o in zip(lat.points, offsets):
        p.co_deform = (p.co[0] + o[0], p.co[1] + o[1], p.co[2] + o[2])

    mod = obj.modifiers.new("Lattice", 'LATTICE')
    mod.object = lat_obj
    bpy.context.view_layer.update()
    yield obj, lat_obj
    clear_scene()


def kernel_args(obj, lat_obj):
    lat = lat_obj.data
    rest = np.array([p.co[:] for p in lat.points])  # lattice-local rest grid
    control = np.array([p.co_deform[:] for p in lat.points])
    matrix = np.array(lat_obj.matrix_world.inverted() @ obj.matrix_world)
    return dict(matrix=matrix, points=(lat.points_u, lat.points_v, lat.points_w), control=control,
                grid_min=rest.min(axis=0), grid_max=rest.max(axis=0))


def inside_mask(rest, args):
    m = args["matrix"]
    local = rest.astype(np.float64) @ m[:3, :3].T + m[:3, 3]
    x = (local - args["grid_min"]) / (args["grid_max"] - args["grid_min"])
    return np.all((x > 1e-4) & (x < 1 - 1e-4), axis=1), np.any((x < -1e-4) | (x > 1 + 1e-4), axis=1)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_inside_vertices_match_blender_lattice_modifier(native, scene, dtype):
    obj, lat_obj = scene
    rest = positions(obj.data)
    args = kernel_args(obj, lat_obj)
    inside, outside = inside_mask(rest, args)
    assert inside.sum() > 100 and outside.sum() > 20  # both kinds present: the check is live
    want = evaluated(obj)
    assert np.abs(want - rest).max() > 0.05  # the lattice really deforms the mesh
    got = native.ffd(rest.astype(dtype), outside='UNAFFECTED', **args)
    assert got.dtype == dtype
    assert np.abs(got[inside] - want[inside]).max() < 1e-5
    assert np.array_equal(got[outside], rest[outside].astype(dtype))


def test_clamped_matches_blender_everywhere(native, scene):
    obj, lat_obj = scene
    rest = positions(obj.data)
    got = native.ffd(rest, outside='CLAMPED', **kernel_args(obj, lat_obj))
    assert np.abs(got - evaluated(obj)).max() < 1e-5


def test_out_buffer_in_place_like_the_hot_path(native, scene):
    # Blender hands float32 buffers: deform the foreach_get buffer in place.
    obj, lat_obj = scene
    args = kernel_args(obj, lat_obj)
    buf = positions(obj.data)
    fresh = native.ffd(buf, outside='CLAMPED', **args)
    result = native.ffd(buf, outside='CLAMPED', out=buf, **args)
    assert result is buf
    assert np.array_equal(buf, fresh)
    with pytest.raises(native.InvalidInput):
        native.ffd(buf, out=np.empty(buf.shape, np.float64), **args)


def trilinear(control, x):
    """Degree-1 Bezier volume written out: sum over the 8 corners of
    prod(x or 1 - x) * corner, valid inside and (extrapolated) outside the box."""
    out = np.zeros((len(x), 3))
    for k in (0, 1):
        for j in (0, 1):
            for i in (0, 1):
                w = ((x[:, 0] if i else 1 - x[:, 0]) * (x[:, 1] if j else 1 - x[:, 1])
                     * (x[:, 2] if k else 1 - x[:, 2]))
                out += w[:, None] * control[i + 2 * j + 4 * k]
    return out


def test_extrapolated_and_falloff_reach_the_kernel(native, rng):
    lo, hi = np.array([-0.5, -1.0, 0.0]), np.array([0.5, 1.0, 3.0])
    grid = np.array([[(lo, hi)[i][0], (lo, hi)[j][1], (lo, hi)[k][2]]
                     for k in (0, 1) for j in (0, 1) for i in (0, 1)])
    control = grid + rng.normal(scale=0.1, size=grid.shape)
    x = rng.uniform(-0.5, 1.5, size=(500, 3))
    rest = lo + x * (hi - lo)  # identity matrix: mesh space == lattice space
    got = native.ffd(rest, np.eye(4), (2, 2, 2), control, lo, hi, outside='EXTRAPOLATED')
    assert np.abs(got - trilinear(control, x)).max() < 1e-12
    # With a falloff, vertices at least that far from the box stay exactly at rest.
    dist = np.linalg.norm(rest - np.clip(rest, lo, hi), axis=1)
    got = native.ffd(rest, np.eye(4), (2, 2, 2), control, lo, hi, outside='EXTRAPOLATED', falloff=0.4)
    far = dist >= 0.4
    assert far.sum() > 50 and np.array_equal(got[far], rest[far])
    assert np.abs(got[dist == 0] - trilinear(control, x[dist == 0])).max() < 1e-12


def test_rejects_bad_arguments(native):
    lo, hi = np.full(3, -0.5), np.full(3, 0.5)
    control = np.array([[i, j, k] for k in (0, 1) for j in (0, 1) for i in (0, 1)], float) - 0.5
    rest = np.zeros((10, 3), np.float32)
    ok = dict(rest=rest, matrix=np.eye(4), points=(2, 2, 2), control=control, grid_min=lo, grid_max=hi)
    assert native.ffd(**ok).shape == (10, 3)
    bad = [dict(points=(2, 2)), dict(points=(2.0, 2, 2)), dict(points=(1, 2, 2)), dict(points=(2, 2, 65)),
           dict(control=control[:7]), dict(matrix=np.eye(3)), dict(matrix=np.zeros((4, 4))),
           dict(grid_min=hi, grid_max=lo), dict(outside='OUTSIDE'), dict(falloff=-1.0),
           dict(rest=np.zeros((10, 3), np.int32)), dict(rest=np.full((10, 3), np.nan, np.float32)),
           dict(rest=np.zeros((10, 4), np.float32)), dict(out=np.empty((9, 3), np.float32)),
           dict(out=np.empty((10, 3), np.float64)), dict(out=np.empty((3, 10), np.float32).T)]
    for change in bad:
        with pytest.raises(native.InvalidInput):
            native.ffd(**dict(ok, **change))
    # Overlapping but not identical buffers are refused; the identical one is fine.
    buf = np.zeros(33, np.float32)
    with pytest.raises(native.InvalidInput):
        native.ffd(**dict(ok, rest=buf[:30].reshape(10, 3), out=buf[3:33].reshape(10, 3)))
    same = buf[:30].reshape(10, 3)
    assert native.ffd(**dict(ok, rest=same, out=same)) is same
