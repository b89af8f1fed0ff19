"""The time loop's starting velocities (roadload.mbs._dynamics.consistent_velocity): the velocities nearest a guess
in the kinetic-energy norm that satisfy Phi_q v = nu, checked against the closed-form projection
v = v0 - M^-1 J^T (J M^-1 J^T)^-1 (J v0 - nu) (the Lagrange conditions of min (v - v0)^T M (v - v0)
subject to J v = nu), on a model whose saddle-point matrix is regular (solved by LU) and on the same model
with every joint given twice (redundant constraints: the matrix is singular, solved by least squares)."""

import numpy as np
import pytest

from roadload import mbs
from roadload.mbs import _dynamics as dynamics
from roadload.mbs import _kernels as kernels
from roadload.mbs._dynamics import DynamicSystem, consistent_velocity
from roadload.mbs._inertia import mass_matrix

GUESS = np.array([[0.3, -0.2, 0.5, 1.5, -0.7, 2.0], [-0.4, 0.1, 0.2, -1.0, 0.6, 0.3]])


def _double_pendulum(twice: bool) -> DynamicSystem:
    m = mbs.Model("double_pendulum", gravity=(0.0, 0.0, -9.81))
    m.add_body("upper", 2.0, (0.25, 0.0, 0.0), inertia=(0.01, 0.05, 0.04))
    m.add_body("lower", 1.0, (0.5, 0.0, -0.2), inertia=(0.02, 0.01, 0.03))
    for copy in ("", "_again")[: 2 if twice else 1]:
        m.add_joint(f"pivot{copy}", "revolute", "ground", "upper", (0.0, 0.0, 0.0), axis=(0.0, 1.0, 0.0))
        m.add_joint(f"elbow{copy}", "spherical", "upper", "lower", (0.5, 0.0, 0.0))
    return DynamicSystem.build(m)


def _projection(system: DynamicSystem, state) -> np.ndarray:
    """The closed form above, with the constraint rows of the model without the repeated joints and, as
    consistent_velocity has it, 1e-12 kg (m^2) added to M's diagonal on the left (a massless body's block stays
    regular; here it moves the velocities by ~1e-11 of the guess, above the round-off compared):
    v = A^-1 (M v0 - J^T lambda), J v = nu, A = M + 1e-12 I."""
    cm = system.model
    mm = mass_matrix(state.p, cm.masses, cm.inertias)
    a = mm + 1e-12 * np.eye(6 * cm.nb)
    jac = kernels.constraint_jacobian(state.r, state.p, cm.pint, cm.pflt, cm.m)
    b = mm @ GUESS.reshape(-1)
    ainv_b, ainv_jt = np.linalg.solve(a, b), np.linalg.solve(a, jac.T)
    lam = np.linalg.solve(jac @ ainv_jt, jac @ ainv_b)  # nu = 0: no drivers
    return (ainv_b - ainv_jt @ lam).reshape(GUESS.shape)


@pytest.mark.parametrize("twice", [False, True], ids=["regular", "redundant"])
def test_starting_velocities_are_the_kinetic_energy_projection(twice, monkeypatch):
    """Both paths give the projection within 1e-12 of the guess's largest component (round-off of a
    well-conditioned 17- or 28-row system: its LU or SVD loses a few digits at most) and meet the velocity
    constraint within 1e-12 m/s; the regular matrix goes through the LU and not the SVD, the singular one
    through the SVD (a pivot near round-off: the repeated rows are linearly dependent)."""
    system = _double_pendulum(twice)
    state = system.model.initial_state()
    calls = []
    lstsq = np.linalg.lstsq

    def counted(*args, **kwargs):
        calls.append(1)
        return lstsq(*args, **kwargs)

    monkeypatch.setattr(dynamics.np.linalg, "lstsq", counted)
    v = consistent_velocity(system, state, np.zeros(1), GUESS)
    monkeypatch.undo()
    assert len(calls) == (1 if twice else 0)
    want = _projection(_double_pendulum(False), state)
    assert np.max(np.abs(v - want)) < 1e-12 * np.max(np.abs(GUESS))
    cm = system.model
    jac = kernels.constraint_jacobian(state.r, state.p, cm.pint, cm.pflt, cm.m)
    assert np.max(np.abs(jac @ v.reshape(-1))) < 1e-12
