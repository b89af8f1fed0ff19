"""Time-domain half car with nonlinear elements: gas springs and tyres that lift off.

The 4-DOF :class:`~roadload.vehicle.HalfCar` (bounce, pitch, two axle masses) driven by
the road heights under the front and rear wheels, integrated with a fixed-step classical
Runge-Kutta scheme (compiled). Unlike the linear model, forces are total forces with gravity:

* suspension: N + k x (linear) or the gas spring F(x) of [Rehnberg2008] eq. 4 (``GasSpring``), with x
  the compression from the static position, plus c x';
* tyre: N_t + k_t d + c_t d' for the tyre compression d from its static value, but never a
  pulling force: the wheel lifts off when that sum would be negative
  (:func:`roadload.tyre.vertical_force` with the static preload).

At rest on a flat road every force balances gravity, so all outputs start at zero. Coordinates
as in the half car (z up at the centre of gravity, pitch positive nose down, deviations from
the static position).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from roadload.errors import InputError, SolverError
from roadload.signals import Signal
from roadload.tyre._vertical import contact_height
from roadload.vehicle._gas_spring import GasSpring
from roadload.vehicle._half_car import HalfCar

__all__ = ["simulate_half_car", "road_under_wheels", "GRAVITY"]

GRAVITY = 9.81

_OUTPUTS = (
    ("z", "m"),
    ("pitch", "rad"),
    ("z_unsprung_front", "m"),
    ("z_unsprung_rear", "m"),
    ("z_front", "m"),
    ("z_rear", "m"),
    ("suspension_force_front", "N"),
    ("suspension_force_rear", "N"),
    ("tyre_force_front", "N"),
    ("tyre_force_rear", "N"),
    ("acceleration_z", "m/s^2"),
    ("z_rate", "m/s"),
    ("pitch_rate", "rad/s"),
    ("z_unsprung_front_rate", "m/s"),
    ("z_unsprung_rear_rate", "m/s"),
)


@njit(cache=True)
def _spring_force(x, kind, k, static, area, p0, v0, kappa):
    if kind == 0:
        return static + k * x
    return p0 * area * (v0 / (v0 - area * x)) ** kappa


@njit(cache=True)
def _derivatives(state, w, wd, par, spring_par, out):
    """Accelerations of [z, theta, zuf, zur] from the state [q, q'], road w and rate wd."""
    m, iyy, a, b, muf, mur = par[0], par[1], par[2], par[3], par[4], par[5]
    cf, cr, ktf, ktr, ctf, ctr = par[6], par[7], par[8], par[9], par[10], par[11]
    ntf, ntr, g = par[12], par[13], par[14]
    z, th, zuf, zur = state[0], state[1], state[2], state[3]
    zd, thd, zufd, zurd = state[4], state[5], state[6], state[7]
    # suspension compression (positive when the body comes down onto the axle)
    xf = zuf - (z - a * th)
    xr = zur - (z + b * th)
    xfd = zufd - (zd - a * thd)
    xrd = zurd - (zd + b * thd)
    fs_f = (
        _spring_force(
            xf,
            spring_par[0, 0],
            spring_par[0, 1],
            spring_par[0, 2],
            spring_par[0, 3],
            spring_par[0, 4],
            spring_par[0, 5],
            spring_par[0, 6],
        )
        + cf * xfd
    )
    fs_r = (
        _spring_force(
            xr,
            spring_par[1, 0],
            spring_par[1, 1],
            spring_par[1, 2],
            spring_par[1, 3],
            spring_par[1, 4],
            spring_par[1, 5],
            spring_par[1, 6],
        )
        + cr * xrd
    )
    # tyre compression from its static value; lift-off: no pulling force
    ft_f = ntf + ktf * (w[0] - zuf) + ctf * (wd[0] - zufd)
    ft_r = ntr + ktr * (w[1] - zur) + ctr * (wd[1] - zurd)
    ft_f = ft_f if ft_f > 0.0 else 0.0
    ft_r = ft_r if ft_r > 0.0 else 0.0
    out[0] = (fs_f + fs_r) / m - g
    out[1] = (-a * fs_f + b * fs_r) / iyy
    out[2] = (ft_f - fs_f) / muf - g
    out[3] = (ft_r - fs_r) / mur - g
    return fs_f, fs_r, ft_f, ft_r


@njit(cache=True)
def _integrate(road, road_rate, dt, par, spring_par, initial, result):
    n = road.shape[0]
    if result.shape[0] != n or result.shape[1] != 15:
        raise ValueError("result must be (n, 15)")  # numba does not check bounds
    state = initial.copy()
    k1 = np.empty(8)
    k2 = np.empty(8)
    k3 = np.empty(8)
    k4 = np.empty(8)
    acc = np.empty(4)
    tmp = np.empty(8)
    w_mid = np.empty(2)
    wd_mid = np.empty(2)
    a, b = par[2], par[3]
    for i in range(n):
        fs_f, fs_r, ft_f, ft_r = _derivatives(state, road[i], road_rate[i], par, spring_par, acc)
        result[i, 0] = state[0]
        result[i, 1] = state[1]
        result[i, 2] = state[2]
        result[i, 3] = state[3]
        result[i, 4] = state[0] - a * state[1]
        result[i, 5] = state[0] + b * state[1]
        result[i, 6] = fs_f
        result[i, 7] = fs_r
        result[i, 8] = ft_f
        result[i, 9] = ft_r
        result[i, 10] = acc[0] + par[14]
        for j in range(4):
            result[i, 11 + j] = state[4 + j]
        if i == n - 1:
            break
        for j in range(2):
            w_mid[j] = 0.5 * (road[i, j] + road[i + 1, j])
            wd_mid[j] = 0.5 * (road_rate[i, j] + road_rate[i + 1, j])
        for j in range(4):
            k1[j] = state[4 + j]
            k1[4 + j] = acc[j]
        for j in range(8):
            tmp[j] = state[j] + 0.5 * dt * k1[j]
        _derivatives(tmp, w_mid, wd_mid, par, spring_par, acc)
        for j in range(4):
            k2[j] = tmp[4 + j]
            k2[4 + j] = acc[j]
        for j in range(8):
            tmp[j] = state[j] + 0.5 * dt * k2[j]
        _derivatives(tmp, w_mid, wd_mid, par, spring_par, acc)
        for j in range(4):
            k3[j] = tmp[4 + j]
            k3[4 + j] = acc[j]
        for j in range(8):
            tmp[j] = state[j] + dt * k3[j]
        _derivatives(tmp, road[i + 1], road_rate[i + 1], par, spring_par, acc)
        for j in range(4):
            k4[j] = tmp[4 + j]
            k4[4 + j] = acc[j]
        for j in range(8):
            state[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])


def road_under_wheels(
    profile_x,
    profile_z,
    speed: float,
    rate: float,
    wheelbase: float,
    *,
    contact_length: float = 0.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Road heights under the front and the rear wheel driving over a profile at constant speed.

    The rear wheel starts at the profile start plus half the contact length, the front wheel a
    wheelbase ahead; the run ends when the front wheel's contact window reaches the profile end.
    With ``contact_length`` > 0 the heights are the enveloped (contact-length averaged) profile
    of :func:`roadload.tyre.contact_height`.

    Parameters
    ----------
    profile_x : array_like of float
        Positions along the road, m, shape ``(m,)``, increasing.
    profile_z : array_like of float
        Road heights at ``profile_x``, m, shape ``(m,)``.
    speed : float
        Constant driving speed, m/s (> 0).
    rate : float
        Sample rate of the result, Hz (> 0).
    wheelbase : float
        Distance from the rear to the front wheel, m (> 0).
    contact_length : float
        Tyre contact length over which the profile is averaged, m; 0 (default) follows the profile at
        a point.

    Returns
    -------
    time, front, rear : arrays (n,)
        Time (s) at ``rate`` and the two road heights (m).
    """
    if not (np.isfinite(speed) and speed > 0.0 and np.isfinite(rate) and rate > 0.0 and wheelbase > 0.0):
        raise InputError("road_under_wheels: speed, rate and wheelbase must be > 0")
    x = np.asarray(profile_x, dtype=np.float64)
    half = 0.5 * contact_length
    start = x[0] + half
    length = x[-1] - half - start - wheelbase
    if not length > 0.0:
        raise InputError(
            f"road_under_wheels: the profile ({x[-1] - x[0]:.3f} m) is shorter than the wheelbase plus the "
            f"contact length ({wheelbase + contact_length:.3f} m)"
        )
    time = np.arange(0.0, length / speed, 1.0 / rate)
    rear_x = start + speed * time
    method = "envelope" if contact_length > 0.0 else "point"
    front = contact_height(x, profile_z, rear_x + wheelbase, method=method, contact_length=contact_length)
    rear = contact_height(x, profile_z, rear_x, method=method, contact_length=contact_length)
    return time, front, rear


def _spring_row(name: str, spring: GasSpring | None, stiffness: float, static: float) -> list[float]:
    if spring is None:
        return [0.0, stiffness, static, 0.0, 0.0, 0.0, 0.0]
    if abs(spring.static_force - static) > 1e-3 * static:
        raise InputError(
            f"simulate_half_car: {name} gas spring carries {spring.static_force:.6g} N at its static "
            f"position, the car puts {static:.6g} N on it; use GasSpring.at_load({static:.6g})"
        )
    return [
        1.0,
        0.0,
        static,
        spring.piston_area,
        spring.static_pressure,
        spring.static_volume,
        spring.polytropic_exponent,
    ]


def simulate_half_car(
    car: HalfCar,
    road_front,
    road_rear,
    rate: float,
    *,
    front_spring: GasSpring | None = None,
    rear_spring: GasSpring | None = None,
    initial_state=None,
    gravity: float = GRAVITY,
) -> Signal:
    """Integrate the nonlinear half car over the road heights under the wheels.

    Parameters
    ----------
    car : HalfCar
        With unsprung masses and tyres; its springs are used unless a gas spring is given.
    road_front, road_rear : array (n,)
        Road height under the front and the rear wheel (m) at ``rate`` (the rear is usually
        the front delayed by wheelbase / speed).
    rate : float
        Sample rate (Hz); the integration step is 1 / rate (RK4).
    front_spring, rear_spring : GasSpring, optional
        Gas springs replacing the linear suspension springs; their static force must equal the
        static axle load (m g b / L front, m g a / L rear).
    initial_state : array (8,), optional
        [q, q'] at t = 0 in deviations from the static position; default at rest.
    gravity : float
        g (m/s^2).

    Returns
    -------
    Signal
        Channels z, pitch, z_unsprung_front, z_unsprung_rear, z_front, z_rear (body over the
        axles), suspension and tyre forces (total, N), the body heave acceleration (without
        gravity) and the rates z_rate, pitch_rate, z_unsprung_front_rate, z_unsprung_rear_rate.
    """
    if not car.with_unsprung:
        raise InputError("simulate_half_car: the car needs unsprung masses and tyres (lift-off is modelled)")
    if not (np.isfinite(rate) and rate > 0.0):
        raise InputError(f"simulate_half_car: rate must be > 0 Hz, got {rate!r}")
    front = np.asarray(road_front, dtype=np.float64)
    rear = np.asarray(road_rear, dtype=np.float64)
    if front.ndim != 1 or front.shape != rear.shape or front.size < 2:
        raise InputError(
            "simulate_half_car: road_front and road_rear must be 1-D arrays of equal length >= 2"
        )
    for name, arr in (("road_front", front), ("road_rear", rear)):
        if not np.all(np.isfinite(arr)):
            bad = int(np.flatnonzero(~np.isfinite(arr))[0])
            raise InputError(f"simulate_half_car: {name} is not finite at sample {bad}")
    dt = 1.0 / rate
    road = np.column_stack([front, rear])
    road_rate = np.gradient(road, dt, axis=0)
    m, a, b = car.sprung_mass, car.cg_to_front, car.cg_to_rear
    n_front, n_rear = m * gravity * b / car.wheelbase, m * gravity * a / car.wheelbase
    par = np.array(
        [
            m,
            car.pitch_inertia,
            a,
            b,
            car.front_unsprung_mass,
            car.rear_unsprung_mass,
            car.front_damping,
            car.rear_damping,
            car.front_tyre_stiffness,
            car.rear_tyre_stiffness,
            car.front_tyre_damping,
            car.rear_tyre_damping,
            n_front + car.front_unsprung_mass * gravity,
            n_rear + car.rear_unsprung_mass * gravity,
            gravity,
        ]
    )
    spring_par = np.array(
        [
            _spring_row("front", front_spring, car.front_stiffness, n_front),
            _spring_row("rear", rear_spring, car.rear_stiffness, n_rear),
        ]
    )
    initial = np.zeros(8) if initial_state is None else np.asarray(initial_state, dtype=np.float64)
    if initial.shape != (8,) or not np.all(np.isfinite(initial)):
        raise InputError("simulate_half_car: initial_state must be 8 finite numbers [q, q']")
    result = np.empty((front.size, len(_OUTPUTS)))
    _integrate(road, road_rate, dt, par, spring_par, initial, result)
    if not np.all(np.isfinite(result)):
        raise SolverError(
            "simulate_half_car: the solution diverged (a gas spring bottomed out or the step is too large)"
        )
    return Signal(result, rate, names=[n for n, _ in _OUTPUTS], units=[u for _, u in _OUTPUTS])
