"""Exact discretisation of a linear system driven by a piecewise-linear road, and its compiled run.

The road displacement between two samples is taken as the straight line joining them (first-order,
or "triangle", hold). That is the reconstruction the IRI quarter-car algorithm uses (profile slope
held constant over each interval; Sayers, Gillespie & Queiroz, World Bank Technical Paper 46,
1986, and ASTM E1926) and it is the only common hold for which the road *velocity* stays finite,
which a tyre damper (force c_t * road_z_dot) needs: a zero-order hold turns every sample into a
step and every step into a velocity impulse. For a piecewise-linear road the recursion below is
exact at the samples (no truncation error at all); for a smooth road the hold error on a sinusoid
of frequency f is the factor sinc(f/fs)^2 ~ 1 - (pi f/fs)^2 / 3 on its amplitude.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from scipy.linalg import expm


def foh_matrices(a: np.ndarray, b: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Transition and input matrices of x' = A x + B u for u linear over one interval.

    With u(t_k + tau) = u_k + (u_{k+1} - u_k) tau/dt the exact solution is
    ``x_{k+1} = Phi x_k + (Gamma0 - Gamma1) u_k + Gamma1 u_{k+1}``, where
    Phi = e^{A dt}, Gamma0 = int_0^dt e^{A s} ds B and Gamma1 = (1/dt) int_0^dt e^{A(dt-s)} s ds B.
    All three come out of one matrix exponential of the augmented generator
    [[A dt, B dt, 0], [0, 0, I], [0, 0, 0]] (Franklin, Powell & Workman, *Digital Control of
    Dynamic Systems*, 3rd ed., sec. 6.3.2; scipy.signal.cont2discrete 'foh' uses the same block).
    """
    n, m = b.shape
    block = np.zeros((n + 2 * m, n + 2 * m))
    block[:n, :n] = a * dt
    block[:n, n:n + m] = b * dt
    block[n:n + m, n + m:] = np.eye(m)
    full = expm(block)
    return full[:n, :n], full[:n, n:n + m], full[:n, n + m:]


def causal_foh(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray, dt: float):
    """The FOH discretisation written as a causal system x_{k+1} = Ad x_k + Bd u_k, y_k = Cd x_k + Dd u_k.

    The discrete state is xi_k = x_k - Gamma1 u_k (so that u_{k+1} is not needed to step), hence
    ``Ad = Phi``, ``Bd = Gamma0 - Gamma1 + Phi Gamma1``, ``Cd = C``, ``Dd = D + C Gamma1``.
    Returns (Ad, Bd, Cd, Dd, Gamma1); Gamma1 maps a physical initial state to xi_0.
    """
    phi, gamma0, gamma1 = foh_matrices(a, b, dt)
    return phi, gamma0 - gamma1 + phi @ gamma1, c.copy(), d + c @ gamma1, gamma1


@njit(cache=True)
def run_four_states(ad, bd, cd, dd, u, x0, y):  # pragma: no cover - compiled
    """y_k = Cd x_k + Dd u_k, x_{k+1} = Ad x_k + Bd[:, 0] u_k[0] for 4 states and 1 or 2 inputs.

    Only the first input drives the state (the quarter car's road velocity enters the outputs
    alone, see ``quarter_car._discretised``). The 4 x 4 recursion is spelled out with the matrix
    in local variables: a general matrix loop spends more on loop overhead than on arithmetic.
    The outputs go into ``y`` (n, n_out), allocated by the caller with numpy, whose large
    allocations ask the kernel for huge pages: that halves the page-fault time of a fresh
    56 MB output compared with an allocation inside the compiled function.
    """
    n_steps = u.shape[0]
    n_in = u.shape[1]
    n_out = cd.shape[0]
    a00, a01, a02, a03 = ad[0, 0], ad[0, 1], ad[0, 2], ad[0, 3]
    a10, a11, a12, a13 = ad[1, 0], ad[1, 1], ad[1, 2], ad[1, 3]
    a20, a21, a22, a23 = ad[2, 0], ad[2, 1], ad[2, 2], ad[2, 3]
    a30, a31, a32, a33 = ad[3, 0], ad[3, 1], ad[3, 2], ad[3, 3]
    b0, b1, b2, b3 = bd[0, 0], bd[1, 0], bd[2, 0], bd[3, 0]
    c_out = np.empty((n_out, 6))
    for i in range(n_out):
        for j in range(4):
            c_out[i, j] = cd[i, j]
        c_out[i, 4] = dd[i, 0]
        c_out[i, 5] = dd[i, 1] if n_in > 1 else 0.0
    x0_, x1, x2, x3 = x0[0], x0[1], x0[2], x0[3]
    for k in range(n_steps):
        u0 = u[k, 0]
        u1 = u[k, 1] if n_in > 1 else 0.0
        for i in range(n_out):
            y[k, i] = (c_out[i, 0] * x0_ + c_out[i, 1] * x1 + c_out[i, 2] * x2 + c_out[i, 3] * x3
                       + c_out[i, 4] * u0 + c_out[i, 5] * u1)
        n0 = a00 * x0_ + a01 * x1 + a02 * x2 + a03 * x3 + b0 * u0
        n1 = a10 * x0_ + a11 * x1 + a12 * x2 + a13 * x3 + b1 * u0
        n2 = a20 * x0_ + a21 * x1 + a22 * x2 + a23 * x3 + b2 * u0
        n3 = a30 * x0_ + a31 * x1 + a32 * x2 + a33 * x3 + b3 * u0
        x0_, x1, x2, x3 = n0, n1, n2, n3
