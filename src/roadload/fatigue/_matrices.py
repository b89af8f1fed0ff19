"""Range-mean and from-to (Markov) matrices of counted cycles, with chosen bins.

Binning happens here, after counting: the signal itself is never quantised (unless a user does
so). A matrix holds the summed cycle counts per cell; half cycles add 0.5.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from roadload.errors import InputError
from roadload.fatigue._counting import CycleTable


@dataclass(frozen=True, eq=False)
class CycleMatrix:
    """Cycle counts on a grid: ``counts[i, j]`` for row bin i, column bin j.

    ``row_edges`` and ``col_edges`` are the bin edges (signal units); ``row`` and ``col`` name
    the axes ("range"/"mean" or "from"/"to").

    Attributes
    ----------
    counts : numpy.ndarray
        Summed cycle counts per cell (half cycles add 0.5), shape ``(n_rows, n_cols)``.
    row_edges : numpy.ndarray
        Bin edges of the rows, signal units, shape ``(n_rows + 1,)``.
    col_edges : numpy.ndarray
        Bin edges of the columns, signal units, shape ``(n_cols + 1,)``.
    row : str
        What the rows bin: ``'range'`` or ``'from'``.
    col : str
        What the columns bin: ``'mean'`` or ``'to'``.
    """

    counts: np.ndarray
    row_edges: np.ndarray
    col_edges: np.ndarray
    row: str
    col: str

    @property
    def row_centres(self) -> np.ndarray:
        return 0.5 * (self.row_edges[1:] + self.row_edges[:-1])

    @property
    def col_centres(self) -> np.ndarray:
        return 0.5 * (self.col_edges[1:] + self.col_edges[:-1])

    def to_pandas(self):
        """DataFrame indexed by row-bin centre, one column per column-bin centre."""
        import pandas as pd

        frame = pd.DataFrame(self.counts, index=pd.Index(self.row_centres, name=self.row),
                             columns=pd.Index(self.col_centres, name=self.col))
        return frame


def _edges(values: np.ndarray, bins, limits, what: str) -> np.ndarray:
    if np.ndim(bins) == 0:
        n = int(bins)
        if n < 1 or n != bins:
            raise InputError(f"{what} bins must be a positive whole number or an array of edges, "
                             f"got {bins!r}")
        if limits is None:
            lo, hi = (float(values.min()), float(values.max())) if values.size else (0.0, 1.0)
        else:
            lo, hi = (float(v) for v in limits)
        if not hi > lo:
            hi = lo + 1.0 if hi == lo else hi
            if not hi > lo:
                raise InputError(f"{what} limits must be increasing, got {limits!r}")
        return np.linspace(lo, hi, n + 1)
    edges = np.asarray(bins, dtype=np.float64)
    if edges.ndim != 1 or edges.size < 2 or np.any(np.diff(edges) <= 0) or not np.all(np.isfinite(edges)):
        raise InputError(f"{what} bin edges must be a finite, strictly increasing 1-D array of >= 2 values")
    return edges


def _outside(values: np.ndarray, edges: np.ndarray, what: str) -> None:
    if values.size and (values.min() < edges[0] or values.max() > edges[-1]):
        raise InputError(f"{what} values span [{values.min():.6g}, {values.max():.6g}], outside the "
                         f"bins [{edges[0]:.6g}, {edges[-1]:.6g}]: widen the limits so no cycle is lost")


def range_mean_matrix(cycles: CycleTable, range_bins=32, mean_bins=32, *, range_limits=None,
                      mean_limits=None) -> CycleMatrix:
    """Range-mean matrix: rows are range bins, columns mean bins.

    ``*_bins`` is a number of equal bins over ``*_limits`` (default: the data's extent) or an
    array of edges. Every cycle must fall inside the bins (else InputError: none is dropped).

    Parameters
    ----------
    cycles : CycleTable
        Counted cycles.
    range_bins : int or array_like of float
        Number of equal range bins, or the range bin edges (signal units, strictly increasing).
    mean_bins : int or array_like of float
        Number of equal mean bins, or the mean bin edges (signal units, strictly increasing).
    range_limits : tuple of float, optional
        ``(low, high)`` span of equal range bins, signal units; default the smallest and largest range.
    mean_limits : tuple of float, optional
        ``(low, high)`` span of equal mean bins, signal units; default the smallest and largest mean.
    """
    r_edges = _edges(cycles.ranges, range_bins, range_limits, "range")
    m_edges = _edges(cycles.means, mean_bins, mean_limits, "mean")
    _outside(cycles.ranges, r_edges, "range")
    _outside(cycles.means, m_edges, "mean")
    counts, _, _ = np.histogram2d(cycles.ranges, cycles.means, bins=[r_edges, m_edges],
                                  weights=cycles.counts)
    return CycleMatrix(counts, r_edges, m_edges, "range", "mean")


def from_to_matrix(cycles: CycleTable, bins=32, *, limits=None) -> CycleMatrix:
    """From-to (Markov) matrix: rows the value a cycle starts from, columns where it goes to.

    One set of edges for both axes (``bins`` a number over ``limits`` or the data's extent, or
    an array of edges). Needs a table with from/to values (as :func:`rainflow` returns).

    Parameters
    ----------
    cycles : CycleTable
        Counted cycles with from/to values (as :func:`rainflow` returns).
    bins : int or array_like of float
        Number of equal bins, or the bin edges (signal units, strictly increasing), for both axes.
    limits : tuple of float, optional
        ``(low, high)`` span of equal bins, signal units; default the extent of the from and to values.
    """
    if cycles.start is None or cycles.end is None:
        raise InputError("this cycle table has no from/to values (built from ranges and means); "
                         "count with fatigue.rainflow to get a from-to matrix")
    both = np.concatenate([cycles.start, cycles.end])
    edges = _edges(both, bins, limits, "from-to")
    _outside(both, edges, "from-to")
    counts, _, _ = np.histogram2d(cycles.start, cycles.end, bins=[edges, edges], weights=cycles.counts)
    return CycleMatrix(counts, edges, edges.copy(), "from", "to")
