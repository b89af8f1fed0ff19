"""``roadload run JOB.toml``: the whole chain of a job file, into a results folder."""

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
    force: Force = False,
) -> None:
    """Run a job: excitation -> conditioning -> model -> evaluation -> results folder with report.html."""
    from rich.console import Console

    from roadload import jobs
    from roadload._io import check_results_target
    from roadload.cli._progress import StageProgress, compile_notice

    console = Console(stderr=True, quiet=quiet or as_json)
    job = jobs.load_job(job_file)
    jobs.check_job(job)  # every channel and curve name against the model file: a typo fails here, in a second
    if job.model is not None:  # the bad-input errors first, then why the first run is slow
        check_results_target(Path(out) if out is not None else Path("results") / job.name, job.input_files(), force)
        compile_notice("quarter_car" if job.model.kind == "quarter_car" else "mbs", quiet or as_json)
    with StageProgress(console) as progress:
        target = jobs.run(job, out, progress=progress, force=force)
    if as_json:
        typer.echo((target / "summary.json").read_text(encoding="utf-8"), nl=False)
    console.print(f"[green]done[/green]: results in {target}, report {target / 'report.html'}")
