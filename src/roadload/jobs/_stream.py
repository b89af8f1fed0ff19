"""The chain of a measured drive through a suspension corner, block by block, in constant memory.

A measurement driving a suspension model streams when its record is longer than
:data:`STREAM_ABOVE_S` or the job asks for it (``[outputs] block = seconds``): the file is read
in blocks (RPC III by groups, Parquet by row groups, CSV by lines, MDF4 by record ranges: no
format is read whole), conditioned in overlapping blocks (:mod:`roadload.signals._stream`: equal to the
whole-record filters within 1e-10 of the peak), driven through one multibody time loop carried
from block to block (:mod:`roadload.suspension._stream`), and every output is written as it is
produced: one Parquet row group per block and signal, the statistics gathered on the fly, and the
rainflow counts and damage of the job's channels by the evaluator the in-memory chain uses
(:mod:`roadload.jobs._fatigue`, fed each block; its counters count exactly as the whole-record count).
Everything goes into the staging folder of
:func:`roadload._io.results_folder`, so a run that fails or is stopped leaves nothing.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import numpy as np

from roadload._io import ParquetSink, results_folder, to_jsonable, write_json
from roadload.errors import InputError
from roadload.jobs._edges import EdgeZones, edge_zones, integration_f_low
from roadload.jobs._pipeline import RunResult, _suspension_reference, flip_signs
from roadload.jobs._schema import Job, MeasurementSource, MemberForcesSource

Progress = Callable[[str, float | None], None]

#: records longer than this stream by default (s)
STREAM_ABOVE_S = 600.0
#: default block length when streaming (s of data)
BLOCK_S = 60.0


def streams(job: Job, duration: float | None = None) -> bool:
    """True when ``job`` runs block by block: a measurement through a suspension model whose
    record lasts longer than :data:`STREAM_ABOVE_S` (or the job sets ``outputs.block``); likewise
    measured member forces through a kinetostatic model."""
    member_forces = isinstance(job.source, MemberForcesSource)  # user story 3 (roadload.jobs._kinetostatic)
    if not member_forces and (not isinstance(job.source, MeasurementSource) or job.model is None
                              or job.model.kind != "suspension"):
        return False
    if job.outputs.block is not None:
        return True
    if duration is None:
        duration = _open(job).duration
    return duration > STREAM_ABOVE_S


def _open(job: Job):
    return _reader(job.resolve(job.source.file), list(dict.fromkeys(job.source.channels.values())))


def _reader(path: Path, channels: list[str] | None = None):
    """A block reader of a measurement (or truth) file; ``channels``: the ones an MDF4 file is read for."""
    from roadload.signals._io_rpc3 import Rpc3Blocks

    if path.suffix.lower() in (".rsp", ".drv", ".tim", ".rpc"):
        reader = Rpc3Blocks(path)
        reader.t0 = 0.0
        return reader
    if path.suffix.lower() == ".parquet":
        from roadload.signals._readers import ParquetBlocks

        return ParquetBlocks(path)
    if path.suffix.lower() in (".csv", ".txt"):
        from roadload.signals._io_csv_blocks import CsvBlocks

        return CsvBlocks(path)
    if path.suffix.lower() in (".mf4", ".mdf"):
        from roadload.signals._io_mdf import Mdf4Blocks

        if channels is None:
            raise InputError(f"{path}: an MDF4 file is read in blocks for the job's source channels only; give the "
                             "truth as CSV, RPC III or Parquet")
        return Mdf4Blocks(path, channels)
    from roadload.signals._readers import _KNOWN

    raise InputError(f"{path}: unknown signal file type '{path.suffix}'; roadload reads {', '.join(_KNOWN)}")


class _Stats:
    """Running min, max, peak, mean and RMS of every channel of one signal."""

    def __init__(self, names, units) -> None:
        k = len(names)
        self.names, self.units = names, units
        self.n = 0
        self.lo, self.hi = np.full(k, np.inf), np.full(k, -np.inf)
        self.sum, self.sumsq = np.zeros(k), np.zeros(k)

    def feed(self, data: np.ndarray) -> None:
        self.n += data.shape[0]
        self.lo = np.minimum(self.lo, data.min(axis=0))
        self.hi = np.maximum(self.hi, data.max(axis=0))
        self.sum += data.sum(axis=0)
        self.sumsq += (data * data).sum(axis=0)

    def result(self) -> dict[str, dict[str, float]]:
        return {name: {"unit": self.units[i], "min": float(self.lo[i]), "max": float(self.hi[i]),
                       "peak": float(max(-self.lo[i], self.hi[i])), "mean": float(self.sum[i] / self.n),
                       "rms": float(np.sqrt(self.sumsq[i] / self.n))} for i, name in enumerate(self.names)}


def run_streamed(job: Job, target: str | Path, progress: Progress | None = None, inputs=(),
                 force: bool = False) -> Path:
    """Run a measurement-through-suspension job block by block and write its results folder.

    Parameters
    ----------
    job : Job
        A job with a measurement source and a suspension model.
    target : str or Path
        The results folder (replaced atomically when the run is complete).
    progress : callable, optional
        ``progress(message, fraction)``: the simulation stage reports simulated time / total
        and the time it still needs.
    inputs : iterable of path
        The files the job reads (a results folder never holds one).
    force : bool
        Replace a non-empty folder roadload did not write.

    Returns
    -------
    Path
        The results folder.
    """
    from roadload import suspension
    from roadload.jobs._fatigue import ChannelFatigue, check_job
    from roadload.report import write_report
    from roadload.signals._filters import design_sos
    from roadload.signals._io_rpc3 import Rpc3Writer
    from roadload.signals._stream import check_frequency_method, integrate_highpass, zero_phase
    from roadload.suspension._stream import StreamedCorner

    if isinstance(job.source, MemberForcesSource):  # member forces -> wheel loads, block by block
        from roadload.jobs._kinetostatic import run_kinetostatic_streamed

        return run_kinetostatic_streamed(job, target, progress, inputs, force)
    step = progress or (lambda _message, _fraction=None: None)
    source, cond, spec, outputs = job.source, job.conditioning, job.model, job.outputs
    check_job(job)  # every channel and curve name against the model file, before anything runs
    target = Path(target)
    step("excitation", None)
    reader = _open(job)
    path = reader.path
    wanted = dict(source.channels)
    missing = [ch for ch in wanted.values() if ch not in reader.names]
    if missing:
        raise InputError(f"{path}: channel(s) {', '.join(missing)} named in the job's source.channels are not "
                         f"in the file; its channels are: {', '.join(reader.names)}")
    cols = [reader.names.index(c) for c in wanted.values()]
    axes = list(wanted)
    signs = flip_signs(axes, source.flip) if source.flip else None
    rate, t0, n_total = reader.rate, float(getattr(reader, "t0", 0.0)), reader.n_samples
    duration = (n_total - 1) / rate
    if spec.rate is not None and spec.rate != rate:
        raise InputError(f"model.rate = {spec.rate:g} Hz: a streamed run integrates at the record's rate "
                         f"({rate:g} Hz); leave model.rate out or resample the record first")
    block = int(round((outputs.block or BLOCK_S) * rate))
    # the edge zones are known from the sample count before the run: the figures take the trusted rows
    zones = edge_zones(job, rate, n_total, str(path))
    trusted_lo, trusted_hi = zones.rows(rate, n_total)
    acceleration = source.quantity == "acceleration"
    integrate = acceleration and cond.integrate
    if integrate and cond.integration_method == "frequency":
        check_frequency_method(duration, str(path))

    def measured():
        for start, data in reader.blocks(block):
            data = np.ascontiguousarray(data[:, cols])
            bad = ~np.isfinite(data)
            if bad.any():
                row, col = np.argwhere(bad)[0]
                sample = start + int(row)
                raise InputError(f"{path}: channel '{list(wanted.values())[col]}' is not finite (NaN or inf) at "
                                 f"sample {sample}, t = {t0 + sample / rate:.6g} s (block {start // block + 1})")
            yield start, [data if signs is None else data * signs]

    band = cond.bandpass
    sos = design_sos("bandpass", band, rate, cond.order) if band is not None else None

    def conditioned():
        return zero_phase(measured(), sos) if sos is not None else measured()

    f_low = integration_f_low(job)
    if not integrate:
        stream = conditioned()
    elif cond.integration_method == "highpass":
        stream = integrate_highpass(conditioned, rate, 2, f_low)
    else:  # the frequency-domain integration needs the whole record: one block
        stream = _whole_record(conditioned(), rate, f_low)

    prefix = "wheel_center_a" if acceleration else "wheel_center_"
    drive_names = [f"wheel_center_{a}" for a in axes]
    usable = [c for c in ("wheel_center_z", "wheel_center_x", "wheel_center_y") if c in drive_names]
    if "wheel_center_z" not in usable:
        raise InputError(f"the suspension model needs the wheel-centre displacement 'wheel_center_z'; the job's "
                         f"source gives the axes {', '.join(axes)}")
    drive_cols = [drive_names.index(c) for c in usable]
    susp = suspension.load(job.resolve(spec.file))
    if not spec.bushings:
        susp = replace(susp, bushings={})
    corner = StreamedCorner(susp, usable, side=spec.side, frame=spec.frame, outputs=spec.elements, xy=spec.xy,
                            rho_inf=spec.rho_inf, tol=spec.newton_tol)

    def drive():
        for start, arrays in stream:
            yield start, [*arrays, arrays[-1][:, drive_cols]]

    groups = {"measured": ([f"{prefix}{a}" for a in axes], source_units(reader, cols, acceleration), 0)}
    if sos is not None:
        groups["conditioned"] = (groups["measured"][0], groups["measured"][1], 1)
    if integrate:
        groups["wheel_center_displacement"] = (drive_names, ["m"] * len(axes), len(groups))
    result = RunResult(job=job)
    result.summary["job"] = {"name": job.name, "source": "measurement", "model": "suspension", "plots": outputs.plots}
    result.summary["measurement"] = {"file": source.file, "rate_hz": rate, "duration_s": duration, "channels": wanted,
                                     **({"flip": list(source.flip)} if source.flip else {})}
    if band is not None:
        result.summary["conditioning"] = {"bandpass_hz": list(band), "order": cond.order, "zero_phase": True}
    if integrate:
        result.summary.setdefault("conditioning", {})["integration"] = {"method": cond.integration_method,
                                                                        "f_low_hz": f_low}
    result.summary["streaming"] = {"block_s": block / rate, "blocks": -(-n_total // block),
                                   "float32": outputs.float32}
    result.summary["edges"] = zones.summary(t0)
    truth = _TruthStream(job, zones, sos, block, axes) if outputs.truth else None
    compared = len(groups) - 1  # the conditioned displacement's place among the conditioning arrays
    stats: dict[str, _Stats] = {}
    drift = {"pos": 0.0, "vel": 0.0, "iters": 0.0, "err": 0.0, "n": 0}
    counted: ChannelFatigue | None = None
    rsp: dict = {}
    peaks: dict[str, np.ndarray] = {}  # whole-record peaks of the RPC III histories (their int16 scale)
    wall0 = time.perf_counter()
    with results_folder(target, inputs, force) as folder:
        sink = ParquetSink(folder, rate, t0, float32=outputs.float32)
        step("multibody simulation", 0.0)
        for start, arrays, loads, mon in corner.run(drive(), rate, t0, spec.fade_in):
            if not stats:  # the first block fixes every signal's channels
                order = _order(groups, loads)
                for name in order:
                    names, units = (groups[name][:2] if name in groups else corner.element_channels()[name[6:]])
                    stats[name] = _Stats(tuple(names), tuple(units))
                    sink.open(name, names, units)
                    if outputs.rpc3 and name.startswith("loads_"):  # int16 needs the peaks: float32 first
                        rsp[name] = Rpc3Writer(folder / f"{name}.rsp", names, units, rate)
                if outputs.rainflow or outputs.fatigue:
                    counted = ChannelFatigue(job, {n: (stats[n].names, stats[n].units) for n in order},
                                             expected_samples=max(trusted_hi - trusted_lo, 0))
            values = {name: arrays[groups[name][2]] for name in groups}
            values.update({f"loads_{el}": block_loads for el, block_loads in loads.items()})
            lo, hi = max(trusted_lo - start, 0), min(trusted_hi - start, arrays[0].shape[0])
            for name, data in values.items():
                if hi > lo:  # statistics over the trusted rows only (jobs/_edges.py)
                    stats[name].feed(data[lo:hi])
                sink.write(name, start, data)
                if name in rsp:
                    rsp[name].write(data)
                    peaks[name] = np.maximum(peaks.get(name, 0.0), np.abs(data).max(axis=0))
            if counted is not None and hi > lo:  # rainflow over the trusted rows only
                for name in counted.signals:
                    counted.feed(name, values[name][lo:hi])
            if truth is not None:
                truth.feed(start, arrays[compared])
            drift["pos"] = max(drift["pos"], float(mon[:, 0].max()))
            drift["vel"] = max(drift["vel"], float(mon[:, 1].max()))
            drift["err"] = max(drift["err"], float(mon[:, 3].max()))
            drift["iters"] += float(mon[:, 2].sum())
            drift["n"] += mon.shape[0]
            done = (start + mon.shape[0] - 1) / rate
            elapsed = time.perf_counter() - wall0
            eta = elapsed * (duration - done) / done if done > 0 else float("nan")
            step(f"multibody simulation: {done:.0f} / {duration:.0f} s simulated, ETA {eta:.0f} s",
                 min(1.0, done / duration) if duration > 0 else 1.0)
        sink.close()
        for name, writer in rsp.items():
            writer.close()
            if outputs.rpc3 == "int16":
                _to_int16(writer.path, peaks[name], block)
        step("evaluation", None)
        result.summary["model"] = {"kind": "suspension", "file": spec.file, "template": susp.template,
                                   "side": spec.side, "frame": spec.frame, "bushings": sorted(susp.bushings),
                                   "integrator": {"method": "generalized-alpha, index 3, scaled",
                                                  "rho_inf": spec.rho_inf, "rate_hz": rate}}
        elements = {name[6:]: stats[name].result() for name in stats if name.startswith("loads_")}
        result.summary["loads"] = {
            "frame": spec.frame, "ignored_drive_channels": list(corner.ignored), "elements": elements,
            "constraint_drift": {"max_position_residual": drift["pos"], "max_velocity_residual": drift["vel"],
                                 "mean_newton_iterations": drift["iters"] / drift["n"],
                                 "max_local_error_estimate": drift["err"]}}
        _suspension_reference(susp, spec, result)
        result.summary["channels"] = {name: s.result() for name, s in stats.items()}
        if truth is not None:
            result.summary["truth"] = truth.result()
        if counted is not None:
            result.summary["rainflow"], tables = counted.result()
            result.tables.update(tables)
        for name, frame in result.tables.items():
            (folder / f"{name}.parquet").parent.mkdir(exist_ok=True)  # rainflow/<channel>.range_mean
            frame.to_parquet(folder / f"{name}.parquet", index=False)
        write_json(folder / "summary.json", to_jsonable(result.summary))
        write_report(folder, progress)
    return target


def _to_int16(path: Path, peaks: np.ndarray, block: int) -> None:
    """Rewrite a float32 RPC III file as int16 with one scale a channel (its whole-record peak / 32752
    counts)."""
    from roadload.signals._io_rpc3 import INT_FULL_SCALE, Rpc3Blocks, Rpc3Writer

    source = Rpc3Blocks(path)
    scales = np.where(peaks > 0, peaks / INT_FULL_SCALE, 1.0)
    # the float32 values round up by at most half a float32 ulp: a scale 1e-7 larger keeps them in range
    writer = Rpc3Writer(path.with_name(f".{path.stem}.int16.rsp"), source.names, source.units, source.rate,
                        data_type="int16", scales=scales * (1.0 + 1e-7))
    for _, data in source.blocks(block):
        writer.write(data)
    writer.close()
    writer.path.replace(path)


def source_units(reader, cols, acceleration: bool) -> list[str]:
    """The SI units of the selected channels."""
    return [reader.units[c] for c in cols]


def _order(groups: dict, loads: dict) -> list[str]:
    """Result order as the in-memory chain gives it: displacement, ball joints, other elements, the rest."""
    first = [g for g in ("wheel_center_displacement",) if g in groups]
    ball = [f"loads_{n}" for n in ("uca_outer", "lca_outer") if n in loads]
    rest = [f"loads_{n}" for n in loads if f"loads_{n}" not in ball]
    return first + ball + rest + [g for g in groups if g not in first]


def _whole_record(blocks, rate: float, f_low: float):
    """The frequency-domain integration of the whole (short) record, handed on as one block."""
    from roadload.signals._integrate import _integrate_frequency

    parts = list(blocks)
    arrays = [np.concatenate([a[i] for _, a in parts]) for i in range(len(parts[0][1]))]
    yield 0, [*arrays, _integrate_frequency(arrays[-1], rate, 2, f_low)]


class _TruthStream:
    """The truth file (``outputs.truth``) read and band-passed in blocks beside the record, and the
    conditioned displacement's error against it (:class:`roadload.jobs._edges.TruthError`)."""

    def __init__(self, job: Job, zones: EdgeZones, sos, block: int, axes: list[str]) -> None:
        from roadload.jobs._edges import TruthError, check_truth, check_truth_shape, truth_channels
        from roadload.signals._stream import zero_phase

        self.job, self.zones = job, zones
        path = job.resolve(job.outputs.truth)
        reader = _reader(path)
        cols = check_truth(job, reader.names, reader.units, path)
        check_truth_shape(path, reader.rate, reader.n_samples, zones)
        self.channels = truth_channels(job)
        self.cols = [axes.index(a) for a in self.channels]
        raw = ((start, [np.ascontiguousarray(data[:, cols])]) for start, data in reader.blocks(block))
        self._blocks = iter(zero_phase(raw, sos) if sos is not None else raw)
        self._buffer = np.empty((0, len(cols)))
        self.errors = TruthError([f"wheel_center_{a}" for a in self.channels], zones)

    def feed(self, start: int, conditioned: np.ndarray) -> None:
        """Compare the record's rows ``start ...`` (all its axes) with the truth's same rows."""
        n = conditioned.shape[0]
        while self._buffer.shape[0] < n:
            _, arrays = next(self._blocks)
            self._buffer = np.concatenate([self._buffer, arrays[-1]])
        rows, self._buffer = self._buffer[:n], self._buffer[n:]
        self.errors.feed(start, conditioned[:, self.cols], rows)

    def result(self) -> dict:
        from roadload.jobs._edges import truth_summary

        return truth_summary(self.job, self.errors.result(), self.channels)
