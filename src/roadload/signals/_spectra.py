"""Power spectral density by Welch's method of averaged modified periodograms."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from scipy import signal as _sps

from roadload._validation import positive_int
from roadload.errors import InputError
from roadload.signals._checks import channel_columns, check_signal
from roadload.signals._core import Signal


def welch(
    sig: Signal,
    nperseg: int | None = None,
    channels: Iterable[str] | str | None = None,
    window: str = "hann",
    overlap: float = 0.5,
) -> tuple[np.ndarray, np.ndarray]:
    """One-sided PSD of each channel (Welch 1967; ``scipy.signal.welch``).

    Segments of ``nperseg`` samples overlapping by ``overlap`` (fraction), each detrended by
    its mean and windowed; the density is scaled so that its integral over ``f`` equals the
    variance of the channel (Parseval), in unit^2/Hz.

    Parameters
    ----------
    sig : Signal
    nperseg : int, optional
        Segment length in samples, >= 8 and <= the record length; resolution ``rate / nperseg``.
        Default 1024, or the whole record when it is shorter (one periodogram, no averaging).
    channels : names, optional
        Channels to analyse (default all), in the order given.
    window : str
        Window name accepted by ``scipy.signal.get_window``.
    overlap : float
        Fraction of a segment shared with the next one, 0 <= overlap < 1.

    Returns
    -------
    f : ndarray (m,)
        Frequencies in Hz, 0 .. rate/2.
    psd : ndarray (m, k)
        One-sided density per channel in (channel unit)^2/Hz.
    """
    sig = check_signal(sig, "welch")
    if nperseg is None:
        nperseg = min(1024, sig.n_samples)
    nperseg = positive_int(nperseg, "nperseg", minimum=8)
    if nperseg > sig.n_samples:
        raise InputError(
            f"Welch segment of nperseg={nperseg} samples is longer than the signal "
            f"({sig.n_samples} samples); "
            f"choose nperseg <= {sig.n_samples}"
        )
    if not (0.0 <= float(overlap) < 1.0):
        raise InputError(f"overlap must be a fraction 0 <= overlap < 1; got {overlap!r}")
    cols = channel_columns(sig, channels)
    try:
        win = _sps.get_window(window, nperseg)
    except ValueError as exc:
        raise InputError(f"unknown window {window!r}: {exc}") from None
    f, psd = _sps.welch(
        np.asarray(sig.data[:, cols]),
        fs=sig.rate,
        window=win,
        nperseg=nperseg,
        noverlap=int(round(overlap * nperseg)),
        detrend="constant",
        scaling="density",
        return_onesided=True,
        axis=0,
    )
    return f, psd
