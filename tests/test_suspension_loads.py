"""Static loads and the kinetostatic Jacobian of the double wishbone.

Outside references:
* Virtual work: with the rack held, the power of the wheel load over a unit wheel travel equals the
  spring's (compression x motion ratio) minus the weights' power; the motion ratio comes from the
  velocity solution of the K&C sweep, an independent path from the static multipliers.
* Newton-Euler balance of the upright: the reported forces ON the upright plus the wheel load sum
  to zero force and zero moment.
* [Kluziewicz2015] eq. 2, W = J^T R, with R read from the engine's reactions of a loaded corner.
Tolerances: the static solution is converged to 1e-9 of the largest force (~1e4 N), so 1e-6 N
(and 1e-6 N m) absolute is solver precision with margin; relative 1e-9 where forces are compared.
"""

from pathlib import Path

import numpy as np
import pytest

from roadload import mbs, suspension
from roadload.errors import InputError
from roadload.signals import Signal
from roadload.suspension import _kinetostatics as kinetostatics
from roadload.suspension import _loads as loads
from roadload.suspension._kinematics import corner_positions

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "models"

MODEL = str(EXAMPLES / "front_double_wishbone.toml")


@pytest.fixture(scope="module")
def susp():
    return suspension.load(MODEL)


@pytest.mark.parametrize("travel", [-0.05, 0.0, 0.04])
def test_vertical_wheel_load_is_spring_force_times_motion_ratio(susp, travel):
    """Fz (at the wheel centre, rack held) = f_spring * MR - weights' power per unit travel."""
    fz = 4500.0
    corner = suspension.build(susp)
    curves = suspension.kinematics(corner, [travel])
    result = loads.static_loads(susp, [0.0, 0.0, fz], travel=travel, at="wheel_center")
    ratio = curves["spring_motion_ratio"].iloc[0]
    assert result.axial["spring"] * ratio == pytest.approx(fz, rel=1e-9)
    with_weight = loads.static_loads(susp, [0.0, 0.0, fz], travel=travel, gravity=True)
    state = corner_positions(corner, np.array([travel]), np.array([0.0]))[0]
    vel = mbs.solve_velocity(corner.compiled, state, [1.0, 0.0])
    weight_power = sum(corner.compiled.masses[b] * corner.compiled.gravity @ vel[b, 0:3]
                       for b in range(corner.compiled.nb))
    assert with_weight.axial["spring"] * ratio == pytest.approx(fz + weight_power, rel=1e-9)


def test_kinematic_wheel_load_column_agrees_with_the_static_solution(susp):
    """wheel_load_z of the K&C table (virtual work on the force elements) against solve_statics
    with the travel free: the contact-point load that the spring, bump stop and weights hold."""
    curves = suspension.kinematics(susp, [0.02])
    fz = curves["wheel_load_z"].iloc[0]
    spring = curves["spring_force"].iloc[0]
    result = loads.static_loads(susp, [0.0, 0.0, fz], travel=0.02, at="contact_patch", gravity=True)
    assert result.axial["spring"] == pytest.approx(spring, rel=1e-9)


def _upright_balance(result, corner, state, wheel_point):
    total_f = result.wheel_load[0:3].copy()
    total_m = result.wheel_load[3:6] + np.cross(wheel_point, result.wheel_load[0:3])
    for name in ("lca_outer", "uca_outer", "tierod"):
        joint = next(j for j in corner.compiled.joints if j.name == name)
        design = joint.point_child if joint.kind == "distance" else joint.point
        at = corner.point(state, "upright", design)
        wrench = result.forces[name]
        total_f += wrench[0:3]
        total_m += wrench[3:6] + np.cross(at, wrench[0:3])
    return total_f, total_m


@pytest.mark.parametrize("case", ["braking_cornering_bump", "vertical_6g", "longitudinal_6g", "lateral_6g"])
def test_design_cases_balance_the_upright(susp, case):
    """[SuspensionLoadsMethod] design loads: forces ON the upright from its joints balance the wheel load."""
    results = loads.design_loads(susp)
    fz0 = susp.corner_load
    expected = loads.design_load_cases(susp)[case]
    assert np.abs(expected).max() in (3 * fz0, 6 * fz0)
    corner = suspension.build(susp)
    state = corner.compiled.initial_state()
    force, moment = _upright_balance(results[case], corner, state, corner.contact_patch(state))
    assert np.max(np.abs(force)) < 1e-6
    assert np.max(np.abs(moment)) < 1e-6


def test_braking_cornering_bump_components(susp):
    cases = loads.design_load_cases(susp, corner_load=4000.0)
    np.testing.assert_allclose(cases["braking_cornering_bump"][:3], [-4000.0, -4000.0, 12000.0])
    right = loads.design_load_cases(susp, corner_load=4000.0, side="right")
    assert right["lateral_6g"][1] == pytest.approx(24000.0)
    with pytest.raises(InputError, match="corner load"):
        loads.design_load_cases(susp, corner_load=-1.0)


def _member_forces(result, corner, state):
    """R of the default double-wishbone members from the engine's reactions ON the upright."""
    hp = corner.hardpoints
    r = {}
    upper = corner.point(state, "upright", hp["uca_outer"])
    e_front = upper - hp["uca_front"]
    e_rear = upper - hp["uca_rear"]
    basis = np.column_stack([e_front / np.linalg.norm(e_front), e_rear / np.linalg.norm(e_rear)])
    coeffs, residual, *_ = np.linalg.lstsq(basis, -result.forces["uca_outer"][0:3], rcond=None)
    r["uca_front"], r["uca_rear"] = coeffs
    for k, axis in enumerate("xyz"):
        r[f"lca_outer_{axis}"] = -result.forces["lca_outer"][k]
    r["tierod"] = result.axial["tierod"]
    return r, float(np.sqrt(residual[0])) if residual.size else 0.0


@pytest.mark.parametrize(("travel", "rack"), [(0.0, 0.0), (0.05, 0.0), (-0.04, 0.012)])
def test_jt_r_reproduces_the_wheel_load(susp, travel, rack):
    """[Kluziewicz2015] eq. 2: J(s, p)^T R = W for R from the static solution of a general wheel load."""
    w = np.array([-2500.0, 1800.0, 6000.0, 150.0, -900.0, 80.0])
    result = loads.static_loads(susp, w, travel=travel, rack=rack, at="wheel_center")
    corner = suspension.build(susp)
    state = corner_positions(corner, np.array([travel]), np.array([rack]))[0]
    r, planarity = _member_forces(result, corner, state)
    assert planarity < 1e-6  # the massless upper arm's ball-joint force lies in its plane
    jac, names = kinetostatics.kinetostatic_jacobian(susp, travel, rack)
    np.testing.assert_allclose(jac.T @ np.array([r[n] for n in names]), w, atol=1e-6)


def test_estimate_wheel_loads_over_a_history_and_warns_when_asked(susp):
    """Loads W(t) recovered from member forces R(t) generated by the engine at 4 positions."""
    travel = np.array([0.0, 0.02, 0.035, 0.01])
    rack = np.array([0.0, 0.002, -0.003, 0.0])
    w_true = np.array([[0, 0, 4200, 0, 0, 0], [-800, 500, 5200, 0, -250, 0],
                       [-1500, 900, 6100, 30, -480, 10], [300, -200, 4700, 0, 100, 0]], float)
    corner = suspension.build(susp)
    states = corner_positions(corner, travel, rack)
    names = [m.name for m in kinetostatics.default_members("double_wishbone")]
    samples = []
    for k in range(4):
        result = loads.static_loads(susp, w_true[k], travel=travel[k], rack=rack[k])
        r, _ = _member_forces(result, corner, states[k])
        samples.append([r[n] for n in names])
    forces = Signal(np.array(samples), 100.0, tuple(names), ("N",) * len(names))
    estimate = kinetostatics.estimate_wheel_loads(susp, forces, travel, rack)
    np.testing.assert_allclose(estimate.data[:, 0:6], w_true, atol=1e-6)
    assert np.all((estimate["condition_number"] > 1) & (estimate["condition_number"] < 1e3))
    with pytest.warns(kinetostatics.PoorConditioningWarning, match="sample 0"):
        kinetostatics.estimate_wheel_loads(susp, forces, travel, rack, warn_above=1.0)
    with pytest.raises(InputError, match="tierod"):
        kinetostatics.estimate_wheel_loads(susp, forces.select(names[:-1]), travel, rack)


def test_bad_wheel_load_is_an_input_error(susp):
    with pytest.raises(InputError, match="wheel_load"):
        loads.static_loads(susp, [1.0, 2.0])
    with pytest.raises(InputError, match="at="):
        loads.static_loads(susp, [0, 0, 1.0], at="hub")


def test_every_body_of_the_loaded_corner_is_in_balance(susp):
    """Newton-Euler balance of lca, uca, upright and rack (applied + all reactions = 0) for the
    braking-cornering-bump case with gravity, solved on the spring-held corner."""
    from test_mbs_statics import _balance

    kin = suspension.build(susp)
    state = kin.compiled.initial_state()
    length = mbs.element_results(kin.compiled, state)["spring"][0]
    held = suspension.build(susp, hold_travel="spring", spring_length=length)
    w = loads.design_load_cases(susp)["braking_cornering_bump"]
    point = loads.design_point_of(held, state, "upright", kin.contact_patch(state))
    applied = [mbs.PointLoad("upright", point, w[0:3], w[3:6])]
    solution = mbs.solve_statics(held.compiled, drive=[0.0], loads=applied, state=state)
    for body, residual in _balance(held.compiled, solution, applied).items():
        assert np.max(np.abs(residual)) < 1e-6, body


def test_static_loads_reads_as_a_mapping_of_element_wrenches(susp):
    result = loads.static_loads(susp, [0.0, 0.0, 4000.0])
    assert set(result) >= {"lca_front", "lca_rear", "uca_front", "uca_rear", "lca_outer", "uca_outer",
                           "tierod", "spring", "rack"}
    np.testing.assert_array_equal(result["lca_outer"], result.forces["lca_outer"])
    assert list(result.to_frame().columns) == ["fx", "fy", "fz", "mx", "my", "mz", "axial"]
    with pytest.raises(InputError, match="no element 'hub'"):
        result["hub"]


def test_right_corner_reactions_mirror_the_left(susp):
    """Mirror symmetry y -> -y: a mirrored load gives mirrored reactions (fy, mx, mz change sign)."""
    w = np.array([-2000.0, 1500.0, 5000.0, 100.0, -300.0, 40.0])
    mirror = np.array([1, -1, 1, -1, 1, -1])
    left = loads.static_loads(susp, w, travel=0.02, rack=0.005, side="left")
    right = loads.static_loads(susp, w * mirror, travel=0.02, rack=-0.005, side="right")
    for name in left:
        np.testing.assert_allclose(right[name], left[name] * mirror, atol=1e-6, err_msg=name)
    assert right.axial["tierod"] == pytest.approx(left.axial["tierod"], rel=1e-9)


def test_lower_ball_joint_carries_the_corner_weight_upper_nearly_none(susp):
    """[SuspensionLoadsMethod] sec. 4: with the spring on the lower arm, the lower ball joint carries the wheel's
    vertical load and the upper one almost none (its mean z load is "nearly zero"). Here: the
    upper joint's vertical share below 5 % and the lower one within 5 % of the wheel load."""
    result = loads.static_loads(susp, [0.0, 0.0, susp.corner_load], at="contact_patch")
    lower, upper = -result["lca_outer"][2], -result["uca_outer"][2]
    assert abs(upper) < 0.05 * susp.corner_load
    assert lower == pytest.approx(susp.corner_load, rel=0.05)


def test_grid_interpolated_jacobian_matches_the_exact_one_over_a_long_history(susp):
    """3000 samples of travel (+-50 mm) and rack (+-6 mm): W from the interpolated J within 1e-4
    of |W| of the per-sample exact J (bilinear error ~h^2 |J''| with h = 1.25 mm, 0.6 mm)."""
    n = 3000
    t = np.arange(n) / 400.0
    travel = 0.05 * np.sin(2 * np.pi * 1.3 * t)
    rack = 0.006 * np.sin(2 * np.pi * 0.4 * t + 0.5)
    names = [m.name for m in kinetostatics.default_members("double_wishbone")]
    rng = np.random.default_rng(3)
    forces = Signal(rng.normal(scale=2000.0, size=(n, len(names))), 400.0, tuple(names), ("N",) * len(names))
    exact = kinetostatics.estimate_wheel_loads(susp, forces, travel, rack, method="exact")
    grid = kinetostatics.estimate_wheel_loads(susp, forces, travel, rack, method="auto")
    scale = np.max(np.abs(exact.data[:, 0:6]))
    assert np.max(np.abs(grid.data[:, 0:6] - exact.data[:, 0:6])) < 1e-4 * scale
    np.testing.assert_allclose(grid["condition_number"], exact["condition_number"], rtol=1e-3)


def test_static_load_history_equals_static_loads_sample_by_sample(susp):
    """The once-compiled history (only the spring link's length changes per sample) against
    independent static_loads calls at three samples: the same equilibrium to solver precision."""
    travel = np.array([0.0, 0.03, -0.02, 0.05])
    rack = np.array([0.0, 0.004, -0.002, 0.0])
    w = np.array([[0, 0, 4200, 0, 0, 0], [-1200, 800, 5600, 0, -300, 20],
                  [500, -1500, 3900, 40, 150, 0], [-3000, 2500, 7000, 0, -800, 0]], float)
    signal = Signal(w, 200.0, loads.WRENCH, ("N", "N", "N", "N*m", "N*m", "N*m"))
    history = loads.static_load_history(susp, signal, travel, rack, at="contact_patch")
    for k in (0, 1, 3):
        single = loads.static_loads(susp, w[k], travel=travel[k], rack=rack[k], at="contact_patch")
        for name in ("lca_outer", "uca_outer", "lca_front", "tierod", "spring"):
            np.testing.assert_allclose(history[name].data[k], single[name], atol=1e-6, err_msg=name)
        assert history["spring_axial"].data[k, 0] == pytest.approx(single.axial["spring"], rel=1e-9)
    assert history["lca_outer"].names == loads.WRENCH and history["lca_outer"].rate == 200.0
