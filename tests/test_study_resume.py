"""Kill-and-resume: a study process killed with SIGKILL mid-run, then restarted, completes with
every evaluation present exactly once, and the evaluations finished before the kill are not
repeated (counted by a log every evaluator call appends to); serially and with its evaluations on
Dask workers (a 2-worker local cluster the study reaches by its address, as ``--scheduler`` does:
the study process is killed, the workers live on)."""

from __future__ import annotations

import importlib.util
import os
import signal
import sqlite3
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import pytest

from roadload.errors import InputError
from roadload.study._execute import SerialExecutor
from roadload.study._journal import Journal
from roadload.study._runner import run_study

ROOT = Path(__file__).resolve().parents[1]
SMALL = Path(__file__).parent / "data" / "study" / "small_hardpoint.toml"

SCRIPT = '''
"""A study with a counting, slowed-down evaluator (each call appends its design hash to a log)."""
import sys, time
from dataclasses import dataclass
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:
    import tomli as tomllib

from roadload.study._evaluators import register
from roadload.study._execute import SerialExecutor
from roadload.study._journal import Journal
from roadload.study._runner import run_study
from roadload.study._study_file import study_from_dict


@register("counting_sleep")
@dataclass(frozen=True)
class CountingSleep:
    name: str
    log: str = ""
    pause: float = 0.02

    def prepare(self, baseline):
        return self

    def __call__(self, susp):
        with open(self.log, "a") as handle:
            handle.write(susp.path.split()[-1] + "\\n")
        time.sleep(self.pause)
        return {self.name: 0.0}


def spec(small: str, log: str):
    raw = tomllib.loads(Path(small).read_text())
    raw["evaluators"].append({"name": "calls", "kind": "counting_sleep", "log": log})
    raw["doe"] = {"method": "lhs", "points": 20, "sensitivity": "none", "variables": ["lca_outer.y", "tierod_outer.z"]}
    return study_from_dict(raw, Path(small).parent)


if __name__ == "__main__":
    small, log, journal_path = sys.argv[1:4]
    study = spec(small, log)
    if len(sys.argv) > 4:  # a Dask scheduler's address
        from roadload.study._execute import DaskExecutor

        executor = DaskExecutor(address=sys.argv[4])
    else:
        executor = SerialExecutor()
    with Journal(journal_path, study.fingerprint) as journal:
        result = run_study(study, journal, executor)
    executor.close()
    print(result.best.hash)
'''


def _lines(path: Path) -> int:
    return path.read_text().count("\n") if path.exists() else 0


def _hashes(journal: Path) -> list[str]:
    with sqlite3.connect(f"file:{journal}?mode=ro", uri=True) as db:
        return [h for (h,) in db.execute("SELECT hash FROM evaluations ORDER BY seq")]


@pytest.fixture(scope="module")
def module(tmp_path_factory):
    folder = tmp_path_factory.mktemp("resume")
    path = folder / "counting_study.py"
    path.write_text(SCRIPT)
    spec = importlib.util.spec_from_file_location("counting_study", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return folder, path, mod


@pytest.fixture(scope="module")
def scheduler():
    from distributed import LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    yield cluster.scheduler_address
    cluster.close()


@pytest.mark.parametrize("where", ["serial", "dask"])
def test_killed_study_resumes_without_repeating_or_losing(module, where, request, tmp_path):
    folder, script, mod = module
    folder = tmp_path
    # the uninterrupted reference, in this process
    reference_log = folder / "reference.log"
    reference = mod.spec(str(SMALL), str(reference_log))
    with Journal(folder / "reference.sqlite", reference.fingerprint) as journal:
        expected = run_study(reference, journal, SerialExecutor())
        expected_hashes = [r.hash for r in journal.records()]

    log, journal_path = folder / "calls.log", folder / "journal.sqlite"
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src") + os.pathsep + os.environ.get("PYTHONPATH", "")}
    command = [sys.executable, str(script), str(SMALL), str(log), str(journal_path)]
    # in flight at the kill: the one design of a serial study; on Dask, up to a chunk (at most 8
    # designs) per worker, which the workers finish after the kill and log
    in_flight = 1
    if where == "dask":
        command.append(request.getfixturevalue("scheduler"))
        in_flight = 2 * 8
    process = subprocess.Popen(command, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    # wait on the evaluator's call log, not the journal, so that the study's writes never meet
    # this test's reads
    while _lines(log) < 50 and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
    process.send_signal(signal.SIGKILL)
    _, stderr = process.communicate()
    assert process.returncode == -signal.SIGKILL, stderr.decode()  # killed, not finished
    before = _hashes(journal_path)
    # some but not all results were in the journal
    assert 50 - in_flight <= len(before) < len(expected_hashes), (len(before), in_flight)

    finished = subprocess.run(command, env=env, capture_output=True, text=True, timeout=120)
    assert finished.returncode == 0, finished.stderr
    after = _hashes(journal_path)
    assert len(after) == len(set(after))  # every evaluation exactly once
    assert set(after) == set(expected_hashes)  # none lost, none extra
    assert after[:len(before)] == before  # the results from before the kill are kept as they were
    calls = Counter(log.read_text().split())
    assert all(calls[h] == 1 for h in before)  # finished evaluations were not evaluated again
    assert sum(calls.values()) <= len(after) + in_flight  # at most those in flight at the kill, twice
    assert finished.stdout.strip() == expected.best.hash


def test_journal_refuses_another_study(tmp_path):
    with Journal(tmp_path / "j.sqlite", "study-a"):
        pass
    with pytest.raises(InputError, match="different study"):
        Journal(tmp_path / "j.sqlite", "study-b")
    with sqlite3.connect(tmp_path / "j.sqlite") as db:
        assert db.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
