"""Drives: a Signal of named motions -> driver values, rates and accelerations at the step times.

Channels (docs/architecture.md): ``wheel_center_z``, ``wheel_center_x``, ``wheel_center_y`` (displacement
of the wheel centre from the design position, m) and ``rack`` (rack travel, m); a road drive is
``road_z`` (road height under the tyre, m).

Interpolation: a quintic interpolating B-spline through the samples (scipy
``make_interp_spline``, k = 5) gives s, s' and s'' that are mutually consistent (exact
derivatives of one C4 function) and that pass through every sample; between the samples of a
band-limited signal it follows the band-limited interpolant closely, where linear interpolation
would inject corners, i.e. broadband acceleration spikes, into the reactions. When the step
equals the sample interval the driver values are the samples themselves.
"""

from __future__ import annotations

import numpy as np

from roadload.errors import InputError
from roadload.signals import Signal
from roadload.signals._units import dimension, factor

WHEEL_CHANNELS = ("wheel_center_z", "wheel_center_x", "wheel_center_y")
DRIVE_CHANNELS = (*WHEEL_CHANNELS, "rack", "road_z")


def check_drive(drive: Signal) -> None:
    """Validate a drive Signal: known channel names, length units, finite values, >= 6 samples."""
    if not isinstance(drive, Signal):
        raise InputError(f"a drive must be a roadload.signals.Signal, got {type(drive).__name__}")
    unknown = [n for n in drive.names if n not in DRIVE_CHANNELS]
    if unknown:
        raise InputError(f"drive channel(s) {', '.join(unknown)} unknown; accepted: {', '.join(DRIVE_CHANNELS)}")
    for name, unit in zip(drive.names, drive.units, strict=True):
        if dimension(unit) != "length":
            raise InputError(f"drive channel '{name}' has unit '{unit}': a displacement (m) is expected")
    if drive.n_samples < 6:
        raise InputError(f"a drive needs at least 6 samples (quintic spline), got {drive.n_samples}")
    bad = ~np.isfinite(drive.data)
    if bad.any():
        row, col = np.argwhere(bad)[0]
        raise InputError(f"drive channel '{drive.names[col]}' is not finite at sample {row}")
    if "road_z" in drive.names and "wheel_center_z" in drive.names:
        raise InputError("a drive is either a road ('road_z') or a wheel-centre motion ('wheel_center_z'), not both")


def step_times(drive: Signal, rate: float | None = None) -> tuple[np.ndarray, float]:
    """Step times over the drive's span at ``rate`` (default: the drive's own rate) and the step."""
    rate = drive.rate if rate is None else float(rate)
    if not rate > 0:
        raise InputError(f"simulation rate must be > 0 Hz, got {rate}")
    duration = (drive.n_samples - 1) / drive.rate
    n = int(np.floor(duration * rate + 1e-9))
    return drive.t0 + np.arange(n + 1) / rate, 1.0 / rate


def channel_motion(drive: Signal, name: str, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(s, s', s'') of one channel at ``times`` from the quintic interpolating spline (SI)."""
    values = np.asarray(drive[name], float) * factor(drive.unit(name))
    from scipy.interpolate import make_interp_spline  # here: checking a job's names needs no spline

    spline = make_interp_spline(drive.time, np.asarray(values, float), k=5)
    return spline(times), spline(times, 1), spline(times, 2)


def fade_in(drive: Signal, duration: float) -> Signal:
    """The drive faded in over ``duration`` s by the quintic smoothstep w = 10 s^3 - 15 s^4 + 6 s^5
    (s = (t - t0) / duration): w, w' and w'' vanish at the start, so the drive starts at the design
    position at rest with zero acceleration, the state the static start of the dynamics assumes.
    A band-passed measurement starts mid-motion; without a fade a compliant model (bushings)
    rings at t0 because its static bushing deflections miss the inertia of that first motion."""
    if not duration >= 0:
        raise InputError(f"fade_in must be >= 0 s, got {duration}")
    if duration == 0:
        return drive
    s = np.clip((drive.time - drive.t0) / duration, 0.0, 1.0)
    w = s**3 * (10.0 - 15.0 * s + 6.0 * s**2)
    return drive.with_data(drive.data * w[:, None])
