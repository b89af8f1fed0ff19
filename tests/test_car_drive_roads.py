"""Road surfaces of the full car (roadload.car._roads) against the road package's own generators.

References: the profiles of roadload.road (iso8608, belgian_block, the events) that each grid must give
back at the wheel paths exactly; the isotropic coherence of Dodds and Robson (1973)
(roadload.road.isotropic_coherence) that a generated pair must show within the statistical error of
Welch's coherence estimate (Carter, Knapp and Nuttall 1973: bias (1 - C)^2 / n_d, standard deviation
sqrt(2 C) (1 - C) / sqrt(n_d) for n_d independent segments); OpenCRG's own evaluation of a hand-made
file (the file of tests/test_road_io.py).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from roadload import road
from roadload.car._roads import (
    RoadEvent,
    RoadGrid,
    belgian_block_surface,
    crg_surface,
    event_surface,
    iso8608_surface,
    profile_surface,
)
from roadload.errors import InputError

TRACK = 1.55  # m, a passenger car's track width


def test_iso8608_tracks_are_the_generator_profiles_at_the_wheel_paths():
    """At y = +-B/2 the grid is road.iso8608's left and right track of the same seed, bit for bit; between
    x nodes the bilinear height is the profile's linear interpolation (np.interp) to rounding."""
    grid = iso8608_surface("C", 100.0, 0.05, 7, TRACK, x0=5.0, lead_in=3.0)
    reference = road.iso8608("C", length=100.0, dx=0.05, seed=7, track_width=TRACK)
    left, right = grid.along(TRACK / 2), grid.along(-TRACK / 2)
    start = int(round(3.0 / 0.05))
    np.testing.assert_array_equal(left.z[start:], reference.z_left)
    np.testing.assert_array_equal(right.z[start:], reference.z_right)
    assert left.x[start] == pytest.approx(5.0)
    # the lead-in: level at 0 up to its last metre, then the half-cosine blend into the first height
    blended = int(round(1.0 / 0.05))
    assert np.all(left.z[:start - blended] == 0.0) and np.all(right.z[:start - blended] == 0.0)
    blend = left.z[start - blended:start] / reference.z_left[0]
    assert np.all(np.diff(blend) >= 0) and blend[-1] == pytest.approx(1.0, abs=0.01)
    x = 5.0 + np.random.default_rng(1).uniform(0.0, 100.0, 500)
    np.testing.assert_allclose(grid.height(x, TRACK / 2), np.interp(x, 5.0 + reference.x, reference.z_left),
                               rtol=0, atol=1e-15)
    # between the paths the surface is the straight line from one to the other
    np.testing.assert_allclose(grid.height(x, 0.0), 0.5 * (grid.height(x, TRACK / 2) + grid.height(x, -TRACK / 2)),
                               rtol=0, atol=1e-15)


def test_generated_pair_shows_the_isotropic_coherence():
    """Magnitude-squared coherence of the two wheel paths (scipy.signal.coherence, Hann segments of 20 m
    from 4 km) against isotropic_coherence(n, B)^2 in the band 0.1-2 cycles/m, per frequency within the
    estimate's bias plus four standard deviations for n_d = 200 independent segments (50 % overlap
    counted as no gain: conservative), plus the 1 / n_d spread of a null coherence's estimate."""
    dx, length = 0.05, 4000.0
    grid = iso8608_surface("D", length, dx, 3, TRACK)
    left, right = grid.along(TRACK / 2).z, grid.along(-TRACK / 2).z
    nperseg = int(20.0 / dx)
    n, msc = signal.coherence(left, right, fs=1.0 / dx, nperseg=nperseg)
    band = (n >= 0.1) & (n <= 2.0)
    expected = road.isotropic_coherence(n[band], TRACK) ** 2
    n_d = length / 20.0
    bias = (1.0 - expected) ** 2 / n_d
    # the second term: the spread of the estimate of a null coherence (Beta(1, n_d - 1): about 1 / n_d),
    # where Carter's first-order formula goes to zero
    std = np.sqrt(2.0 * expected) * (1.0 - expected) / np.sqrt(n_d) + 1.0 / n_d
    error = np.abs(msc[band] - expected - bias)
    assert np.all(error <= 4.0 * std), float(np.max(error / std))
    # and the coherence really falls across the band (it is no trivially equal or independent pair)
    assert expected[0] > 0.3 and expected[-1] < 0.05


def test_belgian_block_paths_are_the_generator_tracks():
    """road.belgian_block(two_tracks=True) of the same seed at the two wheel paths; the joints (at the gap
    depth on both paths) at the same x, as the courses run across the road."""
    grid = belgian_block_surface(30.0, 0.01, 4, TRACK, gap=0.02, gap_depth=0.015)
    reference = road.belgian_block(30.0, 0.01, 4, gap=0.02, gap_depth=0.015, two_tracks=True)
    np.testing.assert_array_equal(grid.along(TRACK / 2).z, reference.z_left)
    np.testing.assert_array_equal(grid.along(-TRACK / 2).z, reference.z_right)
    joints_left = grid.along(TRACK / 2).z == -0.015
    joints_right = grid.along(-TRACK / 2).z == -0.015
    np.testing.assert_array_equal(joints_left, joints_right)


def test_enveloped_paths_are_the_enveloped_profile():
    """With a contact length the paths are road.envelope of the generator's profile (the tyre's moving
    average), exactly; a step between setts becomes a ramp over the 15-sample window, so the steepest change
    per sample falls at least five-fold (two joints can share a window: 2/15 at worst)."""
    grid = belgian_block_surface(30.0, 0.01, 4, TRACK, envelope=0.15)
    reference = road.envelope(road.belgian_block(30.0, 0.01, 4, two_tracks=True), 0.15)
    np.testing.assert_array_equal(grid.along(TRACK / 2).z, reference.z_left)
    np.testing.assert_array_equal(grid.along(-TRACK / 2).z, reference.z_right)
    raw = road.belgian_block(30.0, 0.01, 4, two_tracks=True).z_left
    assert np.max(np.abs(np.diff(reference.z_left))) <= np.max(np.abs(np.diff(raw))) / 5.0


def test_events_on_their_tracks():
    """A rectangular pothole on the left path only, a ramped kerb on the right, a half-sine bump on both:
    each path is road.flat plus the road functions' heights of its events."""
    events = [RoadEvent("pothole", 10.0, 0.6, 0.05, track="left"),
              RoadEvent("kerb", 20.0, 0.05, 0.10, track="right"),
              RoadEvent("bump", 5.0, 0.5, 0.03)]
    grid = event_surface(40.0, 0.01, events, TRACK)
    x = road.flat(40.0, 0.01).x
    left = road.pothole(x, 10.0, 0.6, 0.05) + road.half_sine(x, 5.0, 0.5, 0.03)
    right = road.step(x, 20.0, 0.10, ramp=0.05) + road.half_sine(x, 5.0, 0.5, 0.03)
    np.testing.assert_allclose(grid.along(TRACK / 2).z, left, rtol=0, atol=1e-15)
    np.testing.assert_allclose(grid.along(-TRACK / 2).z, right, rtol=0, atol=1e-15)
    with pytest.raises(InputError, match="unknown road event 'ramp'; accepted: bump"):
        RoadEvent("ramp", 0.0, 1.0, 0.1)


def test_opencrg_grid_is_opencrg_evaluation(tmp_path):
    """The hand-made LRFI file (z = 0.01 u + 0.002 v + 0.003 sin u, reference line along x from the
    origin): on its nodes the grid holds the stored values (9 significant characters: 1e-6 m)."""
    pytest.importorskip("pycrg")
    from test_road_io import crg_text

    text, u, z = crg_text()
    path = tmp_path / "road.crg"
    path.write_text(text)
    grid = crg_surface(path)
    assert (grid.x0, grid.dx, grid.y0, grid.dy) == pytest.approx((0.0, 0.5, -1.0, 1.0))
    np.testing.assert_allclose(grid.z, z, atol=1e-6)
    finer = crg_surface(path, x_range=(2.0, 4.0), y_range=(-0.5, 0.5), dx=0.25, dy=0.25)
    xs = 2.0 + 0.25 * np.arange(9)
    ys = -0.5 + 0.25 * np.arange(5)
    expected = 0.01 * xs[:, None] + 0.002 * ys[None, :] + 0.003 * np.sin(xs)[:, None]
    # between the file's u nodes OpenCRG interpolates sin(u) linearly: at most 0.003 * 0.5^2 / 8
    np.testing.assert_allclose(finer.z, expected, atol=0.003 * 0.25 / 8 + 1e-6)


def test_bad_grids_are_refused():
    with pytest.raises(InputError, match=r"shape \(nx >= 2, ny >= 2\)"):
        RoadGrid(0.0, 0.1, 0.0, 0.1, np.zeros((5, 1)))
    with pytest.raises(InputError, match="spacing dy must be a positive"):
        RoadGrid(0.0, 0.1, 0.0, -0.1, np.zeros((5, 2)))
    z = np.zeros((5, 2))
    z[3, 1] = np.nan
    with pytest.raises(InputError, match=r"node \(3, 1\) is not finite"):
        RoadGrid(0.0, 0.1, 0.0, 0.1, z)
    with pytest.raises(InputError, match="track_width must be a positive"):
        profile_surface(road.flat(10.0, 0.1), 0.0)
