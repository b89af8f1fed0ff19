"""``roadload fatigue map``: a damage and life map of a finite-element part from load histories.

    roadload fatigue map --loads results/belgian_block --unit-loads arm_unit_loads.toml \\
        --sn k=5,sd=160e6,nd=2e6 --critical 0.8 --out arm_damage

(SuspensionFatigueOpt): dynamic load -> finite-element stress -> S-N -> Miner, at every node.
Writes damage.vtu (ParaView), hotspots.csv, summary.json and report.html. The command joins the
``fatigue`` group defined with ``fatigue life`` (it is added there by :func:`add_to`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from roadload.cli._options import Force
from roadload.errors import InputError


def map_command(
    loads: Annotated[Path, typer.Option(help="A roadload results folder (loads_<element>.parquet) or a "
                                             "signal file (CSV, RPC III, Parquet) with the load channels.")],
    unit_loads: Annotated[Path, typer.Option(help="Unit-load table (TOML): [unit_loads] \"element.channel\" "
                                                  "= { file = \"...vtu\", load = 1000.0 }.")],
    sn: Annotated[str, typer.Option(help="S-N curve in amplitudes, Pa: k=5,sd=...,nd=...[,k2=..,"
                                         "variant=original|elementary|haibach], preset=NAME or "
                                         "en1999=CAT_MPA,m1=..,m2=..")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Results folder.")],
    equivalent: Annotated[str, typer.Option(help="signed_von_mises, max_abs_principal or critical_plane "
                                                 "(normal stress on 138 planes, the worst reported).")]
    = "signed_von_mises",
    mean_stress: Annotated[str | None, typer.Option(
        help="Mean-stress correction: goodman=S_u, gerber=S_u, morrow=sigma_f, swt, walker=gamma, fkm=M "
             "(Pa).")] = None,
    block_duration: Annotated[float | None, typer.Option(
        help="Duration of the repeated block in s ((SuspensionFatigueOpt): 4; default: the loads' "
             "duration).")] = None,
    critical: Annotated[float, typer.Option(help="Critical damage sum a ((SuspensionFatigueOpt) eq. 3: "
                                                 "0.8; D_f for relative Miner).")] = 1.0,
    gate: Annotated[float, typer.Option(help="Hysteresis gate on the equivalent stress, Pa.")] = 0.0,
    screen_damage: Annotated[float, typer.Option(
        help="Skip nodes whose proven damage bound per block is at most this (0: only nodes that "
             "provably take no damage).")] = 0.0,
    chunk_size: Annotated[int, typer.Option(help="Nodes per chunk (bounds memory).")] = 512,
    scheduler: Annotated[str | None, typer.Option(
        help="Run the chunks on Dask: threads, processes, synchronous or a tcp:// scheduler address "
             "(default: the compiled kernel's threads).")] = None,
    top: Annotated[int, typer.Option(help="Rows of hotspots.csv.")] = 20,
    force: Force = False,
) -> None:
    """Damage per block and life at every node of a finite-element part (damage.vtu, hotspots.csv,
    summary.json, report.html)."""
    from roadload import _io, fe, report
    from roadload.cli._rainflow import parse_mean_stress, parse_sn

    _io.check_results_target(out, (loads, unit_loads), force)  # before any file is read

    if equivalent not in fe.EQUIVALENTS:
        raise InputError(f"--equivalent '{equivalent}' is unknown; use one of {', '.join(fe.EQUIVALENTS)}")
    curve = parse_sn(sn)
    correction = parse_mean_stress(mean_stress) if mean_stress else None
    if top < 1:
        raise InputError(f"--top must be >= 1, got {top}")
    model = fe.read_unit_loads(unit_loads)
    histories = fe.read_load_histories(loads, model.channels, table=str(unit_loads))
    block = block_duration if block_duration is not None else histories.duration
    if not block > 0:
        raise InputError(f"--block-duration must be > 0 s, got {block_duration}")
    result = fe.damage_map(model, histories, curve, equivalent=equivalent, mean_stress=correction,
                           critical=critical, gate=gate, screen_damage=screen_damage, chunk_size=chunk_size,
                           scheduler=scheduler)
    report.write_damage_map_report(out, model, histories, result, curve, block_duration=block,
                                   mean_stress=mean_stress, top=top,
                                   inputs=(loads, unit_loads), force=force)
    worst = result.info["locations"]
    life = float(result.life_blocks.min()) * block / 3600.0
    typer.echo(f"{worst} {model.location}s, {result.info['screening']['screened']} screened; shortest life "
               f"{'infinite' if life == float('inf') else f'{life:.4g} h'} -> {out}")


def add_to(fatigue_app: typer.Typer) -> None:
    """Register ``map`` in the ``fatigue`` command group."""
    fatigue_app.command("map")(map_command)
