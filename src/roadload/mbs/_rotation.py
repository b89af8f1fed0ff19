"""Euler parameters (unit quaternions) and the small rotation algebra the engine needs.

The configuration of a body is stored as its origin ``r`` and Euler parameters
``p = [e0, e1, e2, e3]`` (Haug, *Computer-Aided Kinematics and Dynamics of Mechanical Systems*,
ch. 6: ``A(p) = (2 e0^2 - 1) I + 2 (e e^T + e0 e~)``). Variations and velocities are taken as a
*global* virtual rotation ``delta pi`` / angular velocity ``omega`` (3 per body), and an increment
is applied by ``p <- quat(delta pi) (x) p`` followed by re-normalisation. All functions are
compiled (numba) so they can be called from the constraint kernels.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def rotation_matrix(p: np.ndarray) -> np.ndarray:
    """Direction-cosine matrix A(p) of unit Euler parameters p (Haug eq. 6.1.16)."""
    e0, e1, e2, e3 = p[0], p[1], p[2], p[3]
    a = np.empty((3, 3))
    a[0, 0] = 2.0 * (e0 * e0 + e1 * e1) - 1.0
    a[0, 1] = 2.0 * (e1 * e2 - e0 * e3)
    a[0, 2] = 2.0 * (e1 * e3 + e0 * e2)
    a[1, 0] = 2.0 * (e1 * e2 + e0 * e3)
    a[1, 1] = 2.0 * (e0 * e0 + e2 * e2) - 1.0
    a[1, 2] = 2.0 * (e2 * e3 - e0 * e1)
    a[2, 0] = 2.0 * (e1 * e3 - e0 * e2)
    a[2, 1] = 2.0 * (e2 * e3 + e0 * e1)
    a[2, 2] = 2.0 * (e0 * e0 + e3 * e3) - 1.0
    return a


@njit(cache=True)
def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Quaternion product a (x) b, so that A(a (x) b) = A(a) A(b)."""
    out = np.empty(4)
    out[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3]
    out[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2]
    out[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1]
    out[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]
    return out


@njit(cache=True)
def quat_from_rotation_vector(theta: np.ndarray) -> np.ndarray:
    """Euler parameters of a rotation by ``|theta|`` about theta/``|theta|`` (exponential map)."""
    angle = np.sqrt(theta[0] ** 2 + theta[1] ** 2 + theta[2] ** 2)
    out = np.empty(4)
    out[0] = np.cos(0.5 * angle)
    # sin(x/2)/x is smooth at 0: use its series below 1e-8 to avoid 0/0
    if angle < 1e-8:
        s = 0.5 - angle * angle / 48.0
    else:
        s = np.sin(0.5 * angle) / angle
    out[1] = s * theta[0]
    out[2] = s * theta[1]
    out[3] = s * theta[2]
    return out


@njit(cache=True)
def rotate_quaternions(p: np.ndarray, dpi: np.ndarray) -> np.ndarray:
    """New Euler parameters (nb, 4) after global rotation increments dpi (nb, 3), normalised."""
    out = np.empty_like(p)
    for b in range(p.shape[0]):
        q = quat_multiply(quat_from_rotation_vector(dpi[b]), p[b])
        norm = np.sqrt(q[0] ** 2 + q[1] ** 2 + q[2] ** 2 + q[3] ** 2)
        if q[0] < 0.0:  # keep e0 >= 0: the same rotation, a continuous history
            norm = -norm
        out[b] = q / norm
    return out


@njit(cache=True)
def euler_parameter_rates(p: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """p' = 1/2 [0, omega] (x) p = 1/2 E(p)^T omega for a global angular velocity omega.

    For integrators that carry Euler parameters as states (the dynamics issue).
    """
    e0, e1, e2, e3 = p[0], p[1], p[2], p[3]
    w0, w1, w2 = omega[0], omega[1], omega[2]
    out = np.empty(4)
    out[0] = 0.5 * (-e1 * w0 - e2 * w1 - e3 * w2)
    out[1] = 0.5 * (e0 * w0 + e3 * w1 - e2 * w2)
    out[2] = 0.5 * (e0 * w1 + e1 * w2 - e3 * w0)
    out[3] = 0.5 * (e0 * w2 + e2 * w0 - e1 * w1)
    return out


def quat_from_matrix(a: np.ndarray) -> np.ndarray:
    """Euler parameters of a proper rotation matrix (Shepperd's method, e0 >= 0)."""
    a = np.asarray(a, dtype=float)
    trace = np.trace(a)
    candidates = np.array([trace, a[0, 0], a[1, 1], a[2, 2]])
    k = int(np.argmax(candidates))
    q = np.empty(4)
    if k == 0:
        q[0] = 0.5 * np.sqrt(1.0 + trace)
        s = 0.25 / q[0]
        q[1] = (a[2, 1] - a[1, 2]) * s
        q[2] = (a[0, 2] - a[2, 0]) * s
        q[3] = (a[1, 0] - a[0, 1]) * s
    else:
        i = k - 1
        j, m = (i + 1) % 3, (i + 2) % 3
        q[1 + i] = 0.5 * np.sqrt(1.0 + 2.0 * a[i, i] - trace)
        s = 0.25 / q[1 + i]
        q[0] = (a[m, j] - a[j, m]) * s
        q[1 + j] = (a[j, i] + a[i, j]) * s
        q[1 + m] = (a[m, i] + a[i, m]) * s
    if q[0] < 0:
        q = -q
    return q / np.linalg.norm(q)
