"""The Newton iteration of a fully driven model: positions by the square Phi_q, then the multipliers.

A model whose drivers take up every degree of freedom (m = 6 nb independent constraint rows, e.g.
a corner with rigid pivots driven at the wheel centre and the rack) has a square, regular
constraint Jacobian ``J = Phi_q``: the positions of a step follow from the constraints alone and
the multipliers from the force balance at those positions. The generalized-alpha residual of
:mod:`roadload.mbs._integrator` (force rows ``r_f = M q'' + J^T lambda - Q``, constraint rows
``r_c = Phi / beta'``) is then solved in two stages, each with the LU factors of J (n x n, factored
afresh: n^3 / 3 operations) in place of those of the (2n x 2n) iteration matrix
``[[M + gamma' C + beta' K, J^T], [J, 0]]`` and its finite-difference tangent:

1. while ``Phi`` is above its tolerance: ``J dq'' = -r_c`` (Newton on the positions; with the
   current J it converges quadratically, one correction from the predictor on a corner);
2. then ``J^T dlambda = -r_f`` at the converged positions: ``r_f`` is linear in lambda, so this
   one solve zeroes the force rows to round-off, and the step is done without another residual
   evaluation.

The result is the same solution of the same discrete equations (to the Newton tolerance) as the
general path; only the linear algebra differs.
"""

from __future__ import annotations

from numba import njit


@njit(cache=True)
def factor_into(a, lu, piv):
    """LU with partial pivoting of the square ``a`` into ``lu`` (same shape) and ``piv``.

    Row ``i`` of ``P a`` is row ``piv[i]`` of ``a``; ``P a = L U`` with unit-diagonal ``L`` below
    and ``U`` on and above the diagonal of ``lu``. No allocation.

    Parameters
    ----------
    a : numpy.ndarray
        The matrix (n, n), unchanged.
    lu : numpy.ndarray
        Output: the factors (n, n).
    piv : numpy.ndarray
        Output: the row permutation (n,), integers.

    Returns
    -------
    bool
        False when a pivot is below 1e-13 of the largest entry of ``a`` (singular: a lock-up).
    """
    n = a.shape[0]
    scale = 0.0
    for i in range(n):
        piv[i] = i
        for j in range(n):
            lu[i, j] = a[i, j]
            scale = max(scale, abs(a[i, j]))
    if scale == 0.0:
        return False
    for col in range(n):
        k = col
        big = abs(lu[col, col])
        for row in range(col + 1, n):
            if abs(lu[row, col]) > big:
                k, big = row, abs(lu[row, col])
        if big < 1e-13 * scale:
            return False
        if k != col:
            for e in range(n):
                lu[col, e], lu[k, e] = lu[k, e], lu[col, e]
            piv[col], piv[k] = piv[k], piv[col]
        inv = 1.0 / lu[col, col]
        for row in range(col + 1, n):
            f = lu[row, col] * inv
            lu[row, col] = f
            if f != 0.0:
                for e in range(col + 1, n):
                    lu[row, e] -= f * lu[col, e]
    return True


@njit(cache=True)
def positions_into(lu, piv, res, x):
    """x[:n] = dq'' with J dq'' = -r_c (the acceleration correction the constraints fix).

    Parameters
    ----------
    lu, piv : numpy.ndarray
        The factors of J (n, n) and their row permutation (n,) (:func:`factor_into`).
    res : numpy.ndarray
        The residual (2n,): force rows (N, N m), then the scaled constraint rows.
    x : numpy.ndarray
        Output: its first n entries, the correction of the accelerations (m/s^2, rad/s^2).
    """
    n = lu.shape[0]
    for i in range(n):  # P J = L U: L y = -P r_c
        s = -res[n + piv[i]]
        for j in range(i):
            s -= lu[i, j] * x[j]
        x[i] = s
    for i in range(n - 1, -1, -1):  # U dq'' = y
        s = x[i]
        for j in range(i + 1, n):
            s -= lu[i, j] * x[j]
        x[i] = s / lu[i, i]


@njit(cache=True)
def multipliers_into(lu, piv, res, x, work):
    """x[n:] = dlambda with J^T dlambda = -r_f (positions and accelerations held).

    Parameters
    ----------
    lu, piv : numpy.ndarray
        The factors of J (n, n) and their row permutation (n,).
    res : numpy.ndarray
        The residual (2n,): force rows first (N, N m).
    x : numpy.ndarray
        Output: its last n entries, the correction of the multipliers.
    work : numpy.ndarray
        Work array (n,).
    """
    n = lu.shape[0]
    # J^T = U^T L^T P: U^T z = -r_f, L^T w = z, dlambda = P^T w
    for i in range(n):
        s = -res[i]
        for j in range(i):
            s -= lu[j, i] * work[j]
        work[i] = s / lu[i, i]
    for i in range(n - 1, -1, -1):
        s = work[i]
        for j in range(i + 1, n):
            s -= lu[j, i] * work[j]
        work[i] = s
    for i in range(n):
        x[n + piv[i]] = work[i]


@njit(cache=True)
def refine_multipliers(lu, piv, jac, mq, q, res, lam, x, work, tol):
    """lambda corrected with the factors of a nearby J until the force rows meet ``tol``.

    Each pass solves ``J0^T dlambda = -r_f`` with the factors of ``J0`` and updates ``r_f`` by
    ``J^T dlambda`` with the current ``J`` (exact: the force rows are linear in lambda), so the
    test is on the true residual; the error contracts by ``|J0^-1 (J - J0)|`` per pass.

    Parameters
    ----------
    lu, piv : numpy.ndarray
        Factors of the nearby J0 (n, n) and their permutation (n,).
    jac : numpy.ndarray
        The current J (n, n).
    mq, q : numpy.ndarray
        ``M q''`` and the applied forces Q (n,), N and N m.
    res : numpy.ndarray
        The residual (2n,); its force rows are updated.
    lam : numpy.ndarray
        The multipliers (n,), updated.
    x, work : numpy.ndarray
        Work arrays (2n,) and (n,).
    tol : float
        Tolerance on the force rows relative to the largest force (as the time loop's).

    Returns
    -------
    bool
        True when the force rows meet ``tol`` within 4 passes.
    """
    n = lu.shape[0]
    for _ in range(4):
        multipliers_into(lu, piv, res, x, work)
        for row in range(n):
            d = x[n + row]
            lam[row] += d
            for i in range(n):
                res[i] += jac[row, i] * d
        fmax = 0.0
        smax = 1.0
        for i in range(n):
            fmax = max(fmax, abs(res[i]))
            smax = max(smax, abs(q[i]), abs(res[i] - mq[i] + q[i]))  # |J^T lambda| = |r_f - M q'' + Q|
        if fmax < tol * smax:
            return True
    return False
