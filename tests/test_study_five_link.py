"""The bundled five-link bumper study (examples/studies/five_link_bumper.toml), [SuspensionFatigueOpt]'s procedure.

Run on a tiny budget (1 s of the drive, 6 DOE points, 2 Morris trajectories, a GA of 6 x 2): the
chain DOE -> ranking -> two hardpoints (both their y and z) -> GA -> baseline and best, with the
isolation ratio before/after written. Outside references:

* the damage objective against a direct call of the fatigue functions on the same bumper load
  (rainflow, the S-N line, Palmgren-Miner) and against Miner's sum by hand,
  D = sum n_i (F_a,i / 1000 N)^5 / 1e6 ([SuspensionFatigueOpt] eq. 2): equal to 1e-12 (same
  arithmetic, different order of summation);
* the constraint: a design whose toe error exceeds the budget is infeasible (g > 0), and the best
  design the GA returns is within the budget.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from roadload import fatigue, study
from roadload._io import read_toml
from roadload.errors import InputError
from roadload.study._problem import OK
from roadload.study._runner import _select_hardpoints, hardpoint_of
from roadload.suspension import from_dict

STUDY = Path(__file__).resolve().parents[1] / "examples" / "studies" / "five_link_bumper.toml"


def _tiny_raw() -> dict:
    raw = read_toml(STUDY, "study file")
    raw["evaluators"][0]["duration"] = 1.0  # the first bumper strike is at 0.5 s
    raw["doe"].update(points=6, trajectories=2)
    raw["optimisation"].update(population=6, generations=2, surrogate=False)
    return raw


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    spec = study.study_from_dict(_tiny_raw(), STUDY.parent, where=str(STUDY))
    out = tmp_path_factory.mktemp("five_link")
    executor = study.make_executor(None, 1)
    with study.Journal(out / "journal.sqlite", spec.fingerprint) as journal:
        result = study.run_study(spec, journal, executor)
        records = journal.records()
    target = study.write_study(spec, result, records, out)
    return spec, result, records, target


def test_the_bundled_study_keeps_the_papers_settings():
    spec = study.load_study(STUDY)
    assert (spec.ga.population, spec.ga.crossover, spec.ga.mutation) == (40, 0.9, 0.05)
    assert spec.optimisation.generations == 13 and spec.doe.select == 2 and spec.doe.select_by == "hardpoint"
    assert [g.output for g in spec.problem.constraints] == ["toe_error"]
    assert spec.problem.constraints[0].upper == 30.0
    assert "RUNTIME" not in STUDY.read_text()  # the header holds the measured run time


def test_doe_selects_two_ball_joints_and_the_ga_moves_their_y_and_z(tiny):
    spec, result, records, _ = tiny
    assert len(result.ranking) == 8
    points = {hardpoint_of(n) for n in result.selected}
    assert len(points) == 2 and sorted(result.selected) == sorted(f"{p}.{a}" for p in points for a in "yz")
    assert len(result.optimisation.history) == 2
    assert {r.stage for r in records} >= {"baseline", "doe", "morris", "ga-000", "ga-001"}
    assert result.baseline.status == OK and result.best.status == OK


def test_the_toe_constraint_is_enforced(tiny):
    spec, result, records, _ = tiny
    problem = spec.problem
    assert result.best.outputs["toe_error"] <= 30.0
    violating = [r for r in records if r.status == OK and r.outputs["toe_error"] > 30.0]
    assert violating  # the DOE spans designs beyond the budget
    for r in violating:
        assert np.all(problem.constraint_values(r.outputs) > 0)  # infeasible by pymoo's g <= 0
    feasible = [r for r in records if r.status == OK and r.outputs["toe_error"] <= 30.0
                and r.stage.startswith("ga")]
    best = min(r.outputs["bumper_load_damage"] for r in feasible)
    assert result.optimisation.f[0] == pytest.approx(best, rel=1e-12)


def test_damage_objective_is_the_fatigue_functions_on_the_same_load(tiny):
    spec, result, _, _ = tiny
    evaluator = next(e for e in spec.problem.evaluators if e.name == "bumper_load")
    baseline = from_dict(spec.problem.space.baseline_data)
    force = evaluator.channel(evaluator.histories(baseline, outputs=["bump_stop"]))
    cycles = fatigue.rainflow(force, residue="repeat")
    curve = fatigue.SNCurve(k=5.0, sd=1000.0, nd=1e6, k2=5.0)
    direct = fatigue.damage(cycles, curve)
    by_hand = float(np.sum(cycles.counts * (cycles.ranges / 2 / 1000.0) ** 5 / 1e6))
    assert result.baseline.outputs["bumper_load_damage"] == pytest.approx(direct, rel=1e-12)
    assert direct == pytest.approx(by_hand, rel=1e-12)
    assert direct > 0  # the bumper is struck in the record
    hours = 0.8 / direct * (force.size / evaluator.rate) / 3600.0  # eq. 3, critical damage a = 0.8
    assert result.baseline.outputs["bumper_load_hours"] == pytest.approx(hours, rel=1e-12)


def test_isolation_ratio_before_and_after_is_written(tiny):
    _, _, _, target = tiny
    table = pd.read_csv(Path(target) / "isolation.csv")
    assert {"frequency_hz", "vir_before_db", "vir_after_db"} <= set(table.columns)
    assert np.all(np.isfinite(table["vir_before_db"])) and len(table) > 10
    before_after = pd.read_csv(Path(target) / "before_after.csv").set_index("output")
    assert before_after.loc["toe_error", "after"] <= 30.0


def test_select_by_hardpoint_keeps_every_coordinate_of_the_best_points():
    names = ("a.y", "a.z", "b.y", "b.z", "c.y", "c.z")
    ranking = [("b.z", 1.0), ("c.y", 0.9), ("a.y", 0.8), ("b.y", 0.1), ("c.z", 0.05), ("a.z", 0.0)]
    assert _select_hardpoints(ranking, names, 2) == ("b.y", "b.z", "c.y", "c.z")
    assert _select_hardpoints(ranking, names, 1) == ("b.y", "b.z")


def test_select_by_accepts_only_variable_or_hardpoint():
    raw = _tiny_raw()
    raw["doe"]["select_by"] = "joint"
    with pytest.raises(InputError, match="select_by"):
        study.study_from_dict(raw, STUDY.parent, where=str(STUDY))
