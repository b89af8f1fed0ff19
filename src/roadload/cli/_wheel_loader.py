"""``roadload wheel-loader ...``: the wheel-loader ride study of [Rehnberg2008].

Results go into an ``--out`` folder, written atomically (``roadload._io``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from roadload.cli._options import Force
from roadload.errors import InputError

loader_app = typer.Typer(help="Wheel-loader full-vehicle ride: suspended vs unsuspended axles, ISO 2631-1 "
                              "at the seat.", no_args_is_help=True, rich_markup_mode=None)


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
    force: Force = False,
) -> None:
    """Ride runs of the standard variants; write ride.csv, modes.csv, ride.png and vehicle.json."""
    from rich.console import Console

    from roadload import road
    from roadload._io import atomic_write_text, check_results_target, results_folder, write_json
    from roadload.cli._progress import StageProgress, compile_notice
    from roadload.models.wheel_loader._model import load_wheel_loader, vehicle_properties
    from roadload.models.wheel_loader._ride import comparison, modes_table, standard_variants

    check_results_target(out, (model,), force)
    spec = load_wheel_loader(model)
    ride_speeds = [v / 3.6 for v in _speeds(speeds)]
    compile_notice("mbs")
    console = Console(stderr=True)
    with StageProgress(console) as progress:
        progress("building the variants and the road")
        profile = road.iso8608(road_class, length=length, dx=0.05, seed=seed, track_width=spec.track)
        variants = standard_variants(spec)
        table = comparison(variants, profile, ride_speeds, step=step, duration=duration, progress=progress)
    modes = modes_table(variants)
    with results_folder(out, (model,), force) as folder:
        atomic_write_text(folder / "ride.csv", table.to_csv(index=False))
        atomic_write_text(folder / "modes.csv", modes.to_csv(index=False))
        _plot(folder / "ride.png", table)
        write_json(folder / "vehicle.json", {"unloaded": vehicle_properties(spec),
                                             "loaded": vehicle_properties(spec, loaded=True),
                                             "road_class": road_class, "road_length_m": length, "seed": seed})
    typer.echo(f"{len(table)} runs of {len(variants)} variants -> {out}")


def _plot(path: Path, table) -> None:
    """Weighted accelerations a_w (x, y, z) per variant against speed, one panel per axis."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(13, 4.5), sharey=True)
    for ax, axis in zip(axes, ("x", "y", "z"), strict=True):
        for label, rows in table.groupby("variant", sort=False):
            ax.plot(rows["speed_kmh"], rows[f"aw_{axis}"], "o-", label=label)
        ax.set_xlabel("speed [km/h]")
        ax.set_title(f"seat a_w,{axis} (ISO 2631-1, {'Wk' if axis == 'z' else 'Wd'})")
        ax.grid(True, color="0.9")
    axes[0].set_ylabel("weighted r.m.s. [m/s^2]")
    axes[-1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
