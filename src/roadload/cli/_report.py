"""``roadload report RESULTS_DIR``: rebuild report.html from a results folder without re-running
(a run's folder, or a study's ``--out`` folder: its report goes to ``OUT/results/report.html``)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer


def register(app: typer.Typer) -> None:
    app.command("report")(report)


def report(
    results_dir: Annotated[Path, typer.Argument(
        help="results folder written by `roadload run`, or a `roadload study` --out folder")],
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="no progress bars, no closing line")] = False,
    units: Annotated[str, typer.Option("--units", help="display units instead of SI, comma-separated, e.g. kN,mm,g")]
    = "",
) -> None:
    """Rebuild RESULTS_DIR/report.html from the folder's summary.json and Parquet files (a study's
    OUT folder: OUT/results/report.html from its tables)."""
    from rich.console import Console

    from roadload.cli._progress import StageProgress
    from roadload.report import write_report

    console = Console(stderr=True, quiet=quiet)
    with StageProgress(console) as progress:
        path = write_report(results_dir, progress=progress, units=[u for u in units.split(",") if u.strip()])
    console.print(f"[green]done[/green]: {path}")
