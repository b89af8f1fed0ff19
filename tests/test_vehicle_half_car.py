"""Half car (Rehnberg2008, section 4.1, figure 8): eigenfrequencies, DI, Olley, flat ride."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roadload.errors import InputError
from roadload.vehicle._half_car import HalfCar, dynamic_index
from roadload.vehicle._olley import olley_check

TWO_PI = 2 * np.pi


def _car(**kw):
    base = dict(
        sprung_mass=1200.0,
        pitch_inertia=1800.0,
        cg_to_front=1.1,
        cg_to_rear=1.5,
        front_stiffness=40e3,
        rear_stiffness=44e3,
        front_damping=3e3,
        rear_damping=3.2e3,
    )
    base.update(kw)
    return HalfCar(**base)


def test_decoupled_bounce_and_pitch():
    """a k_f = b k_r decouples heave and pitch: f_b = sqrt((k_f + k_r)/m)/2pi and
    f_p = sqrt((a^2 k_f + b^2 k_r)/Iyy)/2pi (closed form; tolerance 1e-12, round-off)."""
    a, b, kf = 1.1, 1.5, 40e3
    kr = a * kf / b
    car = _car(front_stiffness=kf, rear_stiffness=kr)
    f = car.modes().frequencies
    expected = sorted(
        [np.sqrt((kf + kr) / 1200.0) / TWO_PI, np.sqrt((a * a * kf + b * b * kr) / 1800.0) / TWO_PI]
    )
    np.testing.assert_allclose(f, expected, rtol=1e-12)
    modes = car.body_modes()
    assert np.isinf(modes.bounce_node) or abs(modes.bounce_node) > 1e9
    assert modes.pitch_node == pytest.approx(0.0, abs=1e-9)


def test_coupled_two_dof_closed_form():
    """Coupled bounce/pitch, the roots of det(K - omega^2 M) = 0 written out (Gillespie, ch. 5):
    omega^2 = (alpha + gamma)/2 +- sqrt((alpha - gamma)^2/4 + beta^2 / ky^2) with
    alpha = (k_f + k_r)/m, beta = (k_r b - k_f a)/m, gamma = (k_f a^2 + k_r b^2)/Iyy,
    ky^2 = Iyy/m. Tolerance 1e-12 relative."""
    m, iyy, a, b, kf, kr = 1200.0, 1800.0, 1.1, 1.5, 40e3, 44e3
    alpha, beta, gamma = (kf + kr) / m, (kr * b - kf * a) / m, (kf * a * a + kr * b * b) / iyy
    root = np.sqrt((alpha - gamma) ** 2 / 4 + beta**2 * m / iyy)
    expected = np.sqrt([(alpha + gamma) / 2 - root, (alpha + gamma) / 2 + root]) / TWO_PI
    np.testing.assert_allclose(_car().modes().frequencies, expected, rtol=1e-12)


def test_unit_dynamic_index_puts_nodes_at_axles():
    """DI = 1 (Iyy = m a b): the ends move independently (Rehnberg2008, section 4.1), the nodes lie at
    the axles and the frequencies are those of the end masses m b/L and m a/L on k_f and k_r."""
    m, a, b, kf, kr = 1200.0, 1.1, 1.5, 40e3, 44e3
    car = _car(pitch_inertia=m * a * b)
    assert car.dynamic_index == pytest.approx(1.0, rel=1e-14)
    f_front, f_rear = car.end_frequencies()
    np.testing.assert_allclose(car.modes().frequencies, sorted([f_front, f_rear]), rtol=1e-12)
    np.testing.assert_allclose(f_front, np.sqrt(kf / (m * b / (a + b))) / TWO_PI, rtol=1e-14)
    np.testing.assert_allclose(f_rear, np.sqrt(kr / (m * a / (a + b))) / TWO_PI, rtol=1e-14)
    modes = car.modes()
    nodes = sorted(modes.shapes[0, :2] / modes.shapes[1, :2])
    np.testing.assert_allclose(nodes, [-b, a], rtol=1e-9)


def _energy_hessian(potential, n, h=1e-3):
    """Second derivatives of a quadratic energy by central differences (exact up to round-off
    for a quadratic form): the independent, Lagrange-style assembly used below."""
    hess = np.zeros((n, n))
    eye = np.eye(n) * h
    for i in range(n):
        for j in range(n):
            hess[i, j] = (
                potential(eye[i] + eye[j])
                - potential(eye[i] - eye[j])
                - potential(-eye[i] + eye[j])
                + potential(-eye[i] - eye[j])
            ) / (4 * h * h)
    return hess


def test_with_unsprung_masses_against_energy_assembly():
    """4-DOF half car: K from the Hessian of the potential energy written from the spring
    elongations (z - a theta - z_uf, z + b theta - z_ur, z_uf, z_ur) and M from the kinetic
    energy; eigenfrequencies compared to 1e-9 relative (finite-difference round-off ~1e-10)."""
    m, iyy, a, b = 1200.0, 1800.0, 1.1, 1.5
    kf, kr, muf, mur, ktf, ktr = 40e3, 44e3, 90.0, 80.0, 400e3, 380e3
    car = _car(
        front_unsprung_mass=muf, rear_unsprung_mass=mur, front_tyre_stiffness=ktf, rear_tyre_stiffness=ktr
    )

    def potential(q):
        z, th, zuf, zur = q
        return 0.5 * (
            kf * (z - a * th - zuf) ** 2 + kr * (z + b * th - zur) ** 2 + ktf * zuf**2 + ktr * zur**2
        )

    def kinetic(qd):
        return 0.5 * (m * qd[0] ** 2 + iyy * qd[1] ** 2 + muf * qd[2] ** 2 + mur * qd[3] ** 2)

    k = _energy_hessian(potential, 4)
    mm = _energy_hessian(kinetic, 4)
    omega2 = np.sort(np.linalg.eigvals(np.linalg.solve(mm, k)).real)
    np.testing.assert_allclose(car.modes().frequencies, np.sqrt(omega2) / TWO_PI, rtol=1e-9)
    np.testing.assert_allclose(car.stiffness_matrix(), k, rtol=1e-9, atol=1e-6)
    # the body modes stay near the 2-DOF values with the series ride rate (soft suspension)
    series = _car(front_stiffness=kf * ktf / (kf + ktf), rear_stiffness=kr * ktr / (kr + ktr))
    np.testing.assert_allclose(car.modes().frequencies[:2], series.modes().frequencies, rtol=0.02)


# [Rehnberg2008] Table 1 with the a (CG behind the front axle) stated here to reproduce the DI
TABLE1 = [
    # name, m, Iyy, L, DI (table), a stated (m), digits of a
    ("passenger car", 1470.0, 2560.0, 2.7, 0.997, 1.0747, 4),
    ("road tractor", 13700.0, 41550.0, 3.7, 0.923, 1.4803, 4),
    ("wheel loader unloaded", 22000.0, 91400.0, 3.6, 1.460, 2.4280, 4),
    ("wheel loader loaded", 28000.0, 20000.0, 3.6, 2.378, 0.08547, 5),
]


@pytest.mark.parametrize(("name", "m", "iyy", "wheelbase", "di", "a", "digits"), TABLE1)
def test_dynamic_index_table1(name, m, iyy, wheelbase, di, a, digits):
    """[Rehnberg2008] Table 1 DI with the stated split a = lambda L. Tolerance: the table's rounding
    (5e-4) plus the DI change caused by rounding a to the stated digits, |dDI/da| 0.5 10^-digits
    with dDI/da = -DI (b - a) / (a b)."""
    b = wheelbase - a
    value = dynamic_index(iyy, m, a, b)
    tol = 5e-4 + abs(value * (b - a) / (a * b)) * 0.5 * 10.0**-digits
    assert value == pytest.approx(di, abs=tol)


def test_dynamic_index_table1_suv_row_is_unreachable():
    """The 'Large SUV' row (2660 kg, 7280 kg m^2, 3.3 m, DI 0.982) cannot be reproduced: a b is
    at most L^2/4, so DI >= 4 Iyy / (m L^2) = 1.0053 for any split (a finding about the seed)."""
    m, iyy, wheelbase = 2660.0, 7280.0, 3.3
    a = np.linspace(0.05, 3.25, 2001)
    assert np.min([dynamic_index(iyy, m, x, wheelbase - x) for x in a]) == pytest.approx(
        4 * iyy / (m * wheelbase**2), rel=1e-6
    )
    assert 4 * iyy / (m * wheelbase**2) > 0.982


def test_flat_ride_response_closed_form():
    """Decoupled 2-DOF car (a k_f = b k_r, a c_f = b c_r): heave obeys
    Z/W = (k_f + i w c_f + (k_r + i w c_r) e^{-i w L/v}) / (k_f + k_r - w^2 m + i w (c_f + c_r)),
    and where the wheelbase delay is a whole period (f L / v integer) the front and rear inputs
    are in phase and the pitch response vanishes. Tolerance 1e-12 (round-off)."""
    a, b, kf, cf = 1.1, 1.5, 40e3, 3e3
    car = _car(front_stiffness=kf, rear_stiffness=a * kf / b, front_damping=cf, rear_damping=a * cf / b)
    kr, cr, m, speed = a * kf / b, a * cf / b, 1200.0, 15.0
    f = np.linspace(0.1, 20.0, 200)
    w = TWO_PI * f
    delay = np.exp(-1j * w * (a + b) / speed)
    expected = (kf + 1j * w * cf + (kr + 1j * w * cr) * delay) / (kf + kr - w**2 * m + 1j * w * (cf + cr))
    resp = car.frequency_response(f, speed)
    np.testing.assert_allclose(resp["z"], expected, rtol=1e-12)
    in_phase = np.array([1.0, 2.0, 3.0]) * speed / (a + b)
    assert np.max(np.abs(car.frequency_response(in_phase, speed)["pitch"])) < 1e-12
    np.testing.assert_allclose(resp["z_front"], resp["z"] - a * resp["pitch"], rtol=1e-14)


def test_static_limit_of_response():
    """At f -> 0 the body follows the road: z = 1, pitch = 0 (with and without unsprung masses)."""
    for car in (
        _car(),
        _car(
            front_unsprung_mass=90.0,
            rear_unsprung_mass=80.0,
            front_tyre_stiffness=4e5,
            rear_tyre_stiffness=4e5,
        ),
    ):
        r = car.frequency_response([0.0], 10.0)
        assert r["z"][0] == pytest.approx(1.0, abs=1e-12)
        assert abs(r["pitch"][0]) < 1e-12


def test_olley_rules():
    """Olley's rules per [Rehnberg2008] section 4.1: each rule passes or fails on its own number."""
    rules = {r.name: r for r in olley_check(1.0, 1.1, front_frequency=1.0, rear_frequency=1.15)}
    assert all(r.passed for r in rules.values())
    assert rules["pitch_bounce_ratio"].value == pytest.approx(0.1)
    rules = {
        r.name: r for r in olley_check(1.4, 0.25, front_frequency=1.2, rear_frequency=1.0, roll_frequency=1.0)
    }
    assert not rules["max_frequency"].passed and rules["max_frequency"].value == 1.4
    assert not rules["min_frequency"].passed and rules["min_frequency"].value == 0.25
    assert not rules["pitch_bounce_ratio"].passed
    assert not rules["roll_close"].passed
    assert not rules["flat_ride"].passed
    # the car's own check uses its body modes and end frequencies
    names = [r.name for r in _car().olley_check()]
    assert names == ["max_frequency", "min_frequency", "pitch_bounce_ratio", "flat_ride"]


def test_bad_input():
    with pytest.raises(InputError, match="sprung_mass"):
        _car(sprung_mass=-1.0)
    with pytest.raises(InputError, match="tyre stiffness without unsprung"):
        _car(front_tyre_stiffness=4e5, rear_tyre_stiffness=4e5)
    with pytest.raises(InputError, match="need front_tyre_stiffness"):
        _car(front_unsprung_mass=90.0, rear_unsprung_mass=80.0)
    with pytest.raises(InputError, match="bounce_frequency"):
        olley_check(-1.0, 1.0)


def test_state_space_time_response_matches_frequency_response():
    """A sine road under both wheels (rear delayed by L/v), integrated in time with the state-space
    form (scipy.signal.lsim, first-order hold, dt = 1 ms): after the transient has decayed
    (damping ratio ~0.25 at ~1 Hz, 30 s) the body heave amplitude and phase equal the frequency
    response |H| and arg H. The time discretisation error is of order (w dt)^2 / 12 = 7e-6 of the
    amplitude at 1.5 Hz (the transient has decayed to below 1e-20); tolerance 5e-5 relative."""
    from scipy import signal

    car = _car(
        front_unsprung_mass=90.0,
        rear_unsprung_mass=80.0,
        front_tyre_stiffness=4e5,
        rear_tyre_stiffness=4e5,
        front_tyre_damping=100.0,
        rear_tyre_damping=100.0,
    )
    f0, speed, amplitude = 1.5, 10.0, 0.01
    delay = car.wheelbase / speed
    t = np.arange(0.0, 30.0, 1e-3)
    w = 2 * np.pi * f0
    ramp = np.clip(t / 2.0, 0.0, 1.0)  # soft start; the ramp has ended long before the end
    front = amplitude * np.sin(w * t) * ramp
    rear = amplitude * np.sin(w * (t - delay)) * np.clip((t - delay) / 2.0, 0.0, 1.0)
    front_rate = np.gradient(front, t)
    rear_rate = np.gradient(rear, t)
    ss = car.state_space()
    system = signal.StateSpace(ss.a, ss.b, ss.c, ss.d)
    _, y, _ = signal.lsim(system, np.column_stack([front, rear, front_rate, rear_rate]), t)
    h = car.frequency_response([f0], speed)["z"][0]
    expected = amplitude * np.abs(h) * np.sin(w * t + np.angle(h))
    last = t > 25.0
    assert np.max(np.abs(y[last, 0] - expected[last])) < 5e-5 * amplitude * np.abs(h)
    assert ss.states[:2] == ("z", "pitch") and ss.inputs == (
        "w_front",
        "w_rear",
        "w_front_rate",
        "w_rear_rate",
    )


@settings(max_examples=60, deadline=None)
@given(
    m=st.floats(200.0, 30000.0),
    a=st.floats(0.3, 3.0),
    b=st.floats(0.3, 3.0),
    kf=st.floats(1e4, 2e6),
    kr=st.floats(1e4, 2e6),
)
def test_unit_dynamic_index_decouples_the_ends(m, a, b, kf, kr):
    """For any car with DI = 1 the two body frequencies are those of the independent front and rear
    ends (Rehnberg2008, section 4.1, figure 7b vs figure 8), and the modes are M-orthonormal.
    Tolerance 1e-9 relative (eigen-solve round-off for stiffness ratios up to 200)."""
    car = HalfCar(
        sprung_mass=m,
        pitch_inertia=m * a * b,
        cg_to_front=a,
        cg_to_rear=b,
        front_stiffness=kf,
        rear_stiffness=kr,
    )
    modes = car.modes()
    np.testing.assert_allclose(modes.frequencies, sorted(car.end_frequencies()), rtol=1e-9)
    np.testing.assert_allclose(modes.shapes.T @ car.mass_matrix() @ modes.shapes, np.eye(2), atol=1e-9)
