"""The report sections of a wheel-loader job (``[model] kind = "wheel_loader"``), from its summary alone.

The ride table (ISO 2631-1 at the seat: a_w per axis, the comfort vector sum a_v and the health
value, Rehnberg2008 ch. 2) with suspended against unsuspended per load state and speed; a_w
against speed per variant; the ride modes against Olley's rules (Rehnberg2008, sec. 4.1); the
snaking and folding critical speeds of the articulated single track (Rehnberg2008, fig. 10).
"""

from __future__ import annotations

import numpy as np

from roadload.report import _charts as charts
from roadload.report._html import Grid, Section, note, table, verdict

#: values of the ride table: (column, heading, unit)
RIDE_COLUMNS = (("aw_x", "a_w,x", "m/s²"), ("aw_y", "a_w,y", "m/s²"), ("aw_z", "a_w,z", "m/s²"),
                ("comfort_av", "a_v", "m/s²"), ("health", "health", "m/s²"),
                ("wheel_load_fluct_front", "tyre-load fluct. front", "-"),
                ("wheel_load_fluct_rear", "tyre-load fluct. rear", "-"),
                ("strut_travel_range", "strut travel range", "m"))

#: what is compared suspended against unsuspended: (column, heading)
COMPARED = (("aw_x", "a_w,x"), ("aw_y", "a_w,y"), ("aw_z", "a_w,z"), ("comfort_av", "a_v"), ("health", "health"))

_COLOURS = ("#1f4e79", "#c00000", "#2e7d32", "#e07b00", "#6a1b9a", "#5d4037")


def ride_section(block: dict) -> Section | None:
    """The ride table, suspended against unsuspended, and a_w against speed per axis.

    Parameters
    ----------
    block : dict
        The summary's ``wheel_loader`` block (``ride`` rows by run and ``suspended_vs_unsuspended`` by load
        state and speed).
    """
    ride = list((block.get("ride") or {}).values())
    if not ride:
        return None
    blocks = []
    pairs = list((block.get("suspended_vs_unsuspended") or {}).values())
    if pairs:
        header = ["load", "speed [km/h]"] + [f"{h} unsusp. / susp. [m/s²]" for _, h in COMPARED] + ["a_w,z ratio"]
        rows = [[p["load"], p["speed_kmh"]]
                + [f"{p[f'{c}_unsuspended']:.3g} / {p[f'{c}_suspended']:.3g}" for c, _ in COMPARED]
                + [p["aw_z_ratio"]] for p in pairs]
        blocks.append("<h3>Suspended against unsuspended</h3>" + table(header, rows, caption=(
            "Seat values of the unsuspended machine / the suspended one (constant-mass gas spring), same road "
            "and speed; ratio = suspended / unsuspended.")))
    rows = [[r["variant"], r["speed_kmh"]] + [r[c] for c, _, _ in RIDE_COLUMNS] for r in ride]
    blocks.append("<h3>Every run</h3>" + table(["variant", "speed [km/h]"] + [f"{h} [{u}]" for _, h, u in RIDE_COLUMNS],
                                               rows))
    blocks.append(note("ISO 2631-1 at the seat point in cab axes: a_w,x and a_w,y weighted by Wd, a_w,z by Wk "
                       "(k = 1.4, 1.4, 1 in a_v and the health value); tyre-load fluctuation = std / mean of the "
                       "vertical tyre force of the worst tyre of the axle."))
    blocks.append(Grid(tuple(_aw_chart(ride, axis) for axis in ("x", "y", "z"))))
    return Section("ride", "Ride at the seat (ISO 2631-1)", blocks)


def _aw_chart(ride: list[dict], axis: str) -> charts.Chart:
    data = []
    variants = list(dict.fromkeys(r["variant"] for r in ride))
    for i, variant in enumerate(variants):
        rows = sorted((r for r in ride if r["variant"] == variant), key=lambda r: r["speed_kmh"])
        data.append({"type": "scatter", "mode": "lines+markers", "name": variant,
                     "x": charts.numbers([r["speed_kmh"] for r in rows]),
                     "y": charts.numbers([r[f"aw_{axis}"] for r in rows]),
                     "line": {"color": _COLOURS[i % len(_COLOURS)], "width": 1.6}, "marker": {"size": 6},
                     "hovertemplate": f"a_w,{axis} %{{y:.4g}} m/s²"})
    weighting = "Wk" if axis == "z" else "Wd"
    layout = charts._layout(320, f"seat a_w,{axis} ({weighting})", hovermode="x unified", showlegend=axis == "z",
                            xaxis=charts._axis("speed [km/h]"), yaxis=charts._axis(f"a_w,{axis} [m/s²]"),
                            legend={"font": {"size": 10}})
    return charts.Chart(charts.chart_id("wheel_loader", "aw", axis), data, layout,
                        caption=f"Weighted r.m.s. seat acceleration along {axis} against speed, per variant.")


def modes_section(block: dict) -> Section | None:
    """Bounce, pitch and roll frequencies per variant, and each against Olley's rules.

    Parameters
    ----------
    block : dict
        The summary's ``wheel_loader`` block (its ``modes`` by variant key).
    """
    modes = list((block.get("modes") or {}).values())
    if not modes:
        return None
    rows = [[m["variant"], m["bounce_hz"], m["pitch_hz"], m["roll_hz"], m["half_car_bounce_hz"],
             m["half_car_pitch_hz"]] for m in modes]
    blocks = [table(["variant", "bounce [Hz]", "pitch [Hz]", "roll [Hz]", "half car bounce [Hz]",
                     "half car pitch [Hz]"], rows, caption="Undamped modes of the multibody model linearised about "
                                                           "its static state, and of the equivalent half car.")]
    names = [r["name"] for r in modes[0]["olley"]]
    descriptions = {r["name"]: r["description"] for r in modes[0]["olley"]}
    rows = []
    for m in modes:
        by_name = {r["name"]: r for r in m["olley"]}
        rows.append([m["variant"]] + [verdict("below" if by_name[n]["passed"] else "above",
                                              f"{'holds' if by_name[n]['passed'] else 'fails'} "
                                              f"({by_name[n]['value']:.3g} / {by_name[n]['limit']:.3g})")
                                      for n in names])
    blocks.append("<h3>Olley's rules</h3>" + table(["variant"] + [n.replace("_", " ") for n in names], rows,
                                                   caption="value / limit of each rule"))
    blocks.append(note("; ".join(f"{n.replace('_', ' ')}: {descriptions[n]}" for n in names) + "."))
    return Section("modes", "Ride modes and Olley's rules", blocks)


def stability_section(block: dict) -> Section | None:
    """The articulated frame's snaking and folding critical speeds per variant.

    Parameters
    ----------
    block : dict
        The summary's ``wheel_loader`` block (each variant's ``stability`` in its ``modes`` entry).
    """
    modes = list((block.get("modes") or {}).values())
    if not modes:
        return None
    rows = []
    for m in modes:
        s = m["stability"]
        cells = [f"{s[k]:.4g}" if s[k] is not None and np.isfinite(s[k]) else f"stable to {s['searched_kmh']:.3g}"
                 for k in ("snaking_kmh", "folding_kmh")]
        rows.append([m["variant"], *cells])
    return Section("stability", "Stability of the articulated frame", [
        table(["variant", "snaking onset [km/h]", "folding onset [km/h]"], rows),
        note("Critical speeds of the linear single-track model of the articulated frame (front and rear unit "
             "joined at the steering joint, torsional steering stiffness and damping, two tyres' cornering "
             "stiffness per axle): snaking where an oscillatory eigenvalue turns unstable, folding where a real "
             "one crosses zero; searched up to the speed shown.")])
