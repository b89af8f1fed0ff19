"""ISO 2631-5 spinal dose: spine models, peaks, sixth-power doses, S_ed, R factor, 2018 Annex C."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import signal as sps

from roadload.comfort import _spinal as sp
from roadload.comfort import _spine_models as sm
from roadload.errors import InputError
from roadload.signals import Signal

# ISO 2631-5:2018 Annex D, Table D.1: digital realisation of the Formula 1 transfer function at
# 256 Hz, as transcribed in jmrplens/phonometry tests/reference_data/vibration.py
# (ISO2631_5_ANNEX_D_B / _A). An independent route to the same spine response.
ANNEX_D_RATE = 256.0
ANNEX_D_B = [-0.000005710, 0.000020010, 0.001373900, 0.014541920, 0.025152310, -0.014242050,
             -0.044262840, -0.008888510, 0.017715720, 0.010216420, 0.002030740, 0.000055980]
ANNEX_D_A = [1.000000000, -3.323217600, 4.256126150, -1.980417270, -1.488735470, 3.329511290,
             -2.949072140, 1.653403410, -0.635677800, 0.167519420, -0.028076980, 0.002348730]


def test_horizontal_model_is_the_published_160_hz_filter():
    """projectchrono/chrono src/chrono/utils/ChFilters.cpp (ChISO2631_5_Wxy) prints the 2004 x/y
    model as b = 0.0192752, 0.00433451, -0.0167763; a = 1, -1.957115, 0.963949 at 160 Hz. The
    first-order-hold discretisation of the SDOF transmissibility with fn = 2.125 Hz, zeta = 0.22
    reproduces every printed digit (tolerance: half a unit of the last printed digit)."""
    b, a = sm.horizontal_coefficients(160.0)
    assert np.all(np.abs(b - [0.0192752, 0.00433451, -0.0167763]) <= [5e-8, 5e-9, 5e-8])
    np.testing.assert_allclose(a, [1.0, -1.957115, 0.963949], atol=5e-7)
    # and the printed poles are those of fn = 2.125 Hz, zeta = 0.22 (to the 6-digit print)
    pole = np.roots([1.0, -1.957115, 0.963949])[0]
    s = np.log(pole) * 160.0
    assert abs(s) / (2 * np.pi) == pytest.approx(2.125, rel=1e-4)
    assert -s.real / abs(s) == pytest.approx(0.22, rel=1e-3)


def test_horizontal_response_to_a_ramp_and_hold_shock_is_the_closed_form():
    """Seat acceleration ramping to a0 = 10 m/s^2 over Tr = 0.05 s, then held. For the base-excited
    oscillator H(s) = (2 zeta wn s + wn^2)/(s^2 + 2 zeta wn s + wn^2) the unit-ramp response is
    g(t) = t - exp(-zeta wn t) sin(wd t)/wd, so y(t) = a0/Tr (g(t) - g(t - Tr) [t > Tr]).
    First-order hold is exact for piecewise-linear input with knots on the samples: 1e-9."""
    rate, a0, tr = 160.0, 10.0, 0.05
    t = np.arange(int(3 * rate)) / rate
    ramp = np.clip(t / tr, 0.0, 1.0) * a0
    y, out_rate = sm.horizontal_response(ramp, rate, resample=False)
    wn, zeta = 2 * np.pi * sm.HORIZONTAL_FN, sm.HORIZONTAL_ZETA
    wd = wn * np.sqrt(1 - zeta**2)

    def g(tt):
        tt = np.maximum(tt, 0.0)
        return tt - np.exp(-zeta * wn * tt) * np.sin(wd * tt) / wd

    expected = a0 / tr * (g(t) - g(t - tr))
    assert out_rate == rate
    np.testing.assert_allclose(y, expected, atol=1e-9)
    # its dose: a single positive half cycle overshooting a0, then the decaying ring-down
    peaks = sp.response_peaks(y, positive_only=False)
    assert peaks[0] == pytest.approx(expected.max(), rel=1e-12)
    assert sp.acceleration_dose(peaks) == pytest.approx(
        np.sum(sp.response_peaks(expected, positive_only=False) ** 6) ** (1 / 6), rel=1e-9)


def test_resampling_keeps_the_horizontal_response():
    """A 1 kHz record goes through the polyphase resampler to 160 Hz: the response peak of a
    0.2 s half-sine shock (content < 10 Hz, far below the 80 Hz cut) equals the one computed at
    1 kHz directly (oscillator discretised there) within 1 %: the resampler's passband ripple
    and the peak falling between 160 Hz samples (6.25 ms against a 0.47 s period) stay below it."""
    rate = 1000.0
    t = np.arange(int(4 * rate)) / rate
    x = np.where((t > 1) & (t < 1.2), 15 * np.sin(np.pi * (t - 1) / 0.2), 0.0)
    y160, r160 = sm.horizontal_response(x, rate)
    y1k, _ = sm.horizontal_response(x, rate, resample=False)
    assert r160 == 160.0
    assert y160.max() == pytest.approx(y1k.max(), rel=0.01)


def test_vertical_transfer_2018_matches_annex_d_digital_filter():
    """ISO 2631-5:2018 clause 5.2 admits a digital realisation within +-0.04 of |H| up to 40 Hz and
    +-0.08 up to 80 Hz; its Annex D filter (Table D.1, 256 Hz) must meet that against Formula 1,
    which checks our Formula 1 coefficients against a second, independent set of numbers. H(0) = 1."""
    f = np.linspace(0.0, 80.0, 321)
    _, hd = sps.freqz(ANNEX_D_B, ANNEX_D_A, worN=f, fs=ANNEX_D_RATE)
    ha = sm.transfer_2018(f)
    err = np.abs(np.abs(hd) - np.abs(ha))
    assert np.max(err[f <= 40.0]) < 0.04
    assert np.max(err) < 0.08
    assert sm.transfer_2018(0.0) == pytest.approx(1.0)


def test_vertical_response_2018_in_time_equals_annex_d_filtering():
    """The Formula 2 response (frequency domain) and the Annex D recursive filter applied in time
    to a 0.1 s, 20 m/s^2 half-sine at 256 Hz give the same response peak within 4 % (the
    clause 5.2 magnitude tolerance of 0.04 relative to the unit gain where the shock's energy lies)."""
    rate = ANNEX_D_RATE
    t = np.arange(int(3 * rate)) / rate
    x = np.where((t > 1) & (t < 1.1), 20 * np.sin(np.pi * (t - 1) / 0.1), 0.0)
    y = sm.vertical_response_2018(x, rate)
    yd = sps.lfilter(ANNEX_D_B, ANNEX_D_A, x)
    assert y.max() == pytest.approx(yd.max(), rel=0.04)


def test_vertical_network_rests_near_zero_and_follows_a_slow_push():
    """Consistency of the transcribed 2004 network (no published outputs were found): with no input
    its output settles at a fixed point within 0.03 m/s^2 of zero (computed: -0.022; the start-up
    transient stays within 0.05, computed 0.034), and a steady 10 m/s^2 push
    comes through with gain 0.95 (a spine follows its seat at 0 Hz; 10 % allowed, the network is
    a fitted approximation, not a linear model with an exact unit DC gain)."""
    rest, _ = sm.vertical_response_rnn(np.zeros(1600), 160.0)
    assert abs(rest[-1]) < 0.03
    assert np.max(np.abs(rest)) < 0.05
    push, _ = sm.vertical_response_rnn(np.full(1600, 10.0), 160.0)
    assert push[-1] == pytest.approx(10.0, rel=0.10)


@pytest.mark.parametrize("amplitude, width", [(10.0, 0.1), (20.0, 0.2), (40.0, 0.2)])
def test_vertical_network_and_2018_model_agree_roughly(amplitude, width):
    """Plausibility across editions: the 2004 network and the 2018 linear model are different fits
    of the same seat-to-lumbar path. For half-sine shocks of 10-40 m/s^2 and 0.1-0.2 s their peak
    responses agree within a factor 1.25 (computed 0.84, 0.92, 1.02 for the three cases); a mistyped weight or a shifted
    recurrence index moves the network far outside that."""
    rate = 160.0
    t = np.arange(int(3 * rate)) / rate
    x = np.where((t > 1) & (t < 1 + width), amplitude * np.sin(np.pi * (t - 1) / width), 0.0)
    net, _ = sm.vertical_response_rnn(x, rate)
    lin = sm.vertical_response_2018(x, rate)
    assert 1 / 1.25 < net.max() / lin.max() < 1.25


def test_half_cycle_peaks():
    """Peaks between zero crossings: x/y keep each half cycle's largest magnitude, z only the
    positive (compressive) ones; exact zeros split nothing."""
    x = np.array([0.0, 1.0, 3.0, 2.0, -1.0, -4.0, 0.0, -2.0, 5.0, 0.0, 0.0, 1.5])
    np.testing.assert_array_equal(sp.response_peaks(x, positive_only=False), [3.0, 4.0, 5.0])
    np.testing.assert_array_equal(sp.response_peaks(x, positive_only=True), [3.0, 5.0])
    np.testing.assert_array_equal(sp.response_peaks(np.array([-1.0, 2.0, -3.0]), positive_only=True), [2.0])


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(0.1, 200.0), min_size=1, max_size=30), st.floats(0.01, 100.0))
def test_sixth_power_dose(peaks, scale):
    """D = (sum A^6)^(1/6): n equal peaks give A n^(1/6); D scales with the peaks; it lies between
    the largest peak and n^(1/6) times it."""
    p = np.array(peaks)
    d = sp.acceleration_dose(p)
    assert sp.acceleration_dose(np.full(len(p), p[0])) == pytest.approx(p[0] * len(p) ** (1 / 6), rel=1e-12)
    assert sp.acceleration_dose(scale * p) == pytest.approx(scale * d, rel=1e-12)
    assert p.max() * (1 - 1e-12) <= d <= p.max() * len(p) ** (1 / 6) * (1 + 1e-12)


def test_daily_dose_and_sed_closed_forms():
    """D_d = D (t_d/t_m)^(1/6); S_ed = (sum (m_k D_kd)^6)^(1/6) with m = 0.015, 0.035, 0.032 MPa per
    m/s^2 (ISO 2631-5:2004 as in projectchrono/chrono ChFilters.h); one axis: S_ed = m_k D_kd."""
    assert sp.daily_dose(10.0, 60.0, 60.0 * 64) == pytest.approx(20.0)
    assert sp.equivalent_static_stress({"z": 10.0}) == pytest.approx(0.32)
    d = {"x": 20.0, "y": 10.0, "z": 15.0}
    expected = ((0.015 * 20) ** 6 + (0.035 * 10) ** 6 + (0.032 * 15) ** 6) ** (1 / 6)
    assert sp.equivalent_static_stress(d) == pytest.approx(expected, rel=1e-12)


def test_r_factor_2004_single_year_closed_form():
    """One exposure year: R = S_ed N^(1/6) / (6.75 - 0.066 (b + 1) - 0.25); two equal-strength
    years would be 2^(1/6) of one, and later years weigh more as the spine weakens."""
    r1 = sp.r_factor_2004(0.5, days_per_year=240, years=1, start_age=20)
    assert r1 == pytest.approx(0.5 * 240 ** (1 / 6) / (6.75 - 0.066 * 21 - 0.25), rel=1e-12)
    r2 = sp.r_factor_2004(0.5, days_per_year=240, years=2, start_age=20)
    assert r1 * 2 ** (1 / 6) < r2


def test_annex_c_2018_worked_example():
    """ISO 2631-5:2018 Annex C example (as transcribed in jmrplens/phonometry tests/reference_data/
    vibration.py): five 40 m/s^2 response peaks per day give D_zd = 1.07 (5 * 40^6)^(1/6) = 55.97;
    82 kg male, from age 20 for 20 years at 120 days/year: R = 1.22, P = 0.37 (printed to two
    decimals: tolerance 0.005). NOTE 5, 64 kg female: S_d = 1.40 MPa; the printed R = 0.97 is
    0.008 above the exact 0.962 of the same formulae (phonometry notes the same): tolerance 0.01."""
    dzd = sp.DOSE_FACTOR_2018 * sp.acceleration_dose(np.full(5, 40.0))
    assert dzd == pytest.approx(55.97, abs=0.005)
    male = sp.vertical_risk_2018(dzd, days_per_year=120, years=20, start_age=20)
    assert male.r == pytest.approx(1.22, abs=0.005)
    assert male.probability == pytest.approx(0.37, abs=0.005)
    female = sp.vertical_risk_2018(dzd, days_per_year=120, years=20, start_age=20, sex="female")
    assert female.compressive_stress == pytest.approx(1.40, abs=0.005)
    assert female.r == pytest.approx(0.97, abs=0.01)


def _shock_record(rate=400.0, duration=12.0, shocks=((2.0, 25.0), (6.0, -15.0), (9.0, 30.0))):
    t = np.arange(int(duration * rate)) / rate
    x = np.zeros_like(t)
    for t0, amp in shocks:
        x += np.where((t >= t0) & (t < t0 + 0.1), amp * np.sin(np.pi * (t - t0) / 0.1), 0.0)
    return x


def test_repeating_a_record_keeps_the_daily_dose():
    """The sixth-power dose adds over time: a record of separated shocks repeated 3 times has
    D_k = 3^(1/6) D_k of one copy (each copy's shocks ring down in the quiet gaps), and the daily
    dose for the same daily exposure is unchanged (D^6 and t_m both triple). 0.5 %: the rest
    offset of the network (-0.02 m/s^2) and the resampler's edge transients at the copy joins."""
    x = _shock_record()
    one = Signal(np.column_stack([x, 0.5 * x, x]), 400.0, ("ax", "ay", "az"), ("m/s^2",) * 3)
    three = one.with_data(np.tile(one.data, (3, 1)))
    axes = {"x": "ax", "y": "ay", "z": "az"}
    d1 = sp.spinal_dose(one, axes, exposure_time=3600.0, remove_mean=False)
    d3 = sp.spinal_dose(three, axes, exposure_time=3600.0, remove_mean=False)
    for k in axes:
        assert d3.dose[k] == pytest.approx(3 ** (1 / 6) * d1.dose[k], rel=5e-3)
        assert d3.daily_dose[k] == pytest.approx(d1.daily_dose[k], rel=5e-3)
        assert d3.peaks[k] >= 3 * d1.peaks[k] - 2
    assert d3.sed == pytest.approx(d1.sed, rel=5e-3)
    assert d1.sed == pytest.approx(sp.equivalent_static_stress(d1.daily_dose), rel=1e-12)
    # doubling the daily exposure raises every daily dose by 2^(1/6)
    d1b = sp.spinal_dose(one, axes, exposure_time=7200.0, remove_mean=False)
    assert d1b.sed == pytest.approx(2 ** (1 / 6) * d1.sed, rel=1e-12)


def test_spinal_dose_bad_input_names_the_problem():
    sig = Signal(np.zeros((100, 2)), 400.0, ("az", "zs"), ("m/s^2", "m"))
    with pytest.raises(InputError, match="axes from x, y, z"):
        sp.spinal_dose(sig, {"rx": "az"})
    with pytest.raises(InputError, match="channel 'aq' \\(axis z\\) is not in the signal"):
        sp.spinal_dose(sig, {"z": "aq"})
    with pytest.raises(InputError, match="is in 'm'; needs m/s\\^2"):
        sp.spinal_dose(sig, {"z": "zs"})
    with pytest.raises(InputError, match="whole number"):
        sp.r_factor_2004(0.5, 240, 0, 20)
    with pytest.raises(InputError, match="'male' or 'female'"):
        sp.vertical_risk_2018(50.0, 120, 20, 20, sex="x")
    with pytest.raises(InputError, match="not valid that far"):
        sp.r_factor_2004(0.5, 240, 200, 20)
    assert math.isfinite(sp.spinal_dose(sig, {"z": "az"}).sed)
