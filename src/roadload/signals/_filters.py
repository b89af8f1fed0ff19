"""Zero-phase Butterworth filters, detrending and polyphase resampling.

The filters follow [SuspensionLoadsMethod] (section 2): the wheel-centre
accelerations of a Belgian-road run are band-passed 4-50 Hz with a Butterworth filter to remove
the 0-4 Hz rigid-body motion of the car and the sensor/amplifier noise above 50 Hz.

Zero phase and the -3 dB point
------------------------------
A filter is designed as second-order sections (``scipy.signal.butter(..., output='sos', fs=rate)``)
and applied forwards and backwards (``scipy.signal.sosfiltfilt``). The applied response is
therefore ``|H(f)|^2`` with no phase shift, and its roll-off is that of a filter of twice the
design ``order`` (``40 * order`` dB/decade for a low- or high-pass).

Squaring also moves the -3 dB point: a Butterworth designed with its -3 dB point at ``fc`` is
at -6 dB there after the second pass. roadload keeps the meaning a user expects, **the applied
zero-phase filter is at -3 dB (``|H|^2`` = 1/sqrt(2)) exactly at the stated cut-off**: the one-pass
filter is designed with its edge moved so that ``|H(fc)|^2 = 1/sqrt(2)``. With
``k = (sqrt(2) - 1) ** (1 / (2 * order))`` and frequencies pre-warped as the bilinear transform
does (``W = tan(pi f / rate)``), the one-pass edge is ``Wc / k`` for a low-pass, ``Wc * k`` for
a high-pass, and for a band-pass the band ``W2 - W1`` is widened to ``(W2 - W1) / k`` about the
same geometric centre ``sqrt(W1 W2)`` (the low-pass to band-pass transform of the prototype
``|H|^2 = 1 / (1 + Omega^(2 order))`` with ``Omega = (W^2 - W1 W2) / (W (W2 - W1))``).

Edges
-----
``sosfiltfilt`` extends the record by odd reflection over ``padlen`` samples; a record must be
longer than that (the error says how many samples are needed). The first and last ~1/f_low
seconds still carry start-up transients of the lowest cut-off: leave them out of statistics.
"""

from __future__ import annotations

from collections.abc import Iterable
from fractions import Fraction

import numpy as np
from scipy import signal as _sps

from roadload._validation import positive_frequency, positive_int
from roadload.errors import InputError
from roadload.signals._checks import channel_columns, check_signal
from roadload.signals._core import Signal

_MINUS_3DB_POWER = 1.0 / np.sqrt(2.0)  # |H|^2 of the zero-phase filter at the cut-off


def bandpass(
    sig: Signal,
    low: float = 4.0,
    high: float = 50.0,
    order: int = 4,
    channels: Iterable[str] | str | None = None,
) -> Signal:
    """Zero-phase Butterworth band-pass, -3 dB at ``low`` and ``high`` (Hz) as applied.

    Parameters
    ----------
    sig : Signal
    low, high : float
        Cut-offs in Hz, ``0 < low < high < rate / 2``. Default 4-50 Hz as in [SuspensionLoadsMethod].
    order : int
        Order of the one-pass design (the band-pass has ``2 * order`` poles; the applied
        zero-phase filter squares its magnitude).
    channels : names, optional
        Channels to filter; the others are passed on unchanged. Default all.

    Returns
    -------
    Signal
        Same names, units, rate and t0.

    Examples
    --------
    A 1 Hz body motion under a 20 Hz wheel vibration, both of 1 m/s^2 amplitude: the 4-50 Hz band keeps the
    20 Hz sine whole (its r.m.s. is 1/sqrt(2)) and removes the 1 Hz one.

    >>> import numpy as np
    >>> from roadload import signals
    >>> t = np.arange(4000) / 400.0
    >>> sig = signals.Signal(np.sin(2 * np.pi * t) + np.sin(2 * np.pi * 20.0 * t), 400.0, ["az"], ["m/s^2"])
    >>> band = signals.bandpass(sig, 4.0, 50.0)
    >>> band
    Signal(4000 samples at 400 Hz from t0=0 s; az [m/s^2])
    >>> round(float(np.std(band["az"][400:-400]) * np.sqrt(2.0)), 3)
    1.0
    """
    sig = check_signal(sig, "bandpass")
    low = positive_frequency(low, "low cut-off", sig.rate)
    high = positive_frequency(high, "high cut-off", sig.rate)
    if low >= high:
        raise InputError(f"band-pass needs low < high; got low={low:g} Hz, high={high:g} Hz")
    sos = design_sos("bandpass", (low, high), sig.rate, positive_int(order, "order"))
    return _apply(sig, sos, channels, f"band-pass {low:g}-{high:g} Hz")


def highpass(sig: Signal, f: float, order: int = 4, channels: Iterable[str] | str | None = None) -> Signal:
    """Zero-phase Butterworth high-pass, -3 dB at ``f`` (Hz) as applied. See :func:`bandpass`.

    Parameters
    ----------
    sig : Signal
        The signal to filter.
    f : float
        Cut-off in Hz, ``0 < f < rate / 2``: the applied (forward-backward) response is at -3 dB there.
    order : int
        Order of the one-pass Butterworth design; the applied zero-phase filter rolls off at
        ``40 * order`` dB/decade.
    channels : str or iterable of str, optional
        Channels to filter; the others are passed on unchanged. Default all.

    Returns
    -------
    Signal
        Same names, units, rate and t0.
    """
    sig = check_signal(sig, "highpass")
    f = positive_frequency(f, "high-pass cut-off", sig.rate)
    sos = design_sos("highpass", f, sig.rate, positive_int(order, "order"))
    return _apply(sig, sos, channels, f"high-pass {f:g} Hz")


def lowpass(sig: Signal, f: float, order: int = 4, channels: Iterable[str] | str | None = None) -> Signal:
    """Zero-phase Butterworth low-pass, -3 dB at ``f`` (Hz) as applied. See :func:`bandpass`.

    Parameters
    ----------
    sig : Signal
        The signal to filter.
    f : float
        Cut-off in Hz, ``0 < f < rate / 2``: the applied (forward-backward) response is at -3 dB there.
    order : int
        Order of the one-pass Butterworth design; the applied zero-phase filter rolls off at
        ``40 * order`` dB/decade.
    channels : str or iterable of str, optional
        Channels to filter; the others are passed on unchanged. Default all.

    Returns
    -------
    Signal
        Same names, units, rate and t0.
    """
    sig = check_signal(sig, "lowpass")
    f = positive_frequency(f, "low-pass cut-off", sig.rate)
    sos = design_sos("lowpass", f, sig.rate, positive_int(order, "order"))
    return _apply(sig, sos, channels, f"low-pass {f:g} Hz")


def design_sos(kind: str, cutoff, rate: float, order: int) -> np.ndarray:
    """Second-order sections of the one-pass Butterworth whose zero-phase (forward-backward)
    application is at -3 dB at ``cutoff`` (Hz; a pair for ``'bandpass'``).

    The edge shift is derived in the module docstring. Inputs are trusted (checked by callers).

    Parameters
    ----------
    kind : {'lowpass', 'highpass', 'bandpass'}
        The filter type.
    cutoff : float or (2,) array_like of float
        Cut-off in Hz, or the ``(low, high)`` pair for ``'bandpass'``; each below ``rate / 2``.
    rate : float
        Sample rate, Hz.
    order : int
        Order of the one-pass Butterworth design.

    Returns
    -------
    numpy.ndarray
        Second-order sections, shape ``(n_sections, 6)``, for ``scipy.signal.sosfiltfilt``.
    """
    k = (np.sqrt(2.0) - 1.0) ** (1.0 / (2.0 * order))
    warp = np.tan(np.pi * np.asarray(cutoff, dtype=float) / rate)
    if kind == "lowpass":
        edges = warp / k
    elif kind == "highpass":
        edges = warp * k
    elif kind == "bandpass":
        centre2 = warp[0] * warp[1]
        half_band = 0.5 * (warp[1] - warp[0]) / k
        upper = half_band + np.sqrt(half_band**2 + centre2)
        edges = np.array([centre2 / upper, upper])
    else:  # pragma: no cover - internal use only
        raise ValueError(kind)
    design = rate / np.pi * np.arctan(edges)
    return _sps.butter(order, design, btype=kind, fs=rate, output="sos")


def zero_phase_response(sos: np.ndarray, f, rate: float) -> np.ndarray:
    """Magnitude of the forward-backward application of ``sos`` at frequencies ``f`` (Hz): ``|H|^2``.

    Parameters
    ----------
    sos : numpy.ndarray
        Second-order sections, shape ``(n_sections, 6)`` (as from :func:`design_sos`).
    f : float or array_like of float
        Frequencies at which to evaluate, Hz; a scalar is treated as one frequency.
    rate : float
        Sample rate the sections were designed for, Hz.

    Returns
    -------
    numpy.ndarray
        ``|H(f)|^2`` (dimensionless), shape ``(len(f),)``.
    """
    _, h = _sps.sosfreqz(sos, worN=np.atleast_1d(np.asarray(f, dtype=float)), fs=rate)
    return np.abs(h) ** 2


def pad_length(sos: np.ndarray) -> int:
    """Samples ``sosfiltfilt`` pads at each end by default (a record must be longer)."""
    zeros = min(int((sos[:, 2] == 0).sum()), int((sos[:, 5] == 0).sum()))
    return 3 * (2 * len(sos) + 1 - zeros)


def _apply(sig: Signal, sos: np.ndarray, channels, what: str) -> Signal:
    cols = channel_columns(sig, channels)
    padlen = pad_length(sos)
    if sig.n_samples <= padlen:
        raise InputError(
            f"{what} needs more than {padlen} samples for the edge padding of its forward-backward pass; "
            f"the signal has {sig.n_samples}"
        )
    data = np.array(sig.data)
    data[:, cols] = _sps.sosfiltfilt(sos, data[:, cols], axis=0, padlen=padlen)
    return sig.with_data(data)


def detrend(sig: Signal, kind: str = "linear", channels: Iterable[str] | str | None = None) -> Signal:
    """Remove the least-squares straight line (``'linear'``) or the mean (``'constant'``).

    Parameters
    ----------
    sig : Signal
        The signal to detrend.
    kind : {'linear', 'constant'}
        ``'linear'`` removes each channel's least-squares straight line (needs at least 2 samples),
        ``'constant'`` its mean.
    channels : str or iterable of str, optional
        Channels to detrend; the others are passed on unchanged. Default all.

    Returns
    -------
    Signal
        Same names, units, rate and t0.
    """
    sig = check_signal(sig, "detrend")
    if kind not in ("linear", "constant"):
        raise InputError(f"detrend kind must be 'linear' or 'constant'; got {kind!r}")
    if kind == "linear" and sig.n_samples < 2:
        raise InputError("a linear detrend needs at least 2 samples")
    cols = channel_columns(sig, channels)
    data = np.array(sig.data)
    data[:, cols] = _sps.detrend(data[:, cols], axis=0, type=kind)
    return sig.with_data(data)


def resample(sig: Signal, rate: float, max_denominator: int = 1000) -> Signal:
    """Polyphase resampling to ``rate`` Hz (``scipy.signal.resample_poly``).

    The ratio ``rate / sig.rate`` is approximated by a fraction ``up / down`` with
    ``down <= max_denominator``; the result's rate is exactly ``sig.rate * up / down``. A ratio
    that no such fraction meets within 1e-9 (relative) is an error. The anti-aliasing FIR is
    scipy's Kaiser-windowed design (beta 5) at the lower of the two Nyquist frequencies, so
    content above the new Nyquist frequency is removed.

    Parameters
    ----------
    sig : Signal
        The signal to resample (at least 2 samples).
    rate : float
        The new sample rate, Hz.
    max_denominator : int
        Largest ``down`` of the integer ratio ``up / down`` tried for ``rate / sig.rate``.

    Returns
    -------
    Signal
        Same channels and t0, at the new rate; ``ceil(n * up / down)`` samples.
    """
    sig = check_signal(sig, "resample")
    try:
        new_rate = float(rate)
    except (TypeError, ValueError):
        raise InputError(f"resample rate must be a number of Hz; got {rate!r}") from None
    if not np.isfinite(new_rate) or new_rate <= 0:
        raise InputError(f"resample rate must be a positive number of Hz; got {rate!r}")
    max_denominator = positive_int(max_denominator, "max_denominator")
    ratio = Fraction(new_rate / sig.rate).limit_denominator(max_denominator)
    if ratio == 0 or abs(float(ratio) * sig.rate - new_rate) > 1e-9 * new_rate:
        raise InputError(
            f"cannot resample from {sig.rate:g} Hz to {new_rate:g} Hz with a ratio up/down of integers "
            f"with down <= {max_denominator}; the nearest is {float(ratio) * sig.rate:.9g} Hz"
        )
    up, down = ratio.numerator, ratio.denominator
    if sig.n_samples < 2:
        raise InputError("resampling needs at least 2 samples")
    data = _sps.resample_poly(np.asarray(sig.data), up, down, axis=0)
    return sig.with_data(data, rate=sig.rate * up / down)
