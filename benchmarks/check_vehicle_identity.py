"""Bit-identity check of the full car's outputs against a reference file (a change that must not move a bit).

``save`` runs the bundled saloon (examples/models/vehicle_saloon.toml) at 30 km/h and 1 kHz over the
Belgian block and a level road (the roads of bench_vehicle.py) and writes every output array of each
run (loads, tyres, wheel centres, accelerations, motion, monitor) into an .npz; ``compare`` runs the same
and compares every array with ``np.array_equal`` against that file, and for an array that differs prints
its largest difference as a fraction of the array's peak.

Run: PYTHONPATH=src python benchmarks/check_vehicle_identity.py save REF.npz [--seconds 1]
     PYTHONPATH=src python benchmarks/check_vehicle_identity.py compare REF.npz [--seconds 1]
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from bench_vehicle import SPEED, STEP, VEHICLE, roads  # noqa: E402
from roadload import car  # noqa: E402


def arrays(seconds: float) -> dict[str, np.ndarray]:
    """Every output array of the saloon's runs over the bench's two roads, by ``road/group/name``."""
    vehicle = car.build_vehicle(car.load_vehicle(VEHICLE))
    out = {}
    for road, surface in roads(vehicle, seconds).items():
        run = car.simulate(vehicle, surface, seconds, STEP, speed=SPEED)
        for group in ("loads", "tyres", "wheel_centers", "accelerations"):
            for name, sig in getattr(run, group).items():
                out[f"{road}/{group}/{name}"] = sig.data
        out[f"{road}/motion"] = run.motion.data
        out[f"{road}/monitor"] = run.monitor.data
    return out


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("mode", choices=("save", "compare"))
    parser.add_argument("path")
    parser.add_argument("--seconds", type=float, default=1.0)
    args = parser.parse_args()
    got = arrays(args.seconds)
    if args.mode == "save":
        np.savez(args.path, **got)
        print(f"{len(got)} arrays written to {args.path}")
        return 0
    ref = dict(np.load(args.path))
    bad = sorted(set(ref) ^ set(got))
    for key in sorted(set(ref) & set(got)):
        if not np.array_equal(ref[key], got[key]):
            peak = np.max(np.abs(ref[key]), axis=0)
            frac = np.max(np.abs(ref[key] - got[key]), axis=0) / np.where(peak > 0, peak, 1.0)
            print(f"DIFFERS {key}: max |diff| / peak {np.max(frac):.3g}")
            bad.append(key)
    verdict = "all bit for bit equal" if not bad else f"{len(bad)} differ"
    print(f"{len(ref)} reference arrays, {len(got)} computed: {verdict}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
