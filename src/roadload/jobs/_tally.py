"""Running fatigue sums of one counted channel: what a counter's closed cycles add, then dropped.

A channel counted over hours closes millions of cycles (about 1.5 million an hour for a ball joint on
Belgian block). Every figure of the summary but the matrices is a sum or an extremum over the cycles, so
:class:`ChannelTally` keeps only running values, fed the cycles :meth:`roadload.fatigue.RainflowCounter.take_closed`
hands over after each block:

* cycles (the sum of the counts), the largest range;
* pseudo-damage on the unit S-N line of slope m, sum n_i S_i^m;
* with an S-N curve: the Palmgren-Miner damage sum n_i / N_i (SuspensionFatigueOpt, eq. 2; the
  mean-stress correction is per cycle, so it sums too) and sum n_i S_i^k for the damage-equivalent range.

The range-mean and from-to matrices need the cycle set's own extremes for their bin edges, which are known
only at the end; the tally keeps each closed cycle's from and to values and its count (20 bytes, against the
counter's 56),
from which ranges and means are rebuilt with the counting kernel's own arithmetic, so the matrices are
bit-for-bit those of the whole cycle table. Sums taken block by block differ from one sum over the whole
table by round-off only (a few 1e-16 relative).
"""

from __future__ import annotations

import copy
import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # roadload.fatigue loads its compiled kernels: imported when cycles arrive
    from roadload.fatigue import CycleTable


class ChannelTally:
    """Running count, damage and matrix inputs of one channel.

    Parameters
    ----------
    sn_slope : float
        Slope m of the unit S-N line of the pseudo-damage.
    curve : roadload.fatigue.SNCurve, optional
        The channel's S-N curve, in the channel's unit; None for pseudo-damage only.
    correction : optional
        The curve's mean-stress correction (a :mod:`roadload.fatigue` mean-stress class), or None.
    """

    def __init__(self, sn_slope: float, curve=None, correction=None) -> None:
        self.sn_slope = float(sn_slope)
        self.curve = curve
        self.correction = correction
        self.cycles = 0.0
        self.largest_range = 0.0
        self.pseudo = 0.0  # sum n S^m on the unit line
        self.damage = 0.0  # sum n / N(S) on the curve
        self.pseudo_k = 0.0  # sum n S^k with the curve's slope k (damage-equivalent range)
        self._ends: list[np.ndarray] = []  # (2, n) from and to values of the closed cycles
        self._counts: list[np.ndarray] = []  # their counts (1, or 0.5 for a half cycle that drops the start)

    def add(self, cycles: CycleTable, keep: bool = True) -> None:
        """Add counted cycles to the sums.

        Parameters
        ----------
        cycles : CycleTable
            Cycles of the channel (closed cycles of a block, or the final cycles and residue).
        keep : bool
            Keep their from/to values for the matrices (True for closed cycles taken from the counter).
        """
        from roadload import fatigue

        if not len(cycles):
            return
        self.cycles += cycles.total_count
        self.largest_range = max(self.largest_range, float(np.max(cycles.ranges)))
        self.pseudo += fatigue.pseudo_damage(cycles, self.sn_slope)
        if self.curve is not None:
            self.damage += fatigue.damage(cycles, self.curve, mean_stress=self.correction)
            self.pseudo_k += fatigue.pseudo_damage(cycles, self.curve.k)
        if keep:
            self._ends.append(np.vstack([cycles.start, cycles.end]))
            self._counts.append(cycles.counts.astype(np.float32))  # 1 and 0.5 are exact in float32

    def with_tail(self, tail: CycleTable) -> ChannelTally:
        """The sums with ``tail`` added (the cycles closed since the last take and the residue), this tally unchanged.

        Parameters
        ----------
        tail : CycleTable
            The counter's :meth:`roadload.fatigue.RainflowCounter.result` after the takes.

        Returns
        -------
        ChannelTally
            A copy holding the sums over every cycle (its matrix inputs shared with this one).
        """
        out = copy.copy(self)
        out.add(tail, keep=False)
        return out

    def equivalent_range(self, n_eq: float) -> float:
        """The damage-equivalent range (sum n_i S_i^k / n_eq)^(1/k) on the channel's curve.

        Parameters
        ----------
        n_eq : float
            Number of equivalent cycles.

        Returns
        -------
        float
            The range, in the channel's unit.
        """
        return (self.pseudo_k / n_eq) ** (1.0 / self.curve.k)

    def repeats(self, critical: float) -> float:
        """Repeats of the counted record until the damage sum reaches ``critical`` (inf for no damage).

        Parameters
        ----------
        critical : float
            The critical damage sum (1 for Miner, D_f for relative Miner).

        Returns
        -------
        float
            critical / D.
        """
        return math.inf if self.damage == 0.0 else critical / self.damage

    def table(self, tail: CycleTable) -> CycleTable:
        """Every cycle kept so far followed by ``tail`` (the last closed cycles and the residue), for the matrices.

        Parameters
        ----------
        tail : CycleTable
            Cycles not taken before (as :meth:`roadload.fatigue.RainflowCounter.result` gives them after the
            takes).

        Returns
        -------
        CycleTable
            Ranges, means, counts and from/to values (no sample indices).
        """
        from roadload.fatigue import CycleTable

        start, end = np.hstack([*self._ends, np.vstack([tail.start, tail.end])])
        counts = np.concatenate([*self._counts, tail.counts]).astype(np.float64)
        # the counting kernel's arithmetic (fatigue._counting._columns): range |to - from|, mean (from + to) * 0.5
        return CycleTable(np.abs(end - start), (start + end) * 0.5, counts, start=start, end=end)
