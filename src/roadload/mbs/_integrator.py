"""Compiled generalized-alpha integrator on the index-3 equations of motion (with scaling).

Equations (SuspensionLoadsMethod, eq. 1), 6 coordinates per body (delta r, delta pi):

    M(q) q'' + Phi_q^T lambda = Q(q, v, t),     Phi(q, t) = 0,

with ``M = diag(m I, J)``, ``J = A J_body A^T`` the global inertia tensor about the centre of mass,
and ``Q`` = gravity + force elements + tyres - ``omega x J omega`` (Newton-Euler: the moments are
global moments about the centre of mass, matching the (delta r, delta pi) Jacobian columns).

Why this scheme
---------------
Generalized-alpha (Chung & Hulbert 1993) in the form of Arnold & Bruels (2007, Multibody Syst.
Dyn. 18: 185-202) is applied directly to the index-3 DAE: it is implicit and A-stable, so stiff
bushings do not limit the step (an explicit or index-1 ODE integrator would need a step below the
bushing period, ~1e-4 s); its numerical damping (spectral radius ``rho_inf`` at infinite
frequency, default 0.8) removes the spurious high-frequency content that index-3 multipliers
otherwise show, while keeping second-order accuracy; and the position constraints Phi = 0 are
solved at every step, so positions do not drift at all (index-1 forms drift and need Baumgarte
terms or projection). The constraint rows are divided by ``beta' = h^2 beta (1-alpha_f)/(1-alpha_m)``
(the scaling of Bottasso, Bauchau & Cardona 2007 / Arnold & Bruels) so the iteration matrix

    S = [[M + gamma' C + beta' K, Phi_q^T], [Phi_q, 0]]

stays O(1)-conditioned as h -> 0. The velocity constraint ``Phi_q v = nu`` is not imposed: its
residual is O(h^2) and is reported per step (``monitor[:, 1]``); the position residual is below
the Newton tolerance (``monitor[:, 0]``).

Rotations: the position update ``q_{n+1} = q_n (+) dq`` applies the rotation part of
``dq = h v_n + h^2 (1/2 - beta) a_n + h^2 beta a_{n+1}`` as a global rotation vector on the Euler
parameters (``p <- quat(dpi) (x) p``), a second-order accurate Lie-group update.

Newton: modified Newton with the iteration matrix rebuilt (finite-difference K and C of the
forces, including the geometric stiffness of ``Phi_q^T lambda``, body by body over the elements
and joints touching each: :func:`_tangent`; its rotation columns taken with respect to the step's
rotation increment, :func:`_tangent_turned`) when it is ``refresh`` steps old, when it is a quarter
of that old and the previous step needed more than one correction (a matrix built during a run's
start-up transient otherwise serves a level road for ``refresh`` steps at two corrections a step
where a fresh one takes one), when the previous step needed more than 5 iterations, and at a
step's 7th iteration and every one after it (near a wheel's landing a fresh matrix at every late
iteration is what converges: rebuilding only when the contraction stalls let more of the Belgian
block's steps fail; 5 and 7 rather than 4 and 6 since an iteration costs ~25 us against ~0.85 ms a
rebuild: the Belgian block 3.96 iterations a step and 58 rebuilds in 3000 steps against 3.26 and 183,
14 % less time); LU with threshold partial pivoting in the minimum degree order of the run's
first matrix, its zeros skipped
(:mod:`roadload.mbs._sparse_lu`). Between rebuilds the matrix is refreshed in part (:func:`_refreshed`):
the mass matrix and the constraint blocks (Phi_q J_l, Phi_q^T) at the iterate on the last tangent's
stiffness and damping part (written in place in a matrix the loop carries, :func:`_refreshed_into`: whole
after a rebuild, then only the bodies' mass blocks and the joints' constraint entries, 21.6 -> 6.4 us on the
car), factored again in the last factorisation's pivots
(:func:`roadload.mbs._sparse_lu.refactor_into`, ~1/7 of a fresh LU; a fresh one when its guard
refuses), at a step's first iteration when the last step needed more than one correction and the last
refresh is :data:`PARTIAL_EVERY` steps old, and at a step's :data:`PARTIAL_AT`-th iteration. On the
Belgian block a stale matrix's iterations come mostly from its constraint blocks (the suspension's
joints turn with the travel): with a current Phi_q and mass matrix on a 120-step-old stiffness part,
2.7 corrections a step against 4.2 for the stale matrix and 1.9 for a fresh tangent (a replay of 60
steps); in the loop 3.25 corrections a step and 13 rebuilds with 242 refreshes in 3000 steps, against
3.96 and 58, ~30 % less time. The refresh's age is 8 steps (16 before) since its mass matrix costs 0.5 us rather
than 9.2 (a refresh is then ~62 us, 55 of them the refactorisation): on the Belgian block 2.90 corrections a step
and 360 refreshes in 3000 steps against 3.23 and 189, 3-4 % less time (best of 4 runs, alternated); 6 steps
2.79 corrections in the same time, 4 steps 2.67 and 2-3 % more. ``counters[3]`` of the carried state counts the
rebuilds, ``counters[4]`` is the step of the last one, ``counters[5]`` counts the partial refreshes and
``counters[6]`` is the step of the last refresh of either kind; the state's last array is the last tangent's
stiffness part.
A step is accepted after at least one correction: a predictor that already meets the residual test is still
corrected once (the car on a level road at its tolerance of 1e-8: the 2 steps in 1000 accepted on the predictor
alone left a tie rod's load 1e-4 of its peak (0.024 N) from a tight run, corrected once 1e-5).
With ``predicted`` > 0 a step also ends on a correction it does not evaluate: once the position test is met and
the force residual f_k predicted after the next correction, theta f_k with the contraction theta = f_k / f_(k-1)
of the last two iterations, is below ``predicted`` times the tolerance (``predicted tol`` of the largest force),
that correction is made and the step accepted at its state, with Phi, Phi_q (the joints' loads, the monitor)
and the tyres' contact records (their outputs and slip memory) made again there (~9 us of an evaluation's ~13 on
the car: the outputs must be the accepted state's). It saves the rest of the evaluation that would only confirm
the test: on the car's Belgian block at ``predicted`` = 10 (``tol`` 1e-8) 3.38 evaluations a step against 4.25
(in a trial build), 5-7 % less time; the residual the unchecked correction leaves (evaluated in that build) was
0.3 ``tol`` in the median, above ``tol`` on a quarter of the steps so ended, 74 ``tol`` at most. Zero (the
default) keeps every step to the evaluated test.
A fully driven model (as many constraint rows as coordinates: a corner with rigid pivots driven at the wheel centre
and the rack) takes the same residual through :mod:`roadload.mbs._driven` instead: Newton on
the positions with a fresh LU of the square Phi_q, then the multipliers by one solve (the force
rows are linear in them), 1.0 corrections a step where the stale iteration matrix took 3. A step that does not
converge in ``max_iter`` iterations, a singular iteration matrix (lock-up) or a non-finite value
stops the run with a status, the step, and the row with the largest residual.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from roadload.mbs import _driven as driven
from roadload.mbs import _fastpath as fastpath
from roadload.mbs import _incidence as incidence
from roadload.mbs import _kernels as kernels
from roadload.mbs import _sparse_lu as sparse_lu
from roadload.mbs._bushing import BUSHING_WORK, add_bushing_forces, bushing_wrench_into
from roadload.mbs._force_curves import add_curve_forces, add_tyre_forces, curve_state, tyre_force
from roadload.mbs._inertia import mass_matrix_from_frames as mass_matrix
from roadload.mbs._kernels import ANGLE, DOT1, SPH, body_frames
from roadload.mbs._rolling import (
    RECORD,
    add_rolling_tyre_forces,
    add_wheel_torques,
    contact_records,
    contact_wrench,
    store_relaxation,
    torque_vector_into,
)
from roadload.mbs._surface import OFF as OFF_SURFACE

JOINT, ELEMENT, CURVE, BUSHING, TYRE, ROLLING, SLIP, TORQUE = 0, 1, 2, 3, 4, 5, 6, 7
#: the output frame code of a rolling tyre's loads in its contact frame (e_x, e_y, n)
CONTACT_FRAME = -2

#: constraint residual (m) at which a fully driven model's positions count as converged. q'' follows
#: from the positions over beta h^2 (0.25e-6 s^2 at 1 kHz), so a residual of 1e-10 m would leave q''
#: up to 4e-4 m/s^2 off, loads ~0.02 N off on a corner: an error that moves with the iteration history,
#: enough to set a streamed and an in-memory run 1e-5 of a small element's peak apart. 1e-12 m (1e-11 of
#: the corner's size, far above round-off) costs a second correction on a few steps only.
DRIVEN_POSITION_TOL = 1e-12
OK, SINGULAR, NO_CONVERGENCE, NOT_FINITE, STEP_TOO_LARGE = 0, 1, 2, 3, 4
#: the iteration matrix's partial refresh (:func:`_refreshed`): at a step's first iteration when the last step
#: needed more than one correction and the last refresh (partial or full) is this many steps old, and at a
#: step's 4th iteration (:data:`PARTIAL_AT`) when this step has not refreshed it yet
PARTIAL_EVERY = 8
PARTIAL_AT = 4


def alpha_parameters(rho_inf: float) -> tuple[float, float, float, float]:
    """(alpha_m, alpha_f, beta, gamma) of generalized-alpha for spectral radius rho_inf in [0, 1]
    (Chung & Hulbert 1993, eq. 25-27)."""
    am = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0)
    af = rho_inf / (rho_inf + 1.0)
    gamma = 0.5 + af - am
    beta = 0.25 * (gamma + 0.5) ** 2
    return am, af, beta, gamma


@njit(cache=True)
def forces_into(r, frames, vel, tabs, road_z, road_v, q, t):
    """q = Q (6 nb): gravity, linear and curve elements, bushings, tyres, rolling tyres, wheel torques,
    minus omega x J omega. ``road_z`` is the step's input row: the vertical tyres' road heights, then
    the wheel torques' values (N m) at their columns; ``road_v`` the road rates."""
    forces_records_into(r, frames, vel, tabs, road_z, road_v, q, t, np.empty((0, RECORD)))


@njit(cache=True)
def forces_records_into(r, frames, vel, tabs, road_z, road_v, q, t, records):
    """:func:`forces_into`, keeping the rolling tyres' contact records (their rows of ``records``,
    (n_rolling, RECORD); none when it has no rows): the time loop's residual, whose records at the
    converged iteration are those of the accepted state (:func:`extract`, the relaxation memory)."""
    masses, inertia, gravity, fint, fflt = tabs[0], tabs[1], tabs[2], tabs[3], tabs[4]
    fastpath.base_forces_into(r, frames, vel, masses, inertia, gravity, fint, fflt, q, t)
    _element_forces_into(r, frames, vel, tabs, road_z, road_v, q, records)


@njit(cache=True)
def _element_forces_into(r, frames, vel, tabs, road_z, road_v, q, records):
    """q += the curve elements, bushings, vertical tyres, rolling tyres and wheel torques of ``tabs``
    (the rolling tyres' contact records into ``records`` when it has rows)."""
    (masses, inertia, gravity, fint, fflt, cint, cflt, curves, bint, bflt, bcurves, tint, tflt,
     rint, rflt, rcoef, sinfo, sz, qint, qflt) = tabs
    if cint.shape[0] > 0:
        add_curve_forces(q, r, vel, frames, cint, cflt, curves)
    if bint.shape[0] > 0:
        add_bushing_forces(q, r, vel, frames, bint, bflt, bcurves)
    if tint.shape[0] > 0:
        add_tyre_forces(q, r, vel, frames, tint, tflt, road_z, road_v)
    if rint.shape[0] > 0:
        add_rolling_tyre_forces(q, r, vel, frames, rint, rflt, rcoef, sinfo, sz, records)
    if qint.shape[0] > 0:
        add_wheel_torques(q, frames, qint, qflt, road_z)


@njit(cache=True)
def _body_forces_into(b, near, r, frames, vel, tabs, road_z, road_v, q, records):
    """The part of :func:`forces_into` that moves with body b's coordinates, on the rows of the bodies
    ``near`` (the others are not written): body b's weight and gyroscopic term, and the elements of
    ``tabs``, the tables of the elements touching b (:func:`roadload.mbs._incidence.body_tables`); ``records``
    a (0, RECORD) array (a perturbed state's contact records are not kept)."""
    masses, inertia, gravity, fint, fflt = tabs[0], tabs[1], tabs[2], tabs[3], tabs[4]
    for k in range(near.shape[0]):
        for i in range(6 * near[k], 6 * near[k] + 6):
            q[i] = 0.0
    fastpath.body_force_into(b, frames, vel, masses, inertia, gravity, q)
    fastpath.linear_forces_into(r, frames, vel, fint, fflt, q)
    _element_forces_into(r, frames, vel, tabs, road_z, road_v, q, records)


@njit(cache=True)
def applied(r, p, vel, tabs, road_z, road_v):
    """Q (6 nb): gravity, linear and curve elements, bushings, tyres, minus omega x J omega."""
    frames = body_frames(p)
    q = np.zeros(6 * r.shape[0])
    forces_into(r, frames, vel, tabs, road_z, road_v, q, np.zeros((12, 3)))
    return q


@njit(cache=True)
def lu_factor(a):
    """LU with partial pivoting in place of a copy; ok=False when a pivot is below 1e-13 of max|a|.

    The updates skip the pivot row's zeros (subtracting an exact zero changes nothing): the dense
    algorithm's factors to the bit, at the cost of the non-zeros (:mod:`roadload.mbs._sparse_lu`)."""
    n = a.shape[0]
    lu = a.copy()
    piv = np.arange(n)
    cols = np.empty(n, dtype=np.int64)
    scale = np.max(np.abs(lu))
    if scale == 0.0:
        return lu, piv, False
    for col in range(n):
        k = col + np.argmax(np.abs(lu[col:, col]))
        if abs(lu[k, col]) < 1e-13 * scale:
            return lu, piv, False
        if k != col:
            for e in range(n):
                lu[col, e], lu[k, e] = lu[k, e], lu[col, e]
            piv[col], piv[k] = piv[k], piv[col]
        inv = 1.0 / lu[col, col]
        nc = 0  # the pivot row's non-zeros right of the diagonal: the others would subtract exact zeros
        for e in range(col + 1, n):
            if lu[col, e] != 0.0:
                cols[nc] = e
                nc += 1
        for row in range(col + 1, n):
            f = lu[row, col] * inv
            lu[row, col] = f
            if f != 0.0:
                for c in range(nc):
                    e = cols[c]
                    lu[row, e] -= f * lu[col, e]
    return lu, piv, True


@njit(cache=True)
def lu_solve(lu, piv, b):
    x = np.empty(lu.shape[0])
    lu_solve_into(lu, piv, b, x)
    return x


@njit(cache=True)
def lu_solve_into(lu, piv, b, x):
    """x = S^-1 b from :func:`lu_factor` (forward and back substitution into x, no allocation)."""
    n = lu.shape[0]
    for i in range(n):
        x[i] = b[piv[i]]
    for i in range(n):
        s = x[i]
        for j in range(i):
            s -= lu[i, j] * x[j]
        x[i] = s
    for i in range(n - 1, -1, -1):
        s = x[i]
        for j in range(i + 1, n):
            s -= lu[i, j] * x[j]
        x[i] = s / lu[i, i]


@njit(cache=True)
def _tangent(r, p, vel, lam, mm, jac, q0, pint, pflt, m, tabs, road_z, road_v, gp, bp):
    """Iteration matrix S (see the module docstring) by forward differences of the forces, body by body.

    Body b's 6 position and 6 velocity coordinates are perturbed in turn, and only the elements and
    joint primitives that touch b (:mod:`roadload.mbs._incidence`) are evaluated, against their own
    unperturbed contribution, on the rows of the bodies they act on: the columns of the forward
    differences of the whole force vector (an element that does not touch b contributes nothing to
    them), without evaluating the other elements. On the car this is 13 evaluations of a rolling
    tyre (its wheel's 12 perturbations and the reference) where the whole vector took 216 (2 x 6 nb).
    Gravity and ``omega x J omega`` are per body: body b's own are evaluated with its elements. ``jac`` gives
    the constraint blocks; ``q0`` (the whole force vector) is not needed."""
    return _tangent_turned(r, p, vel, lam, mm, jac, q0, pint, pflt, m, tabs, road_z, road_v, gp, bp,
                           np.zeros((r.shape[0], 3)))


@njit(cache=True)
def _tangent_turned(r, p, vel, lam, mm, jac, q0, pint, pflt, m, tabs, road_z, road_v, gp, bp, turn):
    """:func:`_tangent` with respect to the step's increments (delta r, delta pi) rather than to a global
    perturbation at the iterate: the rotation columns of the stiffness and of the constraint block times the
    left Jacobian of SO(3) at each body's rotation increment ``turn[b]`` (rad, the step's delta pi).

    The iterate is ``p = quat(delta pi) (x) p_n`` (:func:`roadload.mbs._fastpath.increment_body_into`), so a
    change d(delta pi) turns the body by ``J_l(delta pi) d(delta pi)`` at the iterate (Bruls, Cardona &
    Arnold 2012, the tangent operator of the Lie group generalized-alpha). A wheel turns 0.03 rad a step at
    30 km/h: without J_l the revolute joint's rows of the iteration matrix are 1.4 % off, and the first
    correction leaves 1.4 % of the position residual however fresh the matrix is."""
    nb = r.shape[0]
    n = 6 * nb
    s = np.zeros((n + m, n + m))
    s[:n, :n] = mm
    eps_q, eps_v = 1e-7, 1e-6
    lists = incidence.incidence(tabs, pint, nb)
    frames0 = body_frames(p)
    frames1 = frames0.copy()
    r1, p1 = r.copy(), p.copy()
    vel1 = vel.copy()
    qref = np.zeros(n)
    q1 = np.zeros(n)
    jtl0 = np.zeros(n)
    jtl1 = np.zeros(n)
    no_drive = np.zeros(max(1, m))  # Phi_q does not depend on the driver values
    t = np.zeros((12, 3))
    kcol = np.zeros((n, 6))  # body b's position columns of beta' K (on the rows of the bodies near b)
    jl = np.zeros((3, 3))
    no_records = np.empty((0, RECORD))  # the perturbed states' contact records are not the accepted state's
    s[:n, n:] = jac.T
    s[n:, :n] = jac
    for b in range(nb):
        sub = incidence.body_tables(tabs, lists, b)
        zb, vb = incidence.body_inputs(lists, b, road_z, road_v)
        pint_b, pflt_b, lam_b, _ = incidence.body_joints(pint, pflt, lam, lists, b)
        near = incidence.neighbours(tabs, pint, lists, b, nb)
        jac_b = np.zeros((lam_b.shape[0], n))
        phi_b = np.zeros(lam_b.shape[0])
        fastpath.constraints_into(r, frames0, pint_b, pflt_b, no_drive, phi_b, jac_b, t)
        _reactions_into(jac_b, lam_b, near, jtl0)
        _body_forces_into(b, near, r, frames0, vel, sub, zb, vb, qref, no_records)
        for e in range(6):
            c = 6 * b + e
            dr = eps_q if e < 3 else 0.0
            dpi = eps_q if e >= 3 else 0.0
            fastpath.increment_body_into(r, p, b, dr if e == 0 else 0.0, dr if e == 1 else 0.0,
                                         dr if e == 2 else 0.0, dpi if e == 3 else 0.0, dpi if e == 4 else 0.0,
                                         dpi if e == 5 else 0.0, r1, p1)
            fastpath.frame_into(p1, b, frames1)
            fastpath.constraints_into(r1, frames1, pint_b, pflt_b, no_drive, phi_b, jac_b, t)
            _reactions_into(jac_b, lam_b, near, jtl1)
            _body_forces_into(b, near, r1, frames1, vel, sub, zb, vb, q1, no_records)
            for k in range(near.shape[0]):
                for i in range(6 * near[k], 6 * near[k] + 6):
                    kcol[i, e] = bp * ((jtl1[i] - q1[i]) - (jtl0[i] - qref[i])) / eps_q
                    s[i, c] += kcol[i, e]
            for i in range(3):
                r1[b, i] = r[b, i]
            for i in range(4):
                p1[b, i] = p[b, i]
            fastpath.frame_into(p1, b, frames1)
            vel1[b, e] = vel[b, e] + eps_v
            _body_forces_into(b, near, r, frames0, vel1, sub, zb, vb, q1, no_records)
            vel1[b, e] = vel[b, e]
            for k in range(near.shape[0]):
                for i in range(6 * near[k], 6 * near[k] + 6):
                    s[i, c] += gp * (-q1[i] + qref[i]) / eps_v
        # body b's rotation columns times J_l: += (the columns) (J_l - I), nothing when not turned
        if turn[b, 0] == 0.0 and turn[b, 1] == 0.0 and turn[b, 2] == 0.0:
            continue
        _left_jacobian(turn[b, 0], turn[b, 1], turn[b, 2], jl)
        for e in range(3):
            jl[e, e] -= 1.0
        for k in range(near.shape[0]):
            for i in range(6 * near[k], 6 * near[k] + 6):
                for e in range(3):
                    s[i, 6 * b + 3 + e] += kcol[i, 3] * jl[0, e] + kcol[i, 4] * jl[1, e] + kcol[i, 5] * jl[2, e]
        for row in range(m):
            for e in range(3):
                s[n + row, 6 * b + 3 + e] += (jac[row, 6 * b + 3] * jl[0, e] + jac[row, 6 * b + 4] * jl[1, e]
                                              + jac[row, 6 * b + 5] * jl[2, e])
    return s


@njit(cache=True)
def _refreshed(stiff, mm, jac, turn, jl):
    """The iteration matrix with the last tangent's stiffness and damping part ``stiff`` (n, n) and the
    current mass matrix and constraint blocks: [[M + stiff, Phi_q^T], [Phi_q J_l, 0]] (J_l per body at its
    rotation increment ``turn``, as in :func:`_tangent_turned`); ``jl`` (3, 3) scratch. A new matrix; the
    time loop writes it in place (:func:`_refreshed_into`)."""
    n = stiff.shape[0]
    m = jac.shape[0]
    s = np.zeros((n + m, n + m))
    _refresh_whole(s, stiff, mm, jac, turn, jl)
    return s


@njit(cache=True)
def _refresh_whole(s, stiff, mm, jac, turn, jl):
    """:func:`_refreshed` into ``s``, its constraint block's m x m zero on entry (and not written)."""
    n = stiff.shape[0]
    m = jac.shape[0]
    for i in range(n):
        for j in range(n):
            s[i, j] = mm[i, j] + stiff[i, j]
    for row in range(m):
        for j in range(n):
            s[j, n + row] = jac[row, j]
            s[n + row, j] = jac[row, j]
    for b in range(n // 6):
        if turn[b, 0] == 0.0 and turn[b, 1] == 0.0 and turn[b, 2] == 0.0:
            continue
        _left_jacobian(turn[b, 0], turn[b, 1], turn[b, 2], jl)
        for row in range(m):
            c = 6 * b + 3
            x0, x1, x2 = jac[row, c], jac[row, c + 1], jac[row, c + 2]
            for e in range(3):
                s[n + row, c + e] = x0 * jl[0, e] + x1 * jl[1, e] + x2 * jl[2, e]


def empty_refreshed(n: int, m: int) -> tuple:
    """Room for the partially refreshed iteration matrix (:func:`_refreshed_into`), carried by the time loop.

    Parameters
    ----------
    n : int
        Body coordinates (6 per body).
    m : int
        Constraint rows.

    Returns
    -------
    tuple
        (the matrix (n + m, n + m), zero; its stamp (1,) int64, -1: holds no stiffness part yet; the left
        Jacobians of the bodies (n / 6, 3, 3) and whether each is turned (n / 6,), scratch).
    """
    nb = n // 6
    return (np.zeros((n + m, n + m)), np.full(1, -1, dtype=np.int64), np.zeros((nb, 3, 3)),
            np.zeros(nb, dtype=np.bool_))


def empty_scratch(nb: int, m: int, n_records: int) -> tuple[np.ndarray, np.ndarray]:
    """The work room of :func:`advance` (its working copies of the state, its work vectors and matrices,
    carved by :func:`_carve` in advance's order), carried by the time loop from block to block: allocating
    them at every block made a call of the full car's kernel with no step 18.4 us instead of 14.6 (300 a 3 s
    run). Each block finds them as the last one left them, as a one-block run's step finds them after the
    step before.

    Parameters
    ----------
    nb : int
        Bodies.
    m : int
        Constraint rows.
    n_records : int
        Rolling tyres (rows of the contact records).

    Returns
    -------
    tuple of numpy.ndarray
        The float64 room and the int64 room (the row pivots and the fill-reducing order), zero.
    """
    n = 6 * nb
    size = n + m
    floats = 2 * 3 * nb + 2 * 4 * nb + 9 * nb + 13 * n + 5 * m + m * n + 3 * size + 36 + 6 + n_records * RECORD
    return np.zeros(floats), np.zeros(2 * size, dtype=np.int64)


@njit(cache=True)
def _carve(room, start, size):
    """The ``size`` entries of ``room`` from ``start`` (a view) and the start of the next ones."""
    return room[start:start + size], start + size


@njit(cache=True)
def _refreshed_into(stiff, mm, jac, turn, pint, stamp, room):
    """:func:`_refreshed` in the carried ``room`` (:func:`empty_refreshed`), whose matrix holds the last
    refresh on the same ``stiff`` when its stamp is ``stamp`` (the rebuilds so far; a rebuild sets it to -1):
    then only what moves is written (each body's 6 x 6 block of M + stiff, and each joint primitive's rows of
    Phi_q J_l and columns of Phi_q^T on its bodies' columns: 4 % of the matrix on the car), else the whole
    matrix. The entries written are :func:`_refreshed`'s to the bit; the others are those it writes for the
    same ``stiff``, exact zeros (a constraint row on another body's columns, the constraint block's m x m)
    or ``0.0 + stiff``. Returns the matrix."""
    s, held, jls, turned = room
    n = stiff.shape[0]
    if held[0] != stamp:
        _refresh_whole(s, stiff, mm, jac, turn, jls[0])
        held[0] = stamp
        return s
    for b in range(n // 6):
        for i in range(6 * b, 6 * b + 6):
            for j in range(6 * b, 6 * b + 6):
                s[i, j] = mm[i, j] + stiff[i, j]
        turned[b] = not (turn[b, 0] == 0.0 and turn[b, 1] == 0.0 and turn[b, 2] == 0.0)
        if turned[b]:
            _left_jacobian(turn[b, 0], turn[b, 1], turn[b, 2], jls[b])
    for k in range(pint.shape[0]):
        row0 = pint[k, 3]
        rows = 3 if pint[k, 0] == SPH else 1
        for side in range(1, 3):
            b = pint[k, side]
            if b < 0:
                continue
            for row in range(row0, row0 + rows):
                for j in range(6 * b, 6 * b + 6):
                    s[j, n + row] = jac[row, j]
                    s[n + row, j] = jac[row, j]
                if turned[b]:
                    jl = jls[b]
                    c = 6 * b + 3
                    x0, x1, x2 = jac[row, c], jac[row, c + 1], jac[row, c + 2]
                    for e in range(3):
                        s[n + row, c + e] = x0 * jl[0, e] + x1 * jl[1, e] + x2 * jl[2, e]
    return s


@njit(cache=True)
def _left_jacobian(tx, ty, tz, out):
    """out (3, 3) = J_l(t) = I + (1 - cos a) / a^2 [t x] + (a - sin a) / a^3 [t x]^2, a = |t|: the left Jacobian
    of SO(3), exp((t + d)^) = exp((J_l d)^) exp(t^) to first order in d (series below a = 1e-4 rad)."""
    a2 = tx * tx + ty * ty + tz * tz
    if a2 < 1e-8:
        c1 = 0.5 - a2 / 24.0
        c2 = 1.0 / 6.0 - a2 / 120.0
    else:
        a = np.sqrt(a2)
        c1 = (1.0 - np.cos(a)) / a2
        c2 = (a - np.sin(a)) / (a2 * a)
    k = ((0.0, -tz, ty), (tz, 0.0, -tx), (-ty, tx, 0.0))
    for i in range(3):
        for j in range(3):
            k2 = k[i][0] * k[0][j] + k[i][1] * k[1][j] + k[i][2] * k[2][j]
            out[i, j] = (1.0 if i == j else 0.0) + c1 * k[i][j] + c2 * k2


@njit(cache=True)
def _reactions_into(jac, lam, bodies, out):
    """out = Phi_q^T lambda on the columns of ``bodies`` (the others untouched)."""
    for k in range(bodies.shape[0]):
        for i in range(6 * bodies[k], 6 * bodies[k] + 6):
            acc = 0.0
            for row in range(jac.shape[0]):
                acc += jac[row, i] * lam[row]
            out[i] = acc


@njit(cache=True)
def initial_accelerations(r, p, vel, pint, pflt, m, tabs, drive_acc, road_z, road_v):
    """(q'', lambda) of the index-1 system [[M, Phi_q^T], [Phi_q, 0]] [q''; lambda] = [Q; gamma]."""
    masses, inertia = tabs[0], tabs[1]
    nb = r.shape[0]
    n = 6 * nb
    frames = body_frames(p)
    mm = mass_matrix(frames, masses, inertia)
    jac = kernels.constraint_jacobian(r, p, pint, pflt, m)
    gam = kernels.acceleration_rhs(r, p, vel, pint, pflt, drive_acc, m)
    s = np.zeros((n + m, n + m))
    s[:n, :n] = mm
    s[:n, n:] = jac.T
    s[n:, :n] = jac
    rhs = np.concatenate((applied(r, p, vel, tabs, road_z, road_v), gam))
    lu, piv, ok = lu_factor(s)
    if not ok:
        return np.zeros(n), np.zeros(m), False
    x = lu_solve(lu, piv, rhs)
    return x[:n], x[n:], True


@njit(cache=True)
def extract(r, frames, vel, lam, jac, oint, oflt, tabs, road_z, road_v, out, t, wr, records):
    """Wrench ``fx fy fz mx my mz`` and axial force of each output item, in its frame (out (k, 7)).

    ``frames`` are the bodies' rotation matrices, ``t`` (12, 3) and ``wr`` (6,) work arrays, ``records``
    the rolling tyres' contact records at this state (:func:`roadload.mbs._rolling.contact_records`: in
    the time loop those its force evaluation at the accepted state kept)."""
    (masses, inertia, gravity, fint, fflt, cint, cflt, curves, bint, bflt, bcurves, tint, tflt,
     rint, rflt, rcoef, sinfo, sz, qint, qflt) = tabs
    bs = np.empty((15, 3))  # the bushings' work arrays
    bw = np.empty(BUSHING_WORK)
    for k in range(oint.shape[0]):
        kind, idx, b = oint[k, 0], oint[k, 1], oint[k, 2]
        for e in range(6):
            wr[e] = 0.0
        axial = np.nan
        if kind == JOINT:
            row0, nrows = oint[k, 3], oint[k, 4]
            sign = oflt[k, 3]
            for i in range(nrows):
                for e in range(6):
                    wr[e] -= jac[row0 + i, 6 * b + e] * lam[row0 + i]
            fastpath._mv_row(frames, b, oflt, k, 0, t, 0)  # arm from the centre of mass to the point
            fx, fy, fz = wr[0], wr[1], wr[2]
            ax, ay, az = t[0, 0], t[0, 1], t[0, 2]
            wr[3] -= ay * fz - az * fy
            wr[4] -= az * fx - ax * fz
            wr[5] -= ax * fy - ay * fx
            for e in range(6):
                wr[e] *= sign
            if oint[k, 6] >= 0:
                axial = lam[oint[k, 6]]
        elif kind == ELEMENT:
            length, _, axial = fastpath.linear_element(frames, r, vel, fint, fflt, idx, t)
            for e in range(3):
                wr[e] = axial * (t[3, e] - t[0, e]) / length
        elif kind == CURVE:
            length, _, axial, pa, pb = curve_state(idx, r, vel, frames, cint, cflt, curves)
            wr[0:3] = axial * (pb - pa) / length
        elif kind == BUSHING:
            bushing_wrench_into(idx, r, vel, frames, bint, bflt, bcurves, bs, bw)
            for e in range(6):
                wr[e] = bw[e]
        elif kind == TYRE:
            axial, _ = tyre_force(idx, r, vel, frames, tint, tflt, road_z, road_v)
            wr[2] = axial
        elif kind == TORQUE:
            axial = torque_vector_into(idx, frames, qint, qflt, road_z, wr, 3)
        else:  # a rolling tyre's loads at the contact on the wheel, or its slips (one contact a tyre)
            rec = records[idx]
            if kind == SLIP:
                for e in range(6):
                    out[k, e] = rec[16 + e]
                out[k, 6] = rec[14]
                continue
            contact_wrench(rec, wr)
            axial = rec[14]
            if oint[k, 5] == CONTACT_FRAME:
                out[k, 0], out[k, 1], out[k, 2] = rec[12], rec[13], rec[14]
                out[k, 3], out[k, 4], out[k, 5] = 0.0, 0.0, rec[15]
                out[k, 6] = axial
                continue
        fb = oint[k, 5]
        for c in range(3):  # out = (A_fb F)^T wrench with F = oflt[k, 4:13] (3 x 3), A of the ground = I
            col_f = 0.0
            col_m = 0.0
            for e in range(3):
                if fb >= 0:
                    rot = (frames[fb, e, 0] * oflt[k, 4 + c] + frames[fb, e, 1] * oflt[k, 7 + c]
                           + frames[fb, e, 2] * oflt[k, 10 + c])
                else:
                    rot = oflt[k, 4 + 3 * e + c]
                col_f += rot * wr[e]
                col_m += rot * wr[3 + e]
            out[k, c] = col_f
            out[k, 3 + c] = col_m
        out[k, 6] = axial


def new_state(r, p, vel, acc, a0, lam) -> tuple:
    """The carried state of the time loop at step 0 (see :func:`advance`): a tuple of arrays.

    (r (nb, 3), p (nb, 4), v (6 nb), a (6 nb) pseudo-acceleration, q'' (6 nb), lambda (m), q'' and
    lambda one and two steps back, the LU factors of the last dense factorisation of the iteration matrix
    in its fill-reducing order (:mod:`roadload.mbs._sparse_lu`; a partial refresh's factors, made in that
    factorisation's pivots, live only in the compressed copy the time loop carries beside the state), its
    row pivots then that order (2 (6 nb + m)), and the
    counters (steps done, LU present, Newton iterations of the last step, rebuilds of the iteration
    matrix so far, the step of the last rebuild, partial refreshes so far, the step of the last refresh),
    and the last tangent's stiffness and damping part (6 nb, 6 nb), S less M). Everything the loop
    reads from one step to the next is in it or in that compressed copy, so blocks in sequence give the
    one-block result bit for bit."""
    nb = r.shape[0]
    n, m = 6 * nb, lam.shape[0]
    acc = np.ascontiguousarray(acc, dtype=float).copy()
    lam = np.ascontiguousarray(lam, dtype=float).copy()
    return (np.ascontiguousarray(r, dtype=float).copy(), np.ascontiguousarray(p, dtype=float).copy(),
            np.ascontiguousarray(vel, dtype=float).reshape(-1).copy(), np.asarray(a0, float).copy(),
            acc, lam, acc.copy(), lam.copy(), acc.copy(), lam.copy(), np.zeros((n + m, n + m)),
            np.concatenate((np.arange(n + m), np.arange(n + m))), np.zeros(7, dtype=np.int64), np.zeros((n, n)))


@njit(cache=True)
def first_outputs(r, p, vel, lam, pint, pflt, tabs, drive0, drive_vel0, road_z0, road_v0, oint, oflt,
                  out0, monitor0):
    """Outputs (items, 7) and monitor row of step 0, the consistent start."""
    m = lam.shape[0]
    frames = body_frames(p)
    jac = np.zeros((m, 6 * r.shape[0]))
    phi = np.zeros(m)
    t = np.zeros((12, 3))
    wr = np.zeros(6)
    fastpath.constraints_into(r, frames, pint, pflt, drive0, phi, jac, t)
    rint = tabs[13]
    records = np.empty((rint.shape[0], RECORD))
    contact_records(r, vel, frames, rint, tabs[14], tabs[15], tabs[16], tabs[17], records)
    extract(r, frames, vel, lam, jac, oint, oflt, tabs, road_z0, road_v0, out0, t, wr, records)
    _monitor(phi, vel, jac, pint, m, drive_vel0, monitor0, 0)


@njit(cache=True, nogil=True)  # nogil: run by roadload._io.interruptible, a signal is not deferred to its end
def advance(st_r, st_p, st_v, st_a, st_acc, st_lam, st_accp, st_lamp, st_accp2, st_lamp2, st_lu, st_piv,
            counters, st_stiff, st_factors, room, sym, refreshed, pint, pflt, m, tabs, drive, drive_vel, road_z, road_v,
            h, am, af, beta, gamma, tol, predicted, max_iter, refresh, oint, oflt, out, monitor,
            keep_q, keep_acc, keep_lam, max_error, scratch, scratch_i):
    """Advance ``drive.shape[0]`` steps of size h from the carried state (:func:`new_state`).

    Row j of ``drive``, ``drive_vel``, ``road_z``, ``road_v`` are the values at step
    ``counters[0] + 1 + j`` (step 0 is the start); the outputs of that step go into ``out[j]``
    (items, 7) and ``monitor[j]`` = (max |Phi|, max |Phi_q v - nu|, Newton iterations, local error
    estimate), and when ``keep_*`` have rows the states (r, p, v per body), the accelerations and
    multipliers too. The state arrays are updated in place at the end of the block (not on a
    failure: they then hold the state at the block's start). The rolling tyres' transient slip
    memory (the deflections in their rows of ``rflt``, ``roadload.mbs._rolling``) moves with every
    accepted step, failure or not: the caller (:class:`roadload.mbs.TimeLoop`) writes it before the
    block and keeps it only from a block that succeeded.

    ``st_factors`` are the current factors' compressed copy (read by the solves, replaced at the block's end
    when the matrix changed in it), ``room`` the room a partial refresh factors into and ``sym`` the fill of
    the model's structure in the last pivots (:func:`roadload.mbs._sparse_lu.symbolic_into`, redone when
    the pivots changed): both scratch, carried by the caller, as is ``refreshed``, the room of the partially
    refreshed matrix (:func:`empty_refreshed`, :func:`_refreshed_into`: written in part while the stiffness
    part is the same). ``scratch`` and ``scratch_i`` are the block's work room (:func:`empty_scratch`), carried
    by the caller too: the working copies of the state and the work arrays are views of it.

    ``a`` is the pseudo-acceleration, started at q''(t0 + (alpha_m - alpha_f) h) (Arnold & Bruels
    2007, sec. 4: avoids the O(h) start-up error of the multipliers). The predictor
    extrapolates q'' and lambda quadratically from the three previous steps (fewer modified-Newton
    iterations than the linear extrapolation on the general path). A fully driven model iterates
    through :mod:`roadload.mbs._driven` (its factors of Phi_q in the LU array's leading block);
    its ``monitor`` counts the position corrections.

    Local error estimate (Zienkiewicz & Xie 1991, for Newmark-type schemes):
    ``e = h^2 |beta - 1/6| max |a_{n+1} - a_n|`` (m or rad). Error control (optional): with
    ``max_error > 0`` a step whose estimate exceeds it stops the run (status 4) at that step.

    Returns (status, step, row): status 0 ok, 1 singular iteration matrix, 2 no convergence,
    3 non-finite, 4 error estimate above max_error; ``step`` the global step number reached;
    ``row`` the equation with the largest residual (0..6nb-1 forces, then constraint rows).
    """
    masses, inertia, sinfo = tabs[0], tabs[1], tabs[16]
    rint, rflt, rcoef = tabs[13], tabs[14], tabs[15]
    nb = st_r.shape[0]
    n = 6 * nb
    k0 = counters[0]
    steps = drive.shape[0]
    gp = h * gamma * (1.0 - af) / (1.0 - am)
    bp = h * h * beta * (1.0 - af) / (1.0 - am)
    # working copies of the state (swapped by reference step by step, written back at the end) and the work
    # arrays below: views of the carried room (empty_scratch), as the last block left them
    size = n + m
    o = 0
    r, o = _carve(scratch, o, 3 * nb)
    r = r.reshape((nb, 3))
    p, o = _carve(scratch, o, 4 * nb)
    p = p.reshape((nb, 4))
    r1, o = _carve(scratch, o, 3 * nb)
    r1 = r1.reshape((nb, 3))
    p1, o = _carve(scratch, o, 4 * nb)
    p1 = p1.reshape((nb, 4))
    frames, o = _carve(scratch, o, 9 * nb)
    frames = frames.reshape((nb, 3, 3))
    vflat, o = _carve(scratch, o, n)
    a, o = _carve(scratch, o, n)
    acc, o = _carve(scratch, o, n)
    acc_prev, o = _carve(scratch, o, n)
    acc_prev2, o = _carve(scratch, o, n)
    lam, o = _carve(scratch, o, m)
    lam_prev, o = _carve(scratch, o, m)
    lam_prev2, o = _carve(scratch, o, m)
    work, o = _carve(scratch, o, n)
    q0, o = _carve(scratch, o, n)
    mq, o = _carve(scratch, o, n)
    jtl, o = _carve(scratch, o, n)
    qdd, o = _carve(scratch, o, n)
    a1, o = _carve(scratch, o, n)
    v1, o = _carve(scratch, o, n)
    dq, o = _carve(scratch, o, n)
    phi, o = _carve(scratch, o, m)
    lam1, o = _carve(scratch, o, m)
    jac, o = _carve(scratch, o, m * n)  # zero where the constraints' rows do not write (constraints_into)
    jac = jac.reshape((m, n))
    res, o = _carve(scratch, o, size)
    x, o = _carve(scratch, o, size)
    work_lu, o = _carve(scratch, o, size)
    t, o = _carve(scratch, o, 36)
    t = t.reshape((12, 3))
    wr, o = _carve(scratch, o, 6)
    # the rolling tyres' contact records of the last residual evaluation: at the converged iteration those of
    # the accepted state, which the outputs and the transient slip memory read (the tangent keeps none)
    records, o = _carve(scratch, o, rint.shape[0] * RECORD)
    records = records.reshape((rint.shape[0], RECORD))
    if o != scratch.shape[0] or scratch_i.shape[0] != 2 * size:
        raise ValueError("advance: the work room is not empty_scratch's for this model")
    r[:, :] = st_r
    p[:, :] = st_p
    r1[:, :] = st_r
    p1[:, :] = st_p
    fastpath.frames_into(p, frames)
    vflat[:] = st_v
    a[:] = st_a
    acc[:] = st_acc
    lam[:] = st_lam
    acc_prev[:], lam_prev[:] = st_accp, st_lamp
    acc_prev2[:], lam_prev2[:] = st_accp2, st_lamp2
    # a fully driven model (m = n) iterates on the positions with the factors of the square Phi_q,
    # then solves the multipliers once (roadload.mbs._driven); its factors use the leading block
    # of the LU array (the (n+m) iteration matrix is not used), refactored in place: a copy
    fully_driven = m == n
    lu = st_lu.copy() if fully_driven else st_lu  # otherwise a rebuild makes new factors: read only
    piv, _ = _carve(scratch_i, 0, size)
    perm, _ = _carve(scratch_i, size, size)
    piv[:] = st_piv[:size]
    perm[:] = st_piv[size:]
    factors = st_factors  # the carried factors' non-zeros, for the solves (replaced by a rebuild's)
    rebuilt = False
    have_lu = counters[1] != 0
    last_iters = counters[2]
    rebuilds = counters[3]
    built_at = counters[4]
    partials = counters[5]
    refreshed_at = counters[6]
    stiff = st_stiff  # the last tangent's K and C part (S less M): read only, a rebuild makes a new one
    factored = False  # a dense factorisation in this block (its LU is carried in st_lu)
    jlu, jpiv = lu[:n, :n], piv[:n]
    for j in range(steps):
        k = k0 + 1 + j
        # predictor: extrapolate q'' and lambda through the last 1, 2 or 3 steps (constant,
        # linear, quadratic); the quadratic one is O(h^3) from the converged values
        c0, c1, c2 = (1.0, 0.0, 0.0) if k == 1 else ((2.0, -1.0, 0.0) if k == 2 else (3.0, -3.0, 1.0))
        for i in range(n):
            qdd[i] = c0 * acc[i] + c1 * acc_prev[i] + c2 * acc_prev2[i]
        for i in range(m):
            lam1[i] = c0 * lam[i] + c1 * lam_prev[i] + c2 * lam_prev2[i]
        converged = False
        unchecked = False  # the step's last correction taken without evaluating its state (module docstring)
        it = 0
        scale = 1.0
        last_f = 0.0  # the last iteration's force residual
        for it in range(max_iter + 1):
            for i in range(n):
                a1[i] = ((1.0 - af) * qdd[i] + af * acc[i] - am * a[i]) / (1.0 - am)
                v1[i] = vflat[i] + h * (1.0 - gamma) * a[i] + h * gamma * a1[i]
                dq[i] = h * vflat[i] + h * h * (0.5 - beta) * a[i] + h * h * beta * a1[i]
            fastpath.increment_into(r, p, dq, r1, p1)
            fastpath.frames_into(p1, frames)
            v2 = v1.reshape((nb, 6))
            fastpath.constraints_into(r1, frames, pint, pflt, drive[j], phi, jac, t)
            if unchecked:  # the accepted state: its Phi and Phi_q for the joints' loads and the monitor
                break
            forces_records_into(r1, frames, v2, tabs, road_z[j], road_v[j], q0, t, records)
            fastpath.mass_action_into(frames, masses, inertia, qdd, mq)
            _reactions(jac, lam1, pint, jtl)  # Phi_q^T lambda
            fmax = 0.0
            smax = 1.0
            total = 0.0  # a NaN force would pass max() unseen; the sum carries it
            for i in range(n):
                res[i] = mq[i] + jtl[i] - q0[i]
                total += res[i]
                fmax = max(fmax, abs(res[i]))
                smax = max(smax, abs(q0[i]), abs(jtl[i]))
            if sinfo[OFF_SURFACE] != 0.0 or not np.isfinite(total):  # a rolling tyre off its road
                return NOT_FINITE, k, 0
            pmax = 0.0
            for row in range(m):
                res[n + row] = phi[row] / bp
                pmax = max(pmax, abs(phi[row]))
            scale = smax
            if not (np.isfinite(fmax) and np.isfinite(pmax)):
                return NOT_FINITE, k, 0
            if fully_driven and it < max_iter:
                # at least one position correction a step, even when the predictor already meets the
                # 1e-10 tolerance: q'' follows from the positions over beta' = O(h^2), so a predictor
                # 1e-10 off would leave q'' (and the loads through M q'') 3e-4 m/s^2 off at 1 kHz
                if pmax < DRIVEN_POSITION_TOL and it > 0:
                    # positions converged: the multipliers with the factors of the last correction
                    # (J at most |dq| away: each pass contracts the error by ~|dJ| / |J|), the
                    # force residual updated exactly (it is linear in lambda)
                    if driven.refine_multipliers(jlu, jpiv, jac, mq, q0, res, lam1, x, work, tol):
                        converged = True
                        break
                if not driven.factor_into(jac, jlu, jpiv):  # fresh: a one-step-old J costs iterations
                    return SINGULAR, k, n + int(np.argmax(np.abs(res[n:])))
                if pmax < DRIVEN_POSITION_TOL and it > 0:  # the multipliers by one exact solve with the current J: done
                    driven.multipliers_into(jlu, jpiv, res, x, work)
                    for i in range(m):
                        lam1[i] += x[n + i]
                    converged = True
                    break
                driven.positions_into(jlu, jpiv, res, x)
                for i in range(n):
                    qdd[i] += x[i]
                continue
            if pmax < 1e-10 and it > 0:  # at least one correction (module docstring)
                if fmax < tol * scale:
                    converged = True
                    break
                if fmax * fmax < predicted * tol * scale * last_f and it < max_iter:
                    # theta f < predicted tol scale with theta = f / f_last, the contraction: the residual the next
                    # correction leaves, predicted; that correction ends the step, unchecked
                    converged = unchecked = True
            last_f = fmax
            if it == max_iter:
                break
            age = k - built_at
            if unchecked:
                pass  # the correction in the current factors
            elif not have_lu or it >= 7 or (it == 0 and (last_iters > 5 or age >= refresh
                                                         or (last_iters > 1 and 4 * age >= refresh))):
                mm = mass_matrix(frames, masses, inertia)
                s = _tangent_turned(r1, p1, v2, lam1, mm, jac, q0, pint, pflt, m, tabs, road_z[j],
                                    road_v[j], gp, bp, dq.reshape((nb, 6))[:, 3:])
                if rebuilds == 0:  # the run's first matrix sets the fill-reducing order (carried from then on)
                    perm = sparse_lu.min_degree_order(s, nb)
                rebuilds += 1
                built_at = k
                refreshed_at = k
                lu, piv, ok = sparse_lu.factor(sparse_lu.permuted(s, perm))  # threshold partial pivoting
                if not ok:
                    return SINGULAR, k, int(np.argmax(np.abs(res)))
                factors = sparse_lu.compress(lu)
                stiff = s[:n, :n] - mm
                sparse_lu.check_held(s, sym)  # a tangent outside the model's structure: no refactorisation on it
                refreshed[1][0] = -1  # a new stiffness part: the next partial refresh writes its matrix whole
                rebuilt = True
                have_lu = True
                factored = True
            elif ((it == 0 and last_iters > 1 and k - refreshed_at >= PARTIAL_EVERY)
                  or (it == PARTIAL_AT and refreshed_at != k)):
                # the current mass matrix and constraint blocks on the last tangent's stiffness part, in the
                # last factorisation's pivots (the fill of the model's structure for them once per pivots)
                mm = mass_matrix(frames, masses, inertia)
                s = _refreshed_into(stiff, mm, jac, dq.reshape((nb, 6))[:, 3:], pint, rebuilds, refreshed)
                partials += 1
                refreshed_at = k
                ok = sparse_lu.refactor_into(s, perm, piv, sym, room)
                if not ok and sparse_lu.symbolic_into(perm, piv, sym):
                    ok = sparse_lu.refactor_into(s, perm, piv, sym, room)
                if ok:
                    factors = room
                else:  # the guard: pivots of their own
                    lu, piv, ok = sparse_lu.factor(sparse_lu.permuted(s, perm))
                    if not ok:
                        return SINGULAR, k, int(np.argmax(np.abs(res)))
                    factors = sparse_lu.compress(lu)
                    factored = True
                rebuilt = True
            for i in range(n + m):
                res[i] = -res[i]
            sparse_lu.solve_into(factors, piv, perm, res, x, work_lu)
            for i in range(n):
                qdd[i] += x[i]
            for i in range(m):
                lam1[i] += x[n + i]
        if not converged:
            resn = np.abs(res)
            resn[:n] /= scale
            resn[n:] *= bp / 1e-10
            return NO_CONVERGENCE, k, int(np.argmax(resn))
        last_iters = it
        err = 0.0
        for i in range(n):
            err = max(err, abs(a1[i] - a[i]))
        err *= h * h * abs(beta - 1.0 / 6.0)
        if max_error > 0.0 and err > max_error:
            return STEP_TOO_LARGE, k, int(np.argmax(np.abs(a1 - a)))
        monitor[j, 3] = err
        _flush_tiny(a1)
        _flush_tiny(qdd)
        # a flushed r or v, or an unchecked last correction: the accepted state is not the one evaluated
        moved = _flush_tiny(v1) + _flush_tiny(r1.reshape(-1)) + (1 if unchecked else 0)
        _flush_tiny(lam1)
        _flush_tiny(p1.reshape(-1))  # the frames, and so the outputs, are those of the p1 evaluated
        r, r1 = r1, r
        p, p1 = p1, p
        vflat, v1 = v1, vflat
        a, a1 = a1, a
        acc_prev2, acc_prev, acc, qdd = acc_prev, acc, qdd, acc_prev2
        lam_prev2, lam_prev, lam, lam1 = lam_prev, lam, lam1, lam_prev2
        v2 = vflat.reshape((nb, 6))
        if moved > 0:  # the records again at the accepted state
            contact_records(r, v2, frames, rint, rflt, rcoef, sinfo, tabs[17], records)
        extract(r, frames, v2, lam, jac, oint, oflt, tabs, road_z[j], road_v[j], out[j], t, wr, records)
        # the step is accepted: the rolling tyres' transient slip memory moves to it (after the outputs,
        # which took the same relaxed slips as the forces)
        store_relaxation(records, rflt)
        _monitor(phi, v2, jac, pint, m, drive_vel[j], monitor[j], it)
        _keep(j, r, p, v2, acc, lam, keep_q, keep_acc, keep_lam)
    st_r[:, :] = r
    st_p[:, :] = p
    st_v[:] = vflat
    st_a[:] = a
    st_acc[:] = acc
    st_lam[:] = lam
    st_accp[:] = acc_prev
    st_lamp[:] = lam_prev
    st_accp2[:] = acc_prev2
    st_lamp2[:] = lam_prev2
    if rebuilt:
        sparse_lu.copy_factors(factors, st_factors)
    if factored or fully_driven:
        st_lu[:, :] = lu
    if rebuilds > counters[3]:  # a full rebuild in this block: its stiffness part is carried
        st_stiff[:, :] = stiff
    st_piv[:size] = piv
    st_piv[size:] = perm
    counters[0] = k0 + steps
    counters[1] = 1 if have_lu else 0
    counters[2] = last_iters
    counters[3] = rebuilds
    counters[4] = built_at
    counters[5] = partials
    counters[6] = refreshed_at
    return OK, k0 + steps, -1


@njit(cache=True)
def _flush_tiny(x):
    """Set ``|x|`` < 1e-200 to 0: a decaying component (the rack of a corner without steering input,
    damped by rho_inf < 1) otherwise sinks into subnormal floats, whose arithmetic is ~100 times
    slower; 1e-200 is far below any tolerance in m, rad, N or their rates. Returns how many it changed."""
    changed = 0
    for i in range(x.shape[0]):
        if abs(x[i]) < 1e-200:
            if x[i] != 0.0 or math.copysign(1.0, x[i]) < 0.0:  # -0.0 becomes +0.0 too
                changed += 1
            x[i] = 0.0
    return changed


@njit(cache=True)
def _monitor(phi, vel, jac, pint, m, drive_vel, row, iters):
    """row = (max ``|Phi|``, max ``|Phi_q v - nu|``, iterations) without allocating; ``Phi_q v`` row by
    row over the columns of the (at most two) bodies of the row's joint primitive, a driver's row
    against its prescribed rate.

    Each row's products are added in column order, without the entries
    :func:`roadload.mbs._fastpath.constraints_into` writes as zeros (a sphere's identity and
    skew-symmetric blocks, the translation columns of an orientation row): such a product, +-0 for a
    finite v, leaves a sum started at +0 unchanged to the bit, so the result is the whole row's."""
    v = vel.reshape(-1)
    pmax = 0.0
    vmax = 0.0
    for i in range(m):
        pmax = max(pmax, abs(phi[i]))
    for k in range(pint.shape[0]):
        kind, bi, bj, row0, dv = pint[k, 0], pint[k, 1], pint[k, 2], pint[k, 3], pint[k, 4]
        lo, hi = min(bi, bj), max(bi, bj)
        if hi == lo:
            hi = -1
        if kind == SPH:
            for e in range(3):
                i = row0 + e
                acc = 0.0
                for side in range(2):
                    b = lo if side == 0 else hi
                    if b < 0:
                        continue
                    c0 = 6 * b
                    acc += jac[i, c0 + e] * v[c0 + e]
                    if e != 0:
                        acc += jac[i, c0 + 3] * v[c0 + 3]
                    if e != 1:
                        acc += jac[i, c0 + 4] * v[c0 + 4]
                    if e != 2:
                        acc += jac[i, c0 + 5] * v[c0 + 5]
                if dv >= 0:
                    acc -= drive_vel[dv]
                vmax = max(vmax, abs(acc))
            continue
        first = 3 if kind == DOT1 or kind == ANGLE else 0  # the orientation rows have zero translation columns
        acc = 0.0
        for side in range(2):
            b = lo if side == 0 else hi
            if b < 0:
                continue
            for c in range(6 * b + first, 6 * b + 6):
                acc += jac[row0, c] * v[c]
        if dv >= 0:
            acc -= drive_vel[dv]
        vmax = max(vmax, abs(acc))
    row[0] = pmax
    row[1] = vmax
    row[2] = iters


@njit(cache=True)
def _reactions(jac, lam, pint, out):
    """out = Phi_q^T lambda over the columns of each row's (at most two) bodies, rows in order.

    Each column's sum takes its rows in order, in a register across a primitive's rows, and without
    the entries :func:`roadload.mbs._fastpath.constraints_into` writes as zeros (as in :func:`_monitor`):
    the sums of the whole columns, to the bit, for finite multipliers."""
    for i in range(out.shape[0]):
        out[i] = 0.0
    for k in range(pint.shape[0]):
        kind, bi, bj, row0 = pint[k, 0], pint[k, 1], pint[k, 2], pint[k, 3]
        for side in range(2):
            b = bi if side == 0 else bj
            if b < 0 or (side == 1 and bj == bi):
                continue
            c0 = 6 * b
            if kind == SPH:
                l0, l1, l2 = lam[row0], lam[row0 + 1], lam[row0 + 2]
                out[c0] += jac[row0, c0] * l0
                out[c0 + 1] += jac[row0 + 1, c0 + 1] * l1
                out[c0 + 2] += jac[row0 + 2, c0 + 2] * l2
                out[c0 + 3] = out[c0 + 3] + jac[row0 + 1, c0 + 3] * l1 + jac[row0 + 2, c0 + 3] * l2
                out[c0 + 4] = out[c0 + 4] + jac[row0, c0 + 4] * l0 + jac[row0 + 2, c0 + 4] * l2
                out[c0 + 5] = out[c0 + 5] + jac[row0, c0 + 5] * l0 + jac[row0 + 1, c0 + 5] * l1
            elif kind == DOT1 or kind == ANGLE:
                lr = lam[row0]
                for c in range(c0 + 3, c0 + 6):
                    out[c] += jac[row0, c] * lr
            else:
                lr = lam[row0]
                for c in range(c0, c0 + 6):
                    out[c] += jac[row0, c] * lr


@njit(cache=True)
def _keep(k, r, p, vel, acc, lam, keep_q, keep_acc, keep_lam):
    if keep_q.shape[0] == 0:
        return
    for b in range(r.shape[0]):
        keep_q[k, b, 0:3] = r[b]
        keep_q[k, b, 3:7] = p[b]
        keep_q[k, b, 7:13] = vel[b]
    keep_acc[k] = acc
    keep_lam[k] = lam
