"""Plots of cycle matrices and S-N curves. matplotlib is imported only when a plot is asked for;
the functions return a Figure and never write files (the CLI or report saves them)."""

from __future__ import annotations

import numpy as np

from roadload.fatigue._matrices import CycleMatrix
from roadload.fatigue._sn import SNCurve


def _figure(size):
    # the object API: no pyplot state, no backend choice forced on the caller
    from matplotlib.figure import Figure

    fig = Figure(figsize=size)
    return fig, fig.add_subplot()


def plot_matrix(matrix: CycleMatrix, *, title: str = "", unit: str = ""):
    """Cell plot of a range-mean or from-to matrix (log colour scale of counts)."""
    from matplotlib.colors import LogNorm

    fig, ax = _figure((6.0, 5.0))
    counts = np.where(matrix.counts > 0, matrix.counts, np.nan)
    positive = matrix.counts[matrix.counts > 0]
    norm = LogNorm(vmin=positive.min(), vmax=positive.max()) if positive.size else None
    mesh = ax.pcolormesh(matrix.col_edges, matrix.row_edges, counts, norm=norm, cmap="viridis")
    fig.colorbar(mesh, ax=ax, label="cycles")
    suffix = f" [{unit}]" if unit else ""
    ax.set_xlabel(matrix.col + suffix)
    ax.set_ylabel(matrix.row + suffix)
    ax.set_title(title or f"{matrix.row}-{matrix.col} matrix")
    fig.tight_layout()
    return fig


def plot_sn_curve(sn_curve: SNCurve, amplitudes=None, counts=None, *, unit_scale: float = 1e6,
                  unit: str = "MPa"):
    """S-N curve on log-log axes, optionally with a cumulative spectrum of counted amplitudes."""
    fig, ax = _figure((6.0, 4.5))
    n = np.logspace(2, 9, 200)
    ax.loglog(n, sn_curve.amplitude(n) / unit_scale, label=sn_curve.name)
    if amplitudes is not None:
        order = np.argsort(amplitudes)[::-1]
        cumulative = np.cumsum(np.asarray(counts)[order])
        ax.step(cumulative, np.asarray(amplitudes)[order] / unit_scale, where="post", label="spectrum")
    ax.set_xlabel("cycles")
    ax.set_ylabel(f"stress amplitude [{unit}]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    return fig
