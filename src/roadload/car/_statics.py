"""The car at rest on a flat road, and in steady cornering as a quasi-static load case.

Statics (:func:`static_solution`): Newton on ``Q - Phi_q^T lambda = 0, Phi = 0`` with every force of
the time loop (:func:`roadload.mbs._dynamics.equilibrium`): gravity, springs, bump stops, bushings,
anti-roll bars and the four vertical point-follower tyres of the .tir files, the rack held by the
``steer`` driver.

Vertical tyres carry no horizontal force, which leaves the chassis' x, y and yaw and the wheels' spin
without stiffness. A tyre at rest on the road does not slide: its carcass deflects, a spring at the
contact patch with the .tir's ``LONGITUDINAL_STIFFNESS`` and ``LATERAL_STIFFNESS`` ([STRUCTURAL]); and
a parked car's wheels are braked. So the statics add, per wheel, a carcass bushing from the ground to
the wheel at the design contact point (x and y terms only, global axes: it adds no vertical force)
and a parking brake, a torsion spring from the upright to the wheel about the spindle. On a flat
road at rest the brakes carry almost nothing and the carcass springs what the settling car's track
change pulls (the example saloon: 160 N front, 250 N rear per wheel, left against right, so their
sum is zero and, at the road, they make no pitch or vertical load); in cornering the carcass
springs are where the lateral inertial load is reacted, at the contact patches, as on the road.

Cornering (``lateral_acceleration`` a_y, m/s^2, + to the left as ISO 8855): the steady turn seen
from the car (d'Alembert): a lateral inertial load -m a_y at every body's centre of mass, which is
gravity tilted to ``(0, -a_y, -g)``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from roadload import mbs
from roadload.car._assembly import CORNERS, Vehicle
from roadload.errors import InputError
from roadload.mbs._dynamics import DynamicSystem, equilibrium

GRAVITY = 9.81
BRAKE_RATE = 1.0e5  # N m/rad: a parking brake, stiff against the few N m a wheel at rest sees
FREE_ROLLING = 1.0e-4  # longitudinal carcass rate of a free-rolling wheel, relative to the .tir's


@dataclass(frozen=True)
class VehicleStatics:
    """The car's static equilibrium and its wheel loads.

    Attributes
    ----------
    state : roadload.mbs.State
        The equilibrium configuration.
    multipliers : numpy.ndarray
        Lagrange multipliers of every constraint row (N, N m).
    wheel_loads : dict of str to float
        Corner -> vertical tyre force, N (upward on the wheel).
    horizontal_loads : dict of str to numpy.ndarray
        Corner -> the carcass spring's ``(fx, fy)`` on the wheel at the contact, N.
    system : roadload.mbs.DynamicSystem
        The system solved (the vehicle's model with the tyres, carcass springs and parking brakes).
    lateral_acceleration : float
        The steady lateral acceleration of the load case, m/s^2 (0 at rest).
    """

    state: mbs.State
    multipliers: np.ndarray
    wheel_loads: dict[str, float]
    horizontal_loads: dict[str, np.ndarray]
    system: DynamicSystem
    lateral_acceleration: float = 0.0

    def axle_loads(self) -> dict[str, float]:
        """``front`` and ``rear``: the two wheel loads of each axle, N."""
        return {"front": self.wheel_loads["fl"] + self.wheel_loads["fr"],
                "rear": self.wheel_loads["rl"] + self.wheel_loads["rr"]}

    def load_transfer(self) -> dict[str, float]:
        """``front`` and ``rear``: half the difference of the right and left wheel loads, N (the load
        moved to the outer wheels in a left turn)."""
        return {"front": 0.5 * (self.wheel_loads["fr"] - self.wheel_loads["fl"]),
                "rear": 0.5 * (self.wheel_loads["rr"] - self.wheel_loads["rl"])}


def contact_points(vehicle: Vehicle) -> dict[str, np.ndarray]:
    """Corner -> the point-follower's contact point at the design position (below the wheel centre on
    the road z = 0), m.

    Parameters
    ----------
    vehicle : Vehicle
        The built car.
    """
    return {c: vehicle.wheel_centers[c] * np.array([1.0, 1.0, 0.0]) for c in vehicle.corners}


def holding_bushings(vehicle: Vehicle, rolling: bool = False) -> list[mbs.Bushing]:
    """Carcass springs at the contact points and parking brakes at the wheel bearings (module docstring).

    Parameters
    ----------
    vehicle : Vehicle
        The built car.
    rolling : bool
        The wheels roll freely (a steady turn): the carcass spring's longitudinal rate is
        ``FREE_ROLLING`` times the .tir's, enough to hold the car's x, too little to carry a force.
    """
    out = []
    for corner, cp in contact_points(vehicle).items():
        tir = vehicle.spec.tyres[vehicle.axle(corner)]
        values = tir.parameters()
        kx, ky = values.get("LONGITUDINAL_STIFFNESS"), values.get("LATERAL_STIFFNESS")
        if not (isinstance(kx, float) and isinstance(ky, float) and kx > 0 and ky > 0):
            raise InputError(f"{tir.source}: the statics need LONGITUDINAL_STIFFNESS and LATERAL_STIFFNESS "
                             f"(N/m, [STRUCTURAL]) to hold the car on its tyres")
        force, length = tir.units.get("FORCE", 1.0), tir.units.get("LENGTH", 1.0)
        kx, ky = kx * force / length * (FREE_ROLLING if rolling else 1.0), ky * force / length
        out.append(mbs.Bushing(f"{corner}.carcass", mbs.GROUND, vehicle.wheels[corner], cp,
                               stiffness=[kx, ky, 0.0, 0.0, 0.0, 0.0], damping=np.zeros(6), frame="global"))
        out.append(mbs.torsion_spring(f"{corner}.parking_brake", vehicle.uprights[corner], vehicle.wheels[corner],
                                      vehicle.wheel_centers[corner], vehicle.spindles[corner], BRAKE_RATE))
    return out


def static_system(vehicle: Vehicle, lateral_acceleration: float = 0.0, rolling: bool = False) -> DynamicSystem:
    """The system the statics solve: the car, its vertical tyres, carcass springs and parking brakes.

    Parameters
    ----------
    vehicle : Vehicle
        The built car.
    lateral_acceleration : float
        Steady lateral acceleration, m/s^2 (+ to the left): gravity tilted to ``(0, -a_y, -g)``.
    rolling : bool
        The wheels roll freely (no longitudinal carcass force: :func:`holding_bushings`).
    """
    cm = vehicle.model.compile()
    if lateral_acceleration:
        cm = replace(cm, gravity=np.array([0.0, -float(lateral_acceleration), -GRAVITY]))
    return DynamicSystem.build(cm, bushings=holding_bushings(vehicle, rolling), tyres=vehicle.vertical_tyres)


def static_solution(vehicle: Vehicle, surface=None, *, lateral_acceleration: float = 0.0,
                    steer: float = 0.0, rolling: bool | None = None) -> VehicleStatics:
    """The car at rest on a flat road (or in a steady turn), with its wheel loads.

    Parameters
    ----------
    vehicle : Vehicle
        The built car (:func:`roadload.car.build_vehicle`).
    surface : None
        The road: None for the flat road z = 0 (the only one the statics take).
    lateral_acceleration : float
        Steady lateral acceleration, m/s^2 (+ to the left, ISO 8855); 0 at rest.
    steer : float
        Rack travel relative to the chassis, m (+y).
    rolling : bool, optional
        The wheels roll freely, so the tyres carry no longitudinal force (:func:`holding_bushings`);
        default True in a turn (a steady turn is driven), False at rest (a parked car, braked).

    Returns
    -------
    VehicleStatics
        The equilibrium, the multipliers and the wheel loads.
    """
    if surface is not None:
        raise InputError("static_solution: only the flat road (surface=None) is supported for the statics")
    if not np.isfinite(lateral_acceleration) or abs(lateral_acceleration) > 2.0 * GRAVITY:
        raise InputError(f"lateral_acceleration = {lateral_acceleration} m/s^2: give a finite value within "
                         f"+-2 g")
    rolling = bool(lateral_acceleration) if rolling is None else rolling
    system = static_system(vehicle, lateral_acceleration, rolling)
    state, lam = equilibrium(system, [steer])
    return VehicleStatics(state, lam, wheel_loads(vehicle, state), _carcass_forces(vehicle, system, state),
                          system, float(lateral_acceleration))


def static_equilibrium(vehicle: Vehicle, surface=None) -> mbs.State:
    """The car at rest on a flat road: its equilibrium configuration (a start for a run).

    Parameters
    ----------
    vehicle : Vehicle
        The built car (:func:`roadload.car.build_vehicle`).
    surface : None
        The road: None for the flat road z = 0.

    Returns
    -------
    roadload.mbs.State
        The equilibrium positions and orientations of every body.
    """
    return static_solution(vehicle, surface).state


def wheel_loads(vehicle: Vehicle, state: mbs.State, road_height: float = 0.0) -> dict[str, float]:
    """Corner -> vertical force of its point-follower tyre at rest, N: k (R0 - (z_wc - z_road)), 0 when
    lifted off.

    Parameters
    ----------
    vehicle : Vehicle
        The built car.
    state : roadload.mbs.State
        A configuration of its model.
    road_height : float
        Height of the flat road, m.
    """
    cm = vehicle.model.compile()
    out = {}
    for corner, tyre in zip(CORNERS, vehicle.vertical_tyres, strict=True):
        wc = cm.point(state, tyre.body, cm.local(tyre.body, tyre.wheel_center))
        out[corner] = float(max(0.0, tyre.stiffness * (road_height - (wc[2] - tyre.radius))))
    return out


def _carcass_forces(vehicle: Vehicle, system: DynamicSystem, state: mbs.State) -> dict[str, np.ndarray]:
    wrenches = mbs.bushing_results(system.model, state)
    return {c: wrenches[f"{c}.carcass"][0:2].copy() for c in vehicle.corners}
