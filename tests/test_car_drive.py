"""Driving the full car (roadload.car.simulate) against the laws it must keep.

References: Newton's second law for the whole car on a level road at constant speed (the four tyres'
vertical forces carry the weight: the chassis' vertical acceleration averages out); the final-value
theorem for the PI speed controller (zero steady-state speed error); the steady-state kinematics of a rigid
body on a circle (a_y = v r); the run's names against the corner templates' (every joint, bushing and element
of every corner, ``<corner>.<element>``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from roadload import car
from roadload.car._control import ConstantRadius
from roadload.car._drive import simulate
from roadload.car._roads import RoadEvent, event_surface
from roadload.errors import InputError

VEHICLE = Path(__file__).resolve().parents[1] / "examples" / "models" / "vehicle_saloon.toml"
G = 9.81


@pytest.fixture(scope="module")
def saloon():
    return car.build_vehicle(car.load_vehicle(VEHICLE))


@pytest.fixture(scope="module")
def level_run(saloon):
    road = event_surface(60.0, 0.02, [], 1.56, lead_in=5.0)
    return simulate(saloon, road, 3.0, 1e-3, speed=10.0)


def test_level_road_carries_the_weight_at_the_speed(saloon, level_run):
    """Over the last second of 3 s the four vertical tyre forces sum to the weight (mean, 1e-4: at speed the
    tyres take up the toe and camber forces the statics do not have, which sets off a bounce of 40 N, 0.3 %,
    decayed to about 1 N by then) and the mean speed is the target (PI: 1e-3)."""
    last = slice(-1000, None)
    total = sum(level_run.tyres[c]["fz"][last] for c in saloon.corners)
    assert np.mean(total) == pytest.approx(saloon.total_mass * G, rel=1e-4)
    assert np.mean(level_run.motion["speed"][last]) == pytest.approx(10.0, rel=1e-3)
    # the front/rear split of the vertical loads is the file's 55 % (the car's own statics, 0.1 %)
    front = np.mean(level_run.tyres["fl"]["fz"][last] + level_run.tyres["fr"]["fz"][last])
    assert front / np.mean(total) == pytest.approx(0.55, rel=1e-3)


def test_every_part_of_every_corner_is_reported(saloon, level_run):
    """Each corner's template names (Vehicle.names) are in the run as <corner>.<element>, with axial for
    links and force elements; the wheel-centre motion of every corner has the corner drive's channels."""
    for corner in saloon.corners:
        for name in saloon.names[corner].values():
            if name in saloon.model.bodies:
                continue  # a body (the wheel, an arm), not a load
            assert name in level_run, name
        assert level_run[f"{corner}.spring"].names[-1] == "axial"
        expected = ("wheel_center_x", "wheel_center_y", "wheel_center_z") + (("rack",) if corner[0] == "f" else ())
        assert level_run.wheel_centers[corner].names == expected
    assert "front_arb.bar" in level_run and "rear_arb.bar" in level_run
    assert set(level_run.accelerations) == set(saloon.points)


def test_steady_circle(saloon):
    """Constant radius 40 m at 12 m/s (0.37 g): the yaw-rate feedback holds r = v / R (1 %, once the
    PI has settled), and the lateral acceleration is v r, the steady circle's kinematics (1 %)."""
    road = event_surface(80.0, 0.05, [], 1.56, lead_in=5.0)
    grid = type(road)(road.x0, road.dx, -40.0, 20.0, np.zeros((road.z.shape[0], 5)))
    steer = ConstantRadius(40.0, 2.75, start=0.2, ramp=1.0)
    run = simulate(saloon, grid, 5.0, 1e-3, speed=12.0, steer=steer)
    last = slice(-500, None)
    m = run.motion
    speed, yaw_rate = np.mean(m["speed"][last]), np.mean(m["yaw_rate"][last])
    assert yaw_rate == pytest.approx(speed / 40.0, rel=0.01)
    assert np.mean(m["ay"][last]) == pytest.approx(speed * yaw_rate, rel=0.01)
    assert np.mean(m["steer_angle"][last]) > 2.75 / 40.0  # an understeering car needs more than Ackermann


def test_short_road_is_refused_before_the_run(saloon):
    road = event_surface(10.0, 0.02, [], 1.56, lead_in=5.0)
    with pytest.raises(InputError, match="the road covers x .* the run needs"):
        simulate(saloon, road, 3.0, 1e-3, speed=10.0)


def test_braking_event(saloon):
    """12 -> 4 m/s at 4 m/s^2 from 0.5 s: with the profile's deceleration as feed-forward the car follows it
    (mean over the ramp's second half within 2 % of 4 m/s^2; the PI only trims the tyres' slip), the brake
    torque splits 70/30 front/rear, and so do the tyres' longitudinal forces: F_x = T / R_e less the wheels'
    spin-down I_w a / R_e^2 (about 1 % of F_x here), 2 %."""
    from roadload.car._control import SpeedProfile

    road = event_surface(60.0, 0.02, [], 1.56, lead_in=5.0)
    run = simulate(saloon, road, 2.5, 1e-3, speed=SpeedProfile.braking(12.0, 4.0, start=0.5, final_speed=4.0))
    window = slice(1500, 2500)
    m = run.motion
    assert np.mean(m["ax"][window]) == pytest.approx(-4.0, rel=0.02)
    front = np.mean(run.tyres["fl"]["fx"][window] + run.tyres["fr"]["fx"][window])
    rear = np.mean(run.tyres["rl"]["fx"][window] + run.tyres["rr"]["fx"][window])
    assert front / (front + rear) == pytest.approx(0.7, rel=0.02)
    assert np.all(m["wheel_torque"][window] < 0)


def test_a_failed_block_is_redone_in_finer_steps(saloon, monkeypatch):
    """A block the time loop cannot take (forced here, on a 20 mm bump under the front-left wheel) is redone
    in steps five times finer from its start and the run goes on. Against the same run uninterrupted (an
    independent second integration): identical before the block; over the block and 40 ms after it within
    5e-3 of the corner's largest load (the lower ball joint's 5 kN peak; 1.3e-3 measured: the restarts of the
    generalized-alpha history at the block's start and end each set off a transient of a few steps, 7 N in the
    upper ball joint, which rho_inf = 0.8 damps); after that within 1e-3 of each channel's own peak (5e-4
    measured: the two integrations' discretisation errors at 1 ms and 0.2 ms on the bump). 40 ms, not the
    30 ms of the steady-state tyres: the relaxed tyres damp the steering's 80 Hz mode less (a steady-state
    tyre's lateral force followed the wheel's steer rate at once, a damper C_alpha / V; the relaxed one puts
    the carcass spring C_y in series with it), so the restart's transient in the tie rod (0.3 N, 1.3e-3 of its
    240 N peak at 30 ms) takes 40 ms to fall below 1e-3 of it. The tyres' transient slip memory is carried
    into the finer loop and back (TimeLoop.tyre_memory)."""
    from roadload.errors import SolverError
    from roadload.mbs._timeloop import TimeLoop

    road = event_surface(30.0, 0.01, [RoadEvent("bump", 4.0, 0.6, 0.02, track="left")], 1.56, lead_in=5.0)
    reference = simulate(saloon, road, 1.0, 1e-3, speed=10.0)
    original = TimeLoop._advance_rows  # the blocks' entry (the car's and TimeLoop.advance's)
    armed = [True]

    def failing(self, *args, **kwargs):
        if armed[0] and self.steps_done >= 400:
            armed[0] = False
            raise SolverError("a block the loop cannot take")
        return original(self, *args, **kwargs)

    monkeypatch.setattr(TimeLoop, "_advance_rows", failing)
    redone = simulate(saloon, road, 1.0, 1e-3, speed=10.0)
    assert not armed[0]
    largest = np.max(reference["fl.lca_outer"]["magnitude"])
    for element in ("fl.lca_outer", "fl.uca_outer", "fl.tierod", "fl.spring", "rl.spring", "fl.tyre"):
        ours, theirs = redone[element]["magnitude"], reference[element]["magnitude"]
        np.testing.assert_array_equal(ours[:401], theirs[:401])
        assert np.max(np.abs(ours[401:450] - theirs[401:450])) <= 5e-3 * largest, element
        assert np.max(np.abs(ours[450:] - theirs[450:])) <= 1e-3 * np.max(np.abs(theirs)), element


def test_steady_turn_load_transfer_against_the_steady_state_solution(saloon):
    """Half a g on a 40 m circle (14 m/s): the lateral load transfer per axle against an independent second
    method, the car's steady turn solved as a static problem in the frame turning with it (car.steady_turn:
    the same tyres at their own slips, d'Alembert's centripetal loads, the wheels' gyroscopic moments), at the
    run's measured speed and v r. Within 0.3 % per axle (the last 0.5 s mean of a run whose PIs still trim;
    0.01 % front and 0.003 % rear measured)."""
    from roadload.car._roads import RoadGrid

    radius, a_y = 40.0, 0.5 * G
    speed = float(np.sqrt(a_y * radius))
    grid = RoadGrid(-5.0, 0.1, -45.0, 5.0, np.zeros((1100, 20)))
    run = simulate(saloon, grid, 6.0, 1e-3, speed=speed, steer=ConstantRadius(radius, 2.75, start=0.2, ramp=1.5))
    last = slice(-500, None)
    m = run.motion
    fz = {c: np.mean(run.tyres[c]["fz"][last]) for c in saloon.corners}
    v, r = float(np.mean(m["speed"][last])), float(np.mean(m["yaw_rate"][last]))
    steady = car.steady_turn(saloon, v, v * r).load_transfer()
    assert 0.5 * (fz["fr"] - fz["fl"]) == pytest.approx(steady["front"], rel=3e-3)
    assert 0.5 * (fz["rr"] - fz["rl"]) == pytest.approx(steady["rear"], rel=3e-3)


#: channels of a load or a tyre signal that change sign in the mirror image y -> -y (a polar vector's y, an
#: axial vector's x and z); the others (fx, fz, my, magnitude, axial, slips along x) keep theirs
MIRRORED = {"fy", "mx", "mz", "wheel_center_y", "alpha", "gamma"}


def _mirror_mismatch(left, right) -> float:
    """Largest |left - mirror(right)| over the shared channels, as a fraction of the signal's own peak."""
    worst = 0.0
    for ch in left.names:
        a, b = np.asarray(left[ch]), np.asarray(right[ch])
        b = -b if ch in MIRRORED else b
        scale = max(float(np.max(np.abs(a))), 1e-300)
        if scale > 1e-9:
            worst = max(worst, float(np.max(np.abs(a - b))) / scale)
    return worst


def test_a_symmetric_car_on_a_symmetric_road_loads_both_sides_alike(saloon):
    """Mirror symmetry (the law a load history's sign convention must keep): the saloon, built left-right
    symmetric (the right corners the mirror images of the left), driven straight over a bump laid across
    both wheel paths, loads the left and right corners as mirror images at every instant: each element's
    fx, fz, my, magnitude and axial force equal, its fy, mx, mz opposite (chassis axes); the tyres and the
    wheel-centre motions likewise; the car neither rolls nor yaws. Tolerance 1e-6 of each channel's peak:
    the only asymmetry is round-off and the Newton tolerance of the two sides' equations, solved as one
    system, that a bump 20 mm high does not amplify by more than a few hundred. The run takes the Newton
    tolerance 1e-10 (the default 1e-8 lets most steps stop after one correction with a residual just under
    it, not mirrored between the sides: 6.5e-6 of a channel's peak measured, the solver's freedom rather
    than the model's symmetry, which is what this test checks)."""
    road = event_surface(30.0, 0.01, [RoadEvent("bump", 4.0, 0.6, 0.02, track="both")], 1.56, lead_in=5.0)
    run = simulate(saloon, road, 1.0, 1e-3, speed=10.0, tol=1e-10)
    worst = {}
    for left, right in (("fl", "fr"), ("rl", "rr")):
        loads_l, loads_r = run.corner(left), run.corner(right)
        assert sorted(loads_l) == sorted(loads_r)
        for name in loads_l:
            worst[f"{left}.{name}"] = _mirror_mismatch(loads_l[name], loads_r[name])
        worst[f"tyre_{left}"] = _mirror_mismatch(run.tyres[left], run.tyres[right])
        worst[f"wheel_center_{left}"] = _mirror_mismatch(run.wheel_centers[left], run.wheel_centers[right])
    for bar in ("front_arb", "rear_arb"):
        side = "fl" if bar == "front_arb" else "rl"
        other = "fr" if side == "fl" else "rr"
        for part in ("link", "pivot"):
            worst[f"{bar}.{side}_{part}"] = _mirror_mismatch(run.loads[f"{bar}.{side}_{part}"],
                                                             run.loads[f"{bar}.{other}_{part}"])
    assert max(worst.values()) < 1e-6, sorted(worst.items(), key=lambda kv: -kv[1])[:5]
    # the bump pitches and heaves the car; it must not roll or yaw it
    assert np.max(np.abs(run.motion["roll"])) < 1e-6 * np.max(np.abs(run.motion["pitch"]))
    assert np.max(np.abs(run.motion["yaw"])) < 1e-6 * np.max(np.abs(run.motion["pitch"]))
