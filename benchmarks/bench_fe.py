"""Finite-element damage map speed: roadload.fe against a straightforward numpy + `rainflow` path.

1. Node-samples per second of the whole per-node chain (stress by unit-load superposition, signed
   von Mises, rainflow of the repeated block, Palmgren-Miner with an S-N knee) on the machine's
   cores, against the obvious script: per node, ``loads @ C.T`` (numpy), the signed von Mises in
   numpy, ``rainflow.extract_cycles`` (the `rainflow` package's fastest call, as its README shows),
   then the damage sum in numpy. Same loads, same nodes (the baseline on a subset, scaled by node
   count: it is linear in nodes), same run; the damages are compared (the `rainflow` package
   counts the residue as half cycles, roadload closes it for a repeated block, so they differ by
   the residue's few cycles: the figure printed is the median relative difference). The fair
   peer is the same script with pyLife's compiled counter in place of the pure-Python `rainflow`
   (``FourPointDetector``, pyLife's fastest detector, the history in one chunk; the residue
   counted as half cycles as `rainflow` does): both baselines are printed, the pyLife one is the
   ratio that counts.
2. Critical plane (normal stress on 138 planes per node): node-samples per second.
3. The bundled lower control arm (examples/fe, 5129 nodes) under one hour of 1 kHz ball-joint
   loads (band-limited random, seeded): wall and CPU time of the whole map (goal < 10 min).

Timings are the best of ``--repeat``; CPU time (process clock, all threads) is printed beside wall
time because the machine may be shared; the load average is printed with the figures.

    python benchmarks/bench_fe.py [--nodes 2000] [--samples 200000] [--baseline-nodes 20] [--hours 1]
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np
from scipy import signal

from roadload import fatigue, fe

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "fe" / "lower_arm_unit_loads.toml"
SN = fatigue.SNCurve(k=5.0, sd=60e6, nd=2e6, k2=5.0)


def timed(func, repeat: int = 1):
    best_wall, best_cpu, result = np.inf, np.inf, None
    for _ in range(repeat):
        wall, cpu = time.perf_counter(), time.process_time()
        result = func()
        best_wall = min(best_wall, time.perf_counter() - wall)
        best_cpu = min(best_cpu, time.process_time() - cpu)
    return best_wall, best_cpu, result


def ball_joint_loads(samples: int, rate: float = 1000.0, seed: int = 0) -> np.ndarray:
    """Band-limited (0.5-30 Hz, 4th-order Butterworth) random forces, N: a static wheel load in z."""
    rng = np.random.default_rng(seed)
    sos = signal.butter(4, [0.5, 30.0], btype="bandpass", fs=rate, output="sos")
    noise = signal.sosfilt(sos, rng.normal(size=(samples, 3)), axis=0)
    noise /= noise.std(axis=0)
    return np.ascontiguousarray(noise * [800.0, 1200.0, 1500.0] + [0.0, 500.0, 4000.0])


def synthetic_model(nodes: int, channels: int = 3) -> fe.UnitLoadModel:
    rng = np.random.default_rng(1)
    coefficients = rng.normal(size=(nodes, 6, channels)) * 4e3  # Pa per N
    mesh = fe.Mesh(np.zeros((nodes, 3)), (), np.arange(nodes))
    names = tuple(f"lca_outer.f{a}" for a in "xyz")[:channels]
    return fe.UnitLoadModel(mesh, "point", names, coefficients, ("synthetic",) * channels, "synthetic")


def baseline(coefficients: np.ndarray, loads: np.ndarray) -> np.ndarray:
    """The straightforward script: numpy superposition and von Mises, `rainflow`, numpy damage."""
    import rainflow

    damage = np.empty(coefficients.shape[0])
    for node, c in enumerate(coefficients):
        s = loads @ c.T  # (n, 6)
        xx, yy, zz, xy, yz, zx = s.T
        vm = np.sqrt(0.5 * ((xx - yy) ** 2 + (yy - zz) ** 2 + (zz - xx) ** 2) + 3 * (xy**2 + yz**2 + zx**2))
        history = np.where(xx + yy + zz < 0, -vm, vm)
        cycles = np.array([(rng, count) for rng, _, count, _, _ in rainflow.extract_cycles(history)])
        amplitude = 0.5 * cycles[:, 0]
        damage[node] = np.sum(cycles[:, 1] / SN.cycles(amplitude))
    return damage


def baseline_pylife(coefficients: np.ndarray, loads: np.ndarray) -> np.ndarray:
    """The same script with pyLife's compiled counter, its fastest (``FourPointDetector``, the whole
    history in one chunk): closed cycles from its recorder, the residue as half cycles (as the
    `rainflow` package counts it), so the two baselines compute the same damage."""
    from pylife.stress.rainflow import FourPointDetector, FullRecorder

    damage = np.empty(coefficients.shape[0])
    for node, c in enumerate(coefficients):
        s = loads @ c.T  # (n, 6)
        xx, yy, zz, xy, yz, zx = s.T
        vm = np.sqrt(0.5 * ((xx - yy) ** 2 + (yy - zz) ** 2 + (zz - xx) ** 2) + 3 * (xy**2 + yz**2 + zx**2))
        history = np.where(xx + yy + zz < 0, -vm, vm)
        detector = FourPointDetector(recorder=FullRecorder()).process(history, flush=True)
        full = 0.5 * np.abs(np.asarray(detector.recorder.values_to) - np.asarray(detector.recorder.values_from))
        half = 0.5 * np.abs(np.diff(detector.residuals))
        damage[node] = np.sum(1.0 / SN.cycles(full)) + 0.5 * np.sum(1.0 / SN.cycles(half))
    return damage


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--nodes", type=int, default=2000)
    parser.add_argument("--samples", type=int, default=200_000)
    parser.add_argument("--baseline-nodes", type=int, default=20)
    parser.add_argument("--plane-nodes", type=int, default=40)
    parser.add_argument("--hours", type=float, default=1.0)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    import numba

    print(f"cores: {os.cpu_count()}, numba threads: {numba.get_num_threads()}, "
          f"load average before: {os.getloadavg()[0]:.2f}")
    data = ball_joint_loads(args.samples)
    model = synthetic_model(args.nodes)
    loads = fe.LoadHistories(model.channels, data, 1000.0, "synthetic")
    fe.damage_map(synthetic_model(2), fe.LoadHistories(model.channels, data[:5000].copy(), 1000.0, "warm-up"), SN,
                  equivalent="critical_plane")  # compile once, outside the timings
    fe.damage_map(synthetic_model(2), fe.LoadHistories(model.channels, data[:5000].copy(), 1000.0, "warm-up"), SN)

    work = args.nodes * args.samples
    wall, cpu, ours = timed(lambda: fe.damage_map(model, loads, SN, screen_damage=None), args.repeat)
    print("\n== signed von Mises + rainflow + Miner, "
          f"{args.nodes} nodes x {args.samples} samples x 3 channels ==")
    print(f"roadload.fe           wall {wall:8.3f} s  cpu {cpu:8.3f} s  {work / wall:.3g} node-samples/s "
          f"({work / cpu:.3g} per CPU second)")
    k = args.baseline_nodes
    if k > 0:  # --baseline-nodes 0 leaves the (slow) baseline out
        b_wall, b_cpu, theirs = timed(lambda: baseline(model.coefficients[:k], data), 1)
        scale = args.nodes / k
        difference = np.median(np.abs(ours.damage[:k] / theirs - 1))
        print(f"numpy + rainflow      wall {b_wall * scale:8.3f} s  cpu {b_cpu * scale:8.3f} s  "
              f"{work / (b_wall * scale):.3g} node-samples/s  (timed on {k} nodes, scaled)")
        print(f"ratio (baseline / roadload): wall {b_wall * scale / wall:.1f}x, cpu {b_cpu * scale / cpu:.1f}x; "
              f"damage: median relative difference {difference:.2e} (residue: half cycles vs repeated block)")
        try:
            baseline_pylife(model.coefficients[:1], data[:5000])  # pyLife's own compile, outside the timing
            f_wall, f_cpu, fair = timed(lambda: baseline_pylife(model.coefficients[:k], data), 1)
        except ImportError:
            print("pyLife not installed (pip install pylife): no pyLife baseline")
        else:
            difference = np.median(np.abs(ours.damage[:k] / fair - 1))
            print(f"numpy + pyLife        wall {f_wall * scale:8.3f} s  cpu {f_cpu * scale:8.3f} s  "
                  f"{work / (f_wall * scale):.3g} node-samples/s  (timed on {k} nodes, scaled)")
            print(f"ratio (pyLife baseline / roadload): wall {f_wall * scale / wall:.1f}x, "
                  f"cpu {f_cpu * scale / cpu:.1f}x; "
                  f"damage: median relative difference {difference:.2e}; pyLife / rainflow damage "
                  f"{np.median(np.abs(fair / theirs - 1)):.1e}")

    p = args.plane_nodes
    planes = synthetic_model(p)
    p_wall, p_cpu, _ = timed(lambda: fe.damage_map(planes, loads, SN, equivalent="critical_plane", screen_damage=None),
                             1)
    print(f"\n== critical plane, 138 planes, {p} nodes x {args.samples} samples ==")
    print(f"roadload.fe           wall {p_wall:8.3f} s  cpu {p_cpu:8.3f} s  "
          f"{p * args.samples / p_wall:.3g} node-samples/s  ({138 * p * args.samples / p_wall:.3g} plane-samples/s, "
          f"{138 * p * args.samples / p_cpu:.3g} per CPU second)")

    if args.hours > 0:
        arm = fe.read_unit_loads(EXAMPLE)
        samples = int(round(args.hours * 3600 * 1000))
        hour = fe.LoadHistories(arm.channels, ball_joint_loads(samples, seed=3) * -1.0, 1000.0, "1 h synthetic")
        a_wall, a_cpu, result = timed(lambda: fe.damage_map(arm, hour, SN), 1)
        print(f"\n== lower control arm, {arm.n_locations} nodes, {args.hours:g} h at 1 kHz ({samples} samples) ==")
        print(f"roadload.fe           wall {a_wall:8.1f} s  cpu {a_cpu:8.1f} s  "
              f"{arm.n_locations * samples / a_wall:.3g} node-samples/s ({arm.n_locations * samples / a_cpu:.3g} per "
              "CPU second); screened "
              f"{result.info['screening']['screened']} nodes; worst damage {result.damage.max():.3g} per block")
    print(f"\nload average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
