"""Damage rules and life: Palmgren-Miner with a critical damage sum, relative Miner, consistent
Miner, life from a repeated block, damage-equivalent loads and pseudo-damage.

[SuspensionFatigueOpt]: D = sum n_i / N_i (eq. 2); failure when D reaches the critical
value a (eq. 3, a = 0.8 for the suspension there) or, for relative Miner, the damage sum D_f
observed on similar parts under a similar spectrum (eq. 4); the load block of 4 s is repeated
until failure, so the life in blocks is a / D_block and in hours blocks * T / 3600.

Counting, S-N curve, mean-stress correction and damage rule stay separate: ``damage`` takes a
counted :class:`~roadload.fatigue.CycleTable`, it does not count.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from roadload.errors import InputError
from roadload.fatigue._counting import CycleTable
from roadload.fatigue._sn import SNCurve


def _check_table(cycles) -> CycleTable:
    if not isinstance(cycles, CycleTable):
        raise InputError(f"expected a CycleTable (from fatigue.rainflow), got {type(cycles).__name__}")
    return cycles


def equivalent_amplitudes(cycles: CycleTable, mean_stress=None) -> np.ndarray:
    """Amplitudes S_a = range / 2, corrected to R = -1 by ``mean_stress`` when given (Pa).

    Parameters
    ----------
    cycles : CycleTable
        Counted cycles (stress in Pa).
    mean_stress : optional
        A mean-stress correction (e.g. ``Goodman(ultimate=...)``); default none (the amplitudes as counted).
    """
    cycles = _check_table(cycles)
    if mean_stress is None:
        return cycles.amplitudes
    return mean_stress.equivalent_amplitude(cycles.amplitudes, cycles.means)


def damage(cycles: CycleTable, sn_curve: SNCurve, *, mean_stress=None) -> float:
    """Palmgren-Miner damage sum D = sum n_i / N(S_a,i) (SuspensionFatigueOpt, eq. 2).

    Parameters
    ----------
    cycles : CycleTable
        Counted cycles (stress in Pa).
    sn_curve : SNCurve
        The curve (its slope below the knee chooses Miner original, elementary or Haibach).
    mean_stress : optional
        A mean-stress correction (e.g. ``Goodman(ultimate=...)``).
    """
    amplitudes = equivalent_amplitudes(cycles, mean_stress)
    with np.errstate(divide="ignore"):
        return float(np.sum(cycles.counts / sn_curve.cycles(amplitudes)))


@dataclass(frozen=True)
class PalmgrenMiner:
    """Linear damage accumulation; failure when D reaches ``critical`` (SuspensionFatigueOpt, eq. 3: a).

    ``critical`` = 1 is Miner's original hypothesis; [SuspensionFatigueOpt] uses a = 0.8. For relative Miner
    (SuspensionFatigueOpt, eq. 4) use :func:`relative_miner` with the experimental D_f.

    Parameters
    ----------
    critical : float
        Damage sum at failure (> 0); 1 is Miner's original hypothesis.
    name : str
        Name of the rule in reports.
    """

    critical: float = 1.0
    name: str = "Palmgren-Miner"

    def __post_init__(self) -> None:
        if not (np.isfinite(self.critical) and self.critical > 0):
            raise InputError(f"critical damage sum must be a finite value > 0, got {self.critical!r}")

    def blocks_to_failure(self, cycles: CycleTable, sn_curve: SNCurve, *, mean_stress=None) -> float:
        """Repetitions of the counted block until D = critical; ``inf`` for no damage.

        Parameters
        ----------
        cycles : CycleTable
            Counted cycles of one block (stress in Pa).
        sn_curve : SNCurve
            The S-N curve in amplitudes (Pa).
        mean_stress : optional
            A mean-stress correction (e.g. ``Goodman(ultimate=...)``); default none.
        """
        d = damage(cycles, sn_curve, mean_stress=mean_stress)
        return math.inf if d == 0.0 else self.critical / d


def relative_miner(d_f: float) -> PalmgrenMiner:
    """Relative Miner (SuspensionFatigueOpt, eq. 4): failure at the damage sum D_f found in tests of similar
    parts under a similar spectrum (Schuetz; Haibach, Betriebsfestigkeit, 2006).

    Parameters
    ----------
    d_f : float
        The damage sum at failure observed in tests of similar parts (> 0, finite); dimensionless.
    """
    return PalmgrenMiner(critical=d_f, name="relative Miner")


@dataclass(frozen=True)
class ConsistentMiner:
    """Miner consistent (Miner-konsequent; Haibach, Betriebsfestigkeit, 3rd ed., 2006).

    The knee point falls with the damage already done, S_D(D) = S_D (1 - D)^(1/k): the part with
    damage D is a part whose remaining life at S_D is (1 - D) N_D on the same Basquin line. A cycle
    of amplitude S_i does damage n_i / (N_D (S_i/S_D)^-k) per block once S_D(D) < S_i, that is
    once D > D_i = 1 - (S_i / S_D)^k. Between the thresholds the damage rate per block is
    constant, so the life in blocks is the sum over the intervals of Delta D / rate up to the
    critical sum. The slope below the knee and the cut-off of the curve are not used.

    Source status: the rule S_D(D) = S_D (1 - D)^(1/k) is Haibach's as cited; pyLife 2.3.1 has no
    Miner consistent to compare with and no stored public source quoting the formula was found,
    so the tests check the closed form against an independent block-by-block simulation of the
    same model and the bounds Miner elementary <= consistent <= Miner original.

    Parameters
    ----------
    critical : float
        Damage sum at failure, in (0, 1].
    name : str
        Name of the rule in reports.
    """

    critical: float = 1.0
    name: str = "Miner consistent"

    def __post_init__(self) -> None:
        if not (np.isfinite(self.critical) and 0 < self.critical <= 1.0):
            raise InputError(f"critical damage sum of Miner consistent must lie in (0, 1], "
                             f"got {self.critical!r}")

    def blocks_to_failure(self, cycles: CycleTable, sn_curve: SNCurve, *, mean_stress=None) -> float:
        """Repetitions of the counted block until the damage reaches ``critical`` (the closed form
        above); ``inf`` when no amplitude reaches the knee.

        Parameters
        ----------
        cycles : CycleTable
            Counted cycles of one block (stress in Pa).
        sn_curve : SNCurve
            The S-N curve in amplitudes (Pa); its slope below the knee and cut-off are not used.
        mean_stress : optional
            A mean-stress correction (e.g. ``Goodman(ultimate=...)``); default none.
        """
        amplitudes = equivalent_amplitudes(cycles, mean_stress)
        live = (amplitudes > 0) & (cycles.counts > 0)
        s, n = amplitudes[live], cycles.counts[live]
        if s.size == 0:
            return math.inf
        ratio = s / sn_curve.sd
        rate = n / (sn_curve.nd * ratio ** (-sn_curve.k))     # elementary damage per block
        threshold = np.where(ratio >= 1.0, 0.0, 1.0 - ratio**sn_curve.k)
        order = np.argsort(threshold, kind="stable")
        threshold, rate = threshold[order], np.cumsum(rate[order])
        if threshold[0] > 0.0:
            return math.inf  # no amplitude reaches S_D: nothing damages at D = 0, damage never starts
        bounds = np.append(threshold, np.inf)
        blocks = 0.0
        for j in range(threshold.size):
            lo, hi = bounds[j], min(bounds[j + 1], self.critical)
            if lo >= self.critical:
                break
            if hi > lo:
                blocks += (hi - lo) / rate[j]
        return blocks


@dataclass(frozen=True)
class Life:
    """Life from a block repeated to failure (SuspensionFatigueOpt, Table 1 gives hours).

    Attributes
    ----------
    damage_per_block : float
        Palmgren-Miner damage sum of one block (dimensionless).
    blocks : float
        Repetitions of the block to failure (``inf`` for no damage).
    seconds : float
        Life, s.
    distance : float or None
        Life as distance driven, m, when a speed was given.
    """

    damage_per_block: float
    blocks: float
    seconds: float
    distance: float | None  # m, when a speed was given

    @property
    def hours(self) -> float:
        return self.seconds / 3600.0

    @property
    def kilometres(self) -> float | None:
        return None if self.distance is None else self.distance / 1000.0


def life(cycles: CycleTable, sn_curve: SNCurve, *, block_duration: float, rule=None,
         mean_stress=None, speed: float | None = None) -> Life:
    """Life of a part loaded by the counted block repeated until failure.

    Parameters
    ----------
    cycles : CycleTable
        Cycles of one block (count with ``residue="repeat"`` for a repeated block).
    sn_curve : SNCurve
    block_duration : float
        Duration T of one block, s (SuspensionFatigueOpt: 4 s).
    rule : PalmgrenMiner | ConsistentMiner, optional
        Damage rule; default Palmgren-Miner with critical sum 1.
    mean_stress : optional
        Mean-stress correction.
    speed : float, optional
        Vehicle speed, m/s, to express the life as distance.
    """
    if not (np.isfinite(block_duration) and block_duration > 0):
        raise InputError(f"block duration must be a finite time > 0 s, got {block_duration!r}")
    if speed is not None and not (np.isfinite(speed) and speed > 0):
        raise InputError(f"speed must be a finite value > 0 m/s, got {speed!r}")
    rule = PalmgrenMiner() if rule is None else rule
    blocks = rule.blocks_to_failure(cycles, sn_curve, mean_stress=mean_stress)
    d_block = damage(cycles, sn_curve, mean_stress=mean_stress)
    seconds = blocks * block_duration
    return Life(damage_per_block=d_block, blocks=blocks, seconds=seconds,
                distance=None if speed is None else seconds * speed)


def pseudo_damage(cycles: CycleTable, m: float) -> float:
    """Relative damage sum n_i * range_i^m (unit S-N curve of slope m, no knee): compares
    channels, roads or designs without a material curve.

    Parameters
    ----------
    cycles : CycleTable
        Counted cycles (any unit; the result is in that unit to the power ``m``).
    m : float
        Slope of the unit S-N line (> 0).
    """
    cycles = _check_table(cycles)
    if not (np.isfinite(m) and m > 0):
        raise InputError(f"slope m must be > 0, got {m!r}")
    return float(np.sum(cycles.counts * cycles.ranges**m))


def equivalent_load(cycles: CycleTable, m: float, n_ref: float = 1e6) -> float:
    """Damage-equivalent range: the constant range that does in ``n_ref`` cycles the damage of
    the counted cycles on an S-N line of slope m, L_eq = (sum n_i L_i^m / n_ref)^(1/m).

    Parameters
    ----------
    cycles : CycleTable
        Counted cycles (any unit; the result is a range in that unit).
    m : float
        Slope of the S-N line (> 0).
    n_ref : float
        Reference number of cycles of the equivalent constant-range load (> 0).
    """
    if not (np.isfinite(n_ref) and n_ref > 0):
        raise InputError(f"reference cycle number must be > 0, got {n_ref!r}")
    return (pseudo_damage(cycles, m) / n_ref) ** (1.0 / m)


def pseudo_damage_per_channel(data, names, m: float, **count_options) -> dict[str, float]:
    """Pseudo-damage of each column of ``data`` (n, k): counts each channel, returns name -> value.

    Parameters
    ----------
    data : array_like of float
        Load histories, shape ``(n, k)``: one column per channel.
    names : sequence of str
        The ``k`` channel names, in column order.
    m : float
        Slope of the unit S-N line (> 0).
    **count_options
        Passed to :func:`rainflow` (``method``, ``residue``, ``gate``).
    """
    from roadload.fatigue._counting import rainflow

    arr = np.asarray(data, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != len(names):
        raise InputError(f"data must be (n, {len(names)}) for {len(names)} channel names, "
                         f"got shape {arr.shape}")
    return {name: pseudo_damage(rainflow(arr[:, j], **count_options), m)
            for j, name in enumerate(names)}
