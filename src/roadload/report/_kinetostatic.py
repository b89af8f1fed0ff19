"""The report section of a member-forces job (user story 3, [Kluziewicz2015]): sensors, gravity, conditioning.

Built from ``summary['kinetostatic']`` and the folder's ``wheel_loads`` history alone: the
sensor channels with their calibration lines, the weights' share that was (or was not) removed,
and where the estimate W = J^T R is ill-conditioned: the number of samples whose condition
number of J is above the job's threshold, the time intervals they form, and the condition
number against time.
"""

from __future__ import annotations

import numpy as np

from roadload.report import _charts as charts
from roadload.report._html import Section, fmt, note, table, verdict
from roadload.signals import Signal

INTRO = ("Wheel load at the wheel centre from the measured member forces, W = J(s, p)^T R "
         "(Kluziewicz2015, eq. 2), J evaluated at the measured travel s and rack position p. The condition "
         "number is that of J with its moment columns divided by the wheel radius (all of W in N): a "
         "relative error e in R can give up to cond(J) e in W.")


def kinetostatic_section(summary: dict, groups: dict[str, Signal]) -> Section | None:
    """Sensors and calibration, the gravity share and the condition number of J per sample.

    Parameters
    ----------
    summary : dict
        The results folder's summary; the section is drawn when it has a ``kinetostatic`` block.
    groups : dict of str to Signal
        The result signals by name; ``wheel_loads`` gives the condition number against time.

    Returns
    -------
    Section or None
        The section, or None for a job of another kind.
    """
    block = summary.get("kinetostatic")
    if not block:
        return None
    blocks = [note(INTRO)]
    rows = [[name, m.get("channel"), m.get("unit"), m.get("sensitivity"), m.get("offset")]
            for name, m in block.get("members", {}).items()]
    blocks.append(table(["member", "channel", "channel unit", "sensitivity (unit/N)", "offset (unit)"],
                        [[fmt(v) for v in row] for row in rows],
                        caption="R = (u - offset) / sensitivity; a member without a line is read in N."))
    gravity = block.get("gravity", {})
    share = gravity.get("share_at_design_position", {})
    fz = share.get("fz")
    if gravity.get("removed"):
        text = (f"The weights' share of R was removed: at the design position the bodies the members hold "
                f"make J^T R read Fz {fmt(fz)} N (their weight), which a massless-upright estimate would count "
                "as wheel load.")
    else:
        text = (f"The weights' share of R was NOT removed (gravity = false): the wheel loads are the "
                f"massless-upright estimate and read Fz {fmt(fz)} N off at the design position.")
    blocks.append(note(text))
    cond = block.get("condition", {})
    above = cond.get("samples_above", 0)
    word = "above" if above else "below"
    badge = verdict(word, f"{above} of {cond.get('samples')} samples above {fmt(cond.get('warn_above'))}"
                    if above else f"no sample above {fmt(cond.get('warn_above'))}")
    blocks.append(table(["quantity", "value"], [
        ["condition number: largest", fmt(cond.get("max"))],
        ["condition number: mean", fmt(cond.get("mean"))],
        ["condition number: smallest", fmt(cond.get("min"))],
        ["ill-conditioned samples", badge],
        ["first ill-conditioned sample (s)", fmt(cond.get("first_time_s"))],
        ["ill-conditioned intervals", fmt(cond.get("intervals"))],
    ]))
    if cond.get("intervals_s"):
        shown = cond["intervals_s"]
        listed = "; ".join(f"{fmt(a)}-{fmt(b)} s" for a, b in shown)
        more = cond["intervals"] - len(shown)
        blocks.append(note(f"Ill-conditioned from {listed}" + (f" and {more} more intervals." if more > 0 else ".")))
    loads = groups.get("wheel_loads")
    if loads is not None and "condition_number" in loads:
        blocks.append(charts.time_panels(
            "chart-kinetostatic-condition", loads.time,
            [("condition_number", "1", np.asarray(loads["condition_number"]))],
            title="Condition number of J against time",
            caption=f"cond(J) per sample; the job's threshold is {fmt(cond.get('warn_above'))}."))
    return Section("kinetostatic", "Wheel loads from member forces", blocks)


__all__ = ["kinetostatic_section"]
