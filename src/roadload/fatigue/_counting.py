"""Rainflow counting of load or stress histories (SuspensionLoadsMethod: rainflow on load histories).

Two counting rules share one compiled pass over the samples (turning points and the cycle stack
are fused, see :mod:`roadload.fatigue._kernel`):

``method="astm"``
    ASTM E1049-85 (reapproved 2017), clause 5.4.4, the three-point rule: ranges X (latest) and
    Y (previous); when X >= Y, Y is a cycle, or a half cycle if it contains the starting point.
``method="4point"``
    The four-point rule (e.g. Amzallag et al., Int. J. Fatigue 16 (1994) 287): of four
    consecutive turning points the inner range is a closed cycle when it is not larger than
    either neighbouring range.

What is left on the stack is the *residue*. It is treated as

``residue="half"``
    every range between adjacent residue points counts as a half cycle (ASTM 5.4.4 step 6);
``residue="repeat"``
    the block is taken as repeated without end (a load block run to failure, [SuspensionFatigueOpt]): the
    residue is closed by counting it followed by itself and keeping the closed cycles. A periodic
    load has one rainflow count whatever the rule, so this is done with the four-point rule for
    both methods. Right for residues of any length, odd or even: turning points are re-found
    across the joint, where the last and first residue points may be no reversal at all.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from roadload.errors import InputError
from roadload.fatigue import _kernel

METHODS = ("astm", "4point")
RESIDUE_MODES = ("half", "repeat")


@dataclass(frozen=True, eq=False)
class CycleTable:
    """Counted cycles: ``ranges`` (peak to valley), ``means`` and ``counts`` (1 or 0.5).

    ``start``/``end`` are the values the cycle runs from and to (for a from-to matrix) and
    ``start_index``/``end_index`` their sample indices; a table built from ranges and means only
    (a block programme) has them as ``None``. ``residue`` holds the unclosed turning points.
    Units are those of the counted signal (SI inside roadload).

    Parameters
    ----------
    ranges : array_like of float
        Peak-to-valley range of each cycle (>= 0), shape ``(n,)``, in the signal's unit.
    means : array_like of float
        Mean of each cycle, shape ``(n,)``, in the signal's unit.
    counts : array_like of float
        Count of each row (>= 0): 1 for a full cycle, 0.5 for a half, or the repetitions of a
        block-programme row; shape ``(n,)``.
    start : array_like of float, optional
        Value each cycle runs from, shape ``(n,)``.
    end : array_like of float, optional
        Value each cycle runs to, shape ``(n,)``.
    start_index : array_like of int, optional
        Sample index of ``start``, shape ``(n,)``.
    end_index : array_like of int, optional
        Sample index of ``end``, shape ``(n,)``.
    residue : array_like of float, optional
        The turning points left unclosed by the count, in the signal's unit.
    residue_index : array_like of int, optional
        Sample indices of ``residue``.
    """

    ranges: np.ndarray
    means: np.ndarray
    counts: np.ndarray
    start: np.ndarray | None = None
    end: np.ndarray | None = None
    start_index: np.ndarray | None = None
    end_index: np.ndarray | None = None
    residue: np.ndarray | None = None
    residue_index: np.ndarray | None = None

    def __post_init__(self) -> None:
        n = None
        for name in ("ranges", "means", "counts", "start", "end", "start_index", "end_index"):
            value = getattr(self, name)
            if value is None:
                continue
            dtype = np.int64 if name.endswith("_index") else np.float64
            arr = np.asarray(value, dtype=dtype)
            if arr.ndim != 1:
                raise InputError(f"CycleTable.{name} must be one-dimensional, got shape {arr.shape}")
            if n is None:
                n = arr.shape[0]
            elif arr.shape[0] != n:
                raise InputError(f"CycleTable.{name} has {arr.shape[0]} entries, expected {n}")
            if dtype is np.float64 and not np.all(np.isfinite(arr)):
                bad = int(np.flatnonzero(~np.isfinite(arr))[0])
                raise InputError(f"CycleTable.{name}[{bad}] is not finite; give finite values")
            object.__setattr__(self, name, arr)
        if np.any(self.ranges < 0):
            raise InputError(f"CycleTable.ranges[{int(np.argmax(self.ranges < 0))}] is negative; "
                             "ranges are peak-to-valley magnitudes >= 0")
        if np.any(self.counts < 0):
            raise InputError(f"CycleTable.counts[{int(np.argmax(self.counts < 0))}] is negative")
        if self.residue is not None:
            object.__setattr__(self, "residue", np.asarray(self.residue, dtype=np.float64))
        if self.residue_index is not None:
            object.__setattr__(self, "residue_index", np.asarray(self.residue_index, dtype=np.int64))

    @classmethod
    def from_start_end(cls, start, end, counts, **extra) -> CycleTable:
        """Table from the values each cycle runs from and to.

        Parameters
        ----------
        start : array_like of float
            Value each cycle runs from, shape ``(n,)``.
        end : array_like of float
            Value each cycle runs to, shape ``(n,)``.
        counts : array_like of float
            Count of each cycle (1 or 0.5), shape ``(n,)``.
        **extra
            Further fields of :class:`CycleTable` (``start_index``, ``end_index``, ``residue``, ...).
        """
        start = np.asarray(start, dtype=np.float64)
        end = np.asarray(end, dtype=np.float64)
        return cls(np.abs(end - start), 0.5 * (start + end), counts, start=start, end=end, **extra)

    @property
    def amplitudes(self) -> np.ndarray:
        """Half the ranges."""
        return 0.5 * self.ranges

    @property
    def total_count(self) -> float:
        """Number of cycles (half cycles count 0.5)."""
        return float(self.counts.sum())

    def __len__(self) -> int:
        return int(self.ranges.shape[0])

    def to_pandas(self):
        """DataFrame with columns range, mean, count (and from, to, i_from, i_to when known)."""
        import pandas as pd

        columns = {"range": self.ranges, "mean": self.means, "count": self.counts}
        if self.start is not None:
            columns.update({"from": self.start, "to": self.end})
        if self.start_index is not None:
            columns.update({"i_from": self.start_index, "i_to": self.end_index})
        return pd.DataFrame(columns)


def combine(tables, repetitions=None) -> CycleTable:
    """One table for a mission made of several blocks, block j repeated ``repetitions[j]`` times
    (e.g. 300 laps of a Belgian-block road and 20 of a pothole track): the rows are stacked and
    the counts multiplied. From/to values are kept when every table has them; sample indices and
    residues (which belong to one signal each) are dropped.

    Parameters
    ----------
    tables : iterable of CycleTable
        The counted blocks of the mission (at least one).
    repetitions : array_like of float, optional
        How many times each block is driven, shape ``(len(tables),)``, finite and >= 0 (need not be
        whole); default once each.
    """
    tables = list(tables)
    if not tables or not all(isinstance(t, CycleTable) for t in tables):
        raise InputError("combine needs a non-empty sequence of CycleTable")
    reps = np.ones(len(tables)) if repetitions is None else np.asarray(repetitions, dtype=np.float64)
    if reps.shape != (len(tables),) or not np.all(np.isfinite(reps)) or np.any(reps < 0):
        raise InputError(f"repetitions must be {len(tables)} finite values >= 0, got {repetitions!r}")
    counts = np.concatenate([t.counts * r for t, r in zip(tables, reps, strict=True)])
    columns = {"ranges": np.concatenate([t.ranges for t in tables]),
               "means": np.concatenate([t.means for t in tables]), "counts": counts}
    if all(t.start is not None for t in tables):
        columns.update(start=np.concatenate([t.start for t in tables]),
                       end=np.concatenate([t.end for t in tables]))
    return CycleTable(**columns)


def _check_options(method: str, residue: str, gate: float) -> None:
    if method not in METHODS:
        raise InputError(f"rainflow method '{method}' is unknown; use one of {', '.join(METHODS)}")
    if residue not in RESIDUE_MODES:
        raise InputError(f"residue treatment '{residue}' is unknown; use one of "
                         f"{', '.join(RESIDUE_MODES)}")
    if not (np.isfinite(gate) and gate >= 0):
        raise InputError(f"hysteresis gate must be a finite value >= 0, got {gate}")


def _as_samples(x, where: str = "signal") -> np.ndarray:
    arr = np.ascontiguousarray(x, dtype=np.float64)
    if arr.ndim != 1:
        raise InputError(f"{where}: rainflow counts one channel, a 1-D array; got shape {arr.shape}")
    return arr


def _trusted_table(cols: np.ndarray, cols_i: np.ndarray, res_v: np.ndarray,
                   res_i: np.ndarray) -> CycleTable:
    """CycleTable over kernel output (5, n) and (2, n), without re-validating what it made.

    The rows of ``cols``/``cols_i`` (from, to, count, range, mean; i_from, i_to) become the
    table's arrays as they are (views, no copy: the first touch of fresh memory is what costs
    most once the count itself is fast).
    """
    table = object.__new__(CycleTable)
    fields = {"ranges": cols[3], "means": cols[4], "counts": cols[2], "start": cols[0],
              "end": cols[1], "start_index": cols_i[0], "end_index": cols_i[1], "residue": res_v,
              "residue_index": res_i}
    for name, value in fields.items():
        object.__setattr__(table, name, value)
    return table


def _columns(start: np.ndarray, end: np.ndarray, count) -> np.ndarray:
    """Kernel layout (from, to, count, range, mean) for cycles made outside the kernel, with the
    kernel's arithmetic: range = ``|to - from|``, mean = (from + to) * 0.5."""
    return np.vstack([start, end, np.broadcast_to(count, start.shape), np.abs(end - start),
                      (start + end) * 0.5])


def _half_cycles(res_v: np.ndarray, res_i: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """ASTM E1049-85 5.4.4 step 6: each residue range not yet counted is half a cycle."""
    if res_v.shape[0] < 2:
        return np.empty((5, 0)), np.empty((2, 0), dtype=np.int64)
    return _columns(res_v[:-1], res_v[1:], 0.5), np.vstack([res_i[:-1], res_i[1:]])


def close_residue(res_v: np.ndarray, res_i: np.ndarray,
                  gate: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Cycles the residue closes when its block is repeated: count residue + residue (4-point).

    Returns ``(from, to, count, range, mean)`` and ``(i_from, i_to)`` columns, indices into the
    block.
    """
    m = res_v.shape[0]
    if m < 2:
        return np.empty((5, 0)), np.empty((2, 0), dtype=np.int64)
    doubled = np.concatenate([res_v, res_v])
    state = _kernel.new_state()
    buffers = _kernel.scan(doubled, 0, gate, False, state, *_kernel.new_buffers(16, 16))
    _, _, out, out_i = _kernel.finish(False, state, *buffers)
    no = int(state[6])
    return out[:, :no].copy(), res_i[out_i[:, :no] % m]


class RainflowCounter:
    """Streaming rainflow counter: feed chunks, read the table at any time.

    The turning-point candidate and the residue stack are carried from chunk to chunk, so
    ``feed`` in any split followed by :meth:`result` gives exactly :func:`rainflow` of the whole
    signal (same cycles, same order, same floating-point values).

    Parameters
    ----------
    method, residue, gate
        As for :func:`rainflow`.
    expected_samples : int
        Optional size hint (total samples to come) for the cycle buffers.
    """

    def __init__(self, method: str = "astm", residue: str = "half", gate: float = 0.0,
                 *, expected_samples: int = 0) -> None:
        _check_options(method, residue, gate)
        self.method = method
        self.residue = residue
        self.gate = float(gate)
        # a repeated block is closed with the 4-point rule (the count of a periodic load is unique)
        self._astm = method == "astm" and residue == "half"
        self._state = _kernel.new_state()
        # cycles <= turning points <= samples; np.empty only reserves address space, pages are
        # touched as cycles are written, so sizing for the worst case spares the regrowth copies
        # (capped so that a huge signal does not ask for more address space than is sensible)
        self._buffers = _kernel.new_buffers(cycles=min(max(1024, int(expected_samples) + 1), 1 << 25))
        self._seen = 0

    def feed(self, chunk) -> RainflowCounter:
        """Count the next chunk of samples (1-D array, signal units).

        Parameters
        ----------
        chunk : array_like of float
            The next samples of the signal, shape ``(m,)``, finite, signal units.
        """
        x = _as_samples(chunk, "chunk")
        self._buffers = _kernel.scan(x, self._seen, self.gate, self._astm, self._state, *self._buffers)
        self._raise_if_bad()
        self._seen += x.shape[0]
        return self

    def _raise_if_bad(self) -> None:
        bad = self._state[4]
        if bad >= 0:
            raise InputError(f"sample {int(bad)} of the signal is not finite (NaN or inf); "
                             "rainflow needs finite samples: repair or cut the signal first")

    @property
    def samples(self) -> int:
        """Number of samples fed so far."""
        return self._seen

    def take_closed(self) -> CycleTable:
        """The cycles closed since the last call, handed over and dropped from the counter.

        A counter fed for hours holds every closed cycle (56 bytes each) until :meth:`result`;
        a caller that keeps only running sums (count, damage, a range-mean matrix) takes them
        after each chunk, and the counter's memory stays that of its residue. The residue is
        not taken: :meth:`result` afterwards gives the cycles closed since the last take and the
        residue's, so the takes and the final result together are exactly the cycles of
        :func:`rainflow` over everything fed, in the same order.

        Returns
        -------
        CycleTable
            Closed cycles (no residue rows), with from/to values and sample indices.
        """
        no = int(self._state[6])
        _, _, out, out_i = self._buffers
        table = _trusted_table(out[:, :no].copy(), out_i[:, :no].copy(), np.empty(0), np.empty(0, dtype=np.int64))
        self._state[6] = 0
        if out.shape[1] > 1 << 16:  # a buffer grown while the cycles were held is given back
            self._buffers = (*self._buffers[:2], *_kernel.new_buffers(16, 1 << 16)[2:])
        return table

    def result(self) -> CycleTable:
        """The cycle table of everything fed so far (the counter can go on being fed)."""
        return self._table(keep_counting=True)

    def _table(self, keep_counting: bool) -> CycleTable:
        # finish writes cycles only past the current count and may grow the arrays; the stack
        # it changes in place, so only the (small) stack is copied to keep the counter usable
        state = self._state.copy()
        stack_v, stack_i, out, out_i = self._buffers
        stack_v, stack_i, out, out_i = _kernel.finish(self._astm, state, stack_v.copy(),
                                                      stack_i.copy(), out, out_i)
        if state[4] >= 0:
            self._state = state
            self._raise_if_bad()
        sn, no = int(state[5]), int(state[6])
        res_v, res_i = stack_v[:sn].copy(), stack_i[:sn].copy()
        if self.residue == "half":
            extra, extra_i = _half_cycles(res_v, res_i)
        else:
            extra, extra_i = close_residue(res_v, res_i, self.gate)
        total = no + extra.shape[1]
        if total > out.shape[1]:
            _, _, out, out_i = _kernel._room(stack_v, stack_i, out, out_i, 0, total)
        out[:, no:total] = extra
        out_i[:, no:total] = extra_i
        if keep_counting:  # later chunks write past ``no``: the table must not share that memory
            return _trusted_table(out[:, :total].copy(), out_i[:, :total].copy(), res_v, res_i)
        return _trusted_table(out[:, :total], out_i[:, :total], res_v, res_i)


def rainflow(x, *, method: str = "astm", residue: str = "half", gate: float = 0.0) -> CycleTable:
    """Rainflow-count a load or stress history.

    Parameters
    ----------
    x : array_like, shape (n,)
        Samples (any unit; the cycle table carries the same unit).
    method : {"astm", "4point"}
        ASTM E1049-85 clause 5.4.4 three-point rule, or the four-point rule.
    residue : {"half", "repeat"}
        Half cycles for the residue (ASTM), or close it as for a block repeated to failure.
    gate : float
        Hysteresis gate (signal units): a reversal counts only when the signal moves back by
        more than ``gate`` from the running extremum. 0 keeps every reversal.

    Returns
    -------
    CycleTable
        ranges, means, counts, from/to values and sample indices, and the residue.

    Raises
    ------
    InputError
        For a non-1-D input, a non-finite sample (its index is named) or an unknown option.

    Examples
    --------
    The example history of ASTM E1049-85, Fig. 6 / Table 4 (ranges 3, 4, 6, 8, 9 with counts 0.5, 1.5, 0.5, 1,
    0.5 in all):

    >>> from roadload import fatigue
    >>> cycles = fatigue.rainflow([-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0])
    >>> cycles.ranges
    array([3., 4., 4., 8., 9., 8., 6.])
    >>> cycles.counts
    array([0.5, 0.5, 1. , 0.5, 0.5, 0.5, 0.5])
    """
    x = _as_samples(x)
    counter = RainflowCounter(method=method, residue=residue, gate=gate, expected_samples=x.size)
    return counter.feed(x)._table(keep_counting=False)


def turning_points(x, gate: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Turning points of ``x``: ``(values, sample indices)``; first and last sample included.

    Same rule as inside :func:`rainflow` (hysteresis gate, last sample of a plateau).

    Parameters
    ----------
    x : array_like of float
        The signal, shape ``(n,)``, finite (any unit).
    gate : float
        Hysteresis gate (signal units, >= 0): a reversal counts only when the signal moves back by
        more than ``gate`` from the running extremum. 0 keeps every reversal.
    """
    arr = _as_samples(x)
    _check_options("astm", "half", gate)
    if not np.all(np.isfinite(arr)):
        bad = int(np.flatnonzero(~np.isfinite(arr))[0])
        raise InputError(f"sample {bad} of the signal is not finite; turning points need finite samples")
    return _kernel.turning_points(arr, float(gate))
