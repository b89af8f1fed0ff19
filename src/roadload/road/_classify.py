"""Displacement PSD of a road profile and its ISO 8608 classification.

The procedure follows ISO 8608 as summarised in [Rehnberg2008] section 4.5.1:

1. the one-sided displacement PSD Gd(n) (eq. 6), here estimated by Welch's method (Hann window,
   50 % overlap, linear detrend per segment) in m^3 over cycles/m;
2. the smoothed PSD: the mean of Gd over octave or third-octave bands (the "RMS of the PSD in
   frequency bands" of the seed: band mean square / bandwidth), centres n0 * 2^(k/b);
3. the straight line Gd(n0) (n/n0)^-w (eq. 7) fitted by least squares to log10 of the smoothed
   PSD, over the bands inside the fit range, each band placed at its effective frequency
   (:func:`effective_frequencies`); the waviness is either fixed (w = 2, the ISO 8608
   classification) or fitted;
4. the class whose interval (geometric-mean boundaries) holds the fitted Gd(n0).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal

from roadload.errors import InputError
from roadload.road._iso8608 import ISO_BAND, N0, class_of
from roadload.road._profile import Profile


@dataclass(frozen=True)
class Classification:
    """Result of :func:`classify`.

    Attributes
    ----------
    road_class : str
        ISO 8608 class ``'A'``-``'H'`` of ``gd_n0``.
    gd_n0 : float
        Fitted Gd(n0) in m^3 at n0 = 0.1 cycles/m.
    waviness : float
        The waviness w used (fixed) or fitted.
    band_centres, band_psd : ndarray
        Smoothed PSD: band centre frequencies (cycles/m) and band-mean Gd (m^3) of the bands used.
    n, psd : ndarray
        The raw Welch estimate: frequencies (cycles/m) and Gd (m^3).
    """

    road_class: str
    gd_n0: float
    waviness: float
    band_centres: np.ndarray
    band_psd: np.ndarray
    n: np.ndarray
    psd: np.ndarray


def displacement_psd(profile: Profile, track: str = "left", segment_length: float | None = None):
    """One-sided displacement PSD Gd(n) of a profile track by Welch's method.

    Parameters
    ----------
    profile : Profile
    track : str
        ``'left'`` or ``'right'``.
    segment_length : float, optional
        Welch segment length in m; default the power of two of samples nearest to 100 m (the
        longest wavelength of the ISO band is 91 m), at most the whole profile.

    Returns
    -------
    n : ndarray
        Spatial frequency in cycles/m.
    gd : ndarray
        Displacement PSD in m^3 (m^2 per cycle/m); integral over n is the variance.
    """
    z = profile.track(track)
    nperseg = _segment_samples(profile, segment_length)
    n, gd = signal.welch(z, fs=1.0 / profile.dx, window="hann", nperseg=nperseg, noverlap=nperseg // 2,
                         detrend="linear", scaling="density")
    return n, gd


def smooth_bands(n, gd, fraction: int = 3, band: tuple[float, float] = ISO_BAND):
    """Band-mean PSD in 1/``fraction``-octave bands with centres n0 * 2^(k/fraction).

    Bands reach from centre * 2^(-1/(2 fraction)) to centre * 2^(1/(2 fraction)); only bands
    whose centre lies inside ``band`` and that hold at least one estimate are returned.

    Parameters
    ----------
    n : array_like of float
        Spatial frequencies of the PSD estimates, cycles/m, shape ``(m,)``.
    gd : array_like of float
        Displacement PSD at ``n``, m^3, shape ``(m,)``.
    fraction : {1, 3}
        Octave (1) or third-octave (3) bands.
    band : tuple of float
        ``(low, high)`` range of band centres kept, cycles/m; default the ISO 8608 fitting range.

    Returns
    -------
    centres : ndarray
        Band centre frequencies, cycles/m.
    mean_psd : ndarray
        Mean of ``gd`` over the estimates in each band, m^3.
    counts : ndarray
        Number of estimates in each band.
    members : list of ndarray
        Frequencies of the estimates in each band (for :func:`effective_frequencies`).
    """
    if fraction not in (1, 3):
        raise InputError("band smoothing is by octaves (fraction=1) or third octaves (fraction=3); "
                         f"got {fraction}")
    n = np.asarray(n, dtype=float)
    gd = np.asarray(gd, dtype=float)
    k_lo = int(np.ceil(fraction * np.log2(band[0] / N0) - 1e-9))
    k_hi = int(np.floor(fraction * np.log2(band[1] / N0) + 1e-9))
    centres, means, counts, members = [], [], [], []
    for k in range(k_lo, k_hi + 1):
        centre = N0 * 2.0 ** (k / fraction)
        lower, upper = centre * 2.0 ** (-0.5 / fraction), centre * 2.0 ** (0.5 / fraction)
        inside = (n >= lower) & (n < upper)
        if inside.any():
            centres.append(centre)
            means.append(gd[inside].mean())
            counts.append(int(inside.sum()))
            members.append(n[inside])
    return np.array(centres), np.array(means), np.array(counts, dtype=int), members


def effective_frequencies(members, waviness: float) -> np.ndarray:
    """Per band, the frequency at which the line n^-w equals its mean over the band's estimates.

    n_eff = (mean_i n_i^-w)^(-1/w). A band holding few estimates (the low bands of a Welch PSD)
    averages the PSD at those estimates' frequencies, not over the whole band; fitting the
    line at n_eff instead of the nominal centre removes that bias exactly for a straight-line
    PSD of waviness w. With many estimates per band n_eff tends to the band centre (for w = 2
    the continuous band mean of n^-2 is exactly centre^-2, since lower * upper = centre^2).

    Parameters
    ----------
    members : list of numpy.ndarray
        Per band, the spatial frequencies of its PSD estimates, cycles/m (the ``members`` of
        :func:`smooth_bands`).
    waviness : float
        Exponent ``w`` of the line n^-w.
    """
    return np.array([np.mean(m ** (-waviness)) ** (-1.0 / waviness) for m in members])


def fit_line(centres, band_psd, waviness: float | None = 2.0) -> tuple[float, float]:
    """Least-squares line log10 Gd = log10 Gd(n0) - w log10(n/n0) through the smoothed PSD.

    With ``waviness`` given it is held fixed and only Gd(n0) is fitted (ISO 8608
    classification); with ``None`` both are fitted. Returns (Gd(n0) in m^3, w).

    Parameters
    ----------
    centres : array_like of float
        Band frequencies, cycles/m, shape ``(n_bands,)`` (band centres or :func:`effective_frequencies`).
    band_psd : array_like of float
        Band-mean displacement PSD at ``centres``, m^3, shape ``(n_bands,)`` (> 0).
    waviness : float or None
        Exponent ``w`` held fixed in the fit (ISO 8608: 2), or None to fit it too.
    """
    u = np.log10(np.asarray(centres) / N0)
    v = np.log10(np.asarray(band_psd))
    if u.size < 2:
        raise InputError(f"the PSD fit needs at least two frequency bands inside the fit range; got {u.size}")
    if waviness is None:
        slope, intercept = np.polyfit(u, v, 1)
        return float(10.0**intercept), float(-slope)
    return float(10.0 ** np.mean(v + waviness * u)), float(waviness)


def classify(
    profile: Profile,
    track: str = "left",
    waviness: float | None = 2.0,
    fraction: int = 3,
    band: tuple[float, float] | None = None,
    segment_length: float | None = None,
) -> Classification:
    """The ISO 8608 class of a measured (or generated) profile.

    Parameters
    ----------
    profile : Profile
    track : str
        ``'left'`` or ``'right'``.
    waviness : float or None
        Fixed waviness (2 for the ISO classification) or ``None`` to fit it.
    fraction : int
        Band smoothing: 3 for third octaves (default), 1 for octaves.
    band : (float, float), optional
        Fit range in cycles/m. Default: the ISO band 0.011-2.83 cycles/m cut to what the PSD
        estimate resolves: from 4 frequency resolutions (below that the Hann window's leakage
        and the linear detrend bias the estimate) up to 0.8 of the Nyquist frequency.
    segment_length : float, optional
        Welch segment length in m (see :func:`displacement_psd`).
    """
    n, gd = displacement_psd(profile, track, segment_length)
    if band is None:
        resolution = n[1] - n[0]
        band = (max(ISO_BAND[0], 4.0 * resolution), min(ISO_BAND[1], 0.8 * n[-1]))
    centres, means, _, members = smooth_bands(n, gd, fraction, band)
    if centres.size < 2:
        raise InputError(f"profile of {profile.length:g} m at dx {profile.dx:g} m resolves fewer than two "
                         f"frequency bands in {band[0]:.3g}-{band[1]:.3g} cycles/m; "
                         "a longer or finer profile is needed")
    if waviness is not None:
        gd_fit, w = fit_line(effective_frequencies(members, waviness), means, waviness)
    else:
        w = 2.0
        for _ in range(4):  # n_eff depends on w: a few fixed-point passes converge
            gd_fit, w = fit_line(effective_frequencies(members, w), means, None)
    return Classification(class_of(gd_fit), gd_fit, w, centres, means, n, gd)


def _segment_samples(profile: Profile, segment_length: float | None) -> int:
    if segment_length is None:
        nperseg = int(2 ** np.round(np.log2(100.0 / profile.dx)))
    else:
        if not np.isfinite(segment_length) or segment_length <= 0:
            raise InputError(f"segment_length must be a positive number of m; got {segment_length}")
        nperseg = int(round(segment_length / profile.dx))
    return min(max(8, nperseg), profile.n_samples)
