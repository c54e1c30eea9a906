"""Spline-cage deformer on the cage.blend fixture: identity, similarities,
the regular region against an independent bicubic B-spline, surface points,
local control, Blender's Subdivision Surface (creases), seams, save/reload,
live updates and errors."""
import os
import tempfile

import bmesh
import bpy
import numpy as np
import pytest
from mathutils import Euler, Matrix, Vector
from mathutils.bvhtree import BVHTree
from scipy.spatial import cKDTree

from conftest import evaluated_positions, make_active, rest_positions


@pytest.fixture
def objects(open_fixture):
    open_fixture("cage")
    return bpy.data.objects


def bind(obj, cage, surface='CATMULL_CLARK', **kw):
    make_active(obj)
    assert bpy.ops.marionette.cage_add(cage=cage.name, surface=surface, **kw) == {'FINISHED'}
    d = obj.marionette.deformers[-1]
    assert d.error == ""
    return d


def cage_co(cage):
    return rest_positions(cage)


def set_cage_co(cage, co):
    cage.data.vertices.foreach_set("co", np.asarray(co, dtype=np.float32).ravel())
    cage.data.update()


def mesh_space(obj, cage):
    """4x4 cage-local -> obj-local."""
    return np.array(obj.matrix_world.inverted() @ cage.matrix_world)


def apply(T, p):
    return p @ T[:3, :3].T + T[:3, 3]


def smooth_noise(co, scale, seed):
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(3, 3))
    return co + scale * np.sin(co @ a + rng.uniform(0, 6, size=3))


def ptex_offsets(mesh):
    sizes = np.array([len(p.vertices) for p in mesh.polygons])
    counts = np.where(sizes == 4, 1, sizes)
    return np.concatenate([[0], np.cumsum(counts)]), np.repeat(np.arange(len(sizes)), counts)


def native_cage(native, mesh, crease_map=lambda c: c):
    edges = np.array([(e.vertices[0], e.vertices[1]) for e in mesh.edges if e.crease > 0], int).reshape(-1, 2)
    values = np.array([crease_map(e.crease) for e in mesh.edges if e.crease > 0])
    return native.CatmullClarkCage(len(mesh.vertices), np.array([len(p.vertices) for p in mesh.polygons]),
                                   np.array([i for p in mesh.polygons for i in p.vertices]), edges, values,
                                   keep_corners=False)


def bound_attr(obj, d, suffix, width):
    attr = obj.data.attributes[d.cage.binding + suffix]
    kind = "value" if width == 1 else "vector"
    out = np.empty(len(obj.data.vertices) * width, dtype=np.int32 if suffix == "_face" else np.float32)
    attr.data.foreach_get(kind, out)
    return out if width == 1 else out.reshape(-1, width)


def edge_rates(obj, d, rest, disp):
    """Per mesh edge: how fast the displacement changes along it (|d disp| / |d rest|),
    and whether its two vertices are bound to different cage faces."""
    faces = bound_attr(obj, d, "_face", 1)
    edges = np.array([e.vertices[:] for e in obj.data.edges])
    rate = np.linalg.norm(disp[edges[:, 0]] - disp[edges[:, 1]], axis=1) / np.linalg.norm(
        rest[edges[:, 0]] - rest[edges[:, 1]], axis=1)
    return rate, faces[edges[:, 0]] != faces[edges[:, 1]]


@pytest.mark.parametrize("mesh_name, cage_name, surface", [
    ("test_cage_sphere", "cage_cc", 'CATMULL_CLARK'), ("test_cage_sheet", "cage_cc", 'CATMULL_CLARK'),
    ("test_bezier_sheet", "cage_bezier", 'BEZIER')])
def test_unmoved_cage_is_identity(objects, mesh_name, cage_name, surface):
    obj = objects[mesh_name]
    bind(obj, objects[cage_name], surface)
    assert np.abs(evaluated_positions(obj) - rest_positions(obj)).max() < 1e-5


@pytest.mark.parametrize("mesh_name, cage_name, surface", [
    ("test_cage_sphere", "cage_cc", 'CATMULL_CLARK'), ("test_bezier_sheet", "cage_bezier", 'BEZIER')])
def test_rigid_motion_of_the_cage_object_and_of_its_vertices(objects, mesh_name, cage_name, surface):
    obj, cage = objects[mesh_name], objects[cage_name]
    bind(obj, cage, surface)
    rest = rest_positions(obj)
    A = Matrix.LocRotScale(Vector((0.3, -0.7, 0.4)), Euler((0.4, -0.3, 1.1)), None)
    world = cage.matrix_world.copy()
    cage.matrix_world = A @ world
    T = np.array(obj.matrix_world.inverted() @ A @ obj.matrix_world)
    assert np.abs(evaluated_positions(obj) - apply(T, rest)).max() < 1e-5
    cage.matrix_world = world
    # The same motion applied to the cage's vertices (its object stays put), and a uniform scale.
    for scale in (1.0, 1.6):
        B = np.array(Matrix.LocRotScale(Vector((-0.2, 0.5, 0.1)), Euler((-0.6, 0.2, 0.3)), Vector((scale,) * 3)))
        set_cage_co(cage, apply(B, cage_co(cage)))
        M = mesh_space(obj, cage)
        T = M @ B @ np.linalg.inv(M)
        err = np.abs(evaluated_positions(obj) - apply(T, rest)).max()
        assert err < 1e-5 * scale, (scale, err)
        set_cage_co(cage, apply(np.linalg.inv(B), cage_co(cage)))


def bspline(t, derivative=False):
    if derivative:
        return np.array([-(1 - t) ** 2, 3 * t * t - 4 * t, -3 * t * t + 2 * t + 1, t * t]) / 2
    return np.array([(1 - t) ** 3, 3 * t ** 3 - 6 * t * t + 4, -3 * t ** 3 + 3 * t * t + 3 * t + 1, t ** 3]) / 6


def regular_faces(mesh):
    """Bottom quads of cage_cc with four valence-4, crease-free corners and the
    4x4 grid of their control points (i along the face's first edge)."""
    step = 3.0 / 6
    key = {}
    for v in mesh.vertices:
        if abs(v.co.z) < 0.2 and max(abs(v.co.x), abs(v.co.y)) < 1.5 + 1e-6:
            key[(round((v.co.x + 1.5) / step), round((v.co.y + 1.5) / step))] = v.index
    cell = {v: k for k, v in key.items()}
    out = []
    for p in mesh.polygons:
        if not all(v in cell for v in p.vertices):
            continue
        c = [np.array(cell[v]) for v in p.vertices]
        lo = np.min(c, axis=0)
        if lo.min() < 2 or lo.max() > 3:  # well inside the 6 x 6 bottom, away from the creased border
            continue
        du, dv = c[1] - c[0], c[3] - c[0]
        grid = [[key[tuple(c[0] + (a - 1) * du + (b - 1) * dv)] for b in range(4)] for a in range(4)]
        out.append((p.index, np.array(grid)))
    return out


def test_regular_region_is_a_bicubic_bspline_patch(objects, native, rng):
    cage = objects["cage_cc"]
    co = smooth_noise(cage_co(cage), 0.2, 3)
    family = native_cage(native, cage.data)
    first, _ = ptex_offsets(cage.data)
    faces = regular_faces(cage.data)
    assert len(faces) == 4
    for face, grid in faces:
        P = co[grid]  # 4 x 4 x 3
        uv = rng.uniform(0, 1, size=(50, 2))
        got, du, dv = family.evaluate(co, np.full(50, first[face], dtype=np.int32), uv)
        want = np.array([bspline(u) @ np.tensordot(P, bspline(v), axes=([1], [0])) for u, v in uv])
        want_du = np.array([bspline(u, True) @ np.tensordot(P, bspline(v), axes=([1], [0])) for u, v in uv])
        want_dv = np.array([bspline(u) @ np.tensordot(P, bspline(v, True), axes=([1], [0])) for u, v in uv])
        assert np.abs(got - want).max() < 1e-9
        assert np.abs(du - want_du).max() < 1e-8 and np.abs(dv - want_dv).max() < 1e-8


def test_deformed_vertices_on_a_regular_patch_follow_the_bspline(objects):
    """The deformer end to end on the regular region: p' = p + (S' + J' o) - (S + J o),
    with S and J = (Du, Dv, Du x Dv / sqrt|Du x Dv|) from the independent B-spline."""
    obj, cage = objects["test_cage_sheet"], objects["cage_cc"]
    d = bind(obj, cage)
    rest_cage = apply(mesh_space(obj, cage), cage_co(cage))
    moved_local = smooth_noise(cage_co(cage), 0.15, 5)
    set_cage_co(cage, moved_local)
    moved = apply(mesh_space(obj, cage), moved_local)
    got = evaluated_positions(obj)
    rest = rest_positions(obj)
    faces, uv, off = bound_attr(obj, d, "_face", 1), bound_attr(obj, d, "_uv", 2), bound_attr(obj, d, "_offset", 3)
    first, _ = ptex_offsets(cage.data)

    def point(P, u, v, o):
        S = bspline(u) @ np.tensordot(P, bspline(v), axes=([1], [0]))
        Du = bspline(u, True) @ np.tensordot(P, bspline(v), axes=([1], [0]))
        Dv = bspline(u) @ np.tensordot(P, bspline(v, True), axes=([1], [0]))
        c = np.cross(Du, Dv)
        return S + o[0] * Du + o[1] * Dv + o[2] * c / np.sqrt(np.linalg.norm(c))
    checked = 0
    for face, grid in regular_faces(cage.data):
        for k in np.flatnonzero(faces == first[face]):
            want = rest[k] + point(moved[grid], *uv[k], off[k]) - point(rest_cage[grid], *uv[k], off[k])
            assert np.abs(got[k] - want).max() < 1e-5, k
            checked += 1
    assert checked > 30


def blender_limit(cage, level=5):
    """Blender's Subdivision Surface of the cage (limit surface) as a BVH tree."""
    mod = cage.modifiers.new("subsurf", 'SUBSURF')
    mod.levels = level
    mod.use_limit_surface, mod.quality, mod.boundary_smooth = True, 6, 'ALL'
    tree = BVHTree.FromObject(cage, bpy.context.evaluated_depsgraph_get())
    cage.modifiers.remove(mod)
    return tree


def distances(tree, points):
    return np.array([(tree.find_nearest(Vector(p))[0] - Vector(p)).length for p in points])


def test_surface_points_stay_on_the_deformed_surface(objects, native):
    """Vertices sampled on the limit surface, after the cage moves, lie on
    Blender's Subdivision Surface (limit, level 5) of the moved cage."""
    cage = objects["cage_cc"]
    make_active(cage)
    assert bpy.ops.marionette.cage_to_mesh(level=3) == {'FINISHED'}
    on = bpy.context.active_object
    bind(on, cage)
    assert distances(blender_limit(cage), rest_positions(on)).max() < 5e-4
    set_cage_co(cage, smooth_noise(cage_co(cage), 0.2, 11))
    got = evaluated_positions(on)
    tree = blender_limit(cage)
    assert distances(tree, got).max() < 5e-4
    assert distances(tree, rest_positions(on)).max() > 0.05  # the cage really moved them


def support(mesh, vertex):
    ring = {i for p in mesh.polygons if vertex in p.vertices for i in p.vertices}
    return {p.index for p in mesh.polygons if ring & set(p.vertices)}


def test_moving_one_cage_vertex_moves_only_its_support(objects):
    cage = objects["cage_cc"]
    for name in ("test_cage_sheet", "test_cage_sphere"):
        bind(objects[name], cage)
    before = {n: evaluated_positions(objects[n]) for n in ("test_cage_sheet", "test_cage_sphere")}
    centre = min(range(len(cage.data.vertices)), key=lambda i: Vector(cage.data.vertices[i].co).length)
    co = cage_co(cage)
    co[centre] += (0.2, -0.1, 0.3)
    set_cage_co(cage, co)
    faces_near = support(cage.data, centre)
    _, base = ptex_offsets(cage.data)
    inside_moved = 0
    for name in ("test_cage_sheet", "test_cage_sphere"):
        obj = objects[name]
        moved = np.linalg.norm(evaluated_positions(obj) - before[name], axis=1)
        inside = np.isin(base[bound_attr(obj, obj.marionette.deformers[0], "_face", 1)], list(faces_near))
        assert moved[~inside].max(initial=0) < 1e-6, name
        inside_moved += int((moved[inside] > 1e-4).sum())
    assert inside_moved > 20


def test_cage_to_mesh_matches_blender_subdivision_surface_with_creases(objects, native):
    cage = objects["cage_cc"]
    expected = rest_positions(objects["expected_cage_subsurf"])  # Blender, level 4, limit surface
    make_active(cage)
    assert bpy.ops.marionette.cage_to_mesh(level=16) == {'FINISHED'}
    ours = bpy.context.active_object
    assert ours.data.uv_layers.get("UVMap") is not None and len(ours.data.polygons) > 0
    got = rest_positions(ours)
    # Level 4 samples each quad at i / 16 (n-gon sub-faces at i / 8): all among our samples.
    d_theirs = cKDTree(got).query(expected)[0]
    assert d_theirs.max() < 1e-5
    # Blender's plain subdivision (not the limit) converges to our surface as its level rises.
    tree = BVHTree.FromObject(ours, bpy.context.evaluated_depsgraph_get())
    mod = cage.modifiers.new("subsurf", 'SUBSURF')
    mod.use_limit_surface, mod.quality, mod.boundary_smooth = False, 6, 'ALL'
    errs = []
    for level in (1, 2, 3, 4):
        mod.levels = level
        errs.append(distances(tree, evaluated_positions(cage)).max())
    cage.modifiers.remove(mod)
    assert errs[0] > errs[1] > errs[2] > errs[3] and errs[3] < 0.01, errs  # slower by the semi-sharp crease
    # The crease mapping: Blender's sharpness is 10 c^2; 10 c (the crease-0.5 edge
    # at sharpness 5 instead of 2.5) misses Blender's mesh near that edge.
    wrong = native_cage(native, cage.data, crease_map=lambda c: np.sqrt(c)).polygonise(cage_co(cage), 16)[0]
    assert cKDTree(wrong).query(expected)[0].max() > 1e-3


def test_no_seams_across_patch_boundaries(objects):
    """Neighbouring sheet vertices bound to different faces move as smoothly
    as neighbours on one face: the displacement field has no jumps."""
    obj, cage = objects["test_cage_sheet"], objects["cage_cc"]
    d = bind(obj, cage)
    set_cage_co(cage, smooth_noise(cage_co(cage), 0.25, 17))
    rest = rest_positions(obj)
    disp = evaluated_positions(obj) - rest
    rate, crossing = edge_rates(obj, d, rest, disp)
    assert crossing.sum() > 100
    assert rate[crossing].max() < 1.5 * rate[~crossing].max() + 1e-3


def test_save_and_reload_deform_without_rebinding(objects, tmp_path):
    from marionette.cage import binding
    obj, cage = objects["test_cage_sphere"], objects["cage_cc"]
    bind(obj, cage)
    set_cage_co(cage, smooth_noise(cage_co(cage), 0.2, 23))
    before = evaluated_positions(obj)
    path = str(tmp_path / "cage_saved.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    binds = binding.stats["binds"]
    bpy.ops.wm.open_mainfile(filepath=path, load_ui=False)
    obj, cage = bpy.data.objects["test_cage_sphere"], bpy.data.objects["cage_cc"]
    assert np.abs(evaluated_positions(obj) - before).max() < 1e-6
    # Live after the reload: an edit of the cage and an animated cage object.
    set_cage_co(cage, smooth_noise(cage_co(cage), 0.1, 29))
    edited = evaluated_positions(obj)
    assert np.abs(edited - before).max() > 1e-3
    scene = bpy.context.scene
    cage.location = (0, 0, 0)
    cage.keyframe_insert("location", frame=1)
    cage.location = (0.5, 0, 0)
    cage.keyframe_insert("location", frame=10)
    scene.frame_set(1)
    at1 = evaluated_positions(obj)
    scene.frame_set(10)
    shift = np.array(obj.matrix_world.inverted().to_3x3() @ Vector((0.5, 0, 0)))
    assert np.abs(evaluated_positions(obj) - (at1 + shift)).max() < 1e-5
    assert binding.stats["binds"] == binds


def attributes_and_keys(obj):
    return sorted(obj.data.attributes.keys()), sorted(obj.data.keys())


def test_errors_are_reported_and_change_nothing(objects):
    obj, cage = objects["test_cage_sheet"], objects["cage_cc"]
    state = attributes_and_keys(obj)
    make_active(obj)
    with pytest.raises(RuntimeError, match="Bezier"):
        bpy.ops.marionette.cage_add(cage=cage.name, surface='BEZIER')
    with pytest.raises(RuntimeError, match="own cage"):
        bpy.ops.marionette.cage_add(cage=obj.name)
    with pytest.raises(RuntimeError, match="No object"):
        bpy.ops.marionette.cage_add(cage="no such cage")
    # A non-manifold cage: three faces on one edge.
    me = bpy.data.meshes.new("fan")
    me.from_pydata([(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1)], [], [(0, 1, 2), (1, 0, 3), (0, 1, 4)])
    fan = bpy.data.objects.new("fan", me)
    bpy.context.scene.collection.objects.link(fan)
    make_active(obj)
    with pytest.raises(RuntimeError, match="non-manifold"):
        bpy.ops.marionette.cage_add(cage="fan")
    empty = bpy.data.objects.new("empty_mesh", bpy.data.meshes.new("empty_mesh"))
    bpy.context.scene.collection.objects.link(empty)
    make_active(empty)
    with pytest.raises(RuntimeError, match="no vertices"):
        bpy.ops.marionette.cage_add(cage=cage.name)
    assert len(obj.marionette.deformers) == 0 and len(empty.marionette.deformers) == 0
    assert attributes_and_keys(obj) == state


def test_changed_topology_deleted_cage_and_changed_mesh_are_reported(objects):
    obj, cage = objects["test_cage_sheet"], objects["cage_cc"]
    d = bind(obj, cage)
    rest = rest_positions(obj)
    set_cage_co(cage, smooth_noise(cage_co(cage), 0.2, 31))
    assert np.abs(evaluated_positions(obj) - rest).max() > 1e-3
    # The cage's topology changes: a face is removed.
    bm = bmesh.new()
    bm.from_mesh(cage.data)
    bm.faces.ensure_lookup_table()
    bmesh.ops.delete(bm, geom=[bm.faces[len(bm.faces) - 1]], context='FACES')
    bm.to_mesh(cage.data)
    bm.free()
    cage.data.update()
    got = evaluated_positions(obj)
    assert "topology" in d.error and np.abs(got - rest).max() < 1e-6
    make_active(obj)
    assert bpy.ops.marionette.cage_rebind() == {'FINISHED'} and d.error == ""
    # The mesh gains a vertex.
    bm = bmesh.new()
    bm.from_mesh(obj.data)
    bm.verts.new((0, 0, 3))
    bm.to_mesh(obj.data)
    bm.free()
    obj.data.update()
    evaluated_positions(obj)
    assert "bound with" in d.error
    # The cage is deleted.
    assert bpy.ops.marionette.cage_rebind() == {'FINISHED'} and d.error == ""
    bpy.data.objects.remove(cage)
    evaluated_positions(obj)
    assert "deleted" in d.error
    with pytest.raises(RuntimeError, match="No cage"):
        bpy.ops.marionette.cage_rebind()


def bernstein(t):
    return np.array([(1 - t) ** 3, 3 * t * (1 - t) ** 2, 3 * t * t * (1 - t), t ** 3])


def bezier_surface(co, samples):
    """Independent Bernstein sums over the 2 x 2 patches of cage_bezier, from its
    vertices laid out by position (7 x 7 grid): 4 grids of samples^2 points."""
    order = np.lexsort((co[:, 1].round(6), co[:, 0].round(6)))
    grid = co[order].reshape(7, 7, 3)
    t = np.linspace(0, 1, samples)
    out = []
    for pi in range(2):
        for pj in range(2):
            P = grid[3 * pi:3 * pi + 4, 3 * pj:3 * pj + 4]
            out.append(np.einsum("ua,vb,abk->uvk", np.array([bernstein(x) for x in t]),
                                 np.array([bernstein(x) for x in t]), P).reshape(-1, 3))
    return np.concatenate(out)


def test_bezier_surface_points_stay_on_the_deformed_patches(objects):
    cage = objects["cage_bezier"]
    rest_cage = cage_co(cage)
    # Mesh vertices exactly on the rest surface, in the cage's space (object at the cage).
    points = bezier_surface(rest_cage, 9)
    me = bpy.data.meshes.new("on_bezier")
    me.from_pydata([tuple(p) for p in points], [], [])
    on = bpy.data.objects.new("on_bezier", me)
    bpy.context.scene.collection.objects.link(on)
    on.matrix_world = cage.matrix_world
    bind(on, cage, 'BEZIER')
    moved = rest_cage.copy()
    moved[:, 2] += 0.3 * np.sin(2 * moved[:, 0]) + 0.1 * moved[:, 1] ** 2
    set_cage_co(cage, moved)
    got = evaluated_positions(on)
    n = 65
    dense = bezier_surface(moved, n)
    quads = [(k * n * n + i * n + j, k * n * n + (i + 1) * n + j, k * n * n + (i + 1) * n + j + 1,
              k * n * n + i * n + j + 1) for k in range(4) for i in range(n - 1) for j in range(n - 1)]
    tree = BVHTree.FromPolygons([tuple(p) for p in dense], quads)
    assert distances(tree, got).max() < 2e-4
    assert distances(tree, points).max() > 0.05


def test_bezier_cage_to_mesh_samples_the_independent_patches(objects):
    cage = objects["cage_bezier"]
    make_active(cage)
    assert bpy.ops.marionette.cage_to_mesh(level=8, surface='BEZIER') == {'FINISHED'}
    got = rest_positions(bpy.context.active_object)
    want = bezier_surface(cage_co(cage), 9)  # the same (u, v) = (i / 8, j / 8)
    assert cKDTree(want).query(got)[0].max() < 1e-5 and cKDTree(got).query(want)[0].max() < 1e-5
    make_active(objects["cage_cc"])
    with pytest.raises(RuntimeError, match="3m"):
        bpy.ops.marionette.cage_to_mesh(level=4, surface='BEZIER')  # cage_cc is no Bezier grid


def test_max_distance_and_falloff(objects):
    obj, cage = objects["test_cage_sphere"], objects["cage_cc"]
    d = bind(obj, cage, max_distance=0.5, falloff=0.2)
    rest = rest_positions(obj)
    weights = bound_attr(obj, d, "_weight", 1)
    assert weights.min() == 0.0 and weights.max() == 1.0 and ((weights > 0) & (weights < 1)).any()
    set_cage_co(cage, apply(np.array(Matrix.Translation((0.3, 0, 0))), cage_co(cage)))
    moved = evaluated_positions(obj) - rest
    shift = apply(mesh_space(obj, cage), np.zeros((1, 3)))[0] - apply(
        mesh_space(obj, cage), -np.array([[0.3, 0, 0]]))[0]
    assert np.abs(moved - weights[:, None] * shift).max() < 1e-5  # a translation, scaled by each weight
    d.cage.max_distance = 0.0  # no limit: every weight 1, without rebinding
    assert np.all(bound_attr(obj, d, "_weight", 1) == 1.0)
    assert np.abs(evaluated_positions(obj) - rest - shift).max() < 1e-5


def test_changed_creases_change_the_surface_not_the_binding(objects, native):
    obj, cage = objects["test_cage_sheet"], objects["cage_cc"]
    d = bind(obj, cage)
    rest = rest_positions(obj)
    for e in cage.data.edges:
        e.crease = 0.0
    cage.data.update()
    got = evaluated_positions(obj)
    assert d.error == "" and np.abs(got - rest).max() > 1e-3  # the smoother surface moves the sheet
    for e in cage.data.edges:
        e.crease = 1.0 if e.index in (73, 75) else 0.0
    cage.data.update()
    assert d.error == ""


class _Layout:
    """Records what a draw() asks for and checks every property it names exists."""

    def __init__(self, log):
        self.log = log

    def row(self, **_kw):
        return _Layout(self.log)

    column = box = row

    def prop(self, data, name, **_kw):
        assert name in data.bl_rna.properties, name
        self.log.append(name)

    def operator(self, idname, **_kw):
        module, name = idname.split(".")
        assert getattr(bpy.types, "%s_OT_%s" % (module.upper(), name), None) is not None, idname
        self.log.append(idname)
        return type("Props", (), {})()

    def label(self, **_kw):
        pass

    def separator(self, **_kw):
        pass


def test_settings_and_sidebar_panels_draw(objects):
    from marionette.cage import kind, ui
    obj, cage = objects["test_cage_sheet"], objects["cage_cc"]
    d = bind(obj, cage)
    log = []
    kind.KIND.draw(_Layout(log), d)
    assert {"surface", "boundary_smooth", "max_distance", "falloff", "marionette.cage_rebind"} <= set(log)
    cage.select_set(True)
    panel = type("P", (), {"layout": _Layout(log)})()
    ui.MARIONETTE_PT_cage.draw(panel, bpy.context)
    assert {"marionette.cage_add", "marionette.cage_to_mesh"} <= set(log)


def test_no_seams_beyond_the_open_boundary(objects):
    """A loop of points above and outside the open top binds to the boundary
    curve with tangential offsets (a Du + b Dv): they too move continuously
    from face to face. (Outside the convex rim the closest point itself moves
    continuously; over the opening it would jump across the medial axis.)"""
    cage = objects["cage_cc"]
    t = np.linspace(0, 4, 801)[:-1]
    side, s = np.floor(t).astype(int), (t % 1) * 3.1 - 1.55
    c = np.full_like(s, 1.55)
    xy = np.choose(side[:, None], [np.stack([s, -c], 1), np.stack([c, s], 1), np.stack([-s, c], 1),
                                   np.stack([-c, -s], 1)])
    points = np.column_stack([xy, np.full(len(xy), 2.3)])
    me = bpy.data.meshes.new("rim")
    me.from_pydata([tuple(p) for p in points], [(k, (k + 1) % len(points)) for k in range(len(points))], [])
    obj = bpy.data.objects.new("rim", me)
    bpy.context.scene.collection.objects.link(obj)
    d = bind(obj, cage)
    off = bound_attr(obj, d, "_offset", 3)
    assert np.abs(off[:, :2]).max() > 0.1  # really tangential
    set_cage_co(cage, smooth_noise(cage_co(cage), 0.25, 41))
    rest = rest_positions(obj)
    disp = evaluated_positions(obj) - rest
    rate, crossing = edge_rates(obj, d, rest, disp)
    assert crossing.sum() > 20
    assert rate[crossing].max() < 1.5 * rate[~crossing].max() + 1e-3, (rate[crossing].max(), rate[~crossing].max())


def test_several_cage_deformers_coexist_and_add_their_displacements(objects):
    obj, cage = objects["test_cage_sheet"], objects["cage_cc"]
    first = bind(obj, cage)
    second = bind(obj, cage)  # the same rest: it reads the first one's output and adds its displacement
    assert first.cage.binding != second.cage.binding
    for d in (first, second):
        assert all(d.cage.binding + suffix in obj.data.attributes for suffix in ("_face", "_uv", "_offset", "_weight"))
    rest = rest_positions(obj)
    set_cage_co(cage, smooth_noise(cage_co(cage), 0.15, 43))
    twice = evaluated_positions(obj) - rest
    second.enabled = False
    once = evaluated_positions(obj) - rest
    assert np.abs(once).max() > 1e-2
    assert np.abs(twice - 2 * once).max() < 1e-5


@pytest.mark.parametrize("operator", ["deformer_remove", "deformer_apply"])
def test_removing_or_applying_drops_the_binding_from_the_mesh(objects, operator):
    obj, cage = objects["test_cage_sheet"], objects["cage_cc"]
    attributes, props = set(obj.data.attributes.keys()), set(obj.data.keys())
    d = bind(obj, cage)
    prefix = d.cage.binding
    assert prefix + "_face" in obj.data.attributes
    make_active(obj)
    assert getattr(bpy.ops.marionette, operator)() == {'FINISHED'}
    assert set(obj.data.attributes.keys()) == attributes
    assert set(obj.data.keys()) == props
