"""The compiled assembly of a drive's histories (roadload.car._drive_output.vehicle_result) against an
independent second method: the straightforward per-output numpy rotation of the engine's global arrays
(matrix products with the chassis' transposed rotation, numpy's cross and norm), on a short drive of the
saloon over the Belgian block under the lane keeper (the chassis rolls, pitches and yaws by more than 1e-5 rad, so
every term of the rotation counts), in chassis axes and in global axes.

Tolerance: 1e-14 of each channel's peak. A rotated component is a sum of three products; summed in another
order (matmul against the kernels' sequential sums) it differs by a few units in the last place (2.2e-16) of
the largest term, and no term exceeds the channel's peak by more than the rotation's norm (1); the point
accelerations add two cross products of terms of the same size. 1e-14 leaves a factor ~10 over that and is
still 10^5 below any modelling error (a wrong axis, sign or row would be of order 1).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from roadload import car
from roadload.car import _drive
from roadload.car._control import LaneKeeper
from roadload.car._drive_output import LOAD_NAMES, TYRE, WHEEL_CENTER, rotations
from roadload.car._roads import belgian_block_surface
from roadload.signals import Signal

VEHICLE = Path(__file__).resolve().parents[1] / "examples" / "models" / "vehicle_saloon.toml"
SPEED = 30.0 / 3.6
TOLERANCE = 1e-14


@pytest.fixture(scope="module")
def saloon():
    return car.build_vehicle(car.load_vehicle(VEHICLE))


def drive(saloon, frame: str):
    """A 0.3 s drive; the engine's arrays handed to vehicle_result, kept for the second method."""
    captured = {}
    original = _drive.vehicle_result

    def keep(*args):
        captured["args"] = args
        return original(*args)

    road = belgian_block_surface(SPEED * 0.5 + 6.0, 0.01, 1, 1.56, x0=2.0, lead_in=5.75)
    _drive.vehicle_result = keep
    try:
        run = car.simulate(saloon, road, 0.3, 1e-3, speed=SPEED, steer=LaneKeeper(2.75), frame=frame)
    finally:
        _drive.vehicle_result = original
    return run, captured["args"]


def numpy_histories(vehicle, system, names, loads, states, accelerations, commands, frame):
    """The histories the straightforward way, one output at a time."""
    cm = system.model
    c = cm.index(vehicle.chassis)
    rot = rotations(states[:, c, 3:7])
    back = np.swapaxes(rot, 1, 2)  # A^T per step: global -> chassis axes
    rolling = {t.name for t in system.rolling_tyres}
    out = {}
    for i, name in enumerate(names):
        if name.endswith(".slip"):
            continue
        force, moment = loads[:, i, 0:3], loads[:, i, 3:6]
        if frame == "chassis" and name not in rolling:
            force = (back @ force[:, :, None])[:, :, 0]
            moment = (back @ moment[:, :, None])[:, :, 0]
        out[f"loads/{name}"] = np.column_stack([force, moment, np.linalg.norm(force, axis=1), loads[:, i, 6]])
    for tyre in system.rolling_tyres:
        out[f"tyres/{tyre.name.split('.')[0]}"] = np.column_stack(
            [loads[:, names.index(tyre.name), 0:6], loads[:, names.index(f"{tyre.name}.slip"), 0:6]])
    omega, alpha = states[:, c, 10:13], accelerations[:, 6 * c + 3:6 * c + 6]
    for point, (body, where) in vehicle.points.items():
        if body != vehicle.chassis:
            continue
        rho = (rot @ (np.asarray(where, float) - cm.r0[c]))
        a = accelerations[:, 6 * c:6 * c + 3] + np.cross(alpha, rho) + np.cross(omega, np.cross(omega, rho))
        out[f"accelerations/{point}"] = (back @ a[:, :, None])[:, :, 0]
    for corner in vehicle.corners:
        w = cm.index(vehicle.wheels[corner])
        rel = (back @ (states[:, w, 0:3] - states[:, c, 0:3])[:, :, None])[:, :, 0] - (cm.r0[w] - cm.r0[c])
        out[f"wheel_centers/{corner}"] = np.column_stack([rel, commands[:, 3]])
    return out


@pytest.mark.parametrize("frame", ["chassis", "global"])
def test_assembly_against_per_output_numpy(saloon, frame):
    run, args = drive(saloon, frame)
    vehicle, system, names, loads, _, states, accelerations, commands = args[:8]
    expected = numpy_histories(vehicle, system, names, loads, states, accelerations, commands, frame)
    got = {f"{group}/{name}": sig for group in ("loads", "accelerations", "wheel_centers", "tyres")
           for name, sig in getattr(run, group).items()}
    assert set(got) == set(expected)
    # a real rotation: every off-diagonal term of A well above the tolerance's reach
    assert all(abs(run.motion[angle]).max() > 1e-5 for angle in ("roll", "pitch", "yaw"))
    for key, sig in got.items():
        want = expected[key][:, :sig.n_channels]
        assert sig.data.shape == want.shape, key
        peak = np.max(np.abs(want), axis=0)
        error = np.max(np.abs(sig.data - want), axis=0)
        assert np.all(error <= TOLERANCE * np.maximum(peak, 1e-300)), (key, error / peak)
    assert run["fl.spring"].names == LOAD_NAMES and run["fl.lca_outer"].names == LOAD_NAMES[:7]
    assert run.tyres["fl"].names == TYRE
    assert run.wheel_centers["fl"].names == WHEEL_CENTER + ("rack",) and run.wheel_centers["rl"].names == WHEEL_CENTER


def test_histories_are_what_the_checked_constructor_makes(saloon):
    """The run's Signals are made without the constructor's checks (Signal._trusted); the public constructor,
    checks and all, of the same arguments makes the same object: equal data (bit for bit, float64, C order,
    owned, read-only), the same tuples of names and units, rate and t0 as floats."""
    run, _ = drive(saloon, "chassis")
    signals = [sig for group in ("loads", "accelerations", "wheel_centers", "tyres")
               for sig in getattr(run, group).values()] + [run.motion, run.monitor]
    assert len(signals) > 60
    for sig in signals:
        checked = Signal(sig.data, sig.rate, sig.names, sig.units, sig.t0)
        assert vars(sig).keys() == vars(checked).keys()
        assert np.array_equal(sig.data, checked.data) and sig.data.dtype == checked.data.dtype == np.float64
        for flag in ("c_contiguous", "owndata", "writeable"):
            assert getattr(sig.data.flags, flag) == getattr(checked.data.flags, flag), (sig.names, flag)
        assert (sig.names, sig.units) == (checked.names, checked.units)
        assert all(type(x) is tuple for x in (sig.names, sig.units, checked.names, checked.units))
        assert type(sig.rate) is type(checked.rate) is float and sig.rate == checked.rate
        assert type(sig.t0) is type(checked.t0) is float and sig.t0 == checked.t0
