"""Steady cornering: lateral load transfer per axle, multibody and by the roll-stiffness hand calculation.

The multibody figure is the quasi-static load case of :func:`roadload.car.static_solution` with a
lateral acceleration: an inertial load -m a_y at every body's centre of mass, reacted at the contact
patches by the tyres' lateral carcass springs (the wheels roll freely: no longitudinal force), on the
rolling tyres (their normal force at the contact point) or the vertical point followers (at the wheel
centre); the load transfer of an axle is half the change of its outer minus inner wheel loads from rest.

The hand calculation is Milliken & Milliken's (MillikenMilliken1995, ch. 18): the lateral load transfer
of each axle as the sum of three parts, per wheel

    dW_f = a_y / t_f (m_s (b_s / l) z_rf + m_s H K_f / (K_f + K_r) + m_uf z_uf)

(the rear's with a_s, z_rr, K_r, m_ur, z_ur): the geometric part, the axle's share of the sprung mass'
lateral load carried through the roll centre (height z_rf from :func:`roadload.suspension.kinematics` at
the car's static travel, with the wheel radius its tyres stand at); the elastic part, the sprung mass'
roll moment about the roll axis (H: the sprung CG above the roll axis) shared by the axles' roll
stiffnesses; the unsprung part, the corner bodies' own lateral load at their CG height z_u. Roll
stiffness of an axle: the springs' wheel rate (``wheel_rate`` of the kinematics, as the ride comparison)
as k_w t^2 / 2, plus the anti-roll bar's k_bar (d theta / d s)^2 t^2, in series with the tyres' k_t t^2
/ 2. Heights are those of the car at rest (the static equilibrium), the sprung body the chassis, rack
and bar arms; the unsprung every corner body.

Two first-order terms the three parts leave out are added, each from the same data (they are listed
apart in :attr:`LoadTransfer.parts`, so the textbook figure is there too, :attr:`LoadTransfer.textbook`):

* the sprung CG moves sideways by H phi as the body rolls, adding W_s H phi to the roll moment, so the
  roll angle is ``phi = m_s a_y H / (K_f + K_r - m_s g H)`` and the elastic part ``K_f phi / t_f``;
* for the vertical point followers only: they push up at the wheel centre, which leans over the
  contact point by R sin(camber) (camber to the road from :func:`roadload.suspension.roll_kinematics`
  at the body's roll over the axle, plus the axle's roll on its tyres): the outward lean of both
  wheels moves their load outward and gives back ``F_z (dy_l + dy_r)`` of the roll moment. A rolling
  tyre's normal force acts at its contact point, under the lean: the term is 0 for it.

The example saloon at 0.7 g on its rolling tyres: 1818 N front, 2019 N rear; the textbook three parts
are 4.0 % and 4.4 % below, the hand calculation with the roll shift within 0.7 % and 0.3 %. On the point
followers: 1774 N and 1977 N; the textbook parts 1.4 % and 2.2 % below, with both terms within 0.2 %.
With the MacPherson front file instead: within 0.8 % on either tyre.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from roadload.car._assembly import RACK, Vehicle
from roadload.car._modes import equivalent_full_car, on_its_tyres
from roadload.car._statics import GRAVITY, VehicleStatics, static_solution
from roadload.suspension._kinematics import kinematics
from roadload.suspension._roll import roll_kinematics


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
        ``front_unsprung``, ``front_wheel_lean``, ``front_elastic_textbook`` N; ``front_roll_centre_height``
        m; ``front_roll_stiffness`` N m/rad; ``H`` m; ``roll_angle`` rad; and the rear's).
    statics : VehicleStatics
        The multibody load case.
    tyres : str
        The tyres of the multibody case, ``'rolling'`` or ``'vertical'``.
    """

    lateral_acceleration: float
    multibody: dict[str, float]
    hand: dict[str, float]
    parts: dict[str, float]
    statics: VehicleStatics
    tyres: str = "vertical"

    @property
    def textbook(self) -> dict[str, float]:
        """``front``, ``rear``: the three parts alone (geometric, elastic with the rigid roll moment
        m_s a_y H, unsprung), N: Milliken & Milliken's figure without the two first-order terms."""
        return {axle: sum(self.parts[f"{axle}_{k}"] for k in ("geometric", "elastic_textbook", "unsprung"))
                for axle in ("front", "rear")}


def lateral_load_transfer(vehicle: Vehicle, lateral_acceleration: float = 0.7 * GRAVITY,
                          tyres: str | None = None) -> LoadTransfer:
    """Steady-cornering load transfer per axle, multibody and by hand (module docstring).

    Parameters
    ----------
    vehicle : Vehicle
        The built car (:func:`roadload.car.build_vehicle`).
    lateral_acceleration : float
        Steady lateral acceleration, m/s^2 (+ to the left, the outer wheels on the right); default 0.7 g.
    tyres : {'rolling', 'vertical'}, optional
        The tyres the car stands on (:func:`roadload.car.static_solution`); default its rolling tyres when
        it has them. The hand calculation's wheel-lean term is the point followers' only.

    Returns
    -------
    LoadTransfer
        Both figures per axle and the hand calculation's parts.
    """
    tyres = ("rolling" if vehicle.rolling_tyres else "vertical") if tyres is None else tyres
    at_rest = static_solution(vehicle, tyres=tyres)
    turning = static_solution(vehicle, lateral_acceleration=lateral_acceleration, tyres=tyres)
    sign = 1.0 if lateral_acceleration >= 0 else -1.0
    multibody = {axle: sign * (turning.load_transfer()[axle] - at_rest.load_transfer()[axle])
                 for axle in ("front", "rear")}
    hand, parts = _hand(vehicle, at_rest, abs(lateral_acceleration), lean=tyres == "vertical")
    return LoadTransfer(float(lateral_acceleration), multibody, hand, parts, turning, tyres)


def _hand(vehicle: Vehicle, at_rest: VehicleStatics, a_y: float, lean: bool) -> tuple[dict, dict]:
    spec = vehicle.spec
    cm = vehicle.model.compile()
    state = at_rest.state
    lumped, rates, _ = equivalent_full_car(vehicle, state)
    sprung = [vehicle.chassis] + ([RACK] if RACK in cm.body_names else [])
    sprung += [n for n in cm.body_names if "_arb." in n]
    m_s, cg = _group_at(cm, state, sprung)
    a_s = -float(cg[0])
    length = spec.wheelbase
    parts: dict[str, float] = {}
    stiffness, suspension_only, tyre_only, centre = {}, {}, {}, {}
    tyre_rate = {"front": lumped.front_tyre_stiffness, "rear": lumped.rear_tyre_stiffness}
    for axle in ("front", "rear"):
        track = _track(spec, axle)
        s = rates[f"{axle}_static_travel"]
        table = kinematics(on_its_tyres(vehicle, axle, state), np.array([s]))
        centre[axle] = float(table["roll_centre_height"].to_numpy()[0])
        suspension_only[axle] = rates[f"{axle}_wheel_rate"] * track ** 2 / 2.0 + rates[f"{axle}_arb_roll_stiffness"]
        tyre_only[axle] = tyre_rate[axle] * track ** 2 / 2.0
        stiffness[axle] = suspension_only[axle] * tyre_only[axle] / (suspension_only[axle] + tyre_only[axle])
        parts[f"{axle}_roll_centre_height"] = centre[axle]
        parts[f"{axle}_roll_stiffness"] = stiffness[axle]
    axis_height = centre["front"] + (centre["rear"] - centre["front"]) * a_s / length
    arm = float(cg[2]) - axis_height
    total = stiffness["front"] + stiffness["rear"]
    # roll of the body relative to the road: the sprung weight's sideways shift H phi adds W_s H phi
    roll = m_s * a_y * arm / (total - m_s * GRAVITY * arm)
    parts["H"], parts["roll_angle"] = arm, roll
    hand = {}
    for axle, geometric_share in (("front", (length - a_s) / length), ("rear", a_s / length)):
        track = _track(spec, axle)
        corner_bodies = [n for n in cm.body_names if n.split(".")[0] in (f"{axle[0]}l", f"{axle[0]}r")]
        m_u, cg_u = _group_at(cm, state, corner_bodies)
        moment = stiffness[axle] * roll
        parts[f"{axle}_geometric"] = a_y * m_s * geometric_share * centre[axle] / track
        parts[f"{axle}_elastic"] = moment / track
        parts[f"{axle}_elastic_textbook"] = a_y * m_s * arm * stiffness[axle] / total / track
        parts[f"{axle}_unsprung"] = a_y * m_u * float(cg_u[2]) / track
        parts[f"{axle}_wheel_lean"] = -_wheel_lean(vehicle, at_rest, axle, moment / suspension_only[axle],
                                                   moment / tyre_only[axle]) / track if lean else 0.0
        hand[axle] = sum(parts[f"{axle}_{k}"] for k in ("geometric", "elastic", "unsprung", "wheel_lean"))
    return hand, parts


def _track(spec, axle: str) -> float:
    return spec.front_track if axle == "front" else spec.rear_track


def _wheel_lean(vehicle: Vehicle, at_rest: VehicleStatics, axle: str, body_roll: float, tyre_roll: float) -> float:
    """Roll moment (N m) given back by the point followers' vertical loads moving sideways as the wheels
    lean outward: the load acts at the wheel centre, which leans over the contact point by R sin(camber),
    camber to the road from :func:`roadload.suspension.roll_kinematics` at the body's roll over the
    axle, plus the axle's own roll on its tyres."""
    susp = on_its_tyres(vehicle, axle, at_rest.state)
    # a left turn rolls the body to the right: left side up, phi > 0 about +x; the tyres roll the axle alike
    table = roll_kinematics(susp, np.array([0.0, body_roll]))
    radius = float(vehicle.wheel_centers[f"{axle[0]}l"][2])
    left = radius * (np.sin(table["camber_left"].iloc[1] - tyre_roll) - np.sin(table["camber_left"].iloc[0]))
    right = -radius * (np.sin(table["camber_right"].iloc[1] + tyre_roll) - np.sin(table["camber_right"].iloc[0]))
    load = at_rest.wheel_loads[f"{axle[0]}l"]
    return -load * float(left + right)


def _group_at(cm, state, names: list[str]) -> tuple[float, np.ndarray]:
    """Mass and CG (m, in ``state``) of a group of bodies."""
    idx = [cm.index(n) for n in names]
    mass = float(sum(cm.masses[i] for i in idx))
    return mass, sum(cm.masses[i] * state.r[i] for i in idx) / mass
