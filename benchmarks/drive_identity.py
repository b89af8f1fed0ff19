"""Bit-for-bit check of roadload.car.simulate between two versions of the code: run the bundled saloon over a
few drives and save every output array (``--save FILE``), or run them again and compare (``--compare FILE``,
np.array_equal per array, names, rates and units equal too).

The drives (0.5-1 s at 1 kHz): the Belgian block with the lane keeper and driven straight; a level road on a
constant radius, with a step steer while braking (global axes), under the lane keeper at 70 Hz (a short last
block), on a lane change with a speed ramp, with a sine steer at 50 Hz; and a bump whose block 40 is forced to
fail (redone in finer steps). Run from the worktree whose code is to be checked, e.g.

    OPENBLAS_NUM_THREADS=1 PYTHONPATH=src python benchmarks/drive_identity.py --save /tmp/main.pkl   (on main)
    OPENBLAS_NUM_THREADS=1 PYTHONPATH=src python benchmarks/drive_identity.py --compare /tmp/main.pkl
"""

from __future__ import annotations

import argparse
import pickle
import time
from pathlib import Path

import numpy as np

from roadload import car
from roadload.car._control import ConstantRadius, LaneKeeper, SineSteer, SpeedProfile, StepSteer
from roadload.car._roads import RoadEvent, belgian_block_surface, event_surface
from roadload.errors import SolverError
from roadload.mbs._timeloop import TimeLoop

VEHICLE = Path(__file__).resolve().parents[1] / "examples" / "models" / "vehicle_saloon.toml"
SPEED = 30.0 / 3.6


def drives():
    pave = belgian_block_surface(SPEED * 1.2 + 6, 0.01, 1, 1.56, x0=2.0, lead_in=5.75)
    level = event_surface(40.0, 0.02, [], 1.56, lead_in=5.0)
    wide = type(level)(level.x0, level.dx, -40.0, 20.0, np.zeros((level.z.shape[0], 5)))
    bump = event_surface(30.0, 0.01, [RoadEvent("bump", 4.0, 0.6, 0.02, track="left")], 1.56, lead_in=5.0)
    lane_change = LaneKeeper(2.75, path=([5.0, 10.0, 20.0], [0.0, 0.3, 0.3]), kd=0.1, ki=0.2)
    return {
        "pave_lane": lambda: dict(surface=pave, duration=1.0, speed=SPEED, steer=LaneKeeper(2.75)),
        "pave_straight": lambda: dict(surface=pave, duration=0.6, speed=SPEED),
        "level_radius": lambda: dict(surface=wide, duration=1.0, speed=10.0,
                                     steer=ConstantRadius(40.0, 2.75, start=0.2, ramp=0.5)),
        "level_step_brake": lambda: dict(surface=level, duration=1.0, frame="global",
                                         speed=SpeedProfile.braking(10.0, 4.0, start=0.3, final_speed=6.0),
                                         steer=StepSteer(0.02, start=0.3, ramp=0.1)),
        "level_lane_odd": lambda: dict(surface=level, duration=0.5055, speed=10.0, control_rate=70.0,
                                       steer=LaneKeeper(2.75, path=0.2)),
        "level_lane_change": lambda: dict(surface=level, duration=1.0, speed=SpeedProfile([0.0, 0.5], [10.0, 11.0]),
                                          steer=lane_change),
        "level_sine": lambda: dict(surface=level, duration=0.8, speed=9.0, control_rate=50.0,
                                   steer=SineSteer(0.01, 2.0, start=0.1)),
        "bump_finer": lambda: dict(surface=bump, duration=0.6, speed=10.0, fail_at=400),
    }


def histories(run, calls) -> dict:
    out = {"steering_ratio": run.steering_ratio, "frame": run.frame, "progress": calls}
    for group in ("loads", "accelerations", "wheel_centers", "tyres"):
        for name, sig in getattr(run, group).items():
            out[f"{group}/{name}"] = (sig.data, sig.names, sig.rate, sig.t0, sig.units)
    for name in ("motion", "monitor"):
        sig = getattr(run, name)
        out[name] = (sig.data, sig.names, sig.rate, sig.t0, sig.units)
    return out


def drive(vehicle, options: dict) -> dict:
    """One drive; with ``fail_at`` the block starting at that step fails once (whichever entry the loop has)."""
    fail_at = options.pop("fail_at", None)
    entry = "_advance_rows" if hasattr(TimeLoop, "_advance_rows") else "advance"
    original = getattr(TimeLoop, entry)
    armed = [fail_at is not None]

    def failing(loop, *args, **kwargs):
        if armed[0] and loop.steps_done >= fail_at:
            armed[0] = False
            raise SolverError("a block forced to fail")
        return original(loop, *args, **kwargs)

    setattr(TimeLoop, entry, failing)
    calls = []
    try:
        surface, duration = options.pop("surface"), options.pop("duration")
        run = car.simulate(vehicle, surface, duration, 1e-3, progress=calls.append, **options)
    finally:
        setattr(TimeLoop, entry, original)
    assert not armed[0], "the forced failure did not happen"
    return histories(run, calls)


def main() -> None:
    parser = argparse.ArgumentParser()
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--save", type=Path)
    group.add_argument("--compare", type=Path)
    args = parser.parse_args()
    vehicle = car.build_vehicle(car.load_vehicle(VEHICLE))
    results = {}
    for name, make in drives().items():
        start = time.perf_counter()
        results[name] = drive(vehicle, make())
        print(f"{name:18s} {time.perf_counter() - start:.2f} s", flush=True)
    if args.save:
        args.save.write_bytes(pickle.dumps(results))
        return
    reference = pickle.loads(args.compare.read_bytes())
    bad = 0
    for name, theirs in reference.items():
        ours = results[name]
        for key, value in theirs.items():
            mine = ours.get(key)
            if isinstance(value, tuple):
                same = mine is not None and np.array_equal(value[0], mine[0]) and value[1:] == mine[1:]
            else:
                same = value == mine
            if not same:
                bad += 1
                print(f"differs: {name} {key}")
        bad += len(set(ours) - set(theirs))
        print(f"{name:18s} {len(theirs)} histories compared")
    print("all identical" if not bad else f"{bad} differences")


if __name__ == "__main__":
    main()
