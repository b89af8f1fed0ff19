"""Edge zones of the conditioning (roadload.signals.edge_zone, settling_time).

References: the impulse response of a first-order recursive section, h[n] = a^n, whose tail from n on
is a geometric series (a^n / (1 - a) of a total 1 / (1 - a)); and, for the zero-phase band-pass, the
steady-state output of the same samples inside a record three times as long.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal as sps

from roadload import signals
from roadload.errors import InputError


@pytest.mark.parametrize("a", [0.5, 0.9, 0.99])
def test_settling_of_a_first_order_section_is_the_geometric_tail(a):
    """sum_{k >= n} a^k <= tol sum_k a^k  <=>  a^n <= tol: n = ceil(ln tol / ln a), exactly."""
    sos = np.array([[1.0, 0.0, 0.0, 1.0, -a, 0.0]])
    rate = 100.0
    expected = math.ceil(math.log(0.01) / math.log(a) - 1e-12)
    assert signals.settling_time(sos, rate, tolerance=0.01) * rate == pytest.approx(expected, abs=1e-9)


def test_edges_of_integration_add_one_high_pass_each():
    rate = 400.0
    band = signals.design_sos("bandpass", (4.0, 50.0), rate, 4)
    high = signals.settling_time(signals.design_sos("highpass", 1.0, rate, 4), rate)
    assert signals.edge_zone(rate, band, f_low=1.0, times=2) == pytest.approx(
        signals.settling_time(band, rate) + 2 * high, abs=1e-12)
    with pytest.raises(InputError, match="f_low"):
        signals.edge_zone(rate, band, times=1)


@pytest.mark.parametrize("seed", range(8))
def test_band_pass_is_trusted_outside_its_edge_zone(seed):
    """White noise, 10 s at 400 Hz, band-passed 4-50 Hz alone and as the middle of a 30 s record (the
    steady-state truth). Inside the trusted zone the difference stays under 5 % of the truth's r.m.s.:
    the tail rule bounds it by 1 % of sum |h| times the padding's mismatch, which for Gaussian samples
    reaches a few standard deviations (0.8-4 % seen over these seeds); in the first and last 50 ms it is
    of the order of the signal itself (over 30 %)."""
    rate, n = 400.0, 4000
    sos = signals.design_sos("bandpass", (4.0, 50.0), rate, 4)
    x = np.random.default_rng(seed).standard_normal(3 * n)
    truth = sps.sosfiltfilt(sos, x)[n:2 * n]
    alone = sps.sosfiltfilt(sos, x[n:2 * n])
    error = np.abs(alone - truth) / truth.std()
    zone = int(round(signals.edge_zone(rate, sos) * rate))
    assert error[zone:-zone].max() < 0.05
    assert error[:20].max() > 0.3 and error[-20:].max() > 0.3


def _multisine(seed: int, spectrum: str, rate: float, n: int):
    """12 tones, log-uniform in 5-45 Hz, random phases: acceleration and its exact double integral."""
    rng = np.random.default_rng(seed)
    f = np.exp(rng.uniform(np.log(5.0), np.log(45.0), 12))
    phase = rng.uniform(0.0, 2 * np.pi, 12)
    amplitude = (2 * np.pi * f) ** 2 if spectrum == "equal displacement" else np.ones(12)
    t = np.arange(n) / rate
    return f, phase, amplitude, t, (amplitude * np.sin(2 * np.pi * f * t[:, None] + phase)).sum(axis=1)


@pytest.mark.parametrize("method", ["frequency", "highpass"])
@pytest.mark.parametrize("spectrum", ["equal displacement", "equal acceleration"])
def test_double_integration_of_a_multisine_is_within_5_percent_outside_the_zone(method, spectrum):
    """The calibration check on a case independent of the Belgian-block record it was first measured on.

    The exact answer: each tone a_k sin(w_k t + p_k) integrates twice to -a_k / w_k^2 sin(w_k t + p_k),
    times the zero-phase band-pass's gain |H(f_k)|^2 (and, for the highpass method, the two high-passes'
    |H_hp(f_k)|^4; the frequency method keeps f >= f_low whole). 20 s at 400 Hz, 8 seeds. Outside the
    zone (1.31 s) the error stays under signals._edges.ERROR_FRACTION (5 %) of the truth's standard
    deviation (measured worst 3.8 %, the frequency method with equal displacements); and for content near
    the band's lower edge the zone is not much longer than needed: the last 5 % crossing lies in its outer
    fifth (measured 1.25 s of 1.31 s)."""
    from roadload.signals import Signal
    from roadload.signals._edges import ERROR_FRACTION

    rate, n = 400.0, 8000
    band = signals.design_sos("bandpass", (4.0, 50.0), rate, 4)
    zone = signals.edge_zone(rate, band, f_low=4.0, times=2)
    assert zone == pytest.approx(1.31)
    k = int(round(zone * rate))
    outside, crossing = 0.0, 0.0
    for seed in range(8):
        f, phase, amplitude, t, acc = _multisine(seed, spectrum, rate, n)
        gain = np.abs(sps.sosfreqz(band, worN=f, fs=rate)[1]) ** 2
        if method == "highpass":
            gain = gain * np.abs(sps.sosfreqz(signals.design_sos("highpass", 4.0, rate, 4), worN=f, fs=rate)[1]) ** 4
        truth = -(amplitude * gain / (2 * np.pi * f) ** 2 * np.sin(2 * np.pi * f * t[:, None] + phase)).sum(axis=1)
        sig = Signal(acc, rate, ("a",), ("m/s^2",))
        disp = signals.integrate(signals.bandpass(sig, 4.0, 50.0, order=4), times=2, f_low=4.0, method=method)
        error = np.abs(disp.data[:, 0] - truth) / truth.std()
        outside = max(outside, error[k:n - k].max())
        bad = np.nonzero(error > ERROR_FRACTION)[0]
        crossing = max(crossing, bad[bad < n // 2].max(initial=-1) + 1, n - bad[bad >= n // 2].min(initial=n))
    assert outside < ERROR_FRACTION
    if spectrum == "equal displacement" and method == "frequency":
        assert crossing > 0.8 * k


@pytest.mark.slow
def test_belgian_block_end_artefact_is_under_5_percent_outside_the_zone():
    """The calibration check on the Belgian-block generator (examples/data/make_belgian_block_example.py) with two
    seeds other than the bundled record's: 26 s simulated, the middle 20 s conditioned alone (4-50 Hz order 4,
    double integration from 4 Hz, the job's default frequency method) against the same samples conditioned
    inside the 26 s record (3 s from its ends, past its own zones: the steady-state answer). Outside the zone
    (1.31 s) the end artefact stays under 5 % of the displacement's standard deviation on every axis (measured
    worst over five seeds: the last crossing 1.18 s from an end)."""
    import sys
    from pathlib import Path

    from roadload.signals import Signal
    from roadload.signals._edges import ERROR_FRACTION

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples" / "data"))
    try:
        import make_belgian_block_example as generator
    finally:
        sys.path.pop(0)
    rate = generator.RATE
    zone = int(round(signals.edge_zone(rate, signals.design_sos("bandpass", (4.0, 50.0), rate, 4), 4.0, 2) * rate))

    def condition(acc):
        sig = Signal(acc, rate, ("x", "y", "z"), ("m/s^2",) * 3)
        return signals.integrate(signals.bandpass(sig, 4.0, 50.0, order=4), times=2, f_low=4.0).data

    for seed in (1, 2):
        _, acc, _ = generator.synthesise(seed=generator.SEED + seed, duration=26.0)
        a, b = int(3 * rate), int(23 * rate)
        steady = condition(acc)[a:b]
        alone = condition(acc[a:b])
        artefact = np.abs(alone - steady) / steady.std(axis=0)
        assert artefact[zone:-zone].max() < ERROR_FRACTION, seed
        assert artefact[:zone].max() > 10 * ERROR_FRACTION  # the start is what the zone is for
