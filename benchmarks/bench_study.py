"""Evaluations per second of the bundled double-wishbone study evaluator: serial vs a 2-worker
local Dask cluster (real processes), parallel efficiency, and the result difference.

The evaluator is the one of examples/studies/dw_bump_steer.toml (quasi-static bumper load at
85 mm bump, toe-curve error, bumper life over a 4 s travel block). Each run evaluates the same
N Latin-hypercube designs over the six hardpoint coordinates through the journal (one SQLite
transaction per result), as a study does. The workers are warmed up first (numba cache load),
so the figures are steady-state throughput.

    python benchmarks/bench_study.py [--designs 240]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from roadload.study import DaskExecutor, Journal, SerialExecutor, load_study, run_designs
from roadload.study import _doe as doe

ROOT = Path(__file__).resolve().parents[1]


def timed(spec, designs, executor, folder: Path, name: str, chunk=None):
    with Journal(folder / f"{name}.sqlite", spec.fingerprint) as journal:
        start = time.perf_counter()
        records = run_designs(spec.problem, designs, journal, executor, stage="bench", chunk=chunk)
        return time.perf_counter() - start, records


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--designs", type=int, default=240)
    args = parser.parse_args()
    spec = load_study(ROOT / "examples" / "studies" / "dw_bump_steer.toml")
    space = spec.problem.space
    designs = [space.design(x) for x in space.from_unit(doe.latin_hypercube(args.designs, len(space.names), 11))]
    warm = [space.design(x) for x in space.from_unit(doe.latin_hypercube(8, len(space.names), 99))]
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        serial = SerialExecutor()
        timed(spec, warm, serial, folder, "warm-serial")
        t_serial, r_serial = timed(spec, designs, serial, folder, "serial")
        dask = DaskExecutor(workers=2, processes=True)
        try:
            timed(spec, warm, dask, folder, "warm-dask")
            t_dask, r_dask = timed(spec, designs, dask, folder, "dask")
            t_dask1, _ = timed(spec, designs, dask, folder, "dask-chunk1", chunk=1)
        finally:
            dask.close()
    n = len(designs)
    keys = spec.problem.output_names
    diff = max(abs(a.outputs[k] - b.outputs[k]) for a, b in zip(r_serial, r_dask) for k in keys
               if a.status == "ok" and b.status == "ok")
    failed = sum(r.status != "ok" for r in r_serial)
    print(f"designs: {n} (failed {failed}), outputs {', '.join(keys)}")
    print(f"serial:            {n / t_serial:8.1f} evaluations/s  ({t_serial:.2f} s)")
    print(f"dask 2 workers:    {n / t_dask:8.1f} evaluations/s  ({t_dask:.2f} s), chunks of "
          f"{min(8, int(np.ceil(n / 8)))}")
    print(f"dask, 1 per task:  {n / t_dask1:8.1f} evaluations/s  ({t_dask1:.2f} s)")
    speedup = t_serial / t_dask
    print(f"speed-up {speedup:.2f}, parallel efficiency {speedup / 2:.0%} (chunked), "
          f"{t_serial / t_dask1 / 2:.0%} (one design per task)")
    print(f"largest output difference serial vs dask: {diff:.3g}")


if __name__ == "__main__":
    main()
