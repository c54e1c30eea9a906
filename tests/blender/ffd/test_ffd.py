"""FFD deformer: identity, affine precision, Blender's Lattice modifier, masks."""
import bpy
import numpy as np
import pytest
from mathutils import Matrix, Vector

import ffd_reference
from conftest import assert_mesh_matches, evaluated_positions, make_active, rest_positions


@pytest.fixture
def sphere(open_fixture):
    open_fixture("ffd")
    obj = bpy.data.objects["test_ffd_linear"]
    make_active(obj)
    return obj


def add_ffd(obj, resolution=(4, 4, 4), margin=0.05):
    make_active(obj)
    assert bpy.ops.marionette.ffd_add(resolution=resolution, margin=margin) == {'FINISHED'}
    d = obj.marionette.deformers[-1]
    return d, d.control


def move_points(lattice_obj, fn):
    for p in lattice_obj.data.points:
        p.co_deform = fn(Vector(p.co))
    lattice_obj.data.update_tag()


@pytest.mark.parametrize("resolution", [(2, 2, 2), (4, 4, 4), (3, 5, 2), (8, 8, 8), (24, 3, 2)])
def test_unmoved_lattice_is_identity(sphere, resolution):
    add_ffd(sphere, resolution)
    got = evaluated_positions(sphere)
    assert np.abs(got - rest_positions(sphere)).max() < 1e-6


@pytest.mark.parametrize("resolution", [(2, 2, 2), (4, 4, 4), (3, 6, 2), (21, 2, 3)])
def test_affine_map_of_points_moves_mesh_by_it(sphere, resolution):
    d, lat = add_ffd(sphere, resolution)
    A = Matrix(((1.1, 0.2, -0.1, 0.3), (0.05, 0.9, 0.15, -0.2), (-0.1, 0.1, 1.2, 0.1), (0, 0, 0, 1)))
    move_points(lat, lambda co: A @ co)
    # In mesh space the map is M^-1 A M with M = mesh -> lattice local.
    M = lat.matrix_world.inverted() @ sphere.matrix_world
    T = np.array(M.inverted() @ A @ M)
    rest = rest_positions(sphere)
    want = rest @ T[:3, :3].T + T[:3, 3]
    assert np.abs(evaluated_positions(sphere) - want).max() < 1e-5


def test_linear_lattice_matches_blender_lattice_modifier(sphere):
    lat = bpy.data.objects["lattice_linear"]
    make_active(sphere)
    from marionette.stack import stack_ops
    stack_ops.add_deformer(sphere, 'FFD', "FFD", lat)
    # Blender's KEY_LINEAR on 2x2x2 points is exactly the degree-1 Bernstein volume.
    assert_mesh_matches(sphere, "expected_ffd_linear", atol=1e-5)


def test_matches_independent_bernstein_sum_at_high_degree(sphere):
    d, lat = add_ffd(sphere, (6, 4, 22))
    rng = np.random.default_rng(7)
    offsets = rng.normal(scale=0.15, size=(len(lat.data.points), 3))
    for p, o in zip(lat.data.points, offsets):
        p.co_deform = Vector(p.co) + Vector(o)
    lat.data.update_tag()
    dg = bpy.context.evaluated_depsgraph_get()
    want = ffd_reference.ffd(rest_positions(sphere), sphere, lat, dg)
    assert np.abs(evaluated_positions(sphere) - want).max() < 1e-5


def test_corner_vertices_follow_corner_points(sphere):
    # A cube's corners sit exactly on the lattice corners when the margin is 0.
    bpy.ops.mesh.primitive_cube_add(size=2.0, location=(1, 2, 3), rotation=(0.3, 0.2, 0.1))
    cube = bpy.context.active_object
    d, lat = add_ffd(cube, (3, 3, 3), margin=0.0)
    moved = {}
    for i, p in enumerate(lat.data.points):
        p.co_deform = Vector(p.co) + Vector((0.1 * (i % 5), -0.07 * (i % 3), 0.05 * (i % 7)))
        moved[tuple(np.sign(np.round(p.co[:], 6)))] = p.co_deform.copy()
    lat.data.update_tag()
    got = evaluated_positions(cube)
    to_lat = lat.matrix_world.inverted() @ cube.matrix_world
    for v, g in zip(cube.data.vertices, got):
        corner = tuple(np.sign(np.round((to_lat @ v.co)[:], 6)))
        want = to_lat.inverted() @ moved[corner]
        assert (Vector(g) - want).length < 1e-5


def test_strength_and_vertex_group_mask(sphere):
    d, lat = add_ffd(sphere, (3, 3, 3))
    move_points(lat, lambda co: co + Vector((0.2, 0.1 * co.z, 0.0)))
    full = evaluated_positions(sphere)
    rest = rest_positions(sphere)
    d.strength = 0.0
    assert np.array_equal(evaluated_positions(sphere), rest)
    d.strength = 0.25
    assert np.abs(evaluated_positions(sphere) - (rest + 0.25 * (full - rest))).max() < 1e-5
    d.strength = 1.0
    d.vertex_group = "mask"
    group = sphere.vertex_groups["mask"].index
    w = np.array([next((g.weight for g in v.groups if g.group == group), 0.0) for v in sphere.data.vertices])
    assert {0.0, 0.5, 1.0} <= set(np.round(w, 3))
    assert np.abs(evaluated_positions(sphere) - (rest + w[:, None] * (full - rest))).max() < 1e-5
    d.invert_vertex_group = True
    assert np.abs(evaluated_positions(sphere) - (rest + (1 - w)[:, None] * (full - rest))).max() < 1e-5


@pytest.mark.parametrize("outside", ['CLAMPED', 'EXTRAPOLATED'])
def test_outside_modes_reach_vertices_beyond_the_box(sphere, outside):
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=20, y_subdivisions=20, size=4.0)
    grid = bpy.context.active_object
    grid.select_set(False)
    d, lat = add_ffd(sphere, (3, 3, 3))
    d.control = lat
    from marionette.stack import stack_ops
    d2 = stack_ops.add_deformer(grid, 'FFD', "FFD", lat)
    move_points(lat, lambda co: co + Vector((0.3, 0, 0)))
    rest = rest_positions(grid)
    to_lat = np.array(lat.matrix_world.inverted() @ grid.matrix_world)
    p = rest @ to_lat[:3, :3].T + to_lat[:3, 3]
    pts = np.array([q.co[:] for q in lat.data.points])
    outside_mask = np.any((p < pts.min(0) - 1e-6) | (p > pts.max(0) + 1e-6), axis=1)
    assert outside_mask.any()
    assert np.abs(evaluated_positions(grid) - rest)[outside_mask].max() < 1e-6  # UNAFFECTED default
    d2.ffd.outside = outside
    moved = np.abs(evaluated_positions(grid) - rest)[outside_mask].max(axis=1)
    # Every lattice point moves by the same vector: clamped and extrapolated both translate all.
    world_shift = np.array(lat.matrix_world.to_3x3() @ Vector((0.3, 0, 0)))
    local_shift = np.linalg.inv(np.array(grid.matrix_world.to_3x3())) @ world_shift
    assert np.allclose(moved, np.abs(local_shift).max(), atol=1e-5)
    d2.ffd.falloff = 0.5
    faded = np.linalg.norm(evaluated_positions(grid) - rest, axis=1)[outside_mask]
    assert faded.min() < 1e-6 and faded.max() > 0  # far vertices fade out entirely
