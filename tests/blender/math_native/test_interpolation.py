"""Quaternion interpolation (slerp, QuaternionSpline) against independent
oracles: mathutils.Quaternion.slerp and scipy.spatial.transform (Slerp and
Rotation, which store quaternions as x, y, z, w)."""
import numpy as np
import pytest
from mathutils import Quaternion
from scipy.spatial.transform import Rotation, Slerp


def random_quaternions(rng, n):
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def rotate_by(q, rotvec):
    """q (w, x, y, z) followed, in its own frame, by the rotation vector rotvec."""
    return wxyz(rotation(q) * Rotation.from_rotvec(rotvec))


def rotation(q):
    return Rotation.from_quat(np.roll(np.asarray(q, dtype=np.float64), -1, axis=-1))


def wxyz(r):
    return np.roll(r.as_quat(), 1, axis=-1)


def same_rotation(a, b, tol):
    """Quaternions equal up to sign, row by row."""
    err = np.minimum(np.abs(a - b).max(axis=-1), np.abs(a + b).max(axis=-1)).max()
    assert err <= tol, "max error %g" % err


def test_slerp_matches_mathutils(native, rng):
    n = 4000
    a = random_quaternions(rng, n)
    axes = rng.normal(size=(n, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    kinds = n // 4
    b = random_quaternions(rng, n)
    # Near-identical: rotated by 1e-7 .. 1e-3 rad; near the same rotation with the
    # opposite sign; and near-antipodal in 4D (180 degrees apart, a.b ~ +-1e-3).
    b[kinds:2 * kinds] = rotate_by(a[kinds:2 * kinds], axes[:kinds] * 10 ** rng.uniform(-7, -3, (kinds, 1)))
    b[2 * kinds:3 * kinds] = -rotate_by(a[2 * kinds:3 * kinds], axes[:kinds] * 10 ** rng.uniform(-7, -1, (kinds, 1)))
    b[3 * kinds:] = rotate_by(a[3 * kinds:], axes[:n - 3 * kinds] * (np.pi + rng.choice([-1, 1], (n - 3 * kinds, 1))
                                                                     * 10 ** rng.uniform(-3, -1, (n - 3 * kinds, 1))))
    u = rng.uniform(0, 1, n)
    # mathutils stores float32: give both sides the same rounded inputs.
    qa, qb = [Quaternion(q) for q in a], [Quaternion(q) for q in b]
    want = np.array([list(x.slerp(y, t)) for x, y, t in zip(qa, qb, u)])
    got = native.slerp(np.array([list(q) for q in qa]), np.array([list(q) for q in qb]), u)
    assert got.shape == (n, 4) and got.dtype == np.float64
    # Below 1 - |a.b| = 1e-4 mathutils uses plain lerp without renormalising (its
    # length then falls short of 1 by up to 2.5e-5); its direction still is slerp's.
    cos = np.abs(np.einsum("ij,ij->i", a, b))
    lerp_band = 1 - cos <= 1.01e-4  # a margin for float32 rounding of the dot product
    same_rotation(got[~lerp_band], want[~lerp_band], 1e-6)
    same_rotation(got, want / np.linalg.norm(want, axis=1, keepdims=True), 1e-6)
    assert np.abs(np.linalg.norm(got, axis=1) - 1).max() < 1e-14


def test_slerp_matches_scipy(native, rng):
    n = 3000
    a, b = random_quaternions(rng, n), random_quaternions(rng, n)
    b[: n // 3] = rotate_by(a[: n // 3], rng.normal(size=(n // 3, 3)) * 1e-6)  # tiny angles
    u = rng.uniform(0, 1, n)
    got = native.slerp(a, b, u)
    want = np.array([wxyz(Slerp([0, 1], rotation(np.stack([x, y])))([t]))[0] for x, y, t in zip(a[:500], b[:500], u[:500])])
    same_rotation(got[:500], want, 1e-12)
    # Same thing batched: the rotation a^-1 q(u) is u times the rotation a^-1 b.
    rel = (rotation(a).inv() * rotation(b)).as_rotvec()
    same_rotation(got, wxyz(rotation(a) * Rotation.from_rotvec(u[:, None] * rel)), 1e-12)


def test_slerp_endpoints_extrapolation_and_constant_speed(native, rng):
    a, b = random_quaternions(rng, 2)
    u = np.linspace(-0.5, 1.5, 201)
    q = native.slerp(a, b, u)
    assert q.shape == (201, 4)
    same_rotation(q[50], a, 1e-15)
    same_rotation(q[150], b, 1e-15)
    steps = (rotation(q[1:]) * rotation(q[:-1]).inv()).magnitude()
    assert np.ptp(steps) < 1e-12 and steps[0] > 0  # equal angle per step, past both ends too
    assert np.all(np.isfinite(native.slerp(a, -a, u)))
    same_rotation(native.slerp(a, -a, u), np.broadcast_to(a, (201, 4)), 1e-15)


def test_slerp_shapes_and_dtypes(native, rng):
    a, b = random_quaternions(rng, 5), random_quaternions(rng, 5)
    assert native.slerp(a[0], b[0], 0.25).shape == (4,)
    assert native.slerp(a[0], b, 0.25).shape == (5, 4)
    assert native.slerp(a, b[0], np.linspace(0, 1, 5)).shape == (5, 4)
    assert native.slerp(a[0], b[0], np.linspace(0, 1, 7)).shape == (7, 4)
    single = native.slerp(a[0], b, 0.25)
    for i in range(5):
        assert np.array_equal(single[i], native.slerp(a[0], b[i], 0.25))
    f32 = native.slerp(a.astype(np.float32), b.astype(np.float32), np.float32(0.3))
    assert f32.dtype == np.float32
    same_rotation(f32, native.slerp(a, b, 0.3), 1e-6)
    assert native.slerp(a.tolist(), b.tolist(), 0.3).dtype == np.float64


@pytest.mark.parametrize("args, message", [
    (([1, 0, 0, 0.1], [1, 0, 0, 0], 0.5), "unit quaternion"),
    (([1, 0, 0, 0], [2, 0, 0, 0], 0.5), "unit quaternion"),
    (([1, 0, 0, np.nan], [1, 0, 0, 0], 0.5), "NaN"),
    (([1, 0, 0, 0], [1, 0, 0, 0], np.nan), "NaN"),
    (([1, 0, 0], [1, 0, 0, 0], 0.5), "shape"),
    ((np.eye(4)[:3], np.eye(4), 0.5), "rows"),
    ((np.eye(4), np.eye(4), [0.1, 0.2]), "rows"),
    ((np.eye(4, dtype=np.int64), np.eye(4), 0.5), "dtype"),
])
def test_slerp_rejects_bad_input(native, args, message):
    with pytest.raises(ValueError, match=message):
        native.slerp(*args)


def test_slerp_accepts_norms_within_tolerance(native):
    q = native.slerp([1 + 5e-5, 0, 0, 0], [0, 1 - 5e-5, 0, 0], 0.5)  # normalised first
    assert abs(np.linalg.norm(q) - 1) < 1e-15


# --- QuaternionSpline --------------------------------------------------------------

def random_keys(rng, k, spread=2.5):
    """k keys, each at most `spread` rad from the last, random signs, uneven times."""
    steps = rng.normal(size=(k - 1, 3))
    steps *= rng.uniform(0.1, spread, (k - 1, 1)) / np.linalg.norm(steps, axis=1, keepdims=True)
    r = [Rotation.from_quat(random_quaternions(rng, 1)[0])]
    for s in steps:
        r.append(r[-1] * Rotation.from_rotvec(s))
    keys = np.array([wxyz(x) for x in r]) * rng.choice([-1, 1], (k, 1))
    times = np.cumsum(rng.uniform(0.2, 2.0, k)) - 1.0
    return keys, times


def omega_differenced(q0, q1, dt):
    """World-frame angular velocity taking q0 to q1 in time dt."""
    return (rotation(q1) * rotation(q0).inv()).as_rotvec() / dt


def test_spline_interpolates_keys_without_sign_jumps(native, rng):
    for _ in range(20):
        keys, times = random_keys(rng, int(rng.integers(2, 9)))
        s = native.QuaternionSpline(keys, times)
        at_keys = s(times)
        for key, q in zip(keys, at_keys):  # the same rotation matrix, by mathutils
            assert np.abs(np.array(Quaternion(key).to_matrix()) - np.array(Quaternion(q).to_matrix())).max() < 1e-6
        same_rotation(at_keys, keys, 1e-12)
        assert np.all(np.einsum("ij,ij->i", s.keys[1:], s.keys[:-1]) >= 0)
        dense = s(np.linspace(times[0], times[-1], 3000))
        assert np.einsum("ij,ij->i", dense[1:], dense[:-1]).min() > 0.99
        assert np.abs(np.linalg.norm(dense, axis=1) - 1).max() < 1e-13


def test_spline_of_two_keys_is_slerp(native, rng):
    for _ in range(50):
        keys, times = random_keys(rng, 2, spread=3.1)
        t = np.linspace(times[0], times[1], 25)
        got = native.QuaternionSpline(keys, times)(t)
        a, b = Quaternion(keys[0]), Quaternion(keys[1])
        want = np.array([list(a.slerp(b, x)) for x in (t - times[0]) / (times[1] - times[0])])
        same_rotation(got, want / np.linalg.norm(want, axis=1, keepdims=True), 1e-6)


def test_spline_angular_velocity_matches_differences(native, rng):
    h = 1e-5
    for _ in range(10):
        keys, times = random_keys(rng, 6)
        s = native.QuaternionSpline(keys, times)
        t = rng.uniform(times[0] + h, times[-1] - h, 200)
        want = omega_differenced(s(t - h), s(t + h), 2 * h)
        got = s.angular_velocity(t)
        assert got.shape == (200, 3)
        assert np.abs(got - want).max() < 1e-6 * (1 + np.abs(want).max())


def test_spline_is_c1_at_keys(native, rng):
    dt = 1e-6
    slerp_jump = 0.0
    for _ in range(10):
        keys, times = random_keys(rng, 7)
        s = native.QuaternionSpline(keys, times)
        inner = times[1:-1]
        left = omega_differenced(s(inner - dt), s(inner), dt)
        right = omega_differenced(s(inner), s(inner + dt), dt)
        assert np.abs(left - right).max() < 1e-4 * (1 + np.abs(left).max())
        assert np.abs(s.angular_velocity(inner) - right).max() < 1e-4 * (1 + np.abs(left).max())
        # Piecewise slerp through the same keys (scipy) is only C0: the same test sees its jump.
        pw = Slerp(times, rotation(keys))
        pl = omega_differenced(wxyz(pw(inner - dt)), wxyz(pw(inner)), dt)
        pr = omega_differenced(wxyz(pw(inner)), wxyz(pw(inner + dt)), dt)
        slerp_jump = max(slerp_jump, np.abs(pl - pr).max())
    assert slerp_jump > 0.1


def test_spline_rotates_uniformly_when_keys_do(native, rng):
    # Keys about one axis at angles proportional to uneven times: constant omega.
    keys, times = random_keys(rng, 8)
    start = Rotation.from_quat(random_quaternions(rng, 1)[0])
    axis = rng.normal(size=3)
    axis *= 1.2 / np.linalg.norm(axis)  # rad per unit time
    keys = wxyz(start * Rotation.from_rotvec(times[:, None] * axis))
    s = native.QuaternionSpline(keys, times)
    t = np.linspace(times[0], times[-1], 500)
    same_rotation(s(t), wxyz(start * Rotation.from_rotvec(t[:, None] * axis)), 1e-12)
    assert np.abs(s.angular_velocity(t) - start.apply(axis)).max() < 1e-12


def test_spline_key_signs_do_not_change_the_rotations(native, rng):
    keys, times = random_keys(rng, 6)
    t = np.linspace(times[0] - 1, times[-1] + 1, 400)
    flipped = keys * rng.choice([-1, 1], (6, 1))
    a, b = native.QuaternionSpline(keys, times), native.QuaternionSpline(flipped, times)
    same_rotation(a(t), b(t), 1e-14)
    assert np.abs(a.angular_velocity(t) - b.angular_velocity(t)).max() < 1e-12


def test_spline_defaults_ends_shapes_and_dtypes(native, rng):
    keys, _ = random_keys(rng, 4)
    s = native.QuaternionSpline(keys)
    assert np.array_equal(s.times, [0, 1, 2, 3])
    assert s(1.5).shape == (4,) and s(np.array([1.5])).shape == (1, 4)
    assert np.array_equal(s(1.5), s.evaluate(1.5))
    assert np.array_equal(s(-2.0), s(0.0)) and np.array_equal(s(9.0), s(3.0))
    assert np.array_equal(s.angular_velocity([-2.0, 9.0]), np.zeros((2, 3)))
    s32 = native.QuaternionSpline(keys.astype(np.float32), np.arange(4, dtype=np.float32))
    t = np.linspace(0, 3, 50)
    assert s32(t).dtype == np.float32 and s32.angular_velocity(t).dtype == np.float32
    assert s32.keys.dtype == np.float32
    same_rotation(s32(t), s(t), 2e-6)


@pytest.mark.parametrize("keys, times, message", [
    ([[1, 0, 0, 0]], None, "at least 2 keys"),
    ([[1, 0, 0, 0], [0, 1.1, 0, 0]], None, "unit quaternion"),
    ([[1, 0, 0, 0], [0, 1, 0, 0]], [0, 1, 2], "times"),
    ([[1, 0, 0, 0], [0, 1, 0, 0]], [1, 1], "strictly increasing"),
    ([[1, 0, 0, 0], [0, 1, 0, 0]], [0, np.nan], "NaN"),
    ([[1, 0, 0], [0, 1, 0]], None, "shape"),
])
def test_spline_rejects_bad_input(native, keys, times, message):
    with pytest.raises(ValueError, match=message):
        native.QuaternionSpline(keys, times)


def test_spline_rejects_nan_times(native):
    s = native.QuaternionSpline([[1, 0, 0, 0], [0, 1, 0, 0]])
    with pytest.raises(ValueError, match="NaN"):
        s([0.5, np.nan])
