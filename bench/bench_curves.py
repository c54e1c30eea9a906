"""Curves: evaluating many samples of Bezier curves and splines against
mathutils.geometry.interpolate_bezier and scipy's piecewise polynomials, and
arc-length reparametrization against a dense cumulative-trapezoid table."""
import numpy as np
from mathutils import Vector, geometry
from scipy.interpolate import BPoly, BSpline, CubicSpline

from timing import median_ms


def run(ctx):
    import marionette.native as native
    rng = np.random.default_rng(7)
    sizes = (10_000, 100_000) if ctx.quick else (10_000, 100_000, 1_000_000)
    repeat = 3 if ctx.quick else 5
    for n in sizes:
        u = np.linspace(0.0, 1.0, n)

        # Cubic Bezier: mathutils samples uniformly in u (both ends included) into Vectors.
        p = rng.uniform(-1, 1, (4, 3))
        handles = [Vector(q) for q in p]
        ours = median_ms(lambda: native.bezier(p, u), repeat=repeat)
        theirs = median_ms(lambda: geometry.interpolate_bezier(*handles, n), repeat=repeat)
        ctx.record("bezier cubic 3D", n, ours, "mathutils.geometry.interpolate_bezier", theirs)
        bp = BPoly(p[:, None, :], [0, 1])
        ctx.record("bezier cubic 3D", n, ours, "scipy BPoly", median_ms(lambda: bp(u), repeat=repeat))

        # Degree 12: Bernstein sums against scipy's Bernstein evaluation.
        p12 = rng.uniform(-1, 1, (13, 3))
        bp12 = BPoly(p12[:, None, :], [0, 1])
        ctx.record("bezier degree 12 3D", n, median_ms(lambda: native.bezier(p12, u), repeat=repeat),
                   "scipy BPoly", median_ms(lambda: bp12(u), repeat=repeat))

        # Uniform cubic B-spline with 50 control points.
        c = rng.uniform(-1, 1, (50, 3))
        s = np.linspace(0.0, 47.0, n)
        spline = BSpline(np.arange(-3.0, 51.0), c, 3)
        ctx.record("bspline 50 ctrl 3D", n, median_ms(lambda: native.bspline_eval(c, s), repeat=repeat),
                   "scipy BSpline", median_ms(lambda: spline(s), repeat=repeat))

        # Natural C2 spline through 50 points: solve + evaluate, against CubicSpline.
        pts = rng.uniform(-1, 1, (50, 3))
        x = np.arange(50.0)
        t = np.linspace(0.0, 49.0, n)

        def ours_spline():
            return native.hermite_eval(pts, native.hermite_spline(pts), t)
        ctx.record("natural cubic spline 50 pts 3D", n, median_ms(ours_spline, repeat=repeat),
                   "scipy CubicSpline", median_ms(lambda: CubicSpline(x, pts, bc_type="natural")(t), repeat=repeat))

    # Arc length: build a table for a Catmull-Rom path and reparametrize m arc lengths.
    pts = rng.uniform(-1, 1, (20, 3))
    seg = native.catmull_rom(pts)
    for m in ((1_000,) if ctx.quick else (1_000, 10_000)):

        def ours_arc():
            table = native.ArcLengthTable.from_segments(seg)
            return table.u_at(np.linspace(0.0, table.length, m))

        def dense_trapezoid():  # 1e5 samples: accurate to ~1e-9 here, about 100x coarser than ours
            u = np.linspace(0.0, 19.0, 100_001)
            speed = np.linalg.norm(native.catmull_rom_eval(pts, u, derivative=1), axis=1)
            cum = np.concatenate([[0.0], np.cumsum((speed[1:] + speed[:-1]) * 0.5 * (u[1] - u[0]))])
            return np.interp(np.linspace(0.0, cum[-1], m), cum, u)
        ctx.record("arc length table + u_at, 19 segments", m, median_ms(ours_arc, repeat=repeat),
                   "numpy cumulative trapezoid 1e5 + interp", median_ms(dense_trapezoid, repeat=repeat))
