"""A job's wheel-loader chain (``[model] kind = "wheel_loader"``): the road on both tracks, then
:func:`roadload.models.wheel_loader.ride_study` (Rehnberg2008, ch. 4-5), into a :class:`RunResult`.

The seat signal of every run goes into ``result.signals`` (one Parquet file each), the ride
table and the modes into ``result.tables``, and ``summary['wheel_loader']`` holds what the report
shows: the ride table, suspended against unsuspended per load state and speed, the modes with
Olley's rules and the stability limits. ``roadload wheel-loader ride`` runs this same chain.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from roadload.jobs._pipeline import Progress, RunResult
from roadload.jobs._schema import Job

#: the ride values compared suspended against unsuspended: (column, what it is, unit)
COMPARED = (("aw_x", "seat a_w,x (Wd)", "m/s^2"), ("aw_y", "seat a_w,y (Wd)", "m/s^2"),
            ("aw_z", "seat a_w,z (Wk)", "m/s^2"), ("comfort_av", "comfort a_v", "m/s^2"),
            ("health", "health value", "m/s^2"))


def run_wheel_loader(job: Job, result: RunResult, step: Progress) -> None:
    """Fill ``result`` with the wheel-loader job's runs, tables and summary.

    Parameters
    ----------
    job : Job
        A job whose model is a wheel loader and whose source is a road.
    result : RunResult
        Filled in place.
    step : callable
        ``step(stage)`` told of each stage and run.
    """
    from roadload import road
    from roadload.models.wheel_loader import load_wheel_loader, ride_study, vehicle_properties

    spec_model, source = job.model, job.source
    spec = load_wheel_loader(job.resolve(spec_model.file))
    step("excitation")
    profile = road.iso8608(source.road_class, length=source.length, dx=source.dx, seed=source.seed,
                           waviness=source.waviness, track_width=spec.track)
    result.summary["road"] = {"class": source.road_class, "length_m": source.length, "dx_m": source.dx,
                              "seed": source.seed, "track_width_m": spec.track,
                              "iri_left_m_km": road.iri(profile, track="left"),
                              "iri_right_m_km": road.iri(profile, track="right")}
    step("multibody simulation")
    study = ride_study(spec, profile, spec_model.speeds_kmh, step=1.0 / source.rate, duration=spec_model.duration,
                       variants=spec_model.variants, progress=lambda message, _fraction=None: step(message))
    for (key, speed), sig in study.runs.items():
        result.signals[f"seat_{key}_{_speed_name(speed)}"] = sig
    result.tables["ride"] = study.ride
    result.tables["modes"] = pd.DataFrame([{k: v for k, v in m.items() if k not in ("olley", "stability")}
                                           | {f"olley_{r['name']}": r["passed"] for r in m["olley"]}
                                           | {k: np.nan if v is None else v for k, v in m["stability"].items()}
                                           for m in study.modes])
    result.summary["model"] = {"kind": "wheel_loader", "file": spec_model.file, "name": spec.name,
                               "speeds_kmh": list(spec_model.speeds_kmh), "step_s": 1.0 / source.rate,
                               "duration_s": spec_model.duration, "variants": list(study.ride["variant"].unique())}
    # keyed by run, load state and variant (not lists), so that a batch's table has a column per value
    result.summary["wheel_loader"] = {
        "vehicle": {"unloaded": vehicle_properties(spec), "loaded": vehicle_properties(spec, loaded=True)},
        "ride": {f"{r['key']}_{_speed_name(r['speed_kmh'])}": r for r in study.ride.to_dict(orient="records")},
        "suspended_vs_unsuspended": {f"{r['load']}_{_speed_name(r['speed_kmh'])}": r
                                     for r in suspension_effect(study.ride)},
        "modes": {m["key"]: m for m in study.modes},
    }


def _speed_name(speed_kmh: float) -> str:
    """``10.0`` -> ``'10kmh'``, ``7.5`` -> ``'7p5kmh'`` (file names and element ids without dots)."""
    return f"{speed_kmh:g}".replace(".", "p") + "kmh"


def suspension_effect(ride: pd.DataFrame) -> list[dict]:
    """Suspended against unsuspended per load state and speed: each compared value of both and
    their ratio (suspended / unsuspended), for the pairs both run (Rehnberg2008, sec. 5).

    Parameters
    ----------
    ride : pandas.DataFrame
        The ride table of :func:`roadload.models.wheel_loader.ride_study`.

    Returns
    -------
    list of dict
        One entry per (load state, speed) with ``load``, ``speed_kmh``, ``unsuspended``,
        ``suspended`` (variant labels) and per value ``<column>_unsuspended``,
        ``<column>_suspended`` and ``<column>_ratio``.
    """
    from roadload.models.wheel_loader._chain import PAIRS

    rows = []
    by_key = {(r["key"], r["speed_kmh"]): r for r in ride.to_dict(orient="records")}
    for load, bare, sprung in PAIRS:
        for speed in sorted({s for k, s in by_key if k == bare}):
            if (sprung, speed) not in by_key:
                continue
            a, b = by_key[(bare, speed)], by_key[(sprung, speed)]
            row = {"load": load, "speed_kmh": speed, "unsuspended": a["variant"], "suspended": b["variant"]}
            for column, _, _ in COMPARED:
                row[f"{column}_unsuspended"] = a[column]
                row[f"{column}_suspended"] = b[column]
                row[f"{column}_ratio"] = b[column] / a[column] if a[column] > 0 else float("nan")
            rows.append(row)
    return rows
