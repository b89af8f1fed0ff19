"""``roadload comfort FILE --axes x=ax,y=ay,z=az``: ISO 2631-1 evaluation of a measurement.

Writes into the results folder (atomically): ``metrics.json`` (per-axis a_w, MTVV, VDV, crest
factor, the basic-method rules, vector sums, comfort reaction, health zone, MSDV), a short
``classification.txt`` and ``comfort.png`` (weighted running r.m.s. per axis against the Annex C
comfort scale).

FILE is read by :func:`roadload.signals.read` (CSV, RPC III, MDF4, Parquet); a channel whose
file names no unit is taken to be in ``--unit``.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Annotated

import typer

from roadload.cli._options import Force

_TIME_NAMES = {"time", "t", "time_s", "times"}
_HEADER = re.compile(r"^\s*(?P<name>[^\[\(]+?)\s*(?:[\[\(](?P<unit>[^\]\)]*)[\]\)])?\s*$")


def parse_axes(text: str) -> dict[str, str]:
    """``'x=ax,y=ay,z=az'`` -> ``{'x': 'ax', 'y': 'ay', 'z': 'az'}``."""
    from roadload.errors import InputError

    axes: dict[str, str] = {}
    for item in (p.strip() for p in text.split(",")):
        axis, sep, channel = item.partition("=")
        if not sep or not axis.strip() or not channel.strip():
            raise InputError(f"--axes item {item!r} is not AXIS=CHANNEL; expected e.g. 'x=ax,y=ay,z=az'")
        if axis.strip() in axes:
            raise InputError(f"--axes names axis {axis.strip()!r} twice")
        axes[axis.strip()] = channel.strip()
    return axes


def _read(path: Path, default_unit: str):
    """Read FILE with :func:`roadload.signals.read`; channels whose file names no unit are taken
    to be in ``default_unit`` (``--unit``) and converted to SI."""
    import numpy as np

    from roadload.signals import _units, read

    sig = read(path)
    columns, units = [], []
    for name, unit in zip(sig.names, sig.units):
        if unit == "1":
            values, unit = _units.to_si(sig[name], default_unit, where=f"{path} channel '{name}' (--unit)")
        else:
            values = sig[name]
        columns.append(values)
        units.append(unit)
    return sig.with_data(np.column_stack(columns), units=units)


def _classification_text(result) -> str:
    lines = [f"posture: {result.posture}, duration {result.duration:.1f} s"]
    for axis, r in result.axes.items():
        rule = "basic method sufficient" if r.basic_method_sufficient else f"exceeds {', '.join(r.exceeded)}"
        lines.append(f"{axis} ({r.channel}, {r.weighting}): a_w {r.aw:.4g} m/s^2, MTVV {r.mtvv:.4g}, "
                     f"VDV {r.vdv:.4g} m/s^1.75, crest factor {r.crest_factor:.3g} ({rule})")
    lines.append(f"comfort: a_v = {result.vibration_total_value:.4g} m/s^2: "
                 f"{' / '.join(result.comfort_reaction)} (ISO 2631-1 Annex C.2.3)")
    if result.health_zone is not None:
        z = result.health_zone
        lines.append(f"health: {result.health_axis} k*a_w = {result.health_value:.4g} m/s^2, caution zone "
                     f"{z.lower:.3g}-{z.upper:.3g} m/s^2 (eq. {z.equation}): {z.verdict}")
        z2 = result.health_zone_b2
        lines.append(f"health (eq. B.2): caution zone {z2.lower:.3g}-{z2.upper:.3g} m/s^2: {z2.verdict}")
        zv = result.health_zone_vdv
        lines.append(f"health (VDV): zone {zv.lower:.3g}-{zv.upper:.3g} m/s^1.75: {zv.verdict}")
    if result.msdv_z is not None:
        lines.append(f"motion sickness: MSDV_z = {result.msdv_z:.4g} m/s^1.5")
    return "\n".join(lines) + "\n"


def _plot(path: Path, result) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from roadload.comfort._evaluation import COMFORT_SCALE

    run = result.running_rms
    fig, ax = plt.subplots(figsize=(9, 4.5))
    for name in run.names:
        ax.plot(run.time, run[name], lw=0.8, label=name.replace("running_rms_", "axis "))
    for lo, _, label in COMFORT_SCALE[1:]:
        ax.axhline(lo, color="0.6", lw=0.5, ls="--")
        ax.text(run.time[-1], lo, f" {label}", fontsize=7, va="bottom", ha="right", color="0.4")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("weighted running r.m.s. (1 s) [m/s$^2$]")
    ax.set_title(f"ISO 2631-1, {result.posture}: a_v = {result.vibration_total_value:.3g} m/s$^2$")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def register(app: typer.Typer) -> None:
    @app.command("comfort")
    def comfort(
        file: Annotated[Path, typer.Argument(help="measurement file (CSV: time column first, header row)")],
        axes: Annotated[str, typer.Option("--axes", help="axis=channel pairs, e.g. x=ax,y=ay,z=az")],
        posture: Annotated[str, typer.Option(help="seated, seat_back, feet, standing")] = "seated",
        out: Annotated[Path | None, typer.Option(help="results folder; default <FILE stem>_comfort")] = None,
        tau: Annotated[float, typer.Option(help="running r.m.s. integration time, s")] = 1.0,
        exposure_hours: Annotated[float, typer.Option(help="daily exposure for the health zone, h")] = 8.0,
        unit: Annotated[str, typer.Option(help="unit of channels whose header names none")] = "m/s^2",
        force: Force = False,
    ) -> None:
        """ISO 2631-1 ride comfort and health evaluation of an acceleration measurement."""
        from roadload._io import atomic_write_text, check_results_target, results_folder, write_json
        from roadload.comfort import evaluate

        target = out if out is not None else Path(f"{file.stem}_comfort")
        check_results_target(target, (file,), force)

        axis_map = parse_axes(axes)
        sig = _read(file, unit)
        result = evaluate(sig, axes=axis_map, posture=posture, tau=tau, exposure_time=exposure_hours * 3600.0)
        with results_folder(target, (file,), force) as folder:
            write_json(folder / "metrics.json", {"file": str(file), "axes": axis_map, "tau": tau,
                                                 "exposure_hours": exposure_hours, **result.to_dict()})
            atomic_write_text(folder / "classification.txt", _classification_text(result))
            _plot(folder / "comfort.png", result)
        typer.echo(_classification_text(result) + f"results: {target}")
