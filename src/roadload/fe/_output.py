"""Writing a damage map: damage.vtu (ParaView), hotspots.csv and summary.json, into a results
folder that appears only once complete.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from pathlib import Path

import numpy as np

from roadload.errors import require
from roadload.fe._damage_map import DamageMap
from roadload.fe._unit_loads import LoadHistories, UnitLoadModel


def _results():
    """The atomic results-folder helpers (the one place fe imports them from)."""
    from roadload import _io

    return _io


def hotspots(model: UnitLoadModel, result: DamageMap, count: int = 20, block_duration: float | None = None):
    """The ``count`` most damaged nodes (or cells), worst first.

    Parameters
    ----------
    model : UnitLoadModel
    result : DamageMap
    count : int
        Rows.
    block_duration : float, optional
        Duration of one block, s, for the life in hours.

    Returns
    -------
    pandas.DataFrame
        id, x, y, z (m), damage (per block), life_blocks, life_h, largest_range (Pa), screened,
        and the critical plane's normal_x, normal_y, normal_z when searched.
    """
    import pandas as pd

    order = np.argsort(-result.damage, kind="stable")[: max(int(count), 0)]
    xyz = model.coordinates()[order]
    frame = {"id": model.location_ids()[order], "x": xyz[:, 0], "y": xyz[:, 1], "z": xyz[:, 2],
             "damage": result.damage[order], "life_blocks": result.life_blocks[order]}
    if block_duration is not None:
        frame["life_h"] = result.life_blocks[order] * block_duration / 3600.0
    frame["largest_range"] = result.largest_range[order]
    frame["screened"] = result.screened[order]
    if result.critical_normal is not None:
        for axis, name in enumerate(("normal_x", "normal_y", "normal_z")):
            frame[name] = result.critical_normal[order, axis]
    return pd.DataFrame(frame)


def _fields(result: DamageMap) -> dict[str, np.ndarray]:
    fields = {"damage": result.damage, "life_blocks": result.life_blocks,
              "largest_equivalent_range": result.largest_range, "damage_bound": result.damage_bound,
              "screened": result.screened.astype(np.int8)}
    if result.critical_normal is not None:
        fields["critical_normal"] = result.critical_normal
    return fields


def _write_vtu(path: Path, model: UnitLoadModel, result: DamageMap) -> None:
    meshio = require("meshio", "fe", "writing damage.vtu")
    cells = [(kind, block) for kind, block in model.mesh.cells] or \
        [("vertex", np.arange(model.mesh.n_points).reshape(-1, 1))]
    fields = _fields(result)
    if model.location == "point":
        mesh = meshio.Mesh(model.mesh.points, cells, point_data=fields)
    else:
        bounds = np.cumsum([0] + [len(block) for _, block in cells])
        mesh = meshio.Mesh(model.mesh.points, cells,
                           cell_data={k: [v[a:b] for a, b in zip(bounds[:-1], bounds[1:], strict=True)]
                                      for k, v in fields.items()})
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    try:
        meshio.write(tmp, mesh, file_format="vtu")
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def map_summary(model: UnitLoadModel, loads: LoadHistories, result: DamageMap, sn_curve, *,
                block_duration: float, mean_stress: str | None = None) -> dict:
    """The facts of a damage map for summary.json (JSON types; an infinite life is null).

    Parameters
    ----------
    model, loads, result, sn_curve
        The unit-load model, the load histories (N), the DamageMap and the S-N curve (Pa).
    block_duration : float
        Duration of one block, s.
    mean_stress : str, optional
        How the mean-stress correction was given.

    Returns
    -------
    dict
    """
    worst = int(np.argmax(result.damage))
    life = float(result.life_blocks[worst])
    return {
        "unit_loads": model.source, "files": dict(zip(model.channels, model.files, strict=True)),
        "loads": loads.source, "channels": list(model.channels), "rate_hz": loads.rate,
        "block_duration_s": block_duration, "mean_stress": mean_stress,
        "sn_curve": {"k": sn_curve.k, "sd_pa": sn_curve.sd, "nd": sn_curve.nd,
                     "k2": None if math.isinf(sn_curve.k2) else sn_curve.k2,
                     "below_knee": "endurance limit" if math.isinf(sn_curve.k2) else f"slope {sn_curve.k2:g}",
                     "name": sn_curve.name, "source": sn_curve.source},
        **result.info,
        "worst": {"id": int(model.location_ids()[worst]), "xyz_m": model.coordinates()[worst].tolist(),
                  "damage_per_block": float(result.damage[worst]),
                  "life_blocks": None if math.isinf(life) else life,
                  "life_h": None if math.isinf(life) else life * block_duration / 3600.0,
                  "infinite_life": math.isinf(life)},
    }


def write_damage_map(target: str | os.PathLike, model: UnitLoadModel, loads: LoadHistories, result: DamageMap,
                     sn_curve, *, block_duration: float, mean_stress: str | None = None, top: int = 20,
                     extra: Callable[[Path, dict], None] | None = None, inputs=(), force: bool = False) -> Path:
    """Write ``target/`` with damage.vtu, hotspots.csv and summary.json, atomically.

    Parameters
    ----------
    target : path
        The results folder (replaced only when everything is written).
    model, loads, result, sn_curve
        What :func:`damage_map` was given and returned.
    block_duration : float
        Duration of one block, s (life in hours).
    mean_stress : str, optional
        How the correction was given (for the summary).
    top : int
        Rows of hotspots.csv.
    extra : callable(folder, summary), optional
        Writes more files into the staging folder (e.g. the HTML report).
    inputs : iterable of path
        The files the map was made from: the folder may never be one holding them.
    force : bool
        Replace a non-empty folder that roadload did not write.

    Returns
    -------
    Path
        ``target``.
    """
    results = _results()
    target = Path(target)
    summary = map_summary(model, loads, result, sn_curve, block_duration=block_duration, mean_stress=mean_stress)
    with results.results_folder(target, inputs, force) as folder:
        _write_vtu(folder / "damage.vtu", model, result)
        table = hotspots(model, result, top, block_duration)
        results.atomic_write_text(folder / "hotspots.csv", table.to_csv(index=False))
        results.write_json(folder / "summary.json", summary)
        if extra is not None:
            extra(folder, summary)
    return target
