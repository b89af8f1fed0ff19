"""Frequency-domain damage: closed forms, a normalised density, and rainflow on a Gaussian
realisation of the PSD (independent time-domain route)."""

import math

import numpy as np
import pytest

from roadload import fatigue
from roadload.errors import InputError
from roadload.fatigue import _spectral as spectral

FS, T = 400.0, 5000.0


def band_psd(lo, hi, rms):
    f = np.fft.rfftfreq(int(FS * T), 1.0 / FS)
    g = np.where((f >= lo) & (f <= hi), 1.0, 0.0)
    g *= rms**2 / spectral.spectral_moments(f, g)[0]
    return f, g


def gaussian_realisation(f, g, seed):
    """Stationary Gaussian process with one-sided PSD g: complex normal Fourier coefficients
    with E|c|^2 = G df / 4 on each line (so the variance is m0)."""
    n = int(FS * T)
    rng = np.random.default_rng(seed)
    df = f[1] - f[0]
    c = (rng.normal(size=f.size) + 1j * rng.normal(size=f.size)) * np.sqrt(g * df / 4.0)
    return np.fft.irfft(c, n) * n


def test_narrowband_integral_equals_closed_form():
    """Numerical Rayleigh integral vs nu0 T (sqrt(2 m0))^k Gamma(1 + k/2) / (N_D S_D^k)."""
    f, g = band_psd(9.0, 11.0, 50e6)
    sn = fatigue.SNCurve.miner("elementary", 4.0, 30e6, 2e6)
    m = spectral.spectral_moments(f, g)
    closed = spectral.narrowband_damage_basquin(m[0], m[2], 4.0, 30e6, 2e6, T)
    assert spectral.narrowband_damage(f, g, sn, T) == pytest.approx(closed, rel=1e-6)


@pytest.mark.parametrize("band", [(9.0, 11.0), (2.0, 40.0), (1.0, 5.0)])
def test_dirlik_density_is_normalised(band):
    """Dirlik's range density integrates to 1 (D1 + D2 + D3 = 1 by construction)."""
    f, g = band_psd(*band, 1.0)
    m = spectral.spectral_moments(f, g)
    s = np.linspace(0.0, 40.0 * math.sqrt(m[0]), 400001)
    p = spectral.dirlik_range_pdf(s, m)
    assert float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(s))) == pytest.approx(1.0, abs=1e-6)


def test_dirlik_against_rainflow_on_gaussian_narrowband_process():
    """Dirlik vs rainflow + Miner on a 5000 s Gaussian realisation of a 9-11 Hz band.

    Tolerance 5 %: the realisation has about T x bandwidth = 1e4 independent envelope values;
    the coefficient of variation of S^3 for Rayleigh amplitudes is 1.55, so the time-domain
    damage scatters by ~1.55 / sqrt(1e4) = 1.6 % (1 sigma); 5 % is 3 sigma. Sampling at 400 Hz
    (36 samples per period) lowers peaks by < 0.4 % (1 - cos(pi/36)), about 1 % in damage.
    """
    f, g = band_psd(9.0, 11.0, 50e6)
    sn = fatigue.SNCurve.miner("elementary", 3.0, 30e6, 2e6)
    x = gaussian_realisation(f, g, seed=0)
    assert x.std() == pytest.approx(50e6, rel=0.02)
    time_domain = fatigue.damage(fatigue.rainflow(x), sn)
    assert spectral.dirlik_damage(f, g, sn, T) == pytest.approx(time_domain, rel=0.05)
    assert spectral.narrowband_damage(f, g, sn, T) == pytest.approx(time_domain, rel=0.05)


def test_narrowband_is_conservative_for_wide_band():
    """Wide band (irregularity < 1): the narrow-band formula over-estimates (Bendat; Dirlik)."""
    f, g = band_psd(2.0, 40.0, 50e6)
    sn = fatigue.SNCurve.miner("elementary", 5.0, 30e6, 2e6)
    assert spectral.narrowband_damage(f, g, sn, T) > spectral.dirlik_damage(f, g, sn, T)


def test_bad_psd():
    with pytest.raises(InputError, match="increasing"):
        spectral.spectral_moments([0.0, 2.0, 1.0], [1.0, 1.0, 1.0])
    with pytest.raises(InputError, match="negative"):
        spectral.spectral_moments([0.0, 1.0, 2.0], [1.0, -1.0, 1.0])
    with pytest.raises(InputError, match="no power"):
        spectral.dirlik_damage([0.0, 1.0], [0.0, 0.0], fatigue.SNCurve(5, 1.0, 1e6), 10.0)
