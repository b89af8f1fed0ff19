"""Linear quarter car (Kaka, eq. 1-5): transfer functions, modes, time response.

Outside references used here: the state-space form C (sI - A)^-1 B + D (a second, independent
route to eq. 3 and 5), the roots of the eq. 3 denominator polynomial (numpy.roots), the
generalised symmetric eigenproblem K phi = w^2 M phi (scipy.linalg.eigh), an adaptive ODE solver
(scipy.integrate.solve_ivp), energy conservation, and the steady-state sinusoid.
"""

import numpy as np
import pytest
from scipy.integrate import simpson, solve_ivp
from scipy.linalg import eigh

from roadload.errors import InputError, UnitError
from roadload.signals import Signal
from roadload.vehicle import QuarterCar, approximate_frequencies, undamped_frequencies

CAR = QuarterCar.passenger_car()
# [Kaka]'s own parameter set: m1 = 150 kg, m2 = 416 kg (sec. 3), k1 = 40576.1 N/m,
# k2 = 32167 N/m (sec. 2.2), c = 1000 N s/m (eq. 16; sec. 2.2 prints 4153 "Ns/mm").
RIG_CAR = QuarterCar.rig_example()


def _state_space_response(car, f):
    """C (sI - A)^-1 (B_road + s B_rate) + D_road + s D_rate, row per output."""
    a, b, c, d = car.state_space()
    out = []
    for fi in np.atleast_1d(f):
        s = 2j * np.pi * fi
        weights = np.array([1.0, s])[: b.shape[1]]
        out.append(c @ np.linalg.solve(s * np.eye(4) - a, b @ weights) + d @ weights)
    return np.array(out).T


TYRE_DAMPED = QuarterCar(300.0, 40.0, 25e3, 1.5e3, 2e5, tyre_damping=150.0)


@pytest.mark.parametrize("car", [CAR, RIG_CAR, TYRE_DAMPED])
def test_closed_form_equals_state_space(car):
    """Eq. 3 (body) and eq. 5 (wheel) written out equal C (sI - A)^-1 B + D.

    Tolerance 1e-10 relative: both are exact; the expanded quartic of eq. 3 loses a few digits to
    cancellation near the wheel-hop resonance (observed <= 2e-13), nothing more.
    """
    f = np.geomspace(0.05, 200.0, 60)
    closed = car.frequency_response(f)
    ss = _state_space_response(car, f)
    rows = {"body": 0, "wheel": 1, "travel": 4, "tyre_force": 5, "body_acceleration": 6}
    for key, row in rows.items():
        np.testing.assert_allclose(closed[key], ss[row], rtol=1e-10, atol=0, err_msg=key)


def test_frequency_response_limits():
    """At 0 Hz the car follows the road (Y/U = X/U = 1, no dynamic tyre force), eq. 3 and 5 at s = 0."""
    h = CAR.frequency_response([0.0])
    for key, value in (("body", 1.0), ("wheel", 1.0), ("travel", 0.0), ("tyre_force", 0.0)):
        assert h[key][0] == pytest.approx(value, abs=1e-12)


def test_undamped_eigenfrequencies_match_closed_form():
    """Undamped modes: eigen() equals the roots of the quadratic in omega^2 (eq. 3 denominator at
    c = 0) and the generalised eigenproblem K phi = w^2 M phi; 1e-10 relative (round-off)."""
    car = QuarterCar(350.0, 42.0, 24e3, 0.0, 2.1e5)
    modes = car.eigen()
    closed = undamped_frequencies(350.0, 42.0, 24e3, 2.1e5)
    m = np.diag([350.0, 42.0])
    k = np.array([[24e3, -24e3], [-24e3, 24e3 + 2.1e5]])
    generalised = np.sqrt(eigh(k, m, eigvals_only=True)) / (2 * np.pi)
    for mode, f_closed, f_gen in zip(modes, closed, generalised, strict=True):
        assert mode.natural_frequency == pytest.approx(f_closed, rel=1e-10)
        assert mode.damped_frequency == pytest.approx(f_closed, rel=1e-10)
        assert mode.undamped_frequency == pytest.approx(f_gen, rel=1e-10)
        assert abs(mode.damping_ratio) < 1e-10
    assert [m.name for m in modes] == ["body", "wheel_hop"]


@pytest.mark.parametrize("car", [CAR, RIG_CAR])
def test_damped_eigenvalues_are_roots_of_eq3_denominator(car):
    """The eigenvalues of A equal the roots of m1 m2 s^4 + (m1+m2) c s^3 + [k1 m2 + (m1+m2) k2] s^2
    + k1 c s + k1 k2 (Kaka, eq. 3), computed by numpy.roots; 1e-9 relative."""
    m1, m2, c = car.unsprung_mass, car.sprung_mass, car.damping
    k1, k2 = car.tyre_stiffness, car.spring_stiffness
    roots = np.roots([m1 * m2, (m1 + m2) * c, k1 * m2 + (m1 + m2) * k2, k1 * c, k1 * k2])
    for mode in car.eigen():
        lam = mode.eigenvalue
        assert np.min(np.abs(roots - lam)) < 1e-9 * abs(lam)
        omega = 2 * np.pi * mode.natural_frequency
        assert lam.real == pytest.approx(-mode.damping_ratio * omega, rel=1e-12)
        assert lam.imag == pytest.approx(2 * np.pi * mode.damped_frequency, rel=1e-12)


def test_overdamped_mode_is_reported_with_zeta_above_one():
    """A very stiff damper makes the body mode overdamped: real pair, zeta > 1, no damped frequency;
    the product of the pair is omega_n^2 (Vieta)."""
    car = QuarterCar(320.0, 48.0, 20e3, 6e4, 2e5)
    body = car.eigen()[0]
    lam = np.linalg.eigvals(car.state_space()[0])
    assert body.damping_ratio > 1.0 and body.damped_frequency == 0.0
    assert np.min(np.abs(lam - body.eigenvalue)) < 1e-9 * abs(body.eigenvalue)


def test_classic_estimates_close_for_small_mass_ratio():
    """The decoupled estimates differ from the exact modes only through the coupling, of order
    (m_u/m_s)(k/k_t) ~ 1.5 % here, so within 0.5 % of the exact frequencies."""
    exact = undamped_frequencies(320.0, 48.0, 20256.0, 208960.0)
    approx = approximate_frequencies(320.0, 48.0, 20256.0, 208960.0)
    np.testing.assert_allclose(approx, exact, rtol=5e-3)


@pytest.mark.parametrize("frequency", [0.5, 1.2, 3.0, 11.0, 20.0])
def test_steady_state_sinusoid_amplitude_matches_eq3_and_eq5(frequency):
    """Amplitude of the simulated steady state equals |Y/U| (eq. 3) and |X/U| (eq. 5) within 0.5 %.

    Why 0.5 % is met: the discretisation is exact for the piecewise-linear road through the
    samples, so the only deviation is the hold itself, whose gain on a sinusoid is
    sinc(f/fs)^2 ~ 1 - (pi f/fs)^2/3 (3.3e-4 at 20 Hz, fs = 2 kHz); the test also checks that
    the deviation is that factor to 1e-6 (the recursion adds nothing else). The transient decays as
    exp(-zeta w_n t) with zeta w_n = 2.59 1/s for the body mode: after 12 s it is below 1e-13.
    Frequencies span the body mode (1.2 Hz) and wheel hop (11 Hz).
    """
    rate, amplitude = 2000.0, 0.01
    t = np.arange(int(16.0 * rate)) / rate
    road = Signal(amplitude * np.sin(2 * np.pi * frequency * t), rate, ("road_z",), ("m",))
    out = CAR.simulate(road, initial_state=np.zeros(4))
    periods = max(1, int(frequency * 4.0))
    window = t >= t[-1] - periods / frequency
    basis = np.column_stack([np.sin(2 * np.pi * frequency * t[window]),
                             np.cos(2 * np.pi * frequency * t[window]), np.ones(window.sum())])
    expected = CAR.frequency_response([frequency])
    for channel, key in (("body_z", "body"), ("wheel_z", "wheel"), ("suspension_travel", "travel"),
                         ("tyre_force", "tyre_force")):
        coef = np.linalg.lstsq(basis, out[channel][window], rcond=None)[0]
        simulated = np.hypot(coef[0], coef[1]) / amplitude
        predicted = abs(expected[key][0])
        assert simulated == pytest.approx(predicted, rel=5e-3), channel
        # the deviation is the hold factor and nothing else: sigma = sinc(f/fs)^2 on the motion
        sigma = np.sinc(frequency / rate) ** 2
        with_hold = abs(sigma * expected[key][0])
        if key == "tyre_force":  # k_t (u - x): u is sampled exactly, only x carries the factor
            with_hold = abs(CAR.tyre_stiffness * (1 - sigma * expected["wheel"][0]))
        assert simulated == pytest.approx(with_hold, rel=1e-6), channel


def test_simulation_matches_adaptive_ode_solver_with_tyre_damping():
    """With a tyre damper, simulate() (exact FOH recursion) equals solve_ivp on eq. 1-2 with the
    analytic road u = A sin(w t), u' = A w cos(w t) (rtol 1e-11). The difference left is the hold
    error of the sampled sine, (w h)^2 / 12 ~ 4e-6 of the amplitude at 8 Hz and 5 kHz: tolerance
    2e-5 of each channel's peak."""
    car = QuarterCar(320.0, 48.0, 20e3, 1.8e3, 2e5, tyre_damping=200.0)
    rate, amp, w = 5000.0, 0.02, 2 * np.pi * 8.0
    t = np.arange(int(1.5 * rate)) / rate
    road = Signal(np.column_stack([amp * np.sin(w * t), amp * w * np.cos(w * t)]), rate,
                  ("road_z", "road_z_dot"), ("m", "m/s"))
    out = car.simulate(road, initial_state=[0.0, 0.0, 0.0, car.tyre_damping * amp * w / car.unsprung_mass])
    a, b, c, d = car.state_space()

    def rhs(time, x):
        u = np.array([amp * np.sin(w * time), amp * w * np.cos(w * time)])
        return a @ x + b @ u

    x0 = out.data[0, :4]
    sol = solve_ivp(rhs, (0, t[-1]), x0, t_eval=t, rtol=1e-11, atol=1e-14, method="DOP853")
    u = np.column_stack([amp * np.sin(w * t), amp * w * np.cos(w * t)])
    reference = (c @ sol.y).T + u @ d.T
    for i, name in enumerate(out.names):
        peak = np.abs(reference[:, i]).max()
        np.testing.assert_allclose(out[name], reference[:, i], atol=2e-5 * peak, rtol=0, err_msg=name)


def test_step_response_final_value_and_energy():
    """Road step h from rest: body and wheel settle at h, travel and tyre force at 0; the energy
    first stored in the tyre, k_t h^2/2, is all dissipated by the damper, int c (y' - x')^2 dt
    (conservation law; Simpson's rule error ~ (w h)^4 / 180 < 1e-8 at 5 kHz); the mechanical energy
    never increases (a passive system; the exact discretisation keeps that at every sample)."""
    h = 0.05
    out = CAR.step_response(h, duration=12.0, rate=5000.0)
    for name, final in (("body_z", h), ("wheel_z", h), ("suspension_travel", 0.0), ("tyre_force", 0.0)):
        scale = CAR.tyre_stiffness * h if name == "tyre_force" else h
        assert abs(out[name][-1] - final) < 1e-9 * scale, name
    relative_speed = out["body_velocity"] - out["wheel_velocity"]
    dissipated = simpson(CAR.damping * relative_speed**2, dx=1.0 / out.rate)
    stored = 0.5 * CAR.tyre_stiffness * h**2
    assert dissipated == pytest.approx(stored, rel=1e-6)
    energy = (0.5 * CAR.sprung_mass * out["body_velocity"] ** 2
              + 0.5 * CAR.unsprung_mass * out["wheel_velocity"] ** 2
              + 0.5 * CAR.spring_stiffness * out["suspension_travel"] ** 2
              + 0.5 * CAR.tyre_stiffness * (h - out["wheel_z"]) ** 2)
    assert energy[0] == pytest.approx(stored, rel=1e-12)
    assert np.all(np.diff(energy) <= 1e-12 * stored)
    assert out["body_z"].max() < h + np.sqrt(2 * stored / CAR.spring_stiffness)


def test_step_response_with_tyre_damper_keeps_energy_balance():
    """With c_t the step hands the wheel the momentum c_t h (impulse of the tyre damper); the energy
    then present, k_t h^2/2 + (c_t h)^2/(2 m_u), is what both dampers dissipate."""
    car = QuarterCar(320.0, 48.0, 20e3, 1.8e3, 2e5, tyre_damping=250.0)
    h = 0.03
    out = car.step_response(h, duration=12.0, rate=5000.0)
    assert out["wheel_velocity"][0] == pytest.approx(250.0 * h / 48.0, rel=1e-12)
    dt = 1.0 / out.rate
    dissipated = (simpson(car.damping * (out["body_velocity"] - out["wheel_velocity"]) ** 2, dx=dt)
                  + simpson(car.tyre_damping * out["wheel_velocity"] ** 2, dx=dt))
    initial = 0.5 * car.tyre_stiffness * h**2 + 0.5 * car.unsprung_mass * out["wheel_velocity"][0] ** 2
    assert dissipated == pytest.approx(initial, rel=1e-6)
    assert out["wheel_z"][-1] == pytest.approx(h, rel=1e-9)


def test_obstacle_response_returns_to_rest_and_road_channel():
    """A half-sine bump: the road channel is the bump, and after it the car comes back to rest at 0."""
    out = CAR.obstacle_response(speed=10.0, rate=1000.0, height=0.05, length=0.5, duration=6.0)
    assert out["road_z"].max() == pytest.approx(0.05, rel=1e-3)
    assert abs(out["body_z"][-1]) < 1e-7 and abs(out["tyre_force"][-1]) < 1e-2
    prof = CAR.obstacle_response(speed=10.0, rate=1000.0, duration=6.0,
                                 profile=lambda x: np.where((x >= 0) & (x <= 0.5),
                                                            0.05 * np.sin(np.pi * x / 0.5), 0))
    # with c_t = 0 the road velocity channel does not enter: profile and bump give the same motion
    np.testing.assert_allclose(prof["body_z"], out["body_z"], atol=1e-15)


def test_road_in_millimetres_is_converted():
    """Units are converted at the door: the same road in mm gives the same response."""
    z = 0.01 * np.sin(np.linspace(0, 20, 400))
    metres = CAR.simulate(Signal(z, 200.0, ("road_z",), ("m",)))
    millimetres = CAR.simulate(Signal(z * 1000, 200.0, ("road_z",), ("mm",)))
    np.testing.assert_allclose(millimetres.data, metres.data, rtol=1e-12, atol=1e-15)
    assert metres.units == ("m", "m", "m/s", "m/s", "m", "N", "m/s^2")


def test_bad_parameters_and_inputs_are_named():
    with pytest.raises(InputError, match="sprung_mass.*> 0"):
        QuarterCar(-1.0, 40.0, 2e4, 1e3, 2e5)
    with pytest.raises(InputError, match="tyre_stiffness.*finite"):
        QuarterCar(300.0, 40.0, 2e4, 1e3, float("nan"))
    with pytest.raises(InputError, match="damping.*>= 0"):
        QuarterCar(300.0, 40.0, 2e4, -5.0, 2e5)
    with pytest.raises(InputError, match="no 'road_z' channel.*wheel_center_z"):
        CAR.simulate(Signal(np.zeros(5), 100.0, ("wheel_center_z",), ("m",)))
    with pytest.raises(InputError, match="road channel 'road_z' is in 'N'"):
        CAR.simulate(Signal(np.zeros(5), 100.0, ("road_z",), ("N",)))
    with pytest.raises(InputError, match="Signal"):
        CAR.simulate(np.zeros(5))
    with pytest.raises(InputError, match="initial_state"):
        CAR.simulate(Signal(np.zeros(5), 100.0, ("road_z",), ("m",)), initial_state=[0, 0])
    with pytest.raises(InputError, match="frequency"):
        CAR.frequency_response([-1.0])
    with pytest.raises(UnitError):
        Signal(np.zeros(5), 100.0, ("road_z",), ("furlong",))


def test_simulation_equals_scipy_lsim_and_dlsim():
    """Peer library: scipy.signal.lsim with its default linear interpolation of the input solves the
    same first-order-hold problem; dlsim runs the same discrete matrices. Both agree to 1e-10 of
    each channel's peak (observed ~1e-13: round-off of two different matrix exponentials)."""
    from scipy import signal as sps

    rate, n = 500.0, 4000
    z = np.cumsum(np.random.default_rng(7).normal(0.0, 1e-3, n))
    z -= z[0]
    ours = CAR.simulate(Signal(z, rate, ("road_z",), ("m",))).data
    a, b, c, d = CAR.state_space()
    _, y_lsim, _ = sps.lsim((a, b, c, d), z, np.arange(n) / rate, X0=np.zeros(4))
    ad, bd, cd, dd = CAR.discrete_state_space(rate)
    _, y_dlsim, _ = sps.dlsim((ad, bd[:, :1], cd, dd[:, :1], 1 / rate), z[:, None], x0=np.zeros(4))
    peak = np.abs(y_lsim).max(axis=0)
    assert np.all(np.abs(ours - y_lsim).max(axis=0) <= 1e-10 * peak)
    assert np.all(np.abs(ours - y_dlsim).max(axis=0) <= 1e-10 * peak)


def test_road_rate_from_differences_matches_analytic_rate():
    """Without a road_z_dot channel the tyre-damper term uses the central difference of road_z,
    whose error on a sine is (w h)^2/6 of the velocity: at 5 Hz and 5 kHz, 1.6e-5 of c_t u'
    (5e-8 of the tyre force here); the motion channels do not use it at all."""
    car = QuarterCar(320.0, 48.0, 20e3, 1.8e3, 2e5, tyre_damping=200.0)
    rate, amp, w = 5000.0, 0.01, 2 * np.pi * 5.0
    t = np.arange(1, int(2 * rate)) / rate  # start off zero so the first sample has a left slope too
    z, zd = amp * np.sin(w * t), amp * w * np.cos(w * t)
    x0 = [z[0], z[0], zd[0], zd[0]]
    given = car.simulate(Signal(np.column_stack([z, zd]), rate, ("road_z", "road_z_dot"), ("m", "m/s")), x0)
    derived = car.simulate(Signal(z, rate, ("road_z",), ("m",)), x0)
    np.testing.assert_array_equal(derived["body_z"], given["body_z"])
    difference = np.abs(derived["tyre_force"] - given["tyre_force"])[1:-1]
    assert difference.max() <= 1.1 * car.tyre_damping * amp * w * (w / rate) ** 2 / 6


def test_the_deprecated_alias_warns_and_returns_the_rig_example():
    """``QuarterCar.seed_001()`` is the old name of ``QuarterCar.rig_example()``: it warns
    (DeprecationWarning) and returns an equal car (a frozen dataclass: field-by-field equality)."""
    with pytest.warns(DeprecationWarning, match="rig_example"):
        old = QuarterCar.seed_001()
    assert old == QuarterCar.rig_example()
