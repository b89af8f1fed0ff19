"""A small hardpoint study on the bundled double wishbone ([SuspensionFatigueOpt]'s GA, user story 2): the GA
lowers the quasi-static jounce-bumper load while the toe constraint holds, and the same seed
gives the same result twice. The results are re-checked outside the study machinery."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from roadload import suspension
from roadload.study._execute import SerialExecutor
from roadload.study._journal import Journal
from roadload.study._runner import run_study
from roadload.study._study_file import load_study

SMALL = Path(__file__).parent / "data" / "study" / "small_hardpoint.toml"


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    spec = load_study(SMALL)
    results = []
    for i in range(2):
        with Journal(tmp_path_factory.mktemp(f"run{i}") / "journal.sqlite", spec.fingerprint) as journal:
            results.append((run_study(spec, journal, SerialExecutor()), journal.records()))
    return spec, results


def test_study_reduces_the_bumper_load_and_meets_the_toe_constraint(two_runs):
    spec, [(result, records), _] = two_runs
    base, best = result.baseline.outputs, result.best.outputs
    assert best["bumper_load"] < 0.97 * base["bumper_load"]  # at least 3 % less (6 % with the example's GA)
    assert best["toe_error"] <= 30.0
    # recomputed directly from the model file with the best hardpoints, not through the study
    data = spec.problem.space.apply(result.best.design)
    susp = suspension.from_dict(data)
    grid = np.linspace(-0.08, 0.08, 9)
    toe = suspension.kinematics(susp, grid)["toe"].to_numpy()
    toe0 = suspension.kinematics(suspension.from_dict(spec.problem.space.baseline_data), grid)["toe"].to_numpy()
    assert np.sum(((toe - toe0) * 180 / np.pi * 60) ** 2) == pytest.approx(best["toe_error"], rel=1e-12)
    history = result.optimisation.history
    assert [h.index for h in history] == list(range(6))
    assert history[-1].best_f[0] == pytest.approx(best["bumper_load"])


def test_same_seed_same_study(two_runs):
    """Determinism: both runs evaluate the same designs in the same order, with the same outputs."""
    _, [(first, records1), (second, records2)] = two_runs
    assert first.best.design == second.best.design
    assert first.best.outputs == second.best.outputs
    assert [(r.hash, r.outputs) for r in records1] == [(r.hash, r.outputs) for r in records2]


def test_nsga2_study_gives_a_front_between_load_and_toe_error(tmp_path):
    """Two objectives (bumper load, toe error): NSGA-II's front trades one against the other, so
    along it, sorted by rising load, the toe error falls (non-domination); the baseline (toe
    error 0) or a design near it is on the front's low-error end."""
    import sys

    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover
        import tomli as tomllib
    from roadload.study._study_file import study_from_dict

    raw = tomllib.loads(SMALL.read_text())
    raw["objectives"].append({"output": "toe_error"})
    raw["constraints"] = []
    raw["optimisation"].update(algorithm="nsga2", generations=4)
    spec = study_from_dict(raw, SMALL.parent)
    with Journal(tmp_path / "j.sqlite", spec.fingerprint) as journal:
        result = run_study(spec, journal, SerialExecutor())
    front = result.optimisation.pareto_f[np.argsort(result.optimisation.pareto_f[:, 0])]
    assert len(front) >= 3
    assert np.all(np.diff(front[:, 1]) <= 1e-9)  # non-dominated: lower load costs toe error
    assert front[:, 1].min() <= 1.0 and front[:, 0].min() < result.baseline.outputs["bumper_load"]


@pytest.mark.parametrize("doe", [
    {"method": "sobol", "points": 16, "sensitivity": "sobol", "select": 1},
    {"method": "full_factorial", "levels": 3, "sensitivity": "none", "select": 1},
])
def test_doe_stage_ranks_and_selects(doe, tmp_path):
    """DOE-only studies: the toe error depends far more on the tie-rod end height than on the
    lower ball joint's y over these ranges (the tie rod sets bump steer directly), so with each
    output's scores normalised both rank first for one output; the selection takes `select`
    variables and the response surfaces fit the DOE (a quadratic in two variables)."""
    import sys

    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover
        import tomli as tomllib
    from roadload.study._study_file import study_from_dict

    raw = tomllib.loads(SMALL.read_text())
    raw["doe"] = doe
    del raw["optimisation"]
    spec = study_from_dict(raw, SMALL.parent)
    with Journal(tmp_path / "j.sqlite", spec.fingerprint) as journal:
        result = run_study(spec, journal, SerialExecutor())
    assert len(result.selected) == 1 and {n for n, _ in result.ranking} == {"lca_outer.y", "tierod_outer.z"}
    assert result.response_surfaces["bumper_load"].r_squared > 0.99
    effects = result.main_effects["bumper_load"]
    assert effects["lca_outer.y"] < 0  # the joint moved outboard lowers the damper's motion ratio
    if doe["sensitivity"] == "sobol":
        s1 = result.sensitivity["toe_error"]["S1"]
        assert s1["tierod_outer.z"] > s1["lca_outer.y"]
