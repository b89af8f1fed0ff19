"""Drift-free integration checked against the analytic integral of a multi-sine acceleration."""

import numpy as np
import pytest

from roadload import signals
from roadload.errors import InputError, UnitError
from roadload.signals import Signal

RATE = 400.0
# displacement amplitudes (m), frequencies off the FFT grid (Hz) and phases of a wheel-centre-like
# motion: [SuspensionLoadsMethod] reports displacements of about 0.02 m in the 4-50 Hz band
COMPONENTS = [
    (0.012, 2.3, 0.4),
    (0.006, 5.7, 1.9),
    (0.002, 11.1, -0.7),
    (0.0005, 23.4, 2.5),
    (0.0001, 41.7, 0.1),
]


def multisine(seconds=30.0, offset=0.0, drift=0.0):
    t = np.arange(int(seconds * RATE)) / RATE
    x = sum(a * np.sin(2 * np.pi * f * t + p) for a, f, p in COMPONENTS)
    v = sum(a * 2 * np.pi * f * np.cos(2 * np.pi * f * t + p) for a, f, p in COMPONENTS)
    acc = sum(-a * (2 * np.pi * f) ** 2 * np.sin(2 * np.pi * f * t + p) for a, f, p in COMPONENTS)
    acc = acc + offset + drift * t  # a sensor offset and a slow drift that must not become a parabola
    return t, Signal(acc, RATE, "wheel_center_z", "m/s^2"), x, v


def fitted_amplitudes(y, t):
    basis = [np.ones_like(t)]
    for _, f, _ in COMPONENTS:
        basis += [np.sin(2 * np.pi * f * t), np.cos(2 * np.pi * f * t)]
    coef, *_ = np.linalg.lstsq(np.column_stack(basis), y, rcond=None)
    return np.hypot(coef[1::2], coef[2::2])


@pytest.mark.parametrize("method", ["frequency", "highpass"])
def test_double_integration_recovers_each_displacement_amplitude_within_1_percent(method):
    """Issue 2 'must show': the amplitude of every sine of the displacement is recovered within
    1 % (the stated pass band: >= f_low = 1 Hz for the frequency method, >= 2 f_low for the
    high-pass one; the lowest sine is at 2.3 Hz), despite a 0.05 m/s^2 offset and a drift."""
    t, acc, x, _ = multisine(offset=0.05, drift=0.002)
    disp = signals.integrate(acc, times=2, method=method, f_low=1.0)
    assert disp.units == ("m",) and disp.names == ("wheel_center_z",)
    m = (t > 3.0) & (t < t[-1] - 3.0)
    expected = np.array([a for a, _, _ in COMPONENTS])
    np.testing.assert_allclose(fitted_amplitudes(disp["wheel_center_z"][m], t[m]), expected, rtol=0.01)
    # drift-free: no parabola left; the error is small against the 0.02 m motion everywhere inside
    assert np.abs(disp["wheel_center_z"][m] - x[m]).max() < 0.02 * np.abs(x).max()


@pytest.mark.parametrize("method", ["frequency", "highpass"])
def test_single_integration_gives_velocity(method):
    """Acceleration -> velocity: amplitudes of the analytic velocity within 1 %."""
    t, acc, _, v = multisine()
    vel = signals.integrate(acc, times=1, method=method, f_low=1.0)
    assert vel.units == ("m/s",)
    m = (t > 3.0) & (t < t[-1] - 3.0)
    expected = np.array([a * 2 * np.pi * f for a, f, _ in COMPONENTS])
    np.testing.assert_allclose(fitted_amplitudes(vel["wheel_center_z"][m], t[m]), expected, rtol=0.01)


def test_content_below_f_low_is_removed():
    """The documented low-frequency limit: a 0.2 Hz motion with f_low = 1 Hz is removed (the
    frequency method zeroes lines below f_low / 2)."""
    t = np.arange(int(60 * RATE)) / RATE
    acc = Signal(-((2 * np.pi * 0.2) ** 2) * 0.1 * np.sin(2 * np.pi * 0.2 * t), RATE, "az", "m/s^2")
    disp = signals.integrate(acc, times=2, f_low=1.0)
    m = (t > 10) & (t < 50)
    assert np.abs(disp["az"][m]).max() < 1e-3 * 0.1


def test_units_that_cannot_be_integrated_are_an_error():
    sig = Signal(np.ones(100), RATE, ("fz",), ("N",))
    with pytest.raises(UnitError, match=r"channel 'fz' in 'N' cannot be integrated"):
        signals.integrate(sig)
    vel = Signal(np.ones(100), RATE, ("vz",), ("m/s",))
    with pytest.raises(UnitError, match="cannot be integrated 2"):
        signals.integrate(vel, times=2)
    assert signals.integrate(vel, times=1).units == ("m",)
    with pytest.raises(InputError, match="times must be 1 or 2"):
        signals.integrate(vel, times=3)
    with pytest.raises(InputError, match="method"):
        signals.integrate(vel, method="euler")
    with pytest.raises(InputError, match="Nyquist"):
        signals.integrate(vel, f_low=300.0)


def test_other_channels_pass_unchanged_and_angles_integrate_to_radians():
    t, acc, _, _ = multisine(seconds=5.0)
    both = acc.merge(Signal(np.cos(t), RATE, ("pitch_acc",), ("rad/s^2",))).merge(
        Signal(np.sin(t), RATE, ("fz",), ("N",))
    )
    out = signals.integrate(both, times=2, channels=["wheel_center_z", "pitch_acc"])
    assert out.units == ("m", "rad", "N")
    np.testing.assert_array_equal(out["fz"], both["fz"])
