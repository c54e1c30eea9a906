"""Surface patches (bilinear, tensor-product Bezier) against independent oracles:
the Bernstein double sum written out with scipy.special.comb, central finite
differences of it, and mathutils.geometry.interpolate_bezier applied row by row."""
import numpy as np
import pytest
from mathutils import Vector, geometry
from scipy.special import comb


def bernstein(n, s):
    """(len(s), n+1) values B_i^n(s)."""
    i = np.arange(n + 1)
    s = np.asarray(s, dtype=np.float64)[:, None]
    return comb(n, i) * s ** i * (1 - s) ** (n - i)


def reference(control, uv):
    """f(u, v) = sum_ij b_ij B_i^m(u) B_j^n(v) for control (m+1, n+1, 3), uv (N, 2)."""
    m, n = control.shape[0] - 1, control.shape[1] - 1
    return np.einsum("pi,pj,ijk->pk", bernstein(m, uv[:, 0]), bernstein(n, uv[:, 1]), control)


def differenced(control, uv, h=1e-5):
    """Central differences of the reference: du, dv, duv."""
    f = lambda du, dv: reference(control, uv + np.array([du, dv]))
    return ((f(h, 0) - f(-h, 0)) / (2 * h), (f(0, h) - f(0, -h)) / (2 * h),
            (f(h, h) - f(h, -h) - f(-h, h) + f(-h, -h)) / (4 * h * h))


def close(a, b, tol):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape, (a.shape, b.shape)
    err = np.abs(a - b).max()
    assert err <= tol, "max error %g" % err


DEGREES = [(3, 3), (1, 1), (2, 5), (5, 2), (1, 3), (8, 8)]


@pytest.mark.parametrize("m, n", DEGREES)
def test_bezier_patch_matches_the_bernstein_sum(native, rng, m, n):
    for _ in range(20):
        control = rng.uniform(-1, 1, (m + 1, n + 1, 3))
        uv = rng.uniform(-0.2, 1.2, (300, 2))  # outside [0, 1]^2 the polynomial extends
        got = native.bezier_patch(control, uv)
        assert got.shape == (300, 3) and got.dtype == np.float64
        close(got, reference(control, uv), 1e-12)


@pytest.mark.parametrize("m, n", DEGREES)
def test_bezier_patch_derivatives_match_central_differences(native, rng, m, n):
    for _ in range(10):
        control = rng.uniform(-1, 1, (m + 1, n + 1, 3))
        uv = rng.uniform(0, 1, (100, 2))
        p, du, dv, duv, normal = native.bezier_patch(control, uv, derivatives=True)
        close(p, native.bezier_patch(control, uv), 0)
        fu, fv, fuv = differenced(control, uv)
        scale = 1 + m * n
        close(du, fu, 1e-8 * scale)
        close(dv, fv, 1e-8 * scale)
        close(duv, fuv, 1e-4 * scale)
        cross = np.cross(fu, fv)
        close(normal, cross / np.linalg.norm(cross, axis=1, keepdims=True), 1e-6)


def test_bicubic_matches_mathutils_interpolate_bezier_row_by_row(native, rng):
    # The tensor product: Bezier curves in v through each row i, then in u through those.
    res = 9
    s = np.linspace(0, 1, res)  # interpolate_bezier samples u = k / (res - 1)
    for _ in range(20):
        control = rng.uniform(-1, 1, (4, 4, 3))
        rows = [geometry.interpolate_bezier(*[Vector(b) for b in control[i]], res) for i in range(4)]
        want = np.empty((res, res, 3))  # [k_u, k_v]
        for kv in range(res):
            column = geometry.interpolate_bezier(*[rows[i][kv] for i in range(4)], res)
            want[:, kv] = [list(x) for x in column]
        uv = np.stack(np.meshgrid(s, s, indexing="ij"), axis=-1).reshape(-1, 2)
        close(native.bezier_patch(control, uv).reshape(res, res, 3), want, 1e-5)  # mathutils: float32


def test_bicubic_corner_tangents_and_twists(native, rng):
    b = rng.uniform(-1, 1, (4, 4, 3))
    corners = np.array([[0, 0], [1, 0], [0, 1], [1, 1]], dtype=np.float64)
    p, du, dv, duv, _ = native.bezier_patch(b, corners, derivatives=True)
    close(p, [b[0, 0], b[3, 0], b[0, 3], b[3, 3]], 1e-14)
    close(du, 3 * np.array([b[1, 0] - b[0, 0], b[3, 0] - b[2, 0], b[1, 3] - b[0, 3], b[3, 3] - b[2, 3]]), 1e-13)
    close(dv, 3 * np.array([b[0, 1] - b[0, 0], b[3, 1] - b[3, 0], b[0, 3] - b[0, 2], b[3, 3] - b[3, 2]]), 1e-13)
    twist = lambda i, j: b[i, j] - b[i, j + 1] - b[i + 1, j] + b[i + 1, j + 1]  # mixed difference
    close(duv, 9 * np.array([twist(0, 0), twist(2, 0), twist(0, 2), twist(2, 2)]), 1e-12)


def test_normals_at_a_collapsed_edge_are_the_limit(native, rng):
    # A triangle-like patch: the whole v = 0 row collapsed to one apex.
    control = rng.uniform(-1, 1, (4, 4, 3))
    control[:, 0] = control[0, 0]
    u = np.linspace(0.05, 0.95, 10)
    on = np.stack([u, np.zeros_like(u)], axis=1)
    p, du, _, _, normal = native.bezier_patch(control, on, derivatives=True)
    close(p, np.broadcast_to(control[0, 0], p.shape), 1e-14)
    assert np.abs(du).max() < 1e-13 and np.all(np.isfinite(normal))
    fu, fv, _ = differenced(control, on + [0, 1e-4], h=1e-6)  # just inside, from the reference
    inside = np.cross(fu, fv)
    close(normal, inside / np.linalg.norm(inside, axis=1, keepdims=True), 1e-3)
    # A patch shrunk to a point has no normal anywhere: zeros, not NaN.
    _, _, _, _, none = native.bezier_patch(np.ones((4, 4, 3)), rng.uniform(0, 1, (20, 2)), derivatives=True)
    assert np.array_equal(none, np.zeros((20, 3)))


def test_bilinear_patch_matches_the_formula(native, rng):
    for _ in range(20):
        c = rng.uniform(-1, 1, (2, 2, 3))
        uv = rng.uniform(-0.5, 1.5, (200, 2))
        u, v = uv[:, :1], uv[:, 1:]
        want = c[0, 0] * (1 - v) * (1 - u) + c[0, 1] * v * (1 - u) + c[1, 0] * (1 - v) * u + c[1, 1] * v * u
        got = native.bilinear_patch(c, uv)
        close(got, want, 1e-14)
        close(native.bilinear_patch(c.reshape(4, 3), uv), got, 0)  # rows p00, p01, p10, p11
        p, du, dv, duv, normal = native.bilinear_patch(c, uv, derivatives=True)
        close(du, (1 - v) * (c[1, 0] - c[0, 0]) + v * (c[1, 1] - c[0, 1]), 1e-14)
        close(dv, (1 - u) * (c[0, 1] - c[0, 0]) + u * (c[1, 1] - c[1, 0]), 1e-14)
        close(duv, np.broadcast_to(c[0, 0] - c[0, 1] - c[1, 0] + c[1, 1], duv.shape), 1e-14)
        cross = np.cross(du, dv)
        close(normal, cross / np.linalg.norm(cross, axis=1, keepdims=True), 1e-12)


def test_bilinear_is_the_bicubic_of_its_elevated_grid(native, rng):
    c = rng.uniform(-1, 1, (2, 2, 3))
    s = np.arange(4) / 3.0
    # Linear precision: the degree-elevated control points are the bilinear at (i/3, j/3).
    grid = native.bilinear_patch(c, np.stack(np.meshgrid(s, s, indexing="ij"), -1).reshape(-1, 2)).reshape(4, 4, 3)
    uv = rng.uniform(0, 1, (300, 2))
    for a, b in zip(native.bilinear_patch(c, uv, derivatives=True), native.bezier_patch(grid, uv, derivatives=True)):
        close(a, b, 1e-12)


@pytest.mark.parametrize("fn", ["bilinear_patch", "bezier_patch"])
def test_patch_shapes_and_dtypes(native, rng, fn):
    control = rng.uniform(-1, 1, (2, 2, 3) if fn == "bilinear_patch" else (4, 4, 3))
    evaluate = getattr(native, fn)
    assert evaluate(control, [0.5, 0.5]).shape == (3,)
    assert all(x.shape == (3,) for x in evaluate(control, [0.5, 0.5], derivatives=True))
    uv = rng.uniform(0, 1, (50, 2))
    f32 = evaluate(control.astype(np.float32), uv.astype(np.float32), derivatives=True)
    f64 = evaluate(control, uv.astype(np.float32).astype(np.float64), derivatives=True)
    for a, b in zip(f32, f64):
        assert a.dtype == np.float32 and b.dtype == np.float64
        close(a, b, 2e-5)
    assert evaluate(control.tolist(), uv.tolist()).dtype == np.float64


@pytest.mark.parametrize("fn, control, uv, message", [
    ("bezier_patch", np.zeros((4, 4)), [0.5, 0.5], "shape"),
    ("bezier_patch", np.zeros((4, 4, 2)), [0.5, 0.5], "shape"),
    ("bezier_patch", np.zeros((2, 4, 4, 3)), [0.5, 0.5], "one"),
    ("bezier_patch", np.zeros((1, 4, 3)), [0.5, 0.5], "degree"),
    ("bezier_patch", np.zeros((42, 4, 3)), [0.5, 0.5], "degree"),
    ("bezier_patch", np.zeros((4, 4, 3)), [0.5, 0.5, 0.5], "shape"),
    ("bezier_patch", np.zeros((4, 4, 3)), [0.5, np.nan], "NaN"),
    ("bezier_patch", np.full((4, 4, 3), np.inf), [0.5, 0.5], "NaN or infinite"),
    ("bezier_patch", np.zeros((4, 4, 3), dtype=np.int32), [0.5, 0.5], "dtype"),
    ("bilinear_patch", np.zeros((3, 3)), [0.5, 0.5], "shape"),
    ("bilinear_patch", np.zeros((3, 2, 3)), [0.5, 0.5], "shape"),
    ("bilinear_patch", np.zeros((4, 3)), [[0.5], [0.5]], "shape"),
])
def test_patches_reject_bad_input(native, fn, control, uv, message):
    with pytest.raises(ValueError, match=message):
        getattr(native, fn)(control, uv)
