"""Five-link template (SuspensionFatigueOpt): five massless links on the wheel carrier.

Outside references: Gruebler's count (6 - 5 links = 1 dof) against the Jacobian rank; the
constancy of every link length along the sweep (the definition of a rigid link, checked from the
reported positions, not from Phi); virtual work (spring compression x motion ratio = wheel load);
and W = J^T R with the five link forces and the spring force (Kluziewicz2015, eq. 2 applied to this axle).
"""

from pathlib import Path

import numpy as np
import pytest

from roadload import mbs, suspension
from roadload.errors import InputError
from roadload.suspension import _kinetostatics as kinetostatics
from roadload.suspension import _loads as loads
from roadload.suspension._kinematics import corner_positions

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "models"

MODEL = str(EXAMPLES / "rear_five_link.toml")
LINKS = ("upper_front", "upper_rear", "lower_front", "lower_rear", "tierod")


@pytest.fixture(scope="module")
def susp():
    return suspension.load(MODEL)


def test_five_link_mobility_and_rigid_links(susp):
    corner = suspension.build(susp)
    report = mbs.check_model(corner.compiled)
    assert (report.gruebler, report.dof, report.drivers) == (1, 1, 1)
    hp = corner.hardpoints
    travel = np.linspace(-0.08, 0.08, 17)
    for state in corner_positions(corner, travel, np.zeros_like(travel)):
        for link in LINKS:
            outer = corner.point(state, "upright", hp[f"{link}_outer"])
            length = np.linalg.norm(outer - hp[f"{link}_inner"])
            design = np.linalg.norm(hp[f"{link}_outer"] - hp[f"{link}_inner"])
            assert length == pytest.approx(design, abs=1e-10)
    with pytest.raises(InputError, match="not steered"):
        suspension.kinematics(susp, [0.0], rack=0.01)


def test_five_link_virtual_work_and_jt_r(susp):
    curves = suspension.kinematics(susp, [0.025])
    w = np.array([-1500.0, 1000.0, 4000.0, 50.0, -400.0, 30.0])
    result = loads.static_loads(susp, w, travel=0.025)
    vertical = loads.static_loads(susp, [0.0, 0.0, 4000.0], travel=0.025)
    assert vertical.axial["spring"] * curves["spring_motion_ratio"].iloc[0] == pytest.approx(4000.0, rel=1e-9)
    lam = {}
    corner = suspension.build(susp)
    state = corner_positions(corner, np.array([0.025]), np.array([0.0]))[0]
    hp = corner.hardpoints
    for link in LINKS:
        outer = corner.point(state, "upright", hp[f"{link}_outer"])
        e = (outer - hp[f"{link}_inner"]) / np.linalg.norm(outer - hp[f"{link}_inner"])
        lam[link] = -result.forces[link][0:3] @ e  # the link's force ON the carrier is -T e
    lam["spring"] = -result.axial["spring"]
    jac, names = kinetostatics.kinetostatic_jacobian(susp, 0.025)
    np.testing.assert_allclose(jac.T @ np.array([lam[n] for n in names]), w, atol=1e-6)
    assert lam["tierod"] == pytest.approx(result.axial["tierod"], rel=1e-9)


def test_degenerate_links_are_named_when_the_corner_is_built(susp):
    """Two links along the same line constrain the same motion: the later one is named redundant
    (and the corner is then one dof short of being driven by travel alone)."""
    import dataclasses

    from roadload.errors import ModelError

    hp = {k: v.copy() for k, v in susp.hardpoints.items()}
    inner, outer = hp["upper_front_inner"], hp["upper_front_outer"]
    hp["upper_rear_inner"] = inner.copy()
    hp["upper_rear_outer"] = outer + 0.5 * (outer - inner)
    degenerate = dataclasses.replace(susp, hardpoints=hp)
    with pytest.raises(ModelError, match="upper_rear equation 'length'"):
        suspension.build(degenerate)
