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

A record longer than 10 min (or a job with ``[outputs] block``) runs block by block
(:func:`run_kinetostatic_streamed`): one pass finds the travel and rack range, J and the gravity
wrench are gridded once over it (:class:`roadload.suspension._kinetostatics.Estimator`, the same
object the in-memory run uses), then each block is estimated and written as it comes; statistics,
rainflow counts and the condition count are gathered on the fly and equal the in-memory ones.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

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
    from roadload import signals
    from roadload.suspension._kinetostatics import Estimator

    susp, names = _model(job)
    path = job.resolve(job.source.file)
    raw = signals.read(path)
    columns = _columns(job.source, raw.names, raw.units, names, path)
    travel, rack = _position(raw.data, columns, raw.n_samples)
    result.signals["suspension_position"] = _signal(np.column_stack([travel, rack]), ("travel", "rack"), raw)
    forces = _calibrated(raw.data, columns, job.source, names)
    result.signals["member_forces"] = _signal(forces, tuple(names), raw)
    result.summary["measurement"] = {"file": job.source.file, "rate_hz": raw.rate, "duration_s": raw.duration,
                                     "channels": dict(job.source.channels)}
    step("wheel loads W = J^T R")
    spec = job.model
    estimator = Estimator(susp, (travel.min(), travel.max()), (rack.min(), rack.max()), raw.n_samples,
                          side=spec.side, method=spec.method, gravity=spec.gravity)
    loads = _signal(estimator(forces, travel, rack), WHEEL_LOADS, raw)
    result.signals["wheel_loads"] = loads
    condition = Condition(spec.warn_above)
    condition.feed(loads.time, loads["condition_number"])
    _summaries(job, susp, names, raw.units, raw.names, condition, result.summary)


def run_kinetostatic_streamed(job, target, progress=None, inputs=(), force: bool = False) -> Path:
    """Run a member-forces job block by block and write its results folder (module docstring).

    Parameters
    ----------
    job : Job
        A job with a ``member_forces`` source and a ``kinetostatic`` model.
    target : str or Path
        The results folder (replaced atomically when the run is complete).
    progress : callable, optional
        ``progress(message, fraction)`` told of each stage and block.
    inputs : iterable of path
        The files the job reads (a results folder never holds one).
    force : bool
        Replace a non-empty folder roadload did not write.

    Returns
    -------
    Path
        The results folder.
    """
    from roadload._io import ParquetSink, results_folder, to_jsonable, write_json
    from roadload.jobs._fatigue import ChannelFatigue
    from roadload.jobs._pipeline import RunResult
    from roadload.jobs._stream import BLOCK_S, _open, _Stats
    from roadload.report import write_report
    from roadload.suspension._kinetostatics import Estimator

    step = progress or (lambda _message, _fraction=None: None)
    spec, outputs = job.model, job.outputs
    susp, names = _model(job)
    reader = _open(job)
    path, rate, t0, n_total = reader.path, reader.rate, float(getattr(reader, "t0", 0.0)), reader.n_samples
    columns = _columns(job.source, reader.names, reader.units, names, path)
    block = int(round((outputs.block or BLOCK_S) * rate))
    step("excitation", None)
    lo, hi = np.full(2, np.inf), np.full(2, -np.inf)
    for start, data in reader.blocks(block):  # pass 1: the range J and the gravity wrench are gridded over
        _finite(data, columns, reader.names, start, rate, t0, path)
        position = np.column_stack(_position(data, columns, data.shape[0]))
        lo, hi = np.minimum(lo, position.min(axis=0)), np.maximum(hi, position.max(axis=0))
    estimator = Estimator(susp, (lo[0], hi[0]), (lo[1], hi[1]), n_total, side=spec.side, method=spec.method,
                          gravity=spec.gravity)
    channels = {"suspension_position": (("travel", "rack"), ("m", "m")), "member_forces": (tuple(names), ("N",) * 6),
                "wheel_loads": (WHEEL_LOADS, WHEEL_UNITS)}
    stats = {name: _Stats(*channels[name]) for name in channels}
    counted = ChannelFatigue(job, channels, expected_samples=n_total) if outputs.rainflow or outputs.fatigue else None
    condition = Condition(spec.warn_above)
    result = RunResult(job=job)
    summary = result.summary
    summary["job"] = {"name": job.name, "source": "member_forces", "model": "kinetostatic", "plots": outputs.plots}
    summary["measurement"] = {"file": job.source.file, "rate_hz": rate, "duration_s": n_total / rate,
                              "channels": dict(job.source.channels)}
    summary["streaming"] = {"block_s": block / rate, "blocks": -(-n_total // block), "float32": outputs.float32}
    with results_folder(target, inputs, force) as folder:
        sink = ParquetSink(folder, rate, t0, float32=outputs.float32)
        for name, (chs, units) in channels.items():
            sink.open(name, chs, units)
        for start, data in reader.blocks(block):
            travel, rack = _position(data, columns, data.shape[0])
            forces = _calibrated(data, columns, job.source, names)
            values = {"suspension_position": np.column_stack([travel, rack]), "member_forces": forces,
                      "wheel_loads": estimator(forces, travel, rack)}
            for name, array in values.items():
                stats[name].feed(array)
                sink.write(name, start, array)
            if counted is not None:
                for name in counted.signals:
                    counted.feed(name, values[name])
            condition.feed(t0 + np.arange(start, start + data.shape[0]) / rate, values["wheel_loads"][:, 6])
            step(f"wheel loads W = J^T R: {(start + data.shape[0]) / rate:.0f} / {n_total / rate:.0f} s",
                 (start + data.shape[0]) / n_total)
        sink.close()
        step("evaluation", None)
        _summaries(job, susp, names, reader.units, reader.names, condition, summary)
        summary["channels"] = {name: s.result() for name, s in stats.items()}
        if counted is not None:
            summary["rainflow"], tables = counted.result()
            for name, frame in tables.items():
                (folder / f"{name}.parquet").parent.mkdir(exist_ok=True)  # rainflow/<channel>.range_mean
                frame.to_parquet(folder / f"{name}.parquet", index=False)
        write_json(folder / "summary.json", to_jsonable(summary))
        write_report(folder, progress)
    return Path(target)


WHEEL_LOADS = ("fx", "fy", "fz", "mx", "my", "mz", "condition_number")
WHEEL_UNITS = ("N", "N", "N", "N*m", "N*m", "N*m", "1")


def _model(job):
    """The corner model and its members, checked against the job's channel names before any data is read."""
    from roadload import suspension
    from roadload.suspension._kinetostatics import default_members

    source, spec = job.source, job.model
    susp = suspension.load(job.resolve(spec.file))
    names = [m.name for m in default_members(susp.template)]
    unknown = [k for k in source.channels if k not in names]
    missing = [n for n in names if n not in source.channels]
    if unknown or missing:
        what = (f"names unknown member(s) {', '.join(unknown)}" if unknown
                else f"lacks member(s) {', '.join(missing)}")
        raise InputError(f"job file: key 'source.channels' {what}; the {susp.template} model "
                         f"'{spec.file}' is held by: {', '.join(names)}")
    return susp, names


def _summaries(job, susp, names, units, file_names, condition, summary: dict) -> None:
    from roadload import suspension

    source, spec = job.source, job.model
    share = suspension.gravity_wrench(susp, [0.0], [0.0], side=spec.side)[0]
    summary["model"] = {"kind": "kinetostatic", "file": spec.file, "template": susp.template,
                        "side": spec.side, "gravity_removed": spec.gravity, "members": names}
    summary["kinetostatic"] = {
        "members": {n: {"channel": source.channels[n], "unit": units[list(file_names).index(source.channels[n])],
                        **({"sensitivity": source.calibration[n].sensitivity,
                            "offset": source.calibration[n].offset} if n in source.calibration else {})}
                    for n in names},
        "travel_channel": source.travel, "rack_channel": source.rack,
        "gravity": {"removed": spec.gravity, "method": spec.method,
                    "share_at_design_position": dict(zip(WHEEL_LOADS[:6], share.tolist()))},
        "condition": condition.result(),
    }


class Condition:
    """How many samples have cond(J) above ``warn_above``, and when: fed block by block.

    Parameters
    ----------
    warn_above : float
        The threshold (dimensionless).
    """

    def __init__(self, warn_above: float) -> None:
        self.warn_above = float(warn_above)
        self.n, self.above, self.lo, self.hi, self.total = 0, 0, np.inf, -np.inf, 0.0
        self.intervals: list[list[float]] = []
        self.open = False  # the last sample fed was above: an interval may go on into the next block
        self.last_time = 0.0

    def feed(self, time, cond) -> None:
        """Add samples: their times (s) and condition numbers."""
        time, cond = np.asarray(time, dtype=float), np.asarray(cond, dtype=float)
        if cond.size == 0:
            return
        above = cond > self.warn_above
        self.n += cond.size
        self.above += int(above.sum())
        self.lo, self.hi = min(self.lo, float(cond.min())), max(self.hi, float(cond.max()))
        self.total += float(cond.sum())
        edges = np.flatnonzero(np.diff(np.concatenate([[0], above.astype(np.int8), [0]])))
        for a, b in zip(edges[0::2], edges[1::2]):
            if a == 0 and self.open:
                self.intervals[-1][1] = float(time[b - 1])
            else:
                self.intervals.append([float(time[a]), float(time[b - 1])])
        self.open = bool(above[-1])

    def result(self) -> dict:
        """``warn_above``, ``min``, ``max``, ``mean``, ``samples``, ``samples_above``, ``fraction_above``,
        ``first_time_s`` (None when no sample is above), ``intervals`` (their count) and ``intervals_s`` (up
        to :data:`MAX_INTERVALS` ``[start, end]`` pairs, s)."""
        return {"warn_above": self.warn_above, "min": self.lo, "max": self.hi, "mean": self.total / self.n,
                "samples": self.n, "samples_above": self.above, "fraction_above": self.above / self.n,
                "first_time_s": self.intervals[0][0] if self.intervals else None,
                "intervals": len(self.intervals), "intervals_s": self.intervals[:MAX_INTERVALS]}


def condition_summary(loads: Signal, warn_above: float) -> dict:
    """The :class:`Condition` summary of a whole wheel-load signal (its ``condition_number`` channel).

    Parameters
    ----------
    loads : Signal
        The wheel loads with their ``condition_number`` channel.
    warn_above : float
        The threshold (dimensionless).

    Returns
    -------
    dict
        As :meth:`Condition.result`.
    """
    condition = Condition(warn_above)
    condition.feed(loads.time, loads["condition_number"])
    return condition.result()


def _columns(source, file_names, units, names, path) -> dict:
    """Column index of every channel the job names, its unit checked (before any data is read)."""
    file_names = list(file_names)
    wanted = [*source.channels.values(), source.travel, *([source.rack] if source.rack else [])]
    absent = [c for c in wanted if c not in file_names]
    if absent:
        raise InputError(f"{path}: channel(s) {', '.join(absent)} named in the job's source are not in the file; "
                         f"its channels are: {', '.join(file_names)}")
    columns = {}
    for name, channel in (("travel", source.travel), ("rack", source.rack)):
        if channel is None:
            continue
        unit = units[file_names.index(channel)]
        if unit != "m":
            raise InputError(f"{path}: channel '{channel}' (source.{name}) is in '{unit or 'no unit'}'; a "
                             f"{name} in m (or mm, converted on reading) is needed")
        columns[name] = file_names.index(channel)
    for name in names:
        channel = source.channels[name]
        unit = units[file_names.index(channel)]
        if name not in source.calibration and unit != "N":
            raise InputError(f"{path}: channel '{channel}' (member {name}) is in '{unit or 'no unit'}' and "
                             f"has no [source.calibration.{name}]: give its sensitivity (unit per N) and "
                             "offset, or a channel in N")
        columns[name] = file_names.index(channel)
    return columns


def _position(data: np.ndarray, columns: dict, n: int) -> tuple[np.ndarray, np.ndarray]:
    travel = np.array(data[:, columns["travel"]], dtype=float)
    rack = np.array(data[:, columns["rack"]], dtype=float) if "rack" in columns else np.zeros(n)
    return travel, rack


def _calibrated(data: np.ndarray, columns: dict, source, names) -> np.ndarray:
    """R (n, members), N: each channel through its calibration line, R = (u - offset) / sensitivity."""
    out = np.empty((data.shape[0], len(names)))
    for k, name in enumerate(names):
        line = source.calibration.get(name)
        x = np.asarray(data[:, columns[name]], dtype=float)
        out[:, k] = x if line is None else (x - line.offset) / line.sensitivity
    return out


def _finite(data: np.ndarray, columns: dict, file_names, start: int, rate: float, t0: float, path) -> None:
    used = sorted(set(columns.values()))
    bad = ~np.isfinite(data[:, used])
    if bad.any():
        row, col = np.argwhere(bad)[0]
        sample = start + int(row)
        raise InputError(f"{path}: channel '{file_names[used[col]]}' is not finite (NaN or inf) at sample {sample}, "
                         f"t = {t0 + sample / rate:.6g} s")


def _signal(data: np.ndarray, names, raw: Signal) -> Signal:
    units = {"travel": "m", "rack": "m"}
    unit_of = dict(zip(WHEEL_LOADS, WHEEL_UNITS))
    return Signal(data, raw.rate, tuple(names), tuple(units.get(n, unit_of.get(n, "N")) for n in names), raw.t0)


__all__ = ["MAX_INTERVALS", "Condition", "condition_summary", "run_kinetostatic", "run_kinetostatic_streamed"]
