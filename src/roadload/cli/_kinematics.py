"""``roadload kinematics MODEL.toml --out DIR``: K&C curves as CSV, plots and a report section."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import typer

from roadload.cli._options import Force

# (column, label, factor for display, unit shown)
PLOTS = (
    ("camber", "camber", math.degrees(1.0), "deg"),
    ("toe", "toe (bump steer)", math.degrees(1.0), "deg"),
    ("caster", "caster", math.degrees(1.0), "deg"),
    ("kingpin_inclination", "kingpin inclination", math.degrees(1.0), "deg"),
    ("scrub_radius", "scrub radius", 1e3, "mm"),
    ("mechanical_trail", "mechanical trail", 1e3, "mm"),
    ("track_change", "track change (this wheel)", 1e3, "mm"),
    ("wheelbase_change", "wheelbase change", 1e3, "mm"),
    ("roll_centre_height", "roll centre height", 1e3, "mm"),
    ("spring_motion_ratio", "spring motion ratio", 1.0, "-"),
    ("wheel_load_z", "vertical wheel load", 1.0, "N"),
    ("wheel_rate", "wheel rate", 1e-3, "N/mm"),
)


def register(app: typer.Typer) -> None:
    @app.command("kinematics")
    def kinematics_command(
        model: Annotated[Path, typer.Argument(help="suspension model file (TOML)")],
        out: Annotated[Path, typer.Option("--out", help="results folder (written atomically)")],
        travel_min: Annotated[float, typer.Option(help="lowest wheel travel, mm")] = -80.0,
        travel_max: Annotated[float, typer.Option(help="highest wheel travel, mm")] = 80.0,
        step: Annotated[float, typer.Option(help="travel step, mm")] = 1.0,
        rack_range: Annotated[float, typer.Option(help="steering sweep +- this rack travel, mm")] = 0.0,
        side: Annotated[str, typer.Option(help="left or right corner")] = "left",
        force: Force = False,
    ) -> None:
        """Parallel wheel travel (and optional steering) K&C curves of one corner."""
        import numpy as np

        from roadload import suspension
        from roadload._io import atomic_write_text, check_results_target, results_folder, write_json
        from roadload.cli._progress import compile_notice
        from roadload.errors import InputError

        if not (travel_max > travel_min and step > 0):
            raise InputError(f"need --travel-max > --travel-min and --step > 0 (mm); got "
                             f"{travel_min}, {travel_max}, {step}")
        check_results_target(out, (model,), force)
        susp = suspension.load(model)
        compile_notice("kinematics")
        travel = np.arange(travel_min, travel_max + 0.5 * step, step) * 1e-3
        curves = suspension.kinematics(susp, travel, side=side)
        steering = None
        if rack_range > 0:
            rack = np.linspace(-rack_range, rack_range, 81) * 1e-3
            steering = suspension.kinematics(susp, np.zeros_like(rack), rack, side=side)
        compliance = _compliance(susp, travel, side) if susp.bushings else None
        with results_folder(out, (model,), force) as folder:
            curves.to_csv(folder / "kinematics.csv", index=False, float_format="%.9g")
            if compliance is not None:
                compliance.to_csv(folder / "compliance.csv", index=False, float_format="%.9g")
            _plot(curves, "travel", folder / "kinematics.png", f"{susp.name}: parallel wheel travel")
            if steering is not None:
                steering.to_csv(folder / "steering.csv", index=False, float_format="%.9g")
                _plot(steering, "rack", folder / "steering.png", f"{susp.name}: steering sweep")
            design = curves.iloc[int(np.argmin(np.abs(curves["travel"].to_numpy())))]
            summary = {"model": susp.name, "file": str(model), "side": side,
                       "design": {k: float(design[k]) for k in curves.columns}}
            write_json(folder / "summary.json", summary)
            atomic_write_text(folder / "report.md", _report(susp.name, curves, design))
        typer.echo(f"{susp.name} ({side}): {len(curves)} positions over {travel_min:g}..{travel_max:g} mm travel; "
                   f"at design camber {math.degrees(design['camber']):.3g} deg, toe {math.degrees(design['toe']):.3g} "
                   f"deg, caster {math.degrees(design['caster']):.3g} deg, motion ratio "
                   f"{design['spring_motion_ratio']:.3g} -> {out}")


def _compliance(susp, travel, side):
    """Compliance steer and camber (rad per kN) under 1 kN lateral (inboard) and braking force at
    the contact patch."""
    import numpy as np
    import pandas as pd

    from roadload import suspension

    coarse = np.linspace(travel[0], travel[-1], 17)
    inboard = -1.0 if side == "left" else 1.0
    cases = {"lateral": [0.0, inboard * 1000.0, 0.0], "braking": [-1000.0, 0.0, 0.0]}
    table = pd.DataFrame({"travel": coarse})
    for name, load in cases.items():
        result = suspension.compliance(susp, load, coarse, side=side)
        table[f"toe_change_per_kN_{name}"] = result["toe_change"].to_numpy()
        table[f"camber_change_per_kN_{name}"] = result["camber_change"].to_numpy()
    return table


def _plot(table, x: str, path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 4, figsize=(16, 10))
    fig.subplots_adjust(hspace=0.45, wspace=0.3)
    xs = table[x].to_numpy() * 1e3
    for ax, (column, label, scale, unit) in zip(axes.flat, PLOTS, strict=True):
        ax.plot(xs, table[column].to_numpy() * scale)
        ax.set_title(label)
        ax.set_xlabel(f"{x.replace('_', ' ')} [mm]")
        ax.set_ylabel(unit)
        ax.grid(True, alpha=0.3)
    fig.suptitle(title)
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _report(name: str, curves, design) -> str:
    import numpy as np

    lines = [f"## Kinematics: {name}", "",
             "Parallel wheel travel; ISO 8855 axes, camber top-out and toe-in positive.", "",
             "| quantity | at design | min | max | unit |", "|---|---|---|---|---|"]
    for column, label, scale, unit in PLOTS:
        values = curves[column].to_numpy() * scale
        lines.append(f"| {label} | {design[column] * scale:.4g} | {np.nanmin(values):.4g} | "
                     f"{np.nanmax(values):.4g} | {unit} |")
    return "\n".join(lines) + "\n"
