"""[Kaka]'s suspension rig: a pneumatic cylinder load in place of the vehicle weight, and the damping share.

[Kaka] loads a wheel suspension with a double-acting cylinder
(DNU-100-300, bore D = 100 mm) instead of the body weight: eq. 6 F_k = pi/4 D^2 P_2, eq. 8
F_p2 = 0.9 F_k = k2 y + c y' (0.9 the cylinder efficiency, so 707 N per bar), eq. 9
y' = (F_p2 - k2 y) / c. Eq. 14-15 chain the actuator force into the quarter car; the force acts
on the body, so the consistent transfer functions are those of a force on the sprung mass,
:func:`body_force_response` (eq. 15 as printed multiplies the force by the road transfer function
X/U of eq. 5, which gives newtons, not metres), and in the time domain :func:`rig_simulate` and
:func:`rig_step_response`. Eq. 16-17: the damper force c (x' - y') as a share
of the static load.
"""

from __future__ import annotations

import numpy as np

from roadload.errors import InputError
from roadload.signals import Signal, _units
from roadload.vehicle.quarter_car import _inputs
from roadload.vehicle.quarter_car._discrete import causal_foh, run_four_states

FORCE_CHANNEL = "body_force"


def rig_actuator_force(bore_diameter: float, pressure, efficiency: float = 0.9, rod_diameter: float = 0.0):
    """Effective cylinder thrust F = eta pi/4 (D^2 - d^2) P (Kaka, eq. 6 and 8), N.

    Parameters
    ----------
    bore_diameter : float
        Piston diameter D, m ([Kaka]: 0.100 m).
    pressure : float or array_like
        Working (gauge) pressure P_2, Pa (1 bar = 1e5 Pa), >= 0.
    efficiency : float
        Thrust efficiency eta in (0, 1], default 0.9 ([Kaka] eq. 8).
    rod_diameter : float
        Piston-rod diameter d, m, for the retracting (annulus) side; 0 (default) for the piston
        side the paper uses.
    """
    bore = _inputs.check_number("bore_diameter", bore_diameter, unit="m")
    rod = _inputs.check_number("rod_diameter", rod_diameter, allow_zero=True, unit="m")
    eta = _inputs.check_number("efficiency", efficiency)
    if eta > 1.0:
        raise InputError(f"efficiency must be in (0, 1]; got {eta:g}")
    if rod >= bore:
        raise InputError(f"rod_diameter ({rod:g} m) must be smaller than bore_diameter ({bore:g} m)")
    p = np.asarray(pressure, dtype=float)
    if not np.all(np.isfinite(p)) or np.any(p < 0):
        raise InputError("pressure must be finite and >= 0 Pa (1 bar = 1e5 Pa)")
    force = eta * np.pi / 4.0 * (bore**2 - rod**2) * p
    return float(force) if force.ndim == 0 else force


def rig_body_velocity(force, spring_stiffness: float, damping: float, deflection):
    """Compression velocity of the loaded spring-damper, y' = (F - k2 y) / c (Kaka, eq. 9), m/s.

    Parameters
    ----------
    force : float or array_like of float
        Force F on the spring-damper, N (a value or a history).
    spring_stiffness : float
        Spring rate k2, N/m (> 0).
    damping : float
        Damper coefficient c, N s/m (> 0).
    deflection : float or array_like of float
        Spring compression y, m, of the same shape as ``force`` (or broadcastable).
    """
    k2 = _inputs.check_number("spring_stiffness", spring_stiffness, unit="N/m")
    c = _inputs.check_number("damping", damping, unit="N*s/m")
    return (np.asarray(force, dtype=float) - k2 * np.asarray(deflection, dtype=float)) / c


def rig_deflection(force: float, spring_stiffness: float, damping: float, time):
    """Compression y(t) of the spring-damper under a constant force applied at t = 0, m.

    The solution of [Kaka] eq. 9 with y(0) = 0: y = F/k2 (1 - exp(-k2 t / c)), the first-order
    lag with time constant c/k2 that eq. 8 describes (the masses are left out, as in [Kaka]).

    Parameters
    ----------
    force : float
        Constant force F, N, applied at t = 0.
    spring_stiffness : float
        Spring rate k2, N/m (> 0).
    damping : float
        Damper coefficient c, N s/m (> 0).
    time : float or array_like of float
        Times since the force was applied, s (>= 0).
    """
    k2 = _inputs.check_number("spring_stiffness", spring_stiffness, unit="N/m")
    c = _inputs.check_number("damping", damping, unit="N*s/m")
    t = np.asarray(time, dtype=float)
    if not np.all(np.isfinite(t)) or np.any(t < 0):
        raise InputError("time must be finite and >= 0 s")
    return float(force) / k2 * -np.expm1(-k2 * t / c)


def damping_share(damping: float, wheel_velocity, body_velocity, static_load: float):
    """Damper force as a fraction of the static load, c (x' - y') / F_Dv (Kaka, eq. 16-17).

    ``wheel_velocity`` x' and ``body_velocity`` y' in m/s (scalars or time histories),
    ``static_load`` F_Dv in N (e.g. :attr:`QuarterCar.static_wheel_load`). Returns a fraction
    ([Kaka]: 1000 N s/m * 1.496 m/s / 5660 N = 0.2643, printed as 26.43 %).

    Parameters
    ----------
    damping : float
        Damper coefficient c, N s/m (>= 0).
    wheel_velocity : float or array_like of float
        Wheel velocity x', m/s.
    body_velocity : float or array_like of float
        Body velocity y', m/s, of the same shape as ``wheel_velocity``.
    static_load : float
        Static wheel load F_Dv, N (> 0).
    """
    c = _inputs.check_number("damping", damping, allow_zero=True, unit="N*s/m")
    load = _inputs.check_number("static_load", static_load, unit="N")
    relative = np.asarray(wheel_velocity, dtype=float) - np.asarray(body_velocity, dtype=float)
    if not np.all(np.isfinite(relative)):
        raise InputError("wheel_velocity and body_velocity must be finite (m/s)")
    share = c * relative / load
    return float(share) if share.ndim == 0 else share


def body_force_response(car, frequency) -> dict[str, np.ndarray]:
    """Responses of ``car`` (a QuarterCar) to a unit downward force on the body, road held still.

    The rig of [Kaka] eq. 14-15 with the actuator force in the place of the weight: from eq. 1-2
    with a force -F on m2 and u = 0, Y/F = -(m1 s^2 + (c + c_t) s + k1 + k2) / Delta and
    X/F = -(c s + k2) / Delta, Delta the denominator of eq. 5. Keys ``'body'``, ``'wheel'``,
    ``'travel'`` [m/N] and ``'tyre_force'`` = -(k1 + c_t s) X/F [N/N]: a static force F ends up
    whole on the road, with the body down by F (1/k1 + 1/k2).

    Parameters
    ----------
    car : QuarterCar
        The quarter car on the rig.
    frequency : float or array_like of float
        Frequencies, Hz (>= 0, at least one).
    """
    f = np.asarray(frequency, dtype=float)
    if f.size == 0 or not np.all(np.isfinite(f)) or np.any(f < 0):
        raise InputError("frequency must be finite values >= 0 Hz (at least one)")
    s = 2j * np.pi * f
    m1, m2, k1, k2 = car.unsprung_mass, car.sprung_mass, car.tyre_stiffness, car.spring_stiffness
    c, ct = car.damping, car.tyre_damping
    wheel_row = m1 * s**2 + (c + ct) * s + k1 + k2
    delta = wheel_row * (m2 * s**2 + c * s + k2) - (c * s + k2) ** 2
    body = -wheel_row / delta
    wheel = -(c * s + k2) / delta
    return {"body": body, "wheel": wheel, "travel": body - wheel, "tyre_force": -(k1 + ct * s) * wheel}


def rig_simulate(car, force: Signal, initial_state=None) -> Signal:
    """Response of ``car`` (a QuarterCar) on the rig: a force on the body, the road held still.

    ``force`` has a channel ``body_force`` (any force unit), the actuator force pushing the body
    down as the weight it replaces does (Kaka, eq. 7-8, 14). It is held linearly between
    samples and the recursion is exact, as in :meth:`QuarterCar.simulate`. ``initial_state``
    (4 values, STATES order) defaults to rest at the unloaded static position. The outputs are
    those of :meth:`QuarterCar.simulate`, with ``tyre_force`` = -k1 x - c_t x' the load the
    actuator adds on the road (load cell of the paper's rig, compression positive).

    Parameters
    ----------
    car : QuarterCar
        The quarter car on the rig.
    force : Signal
        With a channel ``body_force`` in a force unit: the actuator force on the body, downward positive.
    initial_state : array_like of float, optional
        ``(body_z, wheel_z, body_velocity, wheel_velocity)`` at the first sample, m and m/s; default rest
        at the unloaded static position.
    """
    from roadload.vehicle.quarter_car._model import OUTPUT_UNITS, OUTPUTS  # here: quarter_car imports this module

    if not isinstance(force, Signal) or FORCE_CHANNEL not in force:
        raise InputError(f"the rig input must be a Signal with a '{FORCE_CHANNEL}' channel "
                         "(N, downward positive)")
    unit = force.unit(FORCE_CHANNEL)
    where = f"rig channel '{FORCE_CHANNEL}'"
    if _units.dimension(unit, where) != "force":
        raise InputError(f"{where} is in '{unit}'; a force unit (N, kN, ...) is needed")
    f = np.ascontiguousarray(force[FORCE_CHANNEL], dtype=float) * _units.factor(unit, where)
    a, _, _, c_out, _, _ = car._continuous()
    b = np.array([0.0, 0.0, -1.0 / car.sprung_mass, 0.0])
    d = np.zeros(c_out.shape[0])
    d[6] = -1.0 / car.sprung_mass  # body_acceleration
    ad, bd, cd, dd, gamma1 = causal_foh(a, b[:, None], c_out, d[:, None], force.dt)
    x0 = np.zeros(4) if initial_state is None else car._initial_state(initial_state, 0.0)
    y = np.empty((f.size, c_out.shape[0]))
    run_four_states(ad, bd, cd, dd, f[:, None], x0 - gamma1[:, 0] * f[0], y)
    return Signal(y, force.rate, OUTPUTS, OUTPUT_UNITS, force.t0)


def rig_step_response(car, force: float, duration: float, rate: float) -> Signal:
    """Rig response to an actuator force ``force`` [N] switched on at t = 0 (e.g. from
    :func:`rig_actuator_force`), from rest; the outputs plus the ``body_force`` channel.

    Parameters
    ----------
    car : QuarterCar
        The quarter car on the rig.
    force : float
        Actuator force switched on at t = 0, N (downward positive).
    duration : float
        Length of the response, s.
    rate : float
        Sample rate of the response, Hz.
    """
    force = float(force)
    if not np.isfinite(force):
        raise InputError(f"force must be a finite number of N; got {force!r}")
    n = _inputs.sample_count(duration, rate)
    load = Signal(np.full(n, force), rate, (FORCE_CHANNEL,), ("N",))
    return rig_simulate(car, load).merge(load)
