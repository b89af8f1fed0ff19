"""Section renderers of the report: job and model, input signal, load histories, channel table.

Each renderer takes plain data (the summary's dicts, :class:`~roadload.signals.Signal` objects)
and returns a :class:`~roadload.report.Section`, or ``None`` when its data is absent: the
report shows only what the run produced, never an empty placeholder. The evaluation sections
(K&C, rainflow, comfort) are in :mod:`roadload.report._evaluation`.
"""

from __future__ import annotations

import html as _html

import numpy as np

from roadload.report import _charts as charts
from roadload.report._html import Section, fmt, note, table
from roadload.signals import Signal

#: Result groups that are the run's input, shown in the input section rather than as loads.
INPUT_GROUPS = ("excitation", "measured", "conditioned")

#: Labels and SI units of summary keys (the summary's own key names carry the unit as a suffix).
_KEYS = {
    "class": ("ISO 8608 road class", ""), "length_m": ("length", "m"), "dx_m": ("sample spacing", "m"),
    "seed": ("random seed", ""), "speed_m_s": ("speed", "m/s"), "iri_m_km": ("IRI", "m/km"),
    "file": ("file", ""), "rate_hz": ("sample rate", "Hz"), "duration_s": ("duration", "s"),
    "bandpass_hz": ("band-pass (Butterworth)", "Hz"), "order": ("filter order", ""),
    "zero_phase": ("zero phase (forward-backward)", ""),
    "sprung_mass": ("sprung mass", "kg"), "unsprung_mass": ("unsprung mass", "kg"),
    "spring_stiffness": ("spring stiffness (wheel rate)", "N/m"), "damping": ("damping", "N s/m"),
    "tyre_stiffness": ("tyre stiffness", "N/m"), "tyre_damping": ("tyre damping", "N s/m"),
    # a wheel-loader job's road (both tracks) and model
    "track_width_m": ("track width", "m"), "iri_left_m_km": ("IRI, left track", "m/km"),
    "iri_right_m_km": ("IRI, right track", "m/km"), "speeds_kmh": ("speeds", "km/h"),
    "step_s": ("integration step", "s"), "name": ("machine", ""), "variants": ("variants", ""),
}

#: tables longer than this (rows) are folded into a <details> element
LONG_TABLE = 40

_VECTOR_SUFFIXES = (("x", "y", "z"), ("fx", "fy", "fz"), ("mx", "my", "mz"))


def _key_table(d: dict, header=("quantity", "value", "unit")) -> str:
    rows = []
    for key, value in d.items():
        if isinstance(value, dict):
            value = ", ".join(f"{k} = {v}" for k, v in value.items())
        name, unit = _KEYS.get(key, (key.replace("_", " "), ""))
        rows.append([name, value, unit])
    return table(list(header), rows)


def _model_parameters(model: dict) -> dict:
    """A model's parameter block, or (a suspension's summary has none) its other entries."""
    if model.get("parameters"):
        return model["parameters"]
    skip = ("kind", "parameters", "modes", "dynamic_load_coefficient")
    return {k: (", ".join(map(str, v)) or "none") if isinstance(v, list) else v
            for k, v in model.items() if k not in skip}


def job_section(summary: dict) -> Section:
    """Job, source (road or measurement), conditioning and model: parameters, modes, DLC.

    Parameters
    ----------
    summary : dict
        The results folder's summary (its ``job``, ``road``/``measurement``, ``conditioning`` and
        ``model`` blocks).
    """
    job = summary.get("job", {})
    blocks = [table(["job", "source", "model"], [[str(job.get("name", "")), str(job.get("source", "")),
                                                  str(job.get("model") or "none")]])]
    tables = []
    for key, title in (("road", "Road"), ("measurement", "Measurement"), ("conditioning", "Conditioning")):
        if key in summary:
            tables.append(f"<div><h3>{title}</h3>{_key_table(summary[key])}</div>")
    model = summary.get("model")
    if model:
        tables.append(f"<div><h3>Model: {_html.escape(str(model.get('kind', '')))}</h3>"
                      f"{_key_table(_model_parameters(model), ('parameter', 'value', 'unit'))}</div>")
    blocks.append('<div class="tables">' + "".join(tables) + "</div>")
    if model and model.get("modes"):
        rows = [[name, m.get("undamped_frequency_hz"), m.get("natural_frequency_hz"), m.get("damped_frequency_hz"),
                 m.get("damping_ratio")] for name, m in model["modes"].items()]
        blocks.append("<h3>Modes</h3>" + table(["mode", "undamped frequency [Hz]", "natural frequency [Hz]",
                                                 "damped frequency [Hz]", "damping ratio [-]"], rows))
    if model and model.get("kind") == "quarter_car":
        blocks.append(note(TYRE_FORCE_NOTE.format(static=fmt(_static_wheel_load(model)))))
    if model and model.get("dynamic_load_coefficient") is not None:
        blocks.append(note(f"Dynamic load coefficient (std of the tyre force / static wheel load): "
                           f"{fmt(model['dynamic_load_coefficient'])}"))
    return Section("job", "Job and model", blocks)


#: what the quarter car's ``tyre_force`` channel is (QuarterCar.simulate: k_t (u - x) + c_t (u' - x'))
TYRE_FORCE_NOTE = ("tyre_force is the dynamic part of the tyre force only: its change from the static wheel "
                   "load W = (m_s + m_u) g = {static} N (compression positive); the contact force is W + tyre_force, "
                   "and the tyre leaves the road where tyre_force < -W.")


def _static_wheel_load(model: dict) -> float:
    """(m_s + m_u) g of a quarter-car summary, N (g = 9.80665 m/s^2, as the quarter car)."""
    parameters = model.get("parameters", {})
    return (float(parameters.get("sprung_mass", 0.0)) + float(parameters.get("unsprung_mass", 0.0))) * 9.80665


def psd_of(sig: Signal):
    """Welch PSD with 1 Hz resolution (segments of the largest power of two <= the rate)."""
    from roadload import signals

    nperseg = int(min(sig.n_samples, 2 ** int(np.log2(max(sig.rate, 8)))))
    return signals.welch(sig, nperseg=max(nperseg, 8) if sig.n_samples >= 8 else sig.n_samples)


def input_section(groups: dict[str, Signal], summary: dict, spectra: bool = True) -> Section | None:
    """The input signal before and after conditioning (time and PSD), or the road excitation.

    Parameters
    ----------
    groups : dict of str to Signal
        The result signals by name (``measured``, ``conditioned`` or the road excitation).
    summary : dict
        The results folder's summary (its ``conditioning`` block).
    spectra : bool
        False: time histories only, for a record the report drew from its envelope.
    """
    band = summary.get("conditioning", {}).get("bandpass_hz")
    if "measured" in groups:
        before = groups["measured"]
        after = groups.get("conditioned", before)
        conditioned = "conditioned" in groups
        panels = [(n, after.units[i], after.data[:, i]) for i, n in enumerate(after.names)]
        overlay = [before[n] if conditioned and n in before else None for n in after.names]
        text = ("Measured (grey) and after the zero-phase band-pass (blue); peaks of the conditioned signal "
                "marked." if conditioned else "Measured signal; peaks marked.")
        time_chart = charts.time_panels("chart-input-time", after.time, panels, overlay=overlay,
                                        overlay_name="measured", title="Input signal against time", caption=text)
        if not spectra:
            return Section("input", "Input signal", [time_chart, note(
                "The record is drawn from its envelope (the minimum and maximum of each stretch of samples, every "
                "peak kept); its spectrum is not drawn from it.")])
        f, psd_after = psd_of(after)
        _, psd_before = psd_of(before) if conditioned else (None, None)
        rows = [(n, after.units[i], psd_after[:, i],
                 psd_before[:, before.names.index(n)] if conditioned and n in before else None)
                for i, n in enumerate(after.names)]
        caption = ("Welch PSD, 1 Hz resolution; the pass band is shaded." if band else "Welch PSD, 1 Hz resolution.")
        psd_chart = charts.psd_panels("chart-input-psd", f, rows, band=tuple(band) if band else None,
                                      title="Power spectral density", caption=caption)
        return Section("input", "Input signal", [time_chart, psd_chart])
    if "excitation" in groups:
        sig = groups["excitation"]
        panels = [(n, sig.units[i], sig.data[:, i]) for i, n in enumerate(sig.names)]
        time_chart = charts.time_panels("chart-input-time", sig.time, panels, title="Road excitation at the tyre",
                                        caption="Road height under the tyre against time; the peak is marked.")
        f, psd = psd_of(sig)
        psd_chart = charts.psd_panels("chart-input-psd", f, [(n, sig.units[i], psd[:, i], None)
                                                             for i, n in enumerate(sig.names)],
                                      title="Power spectral density (temporal)",
                                      caption="Welch PSD, 1 Hz resolution.")
        return Section("input", "Input signal", [time_chart, psd_chart])
    return None


def element_groups(sig: Signal) -> list[tuple[str, list[str]]]:
    """Split a signal's channels into elements: (stem, [stem_x, stem_y, stem_z]) vectors, the rest
    one by one as (name, [name]); order as in the signal."""
    names = list(sig.names)
    taken, groups = set(), []
    for name in names:
        if name in taken:
            continue
        for suffixes in _VECTOR_SUFFIXES:
            for s in suffixes:
                if name.endswith("_" + s):
                    stem = name[: -len(s) - 1]
                    members = [f"{stem}_{t}" for t in suffixes]
                    if all(m in sig for m in members):
                        groups.append((stem, members))
                        taken.update(members)
                    break
            if name in taken:
                break
        if name not in taken:
            groups.append((name, [name]))
            taken.add(name)
    return groups


def loads_section(groups: dict[str, Signal], titles: dict[str, str] | None = None) -> Section | None:
    """Load histories of every element with peaks marked; vectors as x, y, z and magnitude
    panels (SuspensionLoadsMethod, figures 9-11).

    Parameters
    ----------
    groups : dict of str to Signal
        The result signals by name; every element's load history is shown.
    titles : dict of str to str, optional
        Heading per result name, in place of the name.
    """
    from roadload.report import _loads as loads

    titles = titles or {}
    blocks = []
    elements = loads.ordered_elements(groups)
    for group, sig in groups.items():
        if group in INPUT_GROUPS or group in elements:
            continue
        panels = []
        vectors = []
        for stem, members in element_groups(sig):
            units = [sig.units[sig.names.index(m)] for m in members]
            if len(members) == 3:
                vectors.append((stem, members, units))
            else:
                panels.append((members[0], units[0], sig[members[0]]))
        blocks.append(f"<h3>{_html.escape(titles.get(group, group.replace('_', ' ')))}</h3>")
        for stem, members, units in vectors:
            vector = [(m, u, sig[m]) for m, u in zip(members, units)]
            if len(set(units)) == 1:
                magnitude = np.sqrt(sum(v[2] ** 2 for v in vector))
                vector.append((f"{stem}_magnitude", units[0], magnitude))
            blocks.append(charts.time_panels(charts.chart_id("loads", group, stem), sig.time, vector,
                                             title=f"{stem}: x, y, z and magnitude",
                                             caption=f"{stem} in ISO 8855 axes (x forward, y left, z up); "
                                                     "the largest absolute value of each is marked."))
        if panels:
            blocks.append(charts.time_panels(charts.chart_id("loads", group), sig.time, panels,
                                             title=titles.get(group, group.replace("_", " ")),
                                             caption="The largest absolute value of each channel is marked."))
    if elements:
        blocks.append("<h3>Element loads (the ball joints first)</h3>")
        idle = []
        for group in elements:
            if loads.carries_load(groups[group]):
                blocks.extend(loads.element_charts(group, groups[group]))
            else:
                idle.append(group[len(loads.PREFIX):])
        if idle:
            blocks.append(note(f"No load over the record (not drawn): {', '.join(idle)}."))
    if not blocks:
        return None
    return Section("loads", "Load histories", blocks)


def channels_section(channels: dict) -> Section | None:
    """Min, max, peak, mean and RMS of every channel (SI units).

    Parameters
    ----------
    channels : dict
        The summary's channel statistics: result name -> channel name -> ``unit``, ``min``, ``max``,
        ``peak``, ``mean``, ``rms``.
    """
    rows = []
    for group, stats in channels.items():
        for name, s in stats.items():
            shown = f"{name} (dynamic part)" if name == "tyre_force" and group == "response" else name
            rows.append([group, shown, charts.pretty_unit(s["unit"]), s["min"], s["max"], s["peak"], s["mean"],
                         s["rms"]])
    if not rows:
        return None
    body = table(["result", "channel", "unit", "min", "max", "peak |x|", "mean", "RMS"], rows)
    if len(rows) > LONG_TABLE:  # a suspension job's every element: folded, the peak table above is the summary
        body = f"<details><summary>{len(rows)} channels (expand)</summary>{body}</details>"
    return Section("channels", "Channel statistics", [body])


def folder_section(files: list[tuple[str, int]], summary_text: str) -> Section:
    """The results folder's files and the summary as JSON (collapsed)."""
    rows = [[name, size / 1e3] for name, size in files]
    return Section("files", "Results folder", [
        table(["file", "size [kB]"], rows),
        "<details><summary>summary.json</summary><pre>" + _html.escape(summary_text) + "</pre></details>",
    ])
