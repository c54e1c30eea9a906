"""Quaternion interpolation and surface patches: batched slerp against a
mathutils Quaternion.slerp loop and a vectorised numpy slerp, the quaternion
spline against scipy's rotation splines, and bicubic patch evaluation against
a numpy Bernstein contraction."""
import time

import numpy as np
from mathutils import Quaternion
from scipy.spatial.transform import RotationSpline, Rotation, Slerp
from scipy.special import comb

from timing import median_ms

LOOP_SUBSET = 20_000  # mathutils is timed on this many pairs and scaled to n


def numpy_slerp(a, b, u):
    """Textbook vectorised slerp (shortest arc, lerp below 1e-6 rad)."""
    dot = np.einsum("ij,ij->i", a, b)
    b = np.where(dot[:, None] < 0, -b, b)
    dot = np.abs(dot)
    omega = np.arccos(np.clip(dot, -1.0, 1.0))
    s = np.sin(omega)
    small = omega < 1e-6
    s = np.where(small, 1.0, s)
    wa = np.where(small, 1 - u, np.sin((1 - u) * omega) / s)
    wb = np.where(small, u, np.sin(u * omega) / s)
    return wa[:, None] * a + wb[:, None] * b


def numpy_bicubic(control, uv):
    i = np.arange(4)
    bu = comb(3, i) * uv[:, :1] ** i * (1 - uv[:, :1]) ** (3 - i)
    bv = comb(3, i) * uv[:, 1:] ** i * (1 - uv[:, 1:]) ** (3 - i)
    return np.einsum("pi,pj,ijk->pk", bu, bv, control, optimize=True)


def random_quaternions(rng, n):
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def run(ctx):
    import marionette.native as native
    rng = np.random.default_rng(11)
    sizes = (10_000, 100_000) if ctx.quick else (10_000, 100_000, 1_000_000)
    repeat = 3 if ctx.quick else 5
    for n in sizes:
        a, b = random_quaternions(rng, n), random_quaternions(rng, n)
        u = rng.uniform(0, 1, n)
        a32, b32, u32 = a.astype(np.float32), b.astype(np.float32), u.astype(np.float32)
        ours64 = median_ms(lambda: native.slerp(a, b, u), repeat=repeat)
        ours32 = median_ms(lambda: native.slerp(a32, b32, u32), repeat=repeat)

        k = min(n, LOOP_SUBSET)
        qa, qb, uk = [Quaternion(q) for q in a[:k]], [Quaternion(q) for q in b[:k]], u[:k].tolist()
        loop = median_ms(lambda: [x.slerp(y, t) for x, y, t in zip(qa, qb, uk)], repeat=3) * n / k
        ctx.record("slerp float64", n, ours64, "mathutils Quaternion.slerp loop", loop, loop_timed_on=k)
        ctx.record("slerp float32", n, ours32, "mathutils Quaternion.slerp loop", loop, loop_timed_on=k)
        ctx.record("slerp float64", n, ours64, "numpy vectorised slerp",
                   median_ms(lambda: numpy_slerp(a, b, u), repeat=repeat))

        # Spline through 50 keys, evaluated at n times.
        keys = random_quaternions(rng, 50)
        times = np.cumsum(rng.uniform(0.2, 2.0, 50))
        t = np.linspace(times[0], times[-1], n)
        t0 = time.perf_counter()
        spline = native.QuaternionSpline(keys, times)
        build = (time.perf_counter() - t0) * 1e3
        rot = Rotation.from_quat(np.roll(keys, -1, axis=1))
        ctx.record("quaternion spline 50 keys", n, median_ms(lambda: spline(t), repeat=repeat),
                   "scipy RotationSpline (a C2 curve, not the same)",
                   median_ms(lambda: RotationSpline(times, rot)(t).as_quat(), repeat=repeat), build_ms=round(build, 4))
        ctx.record("quaternion spline 50 keys", n, median_ms(lambda: spline(t), repeat=repeat),
                   "scipy Slerp, piecewise (C0)", median_ms(lambda: Slerp(times, rot)(t).as_quat(), repeat=repeat))
        ctx.record("quaternion spline angular velocity", n,
                   median_ms(lambda: spline.angular_velocity(t), repeat=repeat),
                   "scipy RotationSpline(t, 1)", median_ms(lambda: RotationSpline(times, rot)(t, 1), repeat=repeat))

        # Bicubic patch at n parameters.
        control = rng.uniform(-1, 1, (4, 4, 3))
        uv = rng.uniform(0, 1, (n, 2))
        reference = median_ms(lambda: numpy_bicubic(control, uv), repeat=repeat)
        ctx.record("bicubic patch positions", n, median_ms(lambda: native.bezier_patch(control, uv), repeat=repeat),
                   "numpy Bernstein einsum", reference)
        ctx.record("bicubic patch + du, dv, duv, normal", n,
                   median_ms(lambda: native.bezier_patch(control, uv, derivatives=True), repeat=repeat),
                   "numpy Bernstein einsum (positions only)", reference)
