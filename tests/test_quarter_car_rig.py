"""[Kaka]'s rig (eq. 6-9, 14-15) and damping share (eq. 16-17), checked against the paper's
own worked numbers (where they follow from its equations), an ODE solver and the state-space form."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from roadload.errors import InputError
from roadload.vehicle import (
    QuarterCar,
    body_force_response,
    damping_share,
    rig_actuator_force,
    rig_body_velocity,
    rig_deflection,
)


def test_actuator_force_is_707_newton_per_bar():
    """[Kaka] eq. 6 and 8: D = 100 mm gives pi/4 D^2 = 785 N per bar, times 0.9 = 707 N per bar, as
    printed (to the paper's three digits)."""
    assert round(rig_actuator_force(0.100, 1e5, efficiency=1.0)) == 785
    assert round(rig_actuator_force(0.100, 1e5)) == 707
    forces = rig_actuator_force(0.100, np.arange(1, 7) * 1e5)
    np.testing.assert_allclose(forces, 0.9 * np.pi / 4 * 0.01 * np.arange(1, 7) * 1e5, rtol=1e-15)
    # retracting side: the 50 mm rod of the DNU-100 takes its area off the piston's
    annulus = rig_actuator_force(0.1, 6e5, rod_diameter=0.05)
    assert annulus == pytest.approx(0.75 * rig_actuator_force(0.1, 6e5))


def test_rig_deflection_solves_eq9():
    """y(t) = F/k2 (1 - exp(-k2 t/c)) against solve_ivp on eq. 9, y' = (707 P2 - k2 y)/c, at the
    paper's k2 = 32167 N/m, c = 1000 N s/m and P2 = 6 bar (rtol 1e-10 in the solver, 1e-8 here)."""
    force = rig_actuator_force(0.1, 6e5)
    t = np.linspace(0.0, 0.2, 201)
    sol = solve_ivp(lambda _t, y: rig_body_velocity(force, 32167.0, 1000.0, y), (0, 0.2), [0.0],
                    t_eval=t, rtol=1e-12, atol=1e-15, method="DOP853")
    np.testing.assert_allclose(rig_deflection(force, 32167.0, 1000.0, t), sol.y[0], rtol=1e-8, atol=1e-14)
    assert rig_deflection(force, 32167.0, 1000.0, 10.0) == pytest.approx(force / 32167.0, rel=1e-12)


def test_damping_share_reproduces_eq17():
    """[Kaka] eq. 16-17: c = 1000 N s/m, x' - y' = 2.03 - 0.534 = 1.496 m/s, F_Dv = 5660 N: 26.43 %."""
    assert damping_share(1000.0, 2.03, 0.534, 5660.0) == pytest.approx(0.2643, abs=5e-5)
    history = damping_share(1000.0, np.array([0.0, 1.0]), np.array([0.0, 0.5]), 5660.0)
    np.testing.assert_allclose(history, [0.0, 500.0 / 5660.0])
    seed_car = QuarterCar(416.0, 150.0, 32167.0, 1000.0, 40576.1)
    # the paper takes g = 10 m/s^2 (150 kg -> 1500 N); roadload uses standard gravity
    assert seed_car.static_wheel_load == pytest.approx(5660.0 * 9.80665 / 10.0, rel=1e-12)


def test_body_force_response_equals_state_space():
    """The rig's force on the body (eq. 14-15 with the force in the place of the weight) against
    C (sI - A)^-1 B_F with B_F = (0, 0, -1/m_s, 0); 1e-10 relative. At 0 Hz the whole force
    reaches the road and the body sinks by F (1/k1 + 1/k2), the springs in series."""
    car = QuarterCar(416.0, 150.0, 32167.0, 1000.0, 40576.1, tyre_damping=80.0)
    a, _, c, _ = car.state_space()
    b_force = np.array([0.0, 0.0, -1.0 / car.sprung_mass, 0.0])
    f = np.geomspace(0.05, 100.0, 40)
    h = body_force_response(car, f)
    ss = np.array([c @ np.linalg.solve(2j * np.pi * fi * np.eye(4) - a, b_force) for fi in f]).T
    for key, row in (("body", 0), ("wheel", 1), ("travel", 4), ("tyre_force", 5)):
        np.testing.assert_allclose(h[key], ss[row], rtol=1e-10, err_msg=key)
    static = car.body_force_response([0.0])
    assert static["tyre_force"][0].real == pytest.approx(1.0, rel=1e-14)
    assert static["body"][0].real == pytest.approx(-(1 / 40576.1 + 1 / 32167.0), rel=1e-14)


def test_rig_inputs_are_checked():
    with pytest.raises(InputError, match="bore_diameter"):
        rig_actuator_force(-0.1, 1e5)
    with pytest.raises(InputError, match="efficiency"):
        rig_actuator_force(0.1, 1e5, efficiency=1.2)
    with pytest.raises(InputError, match="pressure"):
        rig_actuator_force(0.1, -1.0)
    with pytest.raises(InputError, match="rod_diameter"):
        rig_actuator_force(0.1, 1e5, rod_diameter=0.2)
    with pytest.raises(InputError, match="static_load"):
        damping_share(1000.0, 1.0, 0.0, 0.0)


def test_rig_step_response_statics_and_energy():
    """The paper's rig at 6 bar (4241 N on the body of its quarter car, road still): the load cell
    ends at the actuator force, the body at -F (1/k1 + 1/k2) (springs in series); a constant force
    does work F^2 (1/k1 + 1/k2), half of it stored in the springs and half dissipated by the damper
    (int c (y' - x')^2 dt, Simpson's rule; 1e-6). The paper's car's body mode is lightly damped
    (zeta w_n = 0.30 1/s): after 60 s the transient is exp(-18) = 1.5e-8, hence 1e-7 on the statics."""
    from scipy.integrate import simpson

    from roadload.vehicle import rig_step_response

    car = QuarterCar(416.0, 150.0, 32167.0, 1000.0, 40576.1)
    force = rig_actuator_force(0.1, 6e5)
    out = rig_step_response(car, force, duration=60.0, rate=2000.0)
    compliance = 1 / 40576.1 + 1 / 32167.0
    assert out["tyre_force"][-1] == pytest.approx(force, rel=1e-7)
    assert out["body_z"][-1] == pytest.approx(-force * compliance, rel=1e-7)
    assert out["wheel_z"][-1] == pytest.approx(-force / 40576.1, rel=1e-7)
    dissipated = simpson(car.damping * (out["body_velocity"] - out["wheel_velocity"]) ** 2, dx=1 / out.rate)
    assert dissipated == pytest.approx(0.5 * force**2 * compliance, rel=1e-6)
    assert out["body_acceleration"][0] == pytest.approx(-force / car.sprung_mass, rel=1e-12)


def test_rig_sinusoid_matches_body_force_response():
    """A sinusoidal actuator force: the steady-state amplitudes equal |Y/F| and |X/F| of
    body_force_response times the hold factor sinc(f/fs)^2 (1e-6, as for the road input)."""
    from roadload.signals import Signal
    from roadload.vehicle import rig_simulate

    car = QuarterCar.passenger_car()
    f, rate = 3.0, 2000.0
    t = np.arange(int(16 * rate)) / rate
    out = rig_simulate(car, Signal(1000.0 * np.sin(2 * np.pi * f * t), rate, ("body_force",), ("N",)))
    window = t >= t[-1] - 4 / f
    basis = np.column_stack([np.sin(2 * np.pi * f * t[window]), np.cos(2 * np.pi * f * t[window])])
    h = car.body_force_response([f])
    for channel, key in (("body_z", "body"), ("wheel_z", "wheel")):
        coef = np.linalg.lstsq(basis, out[channel][window], rcond=None)[0]
        expected = abs(h[key][0]) * 1000.0 * np.sinc(f / rate) ** 2
        assert np.hypot(*coef) == pytest.approx(expected, rel=1e-6), channel
