"""Benchmark: hours of 3-axis 1 kHz wheel-centre acceleration through the corner, streamed.

Each case is ``roadload run`` of a job file in a child process, measured by ``os.wait4`` (the
child's peak resident set size, the kernel's own count, and its CPU time) and the wall clock:

- the input: an RPC III file (float32) of 3-axis 1 kHz acceleration, seeded white noise with
  Belgian-block-like levels (8, 3, 15 m/s^2 r.m.s.; the band-pass shapes it), written block by
  block (``Rpc3Writer``), 10 min, 1 h, 10 h;
- the job: band-pass 4-50 Hz, the time-domain (high-pass) integration, the bundled
  ``front_double_wishbone.toml`` with rigid pivots or ``front_double_wishbone_bushings.toml`` on
  its bushings, every element reported, rainflow, pseudo-damage and Miner damage (an illustrative
  S-N curve) of the two ball joints' force magnitudes, the report;
- the peer: the same job through the in-memory path (``run_job`` + ``write_results``, the whole
  record in memory: what ``roadload run`` did before streaming) at 10 min and 1 h.

Figures: peak memory (GB) and wall / CPU seconds, and the per-hour wall ratio streamed /
in-memory. The machine is shared: the load average is printed beside the figures.

Run: ``python benchmarks/bench_streaming.py [--cases rigid:10m,rigid:1h,...] [--memory rigid:10m,...]``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))  # the checkout's roadload, as the child processes run it
MODELS = {"rigid": ("front_double_wishbone.toml", False), "bushings": ("front_double_wishbone_bushings.toml", True)}
DURATIONS = {"2m": 120.0, "10m": 600.0, "20m": 1200.0, "1h": 3600.0, "10h": 36000.0}
RATE = 1000.0
WORK = Path(os.environ.get("ROADLOAD_BENCH_DIR", "/tmp/roadload_bench_streaming"))


def record(duration: str) -> Path:
    """The input file of one duration (made once, block by block, seeded per block)."""
    from roadload.signals._io_rpc3 import Rpc3Writer

    path = WORK / f"acc_{duration}.rsp"
    if path.exists():
        return path
    n = int(DURATIONS[duration] * RATE) + 1
    writer = Rpc3Writer(path, ("acc_x", "acc_y", "acc_z"), ("m/s^2",) * 3, RATE)
    block = 600_000
    for k, start in enumerate(range(0, n, block)):
        rng = np.random.default_rng([1, k])
        writer.write(rng.standard_normal((min(block, n - start), 3)) * np.array([8.0, 3.0, 15.0]))
    writer.close()
    return path


def job_file(model: str, duration: str, streamed: bool) -> Path:
    file, bushings = MODELS[model]
    text = f"""name = "{model}_{duration}"
[source]
kind = "measurement"
file = "{record(duration)}"
channels = {{ x = "acc_x", y = "acc_y", z = "acc_z" }}
[conditioning]
bandpass = [4.0, 50.0]
integration_method = "highpass"
[model]
kind = "suspension"
file = "{ROOT / 'examples' / 'models' / file}"
bushings = {str(bushings).lower()}
fade_in = {0.5 if bushings else 0.0}
[outputs]
rainflow = ["uca_outer.magnitude", "lca_outer.magnitude"]
{"block = 60.0" if streamed else ""}
[outputs.fatigue]
"uca_outer.magnitude" = "ball_joint"
"lca_outer.magnitude" = "ball_joint"
[sn.ball_joint]
k = 5.0
sd = 1500.0
nd = 2e6
"""
    path = WORK / f"job_{model}_{duration}_{'stream' if streamed else 'memory'}.toml"
    path.write_text(text)
    return path


def measure(args: list[str]) -> dict:
    """Run a child process; its peak RSS (GB), wall and CPU time (s) and the load average."""
    load0 = os.getloadavg()[0]
    start = time.perf_counter()
    child = subprocess.Popen(args, cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT / "src")},
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(child.pid, 0)
    wall = time.perf_counter() - start
    err = child.stderr.read().decode()
    if status != 0:
        raise SystemExit(f"{' '.join(args)} failed:\n{err[-2000:]}")
    return {"rss_gb": usage.ru_maxrss / 1024**2, "wall_s": wall, "cpu_s": usage.ru_utime + usage.ru_stime,
            "load": (load0 + os.getloadavg()[0]) / 2}


def run_case(model: str, duration: str, streamed: bool) -> dict:
    job = job_file(model, duration, streamed)
    out = WORK / f"out_{model}_{duration}_{'stream' if streamed else 'memory'}"
    if streamed:
        args = [sys.executable, "-m", "roadload", "run", str(job), "--out", str(out), "--quiet",
                "--force"]  # the benchmark's own scratch folders (made before results folders were stamped, too)
    else:
        code = ("import sys; from roadload import jobs; job = jobs.load_job(sys.argv[1]); "
                "jobs.write_results(jobs.run_job(job), sys.argv[2])")
        args = [sys.executable, "-c", code, str(job), str(out)]
    figures = measure(args)
    figures.update(model=model, duration=duration, path="streamed" if streamed else "in memory",
                   hours=DURATIONS[duration] / 3600.0,
                   folder_gb=sum(f.stat().st_size for f in out.iterdir()) / 1024**3)
    return figures


def compare(model: str, duration: str, newton_tol: float | None = 1e-11) -> None:
    """Streamed against in-memory on one record: every load channel's largest difference over its peak
    (``newton_tol`` None: the job's default Newton tolerance)."""
    from roadload import jobs, signals

    job = jobs.load_job(job_file(model, duration, True))
    if newton_tol is not None:
        job = job.model_copy(update={"model": job.model.model_copy(update={"newton_tol": newton_tol})})
    out = WORK / f"cmp_{model}_{duration}"
    start = time.perf_counter()
    jobs.run(job, out)
    t_stream = time.perf_counter() - start
    start = time.perf_counter()
    memory = jobs.run_job(job.model_copy(update={"outputs": job.outputs.model_copy(update={"block": None})}))
    t_memory = time.perf_counter() - start
    worst = (0.0, "")
    for name, sig in memory.signals.items():
        streamed = signals.read(out / f"{name}.parquet")
        peaks = np.abs(sig.data).max(axis=0)
        scale = np.where(peaks > 1e-9 * peaks.max(), peaks, peaks.max())  # idle channels: the element's peak
        diff = np.abs(streamed.data - sig.data).max(axis=0) / np.maximum(scale, 1e-300)
        i = int(np.argmax(diff))
        print(f"  {name:28s} largest difference {diff[i]:.2e} of the peak ({sig.names[i]})")
        if name.startswith("loads_") and diff[i] > worst[0]:
            worst = (float(diff[i]), f"{name}.{sig.names[i]}")
    summary = json.loads((out / "summary.json").read_text())
    for key, entry in memory.summary.get("rainflow", {}).get("channels", {}).items():
        other = summary["rainflow"]["channels"][key]
        for name in ("cycles", "largest_range", "pseudo_damage", "damage"):
            if name in entry:
                rel = abs(other[name] - entry[name]) / max(abs(entry[name]), 1e-300)
                print(f"  rainflow {key:22s} {name:14s} in memory {entry[name]:.9g}, streamed {other[name]:.9g} "
                      f"(relative difference {rel:.1e})")
    tol = newton_tol or "default"
    print(f"compare {model} {duration} (newton_tol {tol}): worst load channel {worst[0]:.2e} of its peak "
          f"({worst[1]}); streamed {t_stream:.0f} s, in memory {t_memory:.0f} s wall")


def _rss_gb() -> float:
    """This process's resident set size now (GB), from /proc/self/statm."""
    with open("/proc/self/statm") as handle:
        return int(handle.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1024**3


def trace(model: str, duration: str, every: int, top: int) -> None:
    """Run one streamed case in this process and log, per block, the resident memory, the bytes
    pyarrow's pool holds and (``top`` > 0) the Python allocations that grew most since block 1
    (tracemalloc: numpy reports its buffers to it): to find what grows with the record."""
    import tracemalloc

    import pyarrow as pa

    from roadload import jobs
    from roadload.jobs._stream import run_streamed

    job = jobs.load_job(job_file(model, duration, True))
    if top:
        tracemalloc.start(8)
    base = {"snapshot": None, "block": 0}

    def hook(message: str, fraction: float | None = None) -> None:
        if not message.startswith("multibody simulation:"):
            print(f"  [{message}] rss {_rss_gb():.3f} GB", flush=True)
            return
        base["block"] += 1
        k = base["block"]
        if k % every:
            return
        traced = tracemalloc.get_traced_memory()[0] / 1024**3 if top else float("nan")
        print(f"block {k:5d} ({message.split(': ')[1].split(',')[0]}): rss {_rss_gb():.3f} GB, pyarrow pool "
              f"{pa.total_allocated_bytes() / 1024**3:.3f} GB, traced {traced:.3f} GB", flush=True)
        if top:
            snapshot = tracemalloc.take_snapshot()
            if base["snapshot"] is None:
                base["snapshot"] = snapshot
            else:
                for stat in snapshot.compare_to(base["snapshot"], "traceback")[:top]:
                    where = " <- ".join(f"{Path(f.filename).name}:{f.lineno}" for f in stat.traceback[:4])
                    print(f"    {stat.size_diff / 1024**2:+9.2f} MB in {stat.count_diff:+d} blocks: {where}")

    run_streamed(job, WORK / f"trace_{model}_{duration}", progress=hook, force=True)
    print(f"done: rss {_rss_gb():.3f} GB", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--cases", default="rigid:10m,rigid:1h,bushings:10m,bushings:1h",
                        help="streamed cases model:duration, comma-separated (durations: 2m 10m 20m 1h 10h)")
    parser.add_argument("--memory", default="rigid:10m,rigid:1h", help="in-memory cases, the same form")
    parser.add_argument("--json", type=Path, help="append the figures to this JSON-lines file")
    parser.add_argument("--compare", help="model:duration: streamed against in-memory, load by load, then stop")
    parser.add_argument("--newton-tol", default="1e-11", help="--compare: the Newton tolerance, or 'default'")
    parser.add_argument("--trace", help="model:duration: run streamed in this process, log memory per block, stop")
    parser.add_argument("--trace-every", type=int, default=5, help="log every n-th block (--trace)")
    parser.add_argument("--trace-top", type=int, default=0, help="tracemalloc: the n allocations that grew most")
    args = parser.parse_args()
    WORK.mkdir(parents=True, exist_ok=True)
    if args.trace:
        trace(*args.trace.split(":"), every=args.trace_every, top=args.trace_top)
        return
    if args.compare:
        compare(*args.compare.split(":"), None if args.newton_tol == "default" else float(args.newton_tol))
        return
    # compile the kernels (numba cache) outside the timings
    measure([sys.executable, "-m", "roadload", "run", str(job_file("rigid", "2m", True)), "--out",
             str(WORK / "warm"), "--quiet", "--force"])
    rows = []
    for spec, streamed in [(c, True) for c in args.cases.split(",") if c] + \
                          [(c, False) for c in args.memory.split(",") if c]:
        model, duration = spec.split(":")
        row = run_case(model, duration, streamed)
        rows.append(row)
        print(f"{row['path']:>10} {model:>8} {duration:>4}: peak RSS {row['rss_gb']:6.2f} GB, "
              f"wall {row['wall_s']:7.1f} s ({row['wall_s'] / row['hours']:6.1f} s/h), CPU {row['cpu_s']:7.1f} s, "
              f"results {row['folder_gb']:.2f} GB, load {row['load']:.1f}", flush=True)
        if args.json:
            with args.json.open("a") as handle:
                handle.write(json.dumps(row) + "\n")


if __name__ == "__main__":
    main()
