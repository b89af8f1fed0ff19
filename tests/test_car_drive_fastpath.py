"""The full car's driver blocks on the time loop's private entry (TimeLoop._advance_rows, the whole run's input
rows built once in roadload.car._drive.simulate) against the loop's public, checked path.

References: TimeLoop.advance, which builds and checks a block's drive, road and torque rows itself from
(s, s') and the wheel torques (an independent construction of the kernel's input layout: the vertical
tyres' road columns, then the torques; their rates zero); and the per-block numpy expressions the driver's
helpers replaced (the rack's cubic Hermite evaluated on arrays, interp of a one-knot table, the chassis'
forward speed as numpy's dot of the unit heading and the velocity). Bit for bit
(np.array_equal): the same IEEE operations in the same order must give the same numbers.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from roadload import car
from roadload.car._control import LaneKeeper, SpeedProfile
from roadload.car._drive import _chassis_speed, _heading, _rack_block
from roadload.car._roads import belgian_block_surface
from roadload.mbs._timeloop import TimeLoop

VEHICLE = Path(__file__).resolve().parents[1] / "examples" / "models" / "vehicle_saloon.toml"
SPEED = 30.0 / 3.6


@pytest.fixture(scope="module")
def saloon():
    return car.build_vehicle(car.load_vehicle(VEHICLE))


def _arrays(run) -> dict:
    """Every history of a run by name: loads, accelerations, wheel centres, tyres, motion, monitor."""
    out = {f"{group}/{name}": sig.data for group in ("loads", "accelerations", "wheel_centers", "tyres")
           for name, sig in getattr(run, group).items()}
    out["motion"], out["monitor"] = run.motion.data, run.monitor.data
    return out


def test_the_driver_blocks_equal_the_public_advance(saloon, monkeypatch):
    """0.25 s on pave at 30 km/h under the lane keeper (a steered rack, torques changing every block, one short
    last block of 5 steps): the run whose blocks enter the loop on the prebuilt rows, and the same run whose
    blocks go through TimeLoop.advance (rows rebuilt and checked from the block's rack and torques, the road
    columns and all rates made by the loop, not by the car), give every output array bit for bit."""
    road = belgian_block_surface(12.0, 0.01, 1, 1.56, x0=2.0, lead_in=5.75)
    fast = car.simulate(saloon, road, 0.255, 1e-3, speed=SPEED, steer=LaneKeeper(2.75))

    original = TimeLoop._advance_rows
    inside = [False]
    blocks = []

    def public(loop, s, sd, road_z, road_v, out, monitor, keep):
        if inside[0]:  # TimeLoop.advance's own call of the entry
            return original(loop, s, sd, road_z, road_v, out, monitor, keep)
        torques = len(loop.system.torques)
        blocks.append(s.shape[0])
        inside[0] = True
        try:
            loop.advance((s.copy(), sd.copy()), None, road_z[:, road_z.shape[1] - torques:].copy(), out=out,
                         monitor=monitor, keep=keep)
        finally:
            inside[0] = False

    monkeypatch.setattr(TimeLoop, "_advance_rows", public)
    checked = car.simulate(saloon, road, 0.255, 1e-3, speed=SPEED, steer=LaneKeeper(2.75))
    assert blocks == [10] * 25 + [5]
    assert np.ptp(fast.motion["rack"]) > 0 and np.ptp(fast.motion["wheel_torque"]) > 0  # both inputs move
    ours, theirs = _arrays(fast), _arrays(checked)
    assert ours.keys() == theirs.keys()
    for name, data in ours.items():
        assert np.array_equal(data, theirs[name]), name


@pytest.mark.parametrize("n", [10, 7, 1])
def test_the_rack_cubic_is_the_array_expression(n):
    """The rack's travel and rate over a block (Python floats over a cached basis) against the cubic Hermite
    evaluated on numpy arrays as each block did before, bit for bit."""
    rng = np.random.default_rng(n)
    step = 1e-3
    for start, start_rate, target in rng.standard_normal((20, 3)) * [0.01, 0.2, 0.01]:
        span = n * step
        slope = (target - start) / span
        tau = np.arange(1, n + 1) / n
        travel = ((2 * tau**3 - 3 * tau**2 + 1) * start + (tau**3 - 2 * tau**2 + tau) * span * start_rate
                  + (3 * tau**2 - 2 * tau**3) * target + (tau**3 - tau**2) * span * slope)
        rate = ((6 * tau**2 - 6 * tau) * start / span + (3 * tau**2 - 4 * tau + 1) * start_rate
                + (6 * tau - 6 * tau**2) * target / span + (3 * tau**2 - 2 * tau) * slope)
        ours, ours_rate = _rack_block(start, start_rate, target, n, step)
        assert np.array_equal(ours, travel) and np.array_equal(ours_rate, rate)


def test_one_knot_tables_are_interp():
    """A constant speed profile and a constant lane offset answer without interp's call what interp answers
    (its value everywhere, beyond the knot on either side and at it)."""
    profile = SpeedProfile.constant(8.3)
    keeper = LaneKeeper(2.75, path=0.4)
    for t in (-1.0, 0.0, 0.37, 1e9):
        assert profile.speed(t) == float(np.interp(t, profile.times, profile.speeds))
        assert profile.acceleration(t) == 0.0
        assert keeper._lateral_at(t) == float(keeper.lateral(t))


def test_the_forward_speed_is_the_array_expression():
    """The chassis' forward speed and yaw rate (Python floats) against numpy's dot of the unit heading and the
    horizontal velocity as each block computed it before, bit for bit and in the sign of a zero, on random
    attitudes and velocities of four magnitudes (zero among them) and on a level chassis at rest."""
    rng = np.random.default_rng(7)
    attitudes = rng.standard_normal((20000, 4))
    attitudes /= np.linalg.norm(attitudes, axis=1)[:, None]
    velocities = rng.standard_normal((20000, 6)) * rng.choice([0.0, 1e-3, 1.0, 30.0], size=(20000, 1))
    velocities[::7, 0], velocities[::11, 1], velocities[::13, :2] = 0.0, -0.0, -0.0
    attitudes[0], velocities[0] = (1.0, 0.0, 0.0, 0.0), -0.0
    for p, vel in zip(attitudes, velocities):
        hx, hy = _heading(p)
        norm = np.hypot(hx, hy)
        want = (float(np.array([hx / norm, hy / norm]) @ vel[0:2]), float(vel[5]))
        got = _chassis_speed(p, vel)
        assert got == want and np.copysign(1.0, got[0]) == np.copysign(1.0, want[0]), (p, vel)
        assert all(type(x) is float for x in got)
