"""Batches: ``roadload run`` over many job files on the study's executors, one summary table.

Each job file is loaded (:func:`roadload.jobs._schema.load_job`; a schedule of corners and laps by
:func:`roadload.jobs._schedule.load_schedule`), run and written to ``OUT/<job file stem>/`` by
:func:`roadload.jobs.run` (the single job's door: in memory, or streamed when the record is long;
atomically) on a worker; the worker returns one row of numbers from the run's summary (dotted keys,
e.g. ``channels.wheel_center_displacement.z.rms``). When the batch ends, :func:`write_batch_report`
adds the batch's totals (``summary.json``, ``damage.csv``: damage per job and channel, summed; peaks
over the jobs) and its ``report.html``, the page of a schedule with the jobs as its laps.
A job whose results folder already holds a ``summary.json`` is not run again (a restarted batch
picks up where it stopped); a job that fails is a row with its reason and, with ``keep_going``
(the default), the batch goes on; without it no further job is started after the first failure and
the jobs not run are rows with status ``not run``.

``OUT`` itself is a folder roadload fills in place (:func:`roadload._io.prepare_folder`: stamped,
refused when it holds another's files), each job's folder a results folder that may replace only a
folder roadload wrote.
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


def run_one(out_dir: str, paths: list[str], force: bool = False) -> list[dict]:
    """Run the job files ``paths`` (a chunk) and return their summary rows.

    Parameters
    ----------
    out_dir : str
        The batch's folder; each job writes ``out_dir/<job file stem>``.
    paths : list of str
        The job files of this chunk.
    force : bool
        Replace a job's folder even when roadload did not write it.

    Returns
    -------
    list of dict
        One row per job: ``job``, ``results``, ``status`` (``ok`` or ``failed``), ``reason``,
        the summary's numbers and ``wall_time`` (s).
    """
    from roadload._io import check_results_target, read_toml
    from roadload.jobs import run
    from roadload.jobs._schedule import is_schedule, load_schedule
    from roadload.jobs._schema import load_job

    rows = []
    for path in paths:
        start = time.perf_counter()
        target = Path(out_dir) / Path(path).stem
        row = {"job": str(path), "results": str(target)}
        try:
            if is_schedule(read_toml(path, "job file")):  # corners and laps: its pieces run here, one by one
                job = load_schedule(path)
                inputs = job.inputs
            else:
                job = load_job(path)
                inputs = [Path(path), *job.input_files()]
            check_results_target(target, inputs, force)
            run(job, target, force=force)  # the single job's door: in memory, or streamed when long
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


def run_batch(paths, out: str | Path, executor, progress=None, keep_going: bool = True,
              force: bool = False) -> pd.DataFrame:
    """Run every job file (in parallel on ``executor``) and return the summary table (one row each).

    Parameters
    ----------
    paths : iterable of path
        The job files; their stems name their results folders, so they must differ.
    out : str or Path
        The batch's folder (created and stamped; refused when it holds files roadload did not
        write, unless ``force``).
    executor : object
        A study executor (``map_chunks``): serial or Dask.
    progress : callable, optional
        ``progress(stage, done, running, failed, total)``.
    keep_going : bool
        True: a failed job does not stop the others. False: no job is started after the first
        failure; the jobs not run get status ``not run``.
    force : bool
        Accept a non-empty ``out`` (and job folders) roadload did not write.

    Returns
    -------
    pandas.DataFrame
        One row per job, in the order of ``paths``; ``status`` is ``ok``, ``failed`` or ``not run``.
    """
    from roadload._io import prepare_folder

    out = Path(out)
    paths = [str(p) for p in paths]
    stems = [Path(p).stem for p in paths]
    if len(set(stems)) != len(stems):
        raise InputError("two job files share a name; their results folders would collide: "
                         f"{', '.join(sorted({s for s in stems if stems.count(s) > 1}))}")
    prepare_folder(out, paths, force)
    rows = {p: _finished_row(p, out) for p in paths}
    pending = [p for p in paths if rows[p] is None]
    done, failed, total = len(paths) - len(pending), 0, len(paths)
    report = progress or (lambda *_: None)
    report("batch", done, len(pending), failed, total)
    def crashed(path, reason, _force):  # a job that killed its worker process: a failed row, the batch goes on
        return [{"job": path, "results": str(out / Path(path).stem), "status": "failed", "reason": reason,
                 "wall_time": 0.0}]

    results = executor.map_chunks(run_one, str(out), [[p] for p in pending], (force,), crashed=crashed)
    for chunk_rows in results:
        for row in chunk_rows:
            rows[row["job"]] = row
            done += 1
            failed += row["status"] != "ok"
        report("batch", done, total - done, failed, total)
        if failed and not keep_going:
            break
    for p in paths:
        if rows[p] is None:
            rows[p] = {"job": p, "results": str(out / Path(p).stem), "status": "not run",
                       "reason": "not started: an earlier job failed (--fail-fast)", "wall_time": 0.0}
    return pd.DataFrame([rows[p] for p in paths])


def batch_summary(table: pd.DataFrame) -> dict:
    """The batch's totals, read from each finished job's summary.json: damage per job and channel, summed;
    peaks as the largest over the jobs (:func:`roadload.jobs._totals.totals`; a batch is one group, ``jobs``).

    Parameters
    ----------
    table : pandas.DataFrame
        What :func:`run_batch` returned (``job``, ``results``, ``status``, ``reason``).

    Returns
    -------
    dict
        A ``summary.json`` of the schedule form (``schedule`` with ``kind = "batch"``, ``damage``,
        ``peaks``); failed and not-run jobs are listed in ``schedule.failed`` and left out of the totals.
    """
    from roadload.jobs._totals import scale_factor, totals

    ok = table[table["status"] == "ok"]
    stems = [Path(p).stem for p in ok["job"]]
    summaries = {("jobs", Path(p).stem): json.loads((Path(r) / "summary.json").read_text(encoding="utf-8"))
                 for p, r in zip(ok["job"], ok["results"])}
    factor, statement = scale_factor({}, len(stems), item="job")
    damage, peaks = totals(summaries, ["jobs"], stems, factor)
    failed = [{"job": Path(p).stem, "reason": " ".join(str(r).split())}
              for p, r, s in zip(table["job"], table["reason"], table["status"]) if s != "ok"]
    return {"schedule": {"kind": "batch", "name": f"batch of {len(table)} job(s)", "item": "job", "corners": {},
                         "laps": [{"name": Path(p).stem, "file": str(p)} for p in ok["job"]],
                         "pieces": [{"corner": "jobs", "lap": s, "folder": s} for s in stems],
                         "failed": failed, "scaling": {"factor": factor, "statement": statement}},
            "damage": damage, "peaks": peaks}


def write_batch_report(table: pd.DataFrame, out: str | Path) -> Path:
    """Write the batch's ``summary.json`` (totals), ``damage.csv`` and ``report.html`` into its folder.

    Parameters
    ----------
    table : pandas.DataFrame
        What :func:`run_batch` returned.
    out : str or Path
        The batch's folder (each job's results in ``out/<job file stem>``).

    Returns
    -------
    Path
        The report.
    """
    from roadload._io import atomic_write_text, write_json
    from roadload.jobs._schedule_run import damage_table
    from roadload.report import write_report

    out = Path(out)
    summary = batch_summary(table)
    write_json(out / "summary.json", summary)
    atomic_write_text(out / "damage.csv", damage_table(summary).to_csv(index=False))
    return write_report(out)
