"""Linearised wheel loader (null space of Phi_q, engine's K and C) against independent models.

* roadload.vehicle.HalfCar of the same parameters (Rehnberg2008, fig. 8): with the boom and cab fixed
  and the tyres' horizontal springs made negligible (the extra DOFs removed), bounce and pitch
  agree once the half car gets the one term it lacks, the pendulum (geometric) stiffness
  -W (z_cg - z_wc) of vertical wheel forces acting below the CG: 0.8-6.6 % of the pitch
  stiffness here (checked: without it the pitch differs by up to 5 %).
* [Rehnberg2008] sec. 4.4 / eq. 5: loaded vs unloaded, constant-mass gas springs stiffen (k ~ N^2)
  and raise the bounce frequency; constant-volume ones (k ~ N) keep it nearly constant.
* The articulated single-track reduction's critical speeds.
"""

from pathlib import Path

import numpy as np
import pytest
from scipy import linalg

from roadload.models.wheel_loader._model import build_wheel_loader, load_wheel_loader
from roadload.models.wheel_loader._modes import equivalent_half_car, ride_modes, single_track, static_state
from roadload.vehicle._olley import olley_check

MODEL = Path(__file__).parent.parent / "examples" / "models" / "wheel_loader.toml"


@pytest.fixture(scope="module")
def spec():
    return load_wheel_loader(MODEL)


@pytest.mark.parametrize(("suspended", "loaded"), [(False, False), (False, True), (True, False), (True, True)])
def test_linearised_model_agrees_with_the_half_car(spec, suspended, loaded):
    """Rigid attachments, horizontal tyre springs x 1e-3. Bounce: 1 % (the unsprung-mass and
    roll-axle DOFs that remain couple weakly; measured <= 0.6 %). Pitch: 2 % after adding the
    pendulum term to the half car's K_theta_theta (without it the unsuspended case differs by
    0.5 %, the suspended by 5 %); the residual (1.5 % at most) is the axles pitching with the
    frame in the 3-D model (guided axles), which the half car's point axles do not."""
    wl = build_wheel_loader(spec, suspended=suspended, loaded=loaded, rigid_attachments=True,
                            horizontal_tyre_scale=1e-3)
    modes = ride_modes(wl)
    car = equivalent_half_car(wl, unsprung=suspended)
    state, _ = static_state(wl)
    cm = wl.system.model
    weight = cm.masses.sum() * 9.81
    z_cg = cm.masses @ state.r[:, 2] / cm.masses.sum()
    z_wc = state.r[cm.index("front_axle"), 2]
    k = car.stiffness_matrix().copy()
    k[1, 1] -= weight * (z_cg - z_wc)
    omega2, shapes = linalg.eigh(k, car.mass_matrix())
    freq = np.sqrt(omega2) / (2 * np.pi)
    # body modes: the two lowest; pitch the one with the larger theta share
    body = np.argsort(freq)[:2]
    pitch_share = [shapes[1, j] ** 2 * car.pitch_inertia for j in body]
    pitch = freq[body[int(np.argmax(pitch_share))]]
    bounce = freq[body[int(np.argmin(pitch_share))]]
    assert modes.bounce == pytest.approx(bounce, rel=0.01)
    assert modes.pitch == pytest.approx(pitch, rel=0.02)
    # and without the extra term the bounce is still the half car's own
    assert modes.bounce == pytest.approx(car.body_modes().bounce_frequency, rel=0.01)


def test_gas_spring_load_dependence(spec):
    """[Rehnberg2008] sec. 4.4: loaded (28 t, most of the payload on the front axle) vs unloaded (22 t).
    Constant mass: k_lin = kappa N^2 / (p0 V0) with p0 V0 fixed, the bounce frequency must rise
    (by > 10 %: the front axle load triples, (N1/N0)^(1/(2 kappa)) = 1.5 for the front end).
    Constant volume: k ~ N, frequencies nearly unchanged: bounce within 5 % (the tyre in series
    does not scale with load, and the load moves forward, so not exactly constant)."""
    un = ride_modes(build_wheel_loader(spec, suspended=True))
    cm = ride_modes(build_wheel_loader(spec, suspended=True, loaded=True, gas_spring="constant_mass"))
    cv = ride_modes(build_wheel_loader(spec, suspended=True, loaded=True, gas_spring="constant_volume"))
    assert cm.bounce > 1.10 * un.bounce
    assert cv.bounce == pytest.approx(un.bounce, rel=0.05)
    assert cm.bounce > cv.bounce
    # the half-car end frequencies (independent of the mode naming): front end of the
    # constant-volume spring stays within 5 %, the constant-mass one rises by > 15 % (the spring
    # alone: (N1/N0)^(1/(2 kappa)) = 1.50; the tyre in series, about as stiff as the loaded
    # spring, takes part of the rise: measured 1.21)
    f_un = equivalent_half_car(build_wheel_loader(spec, suspended=True)).end_frequencies()
    f_cm = equivalent_half_car(build_wheel_loader(spec, suspended=True, loaded=True)).end_frequencies()
    cv_loader = build_wheel_loader(spec, suspended=True, loaded=True, gas_spring="constant_volume")
    f_cv = equivalent_half_car(cv_loader).end_frequencies()
    assert f_cm[0] > 1.15 * f_un[0]
    # constant volume: k / N = kappa A / V0 is load-independent (eq. 5 with V0 fixed), so the
    # spring alone keeps the end frequency sqrt(k g / N); what changes it is only the tyre in
    # series, by sqrt((1 + k0/kt) / (1 + k1/kt)) (front: 0.918). Tolerance 1e-9 (round-off).
    kt = 2.0 * spec.tyres["vertical_stiffness"]
    un_loader = build_wheel_loader(spec, suspended=True)
    for end, i in (("front", 0), ("rear", 1)):
        k0 = sum(s.linear_stiffness for n, s in un_loader.struts.items() if n.startswith(f"gas_{end}"))
        k1 = sum(s.linear_stiffness for n, s in cv_loader.struts.items() if n.startswith(f"gas_{end}"))
        assert f_cv[i] / f_un[i] == pytest.approx(np.sqrt((1 + k0 / kt) / (1 + k1 / kt)), rel=1e-9)


def test_olley_rules_and_suspension_lowers_bounce(spec):
    """Olley (Rehnberg2008, sec. 3.2): the suspended loader's bounce and pitch are below 1.3 Hz, the
    unsuspended one's bounce is not (tyres only: ~2 Hz, [Rehnberg2008] ch. 1)."""
    sus = ride_modes(build_wheel_loader(spec, suspended=True))
    uns = ride_modes(build_wheel_loader(spec))
    assert sus.bounce < 1.3 and sus.pitch < 1.3
    assert uns.bounce > 1.3
    rules = {rule.name: rule.passed for rule in olley_check(sus.bounce, sus.pitch)}
    assert rules["max_frequency"] and rules["min_frequency"]
    assert not {rule.name: rule.passed for rule in uns.olley()}["max_frequency"]
    # the roll-lateral mode of the suspended loader (anti-roll springs plus the tyres' lateral
    # compliance) is above 1.3 Hz: Olley's roll rule is not met (reported, a design finding)
    assert sus.roll > 1.3


def test_single_track_critical_speeds(spec):
    """The articulated single-track reduction: masses of the two units add up to the vehicle's,
    and the folding / snaking speeds found by ArticulatedVehicle are far above the loader's
    working speeds (< 40 km/h): stable at 15 km/h."""
    av = single_track(build_wheel_loader(spec))
    assert av.front_mass + av.rear_mass == pytest.approx(22000.0)
    critical = av.critical_speeds(40.0)
    assert np.max(av.eigenvalues(15 / 3.6).real) < 0.0
    assert critical.snaking is None or critical.snaking > 15 / 3.6
    assert critical.folding is None or critical.folding > 15 / 3.6


@pytest.mark.parametrize(("suspended", "loaded", "tol_bounce", "tol_pitch"),
                         [(False, False, 0.03, 0.03), (False, True, 0.04, 0.12),
                          (True, False, 0.03, 0.12), (True, True, 0.06, 0.12)])
def test_full_model_against_the_half_car(spec, suspended, loaded, tol_bounce, tol_pitch):
    """The full model (boom on its cylinder, cab on mounts, horizontal tyre springs) against the
    same half car. Tolerances from the extra DOFs, each shown by removing it (the rigid test
    above closes the gap to <= 2 %): the loaded boom on the lift-cylinder compliance (~2.3 Hz
    with the payload) pulls the unsuspended pitch down by ~8 %; the tyres' longitudinal springs
    at the ground, 1.4 m below the sprung CG, add k_x h^2 ~ 0.4 MN m/rad to a suspended pitch
    stiffness of ~2 MN m/rad (+10 % in frequency); bounce moves by the cab and boom masses
    riding on their own springs (2-5 %)."""
    wl = build_wheel_loader(spec, suspended=suspended, loaded=loaded)
    modes = ride_modes(wl)
    body = equivalent_half_car(wl, unsprung=suspended).body_modes()
    assert modes.bounce == pytest.approx(body.bounce_frequency, rel=tol_bounce)
    assert modes.pitch == pytest.approx(body.pitch_frequency, rel=tol_pitch)
    if suspended:
        stiff = build_wheel_loader(spec, suspended=True, loaded=loaded, horizontal_tyre_scale=1e-3)
        assert abs(ride_modes(stiff).pitch / body.pitch_frequency - 1) < abs(modes.pitch / body.pitch_frequency - 1)


def test_single_track_softer_steering_snakes_earlier(spec):
    """[Rehnberg2008] sec. 3.3 (Crolla and Horton): high steering stiffness and damping raise the
    lateral stability. The loader's reduction with K_R = 5e6 N m/rad does not snake below
    60 km/h; with a hydraulic flexibility 25x softer (2e5, C_R 2e3) it snakes at a few km/h,
    and softer still (5e4, 5e2) earlier."""
    import dataclasses

    av = single_track(build_wheel_loader(spec))
    speeds = []
    for k in (5e6, 2e5, 5e4):
        critical = dataclasses.replace(av, steering_stiffness=k, steering_damping=k / 100).critical_speeds(60 / 3.6)
        speeds.append(np.inf if critical.snaking is None else critical.snaking)
    assert speeds[0] == np.inf
    assert speeds[2] < speeds[1] < np.inf
