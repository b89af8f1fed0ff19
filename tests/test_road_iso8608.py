"""ISO 8608 profiles: generation against the standard's PSD line, classification read-back.

Sources: ISO 8608 class values (Gd(n0) = 16e-6 m^3 x 4^i for A..H, boundaries at the geometric
means 32e-6, 128e-6, ... m^3; Rehnberg2008, section 4.5.1 and fig. 17), Parseval's theorem for the
synthesis, the chi-square distribution of Welch estimates for the statistical tolerances, and a
numerical integration of the isotropic 2-D spectrum for the two-track coherence.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate, signal

from roadload import road
from roadload.errors import InputError
from roadload.road._iso8608 import psd_line

LOG10E = np.log10(np.e)


def test_class_values_and_boundaries_are_the_standards():
    """ISO 8608 Table 1 (geometric means and limits of Gd(n0), 1e-6 m^3)."""
    means = [16, 64, 256, 1024, 4096, 16384, 65536, 262144]
    limits = [32, 128, 512, 2048, 8192, 32768, 131072]
    for name, mean in zip("ABCDEFGH", means, strict=True):
        assert road.gd_n0(name) == pytest.approx(mean * 1e-6, rel=1e-15)
    for i, limit in enumerate(limits):
        assert road.class_of(limit * 1e-6 * 0.999) == "ABCDEFGH"[i]
        assert road.class_of(limit * 1e-6 * 1.001) == "ABCDEFGH"[i + 1]
    assert road.class_bounds("A")[0] == 0.0 and road.class_bounds("H")[1] == np.inf


def test_synthesis_has_the_variance_of_the_psd_integral():
    """Parseval: the mean square of the harmonic sum over its period is sum a_k^2 / 2 =
    sum Gd(n_k) dn, and that midpoint sum equals the integral of Gd = Gd(n0) n0^2 (1/n1 - 1/n2)
    (w = 2) over [n_first - dn/2, n_last + dn/2] to the midpoint rule's error (dn^2/24 f''/f,
    below 1e-4 here, tolerance 1e-3)."""
    prof = road.iso8608("D", length=2000.0, dx=0.1, seed=7)
    n_samples = prof.n_samples
    dn = 1.0 / (n_samples * prof.dx)
    n = np.fft.rfftfreq(n_samples, prof.dx)
    inside = (n >= 0.011) & (n <= 2.83)
    lo, hi = n[inside][0] - dn / 2, n[inside][-1] + dn / 2
    integral = road.gd_n0("D") * 0.1**2 * (1 / lo - 1 / hi)
    assert np.mean(prof.z_left**2) == pytest.approx(integral, rel=1e-3)
    assert abs(prof.z_left.mean()) < 1e-12


def test_periodogram_of_eq6_is_the_class_line_at_every_harmonic():
    """[Rehnberg2008] eq. (6): Gd(n) = 2 Z(n) Z*(n) / L with Z the Fourier transform over the profile
    length L = N dx (Z = dx * FFT). The random-phase synthesis has the target amplitude at every
    FFT frequency, so this periodogram equals Gd(n0) (n/n0)^-w there, bin by bin, to rounding
    (1e-9 relative), for any w."""
    for waviness in (2.0, 2.7):
        prof = road.iso8608("F", length=300.0, dx=0.02, seed=5, waviness=waviness)
        length = prof.n_samples * prof.dx
        z_hat = prof.dx * np.fft.rfft(prof.z_left)
        n = np.fft.rfftfreq(prof.n_samples, prof.dx)
        inside = (n >= 0.011) & (n <= 2.83)
        periodogram = 2.0 * np.abs(z_hat[inside]) ** 2 / length
        np.testing.assert_allclose(periodogram, psd_line(n[inside], road.gd_n0("F"), waviness), rtol=1e-9)


def chi_square_sigmas(result, profile, nperseg):
    """Standard deviations of the fitted log10 Gd(n0) (fixed w) and of the fitted w expected
    from the chi-square spread of Welch estimates.

    K Hann segments with 50 % overlap give nu = 2K / (1 + 2 * 0.167^2) equivalent degrees of
    freedom per estimate (Welch 1967; 0.167 is the Hann overlap correlation); a band mean over
    m estimates is counted as m/2 independent ones (adjacent Hann bins correlate), and
    var(ln of a chi-square_nu / nu) ~ 2 / nu. The random-phase synthesis has deterministic
    amplitudes, so its spread is below this Gaussian-process bound: the tolerance is conservative.
    """
    k = (profile.n_samples - nperseg) // (nperseg // 2) + 1
    nu = 2 * k / (1 + 2 * 0.167**2)
    edges = (result.band_centres[0] * 0.99, result.band_centres[-1] * 1.01)
    counts = road.smooth_bands(result.n, result.psd, 3, edges)[2]
    sigma_band = LOG10E * np.sqrt(2.0 / (nu * np.maximum(counts / 2.0, 1.0)))
    u = np.log10(result.band_centres / 0.1)
    sigma_gd = np.sqrt(np.sum(sigma_band**2)) / u.size
    du = u - u.mean()
    sigma_w = np.sqrt(np.sum(du**2 * sigma_band**2)) / np.sum(du**2)
    return sigma_gd, sigma_w


def test_generated_psd_matches_class_line_over_seeds():
    """Class C, w = 2, 500 m at 0.05 m, eight seeds: the fitted Gd(n0) and w of each seed lie
    within 4 sigma (chi-square spread, above) of the class's 256e-6 m^3 and 2, and the
    ensemble means within 4 sigma / sqrt(8)."""
    log_ratios, slopes = [], []
    for seed in range(8):
        prof = road.iso8608("C", length=500.0, dx=0.05, seed=seed)
        fixed = road.classify(prof)
        free = road.classify(prof, waviness=None)
        sigma_gd, sigma_w = chi_square_sigmas(fixed, prof, 2048)
        log_ratios.append(np.log10(fixed.gd_n0 / road.gd_n0("C")))
        slopes.append(free.waviness)
        assert abs(log_ratios[-1]) < 4 * sigma_gd
        assert abs(free.waviness - 2.0) < 4 * sigma_w
    assert abs(np.mean(log_ratios)) < 4 * sigma_gd / np.sqrt(8)
    assert abs(np.mean(slopes) - 2.0) < 4 * sigma_w / np.sqrt(8)


@pytest.mark.parametrize("waviness", [1.5, 2.5, 3.0])
def test_other_waviness_is_recovered(waviness):
    """Any w: the free fit returns it within 4 sigma of the chi-square spread of one profile."""
    prof = road.iso8608("D", length=500.0, dx=0.05, seed=11, waviness=waviness)
    free = road.classify(prof, waviness=None)
    sigma_gd, sigma_w = chi_square_sigmas(free, prof, 2048)
    assert free.waviness == pytest.approx(waviness, abs=4 * sigma_w)
    fixed = road.classify(prof, waviness=waviness)
    assert abs(np.log10(fixed.gd_n0 / road.gd_n0("D"))) < 4 * sigma_gd


@pytest.mark.parametrize("road_class", list("ABCDEFGH"))
def test_class_read_back_is_the_class_generated(road_class):
    """The class of a generated profile is the class it was made with; the fitted Gd(n0) sits
    well inside the class interval (a factor 2 either side; the spread is ~6 % at 1 sigma)."""
    for seed in (1, 2):
        prof = road.iso8608(road_class, length=500.0, dx=0.05, seed=seed)
        result = road.classify(prof)
        assert result.road_class == road_class
        assert 0.8 < result.gd_n0 / road.gd_n0(road_class) < 1.25


@settings(max_examples=40, deadline=None)
@given(scale=st.floats(0.05, 20.0))
def test_fitted_gd_scales_with_the_square_of_the_amplitude(scale):
    """PSD is quadratic in height: Gd(n0) of a z is a^2 Gd(n0) of z; doubling the heights moves
    a profile exactly one class up (class values x 4)."""
    prof = PROFILE_C
    scaled = prof.with_heights(scale * prof.z_left)
    assert road.classify(scaled).gd_n0 == pytest.approx(scale**2 * road.classify(prof).gd_n0, rel=1e-9)
    assert road.classify(prof.with_heights(2 * prof.z_left)).road_class == "D"


PROFILE_C = road.iso8608("C", length=300.0, dx=0.1, seed=21)


def test_octave_smoothing_gives_the_same_class():
    prof = road.iso8608("E", length=500.0, dx=0.05, seed=4)
    assert road.classify(prof, fraction=1).road_class == "E"


def numerical_isotropic_coherence(n, width, w):
    """Ratio of cross- to auto-spectrum of two tracks of an isotropic road, by direct quadrature
    of the 2-D spectrum (n^2 + m^2)^-((w+1)/2) across the road with and without cos(2 pi m B)."""
    def density(m):
        return (n**2 + m**2) ** (-(w + 1) / 2)
    cross = integrate.quad(density, 0, np.inf, weight="cos", wvar=2 * np.pi * width)[0]
    auto = integrate.quad(density, 0, np.inf)[0]
    return cross / auto


@pytest.mark.parametrize("w", [2.0, 2.5])
def test_isotropic_coherence_formula_matches_quadrature(w):
    """The Bessel closed form (Dodds and Robson 1973) against quadrature, to 1e-6."""
    for n in (0.02, 0.1, 0.3, 1.0):
        expected = numerical_isotropic_coherence(n, 1.5, w)
        assert road.isotropic_coherence(n, 1.5, w) == pytest.approx(expected, rel=1e-6, abs=1e-9)


@pytest.mark.parametrize("seed", [9, 10, 11])
def test_two_tracks_have_isotropic_coherence_and_the_class_psd(seed):
    """Left/right of a two-track profile: the Welch magnitude-squared coherence, averaged over
    third-octave bands, follows the mean gamma^2 of each band within 4 standard errors plus the
    estimator's bias. Bendat and Piersol (Random Data, 4th ed., 9.3): with n_d independent
    averages, sigma = sqrt(2) (1 - gamma^2) gamma / sqrt(n_d) per estimate and bias
    (1 - gamma^2)^2 / n_d; n_d = L / segment length (50 % overlap adds little independence), a
    band of m estimates counts as m/2 independent ones. The right track reads back as class C."""
    prof = road.iso8608("C", length=2000.0, dx=0.1, seed=seed, track_width=1.5)
    nperseg = 1024
    n, coh = signal.coherence(prof.z_left, prof.z_right, fs=1 / prof.dx, nperseg=nperseg)
    centres, mean_coh, counts, members = road.smooth_bands(n, coh, 3, (0.05, 1.0))
    gamma2 = np.array([np.mean(road.isotropic_coherence(m, 1.5) ** 2) for m in members])
    n_d = prof.n_samples / nperseg
    sigma = np.sqrt(2.0) * (1 - gamma2) * np.sqrt(gamma2) / np.sqrt(n_d * np.maximum(counts / 2.0, 1.0))
    bias = (1 - gamma2) ** 2 / n_d
    assert np.all(np.abs(mean_coh - gamma2) <= 4 * sigma + bias)
    assert gamma2[0] > 0.6 and gamma2[-1] < 0.05  # the band spans coherent to incoherent waves
    assert road.classify(prof, track="right").road_class == "C"


def test_same_seed_same_profile_bit_for_bit():
    a = road.iso8608("B", length=100.0, dx=0.1, seed=42, track_width=1.6)
    b = road.iso8608("B", length=100.0, dx=0.1, seed=42, track_width=1.6)
    c = road.iso8608("B", length=100.0, dx=0.1, seed=43, track_width=1.6)
    assert np.array_equal(a.z_left, b.z_left) and np.array_equal(a.z_right, b.z_right)
    assert not np.array_equal(a.z_left, c.z_left)


def test_band_limits_the_energy():
    """Only harmonics inside the band carry energy: the raw FFT is zero outside it."""
    prof = road.iso8608("C", length=400.0, dx=0.05, seed=2, band=(0.1, 1.0))
    spectrum = np.abs(np.fft.rfft(prof.z_left))
    n = np.fft.rfftfreq(prof.n_samples, prof.dx)
    outside = (n < 0.1) | (n > 1.0)
    assert spectrum[outside].max() < 1e-12 * spectrum.max()
    assert psd_line(0.1, 1.0) == 1.0


def test_bad_input_is_reported():
    with pytest.raises(InputError, match="road class 'Z'"):
        road.iso8608("Z", length=100.0, dx=0.1, seed=1)
    with pytest.raises(InputError, match="dx"):
        road.iso8608("A", length=100.0, dx=-0.1, seed=1)
    with pytest.raises(InputError, match="band"):
        road.iso8608("A", length=100.0, dx=0.1, seed=1, band=(2.0, 1.0))
    with pytest.raises(InputError, match="fewer than two"):
        road.classify(road.iso8608("A", length=3.0, dx=0.5, seed=1))
