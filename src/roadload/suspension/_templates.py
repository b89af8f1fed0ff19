"""Templates: turn a :class:`Suspension` (data) into an :mod:`roadload.mbs` model (code).

Double wishbone with steering (SuspensionLoadsMethod, fig. 8), chassis = ground:

==============  =============  ==============================  ====  ==============================
element         type           parent -> child                 eqs   why
==============  =============  ==============================  ====  ==============================
lca_front       spherical      ground -> lca                   3     arm pivot
lca_rear        inline         ground -> lca (axis front-rear) 2     together: a revolute about the
                                                                     pivot axis, but with the
                                                                     reaction at each pivot (the
                                                                     axial force goes to the front)
uca_front/rear  as the lca     ground -> uca                   5
lca_outer       spherical      lca -> upright                  3     lower ball joint (eq. 2)
uca_outer       spherical      uca -> upright                  3     upper ball joint (eq. 2)
rack_housing    translational  ground -> rack (along y)        5     steering rack (eq. 4)
tierod          distance       rack -> upright                 1     massless tie rod; a body with
                                                                     spherical + universal ends
                                                                     (eq. 3) adds nothing but a
                                                                     spin dof
travel          driver         ground -> upright, wheel_center z
rack (driver)   driver         ground -> rack, y
==============  =============  ==============================  ====  ==============================

Gruebler: 6 x 4 bodies - 22 = 2 dof (wheel travel, steering), both driven, and the Jacobian rank
agrees: no equation is redundant. Each arm's spherical + inline pivot pair is a revolute that
reports a load at each pivot; two spherical pivots per arm would fix the pivot distance twice
(one redundant equation per arm, the case tests/test_suspension_double_wishbone.py builds).
With ``compliant=True`` the pivots named in the model file's ``[bushings]`` become bushings, as
[SuspensionLoadsMethod] models the arms' body mounts.

MacPherson strut (Kluziewicz2015): lca as above, lca_outer spherical, the strut
rod spherical to the chassis at ``top_mount`` and translational to the upright along
top_mount -> strut_lower (the strut), rack and tie rod as above: 6 x 4 - 22 = 2 dof.

Five-link (SuspensionFatigueOpt): the wheel carrier (``upright``) held by five massless
links, each a distance constraint to the chassis: ``upper_front``, ``upper_rear``, ``lower_front``,
``lower_rear`` and the toe link ``tierod`` (not steered): 6 - 5 = 1 dof, the wheel travel. Its
spring and damper act on the carrier. The "steering axis" reported for it is the line through
the midpoints of the lower and of the upper link outer points (an approximation of the virtual
axis).

The wheel is rigid with the upright (spin locked: a brake torque reacts into the upright).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from roadload import mbs
from roadload.errors import InputError, ModelError
from roadload.suspension._bushings import bushing_elements
from roadload.suspension._model_file import Suspension

TRAVEL, RACK = "travel", "rack"
Z_AXIS, Y_AXIS = np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0])
MIRROR = np.diag([1.0, -1.0, 1.0])


@dataclass(frozen=True)
class Corner:
    """One corner as an mbs model plus what the K&C and load analyses need to read it.

    Attributes
    ----------
    suspension : Suspension
        The corner model it was built from.
    side : {'left', 'right'}
        The corner built.
    model : roadload.mbs.Model
        The multibody model.
    compiled : roadload.mbs.CompiledModel
        Its compiled form.
    hardpoints : dict of str to numpy.ndarray
        Hardpoints of this side, m, global at the design position.
    spindle_local : numpy.ndarray
        Outboard spin axis of the wheel in the upright's frame (the design position's global axes),
        shape ``(3,)``.
    kingpin : tuple of (str, numpy.ndarray)
        Two ``(body, design point)`` pairs (m) on the steering axis, lower then upper.
    lateral : float
        +1 for the left corner, -1 for the right.
    spring_element : str or None
        Name of the spring element (None when the spring is a rigid link).
    damper_element : str or None
        Name of the damper element (None when the spring is a rigid link).
    steered : bool
        The corner has a rack driver (a second driven coordinate after the travel).
    """

    suspension: Suspension
    side: str
    model: mbs.Model
    compiled: mbs.CompiledModel
    hardpoints: dict
    spindle_local: np.ndarray
    kingpin: tuple[tuple[str, np.ndarray], tuple[str, np.ndarray]]
    lateral: float
    spring_element: str | None
    damper_element: str | None
    steered: bool = True

    def drive(self, travel: float, rack: float = 0.0) -> list[float]:
        """Driver values in the model's order (travel, and rack when the corner is steered).

        Parameters
        ----------
        travel : float
            Wheel travel from the design position, m.
        rack : float
            Rack displacement from the design position, m.
        """
        return [travel, rack] if self.steered else [travel]

    def unit_travel_rate(self) -> list[float]:
        return self.drive(1.0, 0.0)

    def point(self, state: mbs.State, body: str, design_point) -> np.ndarray:
        """Current global position of a point given at the design position on ``body``.

        Parameters
        ----------
        state : roadload.mbs.State
            The configuration.
        body : str
            The body the point is fixed to.
        design_point : array_like of float
            The point at the design position, m, global, shape ``(3,)``.
        """
        return self.compiled.point(state, body, self.compiled.local(body, design_point))

    def wheel_center(self, state: mbs.State) -> np.ndarray:
        """Current global position of the wheel centre, m.

        Parameters
        ----------
        state : roadload.mbs.State
            The configuration.
        """
        return self.point(state, "upright", self.hardpoints["wheel_center"])

    def spindle(self, state: mbs.State) -> np.ndarray:
        """Unit spin axis of the wheel, pointing outboard.

        Parameters
        ----------
        state : roadload.mbs.State
            The configuration.
        """
        return self.compiled.rotation(state, "upright") @ self.spindle_local

    def contact_patch(self, state: mbs.State) -> np.ndarray:
        """Lowest point of the wheel circle (radius ``wheel_radius``) at this position.

        Parameters
        ----------
        state : roadload.mbs.State
            The configuration.
        """
        s = self.spindle(state)
        down = -Z_AXIS + s[2] * s
        return self.wheel_center(state) + self.suspension.wheel_radius * down / np.linalg.norm(down)


def spindle_axis(camber: float, toe: float, lateral: float = 1.0) -> np.ndarray:
    """Outboard spin axis for camber (top-out positive) and toe (toe-in positive), ISO 8855.

    Left wheel: ``(sin toe cos camber, cos toe cos camber, -sin camber)``; the right one mirrors it.

    Parameters
    ----------
    camber : float
        Camber angle, rad (top-out positive).
    toe : float
        Toe angle, rad (toe-in positive).
    lateral : float
        +1 for a left wheel, -1 for a right one (mirrors y).
    """
    return np.array([np.sin(toe) * np.cos(camber), lateral * np.cos(toe) * np.cos(camber), -np.sin(camber)])


def build(susp: Suspension, side: str = "left", hold_travel: str = "driver",
          spring_length: float | None = None, compliant: bool = False, check: bool = True) -> Corner:
    """The mbs model of one corner.

    Parameters
    ----------
    hold_travel : ``driver`` (wheel-centre height prescribed: kinematics) or ``spring`` (the spring
        becomes a rigid link of length ``spring_length`` whose multiplier is the spring force:
        statics with a wheel load; force elements are then left out).
    compliant : put the model file's ``[bushings]`` in place of the rigid pivot joints (the
        model is then no longer fully driven: positions come from statics).
    susp : Suspension
        The corner model (:func:`roadload.suspension.load`).
    side : {'left', 'right'}
        The corner; the right mirrors the left hardpoints (y -> -y).
    spring_length : float, optional
        Length of the rigid spring link for ``hold_travel='spring'``, m; default its design length.
    check : bool
        Check the linkage at its design position (redundant joints, degenerate hardpoints); False only to
        list the model's parts (a job's names), which needs no compiled kernel.
    """
    if hold_travel not in ("driver", "spring"):
        raise InputError(f"hold_travel must be 'driver' or 'spring', got '{hold_travel}'")
    hp = susp.hardpoints_for(side)
    lateral = 1.0 if side == "left" else -1.0
    model = mbs.Model(f"{susp.name} ({side})")
    kingpin = _linkage(model, susp, side, compliant)
    steered = susp.template != "five_link"
    if hold_travel == "driver":
        model.add_driver(TRAVEL, "ground", "upright", hp["wheel_center"], Z_AXIS)
    if steered:
        model.add_driver(RACK, "ground", "rack", hp["tierod_inner"], Y_AXIS)
    spring_el = damper_el = None
    if hold_travel == "spring":
        model.add_joint("spring", "distance", upper_body(susp), susp.spring_lower_body, hp["spring_upper"],
                        point_child=hp["spring_lower"], length=spring_length)
    else:
        spring_el, damper_el = _force_elements(model, susp, hp)
    spindle = spindle_axis(susp.static_camber, susp.static_toe, lateral)
    compiled = model.compile()
    # degenerate hardpoints (e.g. links meeting in a line) show as named redundant equations here
    try:
        if check:
            mbs.check_model(compiled, fully_driven=hold_travel == "driver" and not compliant,
                            point_names=_joint_hardpoints(model))
    except ModelError as exc:
        raise ModelError(f"model file '{susp.path}': {exc}" if susp.path != "<memory>" else str(exc)) from None
    return Corner(susp, side, model, compiled, hp, spindle, kingpin, lateral, spring_el, damper_el,
                  steered)


def _linkage(model, susp: Suspension, side: str, compliant: bool, rack: str | None = None):
    """Bodies and joints of a corner (no drivers, no force elements) into ``model``, and its kingpin.

    ``rack`` names a body already in the model that the tie rod pulls on in place of the
    corner's own rack body and rack housing (a vehicle's rack shared by its two front corners).
    """
    hp = susp.hardpoints_for(side)
    lateral = 1.0 if side == "left" else -1.0
    bushed = bushing_elements(susp, side) if compliant else {}
    centres = _default_centres(susp.template, hp)
    for name, props in susp.bodies.items():
        if name == "rack" and rack is not None:
            continue
        com = centres[name] if props.center_of_mass is None else props.center_of_mass * (1, lateral, 1)
        inertia = np.asarray(props.inertia, float)
        if inertia.ndim == 2 and lateral < 0:  # the mirror image's tensor: products with y change sign
            inertia = MIRROR @ inertia @ MIRROR
        model.add_body(name, props.mass, com, inertia=inertia)
    steered = susp.template != "five_link"
    if susp.template == "double_wishbone":
        _double_wishbone(model, hp, bushed)
        kingpin = (("upright", hp["lca_outer"]), ("upright", hp["uca_outer"]))
    elif susp.template == "macpherson":
        _macpherson(model, hp, bushed)
        kingpin = (("upright", hp["lca_outer"]), ("ground", hp["top_mount"]))
    else:
        _five_link(model, hp)
        kingpin = (("upright", (hp["lower_front_outer"] + hp["lower_rear_outer"]) / 2),
                   ("upright", (hp["upper_front_outer"] + hp["upper_rear_outer"]) / 2))
    if steered and rack is None:
        model.add_joint("rack_housing", "translational", "ground", "rack", hp["tierod_inner"], axis=Y_AXIS)
    model.add_joint("tierod", "distance", "rack" if steered else "ground", "upright", hp["tierod_inner"],
                    point_child=hp["tierod_outer"])
    return kingpin


class _Renamed:
    """A model seen through a corner's names: the template's names in, ``<prefix>.<name>`` out, its
    ground the given chassis body and its rack a shared body (what :func:`build_into` adds through)."""

    def __init__(self, model: mbs.Model, prefix: str, chassis: str, shared: dict[str, str]) -> None:
        self.model, self.prefix, self.chassis, self.shared = model, prefix, chassis, shared

    def body(self, name: str) -> str:
        if name == mbs.GROUND:
            return self.chassis
        return self.shared.get(name, f"{self.prefix}.{name}")

    def add_body(self, name, mass, center_of_mass, inertia=None):
        return self.model.add_body(self.body(name), mass, center_of_mass, inertia=inertia)

    def add_joint(self, name, kind, parent, child, point, **options):
        return self.model.add_joint(f"{self.prefix}.{name}", kind, self.body(parent), self.body(child), point,
                                    **options)

    def add_element(self, name, kind, body_a, point_a, body_b, point_b, **options):
        return self.model.add_element(f"{self.prefix}.{name}", kind, self.body(body_a), point_a,
                                      self.body(body_b), point_b, **options)

    def add_bushing(self, name, body_a, body_b, point, stiffness, damping=None, **options):
        return self.model.add_bushing(f"{self.prefix}.{name}", self.body(body_a), self.body(body_b), point,
                                      stiffness, damping, **options)


def build_into(model: mbs.Model, susp: Suspension, side: str, prefix: str, chassis: str, *,
               rack: str | None = None, compliant: bool = False) -> dict[str, str]:
    """Add one corner's bodies, joints and force elements to a vehicle's model.

    The corner is the template :func:`build` makes (the same code), with every name
    ``<prefix>.<name>`` (``fl.lca``, ``fl.lca_outer``, ``fl.spring``), the chassis body in place of
    its ground, no travel or rack driver, and, for a steered corner given ``rack``, that body
    (shared by the axle's two corners, on its own housing) in place of the corner's rack and rack
    housing. ``susp``'s hardpoints must already be where the vehicle has them (the vehicle moves
    a rear axle's file to x = -wheelbase before it calls this).

    Parameters
    ----------
    model : roadload.mbs.Model
        The vehicle's model; it must already hold ``chassis`` (and ``rack`` when given).
    susp : Suspension
        The corner model in vehicle coordinates.
    side : {'left', 'right'}
        The corner; the right mirrors the left hardpoints (y -> -y).
    prefix : str
        The corner's name (``'fl'``), the first part of every name it adds.
    chassis : str
        The body that takes the place of the corner's ground.
    rack : str, optional
        The shared rack body of a steered corner; None for a corner without steering (five-link) or
        to give the corner its own rack on its housing.
    compliant : bool
        Put the model file's ``[bushings]`` in place of the rigid pivot joints.

    Returns
    -------
    dict of str to str
        The corner's own names (``'upright'``, ``'spring'``, ...) to the names they have in ``model``,
        for every body, joint, bushing and force element it added.
    """
    if side not in ("left", "right"):
        raise InputError(f"side must be 'left' or 'right', got '{side}'")
    shared = {"rack": rack} if rack is not None and susp.template != "five_link" else {}
    view = _Renamed(model, prefix, chassis, shared)
    before = _names(model)
    _linkage(view, susp, side, compliant, rack=rack if shared else None)
    _force_elements(view, susp, susp.hardpoints_for(side))
    added = _names(model) - before
    return {name[len(prefix) + 1:]: name for name in sorted(added)}


def _names(model: mbs.Model) -> set[str]:
    return (set(model.bodies) | {j.name for j in model.joints} | {e.name for e in model.elements}
            | {b.name for b in model.bushings})


def _joint_hardpoints(model: mbs.Model) -> dict[str, tuple[str, ...]]:
    """The hardpoints each joint of a template stands at (a joint not listed is at the hardpoint of its name)."""
    names = {"rack_housing": ("tierod_inner",), "tierod": ("tierod_inner", "tierod_outer"),
             "strut": ("strut_lower",), "spring": ("spring_upper", "spring_lower")}
    for joint in model.joints:
        if joint.name.startswith(("upper_", "lower_")) and joint.kind == "distance":  # five-link links
            names[joint.name] = (f"{joint.name}_inner", f"{joint.name}_outer")
    return names


def _default_centres(template: str, hp: dict) -> dict:
    mean = lambda *names: np.mean([hp[n] for n in names], axis=0)  # noqa: E731
    if template == "five_link":
        return {"upright": hp["wheel_center"]}
    centres = {"lca": mean("lca_front", "lca_rear", "lca_outer"), "upright": hp["wheel_center"],
               "rack": hp["tierod_inner"]}
    if template == "double_wishbone":
        centres["uca"] = mean("uca_front", "uca_rear", "uca_outer")
    else:
        centres["strut_rod"] = mean("top_mount", "strut_lower")
    return centres


def _pivot(model: mbs.Model, bushed: dict, name: str, kind: str, body: str, point, **options) -> None:
    """A rigid pivot joint, or the model file's bushing of that name when compliant."""
    if name in bushed:
        b = bushed[name]
        model.add_bushing(name, b.body_a, b.body_b, b.point, b.stiffness, b.damping, frame=b.frame,
                          curves=b.curves)
    else:
        model.add_joint(name, kind, "ground", body, point, **options)


def _arm(model: mbs.Model, hp: dict, prefix: str, body: str, bushed: dict) -> None:
    front, rear = hp[f"{prefix}_front"], hp[f"{prefix}_rear"]
    if np.linalg.norm(rear - front) < 1e-6:
        raise ModelError(f"{prefix}_front and {prefix}_rear coincide: the {prefix} pivot axis is undefined")
    _pivot(model, bushed, f"{prefix}_front", "spherical", body, front)
    _pivot(model, bushed, f"{prefix}_rear", "inline", body, rear, axis=rear - front)


def _double_wishbone(model: mbs.Model, hp: dict, bushed: dict) -> None:
    _arm(model, hp, "lca", "lca", bushed)
    _arm(model, hp, "uca", "uca", bushed)
    model.add_joint("lca_outer", "spherical", "lca", "upright", hp["lca_outer"])
    model.add_joint("uca_outer", "spherical", "uca", "upright", hp["uca_outer"])


def _five_link(model: mbs.Model, hp: dict) -> None:
    for link in ("upper_front", "upper_rear", "lower_front", "lower_rear"):
        model.add_joint(link, "distance", "ground", "upright", hp[f"{link}_inner"],
                        point_child=hp[f"{link}_outer"])


def _macpherson(model: mbs.Model, hp: dict, bushed: dict) -> None:
    _arm(model, hp, "lca", "lca", bushed)
    model.add_joint("lca_outer", "spherical", "lca", "upright", hp["lca_outer"])
    axis = hp["top_mount"] - hp["strut_lower"]
    _pivot(model, bushed, "top_mount", "spherical", "strut_rod", hp["top_mount"])
    model.add_joint("strut", "translational", "strut_rod", "upright", hp["strut_lower"], axis=axis)


def upper_body(susp: Suspension) -> str:
    """Body of the spring's and damper's upper ends: the chassis, or a MacPherson's strut rod
    (its spring seat bears on the top mount, so the top-mount reaction carries the spring force)."""
    return "strut_rod" if susp.template == "macpherson" else "ground"


def _force_elements(model: mbs.Model, susp: Suspension, hp: dict):
    top = upper_body(susp)
    model.add_element("spring", "spring", top, hp["spring_upper"], susp.spring_lower_body,
                      hp["spring_lower"], stiffness=susp.spring_stiffness,
                      free_length=susp.spring_free_length)
    upper = hp.get("damper_upper", hp.get("top_mount"))
    lower = hp.get("damper_lower", hp.get("strut_lower"))
    model.add_element("damper", "damper", top, upper, susp.damper_lower_body, lower,
                      damping=susp.damping)
    if susp.bump_stop_stiffness is not None:
        contact = float(np.linalg.norm(upper - lower)) - susp.bump_stop_clearance
        model.add_element("bump_stop", "bump_stop", top, upper, susp.damper_lower_body, lower,
                          stiffness=susp.bump_stop_stiffness, free_length=contact)
    return "spring", "damper"
