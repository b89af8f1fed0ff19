"""Study figures (matplotlib, returned, never shown or saved here).

* :func:`convergence`: best feasible objective by generation (SuspensionFatigueOpt, Fig. 10) and the
  constraint output of that design (Fig. 11) with its limit.
* :func:`main_effects`: the DOE's main effect of each variable on each goal output.
"""

from __future__ import annotations

import numpy as np

from roadload.study._optimize import Generation


def convergence(history: list[Generation], objective: str, constraint: str | None, limit: float | None,
                constraint_values: np.ndarray | None = None):
    """Two panels: the objective (Fig. 10) and the constraint output (Fig. 11) by generation.

    ``constraint_values``: the constraint output of each generation's best design.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    generations = np.array([h.index + 1 for h in history])
    best = np.array([h.best_f[0] if h.best_f.size else np.nan for h in history])
    rows = 2 if constraint else 1
    fig, axes = plt.subplots(rows, 1, figsize=(7, 3.2 * rows), sharex=True, squeeze=False)
    ax = axes[0, 0]
    ax.plot(generations, best, "o-")
    ax.set_ylabel(objective)
    ax.set_title(f"Best feasible {objective} by generation")
    ax.grid(True, alpha=0.3)
    if constraint:
        values = np.asarray(constraint_values, float)
        ax = axes[1, 0]
        ax.plot(generations, values, "s-", color="tab:orange", label=constraint)
        if limit is not None:
            ax.axhline(limit, color="k", ls="--", lw=1, label=f"limit {limit:g}")
        ax.set_ylabel(constraint)
        ax.set_title(f"{constraint} of that design")
        ax.legend()
        ax.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel("generation")
    fig.tight_layout()
    return fig


def main_effects(effects: dict[str, dict[str, float]]):
    """Bar chart: main effect of each variable, one panel per output."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(effects), 1, figsize=(7, 2.8 * len(effects)), squeeze=False)
    for ax, (output, values) in zip(axes[:, 0], effects.items()):
        ax.barh(list(values), list(values.values()))
        ax.set_title(f"main effects on {output} (upper half minus lower half of each range)")
        ax.grid(True, axis="x", alpha=0.3)
    fig.tight_layout()
    return fig


def isolation(table, f_max: float | None = None):
    """[SuspensionFatigueOpt] Fig. 14: vibration isolation ratio (dB) before and after, with the coherence,
    up to ``f_max`` (the drive's band: above it the drive has no content and T is noise)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    f = table["frequency_hz"].to_numpy()
    keep = (f > 0) & (f <= (f_max or f.max()))
    ax.plot(f[keep], table["vir_before_db"].to_numpy()[keep], label="before (baseline)")
    ax.plot(f[keep], table["vir_after_db"].to_numpy()[keep], label="after (best design)")
    ax.set_ylabel("isolation ratio (dB)")
    ax.set_title("Vibration isolation ratio before/after")
    ax.legend()
    ax.grid(True, alpha=0.3)
    bx.plot(f[keep], table["coherence_before"].to_numpy()[keep], label="before")
    bx.plot(f[keep], table["coherence_after"].to_numpy()[keep], label="after")
    bx.set_ylabel("coherence")
    bx.set_xlabel("frequency (Hz)")
    bx.set_ylim(0, 1.05)
    bx.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


def load_histories(signal, channel: str):
    """The objective element's load history before and after, over the wheel-centre drive."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    t = signal.time
    ax.plot(t, signal[f"{channel}_before"], label="before (baseline)")
    ax.plot(t, signal[f"{channel}_after"], label="after (best design)", alpha=0.8)
    ax.set_ylabel(f"{channel} ({signal.unit(f'{channel}_before')})")
    ax.set_title(f"{channel} before/after")
    ax.legend()
    ax.grid(True, alpha=0.3)
    bx.plot(t, 1e3 * signal["wheel_center_z"], color="k", lw=0.8)
    bx.set_ylabel("wheel centre z (mm)")
    bx.set_xlabel("time (s)")
    bx.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig
