"""Spike detection: isolated samples far from their neighbours, judged by a robust scale.

A spike (a dropped bit, a telemetry glitch, an electrical pick-up) is a sample or a few samples
that jump away from the signal and come back. roadload flags sample ``i`` of a channel when

    |x_i - median(x_{i-h} .. x_{i+h})| > threshold * sigma,
    sigma = 1.4826 * median(``|r - median(r)|``),  r = x - running median

(a Hampel identifier with a global MAD scale; Hampel 1974, Pearson 2002). The running median of
``width = 2 h + 1`` samples follows steps and slow content, so only excursions up to ``h``
samples long are flagged; the MAD of the residual is the standard deviation of Gaussian noise
and is not inflated by the spikes themselves.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from scipy.ndimage import median_filter

from roadload._validation import positive_int
from roadload.errors import InputError
from roadload.signals._checks import channel_columns, check_signal
from roadload.signals._core import Signal

_MAD_TO_SIGMA = 1.4826  # 1 / Phi^-1(3/4): MAD of a Gaussian -> its standard deviation


def detect_spikes(
    sig: Signal, threshold: float = 6.0, width: int = 7, channels: Iterable[str] | str | None = None
) -> dict[str, np.ndarray]:
    """Sample indices of spikes per channel.

    Parameters
    ----------
    sig : Signal
    threshold : float
        Distance from the running median, in robust standard deviations (> 0). With Gaussian
        noise, 6 gives a false alarm about once in 5e8 samples.
    width : int
        Running-median window in samples, odd, >= 3; spikes up to ``(width - 1) / 2`` samples
        long are found.
    channels : names, optional
        Default all.

    Returns
    -------
    dict
        Channel name -> sorted int array of sample indices (empty when none).
    """
    sig = check_signal(sig, "detect_spikes")
    try:
        threshold = float(threshold)
    except (TypeError, ValueError):
        raise InputError(
            f"spike threshold must be a number of robust standard deviations; got {threshold!r}"
        ) from None
    if not np.isfinite(threshold) or threshold <= 0:
        raise InputError(f"spike threshold must be > 0 robust standard deviations; got {threshold!r}")
    width = positive_int(width, "width", minimum=3)
    if width % 2 == 0:
        raise InputError(f"running-median width must be odd; got {width}")
    if sig.n_samples < width:
        raise InputError(
            f"spike detection with width {width} needs at least {width} samples; got {sig.n_samples}"
        )
    found: dict[str, np.ndarray] = {}
    for c in channel_columns(sig, channels):
        x = np.asarray(sig.data[:, c])
        residual = x - median_filter(x, size=width, mode="nearest")
        centre = np.median(residual)
        sigma = _MAD_TO_SIGMA * np.median(np.abs(residual - centre))
        if sigma == 0.0:
            # a piecewise-constant channel: any departure from the running median is a spike
            found[sig.names[c]] = np.flatnonzero(residual != centre)
        else:
            found[sig.names[c]] = np.flatnonzero(np.abs(residual - centre) > threshold * sigma)
    return found
