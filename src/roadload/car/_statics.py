"""The car at rest on a road, and in steady cornering as a quasi-static load case.

Statics (:func:`static_solution`): Newton on ``Q - Phi_q^T lambda = 0, Phi = 0`` with every force of
the time loop (:func:`roadload.mbs._dynamics.equilibrium`): gravity, springs, bump stops, bushings,
anti-roll bars and the four tyres, the rack held by the ``steer`` driver. The tyres are the rolling
Magic Formula tyres of the .tir files (``tyres='rolling'``, the default once the car has them: their
vertical contact at the contact point, on a :class:`roadload.mbs.RoadSurface`) or the vertical point
followers at the wheel centres (``tyres='vertical'``, flat road; the ride modes and the cornering hand
calculation are written for them).

Neither kind carries a horizontal force at rest: a rolling tyre's slip forces fade in with the slip
velocity and vanish at standstill, a point follower has none. That leaves the chassis' x, y and yaw
and the wheels' spins without stiffness, so at rest they are held by drivers (those of
:func:`frozen_model`: the chassis' x and y at its CG and its yaw to the ground, each wheel's spin to
its upright). On a level road nothing pushes the car sideways or along, so their reactions
(:attr:`VehicleStatics.holding`) are zero to round-off: they fix where the car stands without loading
it, and the wheels settle with their track change unresisted, the state from which a run with rolling
tyres starts consistently. On a slope they carry the downhill component of the weight (a parked
car's brakes would).

Cornering (``lateral_acceleration`` a_y, m/s^2, + to the left as ISO 8855): the steady turn seen
from the car (d'Alembert), a lateral inertial load -m a_y at every body's centre of mass, which is
gravity tilted to ``(0, -a_y, -g)``. It must be reacted at the contact patches, as on the road, so in a
turn a carcass spring per wheel takes the place of the drivers: from the ground to the wheel at the
point of it that touches the road at rest (:func:`contact_points`; so its force acts at the road),
x and y only in global axes (no vertical force), the .tir's LATERAL_STIFFNESS across and
FREE_ROLLING times its LONGITUDINAL_STIFFNESS along (a free-rolling wheel carries no longitudinal
force; the weak spring only fixes the car's x), and a parking brake (a torsion spring
from the upright to the wheel) on each wheel's spin. Yaw is held by the lateral springs of the two
axles. The springs share an axle's lateral force about evenly between its wheels, where load-sensitive
tyres put most of it on the outer one: on the rolling tyres the car in a turn is
:func:`roadload.car.steady_turn` (the lateral load transfer of the example saloon at 0.7 g is 3 % larger
there, the jacking of the uneven split lifting the body), and this load case is the point followers'.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from roadload import mbs
from roadload.car._assembly import CORNERS, Vehicle
from roadload.errors import InputError
from roadload.mbs import _kernels as kernels
from roadload.mbs._dynamics import DynamicSystem, equilibrium
from roadload.mbs._rolling import RECORD, rolling_contact
from roadload.mbs._rotation import quat_from_rotation_vector, quat_multiply, rotation_matrix
from roadload.mbs._surface import surface_height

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
        Corner -> the carcass spring's ``(fx, fy)`` on the wheel at the contact in a turn, N (zero at rest).
    system : roadload.mbs.DynamicSystem
        The system solved (:func:`static_system`).
    lateral_acceleration : float
        The steady lateral acceleration of the load case, m/s^2 (0 at rest).
    holding : dict of str to float
        At rest: what the holding drivers carry, ``x`` and ``y`` (N, on the chassis) and ``yaw`` (N m);
        zero to round-off on a level road. Empty in a turn (the carcass springs hold the car).
    travel : dict of str to float
        Corner -> its wheel centre's travel from the design position relative to the chassis, m (+ bump):
        the trim error of the car standing (0 at every corner when it stands at its corner files' design
        position; :func:`roadload.car.trim_preloads` sets the springs so).
    cg_height : float
        Height of the whole car's CG (every body) above the road plane z = 0, m: the vehicle file's
        ``cg_height`` is the design position's.
    """

    state: mbs.State
    multipliers: np.ndarray
    wheel_loads: dict[str, float]
    horizontal_loads: dict[str, np.ndarray]
    system: DynamicSystem
    lateral_acceleration: float = 0.0
    holding: dict[str, float] = field(default_factory=dict)
    travel: dict[str, float] = field(default_factory=dict)
    cg_height: float = float("nan")

    def axle_loads(self) -> dict[str, float]:
        """``front`` and ``rear``: the two wheel loads of each axle, N."""
        return {"front": self.wheel_loads["fl"] + self.wheel_loads["fr"],
                "rear": self.wheel_loads["rl"] + self.wheel_loads["rr"]}

    def drop_link_forces(self) -> dict[str, float]:
        """Anti-roll-bar drop link (``front_arb.fl_link`` ...) -> its axial force, N, tension positive."""
        return drop_link_forces(self.system.model, self.state, self.multipliers)

    def load_transfer(self) -> dict[str, float]:
        """``front`` and ``rear``: half the difference of the right and left wheel loads, N (the load
        moved to the outer wheels in a left turn)."""
        return {"front": 0.5 * (self.wheel_loads["fr"] - self.wheel_loads["fl"]),
                "rear": 0.5 * (self.wheel_loads["rr"] - self.wheel_loads["rl"])}


def static_travel(vehicle: Vehicle, state: mbs.State) -> dict[str, float]:
    """Corner -> wheel-centre travel from the design position relative to the chassis, m (+ bump).

    Parameters
    ----------
    vehicle : Vehicle
        The built car.
    state : roadload.mbs.State
        A configuration of its model (or of a model with the same bodies first).
    """
    cm = vehicle.model.compile()
    c = cm.index(vehicle.chassis)
    rot = kernels.body_frames(state.p[c:c + 1])[0]
    out = {}
    for corner in vehicle.corners:
        w = cm.index(vehicle.wheels[corner])
        design = vehicle.wheel_centers[corner]
        on_body = state.r[c] + rot @ (design - cm.r0[c])
        out[corner] = float((rot.T @ (state.r[w] - on_body))[2])
    return out


def drop_link_forces(cm, state: mbs.State, multipliers: np.ndarray) -> dict[str, float]:
    """Anti-roll-bar drop link (``front_arb.fl_link`` ...) -> its axial force, N, tension positive.

    Parameters
    ----------
    cm : roadload.mbs.CompiledModel
        The model solved.
    state : roadload.mbs.State
        Its equilibrium.
    multipliers : numpy.ndarray
        The Lagrange multipliers there.
    """
    wrenches = mbs.reactions(cm, state, multipliers=multipliers)
    out = {}
    for joint in cm.joints:
        if joint.kind != "distance" or "_arb." not in joint.name:
            continue
        top = cm.point(state, joint.parent, cm.local(joint.parent, joint.point))
        bottom = cm.point(state, joint.child, cm.local(joint.child, joint.point_child))
        along = (top - bottom) / np.linalg.norm(top - bottom)
        out[joint.name] = float(wrenches[joint.name][0:3] @ along)
    return out


def contact_points(vehicle: Vehicle, rest: mbs.State | None = None) -> dict[str, np.ndarray]:
    """Corner -> the design-position point of the wheel that is its contact point on the road z = 0: below
    the wheel centre, at the road in the design position, or, given the car at rest, the point of the
    wheel that then touches the road (the wheel centre's rise from design taken off), m.

    Parameters
    ----------
    vehicle : Vehicle
        The built car.
    rest : roadload.mbs.State, optional
        The car at rest on the level road.
    """
    out = {}
    cm = vehicle.model.compile()
    for c in vehicle.corners:
        centre = vehicle.wheel_centers[c]
        rise = 0.0
        if rest is not None:
            wheel = vehicle.wheels[c]
            rise = float(cm.point(rest, wheel, cm.local(wheel, centre))[2] - centre[2])
        out[c] = np.array([centre[0], centre[1], -rise])
    return out


def holding_bushings(vehicle: Vehicle, rolling: bool = False, rest: mbs.State | None = None) -> list[mbs.Bushing]:
    """Carcass springs at the contact points and parking brakes at the wheel bearings (module docstring).

    Parameters
    ----------
    vehicle : Vehicle
        The built car.
    rolling : bool
        The wheels roll freely (a steady turn): the carcass spring's longitudinal rate is
        ``FREE_ROLLING`` times the .tir's, enough to hold the car's x, too little to carry a force.
    rest : roadload.mbs.State, optional
        The car at rest: the carcass springs then sit at the points of the wheels that touch the road
        there (:func:`contact_points`), so their lateral force acts at the road.
    """
    out = []
    for corner, cp in contact_points(vehicle, rest).items():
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


def frozen_model(vehicle: Vehicle) -> mbs.Model:
    """A copy of the car's model with drivers on the freedoms no tyre holds at rest: ``hold_x``,
    ``hold_y`` (the chassis' CG along x and y), ``hold_yaw`` (its rotation about z) and
    ``hold_<corner>_spin`` (each wheel's spin relative to its upright), after the car's own ``steer``.

    Parameters
    ----------
    vehicle : Vehicle
        The built car.

    Returns
    -------
    roadload.mbs.Model
        The model with its seven holding drivers.
    """
    src = vehicle.model
    model = mbs.Model(f"{src.name} (held)", gravity=src.gravity)
    for body in src.bodies.values():
        model.add_body(body.name, body.mass, body.center_of_mass, body.inertia)
    model.joints = list(src.joints)
    model.drivers = list(src.drivers)
    model.elements = list(src.elements)
    model.bushings = list(src.bushings)
    cg = src.bodies[vehicle.chassis].center_of_mass
    model.add_driver("hold_x", mbs.GROUND, vehicle.chassis, cg, (1.0, 0.0, 0.0))
    model.add_driver("hold_y", mbs.GROUND, vehicle.chassis, cg, (0.0, 1.0, 0.0))
    model.add_driver("hold_yaw", mbs.GROUND, vehicle.chassis, cg, (0.0, 0.0, 1.0), kind="angle")
    for corner in vehicle.corners:
        model.add_driver(f"hold_{corner}_spin", vehicle.uprights[corner], vehicle.wheels[corner],
                         vehicle.wheel_centers[corner], vehicle.spindles[corner], kind="angle")
    return model


def held_model(vehicle: Vehicle) -> mbs.CompiledModel:
    """:func:`frozen_model` of the car, compiled: made once and kept on ``vehicle`` with the compiled model
    it was made from, and made again when the car's model has changed since (a changed
    :class:`roadload.mbs.Model` compiles to a new one); every run's statics used to rebuild it (3 ms).

    Parameters
    ----------
    vehicle : Vehicle
        The built car.

    Returns
    -------
    roadload.mbs.CompiledModel
        The compiled model with the seven holding drivers.
    """
    source = vehicle.model.compile()
    if vehicle._held is None or vehicle._held[0] is not source:
        object.__setattr__(vehicle, "_held", (source, frozen_model(vehicle).compile()))
    return vehicle._held[1]


def static_system(vehicle: Vehicle, lateral_acceleration: float = 0.0, tyres: str = "vertical",
                  surface=None, rest: mbs.State | None = None) -> DynamicSystem:
    """The system the statics solve (module docstring): at rest the car with its holding drivers, in a
    turn the car with carcass springs and parking brakes; with its vertical or its rolling tyres.

    Parameters
    ----------
    vehicle : Vehicle
        The built car.
    lateral_acceleration : float
        Steady lateral acceleration, m/s^2 (+ to the left): gravity tilted to ``(0, -a_y, -g)``.
    tyres : {'vertical', 'rolling'}
        The point followers at the wheel centres, or the rolling Magic Formula tyres.
    surface : roadload.mbs.RoadSurface, optional
        The road of the rolling tyres; default the level road z = 0.
    rest : roadload.mbs.State, optional
        In a turn: the car at rest, where the carcass springs touch the road (the module docstring).

    Returns
    -------
    roadload.mbs.DynamicSystem
        The system (its drivers: ``steer``, then at rest the seven holds).
    """
    if tyres not in ("vertical", "rolling"):
        raise InputError(f"tyres='{tyres}': accepted 'vertical', 'rolling'")
    if tyres == "rolling" and not vehicle.rolling_tyres:
        raise InputError(f"vehicle '{vehicle.spec.name}' has no rolling tyres")
    if tyres == "vertical" and surface is not None:
        raise InputError("the vertical point followers stand on the level road only: give surface=None "
                         "or tyres='rolling'")
    if lateral_acceleration:
        cm = replace(vehicle.model.compile(),
                     gravity=np.array([0.0, -float(lateral_acceleration), -GRAVITY]))
        bushings = holding_bushings(vehicle, rolling=True, rest=rest)
    else:
        cm, bushings = held_model(vehicle), []
    contact = ({"tyres": vehicle.vertical_tyres} if tyres == "vertical"
               else {"rolling_tyres": vehicle.rolling_tyres, "surface": surface})
    return DynamicSystem.build(cm, curve_elements=vehicle.curve_elements, bushings=bushings, **contact)


def static_solution(vehicle: Vehicle, surface=None, *, lateral_acceleration: float = 0.0,
                    steer: float = 0.0, tyres: str | None = None) -> VehicleStatics:
    """The car at rest on a road (or in a steady turn), with its wheel loads.

    Parameters
    ----------
    vehicle : Vehicle
        The built car (:func:`roadload.car.build_vehicle`).
    surface : roadload.mbs.RoadSurface, optional
        The road under the rolling tyres; default the level road z = 0.
    lateral_acceleration : float
        Steady lateral acceleration, m/s^2 (+ to the left, ISO 8855); 0 at rest.
    steer : float
        Rack travel relative to the chassis, m (+y).
    tyres : {'rolling', 'vertical'}, optional
        The tyres the car stands on; default its rolling tyres when it has them, else the vertical
        point followers.

    Returns
    -------
    VehicleStatics
        The equilibrium, the multipliers and the wheel loads.
    """
    if not np.isfinite(lateral_acceleration) or abs(lateral_acceleration) > 2.0 * GRAVITY:
        raise InputError(f"lateral_acceleration = {lateral_acceleration} m/s^2: give a finite value within "
                         f"+-2 g")
    tyres = ("rolling" if vehicle.rolling_tyres else "vertical") if tyres is None else tyres
    rest = None
    if lateral_acceleration:
        if surface is not None:
            raise InputError("a steady turn is solved on the level road: give surface=None")
        rest = static_solution(vehicle, tyres=tyres, steer=steer).state
    system = static_system(vehicle, lateral_acceleration, tyres, surface, rest)
    drive = np.zeros(len(system.model.drivers))
    drive[0] = steer
    if tyres == "rolling":
        # the car's holds fix its free directions, so the exact Newton step converges
        start = None if surface is None else _on_surface(vehicle, system, surface)
        state, lam = equilibrium(system, drive, state=start, exact_step=True)
    else:
        state, lam = equilibrium(system, drive)
    held = {}
    if not lateral_acceleration:
        wrenches = mbs.reactions(system.model, state, multipliers=lam, only=("hold_x", "hold_y", "hold_yaw"))
        held = {"x": float(wrenches["hold_x"][0]), "y": float(wrenches["hold_y"][1]),
                "yaw": float(wrenches["hold_yaw"][5])}
    masses = system.model.masses
    cg_height = float(masses @ state.r[:, 2] / masses.sum())
    return VehicleStatics(state, lam, contact_loads(vehicle, system, state),
                          _carcass_forces(vehicle, system, state), system, float(lateral_acceleration), held,
                          static_travel(vehicle, state), cg_height)


def _on_surface(vehicle: Vehicle, system: DynamicSystem, surface) -> mbs.State:
    """The design position laid on the road: moved and tilted (small angles) onto the plane through the
    road heights under the four wheel centres, so every tyre starts in contact."""
    info, z = surface.tables()
    centres = np.array([vehicle.wheel_centers[c] for c in vehicle.corners])
    heights = np.array([surface_height(info, z, float(c[0]), float(c[1]))[0] for c in centres])
    if not np.all(np.isfinite(heights)):
        raise InputError(f"the road surface does not reach under every wheel of the car at rest "
                         f"(wheel centres x {np.round(centres[:, 0], 3).tolist()} m, "
                         f"y {np.round(centres[:, 1], 3).tolist()} m)")
    a, b, c = np.linalg.lstsq(np.column_stack([np.ones(4), centres[:, 0], centres[:, 1]]), heights, rcond=None)[0]
    turn = quat_from_rotation_vector(np.array([np.arctan(c), -np.arctan(b), 0.0]))
    rot = rotation_matrix(turn)
    cm = system.model
    state = cm.initial_state()
    state.r[:] = state.r @ rot.T + np.array([0.0, 0.0, a])
    state.p[:] = np.array([quat_multiply(turn, q) for q in state.p])
    return state


def static_equilibrium(vehicle: Vehicle, surface=None) -> mbs.State:
    """The car at rest on a road: its equilibrium configuration (a start for a run).

    Parameters
    ----------
    vehicle : Vehicle
        The built car (:func:`roadload.car.build_vehicle`).
    surface : roadload.mbs.RoadSurface, optional
        The road under the rolling tyres; default the level road z = 0.

    Returns
    -------
    roadload.mbs.State
        The equilibrium positions and orientations of every body (in the order of ``vehicle.model``).
    """
    return static_solution(vehicle, surface).state


def contact_loads(vehicle: Vehicle, system: DynamicSystem, state: mbs.State) -> dict[str, float]:
    """Corner -> vertical (global z) force of its tyre on the wheel at rest, N.

    Parameters
    ----------
    vehicle : Vehicle
        The built car.
    system : roadload.mbs.DynamicSystem
        A system with the car's vertical or rolling tyres (:func:`static_system`).
    state : roadload.mbs.State
        A configuration of it.
    """
    if not system.rolling_tyres:
        return wheel_loads(vehicle, state)
    tabs = system.tabs if system.static_tabs is None else system.static_tabs
    rint, rflt, rcoef, sinfo, sz = tabs[13:18]
    frames = kernels.body_frames(state.p)
    vel = np.zeros((system.model.nb, 6))
    res = np.empty(RECORD)
    out = {}
    for k, tyre in enumerate(system.rolling_tyres):
        rolling_contact(k, state.r, vel, frames, rint, rflt, rcoef, sinfo.copy(), sz, res)
        fz = res[12] * res[5] + res[13] * res[8] + res[14] * res[11]  # Fx e_x + Fy e_y + Fz n, along z
        out[tyre.name.split(".")[0]] = float(fz)
    return out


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
    return {c: (wrenches[f"{c}.carcass"][0:2].copy() if f"{c}.carcass" in wrenches else np.zeros(2))
            for c in vehicle.corners}
