"""The quarter car with the non-linearities that matter for road loads: tyre lift-off, an
asymmetric damper, bump and rebound stops.

The equations are those of [Kaka] eq. 1-2 written with forces:

    m_s y'' = F_s,                       F_s = -k e - F_d(e') + F_bump(-e) - F_rebound(e)
    m_u x'' = -F_s + F_t - W,            F_t = max(0, k_t delta + c_t delta')  while delta > 0

with e = y - x the suspension extension (positive in rebound), delta = W/k_t + u - x the tyre
deflection (W = (m_s + m_u) g the static wheel load) and displacements from the static
equilibrium, so that gravity and the spring preload cancel in the body equation. With lift-off
off, no stops and a symmetric linear damper this is exactly :class:`QuarterCar`.

Integration: classical fixed-step Runge-Kutta 4 (compiled, :mod:`._qc_rk4`) with the road the
straight line between samples, as the linear model's exact discretisation assumes. RK4 rather
than a semi-implicit (symplectic) Euler step because it is 4th order: with the step chosen below
(omega_max h <= 0.05) its phase error on the smooth parts is ~(omega h)^4/120 per radian, ~5e-8,
where semi-implicit Euler (first order; second in the phase of an undamped oscillator,
~(omega h)^2/24) would need some 50 times more steps for the same accuracy. Contact changes and
stop engagement put kinks into the right-hand side, where RK4 locally drops to lower order; the
error there is bounded by the small step. The stiffest part (the tyre, and a stop when
engaged) sets the step; RK4 is stable up to omega h ~ 2.8.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from roadload.errors import InputError
from roadload.signals import Signal
from roadload.vehicle.quarter_car import _inputs
from roadload.vehicle.quarter_car._model import OUTPUT_UNITS, OUTPUTS, QuarterCar
from roadload.vehicle.quarter_car._rk4 import N_CHANNELS, run_rk4

NONLINEAR_OUTPUTS = OUTPUTS + ("tyre_contact_force", "contact")
NONLINEAR_UNITS = OUTPUT_UNITS + ("N", "1")
_STEP_SAFETY = 0.05  # omega_max * h; see the module docstring


@dataclass(frozen=True)
class NonlinearQuarterCar:
    """Quarter car with tyre lift-off, asymmetric damper and bump / rebound stops (SI units).

    Parameters
    ----------
    car : QuarterCar
        Masses, spring, tyre (and the damping coefficient used when no other damper is given).
    compression_damping, rebound_damping : float, optional
        Damper coefficients in compression (e' < 0) and rebound (e' > 0), N s/m; either defaults
        to ``car.damping``.
    damper_velocity, damper_force : sequence of float, optional
        A force-velocity table instead of the coefficients: extension velocity [m/s] increasing,
        force [N] positive in tension (rebound), passing through (0, 0) and passive (F v >= 0);
        linear between points and along the end segments outside.
    bump_stop_clearance : float, optional
        Compression travel from the static position at which the bump stop engages, m (None: none).
    bump_stop_stiffness : float
        Its rate, N/m (> 0 when the stop is given).
    bump_stop_progression : float
        Cubic term k3 of the bump-stop force k pen + k3 pen^3, N/m^3 (>= 0).
    rebound_stop_clearance, rebound_stop_stiffness : float, optional
        The same for the rebound (extension) stop, linear.
    tyre_lift_off : bool
        If True (default) the tyre cannot pull: its total force is max(0, ...) and zero when the
        wheel leaves the road.
    """

    car: QuarterCar
    compression_damping: float | None = None
    rebound_damping: float | None = None
    damper_velocity: tuple[float, ...] | None = None
    damper_force: tuple[float, ...] | None = None
    bump_stop_clearance: float | None = None
    bump_stop_stiffness: float = 0.0
    bump_stop_progression: float = 0.0
    rebound_stop_clearance: float | None = None
    rebound_stop_stiffness: float = 0.0
    tyre_lift_off: bool = True
    _curve_velocity: np.ndarray = field(init=False, repr=False, compare=False)
    _curve_force: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.car, QuarterCar):
            raise InputError(f"car must be a QuarterCar; got {type(self.car).__name__}")
        velocity, force = self._damper_table()
        velocity.setflags(write=False)
        force.setflags(write=False)
        object.__setattr__(self, "_curve_velocity", velocity)
        object.__setattr__(self, "_curve_force", force)
        for stop in ("bump_stop", "rebound_stop"):
            clearance, stiffness = getattr(self, f"{stop}_clearance"), getattr(self, f"{stop}_stiffness")
            if clearance is None:
                if stiffness != 0.0:
                    raise InputError(f"{stop}_stiffness is given but {stop}_clearance is not (m)")
                continue
            clearance = _inputs.check_number(f"{stop}_clearance", clearance, allow_zero=True, unit="m")
            stiffness = _inputs.check_number(f"{stop}_stiffness", stiffness, unit="N/m")
            object.__setattr__(self, f"{stop}_clearance", clearance)
            object.__setattr__(self, f"{stop}_stiffness", stiffness)
        progression = _inputs.check_number(
            "bump_stop_progression", self.bump_stop_progression, allow_zero=True, unit="N/m^3"
        )
        object.__setattr__(self, "bump_stop_progression", progression)
        if not isinstance(self.tyre_lift_off, (bool, np.bool_)):
            raise InputError(f"tyre_lift_off must be True or False; got {self.tyre_lift_off!r}")

    def _damper_table(self) -> tuple[np.ndarray, np.ndarray]:
        given_table = self.damper_velocity is not None or self.damper_force is not None
        given_coefficients = self.compression_damping is not None or self.rebound_damping is not None
        if given_table and given_coefficients:
            raise InputError(
                "give the damper either as coefficients (compression_damping, rebound_damping) "
                "or as a table (damper_velocity, damper_force), not both"
            )
        if not given_table:
            compression = self.car.damping if self.compression_damping is None else self.compression_damping
            rebound = self.car.damping if self.rebound_damping is None else self.rebound_damping
            compression = _inputs.check_number(
                "compression_damping", compression, allow_zero=True, unit="N*s/m"
            )
            rebound = _inputs.check_number("rebound_damping", rebound, allow_zero=True, unit="N*s/m")
            return np.array([-1.0, 0.0, 1.0]), np.array([-compression, 0.0, rebound])
        return _check_table(self.damper_velocity, self.damper_force)

    # ------------------------------------------------------------------ model
    def damper_force_at(self, velocity) -> np.ndarray:
        """Damper force [N, tension positive] at extension velocity ``velocity`` [m/s].

        Parameters
        ----------
        velocity : float or array_like of float
            Extension velocity of the damper, m/s.
        """
        v = np.asarray(velocity, dtype=float)
        table_v, table_f = self._curve_velocity, self._curve_force
        inside = np.interp(v, table_v, table_f)
        low = table_f[0] + (table_f[1] - table_f[0]) / (table_v[1] - table_v[0]) * (v - table_v[0])
        high = table_f[-1] + (table_f[-1] - table_f[-2]) / (table_v[-1] - table_v[-2]) * (v - table_v[-1])
        return np.where(v < table_v[0], low, np.where(v > table_v[-1], high, inside))

    @property
    def static_wheel_load(self) -> float:
        """Static tyre load (m_s + m_u) g, N."""
        return self.car.static_wheel_load

    def dynamic_load_coefficient(self, tyre_force) -> float:
        """std(tyre force) / static wheel load, as :meth:`QuarterCar.dynamic_load_coefficient`.

        Parameters
        ----------
        tyre_force : Signal or array_like of float
            A Signal with a ``tyre_force`` channel (N), or the tyre-force history, N.
        """
        return self.car.dynamic_load_coefficient(tyre_force)

    def _parameters(self) -> np.ndarray:
        car = self.car
        return np.array(
            [
                car.sprung_mass,
                car.unsprung_mass,
                car.spring_stiffness,
                car.tyre_stiffness,
                car.tyre_damping,
                car.static_wheel_load,
                math.inf if self.bump_stop_clearance is None else self.bump_stop_clearance,
                self.bump_stop_stiffness,
                self.bump_stop_progression,
                math.inf if self.rebound_stop_clearance is None else self.rebound_stop_clearance,
                self.rebound_stop_stiffness,
                1.0 if self.tyre_lift_off else 0.0,
            ]
        )

    def max_step(self) -> float:
        """Largest integration step [s] used by default: omega_max h = 0.05.

        omega_max bounds the fastest linear(ised) rate: sqrt of all stiffnesses on the wheel over
        m_u, and the damper's steepest slope plus c_t over m_u. A progressive bump stop stiffens
        with penetration beyond this estimate; pass ``steps_per_sample`` when it is strong.
        """
        car = self.car
        stiffness = (
            car.spring_stiffness + car.tyre_stiffness + self.bump_stop_stiffness + self.rebound_stop_stiffness
        )
        v, f = self._curve_velocity, self._curve_force
        steepest = float(np.max(np.diff(f) / np.diff(v)))
        omega = max(
            math.sqrt(stiffness / car.unsprung_mass),
            (steepest + car.tyre_damping) * (1.0 / car.unsprung_mass + 1.0 / car.sprung_mass),
        )
        return _STEP_SAFETY / omega

    # ------------------------------------------------------------------ time domain
    def simulate(self, road: Signal, initial_state=None, steps_per_sample: int | None = None) -> Signal:
        """Response to a road history (channel ``road_z``, optional ``road_z_dot``; see QuarterCar.simulate).

        Parameters
        ----------
        road : Signal
            Road under the tyre; heights are from the static equilibrium.
        initial_state : array_like of 4, optional
            (body_z, wheel_z, body_velocity, wheel_velocity) at the first sample; default static
            equilibrium on the first road sample.
        steps_per_sample : int, optional
            RK4 steps per road sample; default the fewest that keep the step <= :meth:`max_step`.

        Returns
        -------
        Signal
            The linear model's channels plus ``tyre_contact_force`` [N] (total, >= 0 with lift-off)
            and ``contact`` (1 while the tyre touches the road, else 0).
        """
        z, zd, dt = _inputs.road_arrays(road)
        x0 = self.car._initial_state(initial_state, z[0])
        steps = self._steps_per_sample(steps_per_sample, dt)
        out = np.empty((z.size, N_CHANNELS))
        curve_v, curve_f = self._curve_velocity.copy(), self._curve_force.copy()
        run_rk4(z, zd, dt, steps, x0, self._parameters(), curve_v, curve_f, out)
        return Signal(out, road.rate, NONLINEAR_OUTPUTS, NONLINEAR_UNITS, road.t0)

    def _steps_per_sample(self, steps_per_sample, dt: float) -> int:
        if steps_per_sample is None:
            return max(1, math.ceil(dt / self.max_step()))
        whole = isinstance(steps_per_sample, (int, np.integer)) and not isinstance(steps_per_sample, bool)
        if not whole or steps_per_sample < 1:
            raise InputError(f"steps_per_sample must be a whole number >= 1; got {steps_per_sample!r}")
        return int(steps_per_sample)

    def step_response(
        self, height: float, duration: float, rate: float, steps_per_sample: int | None = None
    ) -> Signal:
        """Response to a road step of ``height`` [m] at t = 0 from rest (see QuarterCar.step_response).

        Parameters
        ----------
        height : float
            Height of the road step, m.
        duration : float
            Length of the response, s.
        rate : float
            Sample rate, Hz.
        steps_per_sample : int, optional
            RK4 steps per sample; default the fewest that keep the step <= :meth:`max_step`.
        """
        road = _inputs.step_road(height, duration, rate)
        x0 = np.array([0.0, 0.0, 0.0, self.car.tyre_damping * float(height) / self.car.unsprung_mass])
        out = self.simulate(road, initial_state=x0, steps_per_sample=steps_per_sample)
        return out.merge(road.select(["road_z"]))

    def obstacle_response(
        self,
        speed: float,
        rate: float,
        *,
        height: float | None = None,
        length: float | None = None,
        profile=None,
        duration: float | None = None,
        lead_in: float = 0.0,
        steps_per_sample: int | None = None,
    ) -> Signal:
        """Response to a half-sine bump or a ``profile(x)`` (see :meth:`QuarterCar.obstacle_response`).

        Parameters
        ----------
        speed : float
            Constant forward speed, m/s (> 0).
        rate : float
            Sample rate, Hz.
        height : float, optional
            Height of the half-sine bump, m (with ``length``).
        length : float, optional
            Length of the bump along the road, m (with ``height``).
        profile : callable, optional
            ``z = profile(x)``: road height (m) at distance x (m) from the start of the obstacle, in place of
            the bump.
        duration : float, optional
            Length of the response, s; default the crossing plus 2 s.
        lead_in : float
            Distance driven before the obstacle, m (>= 0).
        steps_per_sample : int, optional
            RK4 steps per sample; default the fewest that keep the step <= :meth:`max_step`.
        """
        road = _inputs.obstacle_road(
            speed, rate, height=height, length=length, profile=profile, duration=duration, lead_in=lead_in
        )
        return self.simulate(road, steps_per_sample=steps_per_sample).merge(road.select(["road_z"]))


def _check_table(velocity, force) -> tuple[np.ndarray, np.ndarray]:
    if velocity is None or force is None:
        raise InputError("a damper table needs both damper_velocity (m/s) and damper_force (N)")
    v = np.asarray(velocity, dtype=float).reshape(-1)
    f = np.asarray(force, dtype=float).reshape(-1)
    if v.shape != f.shape or v.size < 2:
        raise InputError(f"damper_velocity and damper_force need one length >= 2; got {v.size} and {f.size}")
    if not (np.all(np.isfinite(v)) and np.all(np.isfinite(f))):
        raise InputError("damper_velocity and damper_force must be finite")
    bad = np.flatnonzero(np.diff(v) <= 0)
    if bad.size:
        raise InputError(
            f"damper_velocity must increase strictly; point {bad[0] + 1} ({v[bad[0] + 1]:g} m/s) does not"
        )
    active = np.flatnonzero(f * v < 0)
    if active.size:
        i = active[0]
        raise InputError(
            f"damper table point {i} ({v[i]:g} m/s, {f[i]:g} N) is not passive: "
            "force must have the sign of the velocity (tension in rebound)"
        )
    at_zero = float(np.interp(0.0, v, f)) if v[0] <= 0.0 <= v[-1] else None
    if at_zero is None or abs(at_zero) > 1e-9 * max(np.abs(f).max(), 1.0):
        raise InputError(
            "the damper table must span velocity 0 and give force 0 there "
            "(a force at rest would shift the static equilibrium)"
        )
    return v, f
