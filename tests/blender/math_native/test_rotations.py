"""Rotations (Euler in six orders, axis-angle, quaternions, handedness) against
two independent oracles: Blender's mathutils (float32 inside) and
scipy.spatial.transform.Rotation (float64; quaternions (x, y, z, w); lower-case
Euler sequences are extrinsic, i.e. Blender's orders with the angles listed in
the order they apply).

Tolerances: float64 results agree with scipy to ~1e-12 and with mathutils to its
own float32 precision, TOL = 1e-6. float32 inputs are computed in float32:
TOL32 = 1e-5 (4e-6 of it near gimbal lock, where float32 takes |cos| < 16 eps as
locked, as mathutils does).
"""
import warnings

import numpy as np
import pytest
from mathutils import Euler, Matrix, Quaternion, Vector
from scipy.spatial.transform import Rotation

ORDERS = ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX")
TOL = 1e-6      # against mathutils (float32 inside)
TOL64 = 1e-12   # against scipy (float64)
TOL32 = 1e-5    # float32 inputs
N = 2000


def axes(order):
    return ["XYZ".index(c) for c in order]


def scipy_from_euler(angles, order):
    """Blender's order -> scipy's extrinsic sequence, angles taken in applied order."""
    return Rotation.from_euler(order.lower(), np.asarray(angles, dtype=np.float64)[..., axes(order)])


def wxyz(r):
    return np.roll(r.as_quat(), 1, axis=-1)


def xyzw(q):
    return np.roll(np.asarray(q, dtype=np.float64), -1, axis=-1)


def angle_diff(a, b):
    """|a - b| modulo 2 pi, elementwise."""
    return np.abs(np.remainder(np.asarray(a) - np.asarray(b) + np.pi, 2 * np.pi) - np.pi)


def assert_close(a, b, tol, what=""):
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    assert a.shape == b.shape, (what, a.shape, b.shape)
    err = np.abs(a - b).max() if a.size else 0.0
    assert err <= tol, "%s: max error %g > %g" % (what, err, tol)


def euler_cases(rng, order, n=N):
    """Random angles: a quarter at or within 1e-12..1e-4 of gimbal lock, some beyond (-pi, pi]."""
    e = rng.uniform(-np.pi, np.pi, (n, 3))
    j = axes(order)[1]
    k = n // 4
    delta = rng.choice([0.0, 1e-12, 1e-9, 1e-7, 1e-6, 1e-4], k) * rng.choice([-1.0, 1.0], k)
    e[:k, j] = rng.choice([-1.0, 1.0], k) * (np.pi / 2 - delta)
    e[k:k + k // 2] *= 2
    return e


def rotation_cases(rng, n=N):
    """Random rotations, a fifth of them within 1e-9..1e-3 of 0 or of a half turn."""
    r = Rotation.random(n, random_state=np.random.RandomState(int(rng.integers(1 << 31))))
    rv = r.as_rotvec()
    k = n // 10
    axis = rv[:2 * k] / np.linalg.norm(rv[:2 * k], axis=1, keepdims=True)
    small = rng.choice([0.0, 1e-9, 1e-7, 1e-5, 1e-3], k)
    half = np.pi - rng.choice([0.0, 1e-9, 1e-7, 1e-5, 1e-3], k)
    rv[:2 * k] = axis * np.concatenate([small, half])[:, None]
    return Rotation.from_rotvec(rv)


# ---- Euler angles -----------------------------------------------------------

@pytest.mark.parametrize("order", ORDERS)
def test_euler_to_matrix_matches_mathutils_and_scipy(native, rng, order):
    e = euler_cases(rng, order)
    R = native.euler_to_matrix(e, order)
    assert R.shape == (N, 3, 3) and R.dtype == np.float64
    assert_close(R, scipy_from_euler(e, order).as_matrix(), TOL64, "scipy")
    ref = np.array([Euler(x, order).to_matrix() for x in e])
    assert_close(R, ref, TOL, "mathutils")
    R32 = native.euler_to_matrix(e.astype(np.float32), order)
    assert R32.dtype == np.float32
    assert_close(R32, ref, TOL32, "float32")


@pytest.mark.parametrize("order", ORDERS)
def test_both_euler_solutions_reproduce_the_matrix(native, rng, order):
    R = np.concatenate([rotation_cases(rng).as_matrix(),
                        native.euler_to_matrix(euler_cases(rng, order), order)])
    both = native.matrix_to_euler_both(R, order)
    assert both.shape == (len(R), 2, 3)
    first, second = both[:, 0], both[:, 1]
    assert_close(first, native.matrix_to_euler(R, order), 0.0, "solution 0")
    assert_close(second, native.matrix_to_euler(R, order, solution=1), 0.0, "solution 1")
    j = axes(order)[1]
    assert np.all(np.abs(first[:, j]) <= np.pi / 2) and np.all(np.abs(second[:, j]) >= np.pi / 2)
    assert np.all((both > -np.pi) & (both <= np.pi))
    for sol in (first, second):
        assert_close(scipy_from_euler(sol, order).as_matrix(), R, 1e-12, "scipy reproduces")
    # the second solution is the (a + pi, pi - b, c + pi) pattern of the first
    i, j, k = axes(order)
    assert np.all(angle_diff(second[:, i], first[:, i] + np.pi) < 1e-12)
    assert np.all(angle_diff(second[:, j], np.pi - first[:, j]) < 1e-12)
    assert np.all(angle_diff(second[:, k], first[:, k] + np.pi) < 1e-12)
    # mathutils reproduces the matrix from our angles too
    assert_close(np.array([Euler(x, order).to_matrix() for x in first[::4]]), R[::4], TOL, "mathutils")


@pytest.mark.parametrize("order", ORDERS)
def test_matrix_to_euler_angles_match_mathutils_and_scipy(native, rng, order):
    R = rotation_cases(rng).as_matrix()
    j = axes(order)[1]
    ours = native.matrix_to_euler_compatible(R, np.zeros(3), order)  # mathutils' choice of the two
    first = native.matrix_to_euler(R, order)
    theirs = np.array([Matrix(m).to_euler(order) for m in R])
    both = native.matrix_to_euler_both(R, order)
    sums = np.abs(both).sum(axis=2)
    # away from gimbal lock, and where the two solutions are not tied for "smaller"
    clear = (np.abs(np.cos(first[:, j])) > 0.05) & (np.abs(sums[:, 0] - sums[:, 1]) > 1e-4)
    assert clear.sum() > N // 2
    # float32 atan2 of float32 entries: error ~ 6e-8 / |cos middle|
    tol = TOL / np.abs(np.cos(first[clear, j]))[:, None]
    assert np.all(angle_diff(ours[clear], theirs[clear]) < tol)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # scipy warns of gimbal lock
        sp = Rotation.from_matrix(R).as_euler(order.lower())
    ok = np.abs(np.cos(first[:, j])) > 1e-3
    assert np.all(angle_diff(first[ok][:, axes(order)], sp[ok]) < 1e-9)
    # float32 reproduces within TOL32, angle dtype follows
    e32 = native.matrix_to_euler(R.astype(np.float32), order)
    assert e32.dtype == np.float32
    assert_close(native.euler_to_matrix(e32.astype(np.float64), order), R, TOL32, "float32")


@pytest.mark.parametrize("order", ORDERS)
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_gimbal_lock_sets_the_last_angle_to_zero_like_mathutils(native, rng, order, sign):
    e = rng.uniform(-np.pi, np.pi, (300, 3))
    i, j, k = axes(order)
    e[:, j] = sign * np.pi / 2
    R = native.euler_to_matrix(e, order)  # cos(pi/2) = 6e-17: locked in float64
    ours = native.matrix_to_euler(R, order)
    assert np.all(ours[:, k] == 0)
    assert_close(native.euler_to_matrix(ours, order), R, 1e-14, "reproduced")
    theirs = np.array([Matrix(m).to_euler(order) for m in R])
    assert np.all(np.abs(theirs[:, k]) < 1e-6)
    assert np.all(angle_diff(ours[:, i], theirs[:, i]) < 1e-5)  # float32 atan2 of float32 entries
    # float32 input, straight from mathutils' matrices
    R32 = np.array([Euler(x, order).to_matrix() for x in e], dtype=np.float32)
    ours32 = native.matrix_to_euler(R32, order)
    assert_close(native.euler_to_matrix(ours32, order), R32, 4e-6, "float32 at the lock")


@pytest.mark.parametrize("order", ORDERS)
def test_compatible_euler_matches_mathutils_compat(native, rng, order):
    truth = euler_cases(rng, order, 1000) * 0.9  # keep clear of exact lock
    turns = 2 * np.pi * rng.integers(-2, 3, truth.shape)
    previous = truth + turns + rng.normal(0, 0.02, truth.shape)
    R = native.euler_to_matrix(truth, order)
    ours = native.matrix_to_euler_compatible(R, previous, order)
    theirs = np.array([Matrix(m).to_euler(order, Euler(p, order)) for m, p in zip(R, previous)])
    assert_close(ours, truth + turns, 1e-9, "ours")
    assert_close(theirs, truth + turns, 1e-4, "mathutils")  # float32 angles of ~10 rad
    # random previous angles: never farther than mathutils' answer, always reproducing R
    previous = rng.uniform(-10, 10, truth.shape)
    ours = native.matrix_to_euler_compatible(R, previous, order)
    theirs = np.array([Matrix(m).to_euler(order, Euler(p, order)) for m, p in zip(R, previous)])
    assert_close(native.euler_to_matrix(ours, order), R, 1e-12, "reproduced")
    assert np.all(np.abs(ours - previous).sum(1) <= np.abs(theirs - previous).sum(1) + 1e-4)


@pytest.mark.parametrize("order", ORDERS)
def test_sequential_bakes_a_continuous_track(native, order):
    t = np.linspace(0, 1, 1500)
    i, j, k = axes(order)
    truth = np.empty((len(t), 3))
    truth[:, i], truth[:, k] = 5 * np.pi * t, -3 * np.pi * t + 0.3  # through +-pi, several turns
    truth[:, j] = 1.2 * np.sin(7 * t)  # the middle angle, clear of the lock
    R = native.euler_to_matrix(truth, order)
    ours = native.matrix_to_euler_compatible(R, truth[0], order, sequential=True)
    assert_close(ours, truth, 1e-9, "track")
    e, theirs = Euler(truth[0], order), []
    for m in R:
        e = Matrix(m).to_euler(order, e)
        theirs.append(e)
    assert_close(ours, np.array(theirs), 1e-4, "mathutils track")


# ---- quaternions ------------------------------------------------------------

def test_matrix_to_quat_matches_mathutils_and_scipy(native, rng):
    r = rotation_cases(rng)
    R = r.as_matrix()
    q = native.matrix_to_quat(R)
    assert q.shape == (N, 4) and np.all(q[:, 0] >= 0)
    sp = wxyz(r)
    assert_close(np.abs(np.sum(q * sp, axis=1)), np.ones(N), 1e-12, "scipy, up to sign")
    mu = np.array([Matrix(m).to_quaternion() for m in R])
    sign = np.sign(np.sum(q * mu, axis=1))[:, None]
    assert_close(q, sign * mu, TOL, "mathutils, up to sign")
    q32 = native.matrix_to_quat(R.astype(np.float32))
    assert q32.dtype == np.float32
    assert_close(np.abs(np.sum(q32 * q, axis=1)), np.ones(N), TOL32, "float32")


def test_quat_to_matrix_matches_mathutils_and_scipy(native, rng):
    r = rotation_cases(rng)
    q = wxyz(r) * rng.choice([-1.0, 1.0], (N, 1))  # either sign
    R = native.quat_to_matrix(q)
    assert_close(R, r.as_matrix(), 1e-12, "scipy")
    assert_close(R, np.array([Quaternion(x).to_matrix() for x in q]), TOL, "mathutils")
    assert_close(native.quat_to_matrix(q.astype(np.float32)), R, TOL32, "float32")
    assert_close(native.quat_to_matrix(native.matrix_to_quat(R)), R, 1e-14, "round trip")


def test_quat_axis_angle_match_mathutils(native, rng):
    r = rotation_cases(rng)
    q = wxyz(r) * rng.choice([-1.0, 1.0], (N, 1))
    axis, angle = native.quat_to_axis_angle(q)
    assert axis.shape == (N, 3) and angle.shape == (N,)
    assert np.all((angle >= 0) & (angle <= 2 * np.pi))
    assert_close(native.axis_angle_to_quat(axis, angle), q, 1e-14, "gives q back")
    # mathutils takes 2 acos(w) and v / sin(acos(w)) in float32: to 1e-6 only away from 0 and 2 pi
    theirs = [Quaternion(x).to_axis_angle() for x in q]
    ok = (angle > 1) & (angle < 2 * np.pi - 1)
    assert_close(axis[ok], np.array([a for a, _ in theirs])[ok], TOL, "axis")
    assert_close(angle[ok], np.array([t for _, t in theirs])[ok], TOL, "angle")
    # scipy's rotation vector of the w >= 0 quaternion
    canon = np.where(q[:, :1] < 0, -q, q)
    axis, angle = native.quat_to_axis_angle(canon)
    assert_close(axis * angle[:, None], Rotation.from_quat(xyzw(canon)).as_rotvec(), 1e-12, "scipy")
    # axis-angle to quaternion, axes of any length
    axes_ = rng.normal(size=(N, 3)) * rng.uniform(0.01, 10, (N, 1))
    angles = np.concatenate([rng.uniform(-7, 7, N - 6), [0, 1e-9, np.pi, np.pi - 1e-9, -np.pi, 2 * np.pi]])
    ours = native.axis_angle_to_quat(axes_, angles)
    theirs = np.array([Quaternion(Vector(a), t) for a, t in zip(axes_, angles)])
    # mathutils wraps the angle to [-pi, pi) first, giving -q beyond; we keep the angle as
    # given, so that quat_to_axis_angle's angles in [0, 2 pi] come back to q itself
    inside = np.abs(angles) < np.pi - 1e-6
    assert_close(ours[inside], theirs[inside], TOL, "mathutils")
    assert_close(np.abs(np.sum(ours * theirs, axis=1)), np.ones(N), TOL, "mathutils, up to sign")
    unit = axes_ / np.linalg.norm(axes_, axis=1, keepdims=True)
    sp = wxyz(Rotation.from_rotvec(unit * angles[:, None]))
    assert_close(np.abs(np.sum(ours * sp, axis=1)), np.ones(N), 1e-12, "scipy, up to sign")


def test_axis_angle_matrix_matches_mathutils_and_scipy(native, rng):
    axes_ = rng.normal(size=(N, 3)) * rng.uniform(0.01, 10, (N, 1))
    angles = rng.uniform(-7, 7, N)
    angles[:200] = rng.choice([0.0, 1e-9, -1e-9, np.pi, np.pi - 1e-9, -np.pi + 1e-9, 1e-12], 200)
    R = native.axis_angle_to_matrix(axes_, angles)
    assert_close(R, np.array([Matrix.Rotation(t, 3, Vector(a)) for a, t in zip(axes_, angles)]), TOL, "mathutils")
    unit = axes_ / np.linalg.norm(axes_, axis=1, keepdims=True)
    assert_close(R, Rotation.from_rotvec(unit * angles[:, None]).as_matrix(), 1e-12, "scipy")
    # the inverse: angle in [0, pi], accurate at 0 and at pi
    r = rotation_cases(rng)
    axis, angle = native.matrix_to_axis_angle(r.as_matrix())
    assert np.all((angle >= 0) & (angle <= np.pi))
    rv = r.as_rotvec()
    sp_angle = np.linalg.norm(rv, axis=1)
    assert_close(angle, sp_angle, 1e-12, "angle")
    away = sp_angle < np.pi - 1e-6  # at pi the axis sign is free
    assert_close((axis * angle[:, None])[away], rv[away], 1e-10, "rotation vector")
    half = ~away
    assert np.all(np.minimum(np.linalg.norm(axis[half] - rv[half] / sp_angle[half, None], axis=1),
                             np.linalg.norm(axis[half] + rv[half] / sp_angle[half, None], axis=1)) < 1e-7)
    assert_close(native.axis_angle_to_matrix(axis, angle), r.as_matrix(), 1e-14, "round trip")
    mu = [Matrix(m).to_quaternion().to_axis_angle() for m in r.as_matrix()]
    ok = (angle > 0.5) & (angle < np.pi - 0.5)
    assert_close(axis[ok], np.array([a for a, _ in mu])[ok], TOL, "mathutils axis")


def test_quaternion_algebra_matches_mathutils_and_scipy(native, rng):
    a = rng.normal(size=(N, 4))
    b = rng.normal(size=(N, 4))
    ab = native.quat_multiply(a, b)
    assert_close(ab, np.array([Quaternion(x) @ Quaternion(y) for x, y in zip(a, b)]), 1e-5, "mathutils @")
    ua, ub = native.quat_normalize(a), native.quat_normalize(b)
    assert_close(ua, np.array([Quaternion(x).normalized() for x in a]), TOL, "normalized")
    sp = wxyz(Rotation.from_quat(xyzw(ua)) * Rotation.from_quat(xyzw(ub)))
    assert_close(np.abs(np.sum(native.quat_multiply(ua, ub) * sp, axis=1)), np.ones(N), 1e-12, "scipy *")
    assert_close(native.quat_conjugate(a), np.array([Quaternion(x).conjugated() for x in a]), TOL * 10, "conjugated")
    assert_close(native.quat_inverse(a), np.array([Quaternion(x).inverted() for x in a]), 1e-5, "inverted")
    assert_close(native.quat_multiply(a, native.quat_inverse(a)), np.tile([1.0, 0, 0, 0], (N, 1)), 1e-14, "q q^-1")
    v = rng.normal(size=(N, 3)) * 3
    rotated = native.quat_rotate(ua, v)
    assert_close(rotated, np.array([Quaternion(q) @ Vector(x) for q, x in zip(ua, v)]), 1e-5, "mathutils @ Vector")
    assert_close(rotated, Rotation.from_quat(xyzw(ua)).apply(v), 1e-12, "scipy apply")
    # one quaternion for many vectors, one vector for many quaternions
    assert_close(native.quat_rotate(ua[0], v), Rotation.from_quat(xyzw(ua[0])).apply(v), 1e-12, "broadcast q")
    assert_close(native.quat_rotate(ua, v[0]), Rotation.from_quat(xyzw(ua)).apply(v[0]), 1e-12, "broadcast v")
    assert_close(native.quat_multiply(a[0], b), np.array([Quaternion(a[0]) @ Quaternion(y) for y in b]), 1e-5, "1 x N")


def test_large_batches_run_in_parallel_and_agree(native, rng):
    n = 100_000  # above the parallel threshold
    r = Rotation.random(n, random_state=np.random.RandomState(7))
    e = rng.uniform(-np.pi, np.pi, (n, 3))
    assert_close(native.euler_to_matrix(e, "ZYX"), scipy_from_euler(e, "ZYX").as_matrix(), 1e-12, "euler")
    q = native.matrix_to_quat(r.as_matrix())
    assert_close(np.abs(np.sum(q * wxyz(r), axis=1)), np.ones(n), 1e-12, "quat")
    assert_close(native.quat_to_matrix(wxyz(r)), r.as_matrix(), 1e-12, "matrix")


# ---- handedness -------------------------------------------------------------

MIRROR = np.diag([1.0, 1.0, -1.0])


@pytest.mark.parametrize("order", ORDERS)
def test_flip_handedness_is_the_z_mirror(native, rng, order):
    e = rng.uniform(-np.pi, np.pi, (500, 3))
    R = scipy_from_euler(e, order).as_matrix()
    L = native.flip_handedness_matrix(R)
    assert_close(L, MIRROR @ R @ MIRROR, 0.0, "M R M")
    assert_close(np.array([Euler(x, order).to_matrix() for x in native.flip_handedness_euler(e)]), L, TOL, "euler")
    q = native.matrix_to_quat(R)
    assert_close(native.quat_to_matrix(native.flip_handedness_quat(q)), L, 1e-12, "quaternion")
    d = rng.normal(size=(500, 3))
    assert_close(native.flip_handedness_vector(d), d @ MIRROR, 0.0, "translation")
    T = np.tile(np.eye(4), (500, 1, 1))
    T[:, :3, :3], T[:, :3, 3] = R, d
    TL = native.flip_handedness_matrix(T)
    assert_close(TL[:, :3, :3], L, 0.0, "4x4 rotation")
    assert_close(TL[:, :3, 3], d @ MIRROR, 0.0, "4x4 translation")
    assert_close(native.flip_handedness_matrix(TL), T, 0.0, "its own inverse")


# ---- shapes, dtypes, bad input ---------------------------------------------

def calls(native):
    """(name, function of dtype -> (single result, batch result))"""
    R = Euler((0.3, -0.2, 1.0)).to_matrix()
    q = list(R.to_quaternion())
    return {
        "euler_to_matrix": (lambda a: native.euler_to_matrix(a, "YZX"), [0.1, 0.2, 0.3], (3, 3)),
        "matrix_to_euler": (lambda a: native.matrix_to_euler(a, "ZXY", 1), [list(r) for r in R], (3,)),
        "matrix_to_euler_both": (native.matrix_to_euler_both, [list(r) for r in R], (2, 3)),
        "matrix_to_quat": (native.matrix_to_quat, [list(r) for r in R], (4,)),
        "quat_to_matrix": (native.quat_to_matrix, q, (3, 3)),
        "quat_conjugate": (native.quat_conjugate, q, (4,)),
        "quat_inverse": (native.quat_inverse, q, (4,)),
        "quat_normalize": (native.quat_normalize, q, (4,)),
        "flip_handedness_matrix": (native.flip_handedness_matrix, [list(r) for r in R], (3, 3)),
        "flip_handedness_euler": (native.flip_handedness_euler, [0.1, 0.2, 0.3], (3,)),
        "flip_handedness_vector": (native.flip_handedness_vector, [0.1, 0.2, 0.3], (3,)),
        "flip_handedness_quat": (native.flip_handedness_quat, q, (4,)),
    }


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_shapes_and_dtypes_follow_the_input(native, dtype):
    for name, (f, item, out_shape) in calls(native).items():
        x = np.asarray(item, dtype=dtype)
        single = f(x)
        assert single.shape == out_shape and single.dtype == dtype, name
        batch = f(np.stack([x] * 5))
        assert batch.shape == (5,) + out_shape and batch.dtype == dtype, name
        assert_close(batch[3], single, 0.0, name)
        assert f(np.zeros((0,) + x.shape, dtype=dtype)).shape == (0,) + out_shape, name
    axis, angle = np.array([0, 0, 2], dtype=dtype), dtype(0.5)
    for f, shape in ((native.axis_angle_to_matrix, (3, 3)), (native.axis_angle_to_quat, (4,))):
        assert f(axis, angle).shape == shape and f(axis, angle).dtype == dtype
        assert f(axis, 0.5).dtype == dtype, "a Python number keeps the axis' dtype"
        assert f(axis, np.zeros(4, dtype=dtype)).shape == (4,) + shape
        assert f(np.stack([axis] * 3), angle).shape == (3,) + shape
    a, t = native.matrix_to_axis_angle(np.eye(3, dtype=dtype))
    assert a.dtype == t.dtype == dtype and t.shape == () and a.tolist() == [0, 1, 0]
    a, t = native.quat_to_axis_angle(np.ones((2, 4), dtype=dtype) / 2)
    assert a.shape == (2, 3) and t.shape == (2,) and t.dtype == dtype
    q = np.array([1, 0, 0, 0], dtype=dtype)
    assert native.quat_rotate(q, np.ones((6, 3), dtype=dtype)).dtype == dtype
    assert native.quat_multiply(q, q).dtype == dtype
    assert native.matrix_to_euler_compatible(np.eye(3, dtype=dtype), np.zeros(3), "XYZ").dtype == dtype
    assert native.flip_handedness_matrix(np.eye(4, dtype=dtype)).shape == (4, 4)


def test_out_writes_into_the_callers_array(native, rng):
    e = rng.uniform(-3, 3, (100, 3))
    R = np.empty((100, 3, 3))
    assert native.euler_to_matrix(e, "ZXY", out=R) is R
    assert_close(R, native.euler_to_matrix(e, "ZXY"), 0.0, "out")
    q = native.matrix_to_quat(R) * 3
    assert native.quat_normalize(q, out=q) is q  # in place: same shape
    assert_close(np.linalg.norm(q, axis=1), np.ones(100), 1e-15, "normalised in place")
    v = rng.normal(size=(100, 3))
    rotated = native.quat_rotate(q, v)
    native.quat_rotate(q, v, out=v)
    assert_close(v, rotated, 0.0, "rotated in place")
    f = np.empty(4, dtype=np.float32)
    assert native.axis_angle_to_quat(np.array([0, 0, 1], np.float32), 0.5, out=f) is f
    with pytest.raises(ValueError, match="dtype float64"):
        native.euler_to_matrix(e, out=np.empty((100, 3, 3), np.float32))
    with pytest.raises(ValueError, match=r"expected shape \(100, 3, 3\)"):
        native.euler_to_matrix(e, out=np.empty((99, 3, 3)))
    with pytest.raises(ValueError, match="C-contiguous"):
        native.quat_conjugate(q, out=np.empty((4, 100)).T)
    with pytest.raises(ValueError, match="writeable"):
        ro = np.empty((100, 4))
        ro.flags.writeable = False
        native.quat_conjugate(q, out=ro)
    buf = np.zeros((101, 4))
    buf[:, 0] = 1
    with pytest.raises(ValueError, match="shares memory"):
        native.quat_conjugate(buf[1:], out=buf[:-1])
    with pytest.raises(ValueError, match="shares memory"):  # q[0] applies to every item
        native.quat_multiply(q[0], q, out=q)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_fortran_ordered_and_strided_input_give_the_right_result(native, rng, dtype):
    # Copied once to C order (the binding contract): the result is that of the C-ordered
    # array, and SciPy's rotation of it.
    e = rng.uniform(-3, 3, (50, 3)).astype(dtype)
    fortran, strided = np.asfortranarray(e), np.repeat(e, 2, axis=0)[::2]
    assert not fortran.flags.c_contiguous and not strided.flags.c_contiguous
    want = native.euler_to_matrix(e, "ZXY")
    for given in (fortran, strided):
        got = native.euler_to_matrix(given, "ZXY")
        assert got.dtype == dtype
        np.testing.assert_array_equal(got, want)
    assert_close(want, scipy_from_euler(e, "ZXY").as_matrix(), TOL32 if dtype == np.float32 else 1e-12, "scipy")


def test_bad_input_raises_value_error(native):
    R = np.eye(3)
    cases = [
        (lambda: native.euler_to_matrix([0, 0, 0.0], "xyz"), "unknown Euler order"),
        (lambda: native.matrix_to_euler(R, "XYX"), "unknown Euler order"),
        (lambda: native.euler_to_matrix(np.zeros((4, 2))), "shape"),
        (lambda: native.euler_to_matrix([np.nan, 0, 0]), "NaN"),
        (lambda: native.euler_to_matrix(np.array([1, 2, 3])), "dtype"),
        (lambda: native.matrix_to_euler(R, "XYZ", solution=2), "solution must be 0 or 1"),
        (lambda: native.matrix_to_euler(2 * R), "not a rotation matrix"),
        (lambda: native.matrix_to_euler(np.diag([1.0, 1, -1])), "not a rotation matrix"),  # det -1
        (lambda: native.matrix_to_quat(np.stack([R, R + 1e-3])), r"matrix\[1\] is not a rotation"),
        (lambda: native.matrix_to_quat(np.full((3, 3), np.inf)), "NaN or infinite"),
        (lambda: native.matrix_to_axis_angle(np.ones((3, 4))), "shape"),
        (lambda: native.matrix_to_euler_compatible(np.stack([R] * 3), np.zeros((2, 3))), "do not combine"),
        (lambda: native.matrix_to_euler_compatible(np.stack([R] * 3), np.zeros((3, 3)), sequential=True),
         "previous"),
        (lambda: native.quat_to_matrix([1, 1, 0, 0.0]), "not a unit quaternion"),
        (lambda: native.quat_to_matrix(np.array([1 + 2e-4, 0, 0, 0], dtype=np.float32)), "not a unit quaternion"),
        (lambda: native.quat_rotate([0.9, 0, 0, 0], [1, 2, 3.0]), "not a unit quaternion"),
        (lambda: native.quat_to_axis_angle([2, 0, 0, 0.0]), "not a unit quaternion"),
        (lambda: native.quat_inverse([0, 0, 0, 0.0]), "is zero"),
        (lambda: native.quat_normalize(np.zeros((2, 4))), "is zero"),
        (lambda: native.quat_multiply(np.ones((3, 4)), np.ones((2, 4))), "do not combine"),
        (lambda: native.quat_multiply([1, 0, 0], [1, 0, 0, 0.0]), "shape"),
        (lambda: native.axis_angle_to_matrix([0, 0, 0.0], 1.0), "zero length"),
        (lambda: native.axis_angle_to_quat([0, 0, 0.0], 1.0), "zero length"),
        (lambda: native.axis_angle_to_matrix([0, 0, 1.0], np.nan), "NaN"),
        (lambda: native.axis_angle_to_matrix([0, 0, 1.0], "half"), "angle"),
        (lambda: native.flip_handedness_matrix(np.zeros((2, 2))), "shape"),
    ]
    for f, match in cases:
        with pytest.raises(ValueError, match=match):
            f()
    assert issubclass(native.InvalidInput, ValueError)
    # within tolerance: accepted (float32 data carried in float64 arrays)
    native.quat_to_matrix([1 + 5e-6, 0, 0, 0])
    native.matrix_to_quat(np.array(Euler((1, 2, 3)).to_matrix()))
