"""Interactive charts of the report as plain plotly.js figure specifications (data + layout dicts).

The report draws with plotly.js, embedded once in the page (:mod:`roadload.report._html`), so
every chart zooms, pans, shows values on hover and saves itself as a PNG without a network. The
figures are built here as plain dicts, not through ``plotly.graph_objects``: that keeps the
output small and byte-for-byte deterministic (fixed ids, rounded numbers, sorted keys) and fast
for long records.

Long records are reduced by :func:`minmax_decimate` (the minimum and maximum of each bucket
are kept), so a peak is never lost between drawn points; marked peaks are found on the full
record.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

MAX_POINTS = 4000  # drawn points per trace; beyond this the trace is min/max-decimated

_BLUE, _RED, _GREY, _GREEN, _ORANGE = "#1f4e79", "#c00000", "#9a9a9a", "#2e7d32", "#e07b00"
_AXIS_COLOURS = {"x": "#1f4e79", "y": "#2e7d32", "z": "#e07b00", "magnitude": "#6a1b9a",
                 "fx": "#1f4e79", "fy": "#2e7d32", "fz": "#e07b00", "mx": "#1f4e79", "my": "#2e7d32",
                 "mz": "#e07b00", "axial": "#5d4037"}
_GAP_PX = 26  # between stacked panels: room for the next panel's name
_FONT = {"family": "system-ui, -apple-system, Segoe UI, Roboto, sans-serif", "size": 12}


@dataclass(frozen=True)
class Chart:
    """One plotly.js figure: the id of its ``<div>``, its traces, its layout and a caption."""

    id: str
    data: list
    layout: dict
    caption: str = ""

    def spec(self) -> dict:
        return {"data": self.data, "layout": self.layout}


def chart_id(*parts: str) -> str:
    """A chart's element id from its parts: 'chart-' + parts joined by '-', characters outside
    [A-Za-z0-9_-] replaced by '-' (channel names may hold anything)."""
    return "chart-" + "-".join(re.sub(r"[^A-Za-z0-9_-]", "-", p) for p in parts)


def pretty_unit(unit: str) -> str:
    """``m/s^2`` -> ``m/s²`` and ``1`` -> ``-`` for axis labels."""
    if unit in ("1", ""):
        return "-"
    return unit.replace("^2", "²").replace("^3", "³").replace("^1.75", "^1.75")


def label(name: str, unit: str) -> str:
    """An axis label 'name [unit]'."""
    return f"{name} [{pretty_unit(unit)}]"


def numbers(values, digits: int = 6) -> list:
    """Values rounded to ``digits`` significant digits as JSON-ready floats (NaN/inf -> None)."""
    out = []
    for v in np.asarray(values, dtype=np.float64).ravel():
        out.append(float(f"{v:.{digits}g}") if np.isfinite(v) else None)
    return out


def minmax_decimate(x: np.ndarray, y: np.ndarray, max_points: int = MAX_POINTS):
    """Reduce (x, y) to at most ``max_points`` points keeping each bucket's minimum and maximum.

    The record is cut into ``max_points // 2`` buckets of equal sample count; from each the
    samples holding the bucket's smallest and largest value are kept, in time order. The drawn
    line therefore has the same envelope as the full one, and its extremes are the record's.
    """
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    n = y.size
    if n <= max_points:
        return x, y
    buckets = max(1, max_points // 2)
    size = -(-n // buckets)
    padded = np.concatenate([y, np.full(size * buckets - n, y[-1])]).reshape(buckets, size)
    base = np.arange(buckets) * size
    lo = np.minimum(base + np.argmin(padded, axis=1), n - 1)
    hi = np.minimum(base + np.argmax(padded, axis=1), n - 1)
    keep = np.unique(np.concatenate([lo, hi]))
    return x[keep], y[keep]


def _axis(title: str, **extra) -> dict:
    return {"title": {"text": title}, "showline": True, "linecolor": "#888", "mirror": True,
            "gridcolor": "#e4e4e4", "zeroline": False, "ticks": "outside", **extra}


def _layout(height: int, title: str = "", **extra) -> dict:
    layout = {"height": height, "margin": {"l": 80, "r": 30, "t": 40 if title else 16, "b": 50},
              "font": _FONT, "plot_bgcolor": "#ffffff", "paper_bgcolor": "#ffffff", "showlegend": False}
    if title:
        layout["title"] = {"text": title, "x": 0.01, "xanchor": "left", "font": {"size": 14}}
    layout.update(extra)
    return layout


def short_names(names: list[str]) -> list[str]:
    """Panel labels: the names without the '_'-separated prefix they share ('wheel_center_ax' -> 'ax')."""
    if len(names) < 2:
        return list(names)
    split = [n.split("_") for n in names]
    common = 0
    while all(len(p) > common + 1 for p in split) and len({p[common] for p in split}) == 1:
        common += 1
    return ["_".join(p[common:]) for p in split]


def _panel_name(name: str, yref: str) -> dict:
    """The channel's full name written in the top-left corner of its panel."""
    return {"text": name, "xref": "x domain", "yref": f"{yref} domain", "x": 0.0, "y": 1.0, "xanchor": "left",
            "yanchor": "bottom", "showarrow": False, "font": {"size": 11, "color": "#333"}}


def _stack_domains(n: int, gap: float = 0.05) -> list[tuple[float, float]]:
    """Vertical domains of n stacked panels, the first on top."""
    h = (1.0 - gap * (n - 1)) / n
    return [(1.0 - (i + 1) * h - i * gap, 1.0 - i * h - i * gap) for i in range(n)]


def time_panels(chart_id: str, time: np.ndarray, panels: list[tuple[str, str, np.ndarray]], *,
                title: str = "", mark_peaks: bool = True, caption: str = "",
                overlay: list[np.ndarray | None] | None = None, overlay_name: str = "before") -> Chart:
    """Stacked panels against one shared, zoomable time axis (SuspensionLoadsMethod, figures 9-11 layout).

    Parameters
    ----------
    panels : list of (name, unit, values)
        One panel per entry, top to bottom; the largest absolute value of each is marked
        and labelled (found on the full record, not on the decimated line).
    overlay : optional list (one per panel) of a second line drawn in grey beneath the first,
        e.g. the signal before conditioning.
    """
    n = len(panels)
    height = 170 * n + 90
    domains = _stack_domains(n, gap=_GAP_PX / (height - 90) if n > 1 else 0.0)
    data, annotations = [], []
    layout = _layout(height, title, hovermode="x unified", annotations=annotations)
    labels = short_names([p[0] for p in panels])
    for i, (name, unit, values) in enumerate(panels):
        yref = "y" if i == 0 else f"y{i + 1}"
        if n > 1:
            annotations.append(_panel_name(name, yref))
        colour = _AXIS_COLOURS.get(name.rsplit("_", 1)[-1] if "_" in name else name, _BLUE)
        if overlay is not None and overlay[i] is not None:
            tx, ty = minmax_decimate(time, overlay[i])
            data.append({"type": "scattergl" if tx.size > 20000 else "scatter", "mode": "lines",
                         "x": numbers(tx, 9), "y": numbers(ty), "yaxis": yref, "name": f"{name} ({overlay_name})",
                         "line": {"color": _GREY, "width": 1}})
        tx, ty = minmax_decimate(time, values)
        data.append({"type": "scatter", "mode": "lines", "x": numbers(tx, 9), "y": numbers(ty), "yaxis": yref,
                     "name": name, "line": {"color": colour, "width": 1.2}})
        if mark_peaks and values.size:
            k = int(np.argmax(np.abs(values)))
            data.append({"type": "scatter", "mode": "markers", "x": numbers([time[k]], 9),
                         "y": numbers([values[k]]), "yaxis": yref, "name": f"peak {name}", "cliponaxis": False,
                         "marker": {"color": _RED, "size": 8, "symbol": "circle-open", "line": {"width": 2}}})
            # the label beside the marker, on the side with room, so it never covers the next panel
            right_side = time[k] < time[0] + 0.8 * (time[-1] - time[0])
            annotations.append({"x": float(f"{time[k]:.9g}"), "y": float(f"{values[k]:.6g}"), "xref": "x",
                                "yref": yref, "text": f"peak {values[k]:.4g} {pretty_unit(unit)}",
                                "showarrow": True, "arrowhead": 0, "ax": 30 if right_side else -30, "ay": 0,
                                "xanchor": "left" if right_side else "right",
                                "font": {"color": _RED, "size": 11}, "bgcolor": "rgba(255,255,255,0.85)"})
        key = "yaxis" if i == 0 else f"yaxis{i + 1}"
        layout[key] = _axis(label(labels[i], unit), domain=list(domains[i]), anchor="x")
    # a fixed range: the autorange would widen to make room for the peak labels
    span = [float(f"{time[0]:.9g}"), float(f"{time[-1]:.9g}")] if time.size > 1 else None
    layout["xaxis"] = _axis("time [s]", anchor=f"y{n}" if n > 1 else "y", range=span)
    return Chart(chart_id, data, layout, caption)


def psd_panels(chart_id: str, frequency: np.ndarray, panels: list[tuple[str, str, np.ndarray, np.ndarray | None]], *,
               band: tuple[float, float] | None = None, title: str = "", caption: str = "",
               names: tuple[str, str] = ("before conditioning", "after conditioning")) -> Chart:
    """Power spectral densities on log scales, one panel per channel, optional pass band shaded.

    ``panels`` holds (name, unit of the signal, PSD after, PSD before or None); the PSD axis is
    labelled in unit²/Hz.
    """
    n = len(panels)
    height = 170 * n + 90
    domains = _stack_domains(n, gap=_GAP_PX / (height - 90) if n > 1 else 0.0)
    f = frequency[1:]  # the 0 Hz bin has no place on a log axis
    data, shapes, annotations = [], [], []
    two_lines = any(p[3] is not None for p in panels)
    layout = _layout(height, title, hovermode="x unified", shapes=shapes, showlegend=two_lines,
                     annotations=annotations,
                     legend={"orientation": "h", "x": 0.3, "xanchor": "left", "y": 1.0, "yanchor": "bottom"})
    labels = short_names([p[0] for p in panels])
    for i, (name, unit, after, before) in enumerate(panels):
        yref = "y" if i == 0 else f"y{i + 1}"
        if n > 1:
            annotations.append(_panel_name(name, yref))
        if before is not None:
            data.append({"type": "scatter", "mode": "lines", "x": numbers(f), "y": numbers(before[1:]),
                         "yaxis": yref, "name": names[0], "legendgroup": "before", "showlegend": i == 0,
                         "line": {"color": _GREY, "width": 1}})
        data.append({"type": "scatter", "mode": "lines", "x": numbers(f), "y": numbers(after[1:]), "yaxis": yref,
                     "name": names[1] if before is not None else name, "legendgroup": "after",
                     "showlegend": i == 0, "line": {"color": _BLUE, "width": 1.2}})
        if band is not None:
            shapes.append({"type": "rect", "xref": "x", "yref": f"{yref} domain", "x0": band[0], "x1": band[1],
                           "y0": 0, "y1": 1, "fillcolor": "#9dc3e6", "opacity": 0.25, "line": {"width": 0},
                           "layer": "below"})
        key = "yaxis" if i == 0 else f"yaxis{i + 1}"
        u = pretty_unit(unit)
        unit_sq = "1/Hz" if unit in ("1", "") else (f"{u}²/Hz" if u.isalpha() else f"({u})²/Hz")
        layout[key] = _axis(f"PSD {labels[i]} [{unit_sq}]", domain=list(domains[i]), anchor="x", type="log",
                            exponentformat="power")
    layout["xaxis"] = _axis("frequency [Hz]", anchor=f"y{n}" if n > 1 else "y", type="log", dtick="D2")
    return Chart(chart_id, data, layout, caption)


def curve(chart_id: str, x: np.ndarray, y: np.ndarray, x_label: str, y_label: str, *, title: str = "",
          caption: str = "", height: int = 280) -> Chart:
    """One line with a marker at each computed point, y against x (a K&C curve)."""
    data = [{"type": "scatter", "mode": "lines+markers", "x": numbers(x), "y": numbers(y), "name": y_label,
             "line": {"color": _BLUE, "width": 1.6}, "marker": {"size": 4}}]
    # the value at the abscissa under the pointer, not only on a marker hit
    layout = _layout(height, title, hovermode="x unified", xaxis=_axis(x_label), yaxis=_axis(y_label))
    return Chart(chart_id, data, layout, caption)


def range_mean_heatmap(chart_id: str, counts: np.ndarray, range_edges: np.ndarray, mean_edges: np.ndarray,
                       unit: str, *, title: str = "", caption: str = "") -> Chart:
    """Range-mean matrix as a heat map, log colour scale of the cycle counts (empty cells blank)."""
    counts = np.asarray(counts, dtype=np.float64)
    rc = 0.5 * (range_edges[1:] + range_edges[:-1])
    mc = 0.5 * (mean_edges[1:] + mean_edges[:-1])
    z = np.where(counts > 0, np.log10(np.where(counts > 0, counts, 1.0)), np.nan)
    top = float(np.nanmax(z)) if np.any(counts > 0) else 0.0
    bottom = min(0.0, float(np.nanmin(z))) if np.any(counts > 0) else 0.0  # half cycles count 0.5
    ticks = ([bottom] if bottom < 0 else []) + list(range(0, int(np.floor(top)) + 1))
    u = pretty_unit(unit)
    data = [{"type": "heatmap", "x": numbers(mc), "y": numbers(rc),
             "z": [numbers(row, 4) for row in z], "customdata": [numbers(row, 6) for row in counts],
             "colorscale": "Viridis", "zmin": bottom, "zmax": max(top, bottom + 0.5), "hoverongaps": False,
             "colorbar": {"title": {"text": "cycles"}, "tickvals": numbers(ticks),
                          "ticktext": [f"{10 ** t:.3g}" for t in ticks]},
             "hovertemplate": f"mean %{{x:.4g}} {u}<br>range %{{y:.4g}} {u}<br>cycles %{{customdata}}<extra></extra>"}]
    layout = _layout(360, title, xaxis=_axis(f"mean [{u}]"), yaxis=_axis(f"range [{u}]"))
    return Chart(chart_id, data, layout, caption)


def exceedance(chart_id: str, ranges: np.ndarray, counts: np.ndarray, unit: str, *, title: str = "",
               caption: str = "") -> Chart:
    """Cumulative load spectrum: number of cycles with a range at least R, against R."""
    order = np.argsort(ranges)[::-1]
    r = np.asarray(ranges, dtype=np.float64)[order]
    n = np.cumsum(np.asarray(counts, dtype=np.float64)[order])
    data = [{"type": "scatter", "mode": "lines", "x": numbers(n), "y": numbers(r), "line": {"shape": "hv",
             "color": _BLUE, "width": 1.6}, "name": "cycles",
             "hovertemplate": f"%{{x:.4g}} cycles with range >= %{{y:.4g}} {pretty_unit(unit)}<extra></extra>"}]
    layout = _layout(360, title, xaxis=_axis("cumulative cycles [-]", type="log"),
                     yaxis=_axis(label("range", unit)))
    return Chart(chart_id, data, layout, caption)


def bars(chart_id: str, names: list[str], values: np.ndarray, y_label: str, *, title: str = "",
         caption: str = "", height: int = 300) -> Chart:
    """One bar per name (e.g. a DOE main effect per variable), positive blue, negative orange."""
    values = np.asarray(values, dtype=np.float64)
    colours = [_BLUE if v >= 0 else _ORANGE for v in values]
    data = [{"type": "bar", "x": list(names), "y": numbers(values), "marker": {"color": colours}, "name": y_label,
             "hovertemplate": "%{x}: %{y:.4g}<extra></extra>"}]
    layout = _layout(height, title, hovermode="closest", xaxis=_axis("variable"), yaxis=_axis(y_label))
    return Chart(chart_id, data, layout, caption)


_SERIES = (_BLUE, _ORANGE, _GREEN, "#6a1b9a", _RED, "#5d4037", _GREY, "#00838f")


def grouped_bars(chart_id: str, categories: list[str], series: list[tuple[str, np.ndarray]], x_label: str,
                 y_label: str, *, title: str = "", caption: str = "", height: int = 320) -> Chart:
    """Bars grouped by category, one colour per series (e.g. the damage of each lap, one series per corner).

    Parameters
    ----------
    chart_id : str
        The chart's element id (:func:`chart_id`).
    categories : list of str
        The groups along x (laps, channels).
    series : list of (str, ndarray)
        Each series' name and its value per category (NaN: no bar).
    x_label, y_label : str
        Axis titles.
    title, caption : str
        The chart's title and the caption under it.
    height : int
        Height in px.

    Returns
    -------
    Chart
        The figure.
    """
    data = [{"type": "bar", "x": list(categories), "y": numbers(np.asarray(values, dtype=np.float64)), "name": name,
             "marker": {"color": _SERIES[i % len(_SERIES)]},
             "hovertemplate": f"{name}, %{{x}}: %{{y:.4g}}<extra></extra>"} for i, (name, values) in enumerate(series)]
    layout = _layout(height, title, hovermode="x", barmode="group", xaxis=_axis(x_label), yaxis=_axis(y_label),
                     showlegend=len(series) > 1)
    return Chart(chart_id, data, layout, caption)
