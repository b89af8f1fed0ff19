"""IRI (ASTM E1926 / Sayers) against independent computations.

* A real measured profile (michalsorel/iri profile_1.txt, MIT; tests/data/iri/README.md): the
  repository states no IRI value for it, so the references are independent simulations of the
  golden car in heights on the linearly interpolated profile: scipy.signal.lsim (first-order
  hold) over the whole profile and an ODE integration (scipy.integrate.solve_ivp, DOP853).
* Pure sines: the golden car's steady-state frequency response, derived below.
* The published state-transition matrices for 0.25 m spacing.
* Invariants: a road of constant slope has IRI 0 (ASTM E1926 initialisation); IRI is linear in
  the profile amplitude; segment IRIs average to the overall IRI.
"""

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import signal
from scipy.integrate import solve_ivp

from roadload import road
from roadload.errors import InputError
from roadload.road._io import read_xz

DATA = Path(__file__).parent / "data" / "iri"
K1, K2, C, MU, V = 653.0, 63.3, 6.0, 0.15, 80.0 / 3.6


def golden_car_rhs(t, state, x_profile, z_profile, x0):
    """Golden car in heights (not slopes): body zs, wheel zu, road y(x0 + V t) linear between samples."""
    zs, vs, zu, vu = state
    y = np.interp(x0 + V * t, x_profile, z_profile)
    acc_s = -K2 * (zs - zu) - C * (vs - vu)
    acc_u = (K2 * (zs - zu) + C * (vs - vu) - K1 * (zu - y)) / MU
    return [vs, acc_s, vu, acc_u]


def iri_by_ode(x, z, smooth_samples=1):
    """IRI in m/km by ODE integration: independent of roadload's transition matrices.

    The moving average (ASTM E1926, 250 mm) is applied as an explicit convolution; the car
    starts at rest on the mean slope of the first 11 m of the measured (unsmoothed) elevations,
    as in Sayers' reference algorithm (body and wheel on the road, both moving at V times that
    slope); the rectified stroke rate |zs' - zu'| / V is averaged at the samples.
    """
    i11 = int(round(11.0 / (x[1] - x[0])))
    slope = (z[i11] - z[0]) / (x[i11] - x[0])
    if smooth_samples > 1:
        z = np.convolve(z, np.ones(smooth_samples) / smooth_samples, mode="valid")
        x = x[: z.size] + 0.5 * (smooth_samples - 1) * (x[1] - x[0])
    t = (x - x[0]) / V
    sol = solve_ivp(golden_car_rhs, (t[0], t[-1]), [z[0], V * slope, z[0], V * slope], method="DOP853",
                    t_eval=t, rtol=1e-10, atol=1e-13, max_step=(t[1] - t[0]), args=(x, z, x[0]))
    assert sol.success
    rs = np.abs(sol.y[1] - sol.y[3])[1:] / V
    return 1000.0 * rs.mean(), rs


def iri_by_lsim(x, z):
    """IRI in m/km from scipy.signal.lsim of the golden car in heights (input linear between
    samples: interp=True), output zs' - zu', same initial state as :func:`iri_by_ode`."""
    a = np.array([[0, 1, 0, 0], [-K2, -C, K2, C], [0, 0, 0, 1], [K2 / MU, C / MU, -(K1 + K2) / MU, -C / MU]])
    b = np.array([[0.0], [0.0], [0.0], [K1 / MU]])
    c = np.array([[0.0, 1.0, 0.0, -1.0]])
    i11 = int(round(11.0 / (x[1] - x[0])))
    slope = (z[i11] - z[0]) / (x[i11] - x[0])
    t = (x - x[0]) / V
    _, stroke_rate, _ = signal.lsim((a, b, c, np.zeros((1, 1))), z, t,
                                    X0=[z[0], V * slope, z[0], V * slope], interp=True)
    rs = np.abs(stroke_rate[1:]) / V
    return 1000.0 * rs.mean(), rs


def test_real_profile_matches_lsim():
    """Measured profile at dx = 0.25 m (no moving average): roadload vs lsim, overall and per
    100 m segment. Tolerance 1e-9 relative: both are exact for a profile linear between
    samples (roadload in slopes with expm of the 4x4 system, lsim in heights with its own
    first-order-hold discretisation), so only rounding differs."""
    prof = read_xz(DATA / "profile_1.txt")
    assert prof.dx == pytest.approx(0.25)
    expected, rs = iri_by_lsim(prof.x, prof.z_left)
    assert road.iri(prof) == pytest.approx(expected, rel=1e-9)
    result = road.iri(prof, segment=100.0)
    x_mid = prof.x[:-1] + 0.125  # the steps whose slope lies in [start, end)
    for start, end, value in zip(result.start, result.end, result.iri, strict=True):
        inside = (x_mid >= start) & ((x_mid < end) | (end == prof.x[-1]))
        assert value == pytest.approx(1000.0 * rs[inside].mean(), rel=1e-9)
    assert result.overall == pytest.approx(expected, rel=1e-9)
    # a plausible order of magnitude for a measured road (ASTM: good roads 1-3 m/km)
    assert 0.5 < expected < 20.0


def test_real_profile_matches_ode_integration():
    """The first 100 m of the measured profile: roadload vs solve_ivp. Tolerance 1e-6 relative:
    the ODE solution is converged to rtol 1e-10; what remains is the solver's error near the
    input's kinks at the samples (observed ~1e-9)."""
    prof = read_xz(DATA / "profile_1.txt").slice(478.0, 578.0)
    expected, _ = iri_by_ode(prof.x, prof.z_left)
    assert road.iri(prof) == pytest.approx(expected, rel=1e-6)


def test_moving_average_path_matches_ode_on_convolved_profile():
    """dx = 0.05 m: the 250 mm moving average (5 samples) done by roadload from slopes equals an
    explicit convolution followed by the ODE; same 1e-6 tolerance as above."""
    prof = road.iso8608("C", length=120.0, dx=0.05, seed=3)
    expected, _ = iri_by_ode(prof.x, prof.z_left, smooth_samples=5)
    assert road.iri(prof) == pytest.approx(expected, rel=1e-6)


def golden_car_stroke_response(omega):
    """(zs - zu) / y of the golden car at angular frequency omega (rad/s), from its two equations

        -w^2 Zs = -k2 (Zs - Zu) - i w c (Zs - Zu)
        -mu w^2 Zu = k2 (Zs - Zu) + i w c (Zs - Zu) - k1 (Zu - Y)
    """
    s = 1j * omega
    matrix = np.array([[s**2 + C * s + K2, -(C * s + K2)],
                       [-(C * s + K2), MU * s**2 + C * s + K2 + K1]])
    zs, zu = np.linalg.solve(matrix, np.array([0.0, K1]))
    return zs - zu


@pytest.mark.parametrize("wavelength", [1.2, 2.4, 5.0, 15.0, 40.0])
def test_sine_matches_golden_car_frequency_response(wavelength):
    """A sine y = A sin(2 pi x / L) at 80 km/h excites w = 2 pi V / L; the stroke rate has the
    amplitude w |H(w)| A, whose rectified mean is 2/pi of it: IRI = (2/pi) w |H| A / V.

    dx = 0.01 m, so the 250 mm moving average (25 samples) attenuates the sine by
    sin(pi k dx / L) / (k sin(pi dx / L)), and linear interpolation between samples by
    sinc^2(dx / L) (first-order hold); both are included. The first 300 m (transient decays
    with the wheel-hop and body modes' damping, time constants < 0.7 s = 16 m) are left out by
    taking the segments after it. Tolerance 2e-3: the rectified mean of |sin| sampled at 100-4000
    points per period differs from 2/pi by < 1e-3, and harmonics of the interpolation sit above
    80 cycles/m where the car does not respond.
    """
    dx, amplitude = 0.01, 0.002
    prof = road.Profile.from_heights(amplitude * np.sin(2 * np.pi * dx * np.arange(int(1500 / dx) + 1)
                                                        / wavelength), dx)
    omega = 2 * np.pi * V / wavelength
    k = 25
    smoothing = np.sin(np.pi * k * dx / wavelength) / (k * np.sin(np.pi * dx / wavelength))
    hold = np.sinc(dx / wavelength) ** 2
    expected = 1000 * (2 / np.pi) * omega * abs(golden_car_stroke_response(omega)) * amplitude / V
    expected *= smoothing * hold
    result = road.iri(prof, segment=300.0)
    steady = result.iri[1:]
    np.testing.assert_allclose(steady, expected, rtol=2e-3)


def test_transition_matrices_match_the_published_values_for_250_mm():
    """S and P for dx = 0.25 m as printed (7 significant digits) with Sayers' reference
    algorithm and quoted in michalsorel/iri (python/iri.py, "Default for dx == 0.25").
    Tolerance 5e-7 x max(1, |value|): the printed digits round at 5e-7 relative, and the
    original single-precision computation leaves errors of that order on the order-one scale
    of the matrices (the largest deviation, 1e-7 on P1 = 0.005476, is of this kind)."""
    from roadload.road._iri import transition_matrices

    published_s = np.array([
        [0.9966071, 0.01091514, -0.002083274, 0.0003190145],
        [-0.5563044, 0.9438768, -0.8324718, 0.05064701],
        [0.02153176, 0.002126763, 0.7508714, 0.008221888],
        [3.335013, 0.3376467, -39.12762, 0.4347564],
    ])
    published_p = np.array([0.005476107, 1.388776, 0.2275968, 35.79262])
    s, p = transition_matrices(0.25)
    assert np.all(np.abs(s - published_s) <= 5e-7 * np.maximum(1.0, np.abs(published_s)))
    assert np.all(np.abs(p - published_p) <= 5e-7 * np.maximum(1.0, np.abs(published_p)))


def test_constant_slope_road_has_zero_iri():
    """ASTM E1926 starts the car at rest on the mean slope of the first 11 m, so a road of
    constant grade gives no suspension stroke at all (to rounding: 1e-12 m/km)."""
    prof = road.Profile.from_heights(0.03 * 0.25 * np.arange(2000), 0.25)
    assert abs(road.iri(prof)) < 1e-12


@settings(max_examples=30, deadline=None)
@given(scale=st.floats(0.1, 10.0), seed=st.integers(0, 1000))
def test_iri_is_linear_in_amplitude(scale, seed):
    """The golden car is linear and the rectification is positively homogeneous: IRI(a z) = a IRI(z)."""
    prof = road.iso8608("D", length=60.0, dx=0.25, seed=seed)
    scaled = prof.with_heights(scale * prof.z_left)
    assert road.iri(scaled) == pytest.approx(scale * road.iri(prof), rel=1e-9)


def test_segments_average_to_overall():
    """Segment IRIs weighted by their number of steps average to the overall IRI (same steps)."""
    prof = road.iso8608("B", length=530.0, dx=0.1, seed=5)
    result = road.iri(prof, segment=100.0)
    assert result.start[0] == 0.0 and result.end[-1] == pytest.approx(530.0)
    widths = result.end - result.start
    assert result.iri.size == 6  # the last 30 m are a segment of their own
    assert np.sum(result.iri * widths) / np.sum(widths) == pytest.approx(result.overall, rel=2e-3)


@pytest.mark.parametrize(("length", "lengths"), [(530.0, [100.0] * 5 + [30.0]), (512.5, [100.0] * 5 + [12.5]),
                                                 (580.0, [100.0] * 5 + [80.0]), (500.0, [100.0] * 5)])
def test_shorter_last_segment_is_its_own_with_its_length(length, lengths):
    """Fixed sections as a pavement management system reports them: the profile's rest after the
    last full section is one more segment, whatever its length, and its IRI is the mean rectified
    slope of its own steps (the same steps the overall IRI averages, so the segments' IRIs weighted
    by their step counts give the overall IRI; 1e-12 relative, one sum regrouped)."""
    prof = road.iso8608("B", length=length, dx=0.1, seed=5)
    result = road.iri(prof, segment=100.0)
    np.testing.assert_allclose(result.length, lengths, rtol=0, atol=1e-9)
    assert result.start[-1] == pytest.approx(sum(lengths[:-1])) and result.end[-1] == pytest.approx(length)
    from roadload.road._iri import rectified_slope_profile

    rs, x_step = rectified_slope_profile(prof)
    own = rs[x_step >= result.start[-1]]
    assert result.iri[-1] == pytest.approx(1000.0 * own.mean(), rel=1e-12)
    counts = np.array([np.sum((x_step >= a) & (x_step < b)) for a, b in zip(result.start, result.end)])
    counts[-1] += np.sum(x_step >= result.end[-1])
    assert np.sum(result.iri * counts) / np.sum(counts) == pytest.approx(result.overall, rel=1e-12)


def test_bad_input_is_reported():
    with pytest.raises(InputError, match="at least 11 m"):
        road.iri(road.flat(5.0, 0.25))
    with pytest.raises(InputError, match="segment"):
        road.iri(road.flat(50.0, 0.25), segment=-1.0)
    with pytest.raises(InputError, match="one track only"):
        road.iri(road.flat(50.0, 0.25), track="right")
