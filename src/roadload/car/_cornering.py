"""Steady cornering: lateral load transfer per axle, multibody and by the roll-stiffness hand calculation.

The multibody figure is the quasi-static load case of :func:`roadload.car.static_solution` with a
lateral acceleration: an inertial load -m a_y at every body's centre of mass, reacted at the contact
patches by the tyres' carcass springs; the load transfer of an axle is half the difference of its
outer and inner wheel loads.

The hand calculation is Milliken & Milliken's (MillikenMilliken1995, ch. 18, the lateral load
transfer of each axle as the sum of three parts), per wheel:

    dW_f = a_y / t_f (m_s (b_s / l) z_rf + m_s H K_f / (K_f + K_r) + m_uf z_uf)

(and the rear's with a_s, z_rr, K_r, m_ur, z_ur): the geometric part, the sprung mass' share of the
axle carried through the roll centre (height z_rf above the ground, from
:func:`roadload.suspension.kinematics` at the car's static travel); the elastic part, the sprung
mass' roll moment about the roll axis (H: the sprung CG's height above the roll axis at the CG) shared
in proportion to the axles' roll stiffnesses; the unsprung part, the corner bodies' own inertial load
at their CG height z_u. Roll stiffness of an axle: the springs' wheel rate k_w (as the ride comparison:
``wheel_rate`` of the kinematics) as k_w t^2 / 2, plus the anti-roll bar's k_bar (d theta / d s)^2 t^2,
in series with the tyres' k_t t^2 / 2 (the roll angle the load transfer follows is the body's relative
to the road). Sprung body: the chassis, the rack and the bar arms (their CG); unsprung: every body of
the corners with the wheels.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from roadload.car._assembly import RACK, Vehicle
from roadload.car._modes import _group, equivalent_full_car
from roadload.car._statics import GRAVITY, VehicleStatics, static_solution
from roadload.suspension._kinematics import kinematics


@dataclass(frozen=True)
class LoadTransfer:
    """Lateral load transfer per axle (load moved from the inner to each outer wheel), N.

    Attributes
    ----------
    lateral_acceleration : float
        The steady lateral acceleration, m/s^2 (+ to the left).
    multibody : dict of str to float
        ``front``, ``rear``: half the outer minus inner wheel load change of the multibody car, N.
    hand : dict of str to float
        ``front``, ``rear``: the hand calculation, N.
    parts : dict of str to float
        The hand calculation's parts and inputs (``front_geometric``, ``front_elastic``,
        ``front_unsprung`` N; ``front_roll_centre_height`` m; ``front_roll_stiffness`` N m/rad; ``H`` m;
        and the rear's).
    statics : VehicleStatics
        The multibody load case.
    """

    lateral_acceleration: float
    multibody: dict[str, float]
    hand: dict[str, float]
    parts: dict[str, float]
    statics: VehicleStatics


def lateral_load_transfer(vehicle: Vehicle, lateral_acceleration: float = 0.7 * GRAVITY) -> LoadTransfer:
    """Steady-cornering load transfer per axle, multibody and by hand (module docstring).

    Parameters
    ----------
    vehicle : Vehicle
        The built car (:func:`roadload.car.build_vehicle`).
    lateral_acceleration : float
        Steady lateral acceleration, m/s^2 (+ to the left, the outer wheels on the right); default 0.7 g.

    Returns
    -------
    LoadTransfer
        Both figures per axle and the hand calculation's parts.
    """
    at_rest = static_solution(vehicle)
    turning = static_solution(vehicle, lateral_acceleration=lateral_acceleration)
    sign = 1.0 if lateral_acceleration >= 0 else -1.0
    multibody = {axle: sign * (turning.load_transfer()[axle] - at_rest.load_transfer()[axle])
                 for axle in ("front", "rear")}
    hand, parts = _hand(vehicle, at_rest, abs(lateral_acceleration))
    return LoadTransfer(float(lateral_acceleration), multibody, hand, parts, turning)


def _hand(vehicle: Vehicle, at_rest: VehicleStatics, a_y: float) -> tuple[dict, dict]:
    spec = vehicle.spec
    cm = vehicle.model.compile()
    lumped, rates, _ = equivalent_full_car(vehicle, at_rest.state)
    sprung = [vehicle.chassis] + ([RACK] if RACK in cm.body_names else [])
    sprung += [n for n in cm.body_names if "_arb." in n]
    m_s, cg, _ = _group(cm, sprung)
    a_s = -float(cg[0])
    length = spec.wheelbase
    parts: dict[str, float] = {}
    roll_stiffness, centre = {}, {}
    tyre_rate = {"front": lumped.front_tyre_stiffness, "rear": lumped.rear_tyre_stiffness}
    for axle in ("front", "rear"):
        track = spec.front_track if axle == "front" else spec.rear_track
        s = rates[f"{axle}_static_travel"]
        table = kinematics(spec.corners[axle], np.array([s]))
        centre[axle] = float(table["roll_centre_height"].to_numpy()[0])
        suspension = rates[f"{axle}_wheel_rate"] * track ** 2 / 2.0 + rates[f"{axle}_arb_roll_stiffness"]
        tyres = tyre_rate[axle] * track ** 2 / 2.0
        roll_stiffness[axle] = suspension * tyres / (suspension + tyres)
        parts[f"{axle}_roll_centre_height"] = centre[axle]
        parts[f"{axle}_roll_stiffness"] = roll_stiffness[axle]
    axis_height = centre["front"] + (centre["rear"] - centre["front"]) * a_s / length
    arm = float(cg[2]) - axis_height
    parts["H"] = arm
    share = roll_stiffness["front"] / (roll_stiffness["front"] + roll_stiffness["rear"])
    hand = {}
    for axle, geometric_share, elastic_share in (("front", (length - a_s) / length, share),
                                                 ("rear", a_s / length, 1.0 - share)):
        track = spec.front_track if axle == "front" else spec.rear_track
        corner_bodies = [n for n in cm.body_names if n.split(".")[0] in (f"{axle[0]}l", f"{axle[0]}r")
                         and "_arb." not in n]
        m_u, cg_u, _ = _group(cm, corner_bodies)
        parts[f"{axle}_geometric"] = a_y * m_s * geometric_share * centre[axle] / track
        parts[f"{axle}_elastic"] = a_y * m_s * arm * elastic_share / track
        parts[f"{axle}_unsprung"] = a_y * m_u * float(cg_u[2]) / track
        hand[axle] = parts[f"{axle}_geometric"] + parts[f"{axle}_elastic"] + parts[f"{axle}_unsprung"]
    return hand, parts
