"""The driver's controllers (roadload.car._control) on plants whose closed loop is known in closed form.

References: the point mass m v' = T / R - F_r under a zero-order-held force, whose P-controlled error is
the geometric sequence e_k = e_0 (1 - kp h)^k (exact) and tends to the continuous first-order response
e_0 exp(-kp t) as h -> 0; the final-value theorem (PI: zero steady-state error against a constant
resistance; P: error F_r / (m kp)); the linear single-track (bicycle) model with its steady-state yaw
rate r = v delta / (L + K v^2), K = (m / L) (b / C_f - a / C_r) (Gillespie, Fundamentals of Vehicle
Dynamics, eq. 6-17), integrated exactly between controller updates (matrix exponential).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from roadload.car._control import ConstantRadius, SineSteer, SpeedController, SpeedProfile, StepSteer
from roadload.errors import InputError

MASS, RADIUS = 1500.0, 0.31  # kg, m


def point_mass(controller: SpeedController, v0: float, duration: float, resistance: float = 0.0) -> np.ndarray:
    """Speeds at the controller's updates: the force held over each period, the mass integrated exactly."""
    h = 1.0 / controller.rate
    v = [v0]
    for k in range(int(round(duration / h))):
        torque = controller.update(k * h, v[-1])
        v.append(v[-1] + h * (torque / RADIUS - resistance) / MASS)
    return np.array(v)


def test_p_control_is_the_first_order_response():
    """P only, constant target: e_k = e_0 (1 - kp h)^k to rounding, and within kp h e_0 / e (the largest
    gap between (1 - x)^k and exp(-k x), x = kp h) of the continuous e_0 exp(-kp t)."""
    kp, v_target, v0 = 1.5, 10.0, 8.0
    controller = SpeedController(SpeedProfile.constant(v_target), MASS, RADIUS, kp=kp, ki=0.0,
                                 max_drive_torque=1e6)
    v = point_mass(controller, v0, 5.0)
    h = 1.0 / controller.rate
    k = np.arange(v.size)
    error = v_target - v
    np.testing.assert_allclose(error, (v_target - v0) * (1.0 - kp * h) ** k, rtol=1e-10, atol=1e-12)
    continuous = (v_target - v0) * np.exp(-kp * h * k)
    assert np.max(np.abs(error - continuous)) <= kp * h * (v_target - v0) / np.e


def test_pi_holds_the_speed_against_a_constant_resistance():
    """Final-value theorem: P leaves e = F_r / (m kp) (the discrete fixed point too), PI none (1e-6 m/s
    after 30 s: the closed loop's slowest pole, kp = 2, ki = 1, decays as exp(-t))."""
    resistance = 600.0  # N, rolling resistance and drag the controller does not know
    p_only = SpeedController(SpeedProfile.constant(20.0), MASS, RADIUS, kp=2.0, ki=0.0)
    v = point_mass(p_only, 20.0, 20.0, resistance)
    assert 20.0 - v[-1] == pytest.approx(resistance / (MASS * 2.0), rel=1e-9)
    pi = SpeedController(SpeedProfile.constant(20.0), MASS, RADIUS, kp=2.0, ki=1.0)
    v = point_mass(pi, 20.0, 30.0, resistance)
    assert abs(20.0 - v[-1]) < 1e-6


def test_braking_ramp_followed_with_feed_forward():
    """A braking event at 4 m/s^2 from 15 to 5 m/s: with the profile's deceleration as feed-forward the
    point mass (no resistance) follows the ramp with zero error (the force is exactly m a_ref)."""
    profile = SpeedProfile.braking(15.0, 4.0, start=1.0, final_speed=5.0)
    controller = SpeedController(profile, MASS, RADIUS, kp=2.0, ki=1.0)
    v = point_mass(controller, 15.0, 6.0)
    t = np.arange(v.size) / controller.rate
    target = np.array([profile.speed(x) for x in t])
    np.testing.assert_allclose(v, target, atol=1e-9)
    assert controller.corner_torques(-1000.0) == pytest.approx({"fl": -350.0, "fr": -350.0, "rl": -150.0,
                                                                "rr": -150.0})
    assert controller.corner_torques(1000.0) == pytest.approx({"fl": 0.0, "fr": 0.0, "rl": 500.0, "rr": 500.0})


def test_saturation_and_anti_windup():
    """A 10 m/s step with 1500 N m of drive torque: while saturated the mass accelerates at exactly
    a_s = T_max / (R m). With the integral frozen (at 0) the loop leaves saturation at e_1 = a_s / kp,
    e' = -a_s, and from there is the linear loop e'' + kp e' + ki e = 0; kp = 2, ki = 1 is critically damped:
    e = (e_1 + (e_1 - a_s) t) exp(-t), whose overshoot is e_1 exp(-2) at t = 2 s when a_s = 2 e_1 (to the
    zero-order hold's kp h = 2 %: 3 % allowed). Without anti-windup the integral of the long saturated
    error overshoots more than four times as far."""
    results = {}
    for anti_windup in (True, False):
        controller = SpeedController(SpeedProfile.constant(20.0), MASS, RADIUS, kp=2.0, ki=1.0,
                                     max_drive_torque=1500.0, anti_windup=anti_windup)
        results[anti_windup] = point_mass(controller, 10.0, 30.0)
    v = results[True]
    h = 1.0 / 100.0
    slope = np.diff(v[:200]) / h
    np.testing.assert_allclose(slope, 1500.0 / (RADIUS * MASS), rtol=1e-12)
    a_s = 1500.0 / (RADIUS * MASS)
    overshoot = a_s / 2.0 * np.exp(-2.0)
    assert np.max(v) - 20.0 == pytest.approx(overshoot, rel=0.03)
    assert np.max(results[False]) - 20.0 > 4.0 * overshoot
    assert abs(v[-1] - 20.0) < 1e-3


def bicycle(a=1.2, b=1.5, mass=1500.0, inertia=2500.0, cf=80e3, cr=90e3):
    """The linear single track in (v_y, r): matrices of x' = A(v) x + B(v) delta."""
    def matrices(v):
        A = np.array([[-(cf + cr) / (mass * v), -v - (a * cf - b * cr) / (mass * v)],
                      [-(a * cf - b * cr) / (inertia * v), -(a**2 * cf + b**2 * cr) / (inertia * v)]])
        B = np.array([cf / mass, a * cf / inertia])
        return A, B
    gradient = mass / (a + b) * (b / cf - a / cr)
    return matrices, a + b, gradient


def drive_bicycle(steer, v: float, duration: float) -> np.ndarray:
    matrices, _, _ = bicycle()
    A, B = matrices(v)
    h = 1.0 / steer.rate
    # exact zero-order-hold discretisation: [[A, B], [0, 0]] exponentiated
    big = expm(h * np.block([[A, B[:, None]], [np.zeros((1, 3))]]))
    phi, gamma = big[:2, :2], big[:2, 2]
    x = np.zeros(2)
    rates = []
    for k in range(int(round(duration / h))):
        delta = steer.update(k * h, v, x[1])
        x = phi @ x + gamma * delta
        rates.append(x[1])
    return np.array(rates)


def test_constant_radius_feed_forward_and_feedback():
    """On the bicycle at 20 m/s on R = 100 m: the feed-forward with the true K alone gives r = v / R
    (Gillespie eq. 6-17; 1e-9 rad/s once settled); the kinematic L / R alone falls short by the factor
    L / (L + K v^2); with the PI feedback the yaw rate settles at v / R all the same."""
    _, wheelbase, gradient = bicycle()
    v, radius = 20.0, 100.0
    exact = drive_bicycle(ConstantRadius(radius, wheelbase, gradient, kp=0.0, ki=0.0), v, 10.0)
    assert exact[-1] == pytest.approx(v / radius, rel=1e-9)
    kinematic = drive_bicycle(ConstantRadius(radius, wheelbase, 0.0, kp=0.0, ki=0.0), v, 10.0)
    assert kinematic[-1] == pytest.approx(v / radius * wheelbase / (wheelbase + gradient * v**2), rel=1e-9)
    feedback = drive_bicycle(ConstantRadius(radius, wheelbase, 0.0), v, 20.0)
    assert feedback[-1] == pytest.approx(v / radius, rel=1e-6)


def test_step_and_sine_steer():
    """The ISO 7401 step: 0 before the start, linear over the ramp, the angle after; the bicycle's
    steady yaw rate under it is v delta / (L + K v^2). A sine of one period: zero outside it."""
    step = StepSteer(0.02, start=0.5, ramp=0.1)
    assert [step.update(t) for t in (0.4, 0.55, 0.6, 3.0)] == pytest.approx([0.0, 0.01, 0.02, 0.02])
    _, wheelbase, gradient = bicycle()
    rates = drive_bicycle(StepSteer(0.02, start=0.5, ramp=0.1), 25.0, 10.0)
    assert rates[-1] == pytest.approx(25.0 * 0.02 / (wheelbase + gradient * 25.0**2), rel=1e-9)
    sine = SineSteer(0.03, 0.5, start=1.0, cycles=1.0)
    assert [sine.update(t) for t in (0.9, 1.5, 2.5, 3.1)] == pytest.approx([0.0, 0.03, -0.03, 0.0])


def test_bad_controller_input():
    with pytest.raises(InputError, match="drive_front must be a share between 0 and 1"):
        SpeedController(SpeedProfile.constant(10.0), MASS, RADIUS, drive_front=1.5)
    with pytest.raises(InputError, match=r"final_speed must be in \[0, speed=10"):
        SpeedProfile.braking(10.0, 3.0, 1.0, final_speed=12.0)
    with pytest.raises(InputError, match="times must increase"):
        SpeedProfile(np.array([0.0, 0.0]), np.array([1.0, 2.0]))
    with pytest.raises(InputError, match="radius must be a non-zero"):
        ConstantRadius(0.0, 2.7)
