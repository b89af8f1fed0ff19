"""Discrete events, Belgian block, tyre enveloping, profile -> time, and the Profile container.

Checks are against geometry (areas and circle equations of the shapes), the discrete
moving-average frequency response, exact delays, and the statistics of the block heights.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roadload import road
from roadload.errors import InputError

DX = 1e-3


def area(z):
    return float(np.sum(z[1:] + z[:-1]) * DX / 2.0)  # trapezoid rule


def test_half_sine_area_and_peak():
    """Area of h sin(pi u) over a length L is 2 h L / pi; the crest is h at mid-length.
    Tolerance 1e-6 relative: trapezoid rule with 1 mm steps over 0.5 m (error ~ (pi dx/L)^2/12)."""
    prof = road.flat(2.0, DX)
    z = road.half_sine(prof.x, start=0.5, length=0.5, height=0.04)
    assert area(z) == pytest.approx(2 * 0.04 * 0.5 / np.pi, rel=1e-5)
    assert z.max() == pytest.approx(0.04, rel=1e-9)
    assert prof.x[np.argmax(z)] == pytest.approx(0.75, abs=DX)


def test_trapezoid_and_flat_top_hump_areas():
    """Trapezoid area h (top + (up + down) / 2), exact for linear pieces on the grid."""
    x = road.flat(5.0, DX).x
    z = road.trapezoid(x, start=1.0, ramp_up=0.3, top=1.2, ramp_down=0.5, height=0.08)
    assert area(z) == pytest.approx(0.08 * (1.2 + 0.4), rel=1e-9)
    hump = road.speed_hump(x, start=1.0, length=3.0, height=0.075, shape="flat_top", plateau=2.0)
    assert area(hump) == pytest.approx(0.075 * (2.0 + 0.5), rel=1e-9)


def test_circular_hump_lies_on_its_circle():
    """Round-top hump of chord c and rise h: every point on the circle of radius
    R = (c^2/4 + h^2) / (2 h), and the area is the circular segment's
    R^2 acos((R - h)/R) - (R - h) sqrt(2 R h - h^2)."""
    c, h = 3.7, 0.1
    x = road.flat(6.0, DX).x
    z = road.speed_hump(x, start=1.0, length=c, height=h, shape="circular")
    radius = (c**2 / 4 + h**2) / (2 * h)
    inside = z > 0
    np.testing.assert_allclose((x[inside] - (1.0 + c / 2)) ** 2 + (z[inside] + radius - h) ** 2, radius**2,
                               rtol=1e-12)
    segment = radius**2 * np.arccos((radius - h) / radius) - (radius - h) * np.sqrt(2 * radius * h - h**2)
    assert area(z) == pytest.approx(segment, rel=1e-5)
    assert z.max() == pytest.approx(h, rel=1e-6)


def test_pothole_cleat_step():
    x = road.flat(3.0, DX).x
    hole = road.pothole(x, start=1.0, length=0.4, depth=0.05)
    assert hole.min() == -0.05 and np.count_nonzero(hole) == pytest.approx(400, abs=1)
    rounded = road.pothole(x, start=1.0, length=0.4, depth=0.05, shape="rounded")
    assert area(rounded) == pytest.approx(-2 * 0.05 * 0.4 / np.pi, rel=1e-5)
    bar = road.cleat(x, start=1.0, width=0.02, height=0.01)
    assert np.count_nonzero(bar) == pytest.approx(20, abs=1) and bar.max() == 0.01
    tri = road.cleat(x, start=1.0, width=0.1, height=0.02, shape="triangular")
    assert area(tri) == pytest.approx(0.5 * 0.1 * 0.02, rel=1e-9)
    up = road.step(x, position=1.5, height=0.03)
    assert up[x < 1.5].max() == 0 and up[x >= 1.5].min() == 0.03
    ramped = road.step(x, position=1.5, height=-0.03, ramp=0.5)
    assert ramped[-1] == -0.03 and ramped[np.searchsorted(x, 1.75)] == pytest.approx(-0.015, abs=1e-4)


def test_events_compose_on_a_profile():
    prof = road.flat(20.0, 0.01, two_tracks=True)
    prof = prof.add(road.half_sine(prof.x, 5.0, 0.5, 0.05), track="left")
    prof = prof.add(road.pothole(prof.x, 10.0, 0.3, 0.04))
    assert prof.z_left.max() == pytest.approx(0.05, abs=1e-6) and prof.z_right.max() == 0.0
    assert prof.z_left.min() == -0.04 and prof.z_right.min() == -0.04


def test_belgian_block_geometry_and_statistics():
    """Joints every block_length + gap; joint bottoms at -gap_depth; block-top heights scatter
    with the asked standard deviation: the sample s of N = 2000 blocks lies within 4 sigma of it,
    sigma = s / sqrt(2 (N - 1)) (chi distribution); left/right block heights independent
    (|r| < 4 / sqrt(N))."""
    prof = road.belgian_block(length=340.0, dx=0.005, seed=3, block_length=0.15, gap=0.02,
                              height_std=0.008, gap_depth=0.015, two_tracks=True)
    z = prof.z_left
    in_gap = z == -0.015
    starts = np.flatnonzero(np.diff(in_gap.astype(int)) == -1) + 1  # first sample of each block
    np.testing.assert_allclose(np.diff(prof.x[starts]), 0.17, atol=prof.dx)
    tops = z[starts + 5]
    assert tops.size == pytest.approx(2000, abs=2)
    assert np.std(tops, ddof=1) == pytest.approx(0.008, abs=4 * 0.008 / np.sqrt(2 * tops.size))
    right_tops = prof.z_right[starts + 5]
    assert abs(np.corrcoef(tops, right_tops)[0, 1]) < 4 / np.sqrt(tops.size)
    assert np.array_equal(prof.z_right == -0.015, in_gap)  # courses run across the road


def test_belgian_block_crown_and_scatter():
    prof = road.belgian_block(10.0, 0.001, seed=1, height_std=0.0, crown=0.004, gap_depth=0.0, gap=0.0)
    assert prof.z_left.max() == pytest.approx(0.004, abs=1e-6)
    scattered = road.belgian_block(50.0, 0.005, seed=2, length_std=0.02)
    repeated = road.belgian_block(50.0, 0.005, seed=2, length_std=0.02)
    assert np.array_equal(scattered.z_left, repeated.z_left)
    with pytest.raises(InputError, match="block_length"):
        road.belgian_block(10.0, 0.1, seed=1, block_length=0.15)


@pytest.mark.parametrize("wavelength", [0.5, 1.0, 3.0])
def test_envelope_attenuates_a_sine_as_a_moving_average(wavelength):
    """A k-sample moving average scales a sampled sine by sin(pi k dx / L) / (k sin(pi dx / L))
    (away from the ends, to rounding)."""
    dx, contact = 0.01, 0.2
    prof = road.Profile.from_heights(np.sin(2 * np.pi * 0.01 * np.arange(2001) / wavelength), dx)
    smooth = road.envelope(prof, contact)
    k = 21
    gain = np.sin(np.pi * k * dx / wavelength) / (k * np.sin(np.pi * dx / wavelength))
    np.testing.assert_allclose(smooth.z_left[100:-100], gain * prof.z_left[100:-100], atol=1e-12)


def test_envelope_turns_a_step_into_a_ramp_over_the_contact_length():
    prof = road.flat(2.0, 0.01)
    prof = prof.add(road.step(prof.x, 1.0, 0.02))
    smooth = road.envelope(prof, 0.2).z_left
    rising = np.flatnonzero((smooth > 0) & (smooth < 0.02))
    assert rising.size == 20  # k = 21 samples: 20 intermediate values
    assert np.all(np.diff(smooth[rising]) > 0)


def test_to_time_samples_a_sine_at_the_travel_frequency():
    """At speed V a profile sine of wavelength L becomes sin(2 pi V t / L); linear
    interpolation of a 1 mm profile errs by < (pi dx / L)^2 / 2 ~ 5e-5 of the amplitude."""
    dx, wavelength, speed, rate = 0.001, 0.5, 10.0, 1000.0
    prof = road.Profile.from_heights(0.01 * np.sin(2 * np.pi * dx * np.arange(20001) / wavelength), dx)
    sig = road.to_time(prof, speed=speed, rate=rate)
    assert sig.names == ("road_z",) and sig.units == ("m",) and sig.rate == rate
    t = sig.time
    np.testing.assert_allclose(sig["road_z"], 0.01 * np.sin(2 * np.pi * speed * t / wavelength), atol=1e-6)
    assert t[-1] == pytest.approx(prof.length / speed)


def test_to_time_rear_is_the_front_delayed_by_wheelbase_over_speed():
    """wheelbase / speed = 2.7 / 13.5 = 0.2 s = 100 samples at 500 Hz: an exact shift."""
    prof = road.iso8608("C", length=100.0, dx=0.05, seed=1)
    sig = road.to_time(prof, speed=13.5, rate=500.0, wheelbase=2.7)
    front, rear = sig["road_z"], sig["road_z_rear"]
    np.testing.assert_allclose(rear[100:], front[:-100], atol=1e-12)
    assert np.all(rear[:100] == prof.z_left[0])
    travel_time = (100.0 + 2.7) / 13.5  # until the rear wheel reaches the end
    assert sig.time[-1] <= travel_time < sig.time[-1] + 1 / 500.0


def test_to_time_two_tracks():
    prof = road.iso8608("C", length=50.0, dx=0.05, seed=2, track_width=1.5)
    sig = road.to_time(prof, speed=20.0, rate=400.0, wheelbase=2.5, track="both")
    assert sig.names == ("road_z_left", "road_z_rear_left", "road_z_right", "road_z_rear_right")
    right = road.to_time(prof, speed=20.0, rate=400.0, track="right")
    np.testing.assert_array_equal(right["road_z"], sig["road_z_right"][: right.n_samples])
    with pytest.raises(InputError, match="two-track"):
        road.to_time(road.flat(10.0, 0.1), speed=10.0, rate=100.0, track="both")
    with pytest.raises(InputError, match="speed"):
        road.to_time(prof, speed=0.0, rate=100.0)


@settings(max_examples=50, deadline=None)
@given(start=st.floats(0.0, 5.0), length=st.floats(0.05, 2.0), height=st.floats(-0.2, 0.2))
def test_event_is_zero_outside_its_extent(start, length, height):
    """Every event adds nothing outside [start, start + length]."""
    x = road.flat(8.0, 0.01).x
    outside = (x < start - 1e-12) | (x > start + length + 1e-12)
    for z in (road.half_sine(x, start, length, height),
              road.trapezoid(x, start, length / 3, length / 3, length / 3, height),
              road.speed_hump(x, start, length, abs(height) + 1e-3)):
        assert np.all(z[outside] == 0.0)


def test_profile_validation_names_the_sample():
    x = np.arange(10) * 0.1
    bad = x.copy()
    bad[6] += 0.05
    with pytest.raises(InputError, match="irregular spacing at sample 6"):
        road.Profile(bad, np.zeros(10))
    z = np.zeros(10)
    z[3] = np.nan
    with pytest.raises(InputError, match="sample 3"):
        road.Profile(x, z)
    with pytest.raises(InputError, match="9 samples but x has 10"):
        road.Profile(x, np.zeros(10), np.zeros(9))
    prof = road.Profile(x, np.ones(10))
    assert prof.z is prof.z_left and not prof.two_tracks
    with pytest.raises(ValueError):
        prof.z_left[0] = 2.0  # immutable
    assert prof.slice(0.2, 0.5).n_samples == 4
    fixed = road.resample_profile(bad, np.arange(10.0), dx=0.1)
    assert fixed.dx == pytest.approx(0.1) and fixed.z_left[6] == pytest.approx(5.0 + 0.1 / 0.15)
