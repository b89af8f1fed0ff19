"""The one bushing element: its frame options, and statics and dynamics on the same tables.

Outside references: Hooke's law in a rotated frame (a bushing with frame F and diagonal rates
K deflects under a global force f at its point by F K^-1 F^T f, and a 6x6 matrix equal to
diag(K) is the same law); the dynamics' static start (Newton on the time loop's forces,
:func:`roadload.mbs._dynamics.equilibrium`) against :func:`roadload.mbs.solve_statics` (an
independent Newton with central-difference tangents) on the same compiled model. Tolerances:
both solvers converge the force residual to 1e-9 relative or better, so positions agree to
~1e-12 m at these rates; 1e-10 m is used.
"""

import copy

import numpy as np
import pytest

from roadload import mbs, suspension
from roadload.errors import FileFormatError, ModelError
from roadload.mbs._dynamics import DynamicSystem, equilibrium
from roadload.mbs._joints import axis_frame
from test_suspension_double_wishbone import PLANAR

RATES = np.array([2.0e6, 5.0e5, 1.0e6, 3.0e3, 1.0e3, 2.0e3])
AXIS = np.array([1.0, -2.0, 0.5])


def _held(**frame):
    m = mbs.Model("held", gravity=(0, 0, 0))
    m.add_body("part", 2.0, (0.0, 0.0, 0.0), inertia=(0.1, 0.1, 0.1))
    m.add_bushing("mount", "ground", "part", (0.0, 0.0, 0.0), frame.pop("stiffness", RATES), **frame)
    return m


@pytest.mark.parametrize("options", [dict(axis=AXIS), dict(frame=axis_frame(AXIS)),
                                     dict(axis=AXIS, stiffness=np.diag(RATES))])
def test_rotated_bushing_deflects_by_f_k_inverse_ft(options):
    """Frame along AXIS (given as axis, as the explicit matrix, or with a 6x6 stiffness): the
    static deflection under a global force is F K^-1 F^T f."""
    force = np.array([1200.0, -800.0, 2500.0])
    m = _held(**options)
    solution = mbs.solve_statics(m, loads=[mbs.PointLoad("part", (0, 0, 0), force)])
    f = axis_frame(AXIS)
    expected = f @ ((f.T @ force) / RATES[0:3])
    np.testing.assert_allclose(solution.state.r[0], expected, atol=1e-10)


def test_global_frame_is_the_identity():
    m = _held(frame="global")
    assert np.array_equal(m.bushings[0].frame, np.eye(3))
    force = np.array([0.0, 300.0, 0.0])
    solution = mbs.solve_statics(m, loads=[mbs.PointLoad("part", (0, 0, 0), force)])
    np.testing.assert_allclose(solution.state.r[0], force / RATES[0:3], atol=1e-10)


def test_statics_and_the_dynamics_start_agree_on_one_model():
    """A body hanging on a bushing (frame along AXIS, gravity): solve_statics and the dynamics'
    equilibrium find the same position from the model's own bushing table."""
    m = mbs.Model("hanging")
    m.add_body("part", 30.0, (0.0, 0.0, 0.0), inertia=(0.1, 0.2, 0.3))
    m.add_bushing("mount", "ground", "part", (0.05, 0.0, 0.0), RATES, damping=RATES * 1e-3, axis=AXIS)
    static = mbs.solve_statics(m).state
    dynamic, _ = equilibrium(DynamicSystem.build(m), [])
    np.testing.assert_allclose(dynamic.r, static.r, atol=1e-10)
    np.testing.assert_allclose(dynamic.p, static.p, atol=1e-10)
    assert static.r[0, 2] < -1e-5  # it really hangs


def test_bad_frames_are_model_errors():
    with pytest.raises(ModelError, match="either axis or frame"):
        _held(axis=AXIS, frame="global")
    with pytest.raises(ModelError, match="frame 'local' unknown"):
        _held(frame="local")
    with pytest.raises(ModelError, match="rotation matrix"):
        _held(frame=np.diag([1.0, 2.0, 1.0]))
    with pytest.raises(ModelError, match="6 values"):
        _held(stiffness=RATES[0:3])


def _with_bushings(section):
    data = copy.deepcopy(PLANAR)
    data["bushings"] = {"lca_front": section}
    return data


def test_model_file_axes_key():
    """axes = "global": the identity frame; default "pivot": h along the arm's pivot axis."""
    k = [4e6, 3e6, 2e6, 50.0, 400.0, 300.0]
    glob = suspension.build(suspension.from_dict(_with_bushings({"stiffness": k, "axes": "global"})),
                            compliant=True)
    assert np.array_equal(glob.model.bushings[0].frame, np.eye(3))
    susp = suspension.from_dict(_with_bushings({"stiffness": k}))
    pivot = suspension.build(susp, compliant=True).model.bushings[0].frame
    hp = susp.hardpoints
    axis = (hp["lca_rear"] - hp["lca_front"]) / np.linalg.norm(hp["lca_rear"] - hp["lca_front"])
    np.testing.assert_allclose(pivot[:, 2], axis, atol=1e-15)
    with pytest.raises(FileFormatError, match=r"'<memory>'.*bushings\.lca_front\.axes"):
        suspension.from_dict(_with_bushings({"stiffness": k, "axes": "body"}))
    with pytest.raises(FileFormatError, match=r"bushings\.lca_front\.stiffness"):
        suspension.from_dict(_with_bushings({"stiffness": k[0:3], "axes": "global"}))
    with pytest.raises(FileFormatError, match=r"rotational_stiffness"):
        suspension.from_dict(_with_bushings({"stiffness": k, "rotational_stiffness": [1.0, 1.0, 1.0]}))
