"""Zero-phase Butterworth filters, detrend and resampling, checked against sinusoids whose
amplitude is measured by a least-squares fit (an analytic reference independent of the filter
design) and against scipy's frequency response of the designed sections."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roadload import signals
from roadload.errors import InputError
from roadload.signals import Signal
from roadload.signals._filters import design_sos, zero_phase_response

RATE = 400.0  # [SuspensionLoadsMethod]: wheel-centre accelerations sampled at 400 Hz
MINUS_3DB = 1.0 / np.sqrt(2.0)


def amplitude(x, t, f):
    """Amplitude of the f-Hz component of x by a least-squares sine/cosine/offset fit."""
    basis = np.column_stack([np.sin(2 * np.pi * f * t), np.cos(2 * np.pi * f * t), np.ones_like(t)])
    coef, *_ = np.linalg.lstsq(basis, x, rcond=None)
    return float(np.hypot(coef[0], coef[1]))


def sine(f, seconds=60.0, rate=RATE, amplitude=1.0):
    t = np.arange(int(seconds * rate)) / rate
    return Signal(amplitude * np.sin(2 * np.pi * f * t), rate, "az", "m/s^2"), t


def interior(t, margin=10.0):
    """Samples away from the record ends (filter start-up transients of the 4 Hz edge die out in ~1 s)."""
    return (t > t[0] + margin) & (t < t[-1] - margin)


@pytest.mark.parametrize("f", [4.0, 50.0])
def test_bandpass_is_minus_3db_at_both_cutoffs_as_applied(f):
    """[SuspensionLoadsMethod]'s 4-50 Hz order-4 band-pass: a unit sinusoid at each cut-off comes out with
    amplitude 1/sqrt(2) (-3.01 dB). Tolerance 1e-6 relative: the fit over 40 s of a steady
    sinusoid is exact to rounding; the design places the point exactly (module docstring)."""
    sig, t = sine(f)
    out = signals.bandpass(sig)["az"]
    m = interior(t)
    assert amplitude(out[m], t[m], f) == pytest.approx(MINUS_3DB, rel=1e-6)


@pytest.mark.parametrize("order", [2, 4, 6])
@pytest.mark.parametrize(
    ("kind", "cutoff"),
    [("lowpass", 50.0), ("highpass", 4.0), ("bandpass", (4.0, 50.0)), ("bandpass", (0.5, 150.0))],
)
def test_sos_response_squared_is_minus_3db_at_the_cutoffs(kind, cutoff, order):
    """The forward-backward response |H|^2 computed by scipy.signal.sosfreqz from the designed
    sections equals 1/sqrt(2) at each cut-off (tolerance 1e-9: floating-point design only)."""
    sos = design_sos(kind, cutoff, RATE, order)
    assert zero_phase_response(sos, np.atleast_1d(cutoff), RATE) == pytest.approx(MINUS_3DB, rel=1e-9)


def test_lowpass_and_highpass_measured_with_sinusoids():
    """-3 dB of the applied low-pass at 30 Hz and high-pass at 8 Hz, measured on sinusoids."""
    sig, t = sine(30.0)
    m = interior(t)
    assert amplitude(signals.lowpass(sig, 30.0)["az"][m], t[m], 30.0) == pytest.approx(MINUS_3DB, rel=1e-6)
    sig, t = sine(8.0)
    assert amplitude(signals.highpass(sig, 8.0)["az"][m], t[m], 8.0) == pytest.approx(MINUS_3DB, rel=1e-6)


def test_bandpass_removes_1hz_body_motion_by_40db_and_keeps_the_band():
    """[SuspensionLoadsMethod]: the 0-4 Hz rigid-body motion must go. A 1 Hz body motion of 0.5 g under a 12 Hz
    wheel-hop signal: the 1 Hz amplitude falls by >= 40 dB, the 12 Hz one stays within 0.1 %
    (the order-8 zero-phase skirts are > 40 dB down already at 1 Hz, flat in mid-band)."""
    t = np.arange(int(60 * RATE)) / RATE
    body = 0.5 * 9.80665 * np.sin(2 * np.pi * 1.0 * t)
    wheel = 3.0 * np.sin(2 * np.pi * 12.0 * t + 0.3)
    out = signals.bandpass(Signal(body + wheel, RATE, "az", "m/s^2"))["az"]
    m = interior(t)
    attenuation_db = 20 * np.log10(amplitude(out[m], t[m], 1.0) / (0.5 * 9.80665))
    assert attenuation_db <= -40.0
    assert amplitude(out[m], t[m], 12.0) == pytest.approx(3.0, rel=1e-3)


def test_filter_keeps_other_channels_names_units_and_is_zero_phase():
    """A filtered channel keeps its phase (zero-phase: the 20 Hz peak stays put); channels not
    asked for are returned unchanged."""
    sig, t = sine(20.0)
    both = sig.merge(Signal(np.cos(t), RATE, "fz", "N"))
    out = signals.bandpass(both, channels=["az"])
    np.testing.assert_array_equal(out["fz"], both["fz"])
    assert out.names == both.names and out.units == both.units and out.rate == both.rate
    m = interior(t)
    np.testing.assert_allclose(out["az"][m], both["az"][m], atol=2e-3)  # |H|^2(20 Hz) = 1 - 1e-6


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda s: signals.bandpass(s, 4.0, 200.0), "Nyquist"),
        (lambda s: signals.lowpass(s, 250.0), "Nyquist"),
        (lambda s: signals.highpass(s, -1.0), "positive"),
        (lambda s: signals.bandpass(s, 50.0, 4.0), "low < high"),
        (lambda s: signals.bandpass(s, order=0), "order"),
        (lambda s: signals.bandpass(s, channels=["nope"]), "no channel 'nope'"),
    ],
)
def test_bad_filter_arguments_are_clear_errors(call, message):
    sig, _ = sine(10.0, seconds=2.0)
    with pytest.raises(InputError, match=message):
        call(sig)


def test_too_short_record_says_how_many_samples_are_needed():
    """scipy.signal.sosfiltfilt pads 3 * (2 * sections + 1) samples by default; the order-4
    band-pass has 4 sections, so 27 samples."""
    sig = Signal(np.ones(20), RATE, "az")
    with pytest.raises(InputError, match=r"needs more than 27 samples.*has 20"):
        signals.bandpass(sig)


def test_detrend_removes_line_and_mean():
    """A line plus a sinusoid with an integer number of periods: linear detrend leaves the sinusoid
    minus its own least-squares line (computed independently with numpy.polyfit)."""
    t = np.arange(4000) / RATE
    x = 3.0 + 0.7 * t + np.sin(2 * np.pi * 5 * t)
    sig = Signal(x, RATE, "x")
    line = np.polyval(np.polyfit(t, x, 1), t)
    np.testing.assert_allclose(signals.detrend(sig)["x"], x - line, atol=1e-12)
    np.testing.assert_allclose(signals.detrend(sig, "constant")["x"], x - x.mean(), atol=1e-12)
    with pytest.raises(InputError, match="'linear' or 'constant'"):
        signals.detrend(sig, "quadratic")


@pytest.mark.parametrize("new_rate", [1000.0, 300.0, 1234.0])
def test_resample_matches_the_analytic_sinusoid(new_rate):
    """A 7 Hz sinusoid resampled from 400 Hz equals sin(2 pi 7 t) on the new time axis. Tolerance
    1.5e-3 of the amplitude: scipy's default anti-aliasing FIR (Kaiser window, beta 5) has a
    pass-band ripple of that order (measured 6.5e-4); the ends (2 s) are left out for the FIR."""
    sig, _ = sine(7.0, seconds=20.0)
    out = signals.resample(sig, new_rate)
    assert out.rate == pytest.approx(new_rate, rel=1e-12)
    t = out.time
    m = (t > 2.0) & (t < t[-1] - 2.0)
    np.testing.assert_allclose(out["az"][m], np.sin(2 * np.pi * 7.0 * t[m]), atol=1.5e-3)
    assert out.n_samples == int(np.ceil(sig.n_samples * new_rate / RATE))


def test_resample_rejects_a_ratio_without_small_fraction():
    sig, _ = sine(7.0, seconds=2.0)
    with pytest.raises(InputError, match="cannot resample"):
        signals.resample(sig, 400.0 * np.pi)
    with pytest.raises(InputError, match="positive"):
        signals.resample(sig, 0.0)


@settings(max_examples=40, deadline=None)
@given(
    low=st.floats(2.0, 20.0),
    width=st.floats(5.0, 150.0),
    order=st.integers(1, 6),
    where=st.floats(0.0, 1.0),
)
def test_applied_filter_has_zero_phase_and_the_butterworth_gain(low, width, order, where):
    """Property over designs and frequencies: a steady sinusoid anywhere from half the low cut-off
    to twice the high one comes out with no phase shift (1e-6 rad) and with the gain of the
    analytic zero-phase Butterworth band-pass, 1 / (1 + Omega^(2 order)) with Omega from the
    band transform of the pre-warped frequencies (module docstring of filters; 1e-6)."""
    high = min(low + width, 0.45 * RATE)
    f = np.exp(np.log(0.5 * low) + where * (np.log(min(2 * high, 0.49 * RATE)) - np.log(0.5 * low)))
    t = np.arange(int(30 * RATE)) / RATE
    out = signals.bandpass(Signal(np.sin(2 * np.pi * f * t), RATE, "az"), low, high, order=order)["az"]
    m = (t > 10.0) & (t < 20.0)
    basis = np.column_stack([np.sin(2 * np.pi * f * t[m]), np.cos(2 * np.pi * f * t[m])])
    (s_coef, c_coef), *_ = np.linalg.lstsq(basis, out[m], rcond=None)
    warp = np.tan(np.pi * np.array([f, low, high]) / RATE)
    k = (np.sqrt(2.0) - 1.0) ** (1.0 / (2 * order))
    omega = k * (warp[0] ** 2 - warp[1] * warp[2]) / (warp[0] * (warp[2] - warp[1]))
    gain = 1.0 / (1.0 + omega ** (2 * order))
    assert abs(np.arctan2(c_coef, s_coef)) < 1e-6 or gain < 1e-6
    assert np.hypot(s_coef, c_coef) == pytest.approx(gain, rel=1e-6, abs=1e-7)
