"""MacPherson strut template (Kluziewicz2015) on the same engine.

Outside references: Gruebler's count against the Jacobian rank; the virtual-work balance of the
spring (compression x motion ratio = vertical wheel load); and [Kluziewicz2015] eq. 2, W = J^T R, with the
paper's own six internal forces: the two wishbone rods, the steering rod and the three top-mount
components, read from the engine's reactions of a loaded corner (tolerance: solver precision,
1e-6 N on loads of ~1e4 N).
"""

from pathlib import Path

import numpy as np
import pytest

from roadload import mbs, suspension
from roadload.suspension import _kinetostatics as kinetostatics
from roadload.suspension import _loads as loads
from roadload.suspension._kinematics import corner_positions

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "models"

MODEL = str(EXAMPLES / "front_macpherson.toml")


@pytest.fixture(scope="module")
def susp():
    return suspension.load(MODEL)


def test_macpherson_has_two_driven_dof_and_no_redundancy(susp):
    report = mbs.check_model(suspension.build(susp).compiled)
    assert (report.gruebler, report.dof, report.redundant) == (2, 2, ())


def test_macpherson_spring_times_motion_ratio_is_the_wheel_load(susp):
    curves = suspension.kinematics(susp, [0.03])
    result = loads.static_loads(susp, [0.0, 0.0, 3500.0], travel=0.03)
    assert result.axial["spring"] * curves["spring_motion_ratio"].iloc[0] == pytest.approx(3500.0, rel=1e-9)


@pytest.mark.parametrize(("travel", "rack"), [(0.0, 0.0), (0.04, -0.01), (-0.05, 0.008)])
def test_kluziewicz_six_internal_forces_give_the_wheel_load(susp, travel, rack):
    w = np.array([1200.0, -2200.0, 5000.0, -100.0, 600.0, -50.0])
    result = loads.static_loads(susp, w, travel=travel, rack=rack, at="wheel_center")
    corner = suspension.build(susp)
    state = corner_positions(corner, np.array([travel]), np.array([rack]))[0]
    hp = corner.hardpoints
    outer = corner.point(state, "upright", hp["lca_outer"])
    rods = np.column_stack([(outer - hp[n]) / np.linalg.norm(outer - hp[n])
                            for n in ("lca_front", "lca_rear")])
    coeffs, residual, *_ = np.linalg.lstsq(rods, -result.forces["lca_outer"][0:3], rcond=None)
    assert np.sqrt(residual[0]) < 1e-6  # the massless arm's force lies in its plane
    r = {"lca_front": coeffs[0], "lca_rear": coeffs[1], "tierod": result.axial["tierod"]}
    for k, axis in enumerate("xyz"):  # force of the strut on the chassis = - force on the rod
        r[f"top_mount_{axis}"] = -result.forces["top_mount"][k]
    jac, names = kinetostatics.kinetostatic_jacobian(susp, travel, rack)
    assert names == ("lca_front", "lca_rear", "tierod", "top_mount_x", "top_mount_y", "top_mount_z")
    np.testing.assert_allclose(jac.T @ np.array([r[n] for n in names]), w, atol=1e-6)
    assert 1.0 < kinetostatics.condition_number(jac, susp.wheel_radius) < 1e3
