"""Edge zones: how much of each end of a conditioned record the conditioning cannot be trusted with.

A filter run over a finite record starts (and, run backwards, ends) from a state the record does not
give it; ``sosfiltfilt`` pads by odd reflection, a guess. What the guess gets wrong reaches into the
record as far as the filter's impulse response reaches: the output at a time ``t`` from an end depends
on the input up to ``t`` away through the tail of ``h`` beyond ``t``. The rule used here:

* the **settling time** of a one-pass filter is the first time ``t`` after which the tail of its impulse
  response holds at most ``tolerance`` (default 1 %) of the whole: ``sum_{n >= t rate} |h[n]| <=
  tolerance * sum_n |h[n]|``. The output at ``t`` differs from the output of the endless record by at
  most the input mismatch before the record's start weighted by that tail, so after the settling time
  a mismatch weighs less than ``tolerance`` of the filter's total gain (a bound, whatever the input;
  a peak-of-``|h|`` rule would call a high-pass settled at once, its peak being the direct term);
* the forward-backward pass settles each end once (the forward pass at the start, the backward pass at
  the end), so the zone at each end is one settling time;
* a drift-free integration removes the content below ``f_low`` (:func:`roadload.signals.integrate`,
  whose ``highpass`` method is the zero-phase order-4 Butterworth high-pass at ``f_low`` after each
  integration, and whose ``frequency`` method fades in the same band): each integration adds the
  settling time of that high-pass;
* the zones of filters applied one after the other add (the transient of each is the input of the
  next).

For the bundled Belgian-block chain (400 Hz, band-pass 4-50 Hz order 4, then a double integration) the
band-pass alone settles in 0.525 s at each end, and each integration at a job's default ``f_low`` (the
band's lower edge, 4 Hz) adds 0.45 s: 1.425 s at each end, so by this (conservative, bounding) rule a 2 s
record has no trusted middle (its wheel-centre z peak of -35.5 mm at 0.045 s is a start-up transient);
the record must be longer.
"""

from __future__ import annotations

import numpy as np
from scipy import signal as _sps

from roadload._validation import positive_frequency
from roadload.errors import InputError
from roadload.signals._filters import design_sos


def settling_time(sos, rate: float, tolerance: float = 0.01) -> float:
    """First time after which the tail of the one-pass impulse response of ``sos`` holds ``tolerance`` of ``sum |h|``.

    Parameters
    ----------
    sos : array_like, shape (n_sections, 6)
        Second-order sections of the filter (e.g. :func:`roadload.signals.design_sos`).
    rate : float
        Sample rate, Hz.
    tolerance : float
        Fraction of ``sum |h|`` the tail may hold when the response counts as settled (0 < tolerance < 1).

    Returns
    -------
    float
        The settling time, s.
    """
    sos = np.atleast_2d(np.asarray(sos, dtype=float))
    if sos.ndim != 2 or sos.shape[1] != 6:
        raise InputError(f"settling_time: sos must have shape (n_sections, 6); got {sos.shape}")
    if not 0.0 < tolerance < 1.0:
        raise InputError(f"settling_time: tolerance must be between 0 and 1; got {tolerance!r}")
    n = 1024
    while True:  # lengthen the window until the response has settled well inside it
        impulse = np.zeros(n)
        impulse[0] = 1.0
        h = np.abs(_sps.sosfilt(sos, impulse))
        tail = np.cumsum(h[::-1])[::-1]  # tail[k] = sum of |h| from sample k on
        settled = np.nonzero(tail <= tolerance * tail[0])[0]
        first = int(settled[0]) if settled.size else n
        if first < n // 8 or n >= 1 << 26:  # a window eight settling times long: its cut tail is negligible
            return first / rate
        n *= 4


def edge_zone(rate: float, sos=None, f_low: float | None = None, times: int = 0,
              tolerance: float = 0.01) -> float:
    """Length at each end of a record that its conditioning cannot be trusted with (module docstring).

    Parameters
    ----------
    rate : float
        Sample rate, Hz.
    sos : array_like, shape (n_sections, 6), optional
        The one-pass sections of the zero-phase filter applied (:func:`roadload.signals.design_sos`);
        none: no filter.
    f_low : float, optional
        The integration's lowest kept frequency, Hz (:func:`roadload.signals.integrate`); needed when
        ``times`` > 0.
    times : int
        Number of drift-free integrations (0, 1 or 2).
    tolerance : float
        Fraction of ``sum |h|`` the tail of each impulse response may hold (see :func:`settling_time`).

    Returns
    -------
    float
        The edge zone at each end, s.

    Examples
    --------
    >>> from roadload import signals
    >>> sos = signals.design_sos("bandpass", (4.0, 50.0), 400.0, 4)
    >>> round(signals.edge_zone(400.0, sos), 3)
    0.525
    """
    if times not in (0, 1, 2) or isinstance(times, bool):
        raise InputError(f"edge_zone: times must be 0, 1 or 2; got {times!r}")
    zone = 0.0 if sos is None else settling_time(sos, rate, tolerance)
    if times:
        if f_low is None:
            raise InputError("edge_zone: give f_low (Hz), the integration's lowest kept frequency")
        f_low = positive_frequency(f_low, "f_low", rate)
        zone += times * settling_time(design_sos("highpass", f_low, rate, 4), rate, tolerance)
    return zone
