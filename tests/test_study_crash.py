"""Study reliability: a design whose evaluation kills its worker (a segfault, an out-of-memory kill,
``os._exit``) is a failed design with that reason in the journal and the results, and the study goes
on, in worker processes (serial, ``--workers 1``) and on Dask workers (a local cluster).

The outside reference is the same study run in this process with the same designs raising a Python
exception instead of killing the process (:class:`SerialExecutor`): the same designs fail, every
other design has the same outputs bit for bit, and the journal holds every design exactly once.
"""

from __future__ import annotations

import os
import signal
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from roadload.study._evaluators import register
from roadload.study._execute import SerialExecutor
from roadload.study._journal import Journal
from roadload.study._processes import ProcessExecutor, death_reason
from roadload.study._runner import run_study
from roadload.study._study_file import study_from_dict

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

SMALL = Path(__file__).parent / "data" / "study" / "small_hardpoint.toml"

#: how a doomed design ends its worker, and the words its reason must hold
DEATHS = {"segv": "SIGSEGV", "exit": "exit code 3", "oom": "SIGKILL"}


@register("doomed_designs")
@dataclass(frozen=True)
class DoomedDesigns:
    """Kills its process on the designs named in ``doomed`` (hash -> how); ``inline``: raises instead."""

    name: str
    doomed: tuple = ()
    inline: bool = False

    def prepare(self, baseline):
        return self

    def __call__(self, susp):
        how = dict(self.doomed).get(susp.path.split()[-1])
        if how is not None and self.inline:
            raise RuntimeError(f"doomed design ({how})")
        if how == "segv":
            os.kill(os.getpid(), signal.SIGSEGV)
        elif how == "exit":
            os._exit(3)
        elif how == "oom":  # what the kernel's out-of-memory killer sends
            os.kill(os.getpid(), signal.SIGKILL)
        return {self.name: 0.0}


def _spec(doomed=(), inline=False, points=8):
    raw = tomllib.loads(SMALL.read_text())
    raw.pop("optimisation")
    raw["evaluators"].append({"name": "alive", "kind": "doomed_designs", "doomed": list(doomed), "inline": inline})
    raw["doe"] = {"method": "lhs", "points": points, "sensitivity": "none",
                  "variables": ["lca_outer.y", "tierod_outer.z"]}
    return study_from_dict(raw, SMALL.parent)


def _doomed(tmp_path, deaths):
    """The DOE's first design hashes (after the baseline), each given a way to die."""
    spec = _spec()
    with Journal(tmp_path / "harmless.sqlite", spec.fingerprint) as journal:
        run_study(spec, journal, SerialExecutor())
        hashes = [r.hash for r in journal.records() if r.stage == "doe"]
    return tuple(zip(hashes, deaths))


def _records(spec, path, executor):
    with Journal(path, spec.fingerprint) as journal:
        run_study(spec, journal, executor)
        return journal.records()


def _check_against_inline(tmp_path, doomed, executor):
    reference = _records(_spec(doomed, inline=True), tmp_path / "inline.sqlite", SerialExecutor())
    records = _records(_spec(doomed), tmp_path / "crash.sqlite", executor)
    assert len({r.hash for r in records}) == len(records)  # every design exactly once
    assert {r.hash: (r.status, r.outputs) for r in records} == {r.hash: (r.status, r.outputs) for r in reference}
    reasons = {r.hash: r.reason for r in records}
    for key, how in doomed:
        assert reasons[key].startswith("WorkerDied:"), reasons[key]
        if isinstance(executor, ProcessExecutor):  # Dask says KilledWorker, not how the worker died
            assert DEATHS[how] in reasons[key], reasons[key]
    assert sum(r.status == "failed" for r in records) == len(doomed)


@pytest.mark.parametrize("workers", [1, 2])
def test_worker_processes_survive_designs_that_kill_them(tmp_path, workers):
    doomed = _doomed(tmp_path, ["segv", "exit", "oom"])
    _check_against_inline(tmp_path, doomed, ProcessExecutor(workers))


def test_dask_workers_killed_by_a_design_record_it_as_failed(tmp_path):
    """A local cluster of 2 worker processes: the design that segfaults its worker comes back as
    KilledWorker, is tried alone and recorded as failed; the study ends with every other design."""
    from roadload.study._execute import DaskExecutor

    doomed = _doomed(tmp_path, ["segv"])
    executor = DaskExecutor(workers=2)
    try:
        _check_against_inline(tmp_path, doomed, executor)
    finally:
        executor.close()
    with Journal(tmp_path / "crash.sqlite", _spec(doomed).fingerprint) as journal:
        assert "KilledWorker" in journal.get(doomed[0][0]).reason


def test_failed_designs_reach_the_results_with_their_reason(tmp_path):
    """The command line: the killed design is a failed row of evaluations.csv with its reason, and
    the report's failed-evaluations section names it."""
    import pandas as pd

    from roadload.cli import main

    doomed = _doomed(tmp_path, ["segv"])
    raw = tomllib.loads(SMALL.read_text())
    study = tmp_path / "study.toml"
    model = (SMALL.parent / raw["study"]["model"]).resolve()
    text = SMALL.read_text().split("[optimisation]")[0].replace(raw["study"]["model"], model.as_posix())
    text += ('\n[[evaluators]]\nname = "alive"\nkind = "doomed_designs"\n'
             f'doomed = [["{doomed[0][0]}", "segv"]]\n'
             '\n[doe]\nmethod = "lhs"\npoints = 8\nsensitivity = "none"\n'
             'variables = ["lca_outer.y", "tierod_outer.z"]\n')
    study.write_text(text)
    out = tmp_path / "out"
    assert main(["study", str(study), "--out", str(out), "--workers", "1", "--quiet"]) == 0
    table = pd.read_csv(out / "results" / "evaluations.csv")
    failed = table[table["status"] == "failed"]
    assert len(failed) == 1 and "SIGSEGV" in failed["reason"].iloc[0]
    assert "SIGSEGV" in (out / "results" / "report.html").read_text()


def test_death_reason_names_signal_or_exit_code():
    assert "SIGSEGV" in death_reason(-signal.SIGSEGV) and "segmentation fault" in death_reason(-signal.SIGSEGV)
    assert "out-of-memory" in death_reason(-signal.SIGKILL)
    assert "exit code 3" in death_reason(3)
