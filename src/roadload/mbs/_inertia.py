"""Inertia terms of the Newton-Euler equations in the engine's coordinates, for dynamics.

With the velocities ``v_b = (r', omega)`` (global angular velocity) of :mod:`roadload.mbs._model`
the equations of motion of [SuspensionLoadsMethod] eq. 1 read

    M(q) v' + Phi_q^T lambda = Q(q, v) - h(q, v),     Phi_q v' = gamma,

with, per body, ``M_b = diag(m I, J)`` where ``J = A J' A^T`` is the inertia tensor in global
axes, and the gyroscopic term ``h_b = (0, omega x J omega)``. Both are compiled so a time
integrator can call them every step; ``Q`` comes from :func:`roadload.mbs._forces.element_forces`,
:func:`roadload.mbs._forces.gravity_forces` and applied loads.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from roadload.mbs._kernels import _cross, body_frames


@njit(cache=True)
def mass_matrix(p, masses, inertias):
    """M (6 nb, 6 nb): block-diagonal ``diag(m I, A J' A^T)`` per body.

    Parameters
    ----------
    p : numpy.ndarray
        Euler parameters of the bodies, shape ``(nb, 4)``.
    masses : numpy.ndarray
        Body masses, kg, shape ``(nb,)``.
    inertias : numpy.ndarray
        Inertia tensors about each centre of mass in body axes, kg m^2, shape ``(nb, 3, 3)``.
    """
    return mass_matrix_from_frames(body_frames(p), masses, inertias)


@njit(cache=True)
def mass_matrix_from_frames(frames, masses, inertias):
    """:func:`mass_matrix` for body rotation matrices already at hand (the integrator's loop).

    ``A J' A^T`` is summed term by term (:func:`_global_inertia_into`): numba's ``@`` on 3 x 3 arrays calls
    BLAS, two calls a body, 9.2 us for the car's 18 bodies against 0.5 us (the result differs by round-off,
    2e-16 of the largest entry)."""
    nb = masses.shape[0]
    out = np.zeros((6 * nb, 6 * nb))
    for b in range(nb):
        for e in range(3):
            out[6 * b + e, 6 * b + e] = masses[b]
        _global_inertia_into(frames[b], inertias[b], out, 6 * b + 3)
    return out


@njit(cache=True)
def _global_inertia_into(a, j, out, at):
    """``out[at:at + 3, at:at + 3] = A J A^T`` (3 x 3 each), as (A J) A^T."""
    for i in range(3):
        aj0 = a[i, 0] * j[0, 0] + a[i, 1] * j[1, 0] + a[i, 2] * j[2, 0]
        aj1 = a[i, 0] * j[0, 1] + a[i, 1] * j[1, 1] + a[i, 2] * j[2, 1]
        aj2 = a[i, 0] * j[0, 2] + a[i, 1] * j[1, 2] + a[i, 2] * j[2, 2]
        for k in range(3):
            out[at + i, at + k] = aj0 * a[k, 0] + aj1 * a[k, 1] + aj2 * a[k, 2]


@njit(cache=True)
def gyroscopic_forces(p, vel, inertias):
    """h (6 nb): ``(0, omega x J omega)`` per body, J in global axes.

    Parameters
    ----------
    p : numpy.ndarray
        Euler parameters of the bodies, shape ``(nb, 4)``.
    vel : numpy.ndarray
        Body velocities ``(v, omega)``, m/s and rad/s in global axes, shape ``(nb, 6)``.
    inertias : numpy.ndarray
        Inertia tensors about each centre of mass in body axes, kg m^2, shape ``(nb, 3, 3)``.
    """
    nb = inertias.shape[0]
    frames = body_frames(p)
    out = np.zeros(6 * nb)
    for b in range(nb):
        j_global = frames[b] @ inertias[b] @ frames[b].T
        omega = vel[b, 3:6].copy()
        out[6 * b + 3:6 * b + 6] = _cross(omega, j_global @ omega)
    return out


def kinetic_energy(p: np.ndarray, vel: np.ndarray, masses: np.ndarray, inertias: np.ndarray) -> float:
    """T = 1/2 v^T M v (J).

    Parameters
    ----------
    p : numpy.ndarray
        Euler parameters of the bodies, shape ``(nb, 4)``.
    vel : numpy.ndarray
        Body velocities ``(v, omega)``, m/s and rad/s in global axes, shape ``(nb, 6)``.
    masses : numpy.ndarray
        Body masses, kg, shape ``(nb,)``.
    inertias : numpy.ndarray
        Inertia tensors about each centre of mass in body axes, kg m^2, shape ``(nb, 3, 3)``.
    """
    v = np.asarray(vel, float).reshape(-1)
    return 0.5 * float(v @ mass_matrix(p, masses, inertias) @ v)
