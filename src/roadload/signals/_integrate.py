"""Drift-free integration: acceleration -> velocity -> displacement.

Integrating a measured acceleration twice turns any offset, sensor drift or low-frequency noise
into a parabola that swamps the displacement ([SuspensionLoadsMethod] obtains the wheel-centre displacement of
about 0.02 m from band-passed accelerations). A drift-free integral must therefore remove the
content below a frequency ``f_low``; what is below it cannot be recovered from an accelerometer
and is set to zero. Two methods are offered:

``method='frequency'`` (default)
    The record (least-squares line removed, zero-padded to at least twice its length to limit
    wrap-around) is transformed by FFT and each line divided by ``(i 2 pi f)^times``, the exact integral
    of every sinusoid. Lines below ``f_low / 2`` are set to zero, lines from ``f_low / 2`` to
    ``f_low`` are faded in by a half cosine, lines at and above ``f_low`` pass unchanged. So
    the pass band ``f >= f_low`` is integrated exactly (up to leakage at the record ends).

``method='highpass'``
    Each integration is the antiderivative of the cubic spline through the samples (error of
    order ``(2 pi f / rate)^4``) followed by the zero-phase Butterworth high-pass of
    :func:`roadload.signals.highpass` at ``f_low`` (order 4, -3 dB at ``f_low``). The pass band
    where the amplitude is within 1 % is ``f >= ~2 f_low``; it works in the time domain
    and keeps local events local. Before each high-pass the least-squares line is
    removed (the constant of integration and the ramp of an offset lie below ``f_low``).

The low-frequency limit: below ``f_low`` (frequency method: below ``f_low / 2``, faded up to
``f_low``) nothing passes; choose ``f_low`` under the lowest frequency of interest (for [SuspensionLoadsMethod]'s
4-50 Hz band, ``f_low = 2`` Hz or the band's own lower edge).
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from scipy import signal as _sps
from scipy.interpolate import CubicSpline

from roadload._validation import positive_frequency
from roadload.errors import InputError, UnitError
from roadload.signals import _units
from roadload.signals._checks import channel_columns, check_signal
from roadload.signals._core import Signal
from roadload.signals._filters import highpass

# unit -> unit of its time integral (SI units as carried by a Signal)
_INTEGRAL_UNIT = {
    "m/s^2": "m/s",
    "m/s": "m",
    "rad/s^2": "rad/s",
    "rad/s": "rad",
}


def integrate(
    sig: Signal,
    times: int = 1,
    method: str = "frequency",
    f_low: float = 1.0,
    channels: Iterable[str] | str | None = None,
) -> Signal:
    """Integrate channels once (acceleration -> velocity) or twice (-> displacement), drift-free.

    Parameters
    ----------
    sig : Signal
    times : int
        1 or 2 integrations.
    method : {'frequency', 'highpass'}
        See the module docstring.
    f_low : float
        Lowest frequency kept, Hz (0 < f_low < rate/2). Content below it is removed.
    channels : names, optional
        Channels to integrate (default all); each must be in m/s^2, m/s, rad/s^2 or rad/s and
        integrable ``times`` times. Other channels are passed on unchanged.

    Returns
    -------
    Signal
        Same names; integrated channels in the integral's unit (m/s^2 -> m/s -> m).
    """
    sig = check_signal(sig, "integrate")
    if times not in (1, 2) or isinstance(times, bool):
        raise InputError(f"integrate: times must be 1 or 2; got {times!r}")
    if method not in ("frequency", "highpass"):
        raise InputError(f"integrate: method must be 'frequency' or 'highpass'; got {method!r}")
    f_low = positive_frequency(f_low, "f_low", sig.rate)
    cols = channel_columns(sig, channels)
    units = list(sig.units)
    for c in cols:
        unit = units[c]
        for _ in range(times):
            if unit not in _INTEGRAL_UNIT:
                raise UnitError(
                    f"channel '{sig.names[c]}' in '{sig.units[c]}' cannot be integrated {times} time(s) "
                    f"(dimension {_units.dimension(sig.units[c])}); integrable units are "
                    "m/s^2 -> m/s -> m and rad/s^2 -> rad/s -> rad"
                )
            unit = _INTEGRAL_UNIT[unit]
        units[c] = unit
    if sig.n_samples < 4:
        raise InputError(f"integrate needs at least 4 samples; the signal has {sig.n_samples}")
    data = np.array(sig.data)
    block = data[:, cols]
    if method == "frequency":
        block = _integrate_frequency(block, sig.rate, times, f_low)
    else:
        block = _integrate_highpass(sig.select([sig.names[c] for c in cols]), times, f_low)
    data[:, cols] = block
    return sig.with_data(data, units=units)


def _integrate_frequency(x: np.ndarray, rate: float, times: int, f_low: float) -> np.ndarray:
    n = x.shape[0]
    nfft = 1 << int(np.ceil(np.log2(2 * n)))
    spectrum = np.fft.rfft(_sps.detrend(x, axis=0, type="linear"), n=nfft, axis=0)
    f = np.fft.rfftfreq(nfft, d=1.0 / rate)
    gain = np.zeros_like(f)
    above = f >= f_low
    ramp = (f >= 0.5 * f_low) & ~above
    gain[above] = 1.0
    gain[ramp] = 0.5 - 0.5 * np.cos(np.pi * (f[ramp] - 0.5 * f_low) / (0.5 * f_low))
    keep = gain > 0
    factor = np.zeros(f.shape, dtype=complex)
    factor[keep] = gain[keep] / (2j * np.pi * f[keep]) ** times
    return np.fft.irfft(spectrum * factor[:, None], n=nfft, axis=0)[:n]


def _integrate_highpass(sig: Signal, times: int, f_low: float) -> np.ndarray:
    t = np.arange(sig.n_samples) / sig.rate
    current = sig
    for _ in range(times):
        integral = CubicSpline(t, np.asarray(current.data), axis=0).antiderivative()(t)
        # the constant of integration and the ramp of an offset lie below f_low: remove the
        # least-squares line before the high-pass so that its edges see no step
        integral = _sps.detrend(integral, axis=0, type="linear")
        current = highpass(current.with_data(integral), f_low, order=4)
    return np.asarray(current.data)
