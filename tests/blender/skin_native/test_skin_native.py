"""marionette.native skinning kernels against Blender's own Armature modifier.

The scene: a UV sphere (moved, rotated and, for LBS, non-uniformly scaled) and an
armature of 10 bones (a chain of 7 and a branch of 3, all unconnected so that
pose locations apply), vertex groups named after the bones with 1..8 random
influences per vertex, some vertices in no bone's group (Blender leaves them at
rest, as the kernels do). The skinning matrices are built in mesh object space:

    M_i = Mo^-1 Ao P_i L_i^-1 Ao^-1 Mo

(Mo, Ao the mesh's and armature's matrix_world, P_i = pose_bone.matrix,
L_i = bone.matrix_local), i.e. skin_matrices(H, B_inv) with H_i = Mo^-1 Ao P_i and
B_inv_i = L_i^-1 Ao^-1 Mo, exactly Blender's premat / chan_mat / postmat.

Blender divides each vertex's weights by their sum (armature_deform.c: contrib),
which is skin_influences(normalize=True).

DQS (use_deform_preserve_volume) is compared for rigid poses with rigid or
uniformly scaled objects only. Blender blends in armature space and we in mesh
space; the two agree when the change of space is a similarity, since dual
quaternion blending commutes with rigid changes of coordinates. Blender takes
signs against the running sum and we against the largest-weight bone; poses
keep every relative bone rotation below 180 degrees, where both choose alike.

Scaled bones (not a test of equality, by design): Blender's preserve-volume
splits a scaled bone as rigid (the Y-axis-orthogonalised pose matrix) times an
affine scale about the bone's rest head, and blends those; we split
M_i = [R_i | t_i] S_i by the polar decomposition about the rest-space origin
(Maya's dqsSupportNonRigid). Both reproduce M_i exactly for a vertex with a
single influence, which is what is checked.
"""
import bpy
import numpy as np
import pytest
from mathutils import Matrix, Quaternion, Vector

BONES = 10


def clear_scene():
    for block in (bpy.data.objects, bpy.data.meshes, bpy.data.armatures):
        for item in list(block):
            block.remove(item)


def vertex_rows(mesh, attribute="co"):
    """(V, 3) float32 per-vertex `co` or `normal`, by the fast float32 foreach_get."""
    flat = np.empty(3 * len(mesh.vertices), dtype=np.float32)
    mesh.vertices.foreach_get(attribute, flat)
    return flat.reshape(-1, 3)


def evaluated(obj, attribute="co"):
    """vertex_rows of the mesh after the modifier stack."""
    ev = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    try:
        return vertex_rows(ev.to_mesh(), attribute).copy()
    finally:
        ev.to_mesh_clear()


def make_armature():
    arm = bpy.data.armatures.new("skin_native")
    arm_obj = bpy.data.objects.new("skin_native", arm)
    bpy.context.scene.collection.objects.link(arm_obj)
    bpy.context.view_layer.objects.active = arm_obj
    arm_obj.select_set(True)
    bpy.ops.object.mode_set(mode='EDIT')
    previous = None
    for i in range(BONES):
        eb = arm.edit_bones.new("bone%d" % i)
        if i < 7:  # the chain, along x
            eb.head, eb.tail = (-1.4 + 0.4 * i, 0.05 * i, 0), (-1.0 + 0.4 * i, 0.05 * i + 0.02, 0.03)
            eb.parent = previous
            previous = eb
        else:  # the branch, from bone 3 towards +z
            eb.head, eb.tail = (0.0, 0.1, 0.3 * (i - 6)), (0.05, 0.1, 0.3 * (i - 5))
            eb.parent = arm.edit_bones["bone%d" % (3 if i == 7 else i - 1)]
        eb.roll = 0.3 * i
        eb.use_connect = False
    bpy.ops.object.mode_set(mode='OBJECT')
    return arm_obj


def pose(arm_obj, rng, max_angle, reach, scale=None):
    for pb in arm_obj.pose.bones:
        pb.rotation_mode = 'QUATERNION'
        axis = Vector(rng.normal(size=3)).normalized()
        pb.rotation_quaternion = Quaternion(axis, rng.uniform(-max_angle, max_angle))
        pb.location = rng.uniform(-reach, reach, 3)
        if scale is not None:
            pb.scale = scale(pb.name)
    bpy.context.view_layer.update()


@pytest.fixture
def scene(rng):
    """(mesh object, armature object, bone groups (V, 8) indices and weights)."""
    clear_scene()
    bpy.ops.mesh.primitive_uv_sphere_add(segments=24, ring_count=12, radius=1.0)
    obj = bpy.context.active_object
    obj.location = (0.1, -0.2, 0.05)
    obj.rotation_euler = (0.3, -0.2, 0.4)
    obj.scale = (1.5, 0.7, 0.8)
    arm_obj = make_armature()
    arm_obj.location = (-0.1, 0.15, 0.2)
    arm_obj.rotation_euler = (-0.2, 0.1, 0.35)
    arm_obj.scale = (1.1, 1.1, 1.1)

    groups = [obj.vertex_groups.new(name="bone%d" % b) for b in range(BONES)]
    stray = obj.vertex_groups.new(name="not_a_bone")  # Blender ignores it: so must we
    nv = len(obj.data.vertices)
    bones = np.zeros((nv, 8), dtype=np.int32)
    weights = np.zeros((nv, 8), dtype=np.float32)
    for v in range(nv):
        stray.add([v], float(rng.uniform(0.1, 1)), 'REPLACE')
        if v % 17 == 0:
            continue  # in no bone's group: stays at rest
        k = rng.integers(1, 9)
        chosen = rng.choice(BONES, size=k, replace=False)
        for i, b in enumerate(chosen):
            w = float(rng.uniform(0.05, 1.0))
            groups[b].add([v], w, 'REPLACE')
            bones[v, i], weights[v, i] = b, w

    mod = obj.modifiers.new("Armature", 'ARMATURE')
    mod.object = arm_obj
    mod.use_vertex_groups = True
    mod.use_bone_envelopes = False
    mod.use_deform_preserve_volume = False
    bpy.context.view_layer.update()
    yield obj, arm_obj, bones, weights
    clear_scene()


def influences_from_groups(native, obj):
    """The table read back from Blender's vertex groups (what an add-on would do)."""
    index = {g.index: int(g.name[4:]) for g in obj.vertex_groups if g.name.startswith("bone")}
    offsets, bones, weights = [0], [], []
    for v in obj.data.vertices:
        for g in v.groups:
            if g.group in index:
                bones.append(index[g.group])
                weights.append(g.weight)
        offsets.append(len(bones))
    return native.skin_influences(np.array(offsets), np.array(bones), np.array(weights), BONES)


def skin_matrices(native, obj, arm_obj):
    depsgraph = bpy.context.evaluated_depsgraph_get()
    pose_bones = arm_obj.evaluated_get(depsgraph).pose.bones
    Mo, Ao = obj.matrix_world, arm_obj.matrix_world
    H = np.array([np.array(Mo.inverted() @ Ao @ pose_bones["bone%d" % b].matrix) for b in range(BONES)])
    B_inv = np.array([np.array(arm_obj.data.bones["bone%d" % b].matrix_local.inverted() @ Ao.inverted() @ Mo)
                      for b in range(BONES)])
    return native.skin_matrices(H, B_inv)


def single_influence(W):
    return np.diff(W.offsets) == 1


def test_the_table_matches_the_dense_form_and_blenders_groups(native, scene):
    obj, _, bones, weights = scene
    W = influences_from_groups(native, obj)
    dense = native.skin_influences(None, bones, weights, BONES)
    assert W.vertex_count == dense.vertex_count == len(obj.data.vertices)
    assert np.array_equal(W.offsets, dense.offsets)
    assert np.array_equal(W.bones, dense.bones)
    assert np.allclose(W.weights, dense.weights, atol=1e-7)
    assert W.max_influences == 8
    assert np.array_equal(W.rest_vertices, np.arange(W.vertex_count) % 17 == 0)
    sums = np.add.reduceat(W.weights.astype(np.float64), W.offsets[:-1][~W.rest_vertices])
    assert np.abs(sums - 1).max() < 1e-6
    with pytest.raises(ValueError):
        W.weights[0] = 0.5  # read-only views


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_lbs_matches_the_armature_modifier(native, scene, rng, dtype):
    obj, arm_obj, _, _ = scene
    pose(arm_obj, rng, max_angle=0.8, reach=0.3)
    rest = vertex_rows(obj.data)
    want = evaluated(obj)
    assert np.abs(want - rest).max() > 0.2  # the pose really deforms the mesh
    W = influences_from_groups(native, obj)
    got = native.lbs(rest.astype(dtype), skin_matrices(native, obj, arm_obj), W)
    assert got.dtype == dtype
    assert np.abs(got - want).max() < 1e-5
    assert np.array_equal(got[W.rest_vertices], rest[W.rest_vertices].astype(dtype))


def test_dqs_matches_preserve_volume_for_rigid_poses(native, scene, rng):
    obj, arm_obj, _, _ = scene
    obj.scale = (1.3, 1.3, 1.3)  # a similarity: Blender's armature space and ours agree
    obj.modifiers["Armature"].use_deform_preserve_volume = True
    pose(arm_obj, rng, max_angle=0.35, reach=0.3)
    rest = vertex_rows(obj.data)
    want = evaluated(obj)
    W = influences_from_groups(native, obj)
    M = skin_matrices(native, obj, arm_obj)
    got = native.dqs(rest, M, W)
    assert np.abs(got - want).max() < 1e-4
    # ... and it is not LBS: the comparison separates the two.
    assert np.abs(native.lbs(rest, M, W) - want).max() > 1e-2
    # The blend at 1 is DQS, at 0 LBS.
    assert np.array_equal(native.skin_blend(rest, M, W, 1.0), got)
    assert np.array_equal(native.skin_blend(rest, M, W, np.zeros(len(rest), np.float32)), native.lbs(rest, M, W))


def test_scaled_bones_single_influences_follow_their_bone(native, scene, rng):
    obj, arm_obj, _, _ = scene
    obj.scale = (1.0, 1.0, 1.0)
    obj.modifiers["Armature"].use_deform_preserve_volume = True
    pose(arm_obj, rng, max_angle=0.35, reach=0.2,
         scale=lambda name: rng.uniform(0.6, 1.6, 3) if int(name[4:]) % 2 else (1.0, 1.0, 1.0))
    rest = vertex_rows(obj.data)
    want = evaluated(obj)
    W = influences_from_groups(native, obj)
    M = skin_matrices(native, obj, arm_obj)
    stretch = native.skin_dual_quaternions(M)[1]
    assert np.abs(stretch - np.eye(3)).max() > 0.1  # some bones really are non-rigid
    one = single_influence(W)
    assert one.sum() > 10
    got = native.dqs(rest, M, W)
    exact = np.einsum('vij,vj->vi', M[W.bones[W.offsets[:-1][one]], :3, :3], rest[one]) \
        + M[W.bones[W.offsets[:-1][one]], :3, 3]
    assert np.abs(got[one] - exact).max() < 1e-4
    assert np.abs(want[one] - exact).max() < 1e-4
    assert np.all(np.isfinite(got))


@pytest.mark.parametrize("kernel", ["lbs", "dqs"])
def test_normals_of_a_rigidly_moved_mesh_are_blenders(native, scene, rng, kernel):
    """All weight on one bone: the mesh moves rigidly, so Blender's recomputed
    vertex normals are the rest normals rotated, which is what the kernels give."""
    obj, arm_obj, _, _ = scene
    obj.scale = (1.2, 1.2, 1.2)
    for g in list(obj.vertex_groups):
        obj.vertex_groups.remove(g)
    obj.vertex_groups.new(name="bone4").add(list(range(len(obj.data.vertices))), 0.6, 'REPLACE')
    obj.modifiers["Armature"].use_deform_preserve_volume = kernel == "dqs"
    pose(arm_obj, rng, max_angle=0.35, reach=0.3)
    rest, normals = vertex_rows(obj.data), vertex_rows(obj.data, "normal")
    W = influences_from_groups(native, obj)
    got, got_n = getattr(native, kernel)(rest, skin_matrices(native, obj, arm_obj), W, normals=normals)
    assert np.abs(got - evaluated(obj)).max() < 1e-4
    assert np.abs(np.linalg.norm(got_n, axis=1) - 1).max() < 1e-6
    assert np.abs(got_n - evaluated(obj, "normal")).max() < 1e-4
    assert np.abs(got_n - normals).max() > 0.05  # they did turn


def test_skin_matrices_and_dual_quaternions_against_mathutils(native, rng):
    H = [Matrix.LocRotScale(Vector(rng.normal(size=3)), Quaternion(Vector(rng.normal(size=3)).normalized(), a), None)
         for a in rng.uniform(-3, 3, 8)]
    B = [Matrix.LocRotScale(Vector(rng.normal(size=3)), Quaternion(Vector(rng.normal(size=3)).normalized(), a),
                            Vector(rng.uniform(0.5, 2, 3))) for a in rng.uniform(-3, 3, 8)]
    M = native.skin_matrices(np.array([np.array(h) for h in H]), np.array([np.array(b.inverted()) for b in B]))
    for m, h, b in zip(M, H, B):
        assert np.abs(m - np.array(h @ b.inverted())).max() < 1e-5
    Q, S = native.skin_dual_quaternions(np.array([np.array(h) for h in H]))
    for q, s, h in zip(Q, S, H):
        want = h.to_quaternion()
        sign = 1 if want.w >= 0 else -1  # ours has w >= 0
        assert np.abs(q[:4] - sign * np.array(want)).max() < 1e-5
        t = Quaternion(q[4:]) @ Quaternion(q[:4]).conjugated()
        assert np.abs(2 * np.array(t)[1:] - np.array(h.translation)).max() < 1e-5
        assert np.array_equal(s, np.eye(3))
    assert Q.shape == (8, 8) and S.shape == (8, 3, 3)


def test_python_face_buffers_dtypes_and_errors(native, rng):
    V = rng.normal(size=(50, 3)).astype(np.float32)
    N = V / np.linalg.norm(V, axis=1, keepdims=True)
    W = native.skin_influences(None, rng.integers(0, 3, (50, 2)), rng.uniform(0.1, 1, (50, 2)), 3)
    M = np.tile(np.eye(4), (3, 1, 1))
    M[:, :3, 3] = rng.normal(size=(3, 3))
    fresh = native.dqs(V, M, W)
    buf = V.copy()
    assert native.dqs(buf, M, W, out=buf) is buf  # in place, like Blender's foreach_get buffer
    assert np.array_equal(buf, fresh)
    out_n = np.empty_like(N)
    pos, nrm = native.lbs(V, M, W, normals=N, normals_out=out_n)
    assert nrm is out_n and np.abs(nrm - N).max() < 1e-6  # translations only
    assert native.lbs(V.astype(np.float64), M, W).dtype == np.float64
    assert np.abs(native.skin_blend(V, M, W, rng.uniform(0, 1, 50)) - fresh).max() < 1e-5  # translations: all agree
    bad = V.copy()
    bad[3, 1] = np.nan
    for call in (lambda: native.lbs(bad, M, W),
                 lambda: native.lbs(V, M[:2], W),
                 lambda: native.lbs(V[:49], M, W),
                 lambda: native.dqs(V, M, W, out=np.empty((50, 3), np.float64)),
                 lambda: native.lbs(V, M, W, normals_out=np.empty_like(V)),
                 lambda: native.skin_blend(V, M, W, 1.5),
                 lambda: native.skin_blend(V, M, W, np.zeros(49)),
                 lambda: native.skin_influences(None, [[0, 3]], [[0.5, 0.5]], 3),
                 lambda: native.skin_influences([0, 1], [0], [-1.0], 3),
                 lambda: native.skin_influences([0, 1], [0.5], [1.0], 3),
                 lambda: native.skin_influences([0, 2], [0], [1.0], 3),
                 lambda: native.skin_matrices(np.ones((2, 4, 4)), np.ones((2, 4, 4)))):
        with pytest.raises(native.InvalidInput):
            call()
