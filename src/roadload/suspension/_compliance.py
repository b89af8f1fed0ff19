"""Compliance (the C of K&C): wheel motion under a wheel load with the pivots on bushings.

As on a K&C rig, the wheel centre height and the rack are held (the travel and rack drivers),
a load acts at the contact patch or the wheel centre, and the corner settles on its bushings
(``[bushings]`` of the model file, :mod:`roadload.mbs._bushing`) in static equilibrium. The
result is the change from the unloaded compliant position at the same travel (which already
carries the spring force and the bushings' wind-up): compliance steer
(``toe_change``, toe-in positive), compliance camber (``camber_change``, top-out positive),
and the wheel-centre displacement (m), all per the signs of :func:`roadload.suspension.kinematics`.
The spring and bump stop act as in the car; gravity is left out (the rig carries the corner).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from roadload import mbs
from roadload.errors import ModelError
from roadload.suspension._kinematics import corner_positions
from roadload.suspension._loads import _wheel_load, design_point_of
from roadload.suspension._model_file import Suspension
from roadload.suspension._templates import build


def _camber_toe(corner, state):
    s = corner.spindle(state)
    return float(np.arcsin(np.clip(-s[2], -1, 1))), float(np.arctan2(s[0], corner.lateral * s[1]))


def compliance(susp: Suspension, wheel_load, travel=0.0, rack: float = 0.0, at: str = "contact_patch",
               side: str = "left") -> pd.DataFrame:
    """Compliance steer, camber and wheel-centre displacement under ``wheel_load`` along ``travel``.

    Parameters
    ----------
    wheel_load : Fx Fy Fz [Mx My Mz] (N, N m), global, the road's load on the wheel; Fz is taken by
        the rig that holds the wheel height.
    travel : wheel travel(s) from the design position, m.
    susp : Suspension
        The corner model (:func:`roadload.suspension.load`); it needs ``[bushings]``.
    rack : float
        Rack displacement from the design position, m (+y).
    at : {'contact_patch', 'wheel_center'}
        Where the wheel load acts.
    side : {'left', 'right'}
        The corner; the right mirrors the left (y -> -y).
    """
    if not susp.bushings:
        raise ModelError(f"model '{susp.name}' has no [bushings]: compliance needs compliant pivots")
    load = _wheel_load(wheel_load)
    travel = np.atleast_1d(np.asarray(travel, dtype=float))
    rigid = build(susp, side)
    soft = build(susp, side, compliant=True)
    states = corner_positions(rigid, travel, np.full(travel.shape, float(rack)))
    rows = []
    for s, state in zip(travel, states, strict=True):
        where = rigid.wheel_center(state) if at == "wheel_center" else rigid.contact_patch(state)
        point = design_point_of(soft, state, "upright", where)
        loads = [mbs.PointLoad("upright", point, load[0:3], load[3:6])]
        drive = soft.drive(s, rack)
        unloaded = mbs.solve_statics(soft.compiled, drive=drive, state=state, gravity=False).state
        loaded = mbs.solve_statics(soft.compiled, drive=drive, loads=loads, state=unloaded,
                                   gravity=False).state
        camber0, toe0 = _camber_toe(soft, unloaded)
        camber, toe = _camber_toe(soft, loaded)
        moved = soft.wheel_center(loaded) - soft.wheel_center(unloaded)
        rows.append([s, camber - camber0, toe - toe0, *moved])
    return pd.DataFrame(rows, columns=["travel", "camber_change", "toe_change", "wheel_center_dx",
                                       "wheel_center_dy", "wheel_center_dz"])
