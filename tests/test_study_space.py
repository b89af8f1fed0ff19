"""Design spaces, study files, evaluators: units, paths, errors naming the key, failed designs,
and the quasi-static bump-stop force against an independent integration of the motion ratio."""

from __future__ import annotations

import copy
import sys
from pathlib import Path

import numpy as np
import pytest

from roadload import suspension
from roadload.errors import InputError
from roadload.study._evaluators import BumpStopForce, CurveError, PeakStaticLoad
from roadload.study._problem import FAILED, OK, evaluate
from roadload.study._space import DesignSpace, design_hash, make_variable
from roadload.study._study_file import load_study, study_from_dict

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "examples" / "models" / "front_double_wishbone.toml"
SMALL = Path(__file__).parent / "data" / "study" / "small_hardpoint.toml"


@pytest.fixture(scope="module")
def model_data():
    return tomllib.loads(MODEL.read_text())


def test_hardpoint_variable_in_metres_on_a_model_in_mm(model_data):
    """An offset in m is converted to the model file's length unit (mm): +0.01 m = +10 mm."""
    v = make_variable("uca_outer.z", model_data, offset=(-0.02, 0.02), unit="m")
    assert v.baseline == pytest.approx(0.540) and (v.lower, v.upper) == pytest.approx((0.520, 0.560))
    space = DesignSpace((v,), model_data)
    data = space.apply({"uca_outer.z": 0.550})
    assert data["hardpoints"]["uca_outer"] == pytest.approx([-10.0, 685.0, 550.0])
    assert model_data["hardpoints"]["uca_outer"][2] == 540.0  # the baseline data is not touched
    susp = suspension.from_dict(data)
    assert susp.hardpoints["uca_outer"][2] == pytest.approx(0.550)


def test_property_paths_scale_and_units(model_data):
    """A scale multiplies the baseline; damper.scale multiplies the damping; any path works."""
    k = make_variable("spring.stiffness", model_data, scale=(0.8, 1.2))
    c = make_variable("damper.scale", model_data, bounds=(0.5, 2.0))
    m = make_variable("bodies.upright.mass", model_data, offset=(-5.0, 5.0), unit="kg")
    space = DesignSpace((k, c, m), model_data)
    data = space.apply({"spring.stiffness": 80000.0, "damper.scale": 1.5, "bodies.upright.mass": 40.0})
    assert data["spring"]["stiffness"] == 80000.0
    assert data["damper"]["damping"] == pytest.approx(4500.0)
    assert data["bodies"]["upright"]["mass"] == 40.0
    assert (k.lower, k.upper) == pytest.approx((60000.0, 90000.0))


@pytest.mark.parametrize("name, options, message", [
    ("uca_outer.w", {"offset": (-1, 1)}, "no 'uca_outer'"),
    ("spring.colour", {"offset": (-1, 1)}, "no 'spring.colour'"),
    ("model.name", {"offset": (-1, 1)}, "not a number"),
    ("uca_outer.y", {"offset": (1, -1)}, "below the upper"),
    ("uca_outer.y", {"offset": (-1, 1), "bounds": (0, 1)}, "exactly one"),
    ("uca_outer.y", {"offset": (-1, 1), "unit": "parsec"}, "unit 'parsec'"),
])
def test_bad_variables_name_the_problem(model_data, name, options, message):
    with pytest.raises(InputError, match=message):
        make_variable(name, model_data, **options)


def test_design_hash_is_exact_and_order_free():
    a = {"x": 0.1, "y": 2.0}
    assert design_hash(a) == design_hash({"y": 2.0, "x": 0.1})
    assert design_hash(a) != design_hash({"x": 0.1 + 1e-16 * 2, "y": 2.0})


def test_study_file_errors_name_the_file_and_key(tmp_path):
    raw = tomllib.loads(SMALL.read_text())
    raw["optimisation"]["mutation"] = 2.0
    with pytest.raises(InputError, match=r"optimisation\.mutation"):
        study_from_dict(raw, SMALL.parent, where="s.toml")
    raw = tomllib.loads(SMALL.read_text())
    raw["constraints"][0]["output"] = "camber_error"
    with pytest.raises(InputError, match="camber_error"):
        study_from_dict(raw, SMALL.parent, where="s.toml")
    raw = tomllib.loads(SMALL.read_text())
    raw["evaluators"][1]["colum"] = "toe"
    with pytest.raises(InputError, match=r"evaluators\.1.*colum"):
        study_from_dict(raw, SMALL.parent, where="s.toml")
    raw = tomllib.loads(SMALL.read_text())
    raw["study"]["model"] = "missing.toml"
    with pytest.raises(InputError, match=r"study\.model"):
        study_from_dict(raw, SMALL.parent, where="s.toml")


def test_a_design_that_cannot_assemble_is_recorded_failed_with_its_reason():
    """The outer tie-rod end pushed 0.5 m inboard: the tie rod can no longer reach, the Newton
    assembly fails; the evaluation returns status failed with the reason instead of raising."""
    raw = tomllib.loads(SMALL.read_text())
    raw["variables"][1] = {"name": "tierod_outer.y", "offset": [-500.0, 0.0], "unit": "mm"}
    spec = study_from_dict(raw, SMALL.parent)
    base_y = spec.problem.space.baseline[1]
    ok = evaluate(spec.problem, {"tierod_outer.y": base_y})
    bad = evaluate(spec.problem, {"tierod_outer.y": base_y - 480.0})
    assert ok.status == OK and ok.outputs["toe_error"] == pytest.approx(0.0, abs=1e-9)
    assert bad.status == FAILED and bad.reason and not bad.outputs
    assert bad.hash == design_hash({"tierod_outer.y": base_y - 480.0})


def test_bump_stop_force_against_the_integrated_damper_motion_ratio():
    """Independent check of the quasi-static bumper load: the damper length at travel s is
    L(s) = L0 - int_0^s MR_d dt with the damper motion ratio MR_d from the K&C velocity analysis
    (kinematics' damper_motion_ratio column, trapezoid rule on 161 points: error ~ (ds^2/12) MR''
    ~ 1e-8 m, 0.005 N), and the stop pushes k (L_contact - L) once L < L_contact."""
    susp = suspension.load(MODEL)
    travel = 0.085
    s = np.linspace(0.0, travel, 161)
    mr = suspension.kinematics(susp, s)["damper_motion_ratio"].to_numpy()
    length0 = np.linalg.norm(susp.hardpoints["damper_upper"] - susp.hardpoints["damper_lower"])
    length = length0 - np.sum(0.5 * (mr[1:] + mr[:-1]) * np.diff(s))
    contact = length0 - susp.bump_stop_clearance
    expected = susp.bump_stop_stiffness * max(contact - length, 0.0)
    force = BumpStopForce("bumper", travel=travel)(susp)["bumper"]
    assert expected > 1000.0  # the stop is in contact at full bump
    assert force == pytest.approx(expected, abs=0.05)


def test_curve_error_is_zero_for_the_baseline_and_the_sum_of_squares_otherwise():
    """sum (toe - toe_baseline)^2 in arcmin^2, against the K&C table computed directly."""
    base = suspension.load(MODEL)
    moved = copy.deepcopy(tomllib.loads(MODEL.read_text()))
    moved["hardpoints"]["tierod_outer"][2] += 3.0
    other = suspension.from_dict(moved)
    error = CurveError("toe_error", travel=(-0.05, 0.05), points=5).prepare(base)
    assert error(base)["toe_error"] == 0.0
    grid = np.linspace(-0.05, 0.05, 5)
    diff = (suspension.kinematics(other, grid)["toe"] - suspension.kinematics(base, grid)["toe"]).to_numpy()
    assert error(other)["toe_error"] == pytest.approx(np.sum((diff * 180 / np.pi * 60) ** 2), rel=1e-12)


def test_peak_static_load_is_the_largest_design_case_reaction():
    from roadload.suspension._loads import design_loads

    susp = suspension.load(MODEL)
    peak = PeakStaticLoad("ball_joint", element="lca_outer").prepare(susp)(susp)["ball_joint"]
    direct = max(np.linalg.norm(np.asarray(c.forces["lca_outer"])[0:3]) for c in design_loads(susp).values())
    assert peak == pytest.approx(direct, rel=1e-12)


def test_a_study_file_with_the_deprecated_preset_name_warns_and_loads_the_same_study():
    raw = tomllib.loads(SMALL.read_text())
    expected = study_from_dict(raw, SMALL.parent, where="s.toml").ga
    raw["optimisation"]["preset"] = "seed002"
    with pytest.warns(DeprecationWarning, match="fatigue_optimization_ga"):
        spec = study_from_dict(raw, SMALL.parent, where="s.toml")
    assert spec.ga == expected


def test_small_study_file_loads():
    spec = load_study(SMALL)
    assert spec.problem.space.names == ("lca_outer.y", "tierod_outer.z")
    assert (spec.ga.population, spec.ga.crossover, spec.ga.mutation) == (16, 0.9, 0.05)


def test_bump_stop_life_of_a_repeated_full_bump_cycle():
    """[SuspensionFatigueOpt] eq. 2-3 by hand: a block of n triangle cycles 0 -> 85 mm -> 0 of wheel travel
    gives n bumper-force cycles of range F (the full-bump force, checked above) from zero, so
    with N(S_a) = N_D (S_D / S_a)^k, D_block = n / N(F/2) and life = a / D_block blocks."""
    from roadload.study._evaluators import BumpStopLife

    susp = suspension.load(MODEL)
    n, rate = 5, 50.0
    one = np.concatenate([np.linspace(0.0, 0.085, 21), np.linspace(0.085, 0.0, 21)[1:-1]])
    history = np.tile(one, n)
    life = BumpStopLife("bumper", travel_history=tuple(history), rate=rate, sn_slope=5.0, sn_load=1000.0,
                        sn_cycles=1e6, critical_damage=0.8, points=41).prepare(susp)(susp)
    peak = BumpStopForce("f", travel=0.085)(susp)["f"]
    damage = n / (1e6 * (1000.0 / (peak / 2)) ** 5)
    # the two forces come from Newton solutions along 41- and 9-step paths (converged to ~1e-10 m
    # of position, ~1e-9 relative in force, ~5e-9 in force^5): rel 1e-7
    assert life["bumper_damage"] == pytest.approx(damage, rel=1e-7)
    assert life["bumper_hours"] == pytest.approx(0.8 / damage * history.size / rate / 3600.0, rel=1e-7)


def test_a_baseline_that_fails_stops_the_study_with_the_reason(tmp_path):
    """A wrong evaluator set-up (an element the model does not have) fails on every design: the
    study refuses to start instead of journaling hundreds of failures."""
    from roadload.study._execute import SerialExecutor
    from roadload.study._journal import Journal
    from roadload.study._runner import run_study

    raw = tomllib.loads(SMALL.read_text())
    raw["evaluators"].append({"name": "joint", "kind": "peak_static_load", "element": "lca_middle"})
    spec = study_from_dict(raw, SMALL.parent)
    with Journal(tmp_path / "j.sqlite", spec.fingerprint) as journal, \
            pytest.raises(InputError, match="baseline.*lca_middle"):
        run_study(spec, journal, SerialExecutor())


def test_failed_designs_do_not_stop_a_study(tmp_path):
    """A DOE reaching into geometry that cannot assemble (the outer tie-rod end up to 0.5 m
    inboard): those designs are journaled as failed with their reasons, the others are evaluated,
    the study finishes."""
    from roadload.study._execute import SerialExecutor
    from roadload.study._journal import Journal
    from roadload.study._runner import run_study

    raw = tomllib.loads(SMALL.read_text())
    raw["variables"][1] = {"name": "tierod_outer.y", "offset": [-500.0, 0.0], "unit": "mm"}
    raw["doe"] = {"method": "lhs", "points": 8, "sensitivity": "none", "select": 2}
    del raw["optimisation"]
    spec = study_from_dict(raw, SMALL.parent)
    with Journal(tmp_path / "j.sqlite", spec.fingerprint) as journal:
        result = run_study(spec, journal, SerialExecutor())
        records = journal.records()
    statuses = [r.status for r in result.doe_records]
    assert FAILED in statuses and OK in statuses
    assert len(records) == 9  # baseline + 8 DOE designs, each once
    assert all(r.reason for r in records if r.status == FAILED)
