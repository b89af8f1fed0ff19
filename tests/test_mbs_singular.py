"""Singular linkages named by their free motion (the null vector of the full Jacobian).

The reference is geometry: a body held only at points on one line can turn about that line, and a
point on a rotation axis does not move; so every joint on that body stands on the line and none of its
equations holds the turn.
"""

from __future__ import annotations

import numpy as np
import pytest

from roadload import mbs
from roadload.errors import ModelError


def _crank(outer) -> mbs.Model:
    """An arm on a pivot axis (spherical + inline) whose outer ball carries a link to a slider driven
    along z; with ``outer`` on the pivot axis the arm spins freely and the slider cannot be driven."""
    m = mbs.Model("crank")
    m.add_body("arm", 1.0, (0.1, 0.0, 0.0), inertia=(0.01, 0.01, 0.01))
    m.add_body("slider", 1.0, (0.1, 0.4, 0.3), inertia=(0.01, 0.01, 0.01))
    m.add_joint("front", "spherical", "ground", "arm", (0.0, 0.0, 0.0))
    m.add_joint("rear", "inline", "ground", "arm", (0.4, 0.0, 0.0), axis=(1.0, 0.0, 0.0))
    m.add_joint("link", "distance", "arm", "slider", outer, point_child=(0.1, 0.4, 0.3))
    m.add_joint("guide", "translational", "ground", "slider", (0.1, 0.4, 0.3), axis=(0.0, 0.0, 1.0))
    m.add_driver("lift", "ground", "slider", (0.1, 0.4, 0.3), (0.0, 0.0, 1.0))
    return m


def test_crank_off_the_axis_is_a_sound_one_dof_linkage():
    report = mbs.check_model(_crank((0.2, 0.1, 0.0)))
    assert (report.dof, report.drivers, report.redundant_drivers) == (1, 1, ())


def test_crank_ball_on_the_pivot_axis_names_the_free_turn_and_its_points():
    """The link's arm end on the x axis: the arm turns about x freely, the slider is locked."""
    with pytest.raises(ModelError) as info:
        mbs.check_model(_crank((0.2, 0.0, 0.0)), point_names={"link": ("crank_pin", "slider_pin")})
    text = str(info.value)
    assert "singular linkage" in text and "drivers (lift)" in text
    assert "body 'arm' turns freely about the line through points front, rear, crank_pin" in text
    assert "joint(s) front, rear, link" in text and "move one of these points off that line" in text
    assert "slider_pin" not in text  # the slider does not take part in the free motion


def test_free_motion_is_the_rotation_about_the_pivot_axis():
    """The null vector itself: a pure turn of the arm about the x axis (the line through its points)."""
    from roadload.mbs._kernels import constraint_jacobian
    from roadload.mbs._singular import _null_vector

    cm = _crank((0.2, 0.0, 0.0)).compile()
    state = cm.initial_state()
    null = _null_vector(constraint_jacobian(state.r, state.p, cm.pint, cm.pflt, cm.m), 1e-8)
    arm_turn = null[3:6] / np.linalg.norm(null[3:6])
    assert abs(abs(arm_turn[0]) - 1.0) < 1e-9  # round-off of an SVD of a 12x12 unit-row matrix
    assert np.linalg.norm(null[0:3]) < 1e-9 and np.linalg.norm(null[6:12]) < 1e-9  # origin on the axis
