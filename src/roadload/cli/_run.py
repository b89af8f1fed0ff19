"""``roadload run JOB.toml``: the whole chain of a job file, into a results folder.

A job file naming corners (``[corners.<name>]``), several measurement files (laps) or a
``[schedule]`` is a schedule: its pieces (one corner on one lap each) run in parallel, on local
worker processes (``--workers``, default 2: the study's process executor) or on a running Dask
scheduler (``--scheduler tcp://host:8786``), on the executors ``roadload study`` and ``roadload batch`` use.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from roadload.cli._options import Force


def register(app: typer.Typer) -> None:
    app.command("run")(run)


def run(
    job_file: Annotated[Path, typer.Argument(help="job file (TOML)")],
    out: Annotated[Path | None, typer.Option("--out", "-o", help="results folder")] = None,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="no progress bars, no closing line")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="print summary.json on stdout and nothing else")] = False,
    scheduler: Annotated[str | None, typer.Option(
        "--scheduler", help="a schedule's pieces on this Dask scheduler (tcp://...)")] = None,
    workers: Annotated[int | None, typer.Option(
        "--workers", help="a schedule's pieces on this many local worker processes (default 2)")] = None,
    force: Force = False,
) -> None:
    """Run a job: excitation -> conditioning -> model -> evaluation -> results folder with report.html.

    [model] kind is one corner ("suspension", on a wheel-centre measurement or a road), "quarter_car",
    "kinetostatic" (measured member forces), "wheel_loader", or "vehicle": the full multibody car of a
    vehicle file driven over a [source] kind = "surface" road, loads at every joint of its four corners
    (docs/job_file.md describes each).

    A schedule (corners, laps) runs every corner on every lap, sums the damage over the laps and
    writes one results folder: a subfolder per corner and lap, the totals in summary.json and
    damage.csv, and a report.html that compares the corners."""
    from rich.console import Console

    from roadload import jobs
    from roadload._io import check_results_target, read_toml
    from roadload.cli._progress import StageProgress, compile_notice

    console = Console(stderr=True, quiet=quiet or as_json)
    kinetostatic = False  # a member-forces job: say where J was ill-conditioned
    if jobs.is_schedule(read_toml(job_file, "job file")):
        schedule = jobs.load_schedule(job_file)  # every file, channel and model checked: nothing simulated yet
        target = Path(out) if out is not None else Path("results") / schedule.name
        check_results_target(target, schedule.inputs, force)
        compile_notice("mbs", quiet or as_json)
        executor = _executor(scheduler, workers)
        try:
            with StageProgress(console) as progress:
                target = jobs.run(schedule, target, progress=progress, force=force, executor=executor)
        finally:
            executor.close()
    else:
        job = jobs.load_job(job_file)
        jobs.check_job(job)  # every channel and curve name against the model file: a typo fails here, in a second
        kinetostatic = job.model is not None and job.model.kind == "kinetostatic"
        if job.model is not None:  # the bad-input errors first, then why the first run is slow
            check_results_target(Path(out) if out is not None else Path("results") / job.name, job.input_files(),
                                 force)
            compile_notice("quarter_car" if job.model.kind == "quarter_car" else "mbs", quiet or as_json)
        with StageProgress(console) as progress:
            target = jobs.run(job, out, progress=progress, force=force)
    if as_json:
        typer.echo((target / "summary.json").read_text(encoding="utf-8"), nl=False)
    console.print(f"[green]done[/green]: results in {target}, report {target / 'report.html'}")
    if kinetostatic:
        _conditioning_line(console, target)


def _executor(scheduler: str | None, workers: int | None):
    """The study's executor for a schedule's pieces: local worker processes (forked, so the compiled
    kernels come with them; no cluster to start), or a Dask scheduler's workers."""
    from roadload.study import ProcessExecutor
    from roadload.study._execute import make_executor

    if scheduler is not None:
        return make_executor(scheduler, workers or 2)
    return ProcessExecutor(2 if workers is None else workers)


def _conditioning_line(console, target: Path) -> None:
    """Say where the member-forces estimate W = J^T R was ill-conditioned (summary.json's count)."""
    import json

    block = json.loads((target / "summary.json").read_text(encoding="utf-8"))["kinetostatic"]["condition"]
    if block["samples_above"]:
        console.print(f"[yellow]warning[/yellow]: J ill-conditioned (cond > {block['warn_above']:g}) at "
                      f"{block['samples_above']} of {block['samples']} samples in {block['intervals']} interval(s), "
                      f"first at t = {block['first_time_s']:g} s: see the report's 'Wheel loads from member forces'")
