"""Curves (Bezier, Catmull-Rom, C2 Hermite, B-splines, arc length) against
independent oracles: mathutils.geometry.interpolate_bezier and scipy
(BPoly, PPoly, CubicSpline, CubicHermiteSpline, BSpline, integrate.quad)."""
import numpy as np
import pytest
from mathutils import Vector, geometry
from scipy import integrate
from scipy.interpolate import BPoly, BSpline, CubicHermiteSpline, CubicSpline, PPoly
from scipy.special import comb

TOL = 1e-6  # float64, relative to the data's scale (the kernels agree far better)


def knots_for(rng, n):
    """n strictly increasing, unevenly spaced knots."""
    return rng.uniform(-1, 1) + np.concatenate([[0.0], np.cumsum(rng.uniform(0.1, 3.0, n - 1))])


def close(a, b, tol=TOL, scale=1.0):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape, (a.shape, b.shape)
    err = np.abs(a - b).max() if a.size else 0.0
    assert err <= tol * max(scale, 1.0), "max error %g" % err


def piecewise_bezier(segments, knots):
    """scipy's piecewise Bernstein polynomial for (S, n+1, d) segments."""
    return BPoly(np.transpose(segments, (1, 0, 2)), knots)


# --- Bezier curves -------------------------------------------------------------

@pytest.mark.parametrize("d", [2, 3])  # interpolate_bezier returns 3D vectors for 4D input
def test_cubic_bezier_matches_mathutils(native, rng, d):
    for _ in range(300):
        p = rng.uniform(-10, 10, (4, d))
        res = int(rng.integers(2, 40))
        want = geometry.interpolate_bezier(*[Vector(q) for q in p], res)  # u = i / (res - 1), both ends
        got = native.bezier(p, np.linspace(0, 1, res))
        close(got, np.array([list(v) for v in want]), 1e-5, 10)  # mathutils works in float32


def test_bezier_any_degree_matches_bpoly_and_the_bernstein_sum(native, rng):
    for _ in range(2000):
        n = int(rng.integers(1, 31))
        d = int(rng.integers(1, 5))
        p = rng.uniform(-1, 1, (n + 1, d))
        u = rng.uniform(0, 1, 16)
        got = native.bezier(p, u)
        close(got, BPoly(p[:, None, :], [0, 1])(u))
        i = np.arange(n + 1)
        basis = comb(n, i) * u[:, None] ** i * (1 - u[:, None]) ** (n - i)
        close(got, basis @ p)
        close(native.de_casteljau(p, u), got)


def test_bezier_derivatives_match_bpoly(native, rng):
    for _ in range(500):
        n = int(rng.integers(1, 20))
        k = int(rng.integers(0, 4))
        p = rng.uniform(-1, 1, (n + 1, 3))
        u = rng.uniform(0, 1, 8)
        want = BPoly(p[:, None, :], [0, 1]).derivative(k)(u) if k else BPoly(p[:, None, :], [0, 1])(u)
        scale = np.abs(want).max()
        close(native.bezier(p, u, derivative=k), want, scale=scale)
        d = native.bezier_derivative(p, order=k)
        close(native.bezier(d, u), want, scale=scale)
        if k == 1:
            close(d, n * np.diff(p, axis=0), 1e-12)


def test_bezier_split_retraces_the_curve(native, rng):
    for _ in range(300):
        p = rng.uniform(-1, 1, (int(rng.integers(2, 15)), 3))
        u = rng.uniform(0.05, 0.95)
        left, right = native.bezier_split(p, u)
        v = rng.uniform(0, 1, 10)
        close(native.bezier(left, v), native.bezier(p, u * v))
        close(native.bezier(right, v), native.bezier(p, u + (1 - u) * v))


def test_bezier_matrix_matches_binomials_and_power_form(native, rng):
    for n in range(0, 31):
        M = native.bezier_matrix(n)
        i, j = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij")
        want = np.where(j >= i, (-1.0) ** (j - i) * comb(n, j) * comb(j, i), 0.0)
        np.testing.assert_array_equal(M, want)
    for _ in range(200):
        n = int(rng.integers(1, 9))
        p = rng.uniform(-1, 1, (n + 1, 2))
        coeffs = native.bezier_matrix(n).T @ p  # rows a_0..a_n
        u = rng.uniform(0, 1, 5)
        close(np.vander(u, n + 1, increasing=True) @ coeffs, native.bezier(p, u), 1e-9)


def test_high_degree_bezier_is_stable(native, rng):
    # Degree 30 with coordinates of size 100: Bernstein agrees with scipy's BPoly.
    p = rng.uniform(-100, 100, (31, 3))
    u = np.linspace(0, 1, 1001)
    close(native.bezier(p, u), BPoly(p[:, None, :], [0, 1])(u), 1e-9, 100)


def test_float32_in_float32_out(native, rng):
    p = rng.uniform(-1, 1, (5, 3)).astype(np.float32)
    got = native.bezier(p, np.linspace(0, 1, 11))
    assert got.dtype == np.float32 and got.shape == (11, 3)
    close(got, native.bezier(p.astype(np.float64), np.linspace(0, 1, 11)), 1e-5)
    assert native.bezier(p, 0.5).shape == (3,)
    assert native.catmull_rom(p).dtype == np.float32
    assert native.bspline_eval(p, [0.5, 1.5]).dtype == np.float32
    assert native.hermite_spline(p).dtype == np.float32
    table = native.ArcLengthTable(p)
    assert table.u_at(np.float32([0.0, table.length * 0.5])).dtype == np.float32
    assert isinstance(table.u_at(0.1), float)


# --- cubic basis conversion ----------------------------------------------------

def test_cubic_conversions_match_scipy(native, rng):
    for _ in range(500):
        d = int(rng.integers(1, 5))
        b = rng.uniform(-1, 1, (4, d))
        u = rng.uniform(0, 1, 8)
        # Bezier -> monomial: PPoly.from_bernstein_basis (coefficients highest power first).
        mono = native.convert_cubic(b, "bezier", "monomial")
        close(mono, PPoly.from_bernstein_basis(BPoly(b[:, None, :], [0, 1])).c[::-1, 0, :], 1e-12)
        # Hermite [p0, p1, p0', p1'] -> Bezier: the same curve as CubicHermiteSpline.
        h = rng.uniform(-1, 1, (4, d))
        close(native.bezier(native.convert_cubic(h, "hermite", "bezier"), u),
              CubicHermiteSpline([0, 1], h[:2], h[2:])(u))
        # B-spline -> Bezier: the same curve as BSpline on uniform knots.
        close(native.bezier(native.convert_cubic(h, "bspline", "bezier"), u),
              BSpline(np.arange(-3.0, 5.0), h, 3)(u))
        close(native.convert_cubic(native.convert_cubic(h, "hermite", "bspline"), "bspline", "hermite"), h, 1e-12)
        M = native.cubic_basis_matrix("hermite")
        close((h.T @ M @ np.vander(u, 4, increasing=True).T).T, CubicHermiteSpline([0, 1], h[:2], h[2:])(u))
    batch = rng.uniform(-1, 1, (5, 4, 3))
    assert native.convert_cubic(batch, "bezier", "hermite").shape == (5, 4, 3)


# --- Catmull-Rom -------------------------------------------------------------

@pytest.mark.parametrize("ends", ["linear", "phantom", "natural"])
def test_catmull_rom_interpolates_with_secant_tangents(native, rng, ends):
    for trial in range(400):
        P = int(rng.integers(3, 12))
        d = int(rng.integers(1, 5))
        p = rng.uniform(-1, 1, (P, d))
        t = knots_for(rng, P) if trial % 4 else np.arange(P, dtype=float)
        seg = native.catmull_rom(p, knots=t, ends=ends)
        assert seg.shape == (P - 1, 4, d)
        curve = piecewise_bezier(seg, t)  # scipy evaluates the segments independently
        close(curve(t), p, 1e-12)
        slope = curve.derivative()
        secant = (p[2:] - p[:-2]) / (t[2:] - t[:-2])[:, None]
        close(slope(t[1:-1]), secant, 1e-9, np.abs(secant).max())
        close(slope(t[1:-1] - 1e-12), secant, 1e-6, np.abs(secant).max())  # C1: the left side too
        chord0, chord1 = (p[1] - p[0]) / (t[1] - t[0]), (p[-1] - p[-2]) / (t[-1] - t[-2])
        if ends in ("linear", "phantom"):
            close(slope(t[[0, -1]]), np.array([chord0, chord1]), 1e-9, np.abs(secant).max())
        else:
            close(curve.derivative(2)(t[[0, -1]]), np.zeros((2, d)), 1e-8, np.abs(secant).max() * 10)
        s = rng.uniform(t[0], t[-1], 20)
        close(native.catmull_rom_eval(p, s, knots=t, ends=ends), curve(s))
        close(native.catmull_rom_eval(p, s, knots=t, ends=ends, derivative=1), slope(s), scale=np.abs(secant).max())


# --- C2 Hermite splines = the cubic spline interpolant --------------------------

@pytest.mark.parametrize("uniform", [True, False])
def test_hermite_spline_natural_matches_cubic_spline(native, rng, uniform):
    for _ in range(1000):
        P = int(rng.integers(3, 15))
        d = int(rng.integers(1, 5))
        p = rng.uniform(-1, 1, (P, d))
        t = np.arange(P, dtype=float) if uniform else knots_for(rng, P)
        cs = CubicSpline(t, p, bc_type="natural")
        v = native.hermite_spline(p, knots=None if uniform else t, ends="natural")
        scale = np.abs(cs(t, 1)).max()
        close(v, cs(t, 1), scale=scale)
        s = rng.uniform(t[0], t[-1], 20)
        kn = None if uniform else t
        close(native.hermite_eval(p, v, s, knots=kn), cs(s))
        close(native.hermite_eval(p, v, s, knots=kn, derivative=2), cs(s, 2), scale=np.abs(cs(s, 2)).max())


@pytest.mark.parametrize("uniform", [True, False])
def test_hermite_spline_clamped_matches_cubic_spline(native, rng, uniform):
    for _ in range(1000):
        P = int(rng.integers(2, 15))
        d = int(rng.integers(1, 5))
        p = rng.uniform(-1, 1, (P, d))
        d0, d1 = rng.uniform(-2, 2, d), rng.uniform(-2, 2, d)
        t = np.arange(P, dtype=float) if uniform else knots_for(rng, P)
        cs = CubicSpline(t, p, bc_type=((1, d0), (1, d1)))
        kn = None if uniform else t
        v = native.hermite_spline(p, knots=kn, ends="clamped", start_tangent=d0, end_tangent=d1)
        close(v, cs(t, 1), scale=np.abs(cs(t, 1)).max())
        s = rng.uniform(t[0], t[-1], 20)
        close(native.hermite_eval(p, v, s, knots=kn), cs(s))


def test_hermite_segments_match_cubic_hermite_spline(native, rng):
    for _ in range(300):
        P = int(rng.integers(2, 10))
        p, v = rng.uniform(-1, 1, (P, 3)), rng.uniform(-3, 3, (P, 3))
        t = knots_for(rng, P)
        s = rng.uniform(t[0], t[-1], 20)
        close(native.hermite_eval(p, v, s, knots=t), CubicHermiteSpline(t, p, v)(s))
        close(piecewise_bezier(native.hermite_segments(p, v, knots=t), t)(s), CubicHermiteSpline(t, p, v)(s))


# --- uniform cubic B-splines ----------------------------------------------------

def test_bspline_eval_matches_scipy_bspline(native, rng):
    for _ in range(1000):
        C = int(rng.integers(4, 20))
        d = int(rng.integers(1, 5))
        c = rng.uniform(-1, 1, (C, d))
        spline = BSpline(np.arange(-3.0, C + 1.0), c, 3)  # knots -3..C, base interval [0, C-3]
        u = np.concatenate([rng.uniform(0, C - 3, 20), [0.0, C - 3.0]])
        close(native.bspline_eval(c, u), spline(u))
        close(native.bspline_eval(c, u, derivative=1), spline(u, 1))
        close(native.bspline_eval(c, u, derivative=2), spline(u, 2))
        close(piecewise_bezier(native.bspline_segments(c), np.arange(C - 2.0))(u), spline(u))


@pytest.mark.parametrize("ends", ["natural", "clamped"])
def test_bspline_interpolate_reproduces_points_and_is_the_cubic_spline(native, rng, ends):
    for _ in range(1000):
        P = int(rng.integers(2, 20))
        d = int(rng.integers(1, 5))
        p = rng.uniform(-1, 1, (P, d))
        x = np.arange(P, dtype=float)
        if ends == "natural":
            c = native.bspline_interpolate(p)
            cs = CubicSpline(x, p, bc_type="natural")
        else:
            d0, d1 = rng.uniform(-2, 2, d), rng.uniform(-2, 2, d)
            c = native.bspline_interpolate(p, ends="clamped", start_tangent=d0, end_tangent=d1)
            cs = CubicSpline(x, p, bc_type=((1, d0), (1, d1)))
        assert c.shape == (P + 2, d)
        close(native.bspline_eval(c, x), p, 1e-12)
        u = rng.uniform(0, P - 1, 20)
        close(native.bspline_eval(c, u), cs(u))


# --- arc length -----------------------------------------------------------------

def quad_length(speed, a, b, breaks=None):
    value, _ = integrate.quad(speed, a, b, epsabs=1e-13, epsrel=1e-13, limit=500, points=breaks)
    return value


def turning_points(p):
    """Roots in (0, 1) of a 1D Bezier curve's derivative: kinks of |f'| that quad must
    be told about (it misjudges them silently, by up to 1e-3 here)."""
    roots = PPoly.from_bernstein_basis(BPoly(p[:, None, 0], [0, 1]).derivative()).roots()
    return [float(r) for r in np.atleast_1d(roots) if 0 < r < 1]


def test_arc_length_of_bezier_matches_quad(native, rng):
    for _ in range(300):
        n = int(rng.integers(1, 11))
        d = int(rng.integers(1, 5))
        p = rng.uniform(-1, 1, (n + 1, d))
        hodograph = BPoly(p[:, None, :], [0, 1]).derivative()
        speed = lambda x: float(np.linalg.norm(hodograph(x)))
        kinks = turning_points(p) if d == 1 else []
        length = lambda b: quad_length(speed, 0, b, [k for k in kinks if k < b] or None)
        table = native.ArcLengthTable(p, tol=1e-10)
        assert table.error_bound <= 1e-10 + 1e-12 * table.length
        L = length(1.0)
        close(table.length, L, scale=L)
        u = rng.uniform(0, 1)
        close(table.s_at(u), length(u), scale=L)
        s = rng.uniform(0, table.length)
        close(length(table.u_at(s)), s, scale=L)  # g(g^-1(s)) = s


def test_arc_length_of_a_spline_matches_quad(native, rng):
    for _ in range(100):
        P = int(rng.integers(2, 8))
        p = rng.uniform(-1, 1, (P, 3))
        t = knots_for(rng, P)
        seg = native.catmull_rom(p, knots=t)
        table = native.ArcLengthTable.from_segments(seg, knots=t, tol=1e-10)
        hodograph = piecewise_bezier(seg, t).derivative()
        speed = lambda x: float(np.linalg.norm(hodograph(x)))
        L = sum(quad_length(speed, a, b) for a, b in zip(t[:-1], t[1:]))
        close(table.length, L, scale=L)
        s = np.sort(rng.uniform(0, table.length, 10))
        u = table.u_at(s)
        assert np.all(np.diff(u) >= 0)
        close(table.s_at(u), s, 1e-12, L)
        close(table.u_table[[0, -1]], t[[0, -1]], 1e-12)
        close(table.speed(u), [speed(x) for x in u], scale=np.abs(seg).max() * 10)


def test_arc_length_closed_forms(native):
    # (u, u^2): s(u) = u sqrt(1 + 4u^2) / 2 + asinh(2u) / 4.
    table = native.ArcLengthTable([[0, 0], [0.5, 0], [1, 1]], tol=1e-12)
    u = np.linspace(0, 1, 101)
    close(table.s_at(u), u * np.sqrt(1 + 4 * u * u) / 2 + np.arcsinh(2 * u) / 4, 1e-11)
    # A straight segment traversed at uneven speed: length = chord.
    table = native.ArcLengthTable([[0, 0, 0], [0.1, 0.2, 0.2], [0.9, 1.8, 1.8], [1, 2, 2]])
    close(table.length, 3.0, 1e-12)
    close(table.s_at(table.u_at(np.linspace(0, 3, 7))), np.linspace(0, 3, 7), 1e-12)


# --- bad input ---------------------------------------------------------------------

P4 = np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 1.0], [4.0, 0.0]])

BAD = {
    "nan point": lambda n: n.bezier(np.array([[0.0, np.nan], [1.0, 1.0]]), 0.5),
    "nan u": lambda n: n.bezier(P4, [0.2, np.nan]),
    "no points": lambda n: n.bezier(np.zeros((0, 3)), 0.5),
    "1d points": lambda n: n.bezier(P4[0], 0.5),
    "3d points": lambda n: n.bezier(np.zeros((2, 2, 2)), 0.5),
    "degree too high": lambda n: n.bezier(np.zeros((42, 3)), 0.5),
    "matrix degree too high": lambda n: n.bezier_matrix(41),
    "negative derivative": lambda n: n.bezier_derivative(P4, order=-1),
    "int dtype": lambda n: n.bezier(np.zeros((3, 2), dtype=np.int64), 0.5),
    "catmull-rom one point": lambda n: n.catmull_rom(P4[:1]),
    "knots not increasing": lambda n: n.catmull_rom(P4, knots=[0, 1, 1, 2]),
    "knots wrong length": lambda n: n.catmull_rom(P4, knots=[0, 1, 2]),
    "unknown ends": lambda n: n.catmull_rom(P4, ends="cyclic"),
    "t out of range": lambda n: n.catmull_rom_eval(P4, 3.5),
    "clamped without tangents": lambda n: n.hermite_spline(P4, ends="clamped"),
    "tangent wrong size": lambda n: n.hermite_spline(P4, ends="clamped", start_tangent=[1, 0, 0], end_tangent=[0, 1]),
    "natural with tangents": lambda n: n.hermite_spline(P4, start_tangent=[1, 0], end_tangent=[0, 1]),
    "tangents shape": lambda n: n.hermite_eval(P4, P4[:3], 1.0),
    "bspline three points": lambda n: n.bspline_eval(P4[:3], 0.5),
    "bspline u out of range": lambda n: n.bspline_eval(P4, 1.5),
    "interpolate one point": lambda n: n.bspline_interpolate(P4[:1]),
    "convert shape": lambda n: n.convert_cubic(P4[:3], "bezier", "hermite"),
    "unknown basis": lambda n: n.convert_cubic(P4, "bezier", "cardinal"),
    "s below 0": lambda n: n.ArcLengthTable(P4).u_at(-1e-9),
    "s above length": lambda n: n.ArcLengthTable(P4).u_at(1e3),
    "u out of range": lambda n: n.ArcLengthTable(P4).s_at(1.5),
    "zero tolerance": lambda n: n.ArcLengthTable(P4, tol=0.0),
    "arc length of a point": lambda n: n.ArcLengthTable(P4[:1]),
    "segments not 3d": lambda n: n.ArcLengthTable.from_segments(P4),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_input_raises_value_error(native, case):
    with pytest.raises(ValueError):
        BAD[case](native)
    with pytest.raises(native.InvalidInput):
        BAD[case](native)
