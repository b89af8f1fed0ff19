"""The totals of a schedule or a batch, from the summaries of its single runs alone.

Damage adds over laps (Palmgren-Miner's rule is a sum of cycle ratios, (SuspensionFatigueOpt, eq. 2)), so a
channel's total is the sum of its per-lap figures, scaled to what the laps stand for (a number of
repeats, of laps, or a distance); its worst lap is the one with the largest share. Peaks are the
largest over the laps, with the lap they occurred in.

The per-channel rainflow entry of a run's summary (``summary["rainflow"]["channels"][key]``) is read
in one place, :func:`channel_damage`: ``damage`` (from an assigned S-N curve) when it is there,
``pseudo_damage`` (the curve-free figure at the job's slope) otherwise. A key with a dot is an
element channel (``lca_outer.magnitude``); a bare channel name is resolved to the element the run
counted it on (the first result holding the channel, as the run itself chose it).
"""

from __future__ import annotations

import math

#: the damage figures of a rainflow entry, the one preferred first
DAMAGE_KEYS = ("damage", "pseudo_damage")


def channel_damage(entry: dict) -> tuple[str, float]:
    """The damage figure of one rainflow entry of a run's summary and which one it is.

    Parameters
    ----------
    entry : dict
        ``summary["rainflow"]["channels"][key]``.

    Returns
    -------
    kind : str
        ``"damage"`` (an S-N curve was assigned) or ``"pseudo_damage"``.
    value : float
        The figure for one pass of the record (dimensionless).
    """
    for key in DAMAGE_KEYS:
        if entry.get(key) is not None:
            return key, float(entry[key])
    raise KeyError(f"a rainflow entry without {' or '.join(DAMAGE_KEYS)}: {sorted(entry)}")


def element_channel(key: str, summary: dict) -> str:
    """``element.channel`` for a rainflow key of a run's summary (already dotted, or resolved as the run did).

    Parameters
    ----------
    key : str
        A key of ``summary["rainflow"]["channels"]``.
    summary : dict
        The run's summary (its ``channels`` block, in the run's result order).
    """
    if "." in key:
        return key
    for result, stats in summary.get("channels", {}).items():
        if key in stats:
            return f"{result.removeprefix('loads_')}.{key}"
    return key


def _unit(key: str, summary: dict, entry: dict) -> str:
    if entry.get("unit"):
        return str(entry["unit"])
    element, _, channel = element_channel(key, summary).rpartition(".")
    for result in (f"loads_{element}", element):
        stats = summary.get("channels", {}).get(result, {}).get(channel)
        if stats:
            return str(stats.get("unit", ""))
    return ""


def scale_factor(scaling: dict, n_laps: int, item: str = "lap") -> tuple[float, str]:
    """The factor from the laps run to the target, and the sentence that says so.

    Parameters
    ----------
    scaling : dict
        ``repeats`` (the laps driven this many times), ``laps`` (this many laps in all), or
        ``distance_km`` with ``lap_length_km``; none of them: the laps as run.
    n_laps : int
        The number of laps run.
    item : str
        What a lap is called in the sentence (``lap`` or ``job``).

    Returns
    -------
    factor : float
        Multiplies the summed damage.
    statement : str
        What the scaled figure stands for.
    """
    run = f"{n_laps} {item}{'s' if n_laps != 1 else ''}"
    if scaling.get("repeats") is not None:
        r = float(scaling["repeats"])
        return r, f"damage of the {run} run, repeated {r:g} times (x {r:g})"
    if scaling.get("laps") is not None:
        target = float(scaling["laps"])
        return target / n_laps, (f"damage of the {run} run, scaled to {target:g} laps in all "
                                 f"(x {target:g} / {n_laps} = {target / n_laps:.6g})")
    if scaling.get("distance_km") is not None:
        d, lap = float(scaling["distance_km"]), float(scaling["lap_length_km"])
        covered = n_laps * lap
        return d / covered, (f"damage of the {run} run ({n_laps} x {lap:g} km = {covered:g} km), scaled to "
                             f"{d:g} km (x {d:g} / {covered:g} = {d / covered:.6g})")
    if item != "lap":
        return 1.0, f"damage of the {run} as run, summed, not scaled"
    return 1.0, f"damage of the {run} as run, not scaled ([schedule] repeats, laps or distance_km would scale it)"


def totals(summaries: dict[tuple[str, str], dict], groups: list[str], items: list[str],
           factor: float) -> tuple[dict, dict]:
    """Damage per group, element channel and item, summed and scaled; peaks as the maximum over items.

    Parameters
    ----------
    summaries : dict of (str, str) to dict
        The summary of each run, keyed by (group, item): (corner, lap) of a schedule, ("jobs", job) of a batch.
    groups : list of str
        The groups (corners) in order.
    items : list of str
        The items (laps) in order.
    factor : float
        Multiplies the summed damage (:func:`scale_factor`).

    Returns
    -------
    damage : dict
        ``damage[group][channel]`` = {unit, kind, per_lap, total, scaled, worst_lap, worst_share, cycles,
        largest_range}, and ``life`` where ``kind`` is ``damage``: how many times the scaled target is
        survived, the curve's critical damage sum (the run's ``life_repeats`` x ``damage``; 1 without it)
        over the scaled damage.
    peaks : dict
        ``peaks[group][result.channel]`` = {unit, peak, lap, per_lap}: the largest absolute value.
    """
    damage: dict[str, dict] = {}
    peaks: dict[str, dict] = {}
    for group in groups:
        per_channel: dict[str, dict] = {}
        per_peak: dict[str, dict] = {}
        for item in items:
            summary = summaries.get((group, item))
            if summary is None:
                continue
            for key, entry in (summary.get("rainflow") or {}).get("channels", {}).items():
                name = element_channel(key, summary)
                kind, value = channel_damage(entry)
                row = per_channel.setdefault(name, {"unit": _unit(key, summary, entry), "kind": kind, "per_lap": {},
                                                    "cycles": 0.0, "largest_range": 0.0})
                if row["kind"] != kind:
                    raise ValueError(f"channel {name} of {group or 'the job'}: damage on one lap, pseudo-damage on "
                                     "another; give every lap the same S-N curve")
                row["per_lap"][item] = value
                if kind == "damage" and entry.get("life_repeats") and value > 0:
                    row.setdefault("critical", float(entry["life_repeats"]) * value)
                row["cycles"] += float(entry.get("cycles", 0.0))
                row["largest_range"] = max(row["largest_range"], float(entry.get("largest_range", 0.0)))
            for result, stats in summary.get("channels", {}).items():
                for channel, s in stats.items():
                    name = f"{result.removeprefix('loads_')}.{channel}"
                    row = per_peak.setdefault(name, {"unit": s.get("unit", ""), "peak": -math.inf, "lap": None,
                                                     "per_lap": {}})
                    value = s.get("peak")
                    if value is None:
                        continue
                    row["per_lap"][item] = float(value)
                    if value > row["peak"]:
                        row.update(peak=float(value), lap=item)
        for row in per_channel.values():
            values = row["per_lap"]
            total = math.fsum(values.values())
            worst = max(values, key=values.get)
            row.update(total=total, scaled=total * factor, worst_lap=worst,
                       worst_share=values[worst] / total if total > 0 else None)
            if row["kind"] == "damage":  # the curve's critical sum, as each lap's life_repeats = critical / damage
                critical = row.pop("critical", None) or 1.0
                row["life"] = critical / row["scaled"] if row["scaled"] > 0 else math.inf
        damage[group] = per_channel
        peaks[group] = per_peak
    return damage, peaks
