"""Fatigue damage from a stress PSD (frequency domain), the second route beside rainflow.

For a stationary Gaussian stress with one-sided PSD G(f) (Pa^2/Hz) over duration T:

- narrow band (Bendat 1964): amplitudes are Rayleigh with scale sqrt(m0), one cycle per
  mean up-crossing, rate nu_0 = sqrt(m2 / m0);
- Dirlik (1985, PhD thesis, Warwick; formulas as in Halfpenny, Key Eng. Mater. 167 (1999)
  401): an empirical density of rainflow ranges from m0, m1, m2, m4, at the peak rate
  nu_p = sqrt(m4 / m2).

D = nu T integral p(S) / N(S) dS with the S-N curve in amplitudes (any curve: knee, endurance
limit and cut-off are honoured by the numerical integral).
"""

from __future__ import annotations

import math

import numpy as np

from roadload.errors import InputError
from roadload.fatigue._sn import SNCurve


def _trapezoid(y: np.ndarray, x: np.ndarray) -> float:
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x)))


def spectral_moments(frequency, psd, orders=(0, 1, 2, 4)) -> dict[int, float]:
    """Moments m_n = integral f^n G(f) df of a one-sided PSD (f in Hz, G in unit^2/Hz).

    Parameters
    ----------
    frequency : array_like of float
        Frequencies, Hz, shape ``(n,)`` with ``n >= 2``, >= 0 and strictly increasing.
    psd : array_like of float
        One-sided PSD at ``frequency``, unit^2/Hz (Pa^2/Hz for stress), shape ``(n,)``, >= 0.
    orders : iterable of int
        The moment orders n to compute.
    """
    f = np.asarray(frequency, dtype=np.float64)
    g = np.asarray(psd, dtype=np.float64)
    if f.ndim != 1 or f.shape != g.shape or f.size < 2:
        raise InputError(f"frequency and PSD must be 1-D arrays of the same length >= 2, got shapes "
                         f"{f.shape} and {g.shape}")
    if not (np.all(np.isfinite(f)) and np.all(np.isfinite(g))):
        raise InputError("frequency and PSD must be finite")
    if np.any(np.diff(f) <= 0) or f[0] < 0:
        raise InputError("frequencies must be >= 0 and strictly increasing")
    if np.any(g < 0):
        raise InputError(f"PSD value {int(np.flatnonzero(g < 0)[0])} is negative")
    return {n: _trapezoid(f**n * g, f) for n in orders}


def _check(duration: float, moments: dict[int, float]) -> None:
    if not (np.isfinite(duration) and duration > 0):
        raise InputError(f"duration must be a finite time > 0 s, got {duration!r}")
    if moments[0] <= 0 or moments[2] <= 0:
        raise InputError("the PSD has no power (m0 or m2 is zero)")


def _damage_integral(sn: SNCurve, amplitude_grid: np.ndarray, amplitude_pdf: np.ndarray) -> float:
    with np.errstate(divide="ignore"):
        inverse_life = 1.0 / sn.cycles(amplitude_grid)
    return _trapezoid(amplitude_pdf * inverse_life, amplitude_grid)


def _grid(scale: float, upper: float, sn: SNCurve) -> np.ndarray:
    grid = np.linspace(0.0, upper * scale, 40001)
    extra = [sn.sd] + ([] if math.isinf(sn.n_cutoff) else [float(sn.amplitude(sn.n_cutoff))])
    return np.unique(np.concatenate([grid, [e for e in extra if e < grid[-1]]]))


def narrowband_damage(frequency, psd, sn_curve: SNCurve, duration: float) -> float:
    """Narrow-band damage: D = nu_0 T integral p_Rayleigh(S_a) / N(S_a) dS_a.

    Parameters
    ----------
    frequency : array_like of float
        Frequencies, Hz, shape ``(n,)``, >= 0 and strictly increasing.
    psd : array_like of float
        One-sided stress PSD at ``frequency``, Pa^2/Hz, shape ``(n,)``.
    sn_curve : SNCurve
        The S-N curve in stress amplitudes (Pa).
    duration : float
        Exposure time T, s (> 0).
    """
    m = spectral_moments(frequency, psd)
    _check(duration, m)
    sigma = math.sqrt(m[0])
    nu0 = math.sqrt(m[2] / m[0])
    a = _grid(sigma, 40.0, sn_curve)
    pdf = a / sigma**2 * np.exp(-0.5 * (a / sigma) ** 2)
    return nu0 * duration * _damage_integral(sn_curve, a, pdf)


def narrowband_damage_basquin(m0: float, m2: float, k: float, sd: float, nd: float,
                              duration: float) -> float:
    """Closed form for one Basquin line N = nd (S_a/sd)^-k without knee:
    D = nu_0 T (sqrt(2 m0))^k Gamma(1 + k/2) / (nd sd^k)."""
    nu0 = math.sqrt(m2 / m0)
    return nu0 * duration * math.sqrt(2.0 * m0) ** k * math.gamma(1.0 + k / 2.0) / (nd * sd**k)


def dirlik_range_pdf(ranges, moments: dict[int, float]) -> np.ndarray:
    """Dirlik's density of rainflow ranges S (unit of sqrt(m0)), from m0, m1, m2, m4."""
    m0, m1, m2, m4 = moments[0], moments[1], moments[2], moments[4]
    s = np.asarray(ranges, dtype=np.float64)
    x_m = m1 / m0 * math.sqrt(m2 / m4)
    gamma = m2 / math.sqrt(m0 * m4)  # irregularity factor
    d1 = 2.0 * (x_m - gamma**2) / (1.0 + gamma**2)
    r = (gamma - x_m - d1**2) / (1.0 - gamma - d1 + d1**2)
    d2 = (1.0 - gamma - d1 + d1**2) / (1.0 - r)
    d3 = 1.0 - d1 - d2
    q = 1.25 * (gamma - d3 - d2 * r) / d1
    z = s / (2.0 * math.sqrt(m0))
    density = (d1 / q * np.exp(-z / q) + d2 * z / r**2 * np.exp(-(z**2) / (2.0 * r**2))
               + d3 * z * np.exp(-(z**2) / 2.0))
    return density / (2.0 * math.sqrt(m0))


def dirlik_damage(frequency, psd, sn_curve: SNCurve, duration: float) -> float:
    """Dirlik damage: D = nu_p T integral p_Dirlik(S) / N(S / 2) dS (S the range).

    Parameters
    ----------
    frequency : array_like of float
        Frequencies, Hz, shape ``(n,)``, >= 0 and strictly increasing.
    psd : array_like of float
        One-sided stress PSD at ``frequency``, Pa^2/Hz, shape ``(n,)``.
    sn_curve : SNCurve
        The S-N curve in stress amplitudes (Pa).
    duration : float
        Exposure time T, s (> 0).
    """
    m = spectral_moments(frequency, psd)
    _check(duration, m)
    nu_p = math.sqrt(m[4] / m[2])
    amplitude = _grid(math.sqrt(m[0]), 60.0, sn_curve)
    # p over amplitudes: p_a(a) = 2 p_S(2a)
    pdf = 2.0 * dirlik_range_pdf(2.0 * amplitude, m)
    return nu_p * duration * _damage_integral(sn_curve, amplitude, pdf)
