"""Transmissibility, vibration isolation ratio and model-against-measurement spectra.

- :func:`transmissibility` the H1 estimate T(f) = P_xy / P_xx of the transfer from an excitation x
  (e.g. wheel-centre acceleration) to a response y (e.g. body or axle acceleration), with the
  ordinary coherence gamma^2 = ``|P_xy|^2`` / (P_xx P_yy) (Welch averaging, Bendat & Piersol,
  *Random Data*, ch. 9). H1 is unbiased for noise on the response.
- :func:`isolation_ratio` the vibration isolation ratio of [SuspensionFatigueOpt]
  Fig. 7 and 14: "vibration isolation ratio ... increased when the frequency was over 30 Hz, so the
  suspension attenuates vibration transmitted from pavement to the body"): the attenuation in dB,
  VIR(f) = 20 lg(``|a_in(f)|`` / ``|a_out(f)|``) = -20 lg ``|T(f)|``, positive where the suspension isolates.
- :func:`compare_spectra` [SuspensionFatigueOpt] Fig. 6: simulated against measured acceleration spectra
  (0-220 Hz there): both PSDs, their coherence and the band-wise level error in dB.

Numerical only: arrays in, arrays out; plotting lives in ``roadload.report`` / the CLI.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import signal as _sp

from roadload.errors import InputError


@dataclass(frozen=True)
class Transmissibility:
    """H1 transmissibility estimate.

    frequency : Hz; response : complex T(f) (output unit per input unit); coherence : gamma^2 in
    [0, 1]; n_averages : number of Welch segments (sets the random error, see :meth:`Transmissibility.random_error`).

    Attributes
    ----------
    frequency : numpy.ndarray
        Frequencies, Hz, shape ``(n,)``.
    response : numpy.ndarray
        Complex T(f), output unit per input unit, shape ``(n,)``.
    coherence : numpy.ndarray
        Ordinary coherence gamma^2 in [0, 1], shape ``(n,)``.
    n_averages : int
        Number of Welch segments averaged.
    """

    frequency: np.ndarray
    response: np.ndarray
    coherence: np.ndarray
    n_averages: int

    @property
    def magnitude(self) -> np.ndarray:
        return np.abs(self.response)

    @property
    def phase(self) -> np.ndarray:
        """Phase in rad."""
        return np.angle(self.response)

    def random_error(self) -> np.ndarray:
        """Normalised random error of ``|H1|``: ``sqrt(1 - gamma^2) / (|gamma| sqrt(2 n_d))`` (Bendat &
        Piersol, Random Data, eq. 9.90; Welch segments overlapping by 50 % count about as
        independent for a Hann window)."""
        g2 = np.clip(self.coherence, 1e-12, 1.0)
        return np.sqrt(1.0 - g2) / (np.sqrt(g2) * math.sqrt(2.0 * self.n_averages))


def _pair(x, y, rate):
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.ndim != 1 or y.ndim != 1 or x.size != y.size or x.size < 8:
        raise InputError(f"excitation and response must be 1-D arrays of one length >= 8; got shapes "
                         f"{x.shape} and {y.shape}")
    for name, v in (("excitation", x), ("response", y)):
        if not np.all(np.isfinite(v)):
            bad = int(np.flatnonzero(~np.isfinite(v))[0])
            raise InputError(f"{name} has a non-finite value at sample {bad}")
    if not (math.isfinite(rate) and rate > 0.0):
        raise InputError(f"sample rate must be a positive number of Hz; got {rate}")
    return x, y


def _segment(n: int, nperseg: int | None) -> int:
    if nperseg is None:
        nperseg = min(n, 2 ** max(3, int(math.log2(max(8, n // 8)))))
    if not (8 <= nperseg <= n):
        raise InputError(f"nperseg must be between 8 and the signal length {n}; got {nperseg}")
    return int(nperseg)


def transmissibility(x, y, rate: float, nperseg: int | None = None) -> Transmissibility:
    """H1 transmissibility T(f) = P_xy / P_xx from excitation ``x`` to response ``y``.

    Parameters
    ----------
    x, y : array_like
        Excitation and response samples (same length, same rate), any consistent units.
    rate : float
        Sample rate in Hz.
    nperseg : int, optional
        Welch segment length (Hann window, 50 % overlap); default about n/8 rounded down to a
        power of two. Frequency resolution is rate / nperseg.
    """
    x, y = _pair(x, y, rate)
    nperseg = _segment(x.size, nperseg)
    f, pxx = _sp.welch(x, fs=rate, nperseg=nperseg)
    _, pyy = _sp.welch(y, fs=rate, nperseg=nperseg)
    _, pxy = _sp.csd(x, y, fs=rate, nperseg=nperseg)  # conj(X) Y, so P_xy / P_xx is H1
    with np.errstate(divide="ignore", invalid="ignore"):
        h1 = np.where(pxx > 0.0, pxy / pxx, np.nan)
        coh = np.where((pxx > 0.0) & (pyy > 0.0), np.abs(pxy) ** 2 / (pxx * pyy), 0.0)
    n_avg = 1 + (x.size - nperseg) // (nperseg // 2)
    return Transmissibility(f, h1, np.clip(coh, 0.0, 1.0), n_avg)


def isolation_ratio(t: Transmissibility | np.ndarray) -> np.ndarray:
    """Vibration isolation ratio in dB, ``-20 lg |T(f)|`` (SuspensionFatigueOpt, Fig. 7, 14): > 0 attenuates.

    Parameters
    ----------
    t : Transmissibility or array_like
        A transmissibility (its ``response`` is used) or the values T(f) (complex or magnitude),
        dimensionless.
    """
    response = t.response if isinstance(t, Transmissibility) else np.asarray(t)
    with np.errstate(divide="ignore"):
        return -20.0 * np.log10(np.abs(response))


def band_edges(f_low: float, f_high: float, fraction: int = 3) -> np.ndarray:
    """Edges of the 1/fraction-octave bands (base-10, IEC 61260 exact centres 10^(n/10) for thirds)
    covering f_low to f_high (Hz)."""
    if not (0.0 < f_low < f_high):
        raise InputError(f"band limits must satisfy 0 < f_low < f_high; got {f_low}, {f_high}")
    step = 10.0 ** (0.3 / fraction)  # ~ 2^(1/fraction)
    n0 = math.floor(math.log(f_low, step))
    n1 = math.ceil(math.log(f_high, step))
    centres = step ** np.arange(n0, n1 + 1)
    return np.concatenate([centres / math.sqrt(step), [centres[-1] * math.sqrt(step)]])


def band_levels(f, psd, edges) -> np.ndarray:
    """Mean-square per band: the PSD integrated over each band [edges[i], edges[i+1]) (rectangle
    rule on the PSD's uniform frequency grid). Bands with no PSD line get NaN."""
    f = np.asarray(f, dtype=float)
    psd = np.asarray(psd, dtype=float)
    df = f[1] - f[0]
    idx = np.digitize(f, edges) - 1
    out = np.full(len(edges) - 1, np.nan)
    for i in range(len(edges) - 1):
        sel = idx == i
        if np.any(sel):
            out[i] = np.sum(psd[sel]) * df
    return out


@dataclass(frozen=True)
class SpectrumComparison:
    """Model against measurement (SuspensionFatigueOpt, Fig. 6): PSDs on one grid, their coherence, and the
    band level error 10 lg(MS_model / MS_measured) in dB per band (NaN where a band is empty).

    Attributes
    ----------
    frequency : numpy.ndarray
        Frequencies of the PSD lines, Hz, shape ``(n,)``.
    psd_model : numpy.ndarray
        PSD of the model signal, unit^2/Hz, shape ``(n,)``.
    psd_measured : numpy.ndarray
        PSD of the measured signal, unit^2/Hz, shape ``(n,)``.
    coherence : numpy.ndarray
        Coherence of model and measurement in [0, 1], shape ``(n,)``.
    band_edges : numpy.ndarray
        Edges of the fractional-octave bands, Hz, shape ``(n_bands + 1,)``.
    band_error_db : numpy.ndarray
        Band level error 10 lg(MS_model / MS_measured), dB, shape ``(n_bands,)``.
    """

    frequency: np.ndarray
    psd_model: np.ndarray
    psd_measured: np.ndarray
    coherence: np.ndarray
    band_edges: np.ndarray
    band_error_db: np.ndarray

    @property
    def band_centres(self) -> np.ndarray:
        return np.sqrt(self.band_edges[:-1] * self.band_edges[1:])


def compare_spectra(model, measured, rate: float, f_range: tuple[float, float] | None = None,
                    fraction: int = 3, nperseg: int | None = None) -> SpectrumComparison:
    """Compare a simulated and a measured signal of the same quantity in the frequency domain.

    Parameters
    ----------
    model, measured : array_like
        Simulated and measured samples, same rate and length (e.g. axle acceleration, m/s^2).
    rate : float
        Sample rate in Hz.
    f_range : (float, float), optional
        Frequencies (Hz) the bands cover; default from the second PSD line to Nyquist.
    fraction : int
        Bands are 1/fraction octaves (3: one-third octaves).
    nperseg : int, optional
        Welch segment length, samples, between 8 and the record length; default the largest power of
        two not above an eighth of the record length (at least 8).
    """
    x, y = _pair(model, measured, rate)
    nperseg = _segment(x.size, nperseg)
    f, p_model = _sp.welch(x, fs=rate, nperseg=nperseg)
    _, p_meas = _sp.welch(y, fs=rate, nperseg=nperseg)
    _, coh = _sp.coherence(x, y, fs=rate, nperseg=nperseg)
    lo, hi = f_range if f_range is not None else (f[1], rate / 2.0)
    edges = band_edges(lo, hi, fraction)
    with np.errstate(divide="ignore", invalid="ignore"):
        err = 10.0 * np.log10(band_levels(f, p_model, edges) / band_levels(f, p_meas, edges))
    return SpectrumComparison(f, p_model, p_meas, coh, edges, err)


@dataclass(frozen=True)
class ResponseComparison:
    """A model frequency response against a measured transmissibility, per band: the level error
    ``10 lg(mean |H_model|^2 / mean |H_measured|^2)`` in dB over the lines whose coherence reaches
    ``min_coherence`` (NaN where none does), and the mean coherence of each band."""

    band_edges: np.ndarray
    band_error_db: np.ndarray
    band_coherence: np.ndarray

    @property
    def band_centres(self) -> np.ndarray:
        return np.sqrt(self.band_edges[:-1] * self.band_edges[1:])


def compare_response(measured: Transmissibility, model_response, f_range: tuple[float, float],
                     fraction: int = 3, min_coherence: float = 0.8) -> ResponseComparison:
    """Band-wise error of a model's transmissibility (e.g. the quarter car's body/road response
    from ``roadload.vehicle``, evaluated at ``measured.frequency``) against a measured H1.

    Parameters
    ----------
    measured : Transmissibility
        From :func:`transmissibility`.
    model_response : array_like of complex or float
        The model's T(f) (or ``|T(f)|``) at ``measured.frequency``.
    f_range : (float, float)
        Frequencies (Hz) the bands cover.
    min_coherence : float
        Lines with a lower coherence are left out (the estimate is not trusted there).
    fraction : int
        Bands are 1/fraction octaves (3: one-third octaves).
    """
    model = np.asarray(model_response)
    if model.shape != measured.frequency.shape:
        raise InputError(f"model response must have one value per measured frequency line "
                         f"({measured.frequency.size}); got shape {model.shape}")
    if not (0.0 <= min_coherence <= 1.0):
        raise InputError(f"min_coherence must be within [0, 1]; got {min_coherence}")
    edges = band_edges(*f_range, fraction)
    idx = np.digitize(measured.frequency, edges) - 1
    ok = measured.coherence >= min_coherence
    err = np.full(len(edges) - 1, np.nan)
    coh = np.full(len(edges) - 1, np.nan)
    for i in range(len(edges) - 1):
        band = idx == i
        if np.any(band):
            coh[i] = float(np.mean(measured.coherence[band]))
        use = band & ok
        if np.any(use):
            err[i] = 10.0 * np.log10(np.mean(np.abs(model[use]) ** 2) / np.mean(measured.magnitude[use] ** 2))
    return ResponseComparison(edges, err, coh)
