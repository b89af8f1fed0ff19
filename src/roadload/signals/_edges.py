"""Edge zones: how much of each end of a conditioned record the conditioning cannot be trusted with.

A filter run over a finite record starts (and, run backwards, ends) from a state the record does not
give it; ``sosfiltfilt`` pads by odd reflection, a guess, and the frequency-domain integration pads
with zeros. What the guess gets wrong reaches into the record as far as the filter's impulse response
reaches: the output at a time ``t`` from an end depends on the input up to ``t`` away through the tail
of ``h`` beyond ``t``. The rule used here:

* the **settling time** of a one-pass filter is the first time ``t`` after which the tail of its impulse
  response holds at most ``tolerance`` of the whole: ``sum_{n >= t rate} |h[n]| <= tolerance *
  sum_n |h[n]|``. The output at ``t`` differs from the output of the endless record by at most the
  input mismatch before the record's start weighted by that tail (a bound, whatever the input; a
  peak-of-``|h|`` rule would call a high-pass settled at once, its peak being the direct term);
* the forward-backward pass settles each end once (the forward pass at the start, the backward pass at
  the end), so the zone at each end is one settling time;
* a drift-free integration removes the content below ``f_low`` (:func:`roadload.signals.integrate`,
  whose ``highpass`` method is the zero-phase order-4 Butterworth high-pass at ``f_low`` after each
  integration, and whose ``frequency`` method fades in the same band): each integration adds the
  settling time of that high-pass;
* the zones of filters applied one after the other add (the transient of each is the input of the
  next).

**Calibration** (the default ``tolerance``, ``TAIL_TOLERANCE`` = 1.5 %). The zone is meant to end
where the end artefact of the conditioned displacement falls below ``ERROR_FRACTION`` = 5 % of
the spread (standard deviation) of what it should be: 5 % is the level of the error the conditioning
has anyway in the middle of a record (the in-band sensor noise of the bundled Belgian-block record
gives 2-3 % RMS against its truth in x and z, with peaks near 5-10 %), so past the zone the ends add
no more than the noise does. Measured for the 4-50 Hz order-4 band-pass at 400 Hz and a double
integration from 4 Hz, the last time from either end at which the artefact exceeds 5 % of the spread
(the largest over every seed and channel):

=====================================================================  ==========  ==========
case                                                                   frequency   highpass
=====================================================================  ==========  ==========
Belgian block, 5 seeds x 3 axes (20 s cut from the middle of 40 s)     1.18 s      0.96 s
multi-sine, 8 seeds of 12 tones 5-45 Hz, equal displacements          1.25 s      1.08 s
multi-sine, 8 seeds of 12 tones 5-45 Hz, equal accelerations          0.74 s      0.75 s
=====================================================================  ==========  ==========

(the Belgian block against the same record conditioned as the middle of one twice as long; the
multi-sines against their exact double integral through the filters' gains). The rule gives 1.31 s
at each end with ``tolerance`` = 1.5 %: it bounds every case, within 0.06 s of the worst (content
near the band's lower edge, as on Belgian block, is the worst case: its artefact rings longest).
With 1 % (a pure bound) it gave 1.425 s, 0.2 s more than any case needs; with 2 %, 1.205 s, short of
the multi-sine's 1.25 s. ``tests/test_signals_edges.py`` repeats the multi-sine check.

For the bundled Belgian-block chain the band-pass alone settles in 0.48 s at each end, and each
integration at a job's default ``f_low`` (the band's lower edge, 4 Hz) adds 0.415 s: 1.31 s at each
end, so a 2 s record (the length [SuspensionLoadsMethod] measured) has no trusted middle: its
wheel-centre z peak of -35.5 mm at 0.045 s was a start-up transient. The bundled record lasts 20 s.
"""

from __future__ import annotations

import numpy as np
from scipy import signal as _sps

from roadload._validation import positive_frequency
from roadload.errors import InputError
from roadload.signals._filters import design_sos

#: the tail of ``sum |h|`` an impulse response may keep when it counts as settled (module docstring:
#: calibrated so that past the zone the end artefact stays under ``ERROR_FRACTION`` of the spread)
TAIL_TOLERANCE = 0.015
#: the end artefact, as a fraction of the conditioned signal's standard deviation, the zone is meant to
#: contain (module docstring, "Calibration")
ERROR_FRACTION = 0.05


def settling_time(sos, rate: float, tolerance: float = TAIL_TOLERANCE) -> float:
    """First time after which the tail of the one-pass impulse response of ``sos`` holds ``tolerance`` of ``sum |h|``.

    Parameters
    ----------
    sos : array_like, shape (n_sections, 6)
        Second-order sections of the filter (e.g. :func:`roadload.signals.design_sos`).
    rate : float
        Sample rate, Hz.
    tolerance : float
        Fraction of ``sum |h|`` the tail may hold when the response counts as settled (0 < tolerance < 1);
        default 1.5 % (``TAIL_TOLERANCE``, calibrated: see edge_zone, Notes).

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
              tolerance: float = TAIL_TOLERANCE) -> float:
    """Length at each end of a record that its conditioning cannot be trusted with (Notes).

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
        Fraction of ``sum |h|`` the tail of each impulse response may hold (see :func:`settling_time`);
        default 1.5 % (``TAIL_TOLERANCE``, calibrated: Notes).

    Returns
    -------
    float
        The edge zone at each end, s.

    Notes
    -----
    At each end: the settling time of ``sos`` plus, per integration, that of the order-4 Butterworth
    high-pass at ``f_low``; a one-pass impulse response ``h`` counts as settled at the first time after
    which its tail holds at most ``tolerance`` of ``sum |h|``. The default 1.5 % is calibrated so that
    past the zone the end artefact of a band-passed, twice-integrated record stays under 5 % of its
    standard deviation (measured on Belgian-block records and on multi-sines with an exact double
    integral; the durability tutorial, "Edge zones", gives the figures).

    Examples
    --------
    >>> from roadload import signals
    >>> sos = signals.design_sos("bandpass", (4.0, 50.0), 400.0, 4)
    >>> round(signals.edge_zone(400.0, sos), 3)
    0.48
    >>> round(signals.edge_zone(400.0, sos, f_low=4.0, times=2), 3)
    1.31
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
