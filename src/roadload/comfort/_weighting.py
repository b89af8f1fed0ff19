"""Frequency weightings of human response to vibration, analytic and digital.

Every weighting is the product of four analogue factors (ISO 2631-1:1997 Annex A, eq. A.1-A.5;
the same form in ISO 8041:2005 clause 5.5 / Table 3):

- band-limiting high-pass, ``Hh(s) = s^2 / (s^2 + w1 s / Q1 + w1^2)``, Q1 = 1/sqrt(2),
- band-limiting low-pass, ``Hl(s) = w2^2 / (s^2 + w2 s / Q2 + w2^2)``, Q2 = 1/sqrt(2),
- acceleration-velocity transition, ``Ht(s) = (1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2)``,
- upward step, ``Hs(s) = (1 + s/(Q5 w5) + s^2/w5^2) / (1 + s/(Q6 w6) + s^2/w6^2) * (w5/w6)^2``,

times a gain K; ``w = 2 pi f`` and an infinite frequency removes the term it belongs to.

Parameters (:data:`WEIGHTINGS`): Wk, Wd, Wf, Wc, We, Wj from ISO 2631-1:1997 Table A.1; Wb from
ISO 2631-4:2001 Table A.1 (Q1 exact 1/sqrt(2), as ISO 8041:2005 Table 3 note 1 says); Wm from
ISO 2631-2:2003 Table A.1 (f1 = 10^-0.1 Hz, f3 = f4 = 1/(0.028 * 2 pi) Hz, Q4 = 0.5). The values
were checked against the ISO 8041 parameter table as reproduced in instrument manuals.

The digital filter is one second-order section per factor, each polynomial mapped by the bilinear
transform pre-warped at its own corner frequency, so the digital response equals the analogue
one exactly at every corner and deviates only by frequency warping in between (see
:func:`digital_error`). The filter is applied causally, as a weighting instrument does.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from scipy import signal as _sp

from roadload.errors import InputError
from roadload.signals import Signal

_INF = math.inf
_ACCELERATION_UNITS = ("m/s^2", "rad/s^2")
_Q_BUTTER = 1.0 / math.sqrt(2.0)


@dataclass(frozen=True)
class WeightingParameters:
    """Corner frequencies (Hz), quality factors and gain of one frequency weighting.

    ``band`` is the nominal frequency range (Hz) the weighting is specified for; its upper end
    sets the sample rate the digital filter needs (:func:`required_rate`).
    """

    name: str
    f1: float
    f2: float
    f3: float
    f4: float
    q4: float
    f5: float = _INF
    q5: float = 1.0
    f6: float = _INF
    q6: float = 1.0
    k: float = 1.0
    q1: float = _Q_BUTTER
    q2: float = _Q_BUTTER
    band: tuple[float, float] = (0.5, 80.0)
    source: str = "ISO 2631-1:1997 Table A.1"


WEIGHTINGS: dict[str, WeightingParameters] = {
    w.name: w
    for w in (
        WeightingParameters("Wk", 0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),
        WeightingParameters("Wd", 0.4, 100.0, 2.0, 2.0, 0.63),
        WeightingParameters("Wf", 0.08, 0.63, _INF, 0.25, 0.86, 0.0625, 0.80, 0.10, 0.80,
                            band=(0.1, 0.5)),
        WeightingParameters("Wc", 0.4, 100.0, 8.0, 8.0, 0.63),
        WeightingParameters("We", 0.4, 100.0, 1.0, 1.0, 0.63),
        WeightingParameters("Wj", 0.4, 100.0, _INF, _INF, 1.0, 3.75, 0.91, 5.32, 0.91),
        WeightingParameters("Wb", 0.4, 100.0, 16.0, 16.0, 0.55, 2.5, 0.9, 4.0, 0.95, k=1.024,
                            source="ISO 2631-4:2001 Table A.1 (Q1 exact, ISO 8041:2005 Table 3)"),
        WeightingParameters("Wm", 10.0 ** -0.1, 100.0, 1.0 / (0.028 * 2.0 * math.pi),
                            1.0 / (0.028 * 2.0 * math.pi), 0.5, band=(1.0, 80.0),
                            source="ISO 2631-2:2003 Table A.1"),
    )
}

#: The sample rate must be at least this multiple of the weighting's upper band frequency; below
#: it :func:`weight` resamples up. With 12x the bilinear warping error stays below 0.25 dB from
#: half the lower band edge to the upper band edge for every weighting (0.30 dB at 8x, 0.55 dB
#: for Wf at 8x; see tests/test_comfort_weighting.py), a quarter of the ISO 8041 tolerance on
#: the frequency weighting inside the band: ISO 8041-1:2017 Table 5 allows +12 %/-11 %
#: (+0.98/-1.01 dB) between the transition frequencies f_t2 and f_t3 of its Table 4 (0.63-63 Hz
#: for the whole-body weightings), +26 %/-21 % (+2.0/-2.0 dB) from f_t1 to f_t2 and f_t3 to f_t4
#: (0.25 and 158 Hz) and +26 %/-100 % beyond; as transcribed in jmrplens/phonometry
#: tests/reference_data/vibration.py (ISO8041_1_TABLE4_TRANSITIONS, ISO8041_1_TABLE5_TOLERANCES).
RATE_FACTOR = 12.0


def parameters(name: str) -> WeightingParameters:
    """The parameters of weighting ``name`` (``'Wk'``, ``'Wd'``, ... see :data:`WEIGHTINGS`)."""
    try:
        return WEIGHTINGS[name]
    except (KeyError, TypeError):
        raise InputError(
            f"unknown frequency weighting {name!r}; known: {', '.join(sorted(WEIGHTINGS))}"
        ) from None


def _stages(p: WeightingParameters) -> list[tuple[np.ndarray, float, np.ndarray, float]]:
    """The analogue factors as (numerator, warp frequency, denominator, warp frequency).

    Polynomials are in ascending powers of s, padded to degree 2; warp frequencies in Hz.
    """
    stages = []
    if math.isfinite(p.f1) and p.f1 > 0.0:
        w1 = 2.0 * math.pi * p.f1
        stages.append((np.array([0.0, 0.0, 1.0]), p.f1, np.array([w1 * w1, w1 / p.q1, 1.0]), p.f1))
    if math.isfinite(p.f2):
        w2 = 2.0 * math.pi * p.f2
        stages.append((np.array([w2 * w2, 0.0, 0.0]), p.f2, np.array([w2 * w2, w2 / p.q2, 1.0]), p.f2))
    if math.isfinite(p.f4):
        w4 = 2.0 * math.pi * p.f4
        num = np.array([1.0, 0.0 if not math.isfinite(p.f3) else 1.0 / (2.0 * math.pi * p.f3), 0.0])
        stages.append((num, p.f4, np.array([1.0, 1.0 / (p.q4 * w4), 1.0 / (w4 * w4)]), p.f4))
    if math.isfinite(p.f5) and math.isfinite(p.f6):
        w5, w6 = 2.0 * math.pi * p.f5, 2.0 * math.pi * p.f6
        gain = (w5 / w6) ** 2
        num = gain * np.array([1.0, 1.0 / (p.q5 * w5), 1.0 / (w5 * w5)])
        stages.append((num, p.f5, np.array([1.0, 1.0 / (p.q6 * w6), 1.0 / (w6 * w6)]), p.f6))
    return stages


def weighting_response(name: str, f) -> np.ndarray:
    """Complex analogue frequency response W(j 2 pi f) of weighting ``name``.

    ISO 2631-1:1997 Annex A eq. (A.1)-(A.5) with the parameters of :data:`WEIGHTINGS`.

    Parameters
    ----------
    name : str
        ``'Wk'``, ``'Wd'``, ``'Wf'``, ``'Wc'``, ``'We'``, ``'Wj'``, ``'Wb'`` or ``'Wm'``.
    f : array_like
        Frequencies in Hz, >= 0.

    Returns
    -------
    numpy.ndarray of complex
        The dimensionless response (for a rotational weighting, (m/s^2) per (rad/s^2) once the
        axis factor of the posture table is applied; see :func:`evaluate`).
    """
    p = parameters(name)
    f = np.asarray(f, dtype=float)
    if np.any(~np.isfinite(f)) or np.any(f < 0.0):
        raise InputError(f"weighting frequencies must be finite and >= 0 Hz; got {f[~(f >= 0)][:3]}")
    s = 2j * np.pi * f
    h = np.full(f.shape, p.k, dtype=complex)
    for num, _, den, _ in _stages(p):
        h *= np.polyval(num[::-1], s) / np.polyval(den[::-1], s)
    return h


def weighting_factor(name: str, f) -> np.ndarray:
    """Magnitude ``|W(f)|`` of weighting ``name`` at frequencies ``f`` in Hz (see :func:`weighting_response`).

    Parameters
    ----------
    name : str
        The weighting (a key of :data:`WEIGHTINGS`).
    f : float or array_like of float
        Frequencies, Hz.
    """
    return np.abs(weighting_response(name, f))


def required_rate(name: str) -> float:
    """The lowest sample rate (Hz) at which :func:`weight` filters without resampling.

    ``RATE_FACTOR`` times the upper end of the weighting's nominal band (80 Hz for the ISO 2631-1
    comfort/health weightings, 0.5 Hz for Wf), for Wf times ``_RATE_MARGIN`` more: Wf falls
    steeply through its upper ISO 8041 transition band (0.4-1 Hz), where at 12 x 0.5 Hz = 6 Hz the
    bilinear warping reaches -25 % against Table 5's -21 % limit; at 8 Hz it is -15 % (tests).

    Parameters
    ----------
    name : str
        The weighting (a key of :data:`WEIGHTINGS`).
    """
    return RATE_FACTOR * parameters(name).band[1] * _RATE_MARGIN.get(name, 1.0)


_RATE_MARGIN = {"Wf": 4.0 / 3.0}


def _bilinear_poly(coeffs: np.ndarray, f_warp: float, rate: float) -> np.ndarray:
    """Map a degree-2 polynomial in s (ascending) to z^-1 (ascending), times (1 + z^-1)^2."""
    ratio = math.pi * f_warp / rate
    if ratio < 0.49 * math.pi:
        c = 2.0 * math.pi * f_warp / math.tan(ratio)
    else:  # corner at or above Nyquist: plain bilinear, no pre-warping possible
        c = 2.0 * rate
    minus, plus = np.array([1.0, -1.0]), np.array([1.0, 1.0])
    out = np.zeros(3)
    for k, a in enumerate(coeffs):
        term = np.array([1.0])
        for _ in range(k):
            term = np.polymul(term, minus)
        for _ in range(2 - k):
            term = np.polymul(term, plus)
        out += a * c**k * term
    return out


def design_sos(name: str, rate: float) -> np.ndarray:
    """Second-order sections of the digital weighting at sample rate ``rate`` (Hz).

    One section per analogue factor, bilinear transform pre-warped per polynomial at its corner
    frequency (f1, f2, f4, f5/f6). The gain K is put in the first section.

    Parameters
    ----------
    name : str
        The weighting (a key of :data:`WEIGHTINGS`).
    rate : float
        Sample rate, Hz.
    """
    p = parameters(name)
    if not (math.isfinite(rate) and rate > 0.0):
        raise InputError(f"sample rate must be a positive number of Hz; got {rate}")
    sections = []
    for num, fn, den, fd in _stages(p):
        b = _bilinear_poly(num, fn, rate)
        a = _bilinear_poly(den, fd, rate)
        sections.append(np.concatenate([b / a[0], a / a[0]]))
    sos = np.array(sections)
    sos[0, :3] *= p.k
    return sos


def digital_response(name: str, rate: float, f) -> np.ndarray:
    """Complex response of the digital weighting (:func:`weighting_sos`) at frequencies ``f`` (Hz)."""
    _, h = _sp.sosfreqz(design_sos(name, rate), worN=np.asarray(f, dtype=float), fs=rate)
    return h


def digital_error(name: str, rate: float, f) -> np.ndarray:
    """Error in dB of the digital weighting against the analogue one: ``20 lg(|H_d| / |W|)``.

    The bilinear transform maps the Nyquist frequency to infinity, so the error grows towards
    rate/2 (the digital low-pass reaches zero there): for Wk at 1 kHz it is -0.12 dB at 80 Hz,
    -0.29 dB at 100 Hz, -1.3 dB at 150 Hz, -3.1 dB at 200 Hz and -inf at 500 Hz. Within the
    weighting's band at rate >= :func:`required_rate` it stays below 0.25 dB.

    Parameters
    ----------
    name : str
        The weighting (a key of :data:`WEIGHTINGS`).
    rate : float
        Sample rate of the digital filter, Hz.
    f : float or array_like of float
        Frequencies at which to compare, Hz (below ``rate / 2``).
    """
    f = np.asarray(f, dtype=float)
    return 20.0 * np.log10(np.abs(digital_response(name, rate, f)) / weighting_factor(name, f))


def upsample_factor(rate: float, weightings) -> int:
    """The integer factor by which a signal at ``rate`` must be resampled for ``weightings``."""
    need = max(required_rate(w) for w in weightings)
    return max(1, math.ceil(need / rate - 1e-9))


def weight(sig: Signal, weightings: Mapping[str, str], resample: bool = True) -> Signal:
    """Frequency-weight channels of ``sig``: ``weight(sig, {"az": "Wk", "ax": "Wd"})``.

    Each listed channel is filtered causally by its weighting (:func:`weighting_sos`, second-order
    sections, zero initial state). If the sample rate is below :func:`required_rate` of any
    weighting used, the selected channels are first resampled up by the smallest integer factor
    that reaches it (``scipy.signal.resample_poly``, polyphase FIR anti-imaging filter), and the
    returned Signal has the higher rate.

    Parameters
    ----------
    sig : Signal
        Input channels (acceleration in m/s^2, or rad/s^2 for rotational axes).
    weightings : mapping of channel name -> weighting name
        The channels to weight; others are dropped from the result.
    resample : bool
        If False, filter at the given rate whatever it is (the error near Nyquist is then the
        caller's; see :func:`digital_error`).

    Returns
    -------
    Signal
        The weighted channels with the same names and units.
    """
    if not weightings:
        raise InputError("weight() needs at least one channel -> weighting pair; got none")
    for channel, wname in weightings.items():
        if channel not in sig:
            raise InputError(f"channel {channel!r} is not in the signal; channels: {list(sig.names)}")
        parameters(wname)
        if sig.unit(channel) not in _ACCELERATION_UNITS:
            raise InputError(f"channel {channel!r} is in {sig.unit(channel)!r}; frequency weightings apply "
                             f"to acceleration in m/s^2 (or rad/s^2 for rotation)")
    names = list(weightings)
    out = []
    rate = sig.rate
    for channel in names:
        y, rate = apply_weighting(sig[channel], weightings[channel], sig.rate,
                                  factor=upsample_factor(sig.rate, weightings.values()) if resample else 1)
        out.append(y)
    return Signal(np.column_stack(out), rate, tuple(names), tuple(sig.unit(n) for n in names), sig.t0)


def apply_weighting(x, name: str, rate: float, factor: int | None = None) -> tuple[np.ndarray, float]:
    """Weight one channel given as an array: returns (weighted samples, their rate in Hz).

    ``factor`` is the integer up-sampling factor (default: the rule of ``upsample_factor``
    for this weighting; 1 filters at ``rate`` whatever it is). See :func:`weight`.

    Parameters
    ----------
    x : array_like of float
        One channel of acceleration, shape ``(n,)``, m/s^2 (rad/s^2 for a rotational axis).
    name : str
        The weighting: ``'Wk'``, ``'Wd'``, ``'Wf'``, ``'Wc'``, ``'We'``, ``'Wj'``, ``'Wb'`` or ``'Wm'`` (keys of
        :data:`WEIGHTINGS`).
    rate : float
        Sample rate of ``x``, Hz.
    factor : int, optional
        Integer up-sampling factor applied before filtering (above).
    """
    x = np.ascontiguousarray(x, dtype=float)
    if x.ndim != 1:
        raise InputError(f"apply_weighting takes one channel (1-D array); got shape {x.shape}")
    factor = upsample_factor(rate, [name]) if factor is None else int(factor)
    if factor > 1:
        x = _sp.resample_poly(x, factor, 1)
        rate = rate * factor
    return _sp.sosfilt(design_sos(name, rate), x), rate


class WeightingFilter:
    """A weighting filter with state, for records processed in chunks (large files).

    ``WeightingFilter("Wk", 1000.0).process(chunk)`` returns the weighted chunk; successive calls
    continue the causal filter exactly, so the concatenated output equals :func:`apply_weighting`
    of the whole record. Streaming does not resample: ``rate`` must reach :func:`required_rate`.

    Parameters
    ----------
    name : str
        The weighting (a key of :data:`WEIGHTINGS`).
    rate : float
        Sample rate of the chunks, Hz; at least :func:`required_rate` of the weighting.
    """

    def __init__(self, name: str, rate: float) -> None:
        if not (math.isfinite(rate) and rate >= required_rate(name)):
            raise InputError(f"streaming {name} needs a rate >= {required_rate(name):g} Hz (no resampling "
                             f"in chunks); got {rate}: resample the record first or use weight()")
        self.name = name
        self.rate = float(rate)
        self._sos = design_sos(name, rate)
        self._state = np.zeros((self._sos.shape[0], 2))

    def process(self, chunk) -> np.ndarray:
        """Weight the next chunk of samples (1-D array) and keep the filter state.

        Parameters
        ----------
        chunk : array_like of float
            The next samples, shape ``(m,)``, m/s^2 (rad/s^2 for a rotational axis).
        """
        x = np.asarray(chunk, dtype=float)
        if x.ndim != 1:
            raise InputError(f"a chunk must be a 1-D array of samples; got shape {x.shape}")
        y, self._state = _sp.sosfilt(self._sos, x, zi=self._state)
        return y
