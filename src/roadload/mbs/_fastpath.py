"""Allocation-free kernels for the time loop: Phi and Phi_q in one pass, forces, mass action.

The same equations as :mod:`roadload.mbs._kernels` and :mod:`roadload.mbs._forces` (the tests
check them against each other to round-off), written into preallocated arrays with scalar
3-vector arithmetic: numba allocates every temporary array, and on a 4-body corner those small
allocations, not the arithmetic, are what a step costs.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from roadload.mbs._forces import BUMP_STOP, DAMPER, SPRING
from roadload.mbs._kernels import ANGLE, DIST, DOT1, DOT2, SPH


@njit(cache=True)
def frames_into(p, out):
    """out[b] = A(p_b) (rotation.rotation_matrix, Haug eq. 6.1.16) written in place."""
    for b in range(p.shape[0]):
        frame_into(p, b, out)


@njit(cache=True, inline='always')
def frame_into(p, b, out):
    """out[b] = A(p_b) for one body (:func:`frames_into`)."""
    e0, e1, e2, e3 = p[b, 0], p[b, 1], p[b, 2], p[b, 3]
    out[b, 0, 0] = 2.0 * (e0 * e0 + e1 * e1) - 1.0
    out[b, 0, 1] = 2.0 * (e1 * e2 - e0 * e3)
    out[b, 0, 2] = 2.0 * (e1 * e3 + e0 * e2)
    out[b, 1, 0] = 2.0 * (e1 * e2 + e0 * e3)
    out[b, 1, 1] = 2.0 * (e0 * e0 + e2 * e2) - 1.0
    out[b, 1, 2] = 2.0 * (e2 * e3 - e0 * e1)
    out[b, 2, 0] = 2.0 * (e1 * e3 - e0 * e2)
    out[b, 2, 1] = 2.0 * (e2 * e3 + e0 * e1)
    out[b, 2, 2] = 2.0 * (e0 * e0 + e3 * e3) - 1.0


@njit(cache=True, inline='always')
def _mv(frames, b, x, k0, out, row):
    """out[row] = A_b x[k0:k0+3] (A = I for the ground, b < 0)."""
    x0, x1, x2 = x[k0], x[k0 + 1], x[k0 + 2]
    if b < 0:
        out[row, 0], out[row, 1], out[row, 2] = x0, x1, x2
        return
    for i in range(3):  # indexed, not through a view of frames[b]: a view costs reference counting
        out[row, i] = frames[b, i, 0] * x0 + frames[b, i, 1] * x1 + frames[b, i, 2] * x2


@njit(cache=True, inline='always')
def _mv_row(frames, b, x, k, k0, out, row):
    """out[row] = A_b x[k, k0:k0+3] (:func:`_mv` on a row of a table, without a view)."""
    x0, x1, x2 = x[k, k0], x[k, k0 + 1], x[k, k0 + 2]
    if b < 0:
        out[row, 0], out[row, 1], out[row, 2] = x0, x1, x2
        return
    for i in range(3):
        out[row, i] = frames[b, i, 0] * x0 + frames[b, i, 1] * x1 + frames[b, i, 2] * x2


@njit(cache=True, inline='always')
def _mv3(frames, b, x, k, k0):
    """A_b x[k, k0:k0+3] as three scalars (A = I for the ground, b < 0)."""
    x0, x1, x2 = x[k, k0], x[k, k0 + 1], x[k, k0 + 2]
    if b < 0:
        return x0, x1, x2
    return (frames[b, 0, 0] * x0 + frames[b, 0, 1] * x1 + frames[b, 0, 2] * x2,
            frames[b, 1, 0] * x0 + frames[b, 1, 1] * x1 + frames[b, 1, 2] * x2,
            frames[b, 2, 0] * x0 + frames[b, 2, 1] * x1 + frames[b, 2, 2] * x2)


@njit(cache=True, inline='always')
def _cross3(ax, ay, az, bx, by, bz):
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


@njit(cache=True, inline='always')
def _skew3(jac, row, col, ax, ay, az, sign):
    """jac[row:row+3, col:col+3] = sign * [e_c x a]_c (the derivative of A a by delta pi)."""
    jac[row + 0, col + 0] = 0.0
    jac[row + 1, col + 0] = -sign * az
    jac[row + 2, col + 0] = sign * ay
    jac[row + 0, col + 1] = sign * az
    jac[row + 1, col + 1] = 0.0
    jac[row + 2, col + 1] = -sign * ax
    jac[row + 0, col + 2] = -sign * ay
    jac[row + 1, col + 2] = sign * ax
    jac[row + 2, col + 2] = 0.0


@njit(cache=True, inline='always')
def _put3(jac, row, col, x, y, z):
    jac[row, col], jac[row, col + 1], jac[row, col + 2] = x, y, z


@njit(cache=True, inline='always')
def _eye3(jac, row, col, sign):
    """jac[row:row+3, col:col+3] = sign * I (the derivative of r by delta r), its zeros written too."""
    _put3(jac, row, col, sign, 0.0, 0.0)
    _put3(jac, row + 1, col, 0.0, sign, 0.0)
    _put3(jac, row + 2, col, 0.0, 0.0, sign)


@njit(cache=True)
def constraints_into(r, frames, pint, pflt, drive, phi, jac, t):
    """Phi (m,) and Phi_q (m, 6 nb) of :mod:`roadload.mbs._kernels`, in one pass.

    Each primitive's rows are written whole on the 6 columns of each of its (at most two) bodies,
    zeros included, and nowhere else: the rest of ``jac`` must hold zeros on entry (an array from
    ``np.zeros``, or one this function filled before from the same ``pint``), and stays as it is.
    Zeroing the whole (m, 6 nb) matrix at every call was a third of the car's cost here (its 94 x 108
    entries against the ~1000 the rows touch). The vectors are scalars in registers, not rows of a work
    array (stores into an array that may alias ``jac`` force reloads); ``t`` is kept in the signature
    for the callers. a_i, a_j: the joint points' arms; u, v: the body-fixed axes;
    d = r_j + a_j - r_i - a_i.
    """
    for k in range(pint.shape[0]):
        kind, i, j, row, dv = pint[k, 0], pint[k, 1], pint[k, 2], pint[k, 3], pint[k, 4]
        c = pflt[k, 15]
        s = drive[dv] if dv >= 0 else 0.0
        ci, cj = 6 * i, 6 * j
        if kind == DOT1 or kind == ANGLE:  # only the axes: no arms, no d
            ux, uy, uz = _mv3(frames, i, pflt, k, 6)
            vx, vy, vz = _mv3(frames, j, pflt, k, 9)
            aix = aiy = aiz = ajx = ajy = ajz = dx = dy = dz = 0.0
        else:
            aix, aiy, aiz = _mv3(frames, i, pflt, k, 0)
            ajx, ajy, ajz = _mv3(frames, j, pflt, k, 3)
            rix, riy, riz = (r[i, 0], r[i, 1], r[i, 2]) if i >= 0 else (0.0, 0.0, 0.0)
            rjx, rjy, rjz = (r[j, 0], r[j, 1], r[j, 2]) if j >= 0 else (0.0, 0.0, 0.0)
            dx = rjx + ajx - rix - aix
            dy = rjy + ajy - riy - aiy
            dz = rjz + ajz - riz - aiz
            if kind == DOT2:
                ux, uy, uz = _mv3(frames, i, pflt, k, 6)
            else:
                ux = uy = uz = 0.0
            vx = vy = vz = 0.0
        if kind == SPH:
            phi[row], phi[row + 1], phi[row + 2] = -dx, -dy, -dz
            if i >= 0:
                _eye3(jac, row, ci, 1.0)
                _skew3(jac, row, ci + 3, aix, aiy, aiz, 1.0)
            if j >= 0:
                _eye3(jac, row, cj, -1.0)
                _skew3(jac, row, cj + 3, ajx, ajy, ajz, -1.0)
        elif kind == DOT1:
            phi[row] = ux * vx + uy * vy + uz * vz - c
            wx, wy, wz = _cross3(ux, uy, uz, vx, vy, vz)
            if i >= 0:
                _put3(jac, row, ci, 0.0, 0.0, 0.0)
                _put3(jac, row, ci + 3, wx, wy, wz)
            if j >= 0:
                _put3(jac, row, cj, 0.0, 0.0, 0.0)
                _put3(jac, row, cj + 3, -wx, -wy, -wz)
        elif kind == DOT2:
            phi[row] = ux * dx + uy * dy + uz * dz - c - s
            wx, wy, wz = _cross3(ux, uy, uz, dx + aix, dy + aiy, dz + aiz)  # u x (d + a_i)
            zx, zy, zz = _cross3(ajx, ajy, ajz, ux, uy, uz)  # a_j x u
            if i >= 0:
                _put3(jac, row, ci, -ux, -uy, -uz)
                _put3(jac, row, ci + 3, wx, wy, wz)
            if j >= 0:
                _put3(jac, row, cj, ux, uy, uz)
                _put3(jac, row, cj + 3, zx, zy, zz)
        elif kind == DIST:
            length = np.sqrt(dx * dx + dy * dy + dz * dz)
            phi[row] = length - c
            nx, ny, nz = dx / length, dy / length, dz / length
            wx, wy, wz = _cross3(nx, ny, nz, aix, aiy, aiz)  # n x a_i
            zx, zy, zz = _cross3(ajx, ajy, ajz, nx, ny, nz)  # a_j x n
            if i >= 0:
                _put3(jac, row, ci, -nx, -ny, -nz)
                _put3(jac, row, ci + 3, wx, wy, wz)
            if j >= 0:
                _put3(jac, row, cj, nx, ny, nz)
                _put3(jac, row, cj + 3, zx, zy, zz)
        else:
            gx, gy, gz = _mv3(frames, i, pflt, k, 12)
            sv = gx * vx + gy * vy + gz * vz
            cc = ux * vx + uy * vy + uz * vz
            ang = np.arctan2(sv, cc) - c - s
            phi[row] = (ang + np.pi) % (2.0 * np.pi) - np.pi
            rho = sv * sv + cc * cc
            wx, wy, wz = _cross3(gx, gy, gz, vx, vy, vz)  # g x v
            zx, zy, zz = _cross3(ux, uy, uz, vx, vy, vz)  # u x v
            px, py, pz = (cc * wx - sv * zx) / rho, (cc * wy - sv * zy) / rho, (cc * wz - sv * zz) / rho
            if i >= 0:
                _put3(jac, row, ci, 0.0, 0.0, 0.0)
                _put3(jac, row, ci + 3, px, py, pz)
            if j >= 0:
                _put3(jac, row, cj, 0.0, 0.0, 0.0)
                _put3(jac, row, cj + 3, -px, -py, -pz)


@njit(cache=True, inline='always')
def _point_into(frames, r, vel, b, table, e, k0, t, row_p, row_v, row_arm):
    """t[row_p] = P, t[row_v] = P', t[row_arm] = A local for a body point (ground: fixed); the
    local point is ``table[e, k0:k0+3]``."""
    _mv_row(frames, b, table, e, k0, t, row_arm)
    for e in range(3):
        if b >= 0:
            t[row_p, e] = r[b, e] + t[row_arm, e]
        else:
            t[row_p, e] = t[row_arm, e]
    if b >= 0:
        w0, w1, w2 = vel[b, 3], vel[b, 4], vel[b, 5]
        a0, a1, a2 = t[row_arm, 0], t[row_arm, 1], t[row_arm, 2]
        t[row_v, 0] = vel[b, 0] + w1 * a2 - w2 * a1
        t[row_v, 1] = vel[b, 1] + w2 * a0 - w0 * a2
        t[row_v, 2] = vel[b, 2] + w0 * a1 - w1 * a0
    else:
        t[row_v, 0] = t[row_v, 1] = t[row_v, 2] = 0.0


@njit(cache=True, inline='always')
def linear_element(frames, r, vel, fint, fflt, e, t):
    """(L, L', f) of two-point element e (forces.py conventions); t rows 0..5 hold P_a, P_a',
    arm_a, P_b, P_b', arm_b afterwards."""
    kind, a, b = fint[e, 0], fint[e, 1], fint[e, 2]
    _point_into(frames, r, vel, a, fflt, e, 0, t, 0, 1, 2)
    _point_into(frames, r, vel, b, fflt, e, 3, t, 3, 4, 5)
    dx, dy, dz = t[3, 0] - t[0, 0], t[3, 1] - t[0, 1], t[3, 2] - t[0, 2]
    length = np.sqrt(dx * dx + dy * dy + dz * dz)
    rate = (dx * (t[4, 0] - t[1, 0]) + dy * (t[4, 1] - t[1, 1]) + dz * (t[4, 2] - t[1, 2])) / length
    k, l0, c = fflt[e, 6], fflt[e, 7], fflt[e, 8]
    if kind == SPRING:
        force = k * (l0 - length)
    elif kind == BUMP_STOP:
        force = k * (l0 - length) if length < l0 else 0.0
    elif kind == DAMPER:
        force = -c * rate
    else:
        force = 0.0
    return length, rate, force


@njit(cache=True, inline='always')
def _point3(frames, r, vel, b, table, e, k0):
    """(P, P') of a body point as six scalars (:func:`_point_into` without the work array)."""
    ax, ay, az = _mv3(frames, b, table, e, k0)
    if b < 0:
        return ax, ay, az, 0.0, 0.0, 0.0
    w0, w1, w2 = vel[b, 3], vel[b, 4], vel[b, 5]
    return (r[b, 0] + ax, r[b, 1] + ay, r[b, 2] + az,
            vel[b, 0] + w1 * az - w2 * ay, vel[b, 1] + w2 * ax - w0 * az, vel[b, 2] + w0 * ay - w1 * ax)


@njit(cache=True, inline='always')
def _wrench3(q, r, b, px, py, pz, fx, fy, fz, sign):
    """q_b += sign * (F, (P - r_b) x F) for a force F at the point P (ground: nothing)."""
    if b < 0:
        return
    px, py, pz = px - r[b, 0], py - r[b, 1], pz - r[b, 2]
    q[6 * b + 0] += sign * fx
    q[6 * b + 1] += sign * fy
    q[6 * b + 2] += sign * fz
    q[6 * b + 3] += sign * (py * fz - pz * fy)
    q[6 * b + 4] += sign * (pz * fx - px * fz)
    q[6 * b + 5] += sign * (px * fy - py * fx)


@njit(cache=True, inline='always')
def _inertia_times(frames, inertia, b, w0, w1, w2):
    """J_g w = A J A^T w of body b (global axes), its three components."""
    b0 = frames[b, 0, 0] * w0 + frames[b, 1, 0] * w1 + frames[b, 2, 0] * w2
    b1 = frames[b, 0, 1] * w0 + frames[b, 1, 1] * w1 + frames[b, 2, 1] * w2
    b2 = frames[b, 0, 2] * w0 + frames[b, 1, 2] * w1 + frames[b, 2, 2] * w2
    c0 = inertia[b, 0, 0] * b0 + inertia[b, 0, 1] * b1 + inertia[b, 0, 2] * b2
    c1 = inertia[b, 1, 0] * b0 + inertia[b, 1, 1] * b1 + inertia[b, 1, 2] * b2
    c2 = inertia[b, 2, 0] * b0 + inertia[b, 2, 1] * b1 + inertia[b, 2, 2] * b2
    return (frames[b, 0, 0] * c0 + frames[b, 0, 1] * c1 + frames[b, 0, 2] * c2,
            frames[b, 1, 0] * c0 + frames[b, 1, 1] * c1 + frames[b, 1, 2] * c2,
            frames[b, 2, 0] * c0 + frames[b, 2, 1] * c1 + frames[b, 2, 2] * c2)


@njit(cache=True)
def base_forces_into(r, frames, vel, masses, inertia, gravity, fint, fflt, q, t):
    """q = gravity + linear two-point elements - omega x J omega (no allocation)."""
    for b in range(masses.shape[0]):
        body_force_into(b, frames, vel, masses, inertia, gravity, q)
    linear_forces_into(r, frames, vel, fint, fflt, q)


@njit(cache=True, inline='always')
def body_force_into(b, frames, vel, masses, inertia, gravity, q):
    """q[6 b: 6 b + 6] = body b's weight and -omega x J omega (written, not added)."""
    q[6 * b + 0] = masses[b] * gravity[0]
    q[6 * b + 1] = masses[b] * gravity[1]
    q[6 * b + 2] = masses[b] * gravity[2]
    # J_g w = A J A^T w
    w0, w1, w2 = vel[b, 3], vel[b, 4], vel[b, 5]
    h0, h1, h2 = _inertia_times(frames, inertia, b, w0, w1, w2)
    q[6 * b + 3] = -(w1 * h2 - w2 * h1)
    q[6 * b + 4] = -(w2 * h0 - w0 * h2)
    q[6 * b + 5] = -(w0 * h1 - w1 * h0)


@njit(cache=True)
def linear_forces_into(r, frames, vel, fint, fflt, q):
    """q += the linear two-point elements' generalised forces."""
    for e in range(fint.shape[0]):  # linear_element in scalars (no work-array round trips)
        kind, a, b = fint[e, 0], fint[e, 1], fint[e, 2]
        pax, pay, paz, vax, vay, vaz = _point3(frames, r, vel, a, fflt, e, 0)
        pbx, pby, pbz, vbx, vby, vbz = _point3(frames, r, vel, b, fflt, e, 3)
        dx, dy, dz = pbx - pax, pby - pay, pbz - paz
        length = np.sqrt(dx * dx + dy * dy + dz * dz)
        k, l0, c = fflt[e, 6], fflt[e, 7], fflt[e, 8]
        if kind == SPRING:
            force = k * (l0 - length)
        elif kind == BUMP_STOP:
            force = k * (l0 - length) if length < l0 else 0.0
        elif kind == DAMPER:
            force = -c * ((dx * (vbx - vax) + dy * (vby - vay) + dz * (vbz - vaz)) / length)
        else:
            force = 0.0
        s = force / length
        fx, fy, fz = s * dx, s * dy, s * dz
        _wrench3(q, r, b, pbx, pby, pbz, fx, fy, fz, 1.0)
        _wrench3(q, r, a, pax, pay, paz, fx, fy, fz, -1.0)


@njit(cache=True)
def mass_action_into(frames, masses, inertia, acc, out):
    """out = M acc with M = diag(m I, A J A^T), blockwise."""
    for b in range(masses.shape[0]):
        for e in range(3):
            out[6 * b + e] = masses[b] * acc[6 * b + e]
        w0, w1, w2 = acc[6 * b + 3], acc[6 * b + 4], acc[6 * b + 5]
        out[6 * b + 3], out[6 * b + 4], out[6 * b + 5] = _inertia_times(frames, inertia, b, w0, w1, w2)


@njit(cache=True)
def increment_into(r, p, dq, r_out, p_out):
    """Configuration after dq = (delta r, delta pi) per body (kernels.apply_increment, no allocation
    besides the quaternion arithmetic in registers)."""
    for b in range(r.shape[0]):
        increment_body_into(r, p, b, dq[6 * b], dq[6 * b + 1], dq[6 * b + 2], dq[6 * b + 3], dq[6 * b + 4],
                            dq[6 * b + 5], r_out, p_out)


@njit(cache=True, inline='always')
def increment_body_into(r, p, b, dx, dy, dz, tx, ty, tz, r_out, p_out):
    """Body b's row of :func:`increment_into`: r_out[b] = r[b] + dr, p_out[b] = quat(dpi) (x) p[b]."""
    r_out[b, 0] = r[b, 0] + dx
    r_out[b, 1] = r[b, 1] + dy
    r_out[b, 2] = r[b, 2] + dz
    angle = np.sqrt(tx * tx + ty * ty + tz * tz)
    h0 = np.cos(0.5 * angle)
    sc = 0.5 - angle * angle / 48.0 if angle < 1e-8 else np.sin(0.5 * angle) / angle
    h1, h2, h3 = sc * tx, sc * ty, sc * tz
    e0, e1, e2, e3 = p[b, 0], p[b, 1], p[b, 2], p[b, 3]
    q0 = h0 * e0 - h1 * e1 - h2 * e2 - h3 * e3
    q1 = h0 * e1 + h1 * e0 + h2 * e3 - h3 * e2
    q2 = h0 * e2 - h1 * e3 + h2 * e0 + h3 * e1
    q3 = h0 * e3 + h1 * e2 - h2 * e1 + h3 * e0
    norm = np.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    if q0 < 0.0:
        norm = -norm
    p_out[b, 0], p_out[b, 1], p_out[b, 2], p_out[b, 3] = q0 / norm, q1 / norm, q2 / norm, q3 / norm
