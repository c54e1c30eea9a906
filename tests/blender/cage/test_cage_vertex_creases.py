"""Vertex creases of a Catmull-Clark cage against Blender's Subdivision Surface
modifier, which maps a vertex crease c to OpenSubdiv's vertex sharpness 10 c^2
as it does edge creases (the edge case is in test_cage.py)."""
import bmesh
import bpy
import numpy as np
import pytest
from scipy.spatial import cKDTree

from conftest import evaluated_positions, make_active, rest_positions

SHARP, HALF = (0.5, 0.5), (-0.5, 0.5)  # bottom positions of the two creased vertices


@pytest.fixture
def cage(open_fixture):
    open_fixture("cage")
    return bpy.data.objects["cage_cc"]


def bottom_vertex(cage, xy):
    co = rest_positions(cage)
    bottom = np.flatnonzero(co[:, 2] < co[:, 2].min() + 0.5)  # the walls rise 2 above it
    return int(bottom[np.argmin(np.linalg.norm(co[bottom, :2] - xy, axis=1))])


def set_vertex_creases(mesh, values):
    """values: {vertex index: crease}; every other vertex 0."""
    bm = bmesh.new()
    bm.from_mesh(mesh)
    layer = bm.verts.layers.crease.verify()
    bm.verts.ensure_lookup_table()
    for v in bm.verts:
        v[layer] = values.get(v.index, 0.0)
    bm.to_mesh(mesh)
    bm.free()
    mesh.update()


def blender_limit(cage):
    """Blender's own limit surface of the cage, as the fixture's expected_cage_subsurf."""
    mod = cage.modifiers.new("subsurf", 'SUBSURF')
    mod.levels, mod.use_limit_surface, mod.quality = 4, True, 6
    mod.use_creases, mod.boundary_smooth = True, 'ALL'
    got = evaluated_positions(cage)
    cage.modifiers.remove(mod)
    return got


def ours(cage):
    make_active(cage)
    assert bpy.ops.marionette.cage_to_mesh(level=16) == {'FINISHED'}
    mesh_obj = bpy.context.active_object
    got = rest_positions(mesh_obj)
    bpy.data.objects.remove(mesh_obj)
    make_active(cage)
    return got


def test_vertex_creases_match_blender_subdivision_surface(cage):
    sharp, half = bottom_vertex(cage, SHARP), bottom_vertex(cage, HALF)
    assert sharp != half
    smooth_ours = ours(cage)
    set_vertex_creases(cage.data, {sharp: 1.0, half: 0.5})
    expected = blender_limit(cage)
    got = ours(cage)
    # Level 4 samples each quad at i / 16: all among our level-16 samples.
    assert cKDTree(got).query(expected)[0].max() < 1e-5
    # The creases matter: without them our surface misses Blender's near those vertices.
    assert cKDTree(smooth_ours).query(expected)[0].max() > 1e-3
    # An infinitely sharp vertex (crease 1) stays on its control point; the half one doesn't.
    control = rest_positions(cage)
    tree = cKDTree(got)
    assert tree.query(control[sharp])[0] < 1e-6
    assert tree.query(control[half])[0] > 1e-3


def test_a_changed_vertex_crease_changes_the_surface_not_the_binding(cage):
    obj = bpy.data.objects["test_cage_sheet"]
    make_active(obj)
    assert bpy.ops.marionette.cage_add(cage=cage.name, surface='CATMULL_CLARK') == {'FINISHED'}
    d = obj.marionette.deformers[-1]
    record = obj.data[d.cage.binding]
    generation = int(record["generation"])
    rest = rest_positions(obj)
    assert np.abs(evaluated_positions(obj) - rest).max() < 1e-5  # bound to the cage at rest
    set_vertex_creases(cage.data, {bottom_vertex(cage, SHARP): 1.0})
    moved = np.linalg.norm(evaluated_positions(obj) - rest, axis=1)
    assert d.error == "" and int(obj.data[d.cage.binding]["generation"]) == generation
    assert moved.max() > 1e-3  # the sharper surface under the sheet pulls it along
    # Local support: beyond the two rings of 0.5-wide faces around the vertex nothing moves.
    world = rest @ np.array(obj.matrix_world)[:3, :3].T + np.array(obj.matrix_world)[:3, 3]
    far = np.linalg.norm(world[:, :2] - np.array(SHARP), axis=1) > 1.5
    assert far.sum() > 50 and moved[far].max() < 1e-6
