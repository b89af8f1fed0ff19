"""``roadload rainflow FILE --channel NAME``: count one channel, write matrices, damage and plots.

``roadload fatigue life --loads FILE --influence UNIT_LOADS.csv --sn ...``: stress per element by
unit-load superposition, each element's history counted as a block repeated to failure, and the
life table per element of [SuspensionFatigueOpt] Table 1 (damage per block, blocks, hours, km).

FILE is read by :func:`roadload.signals.read` (CSV, RPC III, MDF4, Parquet), which converts to SI.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from roadload.cli._options import Force
from roadload.errors import InputError

if TYPE_CHECKING:  # numpy is imported where it is used: the command line starts without it
    import numpy as np

_HEADER = re.compile(r"^\s*(?P<name>[^\[]+?)\s*(\[(?P<unit>[^\]]*)\])?\s*$")


def read_channel(path: Path, channel: str) -> tuple[np.ndarray, str, float | None]:
    """One channel of a measurement file: SI values, SI unit, duration of the file in s."""
    import numpy as np

    from roadload.signals import read

    sig = read(path)
    if channel not in sig.names:
        raise InputError(f"{path}: no channel '{channel}'; channels are: {', '.join(sig.names)}")
    return np.asarray(sig[channel]), sig.unit(channel), sig.duration


def parse_sn(text: str):
    """``k=5,sd=100e6,nd=1e6[,k2=9][,variant=haibach]`` (sd in the channel's SI unit),
    ``preset=en1993_71`` or ``en1999=50,m1=4.3,m2=6.3`` (EN 1999-1-3 category in MPa and slopes)."""
    from roadload import fatigue

    fields = {}
    for part in filter(None, (p.strip() for p in text.split(","))):
        key, sep, value = part.partition("=")
        if not sep:
            raise InputError(f"--sn: '{part}' is not key=value; e.g. --sn k=5,sd=100e6,nd=1e6")
        fields[key.strip()] = value.strip()
    if "preset" in fields:
        return fatigue.preset(fields["preset"])
    if "en1999" in fields:  # EN 1999-1-3 curve: category (MPa range at 2e6) and slopes m1, m2
        missing = {"m1", "m2"} - set(fields)
        if missing or set(fields) - {"en1999", "m1", "m2"}:
            raise InputError("--sn: an EN 1999-1-3 curve is en1999=CATEGORY_MPA,m1=..,m2=.. "
                             "(e.g. en1999=50,m1=4.3,m2=6.3) and nothing else")
        try:
            return fatigue.eurocode9_detail(float(fields["en1999"]), float(fields["m1"]),
                                            float(fields["m2"]))
        except ValueError as exc:
            if isinstance(exc, InputError):
                raise
            raise InputError(f"--sn: {exc}") from None
    unknown = set(fields) - {"k", "sd", "nd", "k2", "variant"}
    if unknown:
        raise InputError(f"--sn: unknown key(s) {', '.join(sorted(unknown))}; use k, sd, nd, k2, "
                         "variant or preset")
    missing = {"k", "sd", "nd"} - set(fields)
    if missing:
        raise InputError(f"--sn: missing {', '.join(sorted(missing))}; e.g. --sn k=5,sd=100e6,nd=1e6")
    try:
        numbers = {key: float(fields[key]) for key in ("k", "sd", "nd", "k2") if key in fields}
    except ValueError as exc:
        raise InputError(f"--sn: {exc}") from None
    curve = fatigue.SNCurve(k=numbers["k"], sd=numbers["sd"], nd=numbers["nd"],
                            k2=numbers.get("k2", math.inf), name="command line")
    return curve.variant(fields["variant"]) if "variant" in fields else curve


_MEAN_STRESS = {  # name -> (class name, keyword it takes)
    "goodman": ("Goodman", "ultimate"), "gerber": ("Gerber", "ultimate"),
    "morrow": ("Morrow", "fatigue_strength_coefficient"), "swt": ("SmithWatsonTopper", None),
    "walker": ("Walker", "gamma"), "fkm": ("FKMMeanStress", "m"),
}


def parse_mean_stress(text: str):
    """``goodman=900e6`` (ultimate, Pa), ``gerber=...``, ``morrow=...`` (sigma'_f, Pa), ``swt``,
    ``walker=0.5`` (gamma), ``fkm=0.3`` (M)."""
    from roadload import fatigue

    name, _, value = text.strip().partition("=")
    key = name.strip().lower()
    if key not in _MEAN_STRESS:
        raise InputError(f"--mean-stress: '{name}' is unknown; use one of {', '.join(_MEAN_STRESS)} "
                         "(e.g. goodman=900e6)")
    cls_name, keyword = _MEAN_STRESS[key]
    cls = getattr(fatigue, cls_name)
    if keyword is None:
        return cls()
    try:
        number = float(value)
    except ValueError:
        raise InputError(f"--mean-stress: {key} needs a number ({keyword}), e.g. {key}=0.3") from None
    return cls(**{keyword: number})


def _write_matrix(path: Path, matrix) -> None:
    from roadload._io import atomic_write_text

    atomic_write_text(path, matrix.to_pandas().to_csv())


def _json_number(value: float):
    """JSON has no infinity: an infinite life is written as null (and said in words)."""
    return None if math.isinf(value) else float(value)


def read_loads(path: Path, names) -> tuple[np.ndarray, float]:
    """The load channels ``names`` of a measurement file, in that order (SI), and its duration."""
    import numpy as np

    from roadload.signals import read

    sig = read(path)
    missing = [n for n in names if n not in sig.names]
    if missing:
        raise InputError(f"{path}: no load channel {', '.join(repr(n) for n in missing)} named in the "
                         f"unit-load table; channels are: {', '.join(sig.names)}")
    return np.asarray(sig.select(list(names)).data), sig.duration


_RULES = ("miner", "consistent")


def life_command(
    loads: Annotated[Path, typer.Option(help="Load histories (one channel per unit load of the "
                                              "influence table, SI after unit conversion).")],
    influence: Annotated[Path, typer.Option(help="Unit-load table CSV: element, load, stress or "
                                                  "xx, yy, zz, xy, yz, zx (stress per unit load).")],
    sn: Annotated[str, typer.Option(help="S-N curve: k=5,sd=...,nd=...[,k2=..,variant=..] (Pa, "
                                         "amplitudes), preset=NAME or en1999=CAT_MPA,m1=..,m2=..")],
    out: Annotated[Path | None, typer.Option("--out", "-o",
                                             help="Results folder (default LOADS_life).")] = None,
    block_duration: Annotated[float | None, typer.Option(
        help="Duration of the repeated block in s (default: the file's duration; "
             "a 4 s block in [SuspensionFatigueOpt]).")] = None,
    critical: Annotated[float, typer.Option(help="Critical damage sum a at failure (Miner: 1; "
                                                 "0.8 in [SuspensionFatigueOpt]).")] = 1.0,
    rule: Annotated[str, typer.Option(help="miner (Palmgren-Miner) or consistent (Miner "
                                           "consistent; critical <= 1).")] = "miner",
    mean_stress: Annotated[str | None, typer.Option(
        help="Mean-stress correction: goodman=S_u, gerber=S_u, morrow=sigma_f, swt, walker=gamma, "
             "fkm=M (Pa).")] = None,
    equivalent: Annotated[str, typer.Option(
        help="Equivalent stress of a tensor table: signed_von_mises or max_abs_principal.")] = "signed_von_mises",
    influence_unit: Annotated[str, typer.Option(
        help="Unit of stress columns without [unit] in the header.")] = "Pa",
    elements: Annotated[str | None, typer.Option(help="Comma-separated elements (default all).")] = None,
    speed: Annotated[float | None, typer.Option(help="Vehicle speed in m/s, for life in km.")] = None,
    gate: Annotated[float, typer.Option(help="Hysteresis gate on the stress, Pa.")] = 0.0,
    force: Force = False,
) -> None:
    """Life per element of a load block repeated to failure (the life table of [SuspensionFatigueOpt], Table 1).

    Writes life_table.csv (element, damage_per_block, blocks, life_h[, life_km]) and life.json.
    """
    import numpy as np

    from roadload import fatigue
    from roadload._io import atomic_write_text, check_results_target, results_folder, write_json
    from roadload.fatigue._io import read_unit_load_table
    from roadload.fatigue._superposition import EQUIVALENTS

    target = out if out is not None else loads.with_name(f"{loads.stem}_life")
    check_results_target(target, (loads, influence), force)

    if rule not in _RULES:
        raise InputError(f"--rule '{rule}' is unknown; use one of {', '.join(_RULES)}")
    if equivalent not in EQUIVALENTS:
        raise InputError(f"--equivalent '{equivalent}' is unknown; use one of {', '.join(EQUIVALENTS)}")
    curve = parse_sn(sn)
    correction = parse_mean_stress(mean_stress) if mean_stress else None
    damage_rule = (fatigue.PalmgrenMiner(critical=critical) if rule == "miner"
                   else fatigue.ConsistentMiner(critical=critical))
    table = read_unit_load_table(influence, unit=influence_unit)
    names = None if elements is None else [e.strip() for e in elements.split(",") if e.strip()]
    history, duration = read_loads(loads, table.loads)
    block = block_duration if block_duration is not None else duration
    result = fatigue.life_table(table, history, curve, block_duration=block, rule=damage_rule,
                                equivalent=equivalent, mean_stress=correction, speed=speed,
                                elements=names, gate=gate)
    worst = int(np.argmin(result.blocks))
    summary = {
        "loads": str(loads), "influence": str(influence), "load_channels": list(table.loads),
        "samples": int(history.shape[0]), "block_duration_s": block,
        "rule": damage_rule.name, "critical_damage": critical, "mean_stress": mean_stress,
        "equivalent": equivalent if table.tensor else "scalar table",
        "sn_curve": {"k": curve.k, "sd": curve.sd, "nd": curve.nd, "k2": _json_number(curve.k2),
                     "name": curve.name, "source": curve.source},
        "elements": len(result.elements),
        "shortest_life": {"element": result.elements[worst],
                          "blocks": _json_number(result.blocks[worst]),
                          "hours": _json_number(result.hours[worst]),
                          "infinite_life": bool(math.isinf(result.blocks[worst]))},
    }
    with results_folder(target, (loads, influence), force) as folder:
        atomic_write_text(folder / "life_table.csv", result.to_pandas().to_csv(index=False))
        write_json(folder / "life.json", summary)
    hours = result.hours[worst]
    typer.echo(f"{len(result.elements)} elements; shortest life: element {result.elements[worst]}, "
               f"{'infinite' if math.isinf(hours) else f'{hours:.4g} h'} -> {target}")


def register(app: typer.Typer) -> None:
    fatigue_app = typer.Typer(help="Durability from loads: rainflow, damage and life per element.",
                              no_args_is_help=True, rich_markup_mode=None)
    fatigue_app.command("life")(life_command)
    from roadload.cli._fe import add_to  # ``fatigue map``: the finite-element damage map

    add_to(fatigue_app)
    app.add_typer(fatigue_app, name="fatigue")

    @app.command("rainflow")
    def rainflow_command(
        file: Annotated[Path, typer.Argument(help="Measurement or simulation file (CSV with header).")],
        channel: Annotated[str, typer.Option("--channel", "-c", help="Channel to count.")],
        sn: Annotated[str | None, typer.Option(
            help="S-N curve: k=5,sd=...,nd=...[,k2=..,variant=..] (SI, amplitudes), preset=NAME or "
                 "en1999=CAT_MPA,m1=..,m2=..")] = None,
        out: Annotated[Path | None, typer.Option("--out", "-o",
                                                 help="Results folder (default FILE_rainflow).")] = None,
        method: Annotated[str, typer.Option(help="astm (3-point, ASTM E1049) or 4point.")] = "astm",
        residue: Annotated[str, typer.Option(
            help="half (ASTM) or repeat (block repeated to failure).")] = "half",
        gate: Annotated[float, typer.Option(help="Hysteresis gate in the channel's SI unit.")] = 0.0,
        bins: Annotated[int, typer.Option(help="Bins per matrix axis.")] = 32,
        critical: Annotated[float, typer.Option(help="Critical damage sum a at failure (Miner: 1; "
                                                     "0.8 in [SuspensionFatigueOpt]).")] = 1.0,
        block_duration: Annotated[float | None, typer.Option(
            help="Duration of one block in s (default: the file's duration).")] = None,
        speed: Annotated[float | None, typer.Option(help="Vehicle speed in m/s, for life in km.")] = None,
        slope: Annotated[float, typer.Option(
            help="Slope m for pseudo-damage and the equivalent load.")] = 5.0,
        n_ref: Annotated[float, typer.Option(help="Reference cycles of the equivalent load.")] = 1e6,
        mean_stress: Annotated[str | None, typer.Option(
            help="Mean-stress correction: goodman=S_u, gerber=S_u, morrow=sigma_f, swt, walker=gamma, "
                 "fkm=M (Pa).")] = None,
        force: Force = False,
    ) -> None:
        """Rainflow-count one channel; write cycles, range-mean and from-to matrices (CSV),
        damage and life (JSON) and plots (PNG)."""
        from roadload import fatigue
        from roadload._io import check_results_target, results_folder, write_json
        from roadload.fatigue._plots import plot_matrix

        target = out if out is not None else file.with_name(f"{file.stem}_rainflow")
        check_results_target(target, (file,), force)

        values, unit, duration = read_channel(file, channel)
        curve = parse_sn(sn) if sn else None
        correction = parse_mean_stress(mean_stress) if mean_stress else None
        if bins < 1:
            raise InputError(f"--bins must be >= 1, got {bins}")
        cycles = fatigue.rainflow(values, method=method, residue=residue, gate=gate)
        range_mean = fatigue.range_mean_matrix(cycles, bins, bins)
        from_to = fatigue.from_to_matrix(cycles, bins)
        summary = {
            "file": str(file), "channel": channel, "unit": unit, "samples": int(values.size),
            "method": method, "residue": residue, "gate": gate,
            "cycles": cycles.total_count, "max_range": float(cycles.ranges.max(initial=0.0)),
            "pseudo_damage": {"slope": slope, "value": fatigue.pseudo_damage(cycles, slope)},
            "equivalent_range": {"slope": slope, "n_ref": n_ref,
                                 "value": fatigue.equivalent_load(cycles, slope, n_ref)},
        }
        if curve is not None:
            block = block_duration if block_duration is not None else duration
            # JSON has no infinity: an endurance limit (k2 = inf) and an infinite life are said
            # in words next to the null
            entry = {"sn_curve": {"k": curve.k, "sd": curve.sd, "nd": curve.nd,
                                  "k2": None if math.isinf(curve.k2) else curve.k2,
                                  "below_knee": "endurance limit" if math.isinf(curve.k2)
                                  else f"slope {curve.k2:g}",
                                  "name": curve.name, "source": curve.source},
                     "critical_damage": critical,
                     "mean_stress": mean_stress,
                     "damage_per_block": fatigue.damage(cycles, curve, mean_stress=correction)}
            if block is not None:
                result = fatigue.life(cycles, curve, block_duration=block, speed=speed,
                                      rule=fatigue.PalmgrenMiner(critical=critical),
                                      mean_stress=correction)
                entry.update({"block_duration_s": block, "blocks_to_failure": result.blocks,
                              "life_hours": result.hours, "life_km": result.kilometres,
                              "infinite_life": math.isinf(result.blocks)})
            summary["damage"] = entry
        with results_folder(target, (file,), force) as folder:
            from roadload._io import atomic_write_text

            atomic_write_text(folder / "cycles.csv", cycles.to_pandas().to_csv(index=False))
            _write_matrix(folder / "range_mean.csv", range_mean)
            _write_matrix(folder / "from_to.csv", from_to)
            write_json(folder / "damage.json", summary)
            for name, matrix in (("range_mean.png", range_mean), ("from_to.png", from_to)):
                fig = plot_matrix(matrix, title=f"{channel}: {matrix.row}-{matrix.col}", unit=unit)
                fig.savefig(folder / name, dpi=100)
        typer.echo(f"{channel}: {cycles.total_count:g} cycles -> {target}")
