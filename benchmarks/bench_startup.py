"""First contact: `roadload --help` against the bare interpreter and typer alone, a job with a misspelt
element channel (exit 2 before anything runs: the issue asks under 2 s) against `--help`, and the first run
with an empty numba cache (cold: every kernel compiles) against the same run with the cache filled (warm).

The peers are the floor a Python command line cannot go under: ``python -c pass`` (the interpreter)
and ``python -c "import typer"`` (the command-line library). Each figure is the median of ``--repeat``
fresh processes; the machine is shared, so the ratios are the figures to compare.

Run: python benchmarks/bench_startup.py [--repeat 5] [--skip-cold]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

JOB = """name = "bench_startup"
[source]
kind = "road"
road_class = "C"
length = 100.0
dx = 0.05
seed = 1
speed = 20.0
rate = 500.0
[model]
kind = "quarter_car"
sprung_mass = 350.0
unsprung_mass = 40.0
spring_stiffness = 25000.0
damping = 1800.0
tyre_stiffness = 200000.0
[outputs]
plots = false
"""


#: the Belgian-block job with one misspelt element ("lca_outr"): refused after the model file is read
TYPO_JOB = """name = "typo"
[source]
kind = "measurement"
file = "{root}/examples/data/belgian_block_wheel_center.csv"
channels = {{ x = "acc_x", y = "acc_y", z = "acc_z" }}
[model]
kind = "suspension"
file = "{root}/examples/models/front_double_wishbone.toml"
bushings = false
[outputs]
rainflow = ["lca_outr.magnitude", "tierod.axial"]
"""


def _refused(args: list[str], env: dict) -> float:
    """Wall time of a command that must exit 2 (bad input)."""
    start = time.perf_counter()
    proc = subprocess.run([sys.executable, *args], capture_output=True, env=env)
    elapsed = time.perf_counter() - start
    if proc.returncode != 2 or b"lca_outr" not in proc.stderr:
        raise SystemExit(f"expected exit 2 naming lca_outr, got {proc.returncode}: {proc.stderr.decode()[-500:]}")
    return elapsed


def _wall(args: list[str], env: dict | None = None, cwd: Path | None = None) -> float:
    start = time.perf_counter()
    subprocess.run([sys.executable, *args], check=True, capture_output=True, env=env, cwd=cwd)
    return time.perf_counter() - start


def _median(args: list[str], repeat: int, env: dict | None = None) -> float:
    return statistics.median(_wall(args, env) for _ in range(repeat))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--skip-cold", action="store_true", help="only the --help figures")
    opts = parser.parse_args()
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    bare = _median(["-c", "pass"], opts.repeat, env)
    typer_only = _median(["-c", "import typer"], opts.repeat, env)
    help_time = _median(["-m", "roadload", "--help"], opts.repeat, env)
    print(f"python -c pass        {bare:7.3f} s")
    print(f"python -c import typer {typer_only:6.3f} s")
    print(f"roadload --help       {help_time:7.3f} s  ({help_time / bare:.2f}x the bare interpreter, "
          f"{help_time / typer_only:.2f}x typer alone)")
    with tempfile.TemporaryDirectory() as tmp:
        typo = Path(tmp) / "typo.toml"
        typo.write_text(TYPO_JOB.format(root=ROOT.as_posix()))
        run = ["-m", "roadload", "run", str(typo), "--out", str(Path(tmp) / "out"), "-q"]
        misspelt = statistics.median(_refused(run, env) for _ in range(opts.repeat))
    print(f"misspelt channel job  {misspelt:7.3f} s  ({misspelt / help_time:.2f}x roadload --help; exit 2 "
          f"before the measurement is read)")
    if opts.skip_cold:
        return
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        (work / "job.toml").write_text(JOB)
        cache = {**env, "NUMBA_CACHE_DIR": str(work / "numba_cache")}
        model = str(ROOT / "examples" / "models" / "front_double_wishbone.toml")
        cases = {"quarter car job, 100 m road": ["-m", "roadload", "run", "job.toml", "--out", "out", "-q"],
                 "kinematics, double wishbone": ["-m", "roadload", "kinematics", model, "--out", "kin",
                                                 "--step", "10"]}
        for label, run in cases.items():
            cold = _wall(run, cache, work)
            warm = statistics.median(_wall(run, cache, work) for _ in range(max(1, opts.repeat // 2)))
            print(f"{label:<28} cold {cold:6.2f} s, warm {warm:6.2f} s (cold / warm = {cold / warm:.1f}; "
                  f"cold: empty NUMBA_CACHE_DIR)")


if __name__ == "__main__":
    main()
