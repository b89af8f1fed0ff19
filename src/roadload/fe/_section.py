"""The ``[fe]`` section of a job file, run on the loads a job has just computed."""

from __future__ import annotations

from pathlib import Path

from roadload import fatigue
from roadload.errors import InputError
from roadload.fe._damage_map import damage_map
from roadload.fe._unit_loads import load_histories_from_signals, read_unit_loads

#: mean-stress corrections by job-file name: (roadload.fatigue class, its parameter)
MEAN_STRESS = {"goodman": ("Goodman", "ultimate"), "gerber": ("Gerber", "ultimate"),
               "morrow": ("Morrow", "fatigue_strength_coefficient"), "swt": ("SmithWatsonTopper", None),
               "walker": ("Walker", "gamma"), "fkm": ("FKMMeanStress", "m")}


def map_from_section(section: dict, by_element: dict, *, base_dir: Path) -> dict:
    """Run a validated ``[fe]`` section.

    Parameters
    ----------
    section : dict
        unit_loads (path relative to ``base_dir``), sn {k, sd, nd[, k2]} (Pa), equivalent,
        mean_stress {name = value} or None, block_duration (s) or None, critical, screen_damage.
    by_element : mapping of str to roadload.signals.Signal
        The run's load histories by element (N, N m).
    base_dir : Path
        The job file's folder.

    Returns
    -------
    dict
        model, loads, result (DamageMap), sn_curve, block_duration, mean_stress (as given): the
        arguments of :func:`roadload.fe.map_summary` and of the report's writer.
    """
    table = Path(section["unit_loads"])
    model = read_unit_loads(table if table.is_absolute() else Path(base_dir) / table)
    loads = load_histories_from_signals(by_element, model.channels, table=section["unit_loads"])
    sn = dict(section["sn"])
    if not {"k", "sd", "nd"} <= set(sn):
        raise InputError(f"key 'fe.sn' needs k, sd and nd (k2 optional), got {', '.join(sn) or 'nothing'}")
    curve = fatigue.SNCurve(**sn, name="job file")
    correction, label = None, None
    if section.get("mean_stress"):
        if len(section["mean_stress"]) != 1:
            raise InputError("key 'fe.mean_stress' takes one correction, e.g. { goodman = 900e6 }")
        ((key, value),) = section["mean_stress"].items()
        cls, keyword = MEAN_STRESS[key]
        correction = getattr(fatigue, cls)(**({keyword: value} if keyword else {}))
        label = f"{key}={value:g}"
    block = section.get("block_duration") or loads.duration
    result = damage_map(model, loads, curve, equivalent=section["equivalent"], mean_stress=correction,
                        critical=section["critical"], screen_damage=section["screen_damage"])
    return {"model": model, "loads": loads, "result": result, "sn_curve": curve, "block_duration": block,
            "mean_stress": label}
