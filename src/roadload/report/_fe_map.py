"""The report page of a finite-element damage map: the part coloured by log damage (plotly Mesh3d
of its outer surface) and the hot-spot table."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from roadload.report._charts import Chart
from roadload.report._html import Section, note, render_page, table

# faces of each volume cell by its corner nodes (VTK node order); quads are split in two triangles
_FACES = {
    "tetra": ((0, 2, 1), (0, 1, 3), (1, 2, 3), (0, 3, 2)),
    "hexahedron": ((0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)),
    "wedge": ((0, 1, 2), (3, 5, 4), (0, 3, 4, 1), (1, 4, 5, 2), (2, 5, 3, 0)),
}
_FACES["tetra10"] = _FACES["tetra"]
_FACES["hexahedron20"] = _FACES["hexahedron"]


def surface_triangles(cells) -> tuple[np.ndarray, np.ndarray]:
    """Outer-surface triangles of volume cells (faces that belong to one cell only) and, for
    each, the index of the cell it bounds (cells numbered across blocks).

    Returns
    -------
    triangles : array (t, 3) of node indices
    owner : array (t,) of cell indices
    """
    faces, owners, offset = [], [], 0
    for kind, block in cells:
        block = np.asarray(block)
        if kind in ("triangle", "quad"):
            for face in ((0, 1, 2),) if kind == "triangle" else ((0, 1, 2, 3),):
                faces.append(block[:, face])
                owners.append(np.arange(len(block)) + offset)
        for face in _FACES.get(kind, ()):
            faces.append(np.pad(block[:, face], ((0, 0), (0, 4 - len(face))), constant_values=-1))
            owners.append(np.arange(len(block)) + offset)
        offset += len(block)
    if not faces:
        return np.empty((0, 3), dtype=np.int64), np.empty(0, dtype=np.int64)
    width = max(f.shape[1] for f in faces)
    faces = np.concatenate([np.pad(f, ((0, 0), (0, width - f.shape[1])), constant_values=-1) for f in faces])
    owners = np.concatenate(owners)
    key = np.sort(faces, axis=1)
    _, first, counts = np.unique(key, axis=0, return_index=True, return_counts=True)
    outer = first[counts == 1]
    faces, owners = faces[outer], owners[outer]
    tri = [faces[:, :3]]
    own = [owners]
    quad = faces[:, 3] >= 0 if faces.shape[1] > 3 else np.zeros(len(faces), dtype=bool)
    if quad.any():
        tri.append(faces[quad][:, [0, 2, 3]])
        own.append(owners[quad])
    return np.concatenate(tri), np.concatenate(own)


def _log_damage(damage: np.ndarray) -> tuple[np.ndarray, float]:
    positive = damage[damage > 0]
    floor = (math.log10(positive.max()) - 12.0) if positive.size else -12.0
    with np.errstate(divide="ignore"):
        return np.maximum(np.log10(np.where(damage > 0, damage, 10.0 ** floor)), floor), floor


def _view(model, result) -> Chart:
    points = model.mesh.points
    triangles, owner = surface_triangles(model.mesh.cells)
    logd, floor = _log_damage(result.damage)
    colorbar = {"title": {"text": "log10 damage"}}
    if len(triangles) == 0:  # no volume cells (e.g. an OP2 without elements): the nodes as points
        xyz = model.coordinates()
        trace = {"type": "scatter3d", "mode": "markers", "x": xyz[:, 0].tolist(), "y": xyz[:, 1].tolist(),
                 "z": xyz[:, 2].tolist(), "marker": {"size": 3, "color": logd.tolist(), "colorscale": "Jet",
                                                    "colorbar": colorbar}}
    else:
        used, inverse = np.unique(triangles, return_inverse=True)
        ijk = inverse.reshape(-1, 3)
        trace = {"type": "mesh3d", "x": np.round(points[used, 0], 6).tolist(),
                 "y": np.round(points[used, 1], 6).tolist(), "z": np.round(points[used, 2], 6).tolist(),
                 "i": ijk[:, 0].tolist(), "j": ijk[:, 1].tolist(), "k": ijk[:, 2].tolist(),
                 "colorscale": "Jet", "colorbar": colorbar, "flatshading": True}
        if model.location == "point":
            trace.update(intensity=np.round(logd[used], 4).tolist(), intensitymode="vertex")
        else:
            trace.update(intensity=np.round(logd[owner], 4).tolist(), intensitymode="cell")
    layout = {"scene": {"aspectmode": "data", "xaxis": {"title": {"text": "x [m]"}},
                        "yaxis": {"title": {"text": "y [m]"}}, "zaxis": {"title": {"text": "z [m]"}}},
              "height": 640, "margin": {"l": 0, "r": 0, "t": 30, "b": 0}}
    return Chart("chart-fe-damage", [trace], layout,
                 caption=f"Damage per block on the part's surface, log10; values below 10^{floor:.1f} (and "
                         "zero damage) at the bottom of the scale.")


def _cell(column: str, value):
    if column == "id":
        return str(value)
    return bool(value) if column == "screened" else float(value)


def damage_map_page(model, result, summary: dict, hotspots) -> str:
    """The HTML page of a damage map (self-contained; plotly.js inline).

    Parameters
    ----------
    model : roadload.fe.UnitLoadModel
    result : roadload.fe.DamageMap
    summary : dict
        What summary.json holds.
    hotspots : pandas.DataFrame
        The hot-spot table (roadload.fe.hotspots).
    """
    from plotly.offline import get_plotlyjs

    worst = summary["worst"]
    screening = summary["screening"]
    facts = [["equivalent", summary["equivalent"]], ["locations", f"{summary['locations']} {summary['location']}s"],
             ["samples per block", summary["samples_per_block"]], ["block duration [s]", summary["block_duration_s"]],
             ["critical damage sum", summary["critical_damage"]],
             ["S-N curve", f"k={summary['sn_curve']['k']:g}, S_D={summary['sn_curve']['sd_pa'] / 1e6:g} MPa, "
                           f"N_D={summary['sn_curve']['nd']:g}, below knee: {summary['sn_curve']['below_knee']}"],
             ["mean-stress correction", summary["mean_stress"] or "none"],
             ["screened (bound below threshold)", f"{screening['screened']} of {summary['locations']}"],
             ["worst damage per block", worst["damage_per_block"]],
             ["shortest life [blocks]", "infinite" if worst["infinite_life"] else worst["life_blocks"]],
             ["shortest life [h]", "infinite" if worst["infinite_life"] else worst["life_h"]]]
    header = list(hotspots.columns)
    rows = [[_cell(column, value) for column, value in zip(header, row, strict=True)]
            for row in hotspots.itertuples(index=False)]
    sections = [
        Section("fe-map", "Damage map", [table(["quantity", "value"], facts), _view(model, result)]),
        Section("fe-hotspots", "Hot spots", [
            note("The most damaged nodes; damage per block, life in blocks = critical sum / damage "
                 "(Palmgren-Miner, (SuspensionFatigueOpt) eq. 3)."),
            table(header, rows)]),
        Section("fe-bound", "Screening", [note(f"Bound: {screening['bound']}. Threshold damage per block: "
                                              f"{screening['threshold_damage_per_block']}.")]),
    ]
    return render_page("Finite-element damage map", f"unit loads {summary['unit_loads']}; loads {summary['loads']}",
                       sections, get_plotlyjs())


def write_damage_map_report(out, model, histories, result, curve, *, block_duration: float,
                            mean_stress: str | None = None, top: int = 20, inputs=(), force: bool = False) -> Path:
    """The results folder of a damage map (roadload.fe.write_damage_map) with report.html.

    Parameters
    ----------
    out : path
        The folder, written atomically.
    model, histories, result, curve
        The unit-load model, the load histories, the DamageMap and the S-N curve.
    block_duration : float
        Duration of one block, s.
    mean_stress : str, optional
        How the correction was given (for the page and the summary).
    top : int
        Rows of the hot-spot table.
    inputs : iterable of path
        The files the map was made from: the folder may never be one holding them.
    force : bool
        Replace a non-empty folder that roadload did not write.
    """
    from roadload import fe

    def page(folder: Path, summary: dict) -> None:
        html = damage_map_page(model, result, summary, fe.hotspots(model, result, top, block_duration))
        (folder / "report.html").write_text(html, encoding="utf-8")

    return fe.write_damage_map(out, model, histories, result, curve, block_duration=block_duration,
                               mean_stress=mean_stress, top=top, extra=page, inputs=inputs,
                               force=force)
