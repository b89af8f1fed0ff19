"""The driver of the full car: a speed controller (drive and brake torque) and steering inputs.

Each is a small digital controller: :meth:`update` is called at its own rate (``rate``, Hz; 100 Hz by
default) with what it measures, and its output is held until the next call (a zero-order hold: the
engine's :meth:`roadload.mbs.TimeLoop.advance` runs the block of steps between two calls with that input).
100 Hz rather than every step: one ``advance`` call costs about 0.2 ms of overhead besides its steps
(measured on a corner at 1 kHz: 0.28 ms per one-step call against 0.09 ms per step in blocks of ten or
more), and a driver's bandwidth is a few hertz.

Speed (:class:`SpeedController`): the longitudinal force ``F = m (a_ref + kp e + ki int e)`` with
``e = v_ref - v`` (PI plus the profile's acceleration as feed-forward: the point mass ``m v' = F - F_r``
then follows a speed ramp with zero error and, against any constant resistance F_r, holds a speed with
zero steady-state error), saturated at the drive and brake torque limits with conditional integration
(the integral is frozen while the output saturates in the direction the error pushes: anti-windup). The
total wheel torque ``F R`` is split per axle (drive and brake each by their own front share) and
equally between the two wheels of an axle.

Steering (road-wheel angle, rad, positive to the left as ISO 8855's yaw): :class:`StepSteer` (a ramp to
a constant angle, ISO 7401), :class:`SineSteer` and :class:`ConstantRadius`: Ackermann feed-forward
``delta = (L + K v^2) / R`` (K the understeer gradient, rad per m/s^2; Gillespie, Fundamentals of Vehicle
Dynamics, eq. 6-17) plus a PI feedback on the yaw-rate error ``v / R - r``, so the car holds the radius
without knowing K exactly.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from roadload.errors import InputError

#: corner names of the car (front/rear, left/right)
CORNERS = ("fl", "fr", "rl", "rr")


def _positive(value: float, name: str, unit: str) -> float:
    if not (np.isfinite(value) and value > 0):
        raise InputError(f"{name} must be a positive number of {unit}; got {value}")
    return float(value)


def _share(value: float, name: str) -> float:
    if not (np.isfinite(value) and 0.0 <= value <= 1.0):
        raise InputError(f"{name} must be a share between 0 and 1; got {value}")
    return float(value)


def _interp_at(x: float, xs: np.ndarray, ys: np.ndarray) -> float:
    """``np.interp`` of a table at one point, a one-knot table (a constant: interp gives its value
    everywhere) without interp's call (a driver reads its tables at every update)."""
    if xs.size == 1:
        return float(ys[0])
    return float(np.interp(x, xs, ys))


@dataclass(frozen=True)
class SpeedProfile:
    """A target speed, piecewise linear in time, held beyond its ends.

    Attributes
    ----------
    times : numpy.ndarray
        Knot times, s, increasing.
    speeds : numpy.ndarray
        Target speeds at the knots, m/s (>= 0).
    """

    times: np.ndarray
    speeds: np.ndarray

    def __post_init__(self) -> None:
        t = np.atleast_1d(np.asarray(self.times, dtype=float))
        v = np.atleast_1d(np.asarray(self.speeds, dtype=float))
        if t.shape != v.shape or t.ndim != 1 or t.size < 1:
            raise InputError(f"a speed profile needs as many times as speeds; got {t.shape} and {v.shape}")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v)) and np.all(v >= 0)):
            raise InputError("a speed profile's times and speeds must be finite, the speeds >= 0 m/s")
        if np.any(np.diff(t) <= 0):
            raise InputError("a speed profile's times must increase strictly")
        object.__setattr__(self, "times", t)
        object.__setattr__(self, "speeds", v)

    @classmethod
    def constant(cls, speed: float) -> SpeedProfile:
        """A constant target speed.

        Parameters
        ----------
        speed : float
            m/s.

        Returns
        -------
        SpeedProfile
            The profile.
        """
        return cls(np.array([0.0]), np.array([float(speed)]))

    @classmethod
    def braking(cls, speed: float, deceleration: float, start: float, final_speed: float = 0.0) -> SpeedProfile:
        """Constant speed, then a constant deceleration from ``start`` down to ``final_speed``.

        Parameters
        ----------
        speed : float
            Speed before the braking, m/s.
        deceleration : float
            Deceleration, m/s^2 (> 0).
        start : float
            Time the braking begins, s.
        final_speed : float
            Speed the braking ends at, m/s (below ``speed``).

        Returns
        -------
        SpeedProfile
            The profile.
        """
        _positive(deceleration, "deceleration", "m/s^2")
        if not 0.0 <= final_speed < speed:
            raise InputError(f"final_speed must be in [0, speed={speed}) m/s; got {final_speed}")
        return cls(np.array([start, start + (speed - final_speed) / deceleration]),
                   np.array([float(speed), float(final_speed)]))

    def speed(self, t: float) -> float:
        """Target speed at time ``t`` (s), m/s.

        Parameters
        ----------
        t : float
            Time, s.

        Returns
        -------
        float
            Target speed, m/s.
        """
        return _interp_at(t, self.times, self.speeds)

    def acceleration(self, t: float) -> float:
        """Slope of the target at time ``t`` (s), m/s^2 (the feed-forward; 0 outside the knots).

        Parameters
        ----------
        t : float
            Time, s.

        Returns
        -------
        float
            Target acceleration, m/s^2.
        """
        if self.times.size == 1:
            return 0.0
        k = int(np.searchsorted(self.times, t, side="right")) - 1
        if k < 0 or k >= self.times.size - 1:
            return 0.0
        return float((self.speeds[k + 1] - self.speeds[k]) / (self.times[k + 1] - self.times[k]))


@dataclass
class SpeedController:
    """PI speed controller with acceleration feed-forward, torque limits and anti-windup.

    Parameters
    ----------
    profile : SpeedProfile
        The target speed.
    mass : float
        Mass the controller accelerates (the whole car), kg.
    wheel_radius : float
        Rolling radius that turns force into wheel torque, m.
    kp : float
        Proportional gain on the speed error, 1/s (the P-only closed loop's time constant is 1 / kp).
    ki : float
        Integral gain, 1/s^2.
    max_drive_torque : float
        Largest total drive torque at the wheels, N m.
    max_brake_torque : float
        Largest total brake torque at the wheels, N m.
    drive_front : float
        Front axle's share of the drive torque (0: rear-wheel drive, 1: front-wheel drive).
    brake_front : float
        Front axle's share of the brake torque.
    rate : float
        Update rate, Hz.
    anti_windup : bool
        Freeze the integral while the output saturates (on by default).

    Attributes
    ----------
    integral : float
        The integrated speed error, m.
    torque : float
        The last total wheel torque, N m (positive drives).
    saturated : bool
        Whether the last output was at a limit.
    """

    profile: SpeedProfile
    mass: float
    wheel_radius: float
    kp: float = 2.0
    ki: float = 1.0
    max_drive_torque: float = 4000.0
    max_brake_torque: float = 10000.0
    drive_front: float = 0.0
    brake_front: float = 0.7
    rate: float = 100.0
    anti_windup: bool = True
    integral: float = field(default=0.0, init=False)
    torque: float = field(default=0.0, init=False)
    saturated: bool = field(default=False, init=False)

    def __post_init__(self) -> None:
        _positive(self.mass, "mass", "kg")
        _positive(self.wheel_radius, "wheel_radius", "m")
        _positive(self.rate, "rate", "Hz")
        _positive(self.max_drive_torque, "max_drive_torque", "N m")
        _positive(self.max_brake_torque, "max_brake_torque", "N m")
        for value, name in ((self.kp, "kp"), (self.ki, "ki")):
            if not (np.isfinite(value) and value >= 0):
                raise InputError(f"speed controller gain {name} must be a number >= 0; got {value}")
        _share(self.drive_front, "drive_front")
        _share(self.brake_front, "brake_front")

    def update(self, t: float, speed: float) -> float:
        """The total wheel torque for the next period from the speed measured at ``t``.

        Parameters
        ----------
        t : float
            Time, s.
        speed : float
            Measured forward speed, m/s.

        Returns
        -------
        float
            Total wheel torque, N m (positive drives, negative brakes).
        """
        error = self.profile.speed(t) - speed
        force = self.mass * (self.profile.acceleration(t) + self.kp * error + self.ki * self.integral)
        wanted = force * self.wheel_radius
        torque = min(max(wanted, -self.max_brake_torque), self.max_drive_torque)
        self.saturated = torque != wanted
        # conditional integration: no integration while saturated in the direction the error pushes
        if not (self.anti_windup and self.saturated and np.sign(error) == np.sign(wanted - torque)):
            self.integral += error / self.rate
        self.torque = torque
        return torque

    def corner_torques(self, torque: float | None = None) -> dict[str, float]:
        """The total wheel torque split per axle and equally per wheel.

        Parameters
        ----------
        torque : float, optional
            Total wheel torque, N m; default the last output.

        Returns
        -------
        dict of str to float
            Corner (``fl fr rl rr``) -> its wheel torque, N m.
        """
        total = self.torque if torque is None else float(torque)
        front = (self.drive_front if total >= 0 else self.brake_front) * total
        rear = total - front
        return {"fl": 0.5 * front, "fr": 0.5 * front, "rl": 0.5 * rear, "rr": 0.5 * rear}


class StepSteer:
    """A step steer (ISO 7401): the road-wheel angle ramped from 0 to ``angle`` over ``ramp`` from ``start``.

    Parameters
    ----------
    angle : float
        Road-wheel angle after the step, rad (positive to the left).
    start : float
        Time the ramp begins, s.
    ramp : float
        Ramp time, s (> 0; ISO 7401 asks for a steering-wheel ramp of at most 0.15 s).
    rate : float
        Update rate, Hz.
    """

    def __init__(self, angle: float, start: float = 0.5, ramp: float = 0.1, rate: float = 100.0) -> None:
        self.angle, self.start = float(angle), float(start)
        self.ramp = _positive(ramp, "ramp", "s")
        self.rate = _positive(rate, "rate", "Hz")

    def update(self, t: float, speed: float = 0.0, yaw_rate: float = 0.0) -> float:
        """Road-wheel angle at ``t``, rad.

        Parameters
        ----------
        t : float
            Time, s.
        speed : float
            Forward speed, m/s (unused).
        yaw_rate : float
            Yaw rate, rad/s (unused).

        Returns
        -------
        float
            Road-wheel angle, rad (+ left).
        """
        return self.angle * min(max((t - self.start) / self.ramp, 0.0), 1.0)


class SineSteer:
    """A sinusoidal road-wheel angle ``amplitude sin(2 pi f (t - start))`` for ``cycles`` periods.

    Parameters
    ----------
    amplitude : float
        Road-wheel angle amplitude, rad.
    frequency : float
        Hz (> 0).
    start : float
        Time the sine begins, s.
    cycles : float or None
        Periods steered; None for ever.
    rate : float
        Update rate, Hz.
    """

    def __init__(self, amplitude: float, frequency: float, start: float = 0.5, cycles: float | None = 1.0,
                 rate: float = 100.0) -> None:
        self.amplitude, self.start = float(amplitude), float(start)
        self.frequency = _positive(frequency, "frequency", "Hz")
        self.cycles = None if cycles is None else _positive(cycles, "cycles", "periods")
        self.rate = _positive(rate, "rate", "Hz")

    def update(self, t: float, speed: float = 0.0, yaw_rate: float = 0.0) -> float:
        """Road-wheel angle at ``t``, rad.

        Parameters
        ----------
        t : float
            Time, s.
        speed : float
            Forward speed, m/s (unused).
        yaw_rate : float
            Yaw rate, rad/s (unused).

        Returns
        -------
        float
            Road-wheel angle, rad (+ left).
        """
        phase = self.frequency * (t - self.start)
        if phase < 0 or (self.cycles is not None and phase > self.cycles):
            return 0.0
        return self.amplitude * float(np.sin(2.0 * np.pi * phase))


class ConstantRadius:
    """Steady cornering on a circle of ``radius``: Ackermann feed-forward plus PI yaw-rate feedback.

    ``delta = (L + K v^2) / R + kp (v / R - r) + ki int (v / R - r) dt`` (Gillespie eq. 6-17 for the
    feed-forward); with ``ki > 0`` the yaw rate settles at ``v / R`` whatever the true understeer.

    Parameters
    ----------
    radius : float
        Radius of the circle, m (positive: a left turn).
    wheelbase : float
        m.
    understeer_gradient : float
        K of the feed-forward, rad per m/s^2 (0: the kinematic Ackermann angle L / R).
    kp : float
        Proportional gain on the yaw-rate error, s (rad of road-wheel angle per rad/s).
    ki : float
        Integral gain, rad of road-wheel angle per rad of yaw-angle error.
    start : float
        Time the steering begins (ramped over ``ramp``), s.
    ramp : float
        Time over which the feed-forward is ramped in, s.
    rate : float
        Update rate, Hz.
    """

    def __init__(self, radius: float, wheelbase: float, understeer_gradient: float = 0.0, kp: float = 0.05,
                 ki: float = 0.5, start: float = 0.0, ramp: float = 1.0, rate: float = 100.0) -> None:
        if not (np.isfinite(radius) and radius != 0):
            raise InputError(f"radius must be a non-zero number of m (positive: left); got {radius}")
        self.radius = float(radius)
        self.wheelbase = _positive(wheelbase, "wheelbase", "m")
        self.understeer_gradient, self.kp, self.ki = float(understeer_gradient), float(kp), float(ki)
        self.start, self.ramp = float(start), _positive(ramp, "ramp", "s")
        self.rate = _positive(rate, "rate", "Hz")
        self.integral = 0.0

    def update(self, t: float, speed: float = 0.0, yaw_rate: float = 0.0) -> float:
        """Road-wheel angle for the next period from the speed and yaw rate measured at ``t``, rad.

        Parameters
        ----------
        t : float
            Time, s.
        speed : float
            Forward speed, m/s.
        yaw_rate : float
            Yaw rate, rad/s.

        Returns
        -------
        float
            Road-wheel angle, rad (+ left).
        """
        fade = min(max((t - self.start) / self.ramp, 0.0), 1.0)
        if fade <= 0.0:
            return 0.0
        target = fade * speed / self.radius
        feed_forward = fade * (self.wheelbase + self.understeer_gradient * speed**2) / self.radius
        error = target - yaw_rate
        self.integral += error / self.rate
        return feed_forward + self.kp * error + self.ki * self.integral


class LaneKeeper:
    """A path-following driver: pure pursuit of a point a preview distance ahead on the lane, with PID on it.

    The lane is a lateral path ``y_ref(x)`` relative to where the car starts (the reference point's y at
    the first update): 0 (the default) holds the lane the car starts in, a number a lane that far to the
    left (m), or a table of (x, y) points (piecewise linear, held beyond its ends). The reference point is
    the rear axle's middle (:func:`roadload.car.simulate_vehicle` measures it from the chassis' position
    and yaw), as pure pursuit's kinematic geometry asks.

    Pure pursuit (Coulter1992): the goal point is the lane's point a preview distance ``l_d = max(
    min_preview, preview_time v)`` ahead; ``e`` its lateral coordinate in the car's axes (for small angles
    the lateral error plus ``l_d`` times the heading error); the arc through it has curvature
    ``kappa = 2 e / l_d^2`` and the road-wheel angle that drives it is ``delta = atan(L kappa)``. Here
    ``kappa = 2 (e + kd e' + ki int y_e dt) / l_d^2`` (``kd = ki = 0`` is the plain law; ``e'`` the
    backward difference over one period; ``y_e`` the reference point's own lateral error: a car crabbing
    against a steady side force runs with a heading error, so an integral of ``e`` would leave it
    ``l_d psi`` off its lane), then the angle is limited to ``max_rate`` per second and to ``+-max_angle``
    (the integral frozen while the angle is limited in the direction the error pushes).
    The law is odd in the error: a mirrored car on a mirrored lane gets the mirrored angle.

    Parameters
    ----------
    wheelbase : float
        L, m.
    path : float or (array_like, array_like)
        The lane relative to the start: a constant lateral offset, m (+ left), or its (x, y) points, m.
    preview_time : float
        Preview time, s (the preview distance is ``preview_time v``).
    min_preview : float
        Shortest preview distance, m (at low speed).
    kd : float
        Derivative time on the preview error, s (>= 0).
    ki : float
        Integral gain on the reference point's lateral error, 1/s (>= 0).
    max_angle : float
        Largest road-wheel angle, rad.
    max_rate : float
        Largest road-wheel angle rate, rad/s.
    rate : float
        Update rate, Hz.

    Attributes
    ----------
    origin : numpy.ndarray or None
        The reference point's (x, y) at the first update, m (the lane's origin).
    error : float
        The last preview error e, m.
    angle : float
        The last road-wheel angle, rad.
    """

    def __init__(self, wheelbase: float, path=0.0, preview_time: float = 1.0, min_preview: float = 4.0,
                 kd: float = 0.0, ki: float = 0.0, max_angle: float = 0.35, max_rate: float = 0.6,
                 rate: float = 100.0) -> None:
        self.wheelbase = _positive(wheelbase, "wheelbase", "m")
        self.path_x, self.path_y = _lane_table(path)
        self.preview_time = _positive(preview_time, "preview_time", "s")
        self.min_preview = _positive(min_preview, "min_preview", "m")
        for value, name in ((kd, "kd"), (ki, "ki")):
            if not (np.isfinite(value) and value >= 0):
                raise InputError(f"lane keeper gain {name} must be a number >= 0; got {value}")
        self.kd, self.ki = float(kd), float(ki)
        self.max_angle = _positive(max_angle, "max_angle", "rad")
        self.max_rate = _positive(max_rate, "max_rate", "rad/s")
        self.rate = _positive(rate, "rate", "Hz")
        self.origin: np.ndarray | None = None
        self.integral, self.error, self.angle = 0.0, 0.0, 0.0
        self._previous: float | None = None

    def lateral(self, x) -> np.ndarray:
        """The lane's lateral position at ``x`` (both relative to the start), m.

        Parameters
        ----------
        x : float or array_like
            Distance along the road from the start, m.

        Returns
        -------
        numpy.ndarray
            The lane's y, m (+ left).
        """
        return np.interp(x, self.path_x, self.path_y)

    def _lateral_at(self, x: float) -> float:
        """:meth:`lateral` at one point (per update): a constant offset without interp's call (interp of one
        knot gives its value everywhere)."""
        return _interp_at(x, self.path_x, self.path_y)

    def preview(self, speed: float) -> float:
        """The preview distance at ``speed``, m.

        Parameters
        ----------
        speed : float
            Forward speed, m/s.

        Returns
        -------
        float
            ``max(min_preview, preview_time |speed|)``, m.
        """
        return max(self.min_preview, self.preview_time * abs(speed))

    def update(self, t: float, speed: float = 0.0, yaw_rate: float = 0.0, x: float = 0.0, y: float = 0.0,
               yaw: float = 0.0) -> float:
        """Road-wheel angle for the next period from the car's motion measured at ``t``, rad.

        Parameters
        ----------
        t : float
            Time, s (unused: the law is time-invariant).
        speed : float
            Forward speed, m/s.
        yaw_rate : float
            Yaw rate, rad/s (unused: the preview error carries the heading).
        x : float
            Reference point's x (rear axle's middle), m.
        y : float
            Reference point's y, m.
        yaw : float
            Heading, rad (+ left).

        Returns
        -------
        float
            Road-wheel angle, rad (+ left).
        """
        if self.origin is None:
            self.origin = np.array([x, y], dtype=float)
        px, py = x - self.origin[0], y - self.origin[1]
        distance = self.preview(speed)
        cos, sin = np.cos(yaw), np.sin(yaw)
        gx = px + distance * cos
        gy = self._lateral_at(gx)
        error = float(-(gx - px) * sin + (gy - py) * cos)
        lateral = float((self._lateral_at(px) - py) * cos)
        slope = 0.0 if self._previous is None else (error - self._previous) * self.rate
        self._previous, self.error = error, error
        curvature = 2.0 * (error + self.kd * slope + self.ki * self.integral) / distance**2
        wanted = float(np.arctan(self.wheelbase * curvature))
        step = self.max_rate / self.rate
        angle = min(max(wanted, self.angle - step, -self.max_angle), self.angle + step, self.max_angle)
        if not (angle != wanted and np.sign(lateral) == np.sign(wanted - angle)):
            self.integral += lateral / self.rate
        self.angle = angle
        return angle


def _lane_table(path) -> tuple[np.ndarray, np.ndarray]:
    """The lane's (x, y) knots of a constant offset or of given points."""
    if isinstance(path, (int, float, np.number)):
        offset = float(path)
        if not np.isfinite(offset):
            raise InputError(f"a lane offset must be a finite number of m (+ left); got {path}")
        return np.array([0.0]), np.array([offset])
    try:
        x, y = (np.atleast_1d(np.asarray(a, dtype=float)) for a in path)
    except (TypeError, ValueError):  # not a pair of number sequences
        raise InputError("a lane path is an offset (m) or a pair (x points, y points), m") from None
    if x.shape != y.shape or x.ndim != 1 or x.size < 1:
        raise InputError(f"a lane path needs as many x as y points; got {x.shape} and {y.shape}")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))) or np.any(np.diff(x) <= 0):
        raise InputError("a lane path's points must be finite, their x increasing strictly")
    return x, y
