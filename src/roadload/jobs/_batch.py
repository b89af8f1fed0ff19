"""Batches: ``roadload run`` over many job files on the study's executors, one summary table.

Each job file is loaded (:func:`roadload.jobs._schema.load_job`), run
(:func:`roadload.jobs._pipeline.run_job`) and written to ``OUT/<job file stem>/``
(:func:`roadload.jobs._output.write_results`, atomically) on a worker; the worker returns one row
of numbers from the run's summary (dotted keys, e.g. ``channels.wheel_center_displacement.z.rms``).
A job whose results folder already holds a ``summary.json`` is not run again (a restarted batch
picks up where it stopped); a job that fails is a row with its reason, the batch goes on.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import pandas as pd

from roadload.errors import InputError, RoadloadError


def flatten(summary: dict, prefix: str = "") -> dict[str, float]:
    """Numeric leaves of a nested summary as {dotted.key: value}."""
    row: dict[str, float] = {}
    for key, value in summary.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            row.update(flatten(value, name + "."))
        elif isinstance(value, (int, float)) and not isinstance(value, bool):
            row[name] = float(value)
    return row


def run_one(out_dir: str, paths: list[str]) -> list[dict]:
    """Run the job files ``paths`` (a chunk) and return their summary rows."""
    from roadload.jobs._output import write_results
    from roadload.jobs._pipeline import run_job
    from roadload.jobs._schema import load_job

    rows = []
    for path in paths:
        start = time.perf_counter()
        target = Path(out_dir) / Path(path).stem
        row = {"job": str(path), "results": str(target)}
        try:
            job = load_job(path)
            result = run_job(job)
            write_results(result, target)
            row.update(status="ok", reason="", **flatten(json.loads((target / "summary.json").read_text())))
        except (RoadloadError, ValueError, ArithmeticError, OSError) as exc:
            row.update(status="failed", reason=f"{type(exc).__name__}: {exc}")
        row["wall_time"] = time.perf_counter() - start
        rows.append(row)
    return rows


def _finished_row(path: str, out_dir: Path) -> dict | None:
    target = out_dir / Path(path).stem
    summary = target / "summary.json"
    if not summary.is_file():
        return None
    return {"job": str(path), "results": str(target), "status": "ok", "reason": "", "wall_time": 0.0,
            **flatten(json.loads(summary.read_text()))}


def run_batch(paths, out: str | Path, executor, progress=None) -> pd.DataFrame:
    """Run every job file (in parallel on ``executor``) and return the summary table (one row each).

    Parameters
    ----------
    paths : iterable of str or pathlib.Path
        The job files (TOML); their file names (without suffix) must differ.
    out : str or pathlib.Path
        Folder that receives one results folder per job, named after the job file. A job whose
        results folder already holds a ``summary.json`` is not run again (a batch resumes).
    executor : SerialExecutor or DaskExecutor
        Where the jobs run (:func:`roadload.study.make_executor`).
    progress : callable, optional
        Called as ``progress("batch", done, remaining, failed, total)`` before the first job and after
        each one finishes; default silent.
    """
    out = Path(out)
    paths = [str(p) for p in paths]
    stems = [Path(p).stem for p in paths]
    if len(set(stems)) != len(stems):
        raise InputError("two job files share a name; their results folders would collide: "
                         f"{', '.join(sorted({s for s in stems if stems.count(s) > 1}))}")
    out.mkdir(parents=True, exist_ok=True)
    rows = {p: _finished_row(p, out) for p in paths}
    pending = [p for p in paths if rows[p] is None]
    done, failed, total = len(paths) - len(pending), 0, len(paths)
    report = progress or (lambda *_: None)
    report("batch", done, len(pending), failed, total)
    for chunk_rows in executor.map_chunks(run_one, str(out), [[p] for p in pending], ()):
        for row in chunk_rows:
            rows[row["job"]] = row
            done += 1
            failed += row["status"] != "ok"
        report("batch", done, total - done, failed, total)
    return pd.DataFrame([rows[p] for p in paths])
