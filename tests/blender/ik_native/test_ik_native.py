"""Native IK (marionette.native.IKChain and the solvers) against mathutils.

Forward kinematics is rebuilt from mathutils Matrix products (rest @ Euler 'YZX' @
Translation(0, length, 0)), limb IK is checked against the law of cosines computed with
mathutils vectors, and results are written through Blender's own rotation types
(Euler 'YZX' and Quaternion) to confirm the Blender side can use them as they are.
mathutils is float32 inside: TOL = 1e-5 relative to the chain's size.
"""
import math

import numpy as np
import pytest
from mathutils import Euler, Matrix, Quaternion, Vector

TOL = 1e-5


def random_rest(rng, n, offset=0.3):
    """(N, 4, 4) rigid parent-relative rest transforms and (N,) lengths."""
    rest = []
    for i in range(n):
        axis = Vector(rng.normal(size=3)).normalized()
        R = Matrix.Rotation(rng.uniform(-1, 1), 4, axis)
        t = rng.uniform(-1, 1, 3) if i == 0 else rng.uniform(-offset, offset, 3)
        rest.append(Matrix.Translation(Vector(t)) @ R)
    return np.array([np.array(M) for M in rest]), rng.uniform(0.5, 1.5, n)


def mathutils_joints(rest, lengths, angles):
    """Joint positions (N+1, 3) from Matrix products: M = M @ rest_i @ Euler(a, 'YZX') @ T(0, l, 0)."""
    M = Matrix.Identity(4)
    out = []
    for R, l, a in zip(rest, lengths, angles):
        M = M @ Matrix(R.tolist()) @ Euler(a.tolist(), "YZX").to_matrix().to_4x4()
        out.append(M.translation.copy())
        M = M @ Matrix.Translation((0.0, float(l), 0.0))
    out.append(M.translation.copy())
    return np.array([tuple(v) for v in out])


def test_forward_matches_matrix_products(native, rng):
    for n in (1, 2, 5, 12):
        rest, lengths = random_rest(rng, n)
        chain = native.IKChain(rest, lengths)
        assert chain.bones == n and chain.dofs == 3 * n
        for _ in range(20):
            angles = rng.uniform(-math.pi, math.pi, (n, 3))
            got = chain.forward(angles)
            want = mathutils_joints(rest, lengths, angles)
            assert got.shape == (n + 1, 3)
            assert np.abs(got - want).max() < TOL * (1 + lengths.sum())
            frames = chain.frames(angles)
            assert np.abs(frames[:, :3, 3] - got[:-1]).max() < 1e-12


def test_from_rest_frames_matches_armature_style_matrices(native, rng):
    # Armature-space rest head frames (as bone.matrix_local) give the same chain.
    rest, lengths = random_rest(rng, 6)
    heads = []
    M = Matrix.Identity(4)
    for R, l in zip(rest, lengths):
        M = M @ Matrix(R.tolist())
        heads.append(np.array(M))
        M = M @ Matrix.Translation((0.0, float(l), 0.0))
    a = native.IKChain(rest, lengths)
    b = native.IKChain.from_rest_frames(np.array(heads), lengths)
    angles = rng.uniform(-1, 1, (6, 3))
    assert np.abs(a.forward(angles) - b.forward(angles)).max() < 1e-5


def test_rotations_are_blender_rotations(native, rng):
    rest, lengths = random_rest(rng, 4)
    chain = native.IKChain(rest, lengths)
    target = chain.forward(rng.uniform(-1, 1, (4, 3)))[-1]
    r = native.solve_jacobian(chain, target)
    assert r.converged and r.error < 1e-4
    assert r.angles.shape == (4, 3) and r.rotations.shape == (4, 4)
    for a, q in zip(r.angles, r.rotations):
        R = Euler(a.tolist(), "YZX").to_matrix()
        Q = Quaternion(q.tolist()).to_matrix()
        assert max(abs(R[i][j] - Q[i][j]) for i in range(3) for j in range(3)) < TOL
    assert np.abs(mathutils_joints(rest, lengths, r.angles)[-1] - target).max() < 1e-4


@pytest.mark.parametrize("solver", ["ccd", "dls", "right_pinv", "left_pinv", "sdls"])
def test_solvers_reach_reachable_targets(native, rng, solver):
    rest, lengths = random_rest(rng, 8)
    chain = native.IKChain(rest, lengths)
    reached = 0
    for _ in range(50):
        target = chain.forward(rng.uniform(-1.2, 1.2, (8, 3)))[-1]
        if solver == "ccd":
            r = native.solve_ccd(chain, target, iterations=500)
        else:
            r = native.solve_jacobian(chain, target, options=native.JacobianOptions(method=solver))
        reached += r.converged
        # The error is what mathutils says it is.
        got = mathutils_joints(rest, lengths, r.angles)[-1]
        assert abs(np.linalg.norm(got - target) - r.error) < TOL * 10
    assert reached >= 49


def test_locks_and_limits(native, rng):
    rest, lengths = random_rest(rng, 5)
    chain = native.IKChain(rest, lengths)
    locked = np.zeros((5, 3), bool)
    locked[:, 1] = True                       # no twist
    chain.locked = locked
    limited = np.zeros((5, 3), bool)
    limited[:, 0] = True
    chain.limited = limited
    chain.limits_min = np.full((5, 3), -0.5)
    chain.limits_max = np.full((5, 3), 0.5)
    start = np.zeros((5, 3))
    start[:, 1] = 0.3
    for _ in range(30):
        target = rng.uniform(-4, 4, 3)
        for r in (native.solve_ccd(chain, target, start), native.solve_jacobian(chain, target, start)):
            assert np.all(r.angles[:, 1] == 0.3)
            assert np.all(r.angles[:, 0] >= -0.5) and np.all(r.angles[:, 0] <= 0.5)


def test_limb_matches_law_of_cosines(native, rng):
    for _ in range(200):
        l1, l2 = rng.uniform(0.3, 2.0, 2)
        base = Matrix.Translation(Vector(rng.uniform(-1, 1, 3))) @ Matrix.Rotation(rng.uniform(-3, 3), 4,
                                                                                  Vector(rng.normal(size=3)))
        rest = np.array([np.array(base), np.eye(4)])
        chain = native.IKChain(rest, [l1, l2])
        root = Vector(base.translation)
        d = rng.uniform(abs(l1 - l2) + 1e-3, l1 + l2 - 1e-3)
        target = root + Vector(rng.normal(size=3)).normalized() * d
        pole = root + Vector(rng.uniform(-3, 3, 3))
        r = native.solve_limb(chain, np.array(target), np.array(pole))
        P = [Vector(p) for p in mathutils_joints(rest, [l1, l2], r.angles)]
        assert (P[2] - target).length < TOL
        interior = math.acos((l1 * l1 + l2 * l2 - d * d) / (2 * l1 * l2))
        assert abs((P[0] - P[1]).angle(P[2] - P[1]) - interior) < 1e-4
        # The middle joint lies in the plane root-target-pole, on the pole's side.
        normal = (target - root).cross(pole - root).normalized()
        assert abs(normal.dot(P[1] - root)) < TOL
        u = (target - root).normalized()
        side = lambda v: (v - root) - u * u.dot(v - root)
        assert side(P[1]).dot(side(pole)) > 0


def test_limb_out_of_reach_and_folded_give_no_nan(native):
    chain = native.IKChain(np.array([np.eye(4), np.eye(4)]), [1.0, 1.0])
    for target in ([0.0, 5.0, 0.0], [0.0, 0.0, 0.0], [1e-9, 0.0, 0.0]):
        r = native.solve_limb(chain, target)
        assert np.isfinite(r.angles).all()


def test_follow_trajectory(native, rng):
    rest, lengths = random_rest(rng, 6)
    chain = native.IKChain(rest, lengths)
    t = np.linspace(0, 2 * np.pi, 120)
    base = rng.uniform(-0.5, 0.5, (6, 3))
    d = rng.uniform(-0.5, 0.5, (6, 3))
    targets = np.array([chain.forward(base + 0.5 * np.sin(s) * d)[-1] for s in t])
    out = native.follow_trajectory(chain, targets, base)
    assert out["angles"].shape == (120, 6, 3)
    assert out["converged"].all()
    assert np.abs(np.diff(out["angles"], axis=0)).max() < 0.1


def test_bad_input_raises_value_error(native):
    eye = np.array([np.eye(4), np.eye(4)])
    with pytest.raises(ValueError):
        native.IKChain(eye, [1.0, 0.0])                     # zero-length bone
    with pytest.raises(ValueError):
        native.IKChain(eye[:0], [])                          # empty chain
    with pytest.raises(ValueError):
        native.IKChain(eye, [1.0])                           # sizes
    scaled = eye.copy()
    scaled[1, :3, :3] *= 2
    with pytest.raises(ValueError):
        native.IKChain(scaled, [1.0, 1.0])                   # not rigid
    chain = native.IKChain(eye, [1.0, 1.0])
    with pytest.raises(ValueError):
        native.solve_ccd(chain, [np.nan, 0, 0])
    with pytest.raises(ValueError):
        native.solve_jacobian(chain, [1, 0, 0], options=native.JacobianOptions(method="newton"))
    with pytest.raises(ValueError):
        native.solve_jacobian(chain, [1, 0, 0], angles0=np.zeros((3, 3)))
    with pytest.raises(ValueError):
        native.solve_limb(chain, [1, 0, 0], bend_axis="Y")
    chain.limited = np.ones((2, 3), bool)
    chain.limits_max = np.full((2, 3), 0.5)
    with pytest.raises(ValueError):
        chain.limits_min = np.full((2, 3), 1.0)              # min > max
    with pytest.raises(ValueError):
        chain.stiffness = np.full((2, 3), 1.0)
    with pytest.raises(native.InvalidInput):
        native.IKChain(np.array([np.eye(4)] * 3), [1.0, 1.0, 1.0]).forward(np.zeros((2, 3)))


@pytest.mark.parametrize("method", ["dls", "right_pinv", "left_pinv", "sdls"])
def test_jacobian_solver_is_solve_jacobian_prepared(native, rng, method):
    # Reused across targets and starts, with the options set field by field: the same
    # angles as solve_jacobian with options made from keywords; tuples and arrays are the same target.
    rest, lengths = random_rest(rng, 7)
    chain = native.IKChain(rest, lengths)
    options = native.JacobianOptions()
    options.method, options.iterations, options.tolerance, options.rest_pull = method, 60, 1e-6, 0.2
    options.max_target_step = 0.5
    assert (options.method, options.iterations, options.rest_angles) == (method, 60, None)
    solver = native.JacobianSolver(chain, options)
    assert solver.options.method == method and solver.chain.bones == 7
    for i in range(20):
        target = chain.forward(rng.uniform(-1, 1, (7, 3)))[-1]
        start = rng.uniform(-0.5, 0.5, (7, 3)) if i % 2 else None
        got = solver.solve(tuple(target.tolist()) if i % 3 else target, start)
        keywords = native.JacobianOptions(method=method, iterations=60, tolerance=1e-6, rest_pull=0.2,
                                          max_target_step=0.5)
        want = native.solve_jacobian(chain, target, start, options=keywords)
        np.testing.assert_array_equal(got.angles, want.angles)
        assert (got.error, got.iterations, got.converged) == (want.error, want.iterations, want.converged)
        # The error is what mathutils says it is.
        assert abs(np.linalg.norm(mathutils_joints(rest, lengths, got.angles)[-1] - target) - got.error) < TOL * 10


def test_jacobian_options_from_keywords(native):
    # Keywords set exactly the fields named; the rest keep the defaults of JacobianOptions().
    default, made = native.JacobianOptions(), native.JacobianOptions(method="sdls", damping=0.25, rest_angles=np.ones((2, 3)))
    assert (made.method, made.damping) == ("sdls", 0.25)
    np.testing.assert_array_equal(made.rest_angles, np.ones((2, 3)))
    for name in ("iterations", "tolerance", "adaptive_damping", "error_damping", "singular_region", "rcond",
                 "max_step_angle", "max_target_step", "rest_pull", "rest_tolerance", "orientation_weight",
                 "orientation_tolerance", "sdls_max_angle"):
        assert getattr(made, name) == getattr(default, name), name
    with pytest.raises(TypeError):
        native.JacobianOptions(iteration=10)                 # a misspelt field is not ignored
    with pytest.raises(ValueError):
        native.JacobianOptions(method="newton")


def test_jacobian_solver_bad_input(native):
    chain = native.IKChain(np.array([np.eye(4)] * 2), [1.0, 1.0])
    options = native.JacobianOptions()
    with pytest.raises(ValueError):
        options.method = "newton"
    options.rest_pull = 3.0
    with pytest.raises(native.InvalidInput):
        native.JacobianSolver(chain, options)                # checked once, here
    options.rest_pull, options.rest_angles = 0.0, np.zeros((3, 3))
    with pytest.raises(native.InvalidInput):
        native.JacobianSolver(chain, options)                # rest_angles for 3 bones
    solver = native.JacobianSolver(chain)
    for bad in ((np.nan, 0.0, 0.0), (1.0, 2.0), "abc"):
        with pytest.raises((ValueError, TypeError)):
            solver.solve(bad)
    with pytest.raises(native.InvalidInput):
        solver.solve((1.0, 0.0, 0.0), np.zeros((3, 3)))
    assert solver.solve((1.0, 0.5, 0.0)).converged


def test_joint_quaternions_are_blender_eulers(native, rng):
    angles = rng.uniform(-7, 7, (40, 3))
    angles[:5] = rng.uniform(-1e3, 1e3, (5, 3))
    angles = angles.astype(np.float32).astype(np.float64)  # mathutils keeps float32 angles
    q = native.joint_quaternions(angles)
    for a, got in zip(angles, q):
        want = Euler(a.tolist(), 'YZX').to_quaternion()
        assert min(np.abs(np.array(want) - got).max(), np.abs(np.array(want) + got).max()) < 1e-6
    assert native.joint_quaternions(angles[0]).shape == (1, 4)
    with pytest.raises(ValueError):
        native.joint_quaternions(np.zeros((2, 2)))


def test_straightened_points_every_bone_at_the_target(native, rng):
    rest, lengths = random_rest(rng, 6, offset=0.0)
    chain = native.IKChain(rest, lengths)
    root = chain.forward()[0]
    u = Vector(rng.normal(size=3)).normalized()
    target = root + np.array(u) * chain.reach * 1.5
    angles = native.straightened(chain, tuple(target))
    assert angles.shape == (6, 3) and not angles[:, 1].any()  # no twist
    # Out of reach and connected: every joint on the root-target line (mathutils FK).
    for p in mathutils_joints(rest, lengths, angles):
        d = Vector(p - root)
        assert (d - u * u.dot(d)).length < TOL * chain.reach
    assert abs(u.dot(Vector(mathutils_joints(rest, lengths, angles)[-1] - root)) - chain.reach) < TOL * chain.reach
    with pytest.raises(ValueError):
        native.straightened(chain, (np.nan, 0.0, 0.0))
