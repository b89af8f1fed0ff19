"""Road-load ratios (Kaka, eq. 10-12, 18), DLC, jerk and the ride diagram against closed forms."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roadload.comfort import _road_load as rl
from roadload.comfort import _transients as tr
from roadload.errors import InputError
from roadload.signals import Signal


def test_road_load_ratio_reproduces_kaka_eq_18():
    """[Kaka] eq. (18): F_Dv / A_v = 177853 N/m^2 against sigma_o = 1e7 Pa gives k_dvt = 0.0178.
    (The paper's 177853 N/m^2 is not 5660 N / (0.145 x 0.215 m^2) = 181556 N/m^2: its own rounding;
    the equation, not that number, is checked, with the ratio to the printed 3 digits.)"""
    assert rl.road_load_ratio(177853.0, 1.0, 1e7) == pytest.approx(0.0178, abs=5e-5)
    area = 0.145 * 0.215
    assert rl.road_load_ratio(5660.0, area, 1e7) == pytest.approx(5660.0 / area / 1e7, rel=1e-15)
    assert rl.contact_stress(5660.0, 0.145, 0.215) == pytest.approx(181556.0, rel=1e-5)


def test_dynamic_load_coefficient_of_sinusoidal_wheel_load():
    """F = F0 + A sin(wt) over whole periods: DLC = (A / sqrt(2)) / F0 exactly (sampled sums of
    sin^2 over whole periods are exact)."""
    t = np.arange(10000) / 1000.0
    force = 4000.0 + 600.0 * np.sin(2 * np.pi * 12.0 * t)
    sig = Signal(force, 1000.0, ("tyre_force_z",), ("N",))
    assert rl.dynamic_load_coefficient(sig) == pytest.approx(600.0 / math.sqrt(2) / 4000.0, rel=1e-9)
    assert rl.dynamic_load_coefficient(force, static_load=5000.0) == pytest.approx(
        600.0 / math.sqrt(2) / 5000.0, rel=1e-9)
    with pytest.raises(InputError, match="must be in N"):
        rl.dynamic_load_coefficient(Signal(force, 1000.0, ("f",), ("m",)))


def test_jerk_of_sine():
    """d/dt A sin(wt) = A w cos(wt); central differences err by (w dt)^2 / 6 relative (3e-5 here)."""
    rate, a, f = 1000.0, 2.0, 4.0
    t = np.arange(4000) / rate
    w = 2 * np.pi * f
    j = tr.jerk(a * np.sin(w * t), rate)
    np.testing.assert_allclose(j[1:-1], a * w * np.cos(w * t[1:-1]), atol=a * w * (w / rate) ** 2 / 6 * 1.01)


def test_ride_diagram_of_sine_and_of_a_shock():
    """A sine (r.m.s. A/sqrt(2)) has half-period segments swinging 2A = 2.83 r.m.s.: all stationary
    with factor 3, all transient with factor 2.5 (but the record's first and last quarter periods,
    which swing A). A 9 s sine of 0.1 then one 1 s cosine bump of 2 m/s^2: with the thesis's factor 1
    the bump's rise and fall are the only transient segments, with the bump's energy."""
    rate = 500.0
    t = np.arange(int(20 * rate)) / rate
    x = np.sin(2 * np.pi * 2.0 * t)
    assert tr.ride_diagram(x, rate, factor=3.0).transient == 0.0
    interior = tr.ride_diagram(x, rate, factor=2.5).is_transient
    assert interior[1:-1].all() and not interior[0] and not interior[-1]  # edge quarter periods swing A
    sine_part = np.where(t < 9.0, 0.1 * np.sin(2 * np.pi * 2.0 * t), 0.0)
    bump = np.where((t >= 10.0) & (t < 11.0), 1.0 - np.cos(2 * np.pi * (t - 10.0)), 0.0)
    rd = tr.ride_diagram(sine_part + bump, rate)
    # record r.m.s. 0.278: the sine's half periods swing 0.2 (stationary), the bump's rise and fall
    # 2.0 (transient). The sine's last rising quarter runs on through the zeros into the bump's rise
    # (no sign flip), so it joins that segment: 0.1^2 T/8 = 0.000625 m^2/s^3, 0.04 % of the bump's
    # int (1 - cos)^2 dt = 1.5 m^2/s^3.
    assert rd.transient == pytest.approx((1.5 + 0.000625) / 20.0, rel=1e-4)
    assert rd.stationary == pytest.approx((0.01 / 2 * 9.0 - 0.000625) / 20.0, rel=1e-3)
    assert int(np.sum(rd.is_transient)) == 2


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(-5, 5), min_size=3, max_size=200), st.floats(0.1, 5.0))
def test_ride_diagram_parts_add_to_mean_square(values, factor):
    """Invariant: transient + stationary = mean square of the record, for any record and factor."""
    x = np.array(values)
    rd = tr.ride_diagram(x, 10.0, factor)
    assert rd.transient + rd.stationary == pytest.approx(np.mean(x * x), rel=1e-9, abs=1e-12)
