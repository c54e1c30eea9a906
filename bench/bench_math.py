"""Rotations: batch conversions of 1M rotations (100k with --quick) against
mathutils in a Python loop, a vectorised numpy implementation written here, and
scipy.spatial.transform.Rotation.

The mathutils loop is timed over a subset (100k items, 20k with --quick) and
scaled linearly to n; each such row says so in its baseline name and carries
`measured_n`. Each numpy baseline is checked against our result before timing.
ours_ms is one batch call that allocates its result, as the baselines do; every
row also carries `ours_into_out_ms`, the same call writing into a preallocated
array (out=), which leaves out the page faults of a fresh 30-70 MB result.
"""
import numpy as np
from mathutils import Euler, Matrix, Quaternion
from scipy.spatial.transform import Rotation

from timing import median_ms


# ---- vectorised numpy baselines ---------------------------------------------

def numpy_euler_xyz_to_matrix(e):
    """R = Rz Ry Rx, Blender's 'XYZ'."""
    c, s = np.cos(e), np.sin(e)
    cx, cy, cz = c[:, 0], c[:, 1], c[:, 2]
    sx, sy, sz = s[:, 0], s[:, 1], s[:, 2]
    R = np.empty((len(e), 3, 3), dtype=e.dtype)
    R[:, 0, 0] = cy * cz
    R[:, 0, 1] = sx * sy * cz - cx * sz
    R[:, 0, 2] = cx * sy * cz + sx * sz
    R[:, 1, 0] = cy * sz
    R[:, 1, 1] = sx * sy * sz + cx * cz
    R[:, 1, 2] = cx * sy * sz - sx * cz
    R[:, 2, 0] = -sy
    R[:, 2, 1] = sx * cy
    R[:, 2, 2] = cx * cy
    return R


def numpy_matrix_to_euler_xyz(R):
    """First solution only, no gimbal-lock branch (less work than ours)."""
    cy = np.hypot(R[:, 0, 0], R[:, 1, 0])
    return np.stack([np.arctan2(R[:, 2, 1], R[:, 2, 2]), np.arctan2(-R[:, 2, 0], cy),
                     np.arctan2(R[:, 1, 0], R[:, 0, 0])], axis=1)


def numpy_matrix_to_quat(R):
    """The same four branches as ours, by masks; w >= 0, normalised."""
    m = R
    tr = m[:, 0, 0] + m[:, 1, 1] + m[:, 2, 2]
    q = np.empty((len(R), 4), dtype=R.dtype)
    b0 = tr > 0
    b1 = ~b0 & (m[:, 0, 0] > m[:, 1, 1]) & (m[:, 0, 0] > m[:, 2, 2])
    b2 = ~b0 & ~b1 & (m[:, 1, 1] > m[:, 2, 2])
    b3 = ~(b0 | b1 | b2)
    for mask, d in ((b1, 0), (b2, 1), (b3, 2)):  # the largest diagonal entry is d
        r = m[mask]
        e, f = (d + 1) % 3, (d + 2) % 3
        S = 2 * np.sqrt(1 + r[:, d, d] - r[:, e, e] - r[:, f, f])  # 4 q_d
        out = np.empty((len(r), 4), dtype=R.dtype)
        out[:, 0] = (r[:, f, e] - r[:, e, f]) / S
        out[:, 1 + d] = S / 4
        out[:, 1 + e] = (r[:, d, e] + r[:, e, d]) / S
        out[:, 1 + f] = (r[:, d, f] + r[:, f, d]) / S
        q[mask] = out
    r = m[b0]
    S = 2 * np.sqrt(tr[b0] + 1)
    q[b0] = np.stack([S / 4, (r[:, 2, 1] - r[:, 1, 2]) / S, (r[:, 0, 2] - r[:, 2, 0]) / S,
                      (r[:, 1, 0] - r[:, 0, 1]) / S], axis=1)
    q *= np.where(q[:, :1] < 0, -1, 1) / np.linalg.norm(q, axis=1, keepdims=True)
    return q


def numpy_quat_to_matrix(q):
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    R = np.empty((len(q), 3, 3), dtype=q.dtype)
    R[:, 0, 0] = 1 - 2 * (y * y + z * z)
    R[:, 0, 1] = 2 * (x * y - z * w)
    R[:, 0, 2] = 2 * (x * z + y * w)
    R[:, 1, 0] = 2 * (x * y + z * w)
    R[:, 1, 1] = 1 - 2 * (x * x + z * z)
    R[:, 1, 2] = 2 * (y * z - x * w)
    R[:, 2, 0] = 2 * (x * z - y * w)
    R[:, 2, 1] = 2 * (y * z + x * w)
    R[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return R


def run(ctx):
    import marionette.native as native
    n = 100_000 if ctx.quick else 1_000_000
    subset = 20_000 if ctx.quick else 100_000
    repeat = 3 if ctx.quick else 5
    rng = np.random.default_rng(11)
    e = rng.uniform(-np.pi, np.pi, (n, 3))
    R = native.euler_to_matrix(e, "XYZ")
    q = native.matrix_to_quat(R)

    # The numpy baselines compute what we compute.
    assert np.abs(numpy_euler_xyz_to_matrix(e[:1000]) - R[:1000]).max() < 1e-12
    assert np.abs(numpy_matrix_to_quat(R[:1000]) - q[:1000]).max() < 1e-12
    assert np.abs(numpy_quat_to_matrix(q[:1000]) - R[:1000]).max() < 1e-12

    def ours(call, result):
        """(ms of call(), ms of call(out=buffer)) for a result like `result`."""
        buffer = np.empty_like(result)
        return (median_ms(call, repeat=repeat),
                median_ms(lambda: call(out=buffer), repeat=repeat))

    def record(case, timed, baseline, baseline_ms, **extra):
        ctx.record(case, n, timed[0], baseline, baseline_ms, ours_into_out_ms=round(timed[1], 4), **extra)

    def mathutils_row(case, timed, name, loop):
        ms = median_ms(loop, repeat=3) * n / subset
        record(case, timed, "mathutils %s loop (%dk timed, x%d)" % (name, subset // 1000, n // subset), ms,
               measured_n=subset)

    e_sub = [tuple(x) for x in e[:subset]]
    R_sub = [Matrix(m) for m in R[:subset]]
    q_sub = [Quaternion(x) for x in q[:subset]]

    for dtype in (np.float64, np.float32):
        bits = "float64" if dtype is np.float64 else "float32"
        ed, Rd, qd = e.astype(dtype), R.astype(dtype), q.astype(dtype)

        case = "euler->matrix XYZ %s" % bits
        timed = ours(lambda **o: native.euler_to_matrix(ed, "XYZ", **o), Rd)
        if dtype is np.float64:
            mathutils_row(case, timed, "Euler.to_matrix()", lambda: [Euler(x).to_matrix() for x in e_sub])
            record(case, timed, "scipy Rotation.from_euler('xyz').as_matrix()",
                   median_ms(lambda: Rotation.from_euler("xyz", e).as_matrix(), repeat=3))
        record(case, timed, "numpy vectorised", median_ms(lambda: numpy_euler_xyz_to_matrix(ed), repeat=3))

        case = "matrix->euler XYZ %s" % bits
        timed = ours(lambda **o: native.matrix_to_euler(Rd, "XYZ", **o), ed)
        if dtype is np.float64:
            mathutils_row(case, timed, "Matrix.to_euler()", lambda: [m.to_euler() for m in R_sub])
        record(case, timed, "numpy vectorised (no lock branch)",
               median_ms(lambda: numpy_matrix_to_euler_xyz(Rd), repeat=3))

        case = "matrix->quaternion %s" % bits
        timed = ours(lambda **o: native.matrix_to_quat(Rd, **o), qd)
        if dtype is np.float64:
            mathutils_row(case, timed, "Matrix.to_quaternion()", lambda: [m.to_quaternion() for m in R_sub])
            record(case, timed, "scipy Rotation.from_matrix().as_quat()",
                   median_ms(lambda: Rotation.from_matrix(R).as_quat(), repeat=3))
        record(case, timed, "numpy vectorised", median_ms(lambda: numpy_matrix_to_quat(Rd), repeat=3))

        case = "quaternion->matrix %s" % bits
        timed = ours(lambda **o: native.quat_to_matrix(qd, **o), Rd)
        if dtype is np.float64:
            mathutils_row(case, timed, "Quaternion.to_matrix()", lambda: [x.to_matrix() for x in q_sub])
            xyzw = np.roll(q, -1, axis=1)
            record(case, timed, "scipy Rotation.from_quat().as_matrix()",
                   median_ms(lambda: Rotation.from_quat(xyzw).as_matrix(), repeat=3))
        record(case, timed, "numpy vectorised", median_ms(lambda: numpy_quat_to_matrix(qd), repeat=3))
