"""The linear algebra of the fully driven path (roadload.mbs._driven) against LAPACK (numpy.linalg).

The time loop's own results on the driven corner are checked against Newton-Euler, the kinematic
solution and the statics in tests/test_dynamics_loads.py; here the three solves themselves.
Tolerances: 1e-12 relative, a few hundred round-offs of a well-conditioned 24 x 24 system
(cond < 1e3 by construction).
"""

from __future__ import annotations

import numpy as np
import pytest

from roadload.mbs import _driven as driven

N = 24


def _jacobian(seed: int) -> np.ndarray:
    """A sparse, well-conditioned square matrix shaped like a corner's Phi_q (most entries zero)."""
    rng = np.random.default_rng(seed)
    jac = rng.normal(size=(N, N)) * (rng.random((N, N)) < 0.2)
    return jac + np.diag(3.0 + rng.random(N)) @ np.eye(N)[rng.permutation(N)]


def _factors(jac):
    lu, piv = np.zeros((N, N)), np.zeros(N, np.int64)
    assert driven.factor_into(jac, lu, piv)
    return lu, piv


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_positions_and_multipliers_solve_with_the_jacobian_and_its_transpose(seed):
    jac = _jacobian(seed)
    assert np.linalg.cond(jac) < 1e3
    res = np.random.default_rng(10 + seed).normal(size=2 * N)
    lu, piv = _factors(jac)
    x, work = np.zeros(2 * N), np.zeros(N)
    driven.positions_into(lu, piv, res, x)
    driven.multipliers_into(lu, piv, res, x, work)
    dx = np.linalg.solve(jac, -res[N:])
    dlam = np.linalg.solve(jac.T, -res[:N])
    assert np.abs(x[:N] - dx).max() < 1e-12 * np.abs(dx).max()
    assert np.abs(x[N:] - dlam).max() < 1e-12 * np.abs(dlam).max()


def test_refined_multipliers_with_the_factors_of_a_nearby_jacobian_meet_the_tolerance():
    jac0 = _jacobian(3)
    jac = jac0 + 1e-6 * np.random.default_rng(4).normal(size=(N, N))  # the positions moved a little
    lu, piv = _factors(jac0)
    rng = np.random.default_rng(5)
    mq, q, lam = rng.normal(size=N), 1e3 * rng.normal(size=N), 1e3 * rng.normal(size=N)
    res = np.concatenate([mq + jac.T @ lam - q, np.zeros(N)])
    exact = np.linalg.solve(jac.T, q - mq)
    x, work = np.zeros(2 * N), np.zeros(N)
    assert driven.refine_multipliers(lu, piv, jac, mq, q, res, lam, x, work, 1e-12)
    assert np.abs(lam - exact).max() < 1e-9 * np.abs(exact).max()
    # the force rows it leaves are the true residual of the refined multipliers
    assert np.allclose(res[:N], mq + jac.T @ lam - q, rtol=0.0, atol=1e-9)


def test_a_singular_jacobian_is_refused():
    jac = _jacobian(6)
    jac[5] = 2.0 * jac[3]  # a dependent row: a lock-up
    lu, piv = np.zeros((N, N)), np.zeros(N, np.int64)
    assert not driven.factor_into(jac, lu, piv)
    assert not driven.factor_into(np.zeros((N, N)), lu, piv)
