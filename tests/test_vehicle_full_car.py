"""Full car (7 DOF): eigenfrequencies against the half car and an energy assembly; random-road
response with correlated left/right tracks against closed forms."""

import numpy as np
import pytest

from roadload.errors import InputError
from roadload.vehicle._full_car import FullCar
from roadload.vehicle._half_car import HalfCar

CAR = dict(
    sprung_mass=1400.0,
    pitch_inertia=2200.0,
    roll_inertia=500.0,
    cg_to_front=1.15,
    cg_to_rear=1.55,
    front_track=1.55,
    rear_track=1.5,
    front_stiffness=25e3,
    rear_stiffness=28e3,
    front_damping=1.8e3,
    rear_damping=1.9e3,
    front_unsprung_mass=40.0,
    rear_unsprung_mass=38.0,
    front_tyre_stiffness=220e3,
    rear_tyre_stiffness=210e3,
    front_tyre_damping=50.0,
    rear_tyre_damping=50.0,
)


def _half_car():
    """The equivalent half car: axle values are twice the wheel values (symmetric car)."""
    c = CAR
    return HalfCar(
        sprung_mass=c["sprung_mass"],
        pitch_inertia=c["pitch_inertia"],
        cg_to_front=c["cg_to_front"],
        cg_to_rear=c["cg_to_rear"],
        front_stiffness=2 * c["front_stiffness"],
        rear_stiffness=2 * c["rear_stiffness"],
        front_damping=2 * c["front_damping"],
        rear_damping=2 * c["rear_damping"],
        front_unsprung_mass=2 * c["front_unsprung_mass"],
        rear_unsprung_mass=2 * c["rear_unsprung_mass"],
        front_tyre_stiffness=2 * c["front_tyre_stiffness"],
        rear_tyre_stiffness=2 * c["rear_tyre_stiffness"],
        front_tyre_damping=2 * c["front_tyre_damping"],
        rear_tyre_damping=2 * c["rear_tyre_damping"],
    )


def _symmetric_frequencies(car: FullCar) -> np.ndarray:
    """Frequencies of the modes that do not roll (left and right wheels in phase)."""
    modes = car.modes()
    shapes = modes.shapes
    symmetric = (
        (np.abs(shapes[2]) < 1e-9)
        & np.isclose(shapes[3], shapes[4], atol=1e-9)
        & np.isclose(shapes[5], shapes[6], atol=1e-9)
    )
    return np.sort(modes.frequencies[symmetric])


@pytest.mark.parametrize("bars", [(0.0, 0.0), (15e3, 5e3)])
def test_symmetric_modes_equal_half_car(bars):
    """For a left/right symmetric car the heave-pitch modes (no roll, wheels in phase) are those of
    the half car with doubled axle values, with or without anti-roll bars (a bar acts only on
    left-right differences). Tolerance 1e-10 (two eigen-solves)."""
    car = FullCar(**CAR, front_antiroll_stiffness=bars[0], rear_antiroll_stiffness=bars[1])
    np.testing.assert_allclose(_symmetric_frequencies(car), _half_car().modes().frequencies, rtol=1e-10)


def _energy_hessian(energy, n, h=1e-3):
    hess = np.zeros((n, n))
    eye = np.eye(n) * h
    for i in range(n):
        for j in range(n):
            hess[i, j] = (
                energy(eye[i] + eye[j])
                - energy(eye[i] - eye[j])
                - energy(-eye[i] + eye[j])
                + energy(-eye[i] - eye[j])
            ) / (4 * h * h)
    return hess


def test_eigenfrequencies_against_energy_assembly():
    """K from the Hessian of the potential energy written from the corner deflections
    d_i = z - x_i theta + y_i phi - z_i, the tyre deflections and the bar energy
    K_arb/2 ((d_l - d_r)/t)^2; all 7 frequencies to 1e-9 relative (finite-difference round-off)."""
    c = {**CAR, "front_antiroll_stiffness": 15e3, "rear_antiroll_stiffness": 5e3}
    car = FullCar(**c)
    a, b, tf, tr = c["cg_to_front"], c["cg_to_rear"], c["front_track"], c["rear_track"]
    xy = [(a, tf / 2), (a, -tf / 2), (-b, tr / 2), (-b, -tr / 2)]
    k = [c["front_stiffness"]] * 2 + [c["rear_stiffness"]] * 2
    kt = [c["front_tyre_stiffness"]] * 2 + [c["rear_tyre_stiffness"]] * 2

    def potential(q):
        z, th, ph = q[:3]
        d = [z - x * th + y * ph - q[3 + i] for i, (x, y) in enumerate(xy)]
        springs = sum(0.5 * k[i] * d[i] ** 2 + 0.5 * kt[i] * q[3 + i] ** 2 for i in range(4))
        bars = 0.5 * 15e3 * ((d[0] - d[1]) / tf) ** 2 + 0.5 * 5e3 * ((d[2] - d[3]) / tr) ** 2
        return springs + bars

    stiff = _energy_hessian(potential, 7)
    omega2 = np.sort(np.linalg.eigvals(np.linalg.solve(car.mass_matrix(), stiff)).real)
    np.testing.assert_allclose(car.modes().frequencies, np.sqrt(omega2) / (2 * np.pi), rtol=1e-9)
    np.testing.assert_allclose(car.stiffness_matrix(), stiff, rtol=1e-8, atol=1e-4)


def test_antiroll_bar_raises_roll_frequency_only():
    """A stiffer bar raises the lowest rolling mode and leaves the symmetric modes as they are."""
    soft, stiff = FullCar(**CAR), FullCar(**CAR, front_antiroll_stiffness=20e3)

    def roll_frequency(car):
        modes = car.modes()
        rolling = np.abs(modes.shapes[2]) > 1e-9
        return np.min(modes.frequencies[rolling])

    assert roll_frequency(stiff) > roll_frequency(soft)
    np.testing.assert_allclose(_symmetric_frequencies(stiff), _symmetric_frequencies(soft), rtol=1e-10)


def test_random_road_left_right_coherence():
    """Identical tracks (coherence 1): no roll, and the heave PSD is |H_z|^2 S of the half car
    on one track with the same wheelbase delay. Independent tracks (coherence 0): the heave sees
    the mean of two independent tracks, PSD |H_z|^2 S / 2. Tolerance 1e-10 relative."""
    car = FullCar(**CAR)
    f = np.linspace(0.2, 25.0, 120)
    speed = 12.0
    psd = 1e-4 / (1.0 + f**2)
    h_half = _half_car().frequency_response(f, speed)["z"]
    np.testing.assert_allclose(
        _half_car().response_psd(f, speed, psd)["z"], np.abs(h_half) ** 2 * psd, rtol=1e-14
    )
    same = car.response_psd(f, speed, psd, coherence=1.0)
    np.testing.assert_allclose(same["z"], np.abs(h_half) ** 2 * psd, rtol=1e-10)
    assert np.max(same["roll"]) < 1e-20
    independent = car.response_psd(f, speed, psd, coherence=0.0)
    np.testing.assert_allclose(independent["z"], np.abs(h_half) ** 2 * psd / 2, rtol=1e-10)
    assert np.min(independent["roll"]) > 0.0


def test_cross_spectrum_is_hermitian():
    car = FullCar(**CAR)
    s = car.road_cross_spectrum([1.0, 3.0], 10.0, 1e-4, coherence=0.4)
    np.testing.assert_allclose(s, np.conj(np.transpose(s, (0, 2, 1))), atol=1e-20)
    assert s[0, 0, 1] == pytest.approx(0.4e-4)


def test_bad_input():
    with pytest.raises(InputError, match="roll_inertia"):
        FullCar(**{**CAR, "roll_inertia": 0.0})
    with pytest.raises(InputError, match="coherence"):
        FullCar(**CAR).response_psd([1.0], 10.0, 1e-4, coherence=1.5)


def test_roll_frequency_with_rigid_tyres_closed_form():
    """With tyres 1e5 times stiffer than the springs the wheels stay on the road and the roll mode
    of a symmetric car is the single DOF sqrt(K_phi / Ixx) / 2 pi with
    K_phi = k_f t_f^2 / 2 + k_r t_r^2 / 2 + K_arb,f + K_arb,r. The wheel deflection share k/kt
    = 2.5e-6 sets the tolerance 1e-5 relative. Heave and pitch equal those of the
    closed form of the coupled 2-DOF half car on the same springs (2 k per axle)."""
    rigid = {
        **CAR,
        "front_tyre_stiffness": 2.5e9,
        "rear_tyre_stiffness": 2.8e9,
        "front_antiroll_stiffness": 12e3,
        "rear_antiroll_stiffness": 4e3,
    }
    car = FullCar(**rigid)
    k_phi = 25e3 * 1.55**2 / 2 + 28e3 * 1.5**2 / 2 + 12e3 + 4e3
    f = car.body_frequencies()
    assert f["roll"] == pytest.approx(np.sqrt(k_phi / 500.0) / (2 * np.pi), rel=1e-5)
    two_dof = HalfCar(
        sprung_mass=1400.0,
        pitch_inertia=2200.0,
        cg_to_front=1.15,
        cg_to_rear=1.55,
        front_stiffness=50e3,
        rear_stiffness=56e3,
    ).body_modes()
    assert f["heave"] == pytest.approx(two_dof.bounce_frequency, rel=1e-5)
    assert f["pitch"] == pytest.approx(two_dof.pitch_frequency, rel=1e-5)
    names = [r.name for r in car.olley_check()]
    assert names == ["max_frequency", "min_frequency", "pitch_bounce_ratio", "roll_close"]
