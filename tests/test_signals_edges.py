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
