"""Transient measures of [Rehnberg2008] (ch. 3.1.2): jerk and the ride diagram.

The ride diagram (Strandemar and Thorvald, as summarised in [Rehnberg2008]) splits an acceleration
history into segments between sign changes of its time derivative (between successive extrema),
calls a segment *transient* when its peak-to-peak change exceeds ``factor`` times the r.m.s. of the
whole record and *stationary* otherwise, and sums the mean-square contribution of each class.
Computed per run; plotting the two values against vehicle speed over several runs gives the
diagram.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from roadload._validation import sampled
from roadload.errors import InputError


def jerk(x, rate: float) -> np.ndarray:
    """Jerk da/dt in m/s^3 by second-order central differences (one-sided at the ends).

    Parameters
    ----------
    x : array_like of float
        Acceleration history, m/s^2, shape ``(n,)`` with ``n >= 3``.
    rate : float
        Sample rate, Hz.
    """
    return np.gradient(sampled(x, rate, "acceleration", min_samples=3), 1.0 / rate)


@dataclass(frozen=True)
class RideDiagram:
    """One point of the ride diagram.

    ``transient`` and ``stationary`` are mean squares (m^2/s^4): each class's sum of int a^2 dt over
    its segments, divided by the record duration, so that transient + stationary = a_rms^2.
    ``segment_starts`` are the sample indices where segments begin; ``is_transient`` per segment.

    Attributes
    ----------
    transient : float
        Mean square of the transient segments, m^2/s^4.
    stationary : float
        Mean square of the stationary segments, m^2/s^4.
    threshold : float
        Swing ``factor * a_rms`` above which a segment is transient, m/s^2.
    segment_starts : numpy.ndarray
        Sample index at which each segment begins, shape ``(n_segments,)``.
    is_transient : numpy.ndarray
        Whether each segment is transient, bool, shape ``(n_segments,)``.
    """

    transient: float
    stationary: float
    threshold: float
    segment_starts: np.ndarray
    is_transient: np.ndarray

    @property
    def transient_share(self) -> float:
        total = self.transient + self.stationary
        return self.transient / total if total > 0.0 else 0.0


def ride_diagram(x, rate: float, factor: float = 1.0) -> RideDiagram:
    """Split ``x`` (m/s^2) into transient and stationary mean-square parts (Rehnberg2008, ch. 3.1.2).

    Parameters
    ----------
    x : array_like
        Acceleration history (weighted or not; the thesis uses the driver's seat acceleration).
    rate : float
        Sample rate in Hz.
    factor : float
        A segment is transient when ``|a(end) - a(start)| > factor * a_rms`` (Rehnberg2008: the r.m.s. of
        the entire measuring period, factor 1).
    """
    x = sampled(x, rate, "acceleration", min_samples=3)
    if not (math.isfinite(factor) and factor > 0.0):
        raise InputError(f"ride diagram threshold factor must be > 0; got {factor}")
    d = np.diff(x)
    nonzero = np.flatnonzero(d != 0.0)
    sign = np.sign(d[nonzero])
    # an extremum sits where the derivative's sign flips (flat stretches belong to the run before)
    flips = nonzero[1:][sign[1:] != sign[:-1]]
    starts = np.concatenate([[0], flips])
    ends = np.concatenate([flips, [x.size - 1]])
    energy = np.add.reduceat(x * x, starts) / rate
    swing = np.abs(x[ends] - x[starts])
    a_rms = math.sqrt(float(np.mean(x * x)))
    threshold = factor * a_rms
    is_transient = swing > threshold
    duration = x.size / rate
    return RideDiagram(float(np.sum(energy[is_transient]) / duration),
                       float(np.sum(energy[~is_transient]) / duration), threshold, starts, is_transient)
