"""Inertia terms for dynamics, checked against conservation laws of a free rigid body.

Outside reference: Euler's equations of a torque-free rigid body conserve the angular momentum
J omega (global) and the kinetic energy; integrated here by classical RK4 (h = 1e-3 s, 2 s), whose
global error ~h^4 ~ 1e-12 per unit time keeps both within 1e-8 relative. Also the Euler-parameter
rate p' = 1/2 [0, omega] (x) p against the exact exponential map for a constant omega.
"""

import numpy as np

from roadload.mbs._inertia import gyroscopic_forces, kinetic_energy, mass_matrix
from roadload.mbs._kernels import body_frames
from roadload.mbs._rotation import euler_parameter_rates, rotate_quaternions


def _rates(p, omega, inertias, masses):
    vel = np.zeros((1, 6))
    vel[0, 3:6] = omega
    m = mass_matrix(p[None, :], masses, inertias)
    h = gyroscopic_forces(p[None, :], vel, inertias)
    acc = np.linalg.solve(m, -h)
    return euler_parameter_rates(p, omega), acc[3:6]


def test_torque_free_body_conserves_momentum_and_energy():
    inertias = np.array([np.diag([0.8, 1.5, 2.3])])
    masses = np.array([5.0])
    p = rotate_quaternions(np.array([[1.0, 0, 0, 0]]), np.array([[0.3, -0.5, 0.2]]))[0]
    omega = np.array([0.4, 3.0, -0.7])  # near the unstable intermediate axis: a hard case
    rot = body_frames(p[None, :])[0]
    momentum0 = rot @ inertias[0] @ rot.T @ omega
    vel0 = np.concatenate([np.zeros(3), omega])[None, :]
    energy0 = kinetic_energy(p[None, :], vel0, masses, inertias)
    h = 1e-3
    for _ in range(2000):
        k1 = _rates(p, omega, inertias, masses)
        k2 = _rates(p + 0.5 * h * k1[0], omega + 0.5 * h * k1[1], inertias, masses)
        k3 = _rates(p + 0.5 * h * k2[0], omega + 0.5 * h * k2[1], inertias, masses)
        k4 = _rates(p + h * k3[0], omega + h * k3[1], inertias, masses)
        p = p + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        omega = omega + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        p = p / np.linalg.norm(p)
    rot = body_frames(p[None, :])[0]
    momentum = rot @ inertias[0] @ rot.T @ omega
    energy = kinetic_energy(p[None, :], np.concatenate([np.zeros(3), omega])[None, :], masses, inertias)
    np.testing.assert_allclose(momentum, momentum0, rtol=1e-8, atol=1e-8)
    assert abs(energy - energy0) < 1e-8 * energy0
    assert np.linalg.norm(omega - np.array([0.4, 3.0, -0.7])) > 0.1  # it really tumbled


def test_euler_parameter_rates_match_the_exponential_map():
    p0 = rotate_quaternions(np.array([[1.0, 0, 0, 0]]), np.array([[0.7, 0.1, -0.4]]))[0]
    omega = np.array([1.2, -0.3, 0.8])
    h = 1e-6
    exact = (rotate_quaternions(p0[None, :], (h * omega)[None, :])[0]
             - rotate_quaternions(p0[None, :], (-h * omega)[None, :])[0]) / (2 * h)
    np.testing.assert_allclose(euler_parameter_rates(p0, omega), exact, atol=1e-9)
