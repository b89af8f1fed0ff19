"""User story 3 as a job: measured member forces -> wheel loads W = J(s, p)^T R (Kluziewicz2015, eq. 2).

``[source] kind = "member_forces"`` names the file, the channel of each member, the travel and
rack channels and each sensor's calibration line; ``[model] kind = "kinetostatic"`` names the
corner model. The chain:

1. every member, channel and calibration key is checked against the model's members and the
   file's channels before anything is computed (one error naming the key and the valid names);
2. each channel is turned into force by its calibration line, ``R = (x - offset) / sensitivity``
   (a channel without one must be in N);
3. W = J(s, p)^T R at the measured travel s and rack p, minus the weights' share of R when
   ``gravity = true`` (:func:`roadload.suspension.estimate_wheel_loads`);
4. the condition number of the scaled J per sample: the samples above ``warn_above`` and the
   time intervals they form go into ``summary['kinetostatic']['condition']`` and the report.

Results: ``suspension_position`` (travel, rack; m), ``member_forces`` (calibrated R; N) and
``wheel_loads`` (fx fy fz mx my mz at the wheel centre, N and N m, and ``condition_number``).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable

import numpy as np

from roadload.errors import InputError
from roadload.signals import Signal

#: at most this many ill-conditioned time intervals are listed in the summary (the count is always given)
MAX_INTERVALS = 20


def run_kinetostatic(job, result, step: Callable[[str], None]) -> None:
    """Fill ``result`` (a :class:`~roadload.jobs.RunResult`) with the wheel loads of a member-forces job.

    Parameters
    ----------
    job : Job
        A job with a ``member_forces`` source and a ``kinetostatic`` model.
    result : RunResult
        Receives the signals and the summary blocks (module docstring).
    step : callable
        Called with the name of each stage as it starts.
    """
    from roadload import signals, suspension
    from roadload.suspension._kinetostatics import PoorConditioningWarning, default_members

    source, spec = job.source, job.model
    susp = suspension.load(job.resolve(spec.file))
    members = default_members(susp.template)
    names = [m.name for m in members]
    unknown = [k for k in source.channels if k not in names]
    missing = [n for n in names if n not in source.channels]
    if unknown or missing:
        what = (f"names unknown member(s) {', '.join(unknown)}" if unknown
                else f"lacks member(s) {', '.join(missing)}")
        raise InputError(f"job file: key 'source.channels' {what}; the {susp.template} model "
                         f"'{spec.file}' is held by: {', '.join(names)}")
    path = job.resolve(source.file)
    raw = signals.read(path)
    wanted = [*source.channels.values(), source.travel, *([source.rack] if source.rack else [])]
    absent = [c for c in wanted if c not in raw]
    if absent:
        raise InputError(f"{path}: channel(s) {', '.join(absent)} named in the job's source are not in the file; "
                         f"its channels are: {', '.join(raw.names)}")
    position = _position(raw, source, path)
    forces = _calibrated(raw, source, names, path)
    result.signals["suspension_position"] = position
    result.signals["member_forces"] = forces
    result.summary["measurement"] = {"file": source.file, "rate_hz": raw.rate, "duration_s": raw.duration,
                                     "channels": dict(source.channels)}

    step("wheel loads W = J^T R")
    with warnings.catch_warnings():  # reported in the summary and the report instead, sample by sample
        warnings.simplefilter("ignore", PoorConditioningWarning)
        loads = suspension.estimate_wheel_loads(susp, forces, position["travel"], position["rack"], side=spec.side,
                                                warn_above=spec.warn_above, method=spec.method,
                                                gravity=spec.gravity)
    result.signals["wheel_loads"] = loads
    share = suspension.gravity_wrench(susp, [0.0], [0.0], side=spec.side)[0]
    result.summary["model"] = {"kind": "kinetostatic", "file": spec.file, "template": susp.template,
                               "side": spec.side, "gravity_removed": spec.gravity, "members": names}
    result.summary["kinetostatic"] = {
        "members": {n: {"channel": source.channels[n], "unit": raw.units[raw.names.index(source.channels[n])],
                        **({"sensitivity": source.calibration[n].sensitivity,
                            "offset": source.calibration[n].offset} if n in source.calibration else {})}
                    for n in names},
        "travel_channel": source.travel, "rack_channel": source.rack,
        "gravity": {"removed": spec.gravity, "method": spec.method,
                    "share_at_design_position": dict(zip(("fx", "fy", "fz", "mx", "my", "mz"), share.tolist()))},
        "condition": condition_summary(loads, spec.warn_above),
    }


def condition_summary(loads: Signal, warn_above: float) -> dict:
    """How many samples have cond(J) above ``warn_above``, and when: the contiguous intervals (s).

    Parameters
    ----------
    loads : Signal
        The wheel loads with their ``condition_number`` channel.
    warn_above : float
        The threshold (dimensionless).

    Returns
    -------
    dict
        ``warn_above``, ``max``, ``median``, ``samples_above``, ``fraction_above``, ``first_time_s``
        (None when no sample is above), ``intervals_s`` (up to :data:`MAX_INTERVALS` ``[start, end]``
        pairs, s) and ``intervals`` (their total count).
    """
    cond = np.asarray(loads["condition_number"])
    above = cond > warn_above
    time = np.asarray(loads.time)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], above.astype(np.int8), [0]])))
    intervals = [[float(time[a]), float(time[b - 1])] for a, b in zip(edges[0::2], edges[1::2])]
    return {"warn_above": float(warn_above), "max": float(cond.max()), "median": float(np.median(cond)),
            "samples_above": int(above.sum()), "samples": int(cond.size),
            "fraction_above": float(above.mean()),
            "first_time_s": float(time[above][0]) if above.any() else None,
            "intervals": len(intervals), "intervals_s": intervals[:MAX_INTERVALS]}


def _position(raw: Signal, source, path) -> Signal:
    channels = {"travel": source.travel, **({"rack": source.rack} if source.rack else {})}
    data = {}
    for name, channel in channels.items():
        unit = raw.units[raw.names.index(channel)]
        if unit != "m":
            raise InputError(f"{path}: channel '{channel}' (source.{name}) is in '{unit or 'no unit'}'; a "
                             f"{name} in m (or mm, converted on reading) is needed")
        data[name] = np.asarray(raw[channel], dtype=float)
    data.setdefault("rack", np.zeros(raw.n_samples))
    return Signal.from_channels(data, raw.rate, units={"travel": "m", "rack": "m"}, t0=raw.t0)


def _calibrated(raw: Signal, source, names: list[str], path) -> Signal:
    columns = []
    for name in names:
        channel = source.channels[name]
        x = np.asarray(raw[channel], dtype=float)
        line = source.calibration.get(name)
        if line is None:
            unit = raw.units[raw.names.index(channel)]
            if unit != "N":
                raise InputError(f"{path}: channel '{channel}' (member {name}) is in '{unit or 'no unit'}' and "
                                 f"has no [source.calibration.{name}]: give its sensitivity (unit per N) and "
                                 "offset, or a channel in N")
            columns.append(x)
        else:
            columns.append((x - line.offset) / line.sensitivity)
    return Signal(np.column_stack(columns), raw.rate, tuple(names), ("N",) * len(names), raw.t0)


__all__ = ["MAX_INTERVALS", "condition_summary", "run_kinetostatic"]
