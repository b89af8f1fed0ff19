"""Compiled constraint kernels: Phi(q), its Jacobian Phi_q and the acceleration right side gamma.

Every joint is broken down into *primitives* (Haug, ch. 9; the notation of
[SuspensionLoadsMethod] eq. 2-4) stored in two flat tables, so one compiled loop serves
kinematics, statics and dynamics:

``pint[k] = [kind, body_i, body_j, row, driver]`` and
``pflt[k] = [a_i(3), a_j(3), u_i(3), v_j(3), w_i(3), c]`` (body-frame vectors, one constant).

Bodies are numbered 0..nb-1; ``-1`` is the ground (r = 0, A = I: its vectors are global).
With ``A_i`` the rotation of body i, ``P_i = r_i + A_i a_i`` and ``d = P_j - P_i``:

======  ====  ==========================================================================
kind    rows  equation
======  ====  ==========================================================================
SPH     3     ``r_i + A_i a_i - r_j - A_j a_j = 0``                  (SuspensionLoadsMethod, eq. 2)
DOT1    1     ``(A_i u)^T (A_j v) - c = 0``                          (eq. 3, "nl")
DOT2    1     ``(A_i u)^T d - c - s(t) = 0``                         (eq. 4, "p2"; a driver)
DIST    1     ``|d| - c = 0``                                        (massless link)
ANGLE   1     ``atan2(g_i.f_j, f_i.f_j) - c - s(t) = 0``, f_i = A_i u, g_i = A_i w, f_j = A_j v
======  ====  ==========================================================================

Columns: body b owns columns ``6b .. 6b+5`` = (delta r, delta pi) with ``delta pi`` a global
virtual rotation, so ``Phi_q v = nu`` for the velocities ``v = (r', omega)`` and
``Phi_q v' = gamma``. ``s(t)`` is the value of driver ``pint[k, 4]`` (``-1``: none).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from roadload.mbs._rotation import rotate_quaternions, rotation_matrix

SPH, DOT1, DOT2, DIST, ANGLE = 0, 1, 2, 3, 4
ROWS = {SPH: 3, DOT1: 1, DOT2: 1, DIST: 1, ANGLE: 1}


@njit(cache=True)
def body_frames(p: np.ndarray) -> np.ndarray:
    """Rotation matrices (nb, 3, 3) of all bodies."""
    out = np.empty((p.shape[0], 3, 3))
    for b in range(p.shape[0]):
        out[b] = rotation_matrix(p[b])
    return out


@njit(cache=True)
def _cross(a, b):
    out = np.empty(3)
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]
    return out


@njit(cache=True)
def _mv(a, x):
    """3x3 matrix times 3-vector, written out: numba's ``@`` on 3-element arrays calls BLAS,
    whose per-call overhead dominates the small products of the time loop."""
    out = np.empty(3)
    for i in range(3):
        out[i] = a[i, 0] * x[0] + a[i, 1] * x[1] + a[i, 2] * x[2]
    return out


@njit(cache=True)
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True)
def _pose(b, r, frames):
    if b < 0:
        return np.zeros(3), np.eye(3)
    return r[b].copy(), frames[b]


@njit(cache=True)
def _omega(b, v):
    if b < 0:
        return np.zeros(3), np.zeros(3)
    return v[b, 0:3].copy(), v[b, 3:6].copy()


@njit(cache=True)
def _wrap(x):
    return (x + np.pi) % (2.0 * np.pi) - np.pi


@njit(cache=True)
def constraint_values(r, p, pint, pflt, drive, m):
    """Phi(q) (m,) for body origins r (nb, 3), Euler parameters p (nb, 4), driver values drive."""
    frames = body_frames(p)
    phi = np.zeros(m)
    for k in range(pint.shape[0]):
        kind, i, j, row, dv = pint[k, 0], pint[k, 1], pint[k, 2], pint[k, 3], pint[k, 4]
        ri, ai_m = _pose(i, r, frames)
        rj, aj_m = _pose(j, r, frames)
        a_i = _mv(ai_m, pflt[k, 0:3])
        a_j = _mv(aj_m, pflt[k, 3:6])
        u = _mv(ai_m, pflt[k, 6:9])
        v = _mv(aj_m, pflt[k, 9:12])
        c = pflt[k, 15]
        s = drive[dv] if dv >= 0 else 0.0
        d = rj + a_j - ri - a_i
        if kind == SPH:
            phi[row:row + 3] = -d
        elif kind == DOT1:
            phi[row] = _dot(u, v) - c
        elif kind == DOT2:
            phi[row] = _dot(u, d) - c - s
        elif kind == DIST:
            phi[row] = np.sqrt(_dot(d, d)) - c
        else:
            g = _mv(ai_m, pflt[k, 12:15])
            phi[row] = _wrap(np.arctan2(_dot(g, v), _dot(u, v)) - c - s)
    return phi


@njit(cache=True)
def constraint_jacobian(r, p, pint, pflt, m):
    """Phi_q (m, 6 nb): columns (delta r, delta pi) of each body, delta pi a global rotation."""
    nb = r.shape[0]
    frames = body_frames(p)
    jac = np.zeros((m, 6 * nb))
    for k in range(pint.shape[0]):
        kind, i, j, row = pint[k, 0], pint[k, 1], pint[k, 2], pint[k, 3]
        ri, ai_m = _pose(i, r, frames)
        rj, aj_m = _pose(j, r, frames)
        a_i = _mv(ai_m, pflt[k, 0:3])
        a_j = _mv(aj_m, pflt[k, 3:6])
        u = _mv(ai_m, pflt[k, 6:9])
        v = _mv(aj_m, pflt[k, 9:12])
        d = rj + a_j - ri - a_i
        ci, cj = 6 * i, 6 * j
        if kind == SPH:
            # Phi = P_i - P_j; d(A a) = delta pi x (A a) = -(A a)~ delta pi
            for e in range(3):
                if i >= 0:
                    jac[row + e, ci + e] = 1.0
                if j >= 0:
                    jac[row + e, cj + e] = -1.0
            for e in range(3):
                unit = np.zeros(3)
                unit[e] = 1.0
                if i >= 0:
                    jac[row:row + 3, ci + 3 + e] = _cross(unit, a_i)
                if j >= 0:
                    jac[row:row + 3, cj + 3 + e] = -_cross(unit, a_j)
        elif kind == DOT1:
            uxv = _cross(u, v)
            if i >= 0:
                jac[row, ci + 3:ci + 6] = uxv
            if j >= 0:
                jac[row, cj + 3:cj + 6] = -uxv
        elif kind == DOT2:
            if i >= 0:
                jac[row, ci:ci + 3] = -u
                jac[row, ci + 3:ci + 6] = _cross(u, d + a_i)
            if j >= 0:
                jac[row, cj:cj + 3] = u
                jac[row, cj + 3:cj + 6] = _cross(a_j, u)
        elif kind == DIST:
            n = d / np.sqrt(_dot(d, d))
            if i >= 0:
                jac[row, ci:ci + 3] = -n
                jac[row, ci + 3:ci + 6] = _cross(n, a_i)
            if j >= 0:
                jac[row, cj:cj + 3] = n
                jac[row, cj + 3:cj + 6] = _cross(a_j, n)
        else:
            g = _mv(ai_m, pflt[k, 12:15])
            s = _dot(g, v)
            cc = _dot(u, v)
            rho = s * s + cc * cc
            if i >= 0:
                jac[row, ci + 3:ci + 6] = (cc * _cross(g, v) - s * _cross(u, v)) / rho
            if j >= 0:
                jac[row, cj + 3:cj + 6] = (cc * _cross(v, g) - s * _cross(v, u)) / rho
    return jac


@njit(cache=True)
def _centripetal(w, a):
    return _cross(w, _cross(w, a))


@njit(cache=True)
def acceleration_rhs(r, p, vel, pint, pflt, drive_acc, m):
    """gamma (m,) with Phi_q v' = gamma for velocities vel (nb, 6) = (r', omega) per body.

    gamma is minus the part of d2Phi/dt2 quadratic in the velocities, plus the driver
    accelerations s''(t).
    """
    frames = body_frames(p)
    gamma = np.zeros(m)
    for k in range(pint.shape[0]):
        kind, i, j, row, dv = pint[k, 0], pint[k, 1], pint[k, 2], pint[k, 3], pint[k, 4]
        ri, ai_m = _pose(i, r, frames)
        rj, aj_m = _pose(j, r, frames)
        vi, wi = _omega(i, vel)
        vj, wj = _omega(j, vel)
        a_i = _mv(ai_m, pflt[k, 0:3])
        a_j = _mv(aj_m, pflt[k, 3:6])
        u = _mv(ai_m, pflt[k, 6:9])
        v = _mv(aj_m, pflt[k, 9:12])
        sdd = drive_acc[dv] if dv >= 0 else 0.0
        d = rj + a_j - ri - a_i
        d_dot = vj + _cross(wj, a_j) - vi - _cross(wi, a_i)
        d_quad = _centripetal(wj, a_j) - _centripetal(wi, a_i)
        if kind == SPH:
            gamma[row:row + 3] = d_quad
        elif kind == DOT1:
            gamma[row] = -(u @ _centripetal(wj, v) + v @ _centripetal(wi, u)
                           + 2.0 * (_cross(wi, u) @ _cross(wj, v)))
        elif kind == DOT2:
            gamma[row] = -(_centripetal(wi, u) @ d + 2.0 * (_cross(wi, u) @ d_dot) + u @ d_quad) + sdd
        elif kind == DIST:
            length = np.sqrt(_dot(d, d))
            n = d / length
            nd = _dot(n, d_dot)
            gamma[row] = -((_dot(d_dot, d_dot) - nd * nd) / length + _dot(n, d_quad))
        else:
            g = _mv(ai_m, pflt[k, 12:15])
            s = _dot(g, v)
            cc = _dot(u, v)
            rho = s * s + cc * cc
            s_dot = _cross(wi, g) @ v + g @ _cross(wj, v)
            c_dot = _cross(wi, u) @ v + u @ _cross(wj, v)
            s_quad = _centripetal(wi, g) @ v + 2.0 * (_cross(wi, g) @ _cross(wj, v)) + g @ _centripetal(wj, v)
            c_quad = _centripetal(wi, u) @ v + 2.0 * (_cross(wi, u) @ _cross(wj, v)) + u @ _centripetal(wj, v)
            theta_quad = (cc * s_quad - s * c_quad) / rho - 2.0 * (cc * s_dot - s * c_dot) * (
                cc * c_dot + s * s_dot) / (rho * rho)
            gamma[row] = -theta_quad + sdd
    return gamma


@njit(cache=True)
def driver_rates(pint, drive_vel, m):
    """nu (m,) with Phi_q v = nu: the driver velocities s'(t) on their rows, 0 elsewhere."""
    nu = np.zeros(m)
    for k in range(pint.shape[0]):
        if pint[k, 4] >= 0:
            nu[pint[k, 3]] = drive_vel[pint[k, 4]]
    return nu


@njit(cache=True)
def solve_dense(a, b):
    """x with a x = b by Gaussian elimination with partial pivoting; ok=False if singular.

    A pivot below 1e-11 of the largest entry counts as singular (a lock-up or a dependent set
    of equations): the caller reports where it happened.
    """
    n = a.shape[0]
    m = a.copy()
    x = b.copy()
    scale = np.max(np.abs(m))
    if scale == 0.0:
        return x, False
    for col in range(n):
        piv = col + np.argmax(np.abs(m[col:, col]))
        if abs(m[piv, col]) < 1e-11 * scale:
            return x, False
        if piv != col:
            for e in range(n):
                m[col, e], m[piv, e] = m[piv, e], m[col, e]
            x[col], x[piv] = x[piv], x[col]
        for row in range(col + 1, n):
            f = m[row, col] / m[col, col]
            if f != 0.0:
                m[row, col:] -= f * m[col, col:]
                x[row] -= f * x[col]
    for col in range(n - 1, -1, -1):
        x[col] = (x[col] - m[col, col + 1:] @ x[col + 1:]) / m[col, col]
    return x, True


@njit(cache=True)
def apply_increment(r, p, dq):
    """Configuration after the increment dq (6 nb) = (delta r, delta pi) per body."""
    nb = r.shape[0]
    step = dq.reshape((nb, 6))
    return r + step[:, 0:3], rotate_quaternions(p, step[:, 3:6].copy())


@njit(cache=True)
def newton_kinematics(r, p, pint, pflt, drive, m, tol, max_iter):
    """Solve Phi(q) = 0 for a fully driven model by Newton's method with a damped step.

    The step is halved (up to 12 times) until the max-norm of Phi decreases.

    Returns
    -------
    r, p : the solution (or the last iterate)
    status : 0 converged, 1 singular Jacobian (lock-up / singular position), 2 no convergence
    iterations, residual (max ``|Phi|``)
    """
    phi = constraint_values(r, p, pint, pflt, drive, m)
    norm = np.max(np.abs(phi)) if m > 0 else 0.0
    for it in range(max_iter):
        if norm < tol:
            return r, p, 0, it, norm
        jac = constraint_jacobian(r, p, pint, pflt, m)
        dq, ok = solve_dense(jac, -phi)
        if not ok:
            return r, p, 1, it, norm
        alpha = 1.0
        accepted = False
        for _ in range(13):
            r_new, p_new = apply_increment(r, p, alpha * dq)
            phi_new = constraint_values(r_new, p_new, pint, pflt, drive, m)
            norm_new = np.max(np.abs(phi_new))
            if norm_new < norm or norm_new < tol:
                accepted = True
                break
            alpha *= 0.5
        if not accepted:
            return r, p, 2, it, norm
        r, p, phi, norm = r_new, p_new, phi_new, norm_new
    if norm < tol:
        return r, p, 0, max_iter, norm
    return r, p, 2, max_iter, norm
