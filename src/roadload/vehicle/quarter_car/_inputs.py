"""Checks at the door of the quarter-car models and the road inputs their convenience methods build."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from roadload.errors import InputError
from roadload.signals import Signal, _units

ROAD_CHANNEL = "road_z"
ROAD_VELOCITY_CHANNEL = "road_z_dot"


def check_number(name: str, value: float, *, allow_zero: bool = False, unit: str = "") -> float:
    """``value`` as a float that is finite and > 0 (or >= 0 with ``allow_zero``)."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number{_in(unit)}; got {value!r}") from None
    if isinstance(value, bool) or not math.isfinite(number):
        raise InputError(f"{name} must be a finite number{_in(unit)}; got {value!r}")
    if number < 0.0 or (number == 0.0 and not allow_zero):
        accepted = ">= 0" if allow_zero else "> 0"
        raise InputError(f"{name} must be {accepted}{_in(unit)}; got {number:g}")
    return number


def _in(unit: str) -> str:
    return f" (in {unit})" if unit else ""


def road_arrays(road: Signal, need_rate: bool = True) -> tuple[np.ndarray, np.ndarray | None, float]:
    """Road displacement [m], road velocity [m/s] and sample interval [s] from a road Signal.

    ``road_z`` is required and may be in any length unit (converted to m). ``road_z_dot``, if
    present, is taken as the road velocity (any velocity unit); otherwise it is the mean of the
    slopes of the straight lines to the neighbouring samples (the central difference), with the
    road taken as level before the first sample (where the car starts at rest) and the last
    slope held after the last one. The velocity only enters the outputs through the tyre damper
    term of the tyre force; the motion itself is driven by the piecewise-linear ``road_z`` (see
    ``_qc_discrete``). With ``need_rate=False`` (no tyre damper) it is not computed (None).
    """
    if not isinstance(road, Signal):
        raise InputError(
            f"the road input must be a roadload.signals.Signal with a '{ROAD_CHANNEL}' channel; "
            f"got {type(road).__name__}"
        )
    if ROAD_CHANNEL not in road:
        raise InputError(
            f"the road signal has no '{ROAD_CHANNEL}' channel (road displacement, m); "
            f"its channels are: {', '.join(road.names)}"
        )
    z = _channel_si(road, ROAD_CHANNEL, "length")
    zd = None
    if ROAD_VELOCITY_CHANNEL in road:
        zd = _channel_si(road, ROAD_VELOCITY_CHANNEL, "velocity")
    elif need_rate:
        zd = _road_rate(z, road.dt)
    return z, zd, road.dt


def _road_rate(z: np.ndarray, dt: float) -> np.ndarray:
    slopes = np.diff(z) / dt
    before = np.concatenate([[0.0], slopes])
    after = np.concatenate([slopes, slopes[-1:]]) if slopes.size else np.zeros(1)
    return 0.5 * (before + after)


def _channel_si(road: Signal, name: str, dimension: str) -> np.ndarray:
    unit = road.unit(name)
    where = f"road channel '{name}'"
    if _units.dimension(unit, where) != dimension:
        raise InputError(
            f"{where} is in '{unit}' ({_units.dimension(unit, where)}); a {dimension} unit is needed"
        )
    scale = _units.factor(unit, where)
    values = np.ascontiguousarray(road[name], dtype=float)
    return values if scale == 1.0 else values * scale


def sample_count(duration: float, rate: float) -> int:
    duration = check_number("duration", duration, unit="s")
    rate = check_number("rate", rate, unit="Hz")
    n = int(round(duration * rate)) + 1
    if n < 2:
        raise InputError(f"duration {duration:g} s at {rate:g} Hz gives fewer than 2 samples")
    return n


def step_road(height: float, duration: float, rate: float) -> Signal:
    """A road that is at ``height`` [m] from t = 0 on (the car was at rest on z = 0 before)."""
    height = float(height)
    if not math.isfinite(height):
        raise InputError(f"step height must be a finite number of m; got {height!r}")
    n = sample_count(duration, rate)
    return Signal.from_channels(
        {ROAD_CHANNEL: np.full(n, height), ROAD_VELOCITY_CHANNEL: np.zeros(n)},
        rate, units={ROAD_CHANNEL: "m", ROAD_VELOCITY_CHANNEL: "m/s"},
    )


def obstacle_road(
    speed: float,
    rate: float,
    *,
    height: float | None = None,
    length: float | None = None,
    profile: Callable[[np.ndarray], np.ndarray] | None = None,
    duration: float | None = None,
    lead_in: float = 0.0,
) -> Signal:
    """Road displacement met by a wheel at constant ``speed`` over an obstacle.

    Either a half-sine bump z(x) = height * sin(pi x / length) for 0 <= x <= length (zero
    elsewhere; its exact velocity goes into ``road_z_dot``), or ``profile``, a function of the
    distance x [m] (x = speed * t - lead_in) returning z [m]. ``duration`` defaults to the time to
    cross the bump plus 2 s of ring-down.
    """
    speed = check_number("speed", speed, unit="m/s")
    lead_in = check_number("lead_in", lead_in, allow_zero=True, unit="m")
    if profile is None:
        if height is None or length is None:
            raise InputError("obstacle_response needs either profile=f(x) or both height= and length= (m)")
        height = float(height)
        if not math.isfinite(height):
            raise InputError(f"bump height must be a finite number of m; got {height!r}")
        length = check_number("bump length", length, unit="m")
    elif height is not None or length is not None:
        raise InputError("give either profile=f(x) or height=/length= of a half-sine bump, not both")
    if duration is None:
        span = length if length is not None else 0.0
        duration = (lead_in + span) / speed + 2.0
    n = sample_count(duration, rate)
    x = speed * np.arange(n) / float(rate) - lead_in
    if profile is None:
        on = (x >= 0.0) & (x <= length)
        z = np.where(on, height * np.sin(np.pi * x / length), 0.0)
        zd = np.where(on, height * np.pi * speed / length * np.cos(np.pi * x / length), 0.0)
        channels = {ROAD_CHANNEL: z, ROAD_VELOCITY_CHANNEL: zd}
    else:
        z = np.asarray(profile(x), dtype=float)
        if z.shape != x.shape:
            raise InputError(f"profile(x) must return one height per distance: shape {x.shape}, "
                             f"got {z.shape}")
        bad = np.flatnonzero(~np.isfinite(z))
        if bad.size:
            raise InputError(f"profile(x) is not finite at x = {x[bad[0]]:g} m (sample {bad[0]})")
        channels = {ROAD_CHANNEL: z}
    units = {name: ("m" if name == ROAD_CHANNEL else "m/s") for name in channels}
    return Signal.from_channels(channels, rate, units=units)
