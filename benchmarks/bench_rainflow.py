"""Rainflow counting speed: roadload vs the `rainflow` package, fatpack and pyLife, same run.

Two 1e7-sample signals (seeded): a band-limited one (white noise through a 4th-order Butterworth
band-pass 5-50 Hz at 1 kHz, about 5 % of the samples are turning points) and a random walk (half
of the samples are turning points). For each: samples per second of every counter, the ratio to
roadload, the ratio to a plain numpy pass over the array (np.sign(np.diff(x))), and how far the
results are apart.

Why each peer's set-up is the fair one (its fastest documented call path):

* pyLife (2.x): ``FourPointDetector(recorder=FullRecorder()).process(x, flush=True)``, the whole
  signal in one chunk. Of pyLife's detectors it is the fastest here (4x its
  ``ThreePointDetector``, which the first figures used and which is still printed, marked
  "old"); its closed cycles are the same (the closed-cycle pseudo-damage is printed against
  ours); ``LoopValueRecorder`` is no faster than ``FullRecorder`` on this machine.
* fatpack: ``find_reversals`` then ``find_rainflow_cycles``, the path of its documentation
  (numpy-vectorised reversals); it quantises the signal into k = 64 levels by default, so its
  cycles differ on purpose.
* `rainflow`: ``extract_cycles``, the package's counting generator (``count_cycles`` adds
  binning on top of it); pure Python, so it is timed on the first 1e6 samples and scaled (linear
  in n).

Timings are the best of ``--repeat`` runs (the machine may be shared; the first touch of fresh
memory is slow on a VM, the best run shows the code rather than the host). ``--clock cpu`` times
with the thread's CPU clock instead of the wall clock: on a loaded shared machine it leaves out
the time the process waits for a core (every counter here is single-threaded).

    python benchmarks/bench_rainflow.py [--n 10000000] [--python-n 1000000] [--repeat 5] [--clock cpu]
"""

from __future__ import annotations

import argparse
import time
from collections import Counter

import numpy as np
from scipy import signal

from roadload import fatigue

CLOCK = time.perf_counter


def best_time(func, repeat: int) -> tuple[float, object]:
    best, result = np.inf, None
    for _ in range(repeat):
        start = CLOCK()
        result = func()
        best = min(best, CLOCK() - start)
    return best, result


def make_signals(n: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(0)
    white = rng.normal(size=n)
    sos = signal.butter(4, [5.0, 50.0], btype="bandpass", fs=1000.0, output="sos")
    return {"band-limited": signal.sosfilt(sos, white),
            "random walk": np.cumsum(np.random.default_rng(1).normal(size=n))}


def rows_of(cycles) -> np.ndarray:
    rows = np.column_stack([cycles.ranges, cycles.means, cycles.counts])
    return rows[np.lexsort(rows.T[::-1])]


def pseudo(ranges, counts, m=5.0) -> float:
    return float(np.sum(np.asarray(counts) * np.asarray(ranges) ** m))


def bench_one(name: str, x: np.ndarray, python_n: int, repeat: int) -> None:
    n = x.size
    print(f"\n== {name}: {n:.0e} samples ==")
    t_numpy, _ = best_time(lambda: np.sign(np.diff(x)), repeat)
    t_ours, ours = best_time(lambda: fatigue.rainflow(x), repeat)
    report = [("numpy pass (diff+sign)", t_numpy, None), ("roadload", t_ours, None)]

    try:
        from pylife.stress.rainflow import FourPointDetector, FullRecorder, ThreePointDetector

        closed = ours.counts == 1.0
        ours_full = pseudo(ours.ranges[closed], ours.counts[closed])
        for label, detector in (("pyLife FourPointDetector", FourPointDetector),
                                ("pyLife ThreePointDetector (old)", ThreePointDetector)):

            def run_pylife(detector=detector):
                return detector(recorder=FullRecorder()).process(x, flush=True).recorder

            t_pylife, rec = best_time(run_pylife, repeat)
            py_ranges = np.abs(np.asarray(rec.values_to) - np.asarray(rec.values_from))
            py_full = pseudo(py_ranges, np.ones_like(py_ranges))
            note = (f"{len(py_ranges)} closed cycles vs ours {int(closed.sum())} (+{len(ours) - closed.sum()} "
                    f"ASTM half cycles); closed-cycle pseudo-damage (m=5) rel. diff "
                    f"{abs(py_full - ours_full) / ours_full:.2e}")
            report.append((label, t_pylife, note))
    except ImportError as exc:  # pragma: no cover - depends on the environment
        print(f"pyLife not available ({exc}); install with pip install pylife")

    import fatpack

    def run_fatpack():
        reversals, _ = fatpack.find_reversals(x)
        return fatpack.find_rainflow_cycles(reversals)

    t_fatpack, (fp_cycles, fp_res) = best_time(run_fatpack, repeat)
    fp_ranges = np.abs(fp_cycles[:, 1] - fp_cycles[:, 0])
    fp_full = pseudo(fp_ranges, np.ones_like(fp_ranges))
    closed = ours.counts == 1.0
    ours_full = pseudo(ours.ranges[closed], ours.counts[closed])
    report.append(("fatpack (k=64 levels)", t_fatpack,
                   f"{len(fp_ranges)} closed cycles (quantised); closed-cycle pseudo-damage rel. diff "
                   f"{abs(fp_full - ours_full) / ours_full:.2e}"))

    import rainflow

    head = x[:python_n]
    t_rf, rf_cycles = best_time(lambda: list(rainflow.extract_cycles(head)), 1)
    ref = np.array([c[:3] for c in rf_cycles], dtype=float)
    ref = ref[np.lexsort(ref.T[::-1])]
    mine = rows_of(fatigue.rainflow(head))
    same = mine.shape == ref.shape
    diff = float(np.abs(mine - ref).max()) if same and ref.size else float("nan")
    report.append((f"rainflow pkg (1e{int(np.log10(python_n))} scaled)", t_rf * n / python_n,
                   f"on {python_n:.0e} samples: {len(ref)} rows, same shape {same}, max |diff| {diff:.1e}"))

    print(f"{'counter':32s} {'Msamples/s':>11s} {'roadload x':>11s}  result")
    for label, seconds, note in report:
        rate = n / seconds / 1e6
        ratio = seconds / t_ours
        print(f"{label:32s} {rate:11.1f} {ratio:11.2f}  {note or ''}")
    print(f"roadload / numpy-pass time ratio: {t_ours / t_numpy:.2f} (goal <= 2)")
    hist = Counter(ours.counts.tolist())
    print(f"roadload: {len(ours)} rows ({hist.get(1.0, 0)} full, {hist.get(0.5, 0)} half cycles)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=float, default=1e7)
    parser.add_argument("--python-n", type=float, default=1e6)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--clock", choices=("wall", "cpu"), default="wall")
    args = parser.parse_args()
    global CLOCK
    CLOCK = time.perf_counter if args.clock == "wall" else time.thread_time
    print(f"clock: {args.clock}")
    n, python_n = int(args.n), int(min(args.python_n, args.n))
    fatigue.rainflow(np.random.default_rng(2).normal(size=1000))  # numba compile / cache load
    for name, x in make_signals(n).items():
        bench_one(name, x, python_n, args.repeat)


if __name__ == "__main__":
    main()
