"""Dask: the same study on a 2-worker local cluster (real worker processes, reached through its
scheduler address as `--scheduler` does) gives the same results as serial; batches of
`roadload run` jobs on it give the same summaries as running each job directly."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from roadload.jobs._batch import flatten, run_batch
from roadload.study._execute import DaskExecutor, SerialExecutor
from roadload.study._journal import Journal
from roadload.study._runner import run_study
from roadload.study._study_file import study_from_dict

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

SMALL = Path(__file__).parent / "data" / "study" / "small_hardpoint.toml"


@pytest.fixture(scope="module")
def scheduler():
    from distributed import LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    yield cluster.scheduler_address
    cluster.close()


@pytest.fixture(scope="module")
def executor(scheduler):
    dask = DaskExecutor(address=scheduler)
    yield dask
    dask.close()


def _spec():
    raw = tomllib.loads(SMALL.read_text())
    raw["doe"] = {"method": "sobol", "points": 16, "sensitivity": "none",
                  "variables": ["lca_outer.y", "tierod_outer.z"]}
    raw["optimisation"]["generations"] = 3
    return study_from_dict(raw, SMALL.parent)


def test_study_on_two_dask_workers_equals_serial(executor, tmp_path):
    """Same designs, same outputs bit for bit, same best design (results arrive out of order on
    Dask; the journal is compared by design hash)."""
    assert executor.workers == 2
    spec = _spec()
    runs = {}
    for name, ex in (("serial", SerialExecutor()), ("dask", executor)):
        with Journal(tmp_path / f"{name}.sqlite", spec.fingerprint) as journal:
            runs[name] = (run_study(spec, journal, ex), {r.hash: (r.status, r.outputs) for r in journal.records()})
    (serial, serial_records), (dask, dask_records) = runs["serial"], runs["dask"]
    assert dask_records == serial_records
    assert dask.best.design == serial.best.design and dask.best.outputs == serial.best.outputs
    for a, b in zip(dask.optimisation.history, serial.optimisation.history):
        assert a.best_f.tolist() == b.best_f.tolist() and a.best_x.tolist() == b.best_x.tolist()


def _job(path: Path, seed: int) -> Path:
    path.write_text(f"""
name = "qc_{seed}"
[source]
kind = "road"
road_class = "C"
length = 100.0
dx = 0.05
seed = {seed}
speed = 20.0
rate = 200.0
[model]
kind = "quarter_car"
sprung_mass = 350.0
unsprung_mass = 40.0
spring_stiffness = 25000.0
damping = 1800.0
tyre_stiffness = 200000.0
[outputs]
rainflow = ["tyre_force"]
plots = false
""")
    return path


def test_batch_on_dask_matches_direct_runs(executor, tmp_path):
    """Each row equals the summary of run_job on that job file in this process; a broken job is
    a failed row with its reason and the batch goes on; a restarted batch skips finished jobs."""
    from roadload._io import to_jsonable
    from roadload.jobs._pipeline import run_job
    from roadload.jobs._schema import load_job

    jobs = [_job(tmp_path / f"road_{s}.toml", s) for s in (1, 2, 3)]
    broken = tmp_path / "broken.toml"
    broken.write_text("[source]\nkind = 'measurement'\nfile = 'nowhere.csv'\nchannels = {z = 'a'}\n")
    table = run_batch(jobs + [broken], tmp_path / "out", executor)
    assert list(table["status"]) == ["ok", "ok", "ok", "failed"]
    assert "nowhere.csv" in table["reason"].iloc[3]
    for i, job in enumerate(jobs):
        direct = flatten(to_jsonable(run_job(load_job(job)).summary))
        key = "channels.response.tyre_force.rms"
        assert key in direct
        for name, value in direct.items():
            assert table[name].iloc[i] == pytest.approx(value, rel=1e-12, abs=1e-12), name
        assert (tmp_path / "out" / job.stem / "summary.json").is_file()
    again = run_batch(jobs, tmp_path / "out", SerialExecutor())
    assert list(again["wall_time"]) == [0.0, 0.0, 0.0]  # read back, not run again
    assert list(again["channels.response.tyre_force.rms"]) == list(table["channels.response.tyre_force.rms"][:3])


def test_cli_study_on_a_running_scheduler(scheduler, tmp_path):
    """`roadload study --scheduler ADDR` runs on that cluster and gives the serial result."""
    import json

    from roadload.cli import main

    out = {}
    for name, options in (("dask", ["--scheduler", scheduler]), ("serial", ["--workers", "1"])):
        assert main(["study", str(SMALL), "--out", str(tmp_path / name), "--quiet", *options]) == 0
        out[name] = json.loads((tmp_path / name / "results" / "summary.json").read_text())["best"]
    assert out["dask"] == out["serial"]
