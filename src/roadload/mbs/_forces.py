"""Force elements and applied loads as generalised forces Q (6 per body: force, moment).

A two-point element acts along the line between a point on body ``a`` and a point on body ``b``
with a scalar force ``f``, *compression positive* (docs/architecture.md): f > 0 pushes the two points apart.
Kinds (flat table ``fint[e] = [kind, a, b]``, ``fflt[e] = [pa(3), pb(3), k, L0, c, unused]``):

============  ===================================================================================
SPRING        ``f = k (L0 - L)``; L0 the free length (a preload shifts L0)
BUMP_STOP     ``f = k (L0 - L)`` when L < L0 (L0 = length at contact), else 0
DAMPER        ``f = -c L'`` (zero in statics)
============  ===================================================================================

The generalised force of body b is ``Q[6b:6b+3] = F`` and ``Q[6b+3:6b+6] = n`` (global moment
about the body origin, which is its centre of mass), consistent with the (delta r, delta pi)
columns of the constraint Jacobian, so equilibrium reads ``Q - Phi_q^T lambda = 0`` ([SuspensionLoadsMethod]
eq. 1 without inertia).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit

from roadload.mbs._kernels import _cross, body_frames

SPRING, BUMP_STOP, DAMPER = 0, 1, 2
ELEMENT_KINDS = {"spring": SPRING, "bump_stop": BUMP_STOP, "damper": DAMPER}


@dataclass(frozen=True)
class ForceElement:
    """A two-point spring, bump stop or damper between ``body_a`` (chassis side) and ``body_b``.

    Parameters
    ----------
    name, kind : str
        kind is ``spring``, ``bump_stop`` or ``damper``.
    body_a, point_a, body_b, point_b :
        Bodies and their attachment points (global at the design position, m).
    stiffness : N/m (spring, bump stop)
    free_length : m, spring free length or bump-stop contact length
    damping : N s/m (damper)
    """

    name: str
    kind: str
    body_a: str
    point_a: np.ndarray
    body_b: str
    point_b: np.ndarray
    stiffness: float = 0.0
    free_length: float = 0.0
    damping: float = 0.0


@njit(cache=True)
def element_states(r, p, vel, fint, fflt):
    """Length L, rate L', force f (compression positive) of each element; (ne, 3)."""
    frames = body_frames(p)
    out = np.zeros((fint.shape[0], 3))
    for e in range(fint.shape[0]):
        kind, a, b = fint[e, 0], fint[e, 1], fint[e, 2]
        pa, va = _point_state(a, fflt[e, 0:3], r, vel, frames)
        pb, vb = _point_state(b, fflt[e, 3:6], r, vel, frames)
        d = pb - pa
        length = np.sqrt(d @ d)
        rate = (d @ (vb - va)) / length
        k, l0, c = fflt[e, 6], fflt[e, 7], fflt[e, 8]
        if kind == SPRING:
            force = k * (l0 - length)
        elif kind == BUMP_STOP:
            force = k * (l0 - length) if length < l0 else 0.0
        else:
            force = -c * rate
        out[e, 0], out[e, 1], out[e, 2] = length, rate, force
    return out


@njit(cache=True)
def _point_state(b, local, r, vel, frames):
    if b < 0:
        return local.copy(), np.zeros(3)
    arm = frames[b] @ local
    return r[b] + arm, vel[b, 0:3] + _cross(vel[b, 3:6], arm)


@njit(cache=True)
def element_forces(r, p, vel, fint, fflt):
    """Generalised forces Q (6 nb) of all two-point elements."""
    nb = r.shape[0]
    frames = body_frames(p)
    q = np.zeros(6 * nb)
    states = element_states(r, p, vel, fint, fflt)
    for e in range(fint.shape[0]):
        a, b = fint[e, 1], fint[e, 2]
        pa, _ = _point_state(a, fflt[e, 0:3], r, vel, frames)
        pb, _ = _point_state(b, fflt[e, 3:6], r, vel, frames)
        n = (pb - pa) / states[e, 0]
        force_b = states[e, 2] * n
        if b >= 0:
            q[6 * b:6 * b + 3] += force_b
            q[6 * b + 3:6 * b + 6] += _cross(pb - r[b], force_b)
        if a >= 0:
            q[6 * a:6 * a + 3] -= force_b
            q[6 * a + 3:6 * a + 6] -= _cross(pa - r[a], force_b)
    return q


@njit(cache=True)
def gravity_forces(masses, gravity):
    """Q of gravity: m g at each centre of mass (the body origin, so no moment)."""
    q = np.zeros(6 * masses.shape[0])
    for b in range(masses.shape[0]):
        q[6 * b:6 * b + 3] = masses[b] * gravity
    return q


@dataclass(frozen=True)
class PointLoad:
    """A force (N) and moment (N m), global directions, applied at a body-fixed point.

    ``point`` is global at the design position; the load follows the body (the point moves with
    it, the directions stay global).

    Parameters
    ----------
    body : str
        The body loaded.
    point : numpy.ndarray
        Point of application, m, global at the design position, shape ``(3,)``; it moves with the body.
    force : numpy.ndarray
        Force, N, global directions, shape ``(3,)``.
    moment : numpy.ndarray
        Moment, N m, global directions, shape ``(3,)``; default zero.
    """

    body: str
    point: np.ndarray
    force: np.ndarray
    moment: np.ndarray = field(default_factory=lambda: np.zeros(3))
