"""The full multibody car: four corners, the chassis, the steering rack, wheels and anti-roll bars.

:func:`build_vehicle` assembles one :class:`roadload.mbs.Model`:

===================  ===========================================================================
part                 what it is
===================  ===========================================================================
``chassis``          the sprung body, free (six freedoms); its CG is placed so that the whole
                     car's CG is where ``[vehicle]`` says
``<corner>.*``       each corner's template (:func:`roadload.suspension.build_into`, the code the
                     corner tools use): bodies, joints, spring, damper, bump stop and, when the
                     vehicle file asks, the corner file's bushings, its ground the chassis; the
                     rear axle's file moved to x = -wheelbase, the right corners mirrored
``rack``             one steering rack for the front pair: a translational joint ``rack_housing``
                     to the chassis along y, and the driver ``steer`` (rack travel relative to the
                     chassis, m, +y); both tie rods pull on it
``<corner>.wheel``   rim and tyre on a revolute ``<corner>.wheel_bearing`` to the upright about the
                     spindle axis of the corner's static camber and toe
``<axle>_arb.*``     the anti-roll bar: two arm bodies ``<axle>_arb.<corner>_arm`` on revolute
                     pivots ``<axle>_arb.<corner>_pivot`` about y on the chassis, joined by the torsion
                     spring ``<axle>_arb.bar`` (:func:`roadload.mbs.torsion_spring`); drop links
                     ``<axle>_arb.<corner>_link``: distance joints from each arm end to the corner's
                     attachment point (their multiplier is the drop-link force, tension positive)
===================  ===========================================================================

Wheel split: the corner files lump rim and tyre into the upright. The vehicle takes the
``[wheels]`` mass and inertia off it: the wheel body has that mass at the wheel centre; the upright
keeps the rest, its centre of mass moved so the pair's centre of mass is the file's, and its
inertia the file's minus the wheel's and minus both parallel-axis terms about the file's centre of
mass (Steiner), so mass, centre of mass and inertia tensor of upright plus wheel are unchanged.

The tyres are not in the model (they go to :meth:`roadload.mbs.DynamicSystem.build` with it): the
rolling Magic Formula tyres and wheel torques of a run (:attr:`Vehicle.rolling_tyres`,
:attr:`Vehicle.torques`), and the vertical point followers of the ride modes and the cornering hand
calculation (:attr:`Vehicle.vertical_tyres`, from the .tir files' vertical stiffness, damping and free
radius).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from roadload import mbs
from roadload.car._vehicle_file import AntiRollBarSpec, VehicleSpec
from roadload.errors import FileFormatError, ModelError, RoadloadError
from roadload.mbs._force_curves import CurveElement, Tyre
from roadload.suspension._bushings import curve_elements
from roadload.suspension._model_file import BodyProperties, Suspension
from roadload.suspension._templates import _default_centres, build_into, spindle_axis
from roadload.tyre import VerticalTyre, mf_coefficients

CORNERS = {"fl": ("front", "left"), "fr": ("front", "right"), "rl": ("rear", "left"), "rr": ("rear", "right")}
CHASSIS, RACK, STEER = "chassis", "rack", "steer"
Y_AXIS = np.array([0.0, 1.0, 0.0])
MIRROR = np.array([1.0, -1.0, 1.0])


@dataclass(frozen=True)
class Vehicle:
    """A built car: its multibody model and the names that reach into it.

    Attributes
    ----------
    spec : VehicleSpec
        The vehicle file it was built from.
    model : roadload.mbs.Model
        Every body, joint, driver, force element and bushing of the car (the tyres are separate).
    corners : tuple of str
        ``('fl', 'fr', 'rl', 'rr')``.
    chassis : str
        The chassis body, ``'chassis'``.
    wheels : dict of str to str
        Corner -> its wheel body (``'fl.wheel'``).
    uprights : dict of str to str
        Corner -> its upright (wheel carrier) body.
    wheel_centers : dict of str to numpy.ndarray
        Corner -> wheel centre at the design position, m, vehicle coordinates, shape ``(3,)``.
    spindles : dict of str to numpy.ndarray
        Corner -> outboard unit spin axis at the design position, shape ``(3,)``.
    suspensions : dict of str to Suspension
        Corner -> its corner model moved into vehicle coordinates (the left file; mirrored when built).
    names : dict of str to dict of str to str
        Corner -> the corner template's own names (``'spring'``) -> their names in the model (``'fl.spring'``).
    vertical_tyres : tuple of roadload.mbs.Tyre
        One vertical point follower per wheel at its centre (``'<corner>.tyre'``, the .tir's vertical
        stiffness, damping and free radius): the tyres of the ride modes and the cornering hand calculation.
    curve_elements : tuple of roadload.mbs.CurveElement
        The corners' non-linear springs, dampers and stops (``[force_curves]`` of a corner file,
        ``'<corner>.spring'`` ...), each in place of the linear element of its name; they go to
        :meth:`roadload.mbs.DynamicSystem.build` with the model.
    anti_roll_bars : dict of str to str
        Axle -> the bar's torsion spring (``'front_arb.bar'``).
    steer_driver : str
        The steering driver, ``'steer'`` (rack travel relative to the chassis, m, +y).
    points : dict of str to (str, numpy.ndarray)
        Named points: ``(body, point at the design position, m)``.
    rolling_tyres : tuple of roadload.mbs.RollingTyre
        The rolling Magic Formula tyre of each wheel (``'<corner>.tyre'``, from its axle's .tir file,
        mirrored for the right side), for a run on a :class:`roadload.mbs.RoadSurface`.
    torques : tuple of roadload.mbs.WheelTorque
        One drive/brake torque per wheel, ``'<corner>.wheel_torque'``: on the wheel about its outboard
        spindle axis, reacted by the upright (so a positive torque drives a left wheel forward and
        a right wheel backward: the sign of the axis' y says which).
    """

    spec: VehicleSpec
    model: mbs.Model
    corners: tuple[str, ...]
    chassis: str
    wheels: dict[str, str]
    uprights: dict[str, str]
    wheel_centers: dict[str, np.ndarray]
    spindles: dict[str, np.ndarray]
    suspensions: dict[str, Suspension]
    names: dict[str, dict[str, str]]
    vertical_tyres: tuple[Tyre, ...]
    curve_elements: tuple[CurveElement, ...]
    anti_roll_bars: dict[str, str]
    steer_driver: str = STEER
    points: dict[str, tuple[str, np.ndarray]] = field(default_factory=dict)
    rolling_tyres: tuple = ()
    torques: tuple = ()
    #: the statics' held model, compiled, with the compiled car model it was made from
    #: (:func:`roadload.car._statics.held_model`); not a field of the car's description
    _held: tuple | None = field(default=None, init=False, repr=False, compare=False)

    def axle(self, corner: str) -> str:
        """``'front'`` or ``'rear'``: the axle of a corner.

        Parameters
        ----------
        corner : str
            One of ``fl fr rl rr``.

        Returns
        -------
        str
            ``'front'`` or ``'rear'``.
        """
        return CORNERS[corner][0]

    def dynamic_system(self, surface=None) -> mbs.DynamicSystem:
        """The system a run integrates: the model, the corners' force curves, the rolling tyres on
        ``surface`` and the wheel torques.

        Parameters
        ----------
        surface : roadload.mbs.RoadSurface, optional
            The road; default the level road z = 0.

        Returns
        -------
        roadload.mbs.DynamicSystem
            The system (its one driver: ``steer``).
        """
        return mbs.DynamicSystem.build(self.model, curve_elements=self.curve_elements,
                                       rolling_tyres=self.rolling_tyres, surface=surface, torques=self.torques)

    @property
    def total_mass(self) -> float:
        """Mass of the whole car (every body of the model), kg."""
        return float(sum(b.mass for b in self.model.bodies.values()))


def placed(susp: Suspension, offset_x: float, wheel_mass: float = 0.0, wheel_inertia=None) -> Suspension:
    """A corner model moved along x and, with a wheel mass, with the wheel taken off its upright.

    Parameters
    ----------
    susp : Suspension
        The corner model in its axle's coordinates.
    offset_x : float
        Where its axle sits in the vehicle, m (0 front, -wheelbase rear).
    wheel_mass : float
        Mass taken off the upright, kg (the wheel's, at the wheel centre).
    wheel_inertia : array_like of float, optional
        The wheel's inertia tensor about the wheel centre, kg m^2, shape ``(3, 3)`` (left corner, design axes).

    Returns
    -------
    Suspension
        The moved corner; its upright carries what is left when the wheel is gone (module docstring).
    """
    shift = np.array([offset_x, 0.0, 0.0])
    hp = {k: v + shift for k, v in susp.hardpoints.items()}
    centres = _default_centres(susp.template, susp.hardpoints)
    bodies = {}
    for name, props in susp.bodies.items():
        com = (centres[name] if props.center_of_mass is None else props.center_of_mass) + shift
        bodies[name] = BodyProperties(props.mass, np.asarray(props.inertia, float), com)
    if wheel_mass > 0.0:
        upright = bodies["upright"]
        wheel_at = hp["wheel_center"]
        rest_mass = upright.mass - wheel_mass
        if rest_mass <= 0:
            raise ModelError(f"corner '{susp.name}': the wheel ({wheel_mass} kg) is heavier than the upright "
                             f"({upright.mass} kg) it is lumped into")
        rest_com = (upright.mass * upright.center_of_mass - wheel_mass * wheel_at) / rest_mass
        total = np.diag(upright.inertia) if upright.inertia.ndim == 1 else upright.inertia
        wheel_inertia = np.zeros((3, 3)) if wheel_inertia is None else np.asarray(wheel_inertia, float)
        rest = (total - wheel_inertia - wheel_mass * _steiner(wheel_at - upright.center_of_mass)
                - rest_mass * _steiner(rest_com - upright.center_of_mass))
        if np.min(np.linalg.eigvalsh(rest)) <= 0:
            raise ModelError(f"corner '{susp.name}': the upright's inertia {np.diag(total).tolist()} kg m^2 is "
                             f"too small to hold the wheel's; check [wheels] against [bodies.upright]")
        bodies["upright"] = BodyProperties(rest_mass, rest, rest_com)
    return replace(susp, hardpoints=hp, bodies=bodies)


def _steiner(d: np.ndarray) -> np.ndarray:
    """Parallel-axis term per unit mass for an offset d (m): |d|^2 I - d d^T."""
    return float(d @ d) * np.eye(3) - np.outer(d, d)


def wheel_inertia(spin: float, diametral: float, axis: np.ndarray) -> np.ndarray:
    """Inertia tensor (kg m^2) of a wheel with spin axis ``axis``: spin about it, diametral across.

    Parameters
    ----------
    spin : float
        Moment of inertia about the spin axis, kg m^2.
    diametral : float
        Moment of inertia about a diameter, kg m^2.
    axis : numpy.ndarray
        Unit spin axis, shape ``(3,)``.
    """
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    return diametral * (np.eye(3) - np.outer(a, a)) + spin * np.outer(a, a)


def build_vehicle(spec: VehicleSpec) -> Vehicle:
    """The multibody car of a vehicle file (parts and names: module docstring).

    Parameters
    ----------
    spec : VehicleSpec
        The checked vehicle file (:func:`roadload.car.load_vehicle`).

    Returns
    -------
    Vehicle
        The model and the names of its chassis, wheels, rack driver, tyres and points.
    """
    provisional = _assemble(spec, np.zeros(3))
    # place the chassis CG so that the whole car's CG is the file's
    others = [b for n, b in provisional["model"].bodies.items() if n != CHASSIS]
    moment = sum(b.mass * b.center_of_mass for b in others)
    total = spec.chassis_mass + sum(b.mass for b in others)
    target = np.array([-spec.cg_to_front, 0.0, spec.cg_height])
    chassis_com = (total * target - moment) / spec.chassis_mass
    if not (-spec.wheelbase < chassis_com[0] < 0.0 and chassis_com[2] > 0.0):
        raise FileFormatError(f"vehicle file '{spec.path}': keys 'chassis.mass' and 'vehicle.cg_height' / "
                              f"'vehicle.cg_to_front': the whole car's CG there needs the chassis' CG at x = "
                              f"{chassis_com[0]:.3f} m, z = {chassis_com[2]:.3f} m, outside the wheelbase or below "
                              f"the ground (the corners weigh {total - spec.chassis_mass:.1f} kg)")
    parts = _assemble(spec, chassis_com)
    model = parts["model"]
    try:
        mbs.check_model(model.compile(), fully_driven=False)
    except ModelError as exc:
        raise ModelError(f"vehicle file '{spec.path}': {exc}") from None
    points = {name: (CHASSIS, p) for name, p in spec.points.items()}
    rolling, torques = [], []
    for corner, (axle, side) in CORNERS.items():
        wheel, centre, spin = f"{corner}.wheel", parts["wheel_centers"][corner], parts["spindles"][corner]
        try:
            coefficients = mf_coefficients(spec.tyres[axle], side=side)
        except RoadloadError as exc:
            raise FileFormatError(f"vehicle file '{spec.path}': key 'tyres.{axle}': {exc}") from None
        try:
            rolling.append(mbs.RollingTyre(f"{corner}.tyre", wheel, centre, spin, None, coefficients,
                                           relaxation=spec.tyre_relaxation))
        except ModelError as exc:  # e.g. a .tir without the relaxation lengths' data
            raise FileFormatError(f"vehicle file '{spec.path}': key 'tyres.{axle}' ({spec.tyres[axle].source}): "
                                  f"{exc}; or set [tyres] relaxation = false for steady-state slip") from None
        torques.append(mbs.WheelTorque(f"{corner}.wheel_torque", f"{corner}.upright", wheel, spin))
    return Vehicle(spec=spec, model=model, corners=tuple(CORNERS), chassis=CHASSIS,
                   wheels={c: f"{c}.wheel" for c in CORNERS}, uprights={c: f"{c}.upright" for c in CORNERS},
                   wheel_centers=parts["wheel_centers"], spindles=parts["spindles"],
                   suspensions=parts["suspensions"], names=parts["names"], vertical_tyres=parts["tyres"],
                   curve_elements=parts["curves"], anti_roll_bars=parts["bars"], points=points,
                   rolling_tyres=tuple(rolling), torques=tuple(torques))


def _assemble(spec: VehicleSpec, chassis_com: np.ndarray) -> dict:
    model = mbs.Model(spec.name)
    model.add_body(CHASSIS, spec.chassis_mass, chassis_com, inertia=spec.chassis_inertia)
    front = spec.corners["front"]
    steered = front.template != "five_link"
    suspensions, names, centres, spindles, tyres, curves = {}, {}, {}, {}, [], []
    offsets = {"front": 0.0, "rear": -spec.wheelbase}
    for corner, (axle, _) in CORNERS.items():
        susp = spec.corners[axle]
        spindle_left = spindle_axis(susp.static_camber, susp.static_toe, 1.0)
        inertia = wheel_inertia(spec.wheel_spin_inertia, spec.wheel_diametral_inertia, spindle_left)
        suspensions[corner] = placed(susp, offsets[axle], spec.wheel_mass, inertia)
    if steered:
        _rack(model, suspensions["fl"])
    for corner, (axle, side) in CORNERS.items():
        susp = suspensions[corner]
        names[corner] = build_into(model, susp, side, corner, CHASSIS, rack=RACK if axle == "front" else None,
                                   compliant=spec.bushings[axle])
        curves += _curves(model, susp, side, corner, names[corner])
        lateral = 1.0 if side == "left" else -1.0
        wc = susp.hardpoints_for(side)["wheel_center"]
        spin = spindle_axis(susp.static_camber, susp.static_toe, lateral)
        wheel = f"{corner}.wheel"
        model.add_body(wheel, spec.wheel_mass, wc,
                       inertia=wheel_inertia(spec.wheel_spin_inertia, spec.wheel_diametral_inertia, spin))
        model.add_joint(f"{corner}.wheel_bearing", "revolute", f"{corner}.upright", wheel, wc, axis=spin)
        names[corner].update(wheel=wheel, wheel_bearing=f"{corner}.wheel_bearing")
        centres[corner], spindles[corner] = wc, spin
        vt = VerticalTyre.from_tir(spec.tyres[axle])
        tyres.append(Tyre(f"{corner}.tyre", wheel, wc, vt.unloaded_radius, vt.stiffness, vt.damping))
    bars = {}
    for axle, bar in spec.anti_roll_bars.items():
        bars[axle] = _anti_roll_bar(model, axle, bar, offsets[axle])
    return {"model": model, "suspensions": suspensions, "names": names, "wheel_centers": centres,
            "spindles": spindles, "tyres": tuple(tyres), "curves": tuple(curves), "bars": bars}


def _curves(model: mbs.Model, susp: Suspension, side: str, corner: str, names: dict) -> list[CurveElement]:
    """The corner's ``[force_curves]`` renamed into the vehicle, each replacing its linear element
    (as :func:`roadload.suspension.simulate` does for a corner)."""
    out = []
    for curve in curve_elements(susp, side):
        body = {b: CHASSIS if b == mbs.GROUND else f"{corner}.{b}" for b in (curve.body_a, curve.body_b)}
        out.append(replace(curve, name=f"{corner}.{curve.name}", body_a=body[curve.body_a],
                           body_b=body[curve.body_b]))
        names[curve.name] = f"{corner}.{curve.name}"
    replaced = {c.name for c in out}
    model.elements = [e for e in model.elements if e.name not in replaced]
    return out


def _rack(model: mbs.Model, left: Suspension) -> None:
    """The front pair's one rack: both corners' rack bodies as one, on one housing, with ``steer``."""
    inner = left.hardpoints["tierod_inner"]
    centre = inner * np.array([1.0, 0.0, 1.0])
    own = left.bodies["rack"]
    half = abs(float(inner[1]))
    # two corner racks side by side: each half's inertia plus its offset (Steiner) about the centre
    inertia = 2.0 * (np.diag(own.inertia) if own.inertia.ndim == 1 else own.inertia)
    inertia = inertia + 2.0 * own.mass * _steiner(np.array([0.0, half / 2.0, 0.0]))
    model.add_body(RACK, 2.0 * own.mass, centre, inertia=inertia)
    model.add_joint("rack_housing", "translational", CHASSIS, RACK, centre, axis=Y_AXIS)
    model.add_driver(STEER, CHASSIS, RACK, centre, Y_AXIS)


def _anti_roll_bar(model: mbs.Model, axle: str, bar: AntiRollBarSpec, offset_x: float) -> str:
    shift = np.array([offset_x, 0.0, 0.0])
    prefix = f"{axle}_arb"
    pivots = []
    for corner in (f"{axle[0]}l", f"{axle[0]}r"):
        mirror = MIRROR if corner.endswith("r") else np.ones(3)
        pivot, end = bar.pivot * mirror + shift, bar.arm_end * mirror + shift
        link = bar.link_point * mirror + shift
        arm = f"{prefix}.{corner}_arm"
        # half the bar (pivot to the centre) and the arm, as one slender body
        half_bar = np.array([pivot[0], 0.0, pivot[2]])
        com = (half_bar + pivot + end) / 3.0
        length = max(np.linalg.norm(end - pivot), abs(pivot[1]))
        model.add_body(arm, 0.5 * bar.mass, com, inertia=np.full(3, 0.5 * bar.mass * length ** 2 / 12.0))
        model.add_joint(f"{prefix}.{corner}_pivot", "revolute", CHASSIS, arm, pivot, axis=Y_AXIS)
        model.add_joint(f"{prefix}.{corner}_link", "distance", arm, f"{corner}.{bar.link_body}", end,
                        point_child=link)
        pivots.append(pivot)
    centre = 0.5 * (pivots[0] + pivots[1])
    name = f"{prefix}.bar"
    # the torsion-only bushing of mbs.torsion_spring: the twist of the right arm against the left about y
    model.add_bushing(name, f"{prefix}.{axle[0]}l_arm", f"{prefix}.{axle[0]}r_arm", centre,
                      stiffness=[0.0, 0.0, 0.0, 0.0, 0.0, bar.stiffness], axis=Y_AXIS)
    return name
