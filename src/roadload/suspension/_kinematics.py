"""Kinematics and compliance (K&C) curves of one corner: parallel wheel travel and steering sweeps,
rigid or, with a ``wheel_load`` and the model file's ``[bushings]``, under load on a K&C rig.

Sign conventions (ISO 8855 axes, x forward, y left, z up; figures for either side are reported
as for that side's wheel, so left and right of a symmetric car give the same curves):

* ``camber``: top of the wheel outboard positive (rad). ``toe``: toe-in positive (front of the
  wheel towards the centreline), so the toe-vs-travel curve is the bump steer (rad).
* ``kingpin_inclination``: top of the steering axis inboard positive; ``caster``: top rearward
  positive (rad). The steering axis runs lca_outer -> uca_outer (double wishbone) or
  lca_outer -> top_mount (MacPherson).
* ``scrub_radius``: lateral distance from the steering axis' ground point to the contact point,
  positive when the ground point lies inboard; ``mechanical_trail``: longitudinal distance,
  positive when the ground point lies ahead of the contact point (m). The ground is the plane
  through the current contact point.
* ``track_change``: outboard movement of this wheel's contact point (half the track change of a
  symmetric axle); ``wheelbase_change``: forward movement of the wheel centre (m).
* ``roll_centre_height``: kinematic roll centre above the ground: the line through the contact
  point perpendicular to its front-view velocity (it passes through the front-view instant centre)
  meets the vehicle centreline y = 0 there (m).
* ``anti_dive_angle``: side-view angle of the same construction for the contact point (outboard
  brakes); ``anti_squat_angle``: for the wheel centre (drive torque into the chassis) (rad).
  ``anti_dive`` (fraction) = tan(anti_dive_angle) * wheelbase / cg_height * brake_front_fraction,
  when the model file has vehicle data.
* ``spring_motion_ratio``, ``damper_motion_ratio``: compression per unit wheel travel.
* ``wheel_load_z``: vertical contact-point load that holds the corner at this travel against
  spring, bump stop and the weights of the corner's bodies, by virtual work (N);
  ``wheel_rate`` = d(wheel_load_z)/d(travel) along the sweep (N/m), which includes the change of
  motion ratio with travel.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from roadload import mbs
from roadload.errors import InputError, ModelError
from roadload.mbs._forces import element_states
from roadload.suspension._model_file import Suspension
from roadload.suspension._templates import Corner, build

COLUMNS = ("travel", "rack", "wheel_center_x", "wheel_center_y", "wheel_center_z", "camber", "toe",
           "caster", "kingpin_inclination", "scrub_radius", "mechanical_trail", "track_change",
           "wheelbase_change", "roll_centre_height", "anti_dive_angle", "anti_squat_angle",
           "spring_length", "spring_force", "spring_motion_ratio", "damper_motion_ratio",
           "wheel_load_z", "wheel_rate")


def corner_positions(corner: Corner, travel: np.ndarray, rack: np.ndarray) -> list[mbs.State]:
    """Positions along (travel, rack), each half of the path continued from the design position."""
    if not corner.steered and np.any(rack != 0):
        raise InputError(f"corner '{corner.compiled.name}' is not steered: rack must be 0")
    path = np.column_stack([travel, rack]) if corner.steered else np.asarray(travel, float)[:, None]
    start = int(np.argmin(np.linalg.norm(path, axis=1)))
    ahead = mbs.sweep_positions(corner.compiled, path[start:])
    behind = mbs.sweep_positions(corner.compiled, path[:start][::-1]) if start > 0 else []
    return behind[::-1] + ahead


def kinematics(susp: Suspension | Corner, travel, rack=0.0, wheel_load=None,
               side: str = "left") -> pd.DataFrame:
    """K&C curves along wheel travel and/or rack travel (columns and signs: module docstring).

    Parameters
    ----------
    susp : a loaded model (:func:`roadload.suspension.load`) or an already built corner.
    travel : wheel-centre vertical displacement from the design position, m (scalar or array).
    rack : rack displacement from the design position, m, +y (scalar or array of the same length).
    wheel_load : optional Fx Fy Fz [Mx My Mz] (N, N m) at the contact patch, as on a K&C rig that
        holds the wheel height: the positions are then the static equilibrium of the corner on its
        ``[bushings]`` under that load (:func:`roadload.suspension.compliance`), and the geometric
        columns are read there; the rate columns (motion ratios, roll centre, anti-dive/squat,
        wheel_load_z, wheel_rate) stay those of the rigid linkage at the same travel. A model
        without bushings is rigid, so its curves do not depend on the load (ModelError).
    side : {'left', 'right'}
        The corner to build when ``susp`` is a model (ignored for a built corner).

    Raises
    ------
    AssemblyError
        If the corner cannot be assembled somewhere on the path (names the travel/rack value).
    """
    corner = susp if isinstance(susp, Corner) else build(susp, side)
    travel = np.atleast_1d(np.asarray(travel, dtype=float))
    rack = np.broadcast_to(np.atleast_1d(np.asarray(rack, dtype=float)), travel.shape).copy()
    if travel.ndim != 1 or not np.all(np.isfinite(travel)) or not np.all(np.isfinite(rack)):
        raise InputError("travel and rack must be finite 1-D arrays (m) of the same length")
    states = corner_positions(corner, travel, rack)
    design = build_design_reference(corner)
    if wheel_load is None:
        rows = [_measure(corner, state, corner, state, design) for state in states]
    else:
        soft, loaded = _loaded_positions(corner, states, travel, rack, wheel_load)
        rows = [_measure(soft, geo, corner, state, design) for geo, state in zip(loaded, states, strict=True)]
    table = pd.DataFrame(rows, columns=COLUMNS[2:-1])
    table.insert(0, "rack", rack)
    table.insert(0, "travel", travel)
    table["wheel_rate"] = _derivative(table["wheel_load_z"].to_numpy(), travel)
    susp_data = corner.suspension
    if susp_data.wheelbase and susp_data.cg_height:
        table["anti_dive"] = (np.tan(table["anti_dive_angle"]) * susp_data.wheelbase / susp_data.cg_height
                              * susp_data.brake_front_fraction)
    return table


def _loaded_positions(corner, states, travel, rack, wheel_load):
    from roadload.suspension._loads import _wheel_load, design_point_of

    susp = corner.suspension
    if not susp.bushings:
        raise ModelError(f"model '{susp.name}' has rigid pivots (no [bushings]): its K&C curves do not "
                         f"depend on the wheel load; add [bushings] for compliance")
    load = _wheel_load(wheel_load)
    soft = build(susp, corner.side, compliant=True)
    out = []
    for s, p, state in zip(travel, rack, states, strict=True):
        point = design_point_of(soft, state, "upright", corner.contact_patch(state))
        applied = [mbs.PointLoad("upright", point, load[0:3], load[3:6])]
        solution = mbs.solve_statics(soft.compiled, drive=soft.drive(s, p), loads=applied, state=state,
                                     gravity=False)
        out.append(solution.state)
    return soft, out


def build_design_reference(corner: Corner) -> dict:
    state = corner.compiled.initial_state()
    return {"contact_patch": corner.contact_patch(state), "wheel_center": corner.wheel_center(state)}


def _derivative(values: np.ndarray, x: np.ndarray) -> np.ndarray:
    if values.size < 2 or np.any(np.diff(x) == 0):
        return np.full(values.shape, np.nan)
    return np.gradient(values, x)


def _measure(corner: Corner, state: mbs.State, rigid: Corner, rigid_state: mbs.State,
             design: dict) -> list[float]:
    """Curves at ``state`` of ``corner``; rates from the rigid linkage ``rigid`` at ``rigid_state``."""
    lat = corner.lateral
    s = corner.spindle(state)
    wc = corner.wheel_center(state)
    cp = corner.contact_patch(state)
    (b_low, p_low), (b_up, p_up) = corner.kingpin
    lower, upper = corner.point(state, b_low, p_low), corner.point(state, b_up, p_up)
    k = (upper - lower) / np.linalg.norm(upper - lower)
    ground_point = lower + k * (cp[2] - lower[2]) / k[2]
    rcm = rigid.compiled
    vel = mbs.solve_velocity(rcm, rigid_state, rigid.unit_travel_rate())  # per unit travel, rack held
    upright = rcm.index("upright")
    v_cp = _point_velocity(vel[upright], rigid_state.r[upright], rigid.contact_patch(rigid_state))
    v_wc = _point_velocity(vel[upright], rigid_state.r[upright], rigid.wheel_center(rigid_state))
    rates = element_states(rigid_state.r, rigid_state.p, vel, rcm.fint, rcm.fflt)
    here = element_states(state.r, state.p, np.zeros((corner.compiled.nb, 6)), corner.compiled.fint,
                          corner.compiled.fflt)
    names = [e.name for e in rcm.elements]
    spring, damper = names.index("spring"), names.index("damper")
    q = mbs.applied_forces(rcm, rigid_state)
    wheel_load = -(q @ vel.reshape(-1)) / v_cp[2]
    return [
        wc[0], wc[1], wc[2],
        float(np.arcsin(np.clip(-s[2], -1, 1))),
        float(np.arctan2(s[0], lat * s[1])),
        float(np.arctan2(-k[0], k[2])),
        float(np.arctan2(-lat * k[1], k[2])),
        lat * (cp[1] - ground_point[1]),
        ground_point[0] - cp[0],
        lat * (cp[1] - design["contact_patch"][1]),
        wc[0] - design["wheel_center"][0],
        cp[1] * v_cp[1] / v_cp[2],
        float(np.arctan2(v_cp[0], v_cp[2])),
        float(np.arctan2(v_wc[0], v_wc[2])),
        here[spring, 0], here[spring, 2], -rates[spring, 1], -rates[damper, 1], wheel_load,
    ]


def _point_velocity(twist: np.ndarray, origin: np.ndarray, point: np.ndarray) -> np.ndarray:
    return twist[0:3] + np.cross(twist[3:6], point - origin)
