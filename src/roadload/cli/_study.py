"""``roadload study STUDY.toml``: a design study (DOE, sensitivity, GA) with a crash-safe journal;
``roadload batch JOB.toml ...``: ``roadload run`` over many job files, one summary table.

Both run on a local Dask cluster (``--workers`` processes, default 2), serially with
``--workers 1``, or on a running Dask scheduler (``--scheduler tcp://host:8786``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from roadload.cli._options import Force


def _progress():
    """A rich progress bar per stage (doe, morris, ga, final): done / running / failed.

    The GA's generations add up on one bar: each generation adds its designs to the total."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    bar = Progress(TextColumn("{task.description:<10}"), BarColumn(), MofNCompleteColumn(),
                   TextColumn("running {task.fields[running]}  failed {task.fields[failed]}"),
                   TimeElapsedColumn())
    groups: dict[str, dict] = {}

    def update(stage: str, done: int, running: int, failed: int, total: int) -> None:
        name = stage.split("-")[0]
        group = groups.get(name)
        if group is None:
            group = groups[name] = {"task": bar.add_task(name, total=total, running=0, failed=0),
                                    "stage": stage, "base": 0, "base_failed": 0, "last": (0, 0, 0)}
        if stage != group["stage"]:  # the next generation: what the last one did stays counted
            done_before, failed_before, total_before = group["last"]
            group.update(stage=stage, base=group["base"] + total_before,
                         base_failed=group["base_failed"] + failed_before)
        group["last"] = (done, failed, total)
        bar.update(group["task"], total=group["base"] + total, completed=group["base"] + done,
                   running=running, failed=group["base_failed"] + failed)

    return bar, update


def _output_units(problem) -> dict[str, str]:
    """The unit of each evaluator output (the evaluators' docstrings say them; SI, as computed)."""
    units: dict[str, str] = {}
    for ev in problem.evaluators:
        kind = type(ev).__name__
        if kind in ("BumpStopForce", "PeakStaticLoad"):
            units[ev.name] = "N"
        elif kind == "CurveError":
            units[ev.name] = f"{ev.unit}^2"
        elif kind == "DynamicLoad":
            units[ev.name] = "N m" if str(getattr(ev, "component", "")).startswith("m") else "N"
        if kind in ("BumpStopLife", "DynamicLoad"):
            units[f"{ev.name}_damage"] = "per block"
            units[f"{ev.name}_hours"] = "h"
    return units


def _closing_lines(spec, result) -> str:
    """Baseline -> best of every output with its unit, and the best design's variables against the baseline."""
    if result.best is None or result.baseline is None:
        return "no best design (no feasible evaluation): see the journal and results/ for the reasons"
    units = _output_units(spec.problem)
    lines = ["outputs (baseline -> best):"]
    for key, value in result.baseline.outputs.items():
        best = result.best.outputs.get(key, float("nan"))
        lines.append(f"  {key}: {value:.6g} -> {best:.6g} {units.get(key, '')}".rstrip())
    lines.append("best design (baseline -> best):")
    for v in spec.problem.space.variables:
        value = result.best.design.get(v.name, v.baseline)
        lines.append(f"  {v.name}: {v.baseline:.6g} -> {value:.6g} {v.unit}".rstrip())
    return "\n".join(lines)


def register(app: typer.Typer) -> None:
    @app.command("study")
    def study(
        study_file: Annotated[Path, typer.Argument(help="Study file (TOML), e.g. examples/studies/dw_bump_steer.toml")],
        out: Annotated[Path, typer.Option("--out", help="Output folder: journal.sqlite and results/")] = Path(
            "study_out"),
        scheduler: Annotated[str | None, typer.Option("--scheduler", help="Dask scheduler address tcp://...")] = None,
        workers: Annotated[int, typer.Option("--workers", help="Local worker processes (1: serial)")] = 2,
        quiet: Annotated[bool, typer.Option("--quiet", help="No progress bar")] = False,
        force: Force = False,
    ) -> None:
        """Run a design study; a killed study restarted with the same --out resumes from its journal.
        OUT/results (tables, plots, summary.json and report.html) is written when the study ends."""
        from roadload._io import prepare_folder
        from roadload.report import write_report
        from roadload.study._execute import make_executor
        from roadload.study._journal import Journal
        from roadload.study._output import write_study
        from roadload.study._runner import run_study
        from roadload.study._study_file import load_study

        spec = load_study(study_file)
        prepare_folder(out, (study_file,), force)
        executor = make_executor(scheduler, workers)
        bar, update = _progress()
        try:
            with Journal(Path(out) / "journal.sqlite", spec.fingerprint) as journal:
                if quiet:
                    result = run_study(spec, journal, executor)
                else:
                    with bar:
                        result = run_study(spec, journal, executor, progress=update)
                # the report is built in the staging folder: OUT/results appears with its report.html
                target = write_study(spec, result, journal.records(), out, finish=write_report)
        finally:
            executor.close()
        typer.echo(f"results in {target}, report {target / 'report.html'}")
        typer.echo(_closing_lines(spec, result))

    @app.command("batch")
    def batch(
        jobs: Annotated[list[Path], typer.Argument(help="Job files (TOML) of roadload run")],
        out: Annotated[Path, typer.Option("--out", help="Output folder: a results folder per job, summary.csv, "
                                                        "report.html")] = Path(
            "batch_out"),
        scheduler: Annotated[str | None, typer.Option("--scheduler", help="Dask scheduler address tcp://...")] = None,
        workers: Annotated[int, typer.Option("--workers", help="Local worker processes (1: serial)")] = 2,
        keep_going: Annotated[bool, typer.Option(
            "--keep-going/--fail-fast",
            help="--keep-going (default): a failed job is a row of summary.csv with its reason and the other "
                 "jobs still run; --fail-fast: no job starts after the first failure (the rest are 'not run'). "
                 "Either way the exit code is 1 when any job failed, 0 when all ran.")] = True,
        force: Force = False,
    ) -> None:
        """Run many job files in parallel and collect one summary table (summary.csv) and the batch's
        report.html (damage per job and channel, summed; peaks over the jobs); exit 1 naming the failed
        jobs when any failed."""
        from roadload._io import atomic_write_text
        from roadload.jobs._batch import run_batch, write_batch_report
        from roadload.study._execute import make_executor

        executor = make_executor(scheduler, workers)
        bar, update = _progress()
        try:
            with bar:
                table = run_batch(jobs, out, executor, progress=update, keep_going=keep_going, force=force)
        finally:
            executor.close()
        atomic_write_text(Path(out) / "summary.csv", table.to_csv(index=False))
        write_batch_report(table, out)  # damage per job and channel, summed; peaks over the jobs
        failed = table[table["status"] == "failed"]
        skipped = int((table["status"] == "not run").sum())
        typer.echo(f"{len(table)} job(s), {len(failed)} failed" + (f", {skipped} not run" if skipped else "")
                   + f"; summary in {Path(out) / 'summary.csv'}")
        if len(failed):
            for job, reason in zip(failed["job"], failed["reason"], strict=True):
                typer.echo(f"roadload: failed: {job}: {' '.join(str(reason).split())}", err=True)
            raise typer.Exit(1)
