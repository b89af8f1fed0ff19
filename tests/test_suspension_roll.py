"""Opposite wheel travel (roll) from a corner and its mirror image.

Outside references: mirror symmetry of a symmetric axle (left at +phi equals right at -phi), and,
at zero roll, the roll centre found as the intersection of the two wheels' front-view lines must
lie on the centreline at the height the single-corner construction gives (intersection of one
line with y = 0): two constructions of the same point.
"""

from pathlib import Path

import numpy as np
import pytest

from roadload import suspension
from roadload.suspension._roll import roll_kinematics

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "models"

MODEL = str(EXAMPLES / "front_double_wishbone.toml")


def test_roll_curves_are_mirror_symmetric_and_roll_centre_agrees_at_zero_roll():
    susp = suspension.load(MODEL)
    phi = np.radians(np.array([-3.0, -1.5, 0.0, 1.5, 3.0]))
    table = roll_kinematics(susp, phi)
    np.testing.assert_allclose(table["camber_left"], table["camber_right"][::-1].to_numpy(), atol=1e-12)
    np.testing.assert_allclose(table["toe_left"], table["toe_right"][::-1].to_numpy(), atol=1e-12)
    np.testing.assert_allclose(table["roll_centre_y"], -table["roll_centre_y"][::-1].to_numpy(), atol=1e-9)
    single = suspension.kinematics(susp, [0.0])["roll_centre_height"].iloc[0]
    assert table["roll_centre_y"].iloc[2] == pytest.approx(0.0, abs=1e-12)
    assert table["roll_centre_height"].iloc[2] == pytest.approx(single, abs=1e-12)
    assert table["travel_left"].iloc[4] < 0  # left side up: the left wheel hangs down
