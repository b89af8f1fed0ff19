"""ISO 2631-1 clause 6 metrics against closed forms."""

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from roadload.comfort import _metrics as m
from roadload.errors import InputError

RATE = 1000.0


def _sine(amplitude, freq, duration, rate=RATE):
    t = np.arange(int(round(duration * rate))) / rate
    return amplitude * np.sin(2 * np.pi * freq * t)


def test_rms_vdv_msdv_of_sine_closed_forms():
    """Sine A sin(wt) over an integer number of periods: a_w = A/sqrt(2), VDV = A (3T/8)^(1/4)
    (int sin^4 = 3T/8), MSDV = A (T/2)^(1/2), crest factor sqrt(2). The sampled sums of sin^2 and
    sin^4 over whole periods with >= 5 samples per period equal the integrals exactly, so the
    tolerance is round-off (1e-12)."""
    a, f, T = 1.7, 5.0, 20.0  # 200 samples per period: the peak falls on a sample
    x = _sine(a, f, T)
    assert m.rms(x) == pytest.approx(a / math.sqrt(2), rel=1e-12)
    assert m.vdv(x, RATE) == pytest.approx(a * (3 * T / 8) ** 0.25, rel=1e-12)
    assert m.msdv(x, RATE) == pytest.approx(a * math.sqrt(T / 2), rel=1e-12)
    assert m.crest_factor(x) == pytest.approx(math.sqrt(2), rel=1e-9)


def test_mtvv_of_rectangular_burst_closed_forms():
    """A constant a0 for D = 2.5 s inside zeros: linear 1 s running r.m.s. peaks at a0 (the window
    sits inside the burst); exponential peaks at the burst end with a0 (1 - exp(-D/tau))^(1/2), which
    the recursion reproduces exactly at the samples (tolerance round-off)."""
    a0, D = 0.8, 2.5
    x = np.zeros(int(6 * RATE))
    x[1000:1000 + int(D * RATE)] = a0
    assert m.mtvv(x, RATE) == pytest.approx(a0, rel=1e-12)
    assert m.mtvv(x, RATE, method="exponential") == pytest.approx(a0 * math.sqrt(1 - math.exp(-D)), rel=1e-9)


def test_mtvv_of_sine_burst_closed_forms():
    """A 5 Hz sine burst of 3 s: the linear 1 s window holds 5 whole periods, so MTVV = A/sqrt(2)
    (exact for the sampled sum). Exponential: m(t) = A^2/2 [(1 - e^{-t/tau}) - Re((e^{2iwt} -
    e^{-t/tau}) / (1 + 2iw tau))] for 0 <= t <= D, maximised on a fine grid; the recursion is a
    one-sided rectangle rule of the convolution, error O(w dt / 2) ~ 1.6 % of the oscillating part
    (amplitude 1/(2 w tau) of the mean), i.e. < 0.05 % of MTVV: tolerance 0.1 %."""
    a, f, D, tau = 2.0, 5.0, 3.0, 1.0
    x = np.concatenate([np.zeros(500), _sine(a, f, D), np.zeros(2000)])
    assert m.mtvv(x, RATE) == pytest.approx(a / math.sqrt(2), rel=1e-12)
    t = np.linspace(0.0, D, 300001)
    w = 2 * np.pi * f
    osc = np.real((np.exp(2j * w * t) - np.exp(-t / tau)) / (1 + 2j * w * tau))
    exact = math.sqrt(np.max(a * a / 2 * ((1 - np.exp(-t / tau)) - osc)))
    assert m.mtvv(x, RATE, tau=tau, method="exponential") == pytest.approx(exact, rel=1e-3)


def test_basic_method_rules_flag_a_shock():
    """Clause 6.2.1 / 6.3.3: a stationary sine passes all three rules (CF = 1.41, MTVV/aw = 1,
    VDV/(aw T^1/4) = (3/2)^(1/4) = 1.107); one 40x spike on it exceeds CF 9 and VDV ratio 1.75."""
    x = _sine(1.0, 3.0, 60.0)
    check = m.basic_method_check(x, RATE)
    assert check.sufficient
    assert check.vdv_ratio == pytest.approx(1.5**0.25, rel=1e-9)
    assert check.mtvv_ratio == pytest.approx(1.0, rel=1e-6)
    y = x.copy()
    y[30000:30050] = 40.0
    flagged = m.basic_method_check(y, RATE)
    assert "crest_factor" in flagged.exceeded and "vdv_ratio" in flagged.exceeded
    assert not flagged.sufficient


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(-10, 10), min_size=5, max_size=300), st.integers(1, 20))
def test_linear_running_rms_equals_brute_force_window(values, n):
    """Invariant: the compiled moving window equals the mean square of the last n samples (zeros
    before the start), for any signal and window length. Compared as mean squares: the running sum
    leaves round-off of eps * max(x^2) after a large sample leaves the window, which the square
    root would blow up to sqrt(eps) * max|x| near zero."""
    x = np.array(values)
    out = m.running_rms(x, rate=float(n), tau=1.0) ** 2
    padded = np.concatenate([np.zeros(n - 1), x])
    brute = np.array([np.mean(padded[i:i + n] ** 2) for i in range(x.size)])
    np.testing.assert_allclose(out, brute, rtol=1e-9, atol=1e-12 * max(1.0, np.max(x * x)))


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(-10, 10), min_size=2, max_size=300))
@example([1.2776e-160] * 2)  # squares in the subnormal range: rms lost its digits before it was scaled
def test_vdv_never_below_stationary_estimate(values):
    """Invariant (Cauchy-Schwarz: mean(x^4) >= mean(x^2)^2): VDV >= a_w T^(1/4), so the 6.3.3 VDV
    ratio is >= 1 for every signal."""
    x = np.array(values)
    if m.rms(x) == 0.0:
        return
    assert m.vdv(x, 10.0) >= m.rms(x) * (x.size / 10.0) ** 0.25 * (1 - 1e-12)


def test_bad_input_named():
    with pytest.raises(InputError, match="non-finite value at sample 2"):
        m.vdv([0.0, 1.0, np.nan], 10.0)
    with pytest.raises(InputError, match="'linear' or 'exponential'"):
        m.running_rms([1.0, 2.0], 10.0, method="box")
    with pytest.raises(InputError, match="tau must be > 0"):
        m.running_rms([1.0, 2.0], 10.0, tau=0.0)
