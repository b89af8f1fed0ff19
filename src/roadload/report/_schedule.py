"""The report of a schedule (corners and laps) or a batch, from its ``summary.json`` alone.

``roadload run`` of a schedule and ``roadload batch`` write a ``summary.json`` whose ``schedule``
block says what was run (corners, laps or jobs, how the damage is scaled) and whose ``damage`` and
``peaks`` blocks hold, per corner (group) and element channel, the damage of each lap (item), the
sum, the scaled figure and the worst lap, and each peak with the lap it occurred in. The page
shows them lap by lap, compares the corners, and lists the folder's files, one line per lap's
folder (each has its own report).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from roadload.report import _charts as charts
from roadload.report._html import Grid, Raw, Section, note, table

#: peak rows shown open; longer tables are folded
OPEN_ROWS = 24
_KIND = {"damage": "damage (S-N curve)", "pseudo_damage": "pseudo-damage"}


def schedule_summary(folder: str | Path) -> tuple[dict, str] | None:
    """The summary and its text when ``folder`` is a schedule's or batch's results folder, else None.

    Parameters
    ----------
    folder : str or Path
        A results folder.
    """
    path = Path(folder) / "summary.json"
    if not path.is_file():
        return None
    text = path.read_text(encoding="utf-8")
    try:
        summary = json.loads(text)
    except json.JSONDecodeError:
        return None
    if not isinstance(summary, dict) or not isinstance(summary.get("schedule"), dict) or "job" in summary:
        return None
    return summary, text


def _label(group: str, summary: dict) -> str:
    return group if summary["schedule"].get("kind") != "batch" else "jobs"


def overview_section(summary: dict) -> Section:
    """What was run: the corners with their side, model and channels, the laps with their files, the scaling."""
    block = summary["schedule"]
    item = block.get("item", "lap")
    laps = block.get("laps", [])
    batch = block.get("kind") == "batch"
    head = [["name", block.get("name", "")], ["kind", block.get("kind", "")], [f"{item}s", len(laps)]]
    if not batch:
        head += [["corners", len(block.get("corners", {}))],
                 ["pieces (corner x lap)", len(block.get("pieces", []))]]
    head.append(["damage", block.get("scaling", {}).get("statement", "")])
    failed = block.get("failed", [])
    if failed:
        head.append(["failed", len(failed)])
    title = "Batch" if batch else "Schedule"
    blocks = ['<div class="tables">' + f"<div><h3>{title}</h3>{table(['quantity', 'value'], head)}</div></div>"]
    corners = block.get("corners", {})
    if corners and block.get("kind") != "batch":
        rows = [[name, c.get("side") or "", c.get("model") or "",
                 ", ".join(f"{a} = {ch}" for a, ch in (c.get("channels") or {}).items()),
                 ", ".join(c.get("flip") or []) or "none"] for name, c in corners.items()]
        blocks.append("<h3>Corners</h3>" + table(["corner", "side", "model file", "channels", "sign flipped"], rows))
    if laps:
        names = list(corners) if block.get("kind") != "batch" else []
        rows = [[lap.get("name") or "", *(lap.get("files", {}).get(c, "") for c in names),
                 *([lap.get("file", "")] if not names else [])] for lap in laps]
        header = [item, *(f"file: {c}" for c in names)] if names else [item, "job file"]
        blocks.append(f"<h3>{item.capitalize()}s</h3>" + f'<div class="wide">{table(header, rows)}</div>')
    if failed:
        rows = [[f.get("job", ""), f.get("reason", "")] for f in failed]
        blocks.append("<h3>Failed</h3>" + table([item, "reason"], rows)
                      + note("A failed run is left out of the totals below."))
    return Section("schedule", title, blocks)


def damage_section(summary: dict) -> Section | None:
    """Damage per lap and channel: one chart per channel (laps along x, a bar per corner), one table per corner."""
    damage = summary.get("damage") or {}
    item = summary["schedule"].get("item", "lap")
    channels = list(dict.fromkeys(c for per in damage.values() for c in per))
    if not channels:
        return None
    items = list(dict.fromkeys(lap for per in damage.values() for row in per.values() for lap in row["per_lap"]))
    found = []
    for channel in channels:
        series = [(_label(g, summary), np.array([per[channel]["per_lap"].get(i, np.nan) for i in items]))
                  for g, per in damage.items() if channel in per]
        kind = next(per[channel]["kind"] for per in damage.values() if channel in per)
        found.append(charts.grouped_bars(charts.chart_id("schedule", "damage", channel), items, series, item,
                                         f"{_KIND.get(kind, kind)} [-]", title=channel,
                                         caption=f"{channel}: each {item}'s {_KIND.get(kind, kind)} for one pass "
                                                 "of its record (Palmgren-Miner, summed over the cycles)."))
    blocks = [note(summary["schedule"].get("scaling", {}).get("statement", "")), Grid(tuple(found))]
    for group, per in damage.items():
        names = list(per)
        rows = [[i, *(per[c]["per_lap"].get(i) for c in names)] for i in items]
        rows.append([Raw("<b>total</b>"), *(per[c]["total"] for c in names)])
        rows.append([Raw("<b>scaled</b>"), *(per[c]["scaled"] for c in names)])
        rows.append([Raw(f"<b>worst {item}</b>"), *(_worst(per[c]) for c in names)])
        if any("life" in per[c] for c in names):
            rows.append([Raw("<b>life (targets)</b>"), *(per[c].get("life") for c in names)])
        header = [item, *(f"{c} [{_KIND.get(per[c]['kind'], '')}]" for c in names)]
        title = f"<h3>{_label(group, summary)}</h3>"
        blocks.append(title + f'<div class="wide">{table(header, rows)}</div>')
    return Section("damage", f"Damage per {item} and channel", blocks)


def _worst(row: dict) -> str:
    share = row.get("worst_share")
    return f"{row.get('worst_lap', '')}" + (f" ({100 * share:.0f} %)" if share is not None else "")


def corners_section(summary: dict) -> Section | None:
    """The corners side by side: scaled damage per channel (and relative to the worst corner), peak magnitudes."""
    damage = summary.get("damage") or {}
    if len(damage) < 2:
        return None
    groups = list(damage)
    channels = list(dict.fromkeys(c for per in damage.values() for c in per))
    rows, relative = [], []
    for channel in channels:
        values = np.array([damage[g][channel]["scaled"] if channel in damage[g] else np.nan for g in groups])
        worst = groups[int(np.nanargmax(values))] if np.any(np.isfinite(values)) else ""
        rows.append([channel, *(float(v) if np.isfinite(v) else None for v in values), worst])
        relative.append(values / np.nanmax(values) if np.any(values > 0) else values)
    chart = charts.grouped_bars(
        charts.chart_id("schedule", "corners"), channels,
        [(g, np.array([r[i] for r in relative])) for i, g in enumerate(groups)], "channel",
        "scaled damage / worst corner's [-]", title="damage per corner, relative to the worst corner",
        caption="Per channel, each corner's scaled damage divided by the largest of the corners (1: the worst).")
    blocks = [Grid((chart,)), table(["channel", *groups, "worst corner"], rows,
                                    caption="scaled damage per corner (" + summary["schedule"].get(
                                        "scaling", {}).get("statement", "") + ")")]
    return Section("corners", "Corners compared", blocks)


def peaks_section(summary: dict) -> Section | None:
    """The largest absolute value of every element channel over the laps, per corner, with the lap it came from."""
    peaks = summary.get("peaks") or {}
    groups = list(peaks)
    names = list(dict.fromkeys(n for per in peaks.values() for n in per))
    if not names:
        return None
    item = summary["schedule"].get("item", "lap")
    rows = []
    for name in names:
        unit = next(per[name].get("unit", "") for per in peaks.values() if name in per)
        cells = []
        for g in groups:
            row = peaks[g].get(name)
            cells += [row.get("peak") if row else None, (row.get("lap") or "") if row else ""]
        rows.append([name, unit, *cells])
    header = ["result.channel", "unit"]
    for g in groups:
        header += [f"{_label(g, summary)}: peak", item]
    body = f'<div class="wide">{table(header, rows)}</div>'
    forces = [r for r in rows if r[0].rsplit(".", 1)[-1] in ("magnitude", "axial")]
    blocks = []
    if len(rows) > OPEN_ROWS and forces:
        blocks.append("<h3>Force magnitudes and axial forces</h3>"
                      + f'<div class="wide">{table(header, forces)}</div>')
        body = f"<details><summary>every channel: {len(rows)} rows (expand)</summary>{body}</details>"
    blocks.append(body)
    blocks.append(note(f"Peak: the largest absolute value over the {item}s, SI units; the {item} it occurred in."))
    return Section("peaks", f"Peaks over the {item}s", blocks)


def files_section(folder: Path, summary: dict, summary_text: str) -> Section:
    """The folder's own files, and one line per lap's folder (its file count and size)."""
    pieces = [p.get("folder") for p in summary["schedule"].get("pieces", [])]
    rows = []
    for path in sorted(folder.iterdir()):
        if path.name.startswith(".") or path.name == "report.html" or path.name in pieces:
            continue
        if path.is_file():
            rows.append([path.name, path.stat().st_size / 1e3, ""])
    for name in pieces:
        sub = folder / name
        files = [f for f in sub.rglob("*") if f.is_file() and not f.name.startswith(".")] if sub.is_dir() else []
        size = sum(f.stat().st_size for f in files) / 1e3
        rows.append([f"{name}/", size, f"{len(files)} files, its own report.html"])
    return Section("files", "Results folder", [
        table(["file or folder", "size [kB]", "holds"], rows),
        "<details><summary>summary.json</summary><pre>" + _escape(summary_text) + "</pre></details>"])


def _escape(text: str) -> str:
    import html

    return html.escape(text)
