"""``roadload wheel-loader ride``: the wheel-loader ride study of [Rehnberg2008] from options.

The options make a job with ``[model] kind = "wheel_loader"`` (the standard variants at each
speed over an ISO 8608 road), run by the same chain as ``roadload run`` on such a job file
(:mod:`roadload.jobs._wheel_loader`): the ``--out`` folder is a results folder like any job's,
written atomically, with the ride and modes tables (Parquet), summary.json and report.html.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from roadload.cli._options import Force
from roadload.errors import InputError

loader_app = typer.Typer(help="Wheel-loader full-vehicle ride: suspended vs unsuspended axles, ISO 2631-1 "
                              "at the seat.", no_args_is_help=True, rich_markup_mode=None)

ROAD_CLASSES = "ABCDEFGH"


def register(app: typer.Typer) -> None:
    app.add_typer(loader_app, name="wheel-loader")


def _speeds(text: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise InputError(f"--speeds: expected comma-separated km/h values such as 5,10,15; got {text!r}") from None
    if not values or any(not v > 0 for v in values):
        raise InputError(f"--speeds: need one or more speeds > 0 km/h; got {text!r}")
    return values


def ride_job(model: Path, road_class: str, length: float, seed: int, speeds: list[float],
             duration: float | None, step: float):
    """The job the options describe (validated; paths absolute, so it runs from any folder).

    Parameters
    ----------
    model : Path
        The wheel-loader model file (TOML).
    road_class : str
        ISO 8608 class, A-H.
    length : float
        Road length, m.
    seed : int
        Random seed of the road.
    speeds : list of float
        Speeds, km/h.
    duration : float or None
        Simulated time per run, s; None: the whole road.
    step : float
        Integration step, s.
    """
    from roadload._io import validate_file
    from roadload.jobs._schema import _TAGS, Job

    for option, value in (("--length", length), ("--step", step), ("--duration", duration)):
        if value is not None and not value > 0:
            raise InputError(f"{option}: must be > 0, got {value}")
    if road_class.upper() not in ROAD_CLASSES or len(road_class) != 1:
        raise InputError(f"--class: ISO 8608 road class A-H, got {road_class!r}")
    raw = {"name": "wheel_loader_ride",
           "source": {"kind": "road", "road_class": road_class.upper(), "length": length, "dx": 0.05, "seed": seed,
                      "rate": 1.0 / step},
           "model": {"kind": "wheel_loader", "file": str(Path(model).resolve()), "speeds_kmh": speeds,
                     "duration": duration}}
    return validate_file(Job, {**raw, "base_dir": Path.cwd()}, "wheel-loader ride options",
                         "roadload wheel-loader ride", tags=_TAGS)


@loader_app.command("ride")
def ride(
    model: Annotated[Path, typer.Option(help="wheel-loader model file (TOML)")],
    out: Annotated[Path, typer.Option(help="results folder")],
    road_class: Annotated[str, typer.Option("--class", help="ISO 8608 class A-H")] = "D",
    length: Annotated[float, typer.Option(help="road length, m")] = 100.0,
    seed: Annotated[int, typer.Option(help="road random seed")] = 4,
    speeds: Annotated[str, typer.Option(help="speeds, km/h, comma-separated")] = "5,10,15",
    duration: Annotated[float | None, typer.Option(help="simulated time per run, s (default: whole road)")] = None,
    step: Annotated[float, typer.Option(help="integration step, s")] = 0.004,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="no progress bars")] = False,
    force: Force = False,
) -> None:
    """Ride runs of the standard variants; write a results folder (ride.parquet, modes.parquet, report.html)."""
    from rich.console import Console

    from roadload import jobs
    from roadload._io import check_results_target
    from roadload.cli._progress import StageProgress, compile_notice

    job = ride_job(model, road_class, length, seed, _speeds(speeds), duration, step)
    check_results_target(out, job.input_files(), force)
    from roadload.models.wheel_loader import load_wheel_loader

    load_wheel_loader(model)  # a bad model file before the compile notice and the runs
    compile_notice("mbs", quiet)
    with StageProgress(Console(stderr=True, quiet=quiet)) as progress:
        target = jobs.run(job, out, progress=progress, force=force)
    typer.echo(f"ride runs -> {target}, report {target / 'report.html'}")
