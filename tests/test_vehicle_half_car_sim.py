"""Nonlinear time-domain half car: against the linear state-space solution, an energy balance,
the static equilibrium with gas springs, and tyre lift-off."""

import numpy as np
import pytest
from scipy import signal

from roadload.errors import InputError
from roadload.vehicle._gas_spring import GasSpring
from roadload.vehicle._half_car import HalfCar
from roadload.vehicle._half_car_sim import GRAVITY, road_under_wheels, simulate_half_car

CAR = dict(
    sprung_mass=1200.0,
    pitch_inertia=1800.0,
    cg_to_front=1.1,
    cg_to_rear=1.5,
    front_stiffness=40e3,
    rear_stiffness=44e3,
    front_damping=3e3,
    rear_damping=3.2e3,
    front_unsprung_mass=90.0,
    rear_unsprung_mass=80.0,
    front_tyre_stiffness=4e5,
    rear_tyre_stiffness=4e5,
    front_tyre_damping=100.0,
    rear_tyre_damping=100.0,
)
RATE = 1000.0


def _road(t, delay):
    """A smooth 20 mm bump (1 - cos over 0.2 s) under the front wheel, the rear one `delay` later."""

    def bump(tt):
        return np.where((tt > 0.5) & (tt < 0.7), 0.01 * (1 - np.cos(2 * np.pi * (tt - 0.5) / 0.2)), 0.0)

    return bump(t), bump(t - delay)


def test_small_bump_equals_linear_state_space():
    """A 20 mm bump keeps the tyres loaded, so the nonlinear model is linear and must equal the
    linear state-space solution (scipy.signal.lsim, same road and rates). RK4 at dt = 1 ms has a
    global error ~ (w dt)^4 ~ 1e-8 relative for the 10 Hz wheel hop; lsim's first-order hold is
    exact for piecewise linear input: tolerance 1e-6 m on ~20 mm motions."""
    car = HalfCar(**CAR)
    t = np.arange(0.0, 4.0, 1.0 / RATE)
    front, rear = _road(t, car.wheelbase / 10.0)
    sim = simulate_half_car(car, front, rear, RATE)
    ss = car.state_space()
    rates = np.gradient(np.column_stack([front, rear]), 1.0 / RATE, axis=0)
    _, y, _ = signal.lsim(signal.StateSpace(ss.a, ss.b, ss.c, ss.d), np.column_stack([front, rear, rates]), t)
    for i, name in enumerate(("z", "pitch", "z_unsprung_front", "z_unsprung_rear")):
        np.testing.assert_allclose(sim[name].ravel(), y[:, i], atol=1e-6)
    assert np.min(sim["tyre_force_front"]) > 0.0


def test_at_rest_stays_at_rest_with_gas_springs():
    """Static equilibrium: gas springs preloaded with the static axle loads m g b / L and m g a / L
    and tyres with their static loads balance gravity exactly: on a flat road nothing moves
    (1e-12 m), the forces equal the static loads."""
    car = HalfCar(**CAR)
    n_front = 1200.0 * GRAVITY * 1.5 / 2.6
    n_rear = 1200.0 * GRAVITY * 1.1 / 2.6
    gas = GasSpring.from_precharge(0.05, 9e5, 1e-3, n_front)
    flat = np.zeros(2000)
    sim = simulate_half_car(car, flat, flat, RATE, front_spring=gas, rear_spring=gas.at_load(n_rear))
    assert np.max(np.abs(sim.data[:, :6])) < 1e-12
    np.testing.assert_allclose(sim["suspension_force_front"], n_front, rtol=1e-12)
    np.testing.assert_allclose(sim["tyre_force_rear"], n_rear + 80.0 * GRAVITY, rtol=1e-12)
    with pytest.raises(InputError, match="use GasSpring.at_load"):
        simulate_half_car(car, flat, flat, RATE, front_spring=gas, rear_spring=gas)


def test_energy_is_conserved_without_damping():
    """No dampers, flat road, an initial body displacement of 50 mm: kinetic + elastic (gas
    spring work, tyre springs with their preload) + gravity energy stays constant. RK4 at 1 ms
    dissipates ~ (w dt)^4 / 72 per radian, ~2e-7 over 3 s for the 10 Hz wheel hop: tolerance
    1e-6 of the largest kinetic energy."""
    undamped = {
        **CAR,
        "front_damping": 0.0,
        "rear_damping": 0.0,
        "front_tyre_damping": 0.0,
        "rear_tyre_damping": 0.0,
    }
    car = HalfCar(**undamped)
    m, a, b, g = 1200.0, 1.1, 1.5, GRAVITY
    n_front, n_rear = m * g * b / 2.6, m * g * a / 2.6
    front_gas = GasSpring.from_precharge(0.06, 9e5, 1.5e-3, n_front, polytropic_exponent=1.4)
    rear_gas = front_gas.at_load(n_rear)
    t = np.arange(0.0, 3.0, 1.0 / RATE)
    flat = np.zeros_like(t)
    sim = simulate_half_car(
        car,
        flat,
        flat,
        RATE,
        front_spring=front_gas,
        rear_spring=rear_gas,
        initial_state=[0.05, 0.01, 0, 0, 0, 0, 0, 0],
    )
    assert np.min(sim["tyre_force_front"]) > 0.0  # no lift-off: the energy is conservative

    # gas spring work W(x) = integral_0^x F dx = p0 V0^k / (k - 1) (V^(1-k) - V0^(1-k)), eq. 4
    def gas_work(spring, x):
        k, p0, v0 = spring.polytropic_exponent, spring.static_pressure, spring.static_volume
        v = v0 - spring.piston_area * x
        return p0 * v0**k / (k - 1.0) * (v ** (1.0 - k) - v0 ** (1.0 - k))

    z, th, zuf, zur = (sim[n].ravel() for n in ("z", "pitch", "z_unsprung_front", "z_unsprung_rear"))
    rates = [
        sim[n].ravel() for n in ("z_rate", "pitch_rate", "z_unsprung_front_rate", "z_unsprung_rear_rate")
    ]
    kinetic = 0.5 * (m * rates[0] ** 2 + 1800.0 * rates[1] ** 2 + 90.0 * rates[2] ** 2 + 80.0 * rates[3] ** 2)
    xf, xr = zuf - (z - a * th), zur - (z + b * th)
    n_tf, n_tr = n_front + 90.0 * g, n_rear + 80.0 * g
    tyre = (n_tf * (-zuf) + 0.5 * 4e5 * zuf**2) + (n_tr * (-zur) + 0.5 * 4e5 * zur**2)
    gravity = m * g * z + 90.0 * g * zuf + 80.0 * g * zur
    energy = kinetic + gas_work(front_gas, xf) + gas_work(rear_gas, xr) + tyre + gravity
    assert np.max(np.abs(energy - energy[0])) < 1e-6 * np.max(kinetic)


def test_lift_off_never_pulls():
    """A 150 mm step down at 15 m/s throws the front wheel off the road: the tyre force is zero
    (not negative) while in the air and positive again after landing."""
    car = HalfCar(**CAR)
    t = np.arange(0.0, 2.0, 1.0 / RATE)
    front = np.where(t > 0.5, -0.15, 0.0)
    rear = np.where(t > 0.5 + car.wheelbase / 15.0, -0.15, 0.0)
    sim = simulate_half_car(car, front, rear, RATE)
    force = sim["tyre_force_front"].ravel()
    assert np.min(force) == 0.0
    assert np.any(force[(t > 0.5) & (t < 0.7)] == 0.0)
    assert force[-1] > 0.0


def test_bad_input():
    with pytest.raises(InputError, match="unsprung"):
        simulate_half_car(
            HalfCar(**{k: v for k, v in CAR.items() if "unsprung" not in k and "tyre" not in k}),
            np.zeros(10),
            np.zeros(10),
            RATE,
        )
    with pytest.raises(InputError, match="road_front is not finite at sample 3"):
        simulate_half_car(HalfCar(**CAR), np.array([0, 0, 0, np.nan, 0.0]), np.zeros(5), RATE)


def test_road_under_wheels_delay_and_envelope():
    """The rear wheel sees the front wheel's road L / v later (exact for a sampled profile when
    L / v is a whole number of samples), and enveloping over 0.3 m attenuates a 1 m wave by
    sinc(0.3) (analytic mean of a sine; the 1 mm sampling gives ~1e-5 of the 10 mm amplitude:
    tolerance 2e-7 m)."""
    px = np.arange(0.0, 60.0 + 1e-9, 0.001)
    pz = 0.01 * np.sin(2 * np.pi * px / 1.0)
    speed, rate, wheelbase = 10.0, 100.0, 2.5  # delay 0.25 s = 25 samples
    t, front, rear = road_under_wheels(px, pz, speed, rate, wheelbase)
    np.testing.assert_allclose(rear[25:], front[:-25], atol=1e-12)
    t_env, front_env, _ = road_under_wheels(px, pz, speed, rate, wheelbase, contact_length=0.3)
    expected = 0.01 * np.sin(2 * np.pi * (0.15 + speed * t_env + wheelbase)) * np.sinc(0.3)
    np.testing.assert_allclose(front_env, expected, atol=2e-7)
    with pytest.raises(InputError, match="shorter than the wheelbase"):
        road_under_wheels(px[:1000], pz[:1000], speed, rate, wheelbase)
