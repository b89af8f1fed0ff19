"""Benchmark: the real-time factor of the full multibody car (roadload.car.simulate, 1 kHz) against four
independent corners (roadload.suspension.simulate) on the same run's wheel-centre motions, in the same
process; and where the car's time goes.

The car: the bundled saloon (examples/models/vehicle_saloon.toml: double wishbone front, five-link rear, two
anti-roll bars, four MF 6.1 rolling tyres, the speed controller at 100 Hz) on the example's Belgian block at
30 km/h, and on a level road at the same speed. The peer: each corner's model
file driven by that corner's wheel-centre motion relative to the chassis (the load cascade; rigid pivots as
in the car), one after the other: the work a four-corner schedule does for the same record. The exudyn peer
of bench_dynamics.py is one corner; the same car in exudyn was not built (see benchmarks/README.md).

Where the time goes: the matrix the Newton iteration factors has 6 nb + m rows (nb bodies, m constraint
rows). It is rebuilt when it is 4000 steps old, when it is 1000 steps old and the last step needed more than
one correction, at the first iteration of a step after one that needed more than 5 iterations, and at a
step's 7th iteration and every one after it (roadload.mbs._integrator); a rebuild is
the finite-difference tangent, body by body over the elements and joints touching each body (12
perturbations of one body evaluate only its elements: roadload.mbs._incidence; the rotation columns taken
with respect to the step's rotation increments), then the LU with threshold
partial pivoting in the minimum degree order of the run's first matrix, its zeros skipped
(roadload.mbs._sparse_lu). Between rebuilds it is refreshed in part (the mass matrix and the constraint blocks
at the iterate on the last tangent's stiffness part, factored again in the last pivots) at a step's first
iteration when the last refresh is 8 steps old and the last step needed more than one correction, and at a
step's 4th iteration. Every iteration evaluates the forces (the tyres' Magic Formula among them), the
constraint Jacobian and one solve with the factors; a step ends on the evaluated residual test, or on one more
correction not evaluated (the Jacobian and the tyres' contact made again at its state) once the residual it
leaves, predicted from the iteration's contraction, is below 10 times the tolerance (car/_drive.NEWTON_PREDICTED);
the iterations per step count the corrections, that one included. The script prints the sizes, the iterations per step,
the rebuilds and partial refreshes (counted by the loops themselves), the cost of one LU of either size in
scipy, the CPU per step on either road and per extra correction on the pave, and a cProfile split of one car
run.

Each timing is the best of ``--repeat`` runs (default 3) with their median beside it, the car's and the
corners' alike: the best is the machine's cost (the rule of Python's timeit), the spread is other processes'
load on the shared cores (the same code's single runs spread 0.29-0.54 s over a day).

Run: OPENBLAS_NUM_THREADS=1 PYTHONPATH=src python benchmarks/bench_vehicle.py [--seconds 3] [--repeat 3]
(one BLAS thread: on the shared 2 cores scipy's threaded LU of a 202-row matrix took 30 ms against 0.5 ms)
"""

from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from scipy.linalg import lu_factor

from roadload import car, suspension
from roadload.car._roads import belgian_block_surface, event_surface
from roadload.mbs._timeloop import TimeLoop
from roadload.suspension._simulate import corner_system

ROOT = Path(__file__).resolve().parents[1]
VEHICLE = ROOT / "examples" / "models" / "vehicle_saloon.toml"
SPEED = 30.0 / 3.6
STEP = 1e-3


def timed(function, *args, **kwargs):
    start, cpu = time.perf_counter(), time.process_time()
    out = function(*args, **kwargs)
    return out, time.perf_counter() - start, time.process_time() - cpu


def roads(vehicle, seconds: float):
    length = SPEED * seconds * 1.2 + 3.0
    behind = 2.75 + 1.0
    pave = belgian_block_surface(length, 0.01, 1, 1.56, x0=2.0, lead_in=2.0 + behind)
    level = event_surface(length + 2.0, 0.01, [], 1.56, lead_in=behind)
    return {"belgian block": pave, "level road": level}


def corners(vehicle, run):
    """The four corners on the car's wheel-centre motions, one after the other; (wall, CPU) of the four."""
    wall = cpu = 0.0
    for corner in vehicle.corners:
        axle, side = vehicle.axle(corner), "left" if corner.endswith("l") else "right"
        model = replace(vehicle.spec.corners[axle], bushings={})
        channels = ["wheel_center_z"] + (["rack"] if axle == "front" else [])
        drive = run.wheel_centers[corner].select(channels)
        _, w, c = timed(suspension.simulate, model, drive, side=side)
        wall, cpu = wall + w, cpu + c
    return wall, cpu


class RebuildCount:
    """Counts the iteration-matrix rebuilds and partial refreshes of every time loop a run advances (the
    loop's counters; a block redone in finer steps runs a loop of its own)."""

    def __init__(self):
        self.loops = {}
        self._advance = TimeLoop._advance_rows  # every block's entry (the car's and TimeLoop.advance's)
        counter = self

        def advance(loop, *args, **kwargs):
            counter.loops[id(loop)] = loop
            return counter._advance(loop, *args, **kwargs)

        TimeLoop._advance_rows = advance

    def take(self) -> tuple[int, int]:
        """(rebuilds, partial refreshes) of the loops advanced since the last take."""
        counters = [loop._state[12] for loop in self.loops.values()]
        self.loops.clear()
        return sum(int(c[3]) for c in counters), sum(int(c[5]) for c in counters if c.shape[0] > 5)


def both(best: float, median: float, digits: int = 2) -> str:
    """A figure as printed: the best of the runs and their median in brackets."""
    return f"{best:.{digits}f} ({median:.{digits}f})"


def lu_seconds(n: int, repeats: int = 200) -> float:
    a = np.random.default_rng(0).standard_normal((n, n)) + n * np.eye(n)
    start = time.perf_counter()
    for _ in range(repeats):
        lu_factor(a)
    return (time.perf_counter() - start) / repeats


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seconds", type=float, default=3.0, help="simulated time per run, s")
    parser.add_argument("--repeat", type=int, default=3, help="runs of the car and of the corners per road")
    args = parser.parse_args()
    seconds, repeat = args.seconds, max(1, args.repeat)
    vehicle = car.build_vehicle(car.load_vehicle(VEHICLE))
    surfaces = roads(vehicle, seconds)
    car.simulate(vehicle, surfaces["level road"], 0.05, STEP, speed=SPEED)  # compile
    print(f"roadload full car vs four corners, {seconds:g} s at 1 kHz, {SPEED * 3.6:g} km/h; load average "
          f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print(f"each figure the best of {repeat} runs (the median in brackets), the car's runs and then the corners'; "
          f"the same run gives the same iterations")
    print(f"{'road':15s} {'car wall':>13s} {'car CPU':>13s} {'RTF wall':>13s} {'RTF CPU':>13s} {'corners CPU':>13s} "
          f"{'car / corners (CPU)':>20s} {'iter/step':>9s} {'rebuilds':>9s} {'refreshes':>9s}")
    runs, figures = {}, {}
    count = RebuildCount()
    for name, surface in surfaces.items():
        walls, cpus = [], []
        for _ in range(repeat):
            count.take()
            run, wall, cpu = timed(car.simulate, vehicle, surface, seconds, STEP, speed=SPEED)
            rebuilds, refreshes = count.take()
            walls.append(wall)
            cpus.append(cpu)
        runs[name] = run
        c_cpus = [corners(vehicle, run)[1] for _ in range(repeat)]
        wall, cpu, c_cpu = min(walls), min(cpus), min(c_cpus)
        mid = {key: float(np.median(v)) for key, v in (("wall", walls), ("cpu", cpus), ("corners", c_cpus))}
        iterations = run.monitor["newton_iterations"]
        figures[name] = (cpu, iterations[1:].mean())
        print(f"{name:15s} {both(wall, mid['wall']):>13s} {both(cpu, mid['cpu']):>13s} "
              f"{both(seconds / wall, seconds / mid['wall']):>13s} {both(seconds / cpu, seconds / mid['cpu']):>13s} "
              f"{both(c_cpu, mid['corners']):>13s} {both(cpu / c_cpu, mid['cpu'] / mid['corners'], 1):>20s} "
              f"{iterations[1:].mean():9.2f} {rebuilds:9d} {refreshes:9d}")
    # sizes and the cost of one factorisation
    system = vehicle.dynamic_system()
    nb, m = system.model.nb, system.model.m
    corner, _ = corner_system(replace(vehicle.spec.corners["front"], bushings={}), "left")
    nb_c, m_c = corner.model.nb, corner.model.m
    n_car, n_corner = 6 * nb + m, 6 * nb_c + m_c
    print(f"\nbodies {nb}, constraint rows {m}: iteration matrix {n_car} x {n_car}; a front corner: {nb_c} "
          f"bodies, {m_c} rows, {n_corner} x {n_corner}")
    lu_car, lu_corner = lu_seconds(n_car), lu_seconds(n_corner)
    print(f"one LU (scipy, LAPACK getrf): car {lu_car * 1e6:.0f} us, corner {lu_corner * 1e6:.0f} us; "
          f"(n_car / n_corner)^3 = {(n_car / n_corner) ** 3:.1f}")
    # per step: the level road takes about one correction a step; what the pave's extra corrections, rebuilds and
    # refreshes cost together, per extra correction (a step's fixed work, the outputs and the acceptance test's
    # evaluation, is the level road's too)
    steps = round(seconds / STEP)
    (cpu_level, per_step_level), (cpu_pave, per_step_pave) = figures["level road"], figures["belgian block"]
    extra = (cpu_pave - cpu_level) / steps / max(per_step_pave - per_step_level, 1e-9)
    print(f"CPU per step: Belgian block {cpu_pave / steps * 1e6:.0f} us ({per_step_pave:.2f} corrections), level "
          f"road {cpu_level / steps * 1e6:.0f} us ({per_step_level:.2f}); per extra correction on the pave, with "
          f"its share of the rebuilds and refreshes, {extra * 1e6:.0f} us; a 10x real time needs "
          f"{STEP / 10 * 1e6:.0f} us a step (the run's set-up and results included)")
    profile = cProfile.Profile()
    profile.enable()
    car.simulate(vehicle, surfaces["belgian block"], min(seconds, 1.0), STEP, speed=SPEED)
    profile.disable()
    stats = pstats.Stats(profile)
    total = stats.total_tt
    print(f"\ncProfile of {min(seconds, 1.0):g} s on the Belgian block ({total:.2f} s in all):")
    wanted = ("advance", "static_solution", "steering_ratio", "vehicle_result", "start", "build")
    for (filename, _, function), row in sorted(stats.stats.items(), key=lambda kv: -kv[1][3]):
        if function in wanted and "roadload" in filename:
            print(f"  {function:18s} {row[3]:7.2f} s cumulative  ({Path(filename).parent.name}/{Path(filename).name})")


if __name__ == "__main__":
    main()
