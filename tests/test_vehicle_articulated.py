"""Articulated single-track model (Rehnberg2008, figure 10): eigenvalues and critical speeds against
an independently assembled linear system.

The second assembly keeps both frames' lateral velocities and yaw rates (v1, r1, v2, r2, delta)
and the joint side force Y as a Lagrange multiplier of the joint constraint
v2 + e2 r2 - v1 + e1 r1 - u delta = 0 (differentiated once); Newton-Euler per frame; the
5-state system is then restricted to the constraint manifold. The model under test eliminates
Y and v2 by hand and uses the articulation rate as a state, so the two share no code and not
even the state variables; their eigenvalues must agree.
"""

import numpy as np
import pytest

from roadload.errors import InputError
from roadload.vehicle._articulated import ArticulatedVehicle

PARAMS = dict(
    front_mass=1800.0,
    front_yaw_inertia=1200.0,
    rear_mass=1200.0,
    rear_yaw_inertia=600.0,
    front_axle_ahead=0.6,
    front_joint_behind=0.6,
    rear_cg_behind_joint=0.3,
    rear_axle_behind=-0.3,
    front_cornering_stiffness=40e3,
    rear_cornering_stiffness=40e3,
    steering_stiffness=5e3,
    steering_damping=5e3,
)


# rear frame centre of gravity ahead of its axle, soft steering: snaking at ~3.9 m/s; the
# unstable oscillatory pair later splits into two positive real eigenvalues (no folding)
SNAKING = PARAMS
# stiffer steering, rear axle behind the rear centre of gravity: folding at ~8.1 m/s
FOLDING = {
    **PARAMS,
    "rear_cg_behind_joint": 0.8,
    "rear_axle_behind": 0.4,
    "steering_stiffness": 20e3,
    "steering_damping": 1e3,
}


def independent_state_matrix(p, u):
    """Multiplier form: unknowns [v1', r1', v2', r2', Y] for each unit state (v1, r1, v2, r2, delta)."""
    m1, i1, m2, i2 = p["front_mass"], p["front_yaw_inertia"], p["rear_mass"], p["rear_yaw_inertia"]
    l1, e1, e2, l2 = (
        p["front_axle_ahead"],
        p["front_joint_behind"],
        p["rear_cg_behind_joint"],
        p["rear_axle_behind"],
    )
    c1, c2, k, c = (
        p["front_cornering_stiffness"],
        p["rear_cornering_stiffness"],
        p["steering_stiffness"],
        p["steering_damping"],
    )
    lhs = np.array(
        [
            [m1, 0, 0, 0, -1],  # m1 v1' - Y = F1 - m1 u r1
            [0, i1, 0, 0, e1],  # I1 r1' + e1 Y = l1 F1 - k delta - c (r1 - r2)
            [0, 0, m2, 0, 1],  # m2 v2' + Y = F2 - m2 u r2
            [0, 0, 0, i2, e2],  # I2 r2' + e2 Y = -l2 F2 + k delta + c (r1 - r2)
            [-1, e1, 1, e2, 0],  # constraint, differentiated
        ],
        dtype=float,
    )
    full = np.zeros((5, 5))
    for j in range(5):
        v1, r1, v2, r2, delta = np.eye(5)[j]
        f1 = -c1 * (v1 + l1 * r1) / u
        f2 = -c2 * (v2 - l2 * r2) / u
        rhs = np.array(
            [
                f1 - m1 * u * r1,
                l1 * f1 - k * delta - c * (r1 - r2),
                f2 - m2 * u * r2,
                -l2 * f2 + k * delta + c * (r1 - r2),
                u * (r1 - r2),
            ]
        )
        acc = np.linalg.solve(lhs, rhs)
        full[:4, j] = acc[:4]
        full[4, j] = r1 - r2
    # constraint manifold basis: (v1, r1, r2, delta) -> (v1, r1, v2, r2, delta)
    basis = np.array([[1, 0, 0, 0], [0, 1, 0, 0], [1, -e1, -e2, u], [0, 0, 1, 0], [0, 0, 0, 1]], dtype=float)
    return np.linalg.pinv(basis) @ full @ basis


def _max_real(lam, oscillatory):
    scale = max(1.0, np.max(np.abs(lam)))
    mask = (np.abs(lam.imag) > 1e-9 * scale) if oscillatory else (np.abs(lam.imag) <= 1e-9 * scale)
    return np.max(lam.real[mask]) if np.any(mask) else -np.inf


@pytest.mark.parametrize("speed", [0.5, 2.0, 5.0, 10.0, 20.0])
@pytest.mark.parametrize("case", ["snaking", "folding"])
def test_eigenvalues_match_independent_assembly(speed, case):
    """Same spectrum (sorted) to 1e-9 relative to the spectral radius (round-off of two 4x4
    eigen-solves)."""
    params = SNAKING if case == "snaking" else FOLDING
    a = np.sort_complex(ArticulatedVehicle(**params).eigenvalues(speed))
    b = np.sort_complex(np.linalg.eigvals(independent_state_matrix(params, speed)))
    assert np.max(np.abs(a - b)) < 1e-9 * np.max(np.abs(b))


def test_snaking_speed_sign_change_in_independent_system():
    """Snaking speed by bisection: the independent system's complex pair has a negative real part
    0.1 % below it and a positive one 0.1 % above, and no real eigenvalue crosses zero (det A of
    the independent system stays positive up to 30 m/s: no folding)."""
    crit = ArticulatedVehicle(**SNAKING).critical_speeds(30.0)
    assert crit.snaking is not None and crit.folding is None
    below = np.linalg.eigvals(independent_state_matrix(SNAKING, crit.snaking * 0.999))
    above = np.linalg.eigvals(independent_state_matrix(SNAKING, crit.snaking * 1.001))
    assert _max_real(below, True) < 0.0 < _max_real(above, True)
    dets = [np.linalg.det(independent_state_matrix(SNAKING, u)) for u in np.linspace(0.5, 30.0, 60)]
    assert min(dets) > 0.0


def test_folding_speed_sign_change_in_independent_system():
    """Folding speed by bisection: a real eigenvalue of the independent system is negative 0.1 %
    below and positive 0.1 % above it, and det A of the independent system changes sign there;
    the oscillatory mode stays stable."""
    crit = ArticulatedVehicle(**FOLDING).critical_speeds(30.0)
    assert crit.folding is not None and crit.snaking is None
    below = np.linalg.eigvals(independent_state_matrix(FOLDING, crit.folding * 0.999))
    above = np.linalg.eigvals(independent_state_matrix(FOLDING, crit.folding * 1.001))
    assert _max_real(below, False) < 0.0 < _max_real(above, False)
    assert _max_real(above, True) < 0.0
    det_below = np.linalg.det(independent_state_matrix(FOLDING, crit.folding * 0.999))
    det_above = np.linalg.det(independent_state_matrix(FOLDING, crit.folding * 1.001))
    assert det_below > 0.0 > det_above


def test_stiff_damped_steering_removes_snaking():
    """[Rehnberg2008] (after Crolla and Horton): high steering stiffness and damping augment lateral
    stability: with K_R = 50 kN m/rad the snaking mode stays stable up to 30 m/s."""
    vehicle = ArticulatedVehicle(**{**PARAMS, "steering_stiffness": 50e3})
    assert vehicle.critical_speeds(30.0).snaking is None
    scan = vehicle.scan(np.linspace(1.0, 30.0, 30))
    assert np.all(scan.max_real_oscillatory < 0.0)
    assert scan.eigenvalues.shape == (30, 4)


def test_bad_input():
    with pytest.raises(InputError, match="front_mass"):
        ArticulatedVehicle(**{**PARAMS, "front_mass": 0.0})
    with pytest.raises(InputError, match="speed"):
        ArticulatedVehicle(**PARAMS).eigenvalues(0.0)


@pytest.mark.parametrize("speed", [3.0, 10.0, 25.0])
def test_rigid_joint_limit_is_the_bicycle_model(speed):
    """K_R -> infinity locks the joint: two eigenvalues tend to those of the rigid single-track
    (bicycle) model of the combined body (mass m1 + m2, yaw inertia by the parallel-axis rule about
    the combined centre of gravity, axles a and b from it): m (v' + u r) = F_f + F_r,
    I r' = a F_f - b F_r, F = -C alpha. The articulation mode goes to |lambda| ~ sqrt(K_R / I).
    With K_R = 1e10 N m/rad the residual coupling is ~ C l^2 / (u K_R) < 1e-5: tolerance 1e-4
    relative."""
    p = {**FOLDING, "steering_stiffness": 1e10, "steering_damping": 1e3}
    m1, m2, i1, i2 = p["front_mass"], p["rear_mass"], p["front_yaw_inertia"], p["rear_yaw_inertia"]
    l1, e1, e2, l2 = (
        p["front_axle_ahead"],
        p["front_joint_behind"],
        p["rear_cg_behind_joint"],
        p["rear_axle_behind"],
    )
    cf, cr = p["front_cornering_stiffness"], p["rear_cornering_stiffness"]
    m = m1 + m2
    x_g = (m1 * e1 - m2 * e2) / m  # combined centre of gravity, x forward from the joint
    a, b = e1 + l1 - x_g, e2 + l2 + x_g
    inertia = i1 + m1 * (e1 - x_g) ** 2 + i2 + m2 * (e2 + x_g) ** 2
    u = speed
    bicycle = np.array(
        [
            [-(cf + cr) / (m * u), -(a * cf - b * cr) / (m * u) - u],
            [-(a * cf - b * cr) / (inertia * u), -(a * a * cf + b * b * cr) / (inertia * u)],
        ]
    )
    expected = np.linalg.eigvals(bicycle)
    lam = ArticulatedVehicle(**p).eigenvalues(speed)
    slow = lam[np.argsort(np.abs(lam))[:2]]
    for value in expected:
        assert np.min(np.abs(slow - value)) < 1e-4 * np.max(np.abs(expected))


def test_scan_determinant_is_product_of_eigenvalues():
    """det A = product of the eigenvalues (1e-9 relative), and its sign flips between the scan
    speeds that bracket the folding speed."""
    vehicle = ArticulatedVehicle(**FOLDING)
    crit = vehicle.critical_speeds(30.0)
    scan = vehicle.scan([crit.folding * 0.9, crit.folding * 1.1])
    np.testing.assert_allclose(scan.determinant, np.prod(scan.eigenvalues, axis=1).real, rtol=1e-9)
    assert scan.determinant[0] > 0.0 > scan.determinant[1]
