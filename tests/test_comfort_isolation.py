"""Transmissibility (H1), isolation ratio and spectrum comparison against exact linear systems."""

import numpy as np
import pytest
from scipy import signal as sp

from roadload.comfort import _isolation as tr
from roadload.errors import InputError

RATE = 200.0


def _resonator(f0=8.0, zeta=0.1):
    """A base-excited single-degree-of-freedom isolator T(s) = (2 zeta w s + w^2)/(s^2 + 2 zeta w s
    + w^2), discretised by the bilinear transform; its exact digital response is scipy's freqz."""
    w = 2 * np.pi * f0
    return sp.bilinear([2 * zeta * w, w * w], [1.0, 2 * zeta * w, w * w], fs=RATE)


def test_h1_of_noise_free_linear_system_matches_exact_response():
    """White noise (seed 1) through a known IIR: H1 equals freqz where the coherence is ~1. The only
    error is leakage of the 0.2 s impulse response against 20.48 s segments (observed 0.8 % and
    0.006 rad): tolerance 2 % in magnitude and 0.02 rad in phase, from 0.5 Hz to 60 Hz."""
    b, a = _resonator()
    x = np.random.default_rng(1).standard_normal(int(600 * RATE))
    y = sp.lfilter(b, a, x)
    t = tr.transmissibility(x, y, RATE, nperseg=4096)
    band = (t.frequency > 0.5) & (t.frequency < 60.0)
    _, exact = sp.freqz(b, a, worN=t.frequency[band], fs=RATE)
    np.testing.assert_allclose(t.magnitude[band], np.abs(exact), rtol=0.02)
    np.testing.assert_allclose(t.phase[band], np.angle(exact), atol=0.02)
    assert np.min(t.coherence[band]) > 0.99
    np.testing.assert_allclose(tr.isolation_ratio(t)[band], -20 * np.log10(np.abs(exact)), atol=0.2)


def test_h1_unbiased_with_response_noise_within_random_error():
    """Noise on the response (SNR ~ 1 at the isolated high frequencies) lowers the coherence but
    leaves H1 unbiased. Bendat & Piersol (Random Data, eq. 9.90/9.91) give the normalised random
    error eps = sqrt(1-g^2)/(|g| sqrt(2 n_d)) for magnitude and (in rad) for phase, so the complex
    error |H1 - H| / (|H| eps) has an r.m.s. of sqrt(2). Accepted: within 30 % of sqrt(2) (adjacent
    Hann lines and overlapping segments are correlated; observed 1.70 for seeds 2, 5, 7, 9), and the
    mean of the normalised complex error within 0.3 of zero (~4 standard errors), i.e. no bias."""
    b, a = _resonator()
    rng = np.random.default_rng(2)
    x = rng.standard_normal(int(600 * RATE))
    y = sp.lfilter(b, a, x) + 0.3 * rng.standard_normal(x.size)
    t = tr.transmissibility(x, y, RATE, nperseg=1024)
    band = (t.frequency > 1.0) & (t.frequency < 60.0)
    _, exact = sp.freqz(b, a, worN=t.frequency[band], fs=RATE)
    z = (t.response[band] - exact) / (exact * t.random_error()[band])
    assert 0.7 * np.sqrt(2) < np.sqrt(np.mean(np.abs(z) ** 2)) < 1.3 * np.sqrt(2)
    assert abs(z.real.mean()) < 0.3 and abs(z.imag.mean()) < 0.3
    assert t.coherence[band][-1] < 0.5 < t.coherence[np.argmin(np.abs(t.frequency - 8.0))]


def test_compare_spectra_band_error_of_known_gain():
    """A model that is the measurement times 1.12 (about +1 dB in amplitude) has a band level error
    of 20 lg 1.12 = 0.984 dB in every band (ratio of PSDs is exact) and unit coherence."""
    x = np.random.default_rng(3).standard_normal(int(120 * RATE))
    c = tr.compare_spectra(1.12 * x, x, RATE, f_range=(1.0, 80.0))
    finite = np.isfinite(c.band_error_db)
    np.testing.assert_allclose(c.band_error_db[finite], 20 * np.log10(1.12), atol=1e-9)
    assert np.all(c.coherence[1:] > 0.999)
    assert c.band_centres[0] < 1.0 * 1.13 and c.band_centres[-1] > 80.0 / 1.13


def test_band_levels_sum_to_total_mean_square():
    """Parseval: the band mean squares of a PSD add up to its integral over the covered range."""
    x = np.random.default_rng(4).standard_normal(20000)
    f, p = sp.welch(x, fs=RATE, nperseg=1024)
    edges = tr.band_edges(1.0, 90.0)
    sel = (f >= edges[0]) & (f < edges[-1])
    assert np.nansum(tr.band_levels(f, p, edges)) == pytest.approx(np.sum(p[sel]) * (f[1] - f[0]), rel=1e-12)


def test_bad_input():
    with pytest.raises(InputError, match="one length"):
        tr.transmissibility(np.zeros(100), np.zeros(99), RATE)
    with pytest.raises(InputError, match="nperseg must be between 8"):
        tr.transmissibility(np.ones(100), np.ones(100), RATE, nperseg=1000)


def test_compare_response_of_exact_model_and_of_scaled_model():
    """The exact digital response against its own H1 estimate: band errors within 0.1 dB (the 1 %
    leakage of the first test); a model 1.12 x too large: 20 lg 1.12 = 0.98 dB in every band."""
    b, a = _resonator()
    x = np.random.default_rng(1).standard_normal(int(600 * RATE))
    t = tr.transmissibility(x, sp.lfilter(b, a, x), RATE, nperseg=4096)
    _, exact = sp.freqz(b, a, worN=t.frequency, fs=RATE)
    c = tr.compare_response(t, exact, (1.0, 60.0))
    finite = np.isfinite(c.band_error_db)
    assert finite.sum() >= 15
    assert np.max(np.abs(c.band_error_db[finite])) < 0.1
    scaled = tr.compare_response(t, 1.12 * exact, (1.0, 60.0))
    np.testing.assert_allclose(scaled.band_error_db[finite], 20 * np.log10(1.12), atol=0.1)
    with pytest.raises(InputError, match="one value per measured frequency line"):
        tr.compare_response(t, exact[:10], (1.0, 60.0))
