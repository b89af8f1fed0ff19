"""Welch PSD (Parseval), spike detection and sensor calibration (Kluziewicz2015), each against an
outside reference: the variance of the noise, the injected spike positions, numpy.polyfit."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roadload import signals
from roadload.errors import InputError
from roadload.signals import Signal

RATE = 400.0


def test_welch_psd_of_white_noise_integrates_to_its_variance():
    """Parseval: the one-sided density of white noise of standard deviation 2 m/s^2 integrates to
    its variance 4 (m/s^2)^2 and is flat at 2 sigma^2 / rate. 2^17 samples in ~255 half-overlapping
    Hann segments: the integral's relative standard error is ~ sqrt(2 / 131072) = 0.4 %, so 2 %
    is 5 standard errors; the flat level over the 513 lines is checked to 2 % as well."""
    rng = np.random.default_rng(7)
    sigma = 2.0
    sig = Signal(rng.normal(0.0, sigma, 2**17), RATE, "az", "m/s^2")
    f, psd = signals.welch(sig, nperseg=1024)
    assert psd.shape == (513, 1) and f[-1] == pytest.approx(RATE / 2)
    df = f[1] - f[0]
    assert np.sum(psd[:, 0]) * df == pytest.approx(sigma**2, rel=0.02)
    assert np.mean(psd[1:-1, 0]) == pytest.approx(2 * sigma**2 / RATE, rel=0.02)


def test_welch_psd_of_a_sinusoid_holds_its_mean_square():
    """A sinusoid of amplitude A on a Welch line: the density summed over the line and its Hann
    neighbours times df equals A^2 / 2 (tolerance 1e-6: a bin-centred sine has no leakage past the
    Hann main lobe)."""
    t = np.arange(2**14) / RATE
    f0 = 25 * RATE / 1024  # on a line of the 1024-point segments
    sig = Signal(3.0 * np.sin(2 * np.pi * f0 * t), RATE, "az", "m/s^2").merge(
        Signal(np.zeros_like(t), RATE, "z")
    )
    f, psd = signals.welch(sig, nperseg=1024, channels=["az"])
    line = int(np.argmin(np.abs(f - f0)))
    assert psd.shape[1] == 1
    assert np.sum(psd[line - 2 : line + 3, 0]) * (f[1] - f[0]) == pytest.approx(4.5, rel=1e-6)


def test_welch_default_segment_fits_a_short_record():
    """[SuspensionLoadsMethod]'s record is 2 s at 400 Hz (800 samples): the default segment is the whole record,
    and Parseval still holds for a sinusoid on a line of it (amplitude 2: mean square 2)."""
    t = np.arange(800) / RATE
    f, psd = signals.welch(Signal(2.0 * np.sin(2 * np.pi * 10.0 * t), RATE, "az"))
    assert f.size == 401
    assert np.sum(psd[:, 0]) * (f[1] - f[0]) == pytest.approx(2.0, rel=1e-9)


def test_welch_bad_arguments():
    sig = Signal(np.zeros(100), RATE, "az")
    with pytest.raises(InputError, match="nperseg=1024 samples is longer"):
        signals.welch(sig, nperseg=1024)
    with pytest.raises(InputError, match="nperseg"):
        signals.welch(sig, nperseg=4)
    with pytest.raises(InputError, match="no channel 'x'"):
        signals.welch(sig, nperseg=64, channels="x")


def test_spikes_are_found_exactly_where_injected_and_a_step_is_not_one():
    """Gaussian noise (sigma 0.01) on a 0.5 Hz motion, a level step of 20 noise sigmas at sample
    6000 (a real change of load, not a spike) and single- and two-sample spikes of +-12 sigma at
    known samples. Threshold 6 robust sigmas: the false-alarm rate of
    Gaussian noise is ~2e-9 per sample, so none of the 20 000 noise samples may be flagged."""
    rng = np.random.default_rng(3)
    t = np.arange(20_000) / RATE
    x = 0.05 * np.sin(2 * np.pi * 0.5 * t) + rng.normal(0.0, 0.01, t.size)
    x[6000:] += 0.2
    spikes = [1500, 4321, 9000, 9001, 15555]
    for i, s in zip(spikes, [1, -1, 1, 1, -1], strict=True):
        x[i] += s * 0.12
    found = signals.detect_spikes(Signal(x, RATE, "fz", "N"), threshold=6.0)
    np.testing.assert_array_equal(found["fz"], spikes)


def test_spike_detection_checks_its_arguments():
    sig = Signal(np.zeros(50), RATE, "az")
    with pytest.raises(InputError, match="odd"):
        signals.detect_spikes(sig, width=4)
    with pytest.raises(InputError, match="threshold"):
        signals.detect_spikes(sig, threshold=0)
    assert signals.detect_spikes(sig)["az"].size == 0


def test_calibration_recovers_sensitivity_and_offset_like_numpy_polyfit():
    """[Kluziewicz2015] section 5: a force sensor's output against a reference load cell (0-5.5 kN press
    load). Known sensitivity 1.8 mV/N and offset 0.04 V plus 2 mV noise: the least-squares line
    equals numpy.polyfit's to 1e-10 (same estimator, independent code) and the true values within
    5 standard errors of the slope/intercept."""
    rng = np.random.default_rng(11)
    load = np.linspace(0.0, 5500.0, 200)
    noise = 2e-3
    volts = 1.8e-3 * load + 0.04 + rng.normal(0.0, noise, load.size)
    cal = signals.calibrate(volts, load)
    slope, intercept = np.polyfit(load, volts, 1)
    assert cal.sensitivity == pytest.approx(slope, rel=1e-10)
    assert cal.offset == pytest.approx(intercept, rel=1e-10)
    se_slope = noise / np.sqrt(np.sum((load - load.mean()) ** 2))
    se_offset = noise * np.sqrt(1 / load.size + load.mean() ** 2 / np.sum((load - load.mean()) ** 2))
    assert abs(cal.sensitivity - 1.8e-3) < 5 * se_slope
    assert abs(cal.offset - 0.04) < 5 * se_offset
    assert cal.r_squared == pytest.approx(np.corrcoef(load, volts)[0, 1] ** 2, rel=1e-12)
    assert cal.n == 200
    # inverting the noise-free output: error bounded by the same 5 standard errors, in newtons
    bound = 5 * (se_slope * 5500.0 + se_offset) / 1.8e-3
    np.testing.assert_allclose(cal.apply(1.8e-3 * load + 0.04), load, atol=bound)


def test_linearity_error_is_the_largest_deviation_over_the_output_span():
    """A sensor with a known bow: y = x + 0.01 x^2 over x in [0, 1] (no noise). The best-fit line
    of a parabola on a uniform grid deviates most at the ends/centre; the reference value is
    computed independently from numpy.polyfit residuals."""
    x = np.linspace(0.0, 1.0, 101)
    y = x + 0.01 * x**2
    cal = signals.calibrate(y, x)
    slope, intercept = np.polyfit(x, y, 1)
    expected = np.abs(y - (slope * x + intercept)).max() / (slope * 1.0)
    assert cal.linearity_error == pytest.approx(expected, rel=1e-9)
    assert 0.0015 < cal.linearity_error < 0.002  # ~ 0.01 / 6 for a parabola: 0.17 % FS


def test_calibration_applies_to_a_signal_and_sets_the_reference_unit():
    load = Signal(np.linspace(0.0, 5000.0, 50), RATE, ("ref_fz",), ("N",))
    volts = Signal(2e-3 * np.linspace(0.0, 5000.0, 50) + 0.1, RATE, ("top_mount_fz",), ("V",))
    cal = signals.calibrate(volts, load)
    out = cal.apply(volts)
    assert out.units == ("N",) and out.names == ("top_mount_fz",)
    np.testing.assert_allclose(out["top_mount_fz"], load["ref_fz"], atol=1e-9)


def test_calibration_bad_input():
    with pytest.raises(InputError, match="as many"):
        signals.calibrate([1, 2, 3], [1, 2])
    with pytest.raises(InputError, match="constant"):
        signals.calibrate([1, 2, 3], [1, 1, 1])
    with pytest.raises(InputError, match="non-finite"):
        signals.calibrate([1, np.nan, 3], [1, 2, 3])
    with pytest.raises(InputError, match="single channel"):
        signals.calibrate(Signal(np.ones((5, 2)), RATE, ("a", "b")), np.arange(5.0))


@settings(max_examples=50, deadline=None)
@given(
    sensitivity=st.floats(1e-4, 1e3) | st.floats(-1e3, -1e-4),
    offset=st.floats(-100, 100),
)
def test_calibration_of_an_exact_line_inverts_exactly(sensitivity, offset):
    """Invariant: for noise-free points on a line, the fit is the line, R^2 = 1, linearity 0, and
    apply() inverts the measurement."""
    reference = np.linspace(-10.0, 50.0, 40)
    measured = sensitivity * reference + offset
    cal = signals.calibrate(measured, reference)
    assert cal.sensitivity == pytest.approx(sensitivity, rel=1e-9)
    assert cal.r_squared == pytest.approx(1.0, abs=1e-9)
    assert cal.linearity_error < 1e-9
    np.testing.assert_allclose(cal.apply(measured), reference, atol=1e-6 * (1 + abs(offset / sensitivity)))
