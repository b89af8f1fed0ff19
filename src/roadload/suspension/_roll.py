"""Opposite wheel travel (body roll) of a symmetric axle, from one corner and its mirror image.

Roll angle phi > 0 turns the body about +x (ISO 8855: left side up), so with the wheels on the
ground the left wheel moves down relative to the body by ``y_cp * tan(phi)`` and the right one
up by the same amount (y_cp: the design contact-point half track). The right corner is the
mirror of the left, so its curves at travel -s equal the left's at -s in its own signs.

Columns (rad, m): ``roll_angle``, ``travel_left``, ``travel_right``; ``camber_left`` and
``camber_right`` relative to the ground (body camber -/+ phi), ``toe_left``, ``toe_right``
(roll steer); ``roll_centre_y``, ``roll_centre_height``: the intersection of the two front-view
lines through the contact points perpendicular to their velocities (body frame), height above
the mean contact-point height.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from roadload import mbs
from roadload.suspension._kinematics import corner_positions, kinematics
from roadload.suspension._model_file import Suspension
from roadload.suspension._templates import build


def roll_kinematics(susp: Suspension, roll_angle) -> pd.DataFrame:
    """Roll camber, roll steer and roll centre over body roll angles (rad).

    Parameters
    ----------
    susp : Suspension
        A symmetric axle's corner model (:func:`roadload.suspension.load`); its left corner is built.
    roll_angle : float or array_like of float
        Body roll angles phi, rad (> 0: left side up, about +x).
    """
    corner = build(susp)
    phi = np.atleast_1d(np.asarray(roll_angle, dtype=float))
    half_track = float(corner.contact_patch(corner.compiled.initial_state())[1])
    travel_left = -half_track * np.tan(phi)
    left = kinematics(corner, travel_left)
    right = kinematics(corner, -travel_left)  # the mirror corner at -s, in its own signs
    centre = np.array([_roll_centre(corner, s) for s in travel_left])
    return pd.DataFrame({
        "roll_angle": phi, "travel_left": travel_left, "travel_right": -travel_left,
        "camber_left": left["camber"].to_numpy() - phi, "camber_right": right["camber"].to_numpy() + phi,
        "toe_left": left["toe"].to_numpy(), "toe_right": right["toe"].to_numpy(),
        "roll_centre_y": centre[:, 0], "roll_centre_height": centre[:, 1],
    })


def _front_view_line(corner, travel):
    state = corner_positions(corner, np.array([travel]), np.array([0.0]))[0]
    cm = corner.compiled
    vel = mbs.solve_velocity(cm, state, corner.unit_travel_rate())
    b = cm.index("upright")
    cp = corner.contact_patch(state)
    v = vel[b, 0:3] + np.cross(vel[b, 3:6], cp - state.r[b])
    return cp[1:], np.array([v[2], -v[1]])


def _roll_centre(corner, travel_left):
    p_left, d_left = _front_view_line(corner, travel_left)
    p_right, d_right = _front_view_line(corner, -travel_left)
    p_right, d_right = p_right * np.array([-1.0, 1.0]), d_right * np.array([-1.0, 1.0])  # mirror y
    t = np.linalg.solve(np.column_stack([d_left, -d_right]), p_right - p_left)
    point = p_left + t[0] * d_left
    return point[0], point[1] - 0.5 * (p_left[1] + p_right[1])
