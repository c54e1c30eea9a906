"""marionette.native spline cages inside Blender: our Catmull-Clark limit surface
(OpenSubdiv through CatmullClarkCage.polygonise) against Blender's own
Subdivision Surface modifier (levels 6, use_limit_surface, quality high) on the
same cube, compared by nearest-vertex distances both ways (scipy cKDTree)."""
import bpy
import numpy as np
import pytest
from scipy.spatial import cKDTree


def cube_cage():
    bpy.ops.mesh.primitive_cube_add(size=2.0)
    obj = bpy.context.active_object
    me = obj.data
    verts = np.array([v.co[:] for v in me.vertices], dtype=np.float64)
    sizes = np.array([len(p.vertices) for p in me.polygons])
    faces = np.array([i for p in me.polygons for i in p.vertices])
    return obj, verts, sizes, faces


def blender_limit(obj, levels=6):
    mod = obj.modifiers.new("subsurf", "SUBSURF")
    mod.subdivision_type = "CATMULL_CLARK"
    mod.levels = levels
    mod.render_levels = levels
    mod.use_limit_surface = True
    mod.quality = 6
    deps = bpy.context.evaluated_depsgraph_get()
    ev = obj.evaluated_get(deps)
    out = np.array([v.co[:] for v in ev.data.vertices], dtype=np.float64)
    obj.modifiers.remove(mod)
    return out


def test_cube_limit_matches_blender_subsurf(native):
    obj, verts, sizes, faces = cube_cage()
    cage = native.CatmullClarkCage(len(verts), sizes, faces)
    ours, quads, uv, face_ids = cage.polygonise(verts, 64)
    assert quads.shape == (6 * 64 * 64, 4) and np.isfinite(ours).all()
    theirs = blender_limit(obj)
    d_ours = cKDTree(theirs).query(ours)[0]
    d_theirs = cKDTree(ours).query(theirs)[0]
    # Level 6 puts 64 x 64 vertices per quad at u, v = i / 64 on the limit surface,
    # the same parameters as our 64 subdivisions: the two point sets coincide.
    assert d_ours.max() < 1e-3
    assert d_theirs.max() < 1e-3


def test_bind_deform_identity_and_bad_input(native, rng):
    obj, verts, sizes, faces = cube_cage()
    cage = native.CatmullClarkCage(len(verts), sizes, faces)
    mesh = rng.uniform(-1.2, 1.2, size=(2000, 3))
    b = cage.bind(verts, mesh)
    out = b.deform(verts)
    assert out.dtype == np.float32 and out.shape == mesh.shape
    np.testing.assert_allclose(out, mesh, atol=1e-5)
    with pytest.raises(native.InvalidInput):
        b.deform(verts[:7])
    with pytest.raises(ValueError):
        native.CatmullClarkCage(len(verts), sizes, faces + 8)
