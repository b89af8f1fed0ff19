"""The wheel loader's ride comparison as one chain: variants -> ride runs -> modes, Olley, stability.

One function, :func:`ride_study`, does what both ``roadload run`` (a job with ``[model] kind =
"wheel_loader"``) and ``roadload wheel-loader ride`` need (Rehnberg2008, ch. 4-5): the standard
variants of :func:`standard_variants` (or a chosen few) over one two-track road at each speed,
ISO 2631-1 at the seat per run, the ride modes with Olley's rules, and the articulated single
track's snaking and folding limits. It returns plain data; writing it is the caller's work.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from roadload.errors import InputError
from roadload.models.wheel_loader._model import WheelLoader, WheelLoaderSpec
from roadload.models.wheel_loader._modes import equivalent_half_car, ride_modes, single_track
from roadload.models.wheel_loader._ride import ride_run, standard_variants
from roadload.road import Profile
from roadload.signals import Signal

#: highest speed the stability search covers, m/s (60 km/h: above any wheel loader's top speed)
STABILITY_SEARCH = 60.0 / 3.6

Progress = Callable[[str, float | None], None]


def variant_key(label: str) -> str:
    """The file-safe key of a variant label: ``'suspended (constant mass) loaded'`` ->
    ``'suspended_constant_mass_loaded'``.

    Parameters
    ----------
    label : str
        A label of :func:`standard_variants`.

    Returns
    -------
    str
        Lower-case words joined by ``_``.
    """
    return "_".join(re.findall(r"[a-z0-9]+", label.lower()))


#: the keys a job may list in ``[model] variants``, in the order of :func:`standard_variants`
VARIANT_KEYS = ("unsuspended_unloaded", "unsuspended_loaded", "suspended_constant_mass_unloaded",
                "suspended_constant_mass_loaded", "suspended_constant_volume_loaded",
                "suspended_no_anti_roll_unloaded")

#: the pairs compared in the ride table: (load state, unsuspended variant, suspended variant)
PAIRS = (("unloaded", "unsuspended_unloaded", "suspended_constant_mass_unloaded"),
         ("loaded", "unsuspended_loaded", "suspended_constant_mass_loaded"))


@dataclass(frozen=True)
class RideStudy:
    """What :func:`ride_study` computed (SI units unless a column says otherwise).

    Attributes
    ----------
    ride : pandas.DataFrame
        One row per variant and speed: ``variant`` (label), ``key``, ``speed_kmh`` and the values of
        :func:`roadload.models.wheel_loader.ride_run` (``aw_x`` ... in m/s^2, ``strut_travel_*`` in m).
    modes : list of dict
        Per variant: ``variant``, ``key``, bounce/pitch/roll frequencies (Hz), the equivalent half
        car's bounce and pitch (Hz), ``olley`` (one dict per rule: name, passed, value, limit,
        description) and ``stability`` (snaking and folding critical speeds, km/h, None when
        stable up to ``searched_kmh``).
    runs : dict of (str, float) to Signal
        (variant key, speed km/h) -> the seat accelerations ``ax ay az`` (m/s^2),
        ``roll_acc pitch_acc`` (rad/s^2) and the vertical tyre forces ``fz_<tyre>`` (N).
    """

    ride: pd.DataFrame
    modes: list[dict]
    runs: dict


def select_variants(spec: WheelLoaderSpec, keys: Sequence[str] | None = None) -> dict[str, WheelLoader]:
    """The standard variants (label -> built machine), all or those named by ``keys``.

    Parameters
    ----------
    spec : WheelLoaderSpec
        The validated model file.
    keys : sequence of str, optional
        Variant keys (:data:`VARIANT_KEYS`); default all six.

    Returns
    -------
    dict of str to WheelLoader
        In the order of :func:`standard_variants`.
    """
    unknown = [k for k in keys or () if k not in VARIANT_KEYS]
    if unknown:
        raise InputError(f"unknown wheel-loader variant(s) {', '.join(unknown)}; accepted: {', '.join(VARIANT_KEYS)}")
    variants = standard_variants(spec)
    if keys is None:
        return variants
    return {label: wl for label, wl in variants.items() if variant_key(label) in set(keys)}


def variant_modes(label: str, wl: WheelLoader) -> dict:
    """Ride modes, Olley's rules and the articulated stability limits of one variant.

    Parameters
    ----------
    label : str
        The variant's label.
    wl : WheelLoader
        The built variant.

    Returns
    -------
    dict
        The entries described under ``RideStudy.modes`` (:class:`RideStudy`).
    """
    modes = ride_modes(wl)
    car = equivalent_half_car(wl, unsprung=wl.suspended).body_modes()
    critical = single_track(wl).critical_speeds(STABILITY_SEARCH)
    return {
        "variant": label, "key": variant_key(label), "bounce_hz": modes.bounce, "pitch_hz": modes.pitch,
        "roll_hz": modes.roll, "half_car_bounce_hz": car.bounce_frequency, "half_car_pitch_hz": car.pitch_frequency,
        "olley": [{"name": r.name, "passed": bool(r.passed), "value": float(r.value), "limit": float(r.limit),
                   "description": r.description} for r in modes.olley()],
        "stability": {"snaking_kmh": None if critical.snaking is None else 3.6 * critical.snaking,
                      "folding_kmh": None if critical.folding is None else 3.6 * critical.folding,
                      "searched_kmh": 3.6 * STABILITY_SEARCH},
    }


def ride_study(spec: WheelLoaderSpec, profile: Profile, speeds: Sequence[float], *, step: float = 0.004,
               duration: float | None = None, variants: Sequence[str] | None = None,
               progress: Progress | None = None) -> RideStudy:
    """Ride runs of the variants over ``profile`` at each speed, and each variant's modes.

    Parameters
    ----------
    spec : WheelLoaderSpec
        The validated model file.
    profile : Profile
        A two-track road profile, m (:func:`roadload.road.iso8608` with ``track_width``).
    speeds : sequence of float
        Driving speeds, km/h (> 0).
    step : float
        Integration step and sample interval, s.
    duration : float, optional
        Simulated time per run, s; default the whole road.
    variants : sequence of str, optional
        Variant keys (:data:`VARIANT_KEYS`); default all six.
    progress : callable, optional
        ``progress(message, fraction)`` told before each run.

    Returns
    -------
    RideStudy
        The ride table, the modes and the seat signal of every run.
    """
    if not speeds or any(not v > 0 for v in speeds):
        raise InputError(f"wheel-loader speeds must be one or more values > 0 km/h, got {list(speeds)}")
    built = select_variants(spec, variants)
    tell = progress or (lambda _message, _fraction=None: None)
    rows, runs = [], {}
    total = len(built) * len(speeds)
    for label, wl in built.items():
        for speed_kmh in speeds:
            tell(f"ride: {label}, {speed_kmh:g} km/h", len(rows) / total)
            run = ride_run(wl, profile, speed_kmh / 3.6, step=step, duration=duration)
            key = variant_key(label)
            rows.append({"variant": label, "key": key, "speed_kmh": float(speed_kmh), **run.values})
            fz = [f"fz_{name}" for name in wl.tyre_names]
            runs[(key, float(speed_kmh))] = Signal(np.column_stack([run.seat.data, run.tyre_fz]), run.seat.rate,
                                                   run.seat.names + tuple(fz), run.seat.units + ("N",) * len(fz))
    tell("modes and stability", 1.0)
    modes = [variant_modes(label, wl) for label, wl in built.items()]
    return RideStudy(pd.DataFrame(rows), modes, runs)
