"""take_armature's vectorised rotation conversions against mathutils, one rotation at a time."""
import mathutils
import numpy as np
import pytest

from marionette.mocap import take_armature as ta


def random_rotations(rng, n):
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def test_matrix_to_quat_matches_mathutils(rng):
    q = random_rotations(rng, 200)
    q[:4] = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]  # each branch's own case
    matrices = [mathutils.Quaternion(v).to_matrix() for v in q]
    got = ta.matrix_to_quat(np.array([[list(r) for r in m] for m in matrices]))
    want = np.array([list(m.to_quaternion()) for m in matrices])
    want *= np.where(want[:, :1] < 0, -1.0, 1.0)
    np.testing.assert_allclose(np.abs(np.sum(got * want, axis=1)), 1.0, atol=1e-6)
    assert (got[:, 0] >= 0).all()


@pytest.mark.parametrize("order", ta.EULER_ORDERS)
def test_euler_of_each_frame_alone_matches_mathutils(rng, order):
    # one frame each (so compatible with zero): mathutils' own decomposition
    q = random_rotations(rng, 100)
    got = np.array([ta.euler_compatible(v[None], order)[0] for v in q])
    want = np.array([list(mathutils.Quaternion(v).to_euler(order, mathutils.Euler((0, 0, 0), order))) for v in q])
    np.testing.assert_allclose(got, want, atol=1e-5)


def test_slerp_matches_mathutils(rng):
    a, b = random_rotations(rng, 50), random_rotations(rng, 50)
    u = rng.uniform(0, 1, 50)
    got = ta.slerp(a, b, u)
    want = np.array([list(mathutils.Quaternion(x).slerp(mathutils.Quaternion(y), t)) for x, y, t in zip(a, b, u)])
    np.testing.assert_allclose(np.abs(np.sum(got * want, axis=1)), 1.0, atol=1e-6)
