"""roadload.jobs: job files (TOML) and the chain they run, written into a results folder.

>>> from roadload import jobs
>>> jobs.run("examples/quarter_car_road.toml", "results/quarter_car_road")   # doctest: +SKIP
PosixPath('results/quarter_car_road')

* :func:`run`: a job file (or a loaded :class:`Job`) run and written in one call, the work of
  ``roadload run``;
* :func:`load_job` reads and validates a job file, :func:`check_job` checks every channel and S-N
  curve it names against the model file without running it, :func:`run_job` runs its stages and returns a
  :class:`RunResult` (nothing written), :func:`write_results` writes a results folder atomically
  with its ``report.html``;
* :func:`run_batch`: many job files on a study executor (serial or Dask), one summary table;
* schedules: a job file naming ``[corners.<name>]``, several measurement files (laps) or a
  ``[schedule]`` is run corner by corner and lap by lap (:func:`load_schedule`, :func:`run_schedule`),
  into one results folder with the damage summed over the laps and one report comparing the corners.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from roadload._lazy import lazy_exports
from roadload.jobs._schema import Job, load_job

if TYPE_CHECKING:
    from roadload.jobs._schedule import Schedule

#: where each public name lives, imported on first use: loading and checking a job file (``roadload run``
#: on a misspelt channel) does not pay for pandas, scipy.signal and the report
_HOME = {"run_batch": "_batch", "check_job": "_fatigue", "write_results": "_output", "RunResult": "_pipeline",
         "run_job": "_pipeline", "Piece": "_schedule", "Schedule": "_schedule", "is_schedule": "_schedule",
         "load_schedule": "_schedule", "run_schedule": "_schedule_run"}

__all__ = ["Job", "Piece", "RunResult", "Schedule", "check_job", "is_schedule", "load_job", "load_schedule", "run",
           "run_batch", "run_job", "run_schedule", "write_results"]


def run(job: str | Path | Job | Schedule, out: str | Path | None = None, progress=None, force: bool = False,
        executor=None) -> Path:
    """Run a job file and write its results folder: the Python form of ``roadload run``.

    Parameters
    ----------
    job : str, Path, Job or Schedule
        The job file (TOML), or a job already loaded with :func:`load_job` (or a schedule with
        :func:`load_schedule`). A file naming corners, several measurement files or a
        ``[schedule]`` is a schedule: its pieces run on ``executor``.
    out : str or Path, optional
        The results folder (replaced atomically when the run is complete); default
        ``results/<job name>``.
    progress : callable, optional
        ``progress(message, fraction)`` told of each stage, file and report section.
    force : bool
        Replace ``out`` even when it is a non-empty folder roadload did not write (no stamp
        file); a folder holding the job's inputs is refused all the same.
    executor : object, optional
        A study executor (``map_chunks``: serial or Dask) for a schedule's pieces; default serial.

    Returns
    -------
    Path
        The results folder: one Parquet file per signal, ``summary.json`` and ``report.html``.

    Raises
    ------
    InputError
        Before anything is computed, when ``out`` may not be replaced (a folder roadload did not
        write, without ``force``; the current folder; a folder holding an input), or when the job
        names a channel or S-N curve its run would not have (:func:`check_job`).
    """
    from roadload._io import check_results_target, read_toml
    from roadload.jobs._fatigue import check_job
    from roadload.jobs._output import write_results
    from roadload.jobs._pipeline import run_job
    from roadload.jobs._schedule import Schedule, is_schedule, load_schedule
    from roadload.jobs._schedule_run import run_schedule

    if not isinstance(job, (Job, Schedule)) and is_schedule(read_toml(job, "job file")):
        job = load_schedule(job)
    if isinstance(job, Schedule):
        target = Path(out) if out is not None else Path("results") / job.name
        return run_schedule(job, target, executor=executor, progress=progress, force=force)
    if not isinstance(job, Job):
        job = load_job(job)
    inputs = job.input_files()
    target = Path(out) if out is not None else Path("results") / job.name
    check_results_target(target, inputs, force)  # before computing: refuse early, lose nothing
    check_job(job)  # every channel and curve name against the model file, before the record is opened
    from roadload.jobs._stream import run_streamed, streams

    if streams(job):
        return run_streamed(job, target, progress=progress, inputs=inputs, force=force)
    result = run_job(job, progress=progress)
    return write_results(result, target, progress=progress, inputs=inputs, force=force)


__getattr__, __dir__ = lazy_exports(__name__, _HOME, __all__, globals())
