"""marionette.native blendshape kernels against independent oracles inside Blender:
the bounded solver against scipy.optimize.lsq_linear (the lambda / mu terms as
extra rows of an augmented least-squares system, an L1 term with lo >= 0 as a
shift of the lambda rows' right-hand side), recovery of generating weights,
PCA against numpy's SVD, mixing against dense numpy sums."""
import numpy as np
import pytest
from scipy.optimize import lsq_linear


def random_problem(rng, m, k, condition=100.0):
    u, _ = np.linalg.qr(rng.standard_normal((m, k)))
    v, _ = np.linalg.qr(rng.standard_normal((k, k)))
    s = condition ** (-np.arange(k) / max(k - 1, 1))
    B = (u * s) @ v.T
    lo = np.where(rng.random(k) < 0.5, 0.0, -rng.random(k))
    hi = lo + rng.random(k) * 1.5 + 0.01
    d = B @ rng.uniform(-2, 2, k) + 0.05 * rng.standard_normal(m)
    return B, lo, hi, d


def objective(B, d, w, lam, mu, w_prev, l1):
    return (np.sum((B @ w - d) ** 2) + lam * w @ w + mu * np.sum((w - w_prev) ** 2)
            + l1 * np.abs(w).sum())


def scipy_solve(B, lo, hi, d, lam, mu, w_prev, l1=0.0):
    """min |Bw-d|^2 + lam|w|^2 + mu|w-w_prev|^2 + l1 sum w (lo >= 0 when l1 > 0),
    as one bounded least-squares problem: lam|w|^2 + l1 sum w = |sqrt(lam) w + l1/(2 sqrt(lam))|^2 - const."""
    k = B.shape[1]
    rows, rhs = [B], [d]
    if lam > 0:
        rows.append(np.sqrt(lam) * np.eye(k))
        rhs.append(np.full(k, -l1 / (2 * np.sqrt(lam))))
    if mu > 0:
        rows.append(np.sqrt(mu) * np.eye(k))
        rhs.append(np.sqrt(mu) * w_prev)
    res = lsq_linear(np.vstack(rows), np.concatenate(rhs), bounds=(lo, hi), method="bvls",
                     tol=1e-14, lsmr_tol="auto", max_iter=10000)
    return res.x


@pytest.mark.parametrize("seed", range(12))
def test_bounded_solve_agrees_with_scipy(native, seed):
    rng = np.random.default_rng(seed)
    k = int(rng.integers(2, 30))
    B, lo, hi, d = random_problem(rng, 3 * k + 10, k, condition=10.0 ** rng.integers(0, 5))
    lam = [0.0, 0.01, 0.1][seed % 3]
    mu = [0.0, 0.05][seed % 2]
    w_prev = rng.uniform(lo, hi)
    fit = native.BlendshapeSolver(B, lo, hi, lambda_=lam, mu=mu).solve(d, w_prev)
    ref = scipy_solve(B, lo, hi, d, lam, mu, w_prev)
    ours, theirs = (objective(B, d, w, lam, mu, w_prev, 0.0) for w in (fit["weights"], ref))
    assert fit["converged"]
    assert np.all(fit["weights"] >= lo) and np.all(fit["weights"] <= hi)
    assert ours <= theirs + 1e-6 * max(1.0, theirs)
    assert abs(ours - theirs) <= 1e-6 * max(1.0, theirs), (ours, theirs)
    assert abs(fit["objective"] - ours) <= 1e-8 * max(1.0, ours)


@pytest.mark.parametrize("seed", range(6))
def test_l1_solve_agrees_with_scipy(native, seed):
    rng = np.random.default_rng(100 + seed)
    k = 12
    B, _, _, d = random_problem(rng, 50, k, condition=30)
    lo, hi = np.zeros(k), np.ones(k)
    lam, l1 = 0.05, 0.2 * (seed + 1)
    fit = native.BlendshapeSolver(B, lo, hi, lambda_=lam, l1=l1).solve(d)
    ref = scipy_solve(B, lo, hi, d, lam, 0.0, np.zeros(k), l1)
    ours, theirs = (objective(B, d, w, lam, 0.0, np.zeros(k), l1) for w in (fit["weights"], ref))
    assert abs(ours - theirs) <= 1e-6 * max(1.0, theirs), (ours, theirs)


def test_recovers_generating_weights(native, rng):
    B, lo, hi, _ = random_problem(rng, 600, 40, condition=20)
    truth = lo + (hi - lo) * rng.uniform(0.05, 0.95, 40)
    fit = native.BlendshapeSolver(B, lo, hi).solve(B @ truth)
    assert np.abs(fit["weights"] - truth).max() < 1e-8
    assert fit["residual"] < 1e-7 * np.linalg.norm(B @ truth)


def test_solve_frames_chains_previous_weights(native, rng):
    B, lo, hi, _ = random_problem(rng, 90, 8)
    D = np.array([B @ rng.uniform(lo, hi) for _ in range(5)])
    solver = native.BlendshapeSolver(B, lo, hi, mu=0.1)
    W, R, O = solver.solve_frames(D)
    prev = np.zeros(8)
    for f in range(5):
        one = solver.solve(D[f], prev)
        assert np.allclose(W[f], one["weights"], atol=1e-12)
        assert R[f] == pytest.approx(one["residual"], abs=1e-12)
        prev = one["weights"]


def test_solver_rejects_bad_input(native):
    B = np.eye(4)
    with pytest.raises(native.InvalidInput):
        native.BlendshapeSolver(B, np.ones(4), np.zeros(4))
    with pytest.raises(ValueError):
        native.BlendshapeSolver(B, np.zeros(3), np.ones(3))
    s = native.BlendshapeSolver(B, np.zeros(4), np.ones(4))
    with pytest.raises(ValueError):
        s.solve(np.zeros(5))
    with pytest.raises(ValueError):
        s.solve(np.array([0, np.nan, 0, 0]))


def test_pca_matches_numpy_svd(native, rng):
    X = rng.standard_normal((25, 120)) * np.linspace(3, 0.1, 120) + 2.0
    basis = native.pca(X, 6)
    mean = X.mean(axis=0)
    _, s, vt = np.linalg.svd(X - mean, full_matrices=False)
    assert np.allclose(basis.mean, mean, atol=1e-12)
    assert np.allclose(basis.singular_values, s, rtol=1e-10, atol=1e-12)
    assert np.allclose(basis.eigenvalues, s ** 2 / 24, rtol=1e-10, atol=1e-12)
    for j in range(6):
        assert abs(abs(basis.components[j] @ vt[j]) - 1) < 1e-9
    assert basis.variance_explained == pytest.approx(np.sum(s[:6] ** 2) / np.sum(s ** 2), rel=1e-12)
    rec = basis.reconstruct(basis.project(X))
    assert np.sum((rec - X) ** 2) == pytest.approx(basis.residual_squared, rel=1e-8)
    assert basis.residual_squared == pytest.approx(np.sum(s[6:] ** 2), rel=1e-10)


def test_pca_float32_input_and_bad_k(native, rng):
    X = rng.standard_normal((10, 30)).astype(np.float32)
    b = native.pca(X, 3)
    assert b.components.shape == (3, 30)
    with pytest.raises(ValueError):
        native.pca(X, 11)
    with pytest.raises(ValueError):
        native.pca(X[:1], 1)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_mixing_matches_numpy(native, rng, dtype):
    n, k = 60000, 10
    base = rng.standard_normal((n, 3)).astype(dtype)
    targets = np.repeat(base[None], k, axis=0)
    for i in range(k):
        moved = rng.random(n) < 0.1 * (i + 1) / k
        targets[i, moved] += rng.standard_normal((moved.sum(), 3)).astype(dtype)
    deltas = native.sparse_deltas(base, targets)
    w = rng.uniform(-0.5, 1.5, k)
    w[3] = 0
    got = native.blendshape_mix(base, deltas, w.astype(dtype))
    want = base.astype(np.float64) + np.einsum("k,kvc->vc", w, targets.astype(np.float64) - base)
    assert got.dtype == dtype
    assert np.abs(got - want).max() <= (2e-5 if dtype == np.float32 else 1e-12)
    assert deltas.count == k and 0 < deltas.density < 0.11
    assert np.array_equal(deltas.dense(2), targets[2] - base)
    out = np.empty_like(base)
    assert native.blendshape_mix(base, deltas, w.astype(dtype), out=out) is out
    assert np.array_equal(out, got)


def test_mixing_normals_and_weights(native, rng):
    n = 2000
    base = rng.standard_normal((n, 3)).astype(np.float32)
    base /= np.linalg.norm(base, axis=1, keepdims=True)
    tgt = base + 0.3 * rng.standard_normal((2, n, 3)).astype(np.float32)
    tgt /= np.linalg.norm(tgt, axis=2, keepdims=True)
    nd = native.sparse_deltas(base, tgt)
    w = np.array([0.4, 0.3], np.float32)
    got = native.blendshape_mix_normals(base, nd, w)
    want = base + np.einsum("k,kvc->vc", w, tgt - base)
    want /= np.linalg.norm(want, axis=1, keepdims=True)
    assert np.abs(got - want).max() < 1e-5
    g = rng.random((2, n)).astype(np.float32)
    wd = native.sparse_deltas(base, tgt, weights=g)
    assert np.allclose(wd.dense(1), g[1][:, None] * (tgt[1] - base), atol=1e-7)


def test_mixing_rejects_bad_input(native, rng):
    base = rng.standard_normal((10, 3)).astype(np.float32)
    d = native.sparse_deltas(base, base[None] + 1)
    with pytest.raises(ValueError):
        native.blendshape_mix(base, d, np.ones(2, np.float32))
    with pytest.raises(ValueError):
        native.blendshape_mix(base[:9], d, np.ones(1, np.float32))
    with pytest.raises(ValueError):
        native.sparse_deltas(base, base[None], threshold=-1.0)
    with pytest.raises(ValueError):
        native.blendshape_mix(base, d, np.ones(1, np.float32), out=np.empty((10, 3)))  # out must match the table
