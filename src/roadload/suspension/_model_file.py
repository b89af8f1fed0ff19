"""Suspension model files (TOML): hardpoints and properties, validated once at the file edge.

Layout (see ``examples/models/front_double_wishbone.toml``)::

    [model]       name, template ('double_wishbone' | 'macpherson' | 'five_link'), side = 'left',
                  length_unit ('mm' | 'm' | ...: hardpoints and every length below),
                  angle_unit ('deg' | 'rad': static camber and toe)
    [hardpoints]  name = [x, y, z] of the LEFT corner, ISO 8855 vehicle axes (x fwd, y left, z up);
                  the five-link adds <link>_inner / <link>_outer for its four arm links
                  (upper_front, upper_rear, lower_front, lower_rear); its fifth link is the tie rod
    [bodies.<b>]  mass (kg), inertia = [Ixx, Iyy, Izz] (kg m^2, about the centre of mass),
                  center_of_mass = [x, y, z] (optional; default: the centroid of its hardpoints)
    [spring]      stiffness (N/m), free_length (length unit) or preload (N at the design length)
    [damper]      damping (N s/m)
    [bump_stop]   stiffness (N/m), clearance (length unit, damper-length travel before contact)
    [wheel]       radius (length unit), static_camber, static_toe (angle unit; camber top-out
                  positive, toe-in positive)
    [vehicle]     corner_load (N), wheelbase, cg_height (length unit), brake_front_fraction
    [bushings.<pivot>]  optional rubber bushings in place of rigid pivot joints (lca_front, lca_rear,
                  uca_front, uca_rear; MacPherson: lca_front, lca_rear, top_mount):
                  stiffness = [kx, ky, kz, krx, kry, krz] (N/m, N m/rad), damping = [6] (optional),
                  axes = "pivot" (default, z along the pivot axis) | "global", optional
                  [bushings.<pivot>.curves.<x|y|z|rx|ry|rz>]; used by the compliance, K&C under a
                  wheel load and the dynamics (see :mod:`roadload.suspension._bushings`)
    [force_curves.<element>]  optional non-linear spring, damper, bump and rebound stop for the
                  dynamics (:func:`roadload.suspension._bushings.parse_force_curves`)

The right corner is the mirror image (y -> -y). Properties other than lengths and angles are SI.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import Field

from roadload._io import StrictModel, read_toml, validate_file
from roadload.errors import FileFormatError, InputError, ModelError
from roadload.signals._units import dimension, factor
from roadload.suspension._bushings import parse_bushings, parse_force_curves

HARDPOINT_NAMES = ("lca_front", "lca_rear", "lca_outer", "uca_front", "uca_rear", "uca_outer",
                   "tierod_inner", "tierod_outer", "wheel_center", "spring_lower", "spring_upper",
                   "damper_lower", "damper_upper", "top_mount", "strut_lower")
LINKS = ("upper_front", "upper_rear", "lower_front", "lower_rear")  # five-link: <link>_inner, <link>_outer
HARDPOINT_NAMES += tuple(f"{link}_{end}" for link in LINKS for end in ("inner", "outer"))
TEMPLATE_HARDPOINTS = {
    "double_wishbone": ("lca_front", "lca_rear", "lca_outer", "uca_front", "uca_rear", "uca_outer",
                        "tierod_inner", "tierod_outer", "wheel_center", "spring_lower", "spring_upper",
                        "damper_lower", "damper_upper"),
    "macpherson": ("lca_front", "lca_rear", "lca_outer", "tierod_inner", "tierod_outer", "wheel_center",
                   "spring_lower", "spring_upper", "top_mount", "strut_lower"),
    "five_link": (*(f"{link}_{end}" for link in LINKS for end in ("inner", "outer")), "tierod_inner",
                  "tierod_outer", "wheel_center", "spring_lower", "spring_upper", "damper_lower",
                  "damper_upper"),
}
TEMPLATE_BODIES = {"double_wishbone": ("lca", "uca", "upright", "rack"),
                   "macpherson": ("lca", "upright", "strut_rod", "rack"), "five_link": ("upright",)}


_Strict = StrictModel


class _ModelSection(_Strict):
    name: str
    template: Literal["double_wishbone", "macpherson", "five_link"]
    side: Literal["left"] = "left"
    length_unit: str = "mm"
    angle_unit: str = "deg"
    axle: Literal["front", "rear"] = "front"
    source: str = ""


class _Body(_Strict):
    mass: float = Field(ge=0)
    inertia: tuple[float, float, float] = (0.0, 0.0, 0.0)
    center_of_mass: tuple[float, float, float] | None = None


class _Spring(_Strict):
    stiffness: float = Field(gt=0)
    free_length: float | None = Field(default=None, gt=0)
    preload: float | None = None
    lower_body: str = "lca"


class _Damper(_Strict):
    damping: float = Field(ge=0)
    lower_body: str = "lca"


class _BumpStop(_Strict):
    stiffness: float = Field(gt=0)
    clearance: float = Field(ge=0)


class _Wheel(_Strict):
    radius: float = Field(gt=0)
    static_camber: float = 0.0
    static_toe: float = 0.0


class _Vehicle(_Strict):
    corner_load: float = Field(gt=0)
    wheelbase: float | None = Field(default=None, gt=0)
    cg_height: float | None = Field(default=None, gt=0)
    brake_front_fraction: float = Field(default=0.6, ge=0, le=1)


class _File(_Strict):
    model: _ModelSection
    hardpoints: dict[str, tuple[float, float, float]]
    bodies: dict[str, _Body] = {}
    spring: _Spring
    damper: _Damper | None = None
    bump_stop: _BumpStop | None = None
    wheel: _Wheel
    vehicle: _Vehicle | None = None
    bushings: dict[str, dict] = {}
    force_curves: dict[str, dict] = {}


@dataclass(frozen=True)
class BodyProperties:
    mass: float
    inertia: np.ndarray
    center_of_mass: np.ndarray | None


@dataclass(frozen=True)
class Suspension:
    """One corner's data in SI: hardpoints of the left side (m), properties, wheel, vehicle.

    ``template`` names the code that turns it into an :mod:`roadload.mbs` model
    (:func:`roadload.suspension.build`).

    Parameters
    ----------
    name : str
        Name of the model (``[model] name``).
    template : {'double_wishbone', 'macpherson', 'five_link'}
        The corner template.
    hardpoints : dict of str to numpy.ndarray
        Hardpoint name -> position of the left corner, m, ISO 8855 (x forward, y left, z up), shape ``(3,)``.
    bodies : dict of str to BodyProperties
        The template's bodies: mass (kg), inertia (kg m^2) and centre of mass (m, or None).
    spring_stiffness : float
        Spring rate, N/m.
    spring_free_length : float
        Free length of the spring, m (from ``free_length``, or the design length plus preload / rate).
    spring_lower_body : str
        Body that carries the spring's lower seat.
    damping : float
        Linear damper coefficient, N s/m (0 without a ``[damper]``).
    damper_lower_body : str
        Body that carries the damper's lower mount.
    bump_stop_stiffness : float or None
        Jounce-bumper rate, N/m; None without a ``[bump_stop]``.
    bump_stop_clearance : float or None
        Damper-length travel from the design position to bump-stop contact, m; None without a
        ``[bump_stop]``.
    wheel_radius : float
        Loaded wheel radius (wheel centre to contact patch), m.
    static_camber : float
        Camber at the design position, rad (top-out positive).
    static_toe : float
        Toe at the design position, rad (toe-in positive).
    corner_load : float, optional
        Static vertical wheel load of the corner, N (``[vehicle] corner_load``).
    wheelbase : float, optional
        Vehicle wheelbase, m (for anti-dive/anti-squat).
    cg_height : float, optional
        Height of the vehicle's centre of gravity, m (for anti-dive/anti-squat).
    brake_front_fraction : float
        Share of the braking force on the front axle, in [0, 1] (for anti-dive).
    axle : {'front', 'rear'}
        The axle the corner belongs to.
    source : str
        Where the data come from (free text of ``[model] source``).
    path : str
        The model file read (``'<memory>'`` for a dict).
    bushings : dict
        Checked, SI bushing properties per pivot (``[bushings.*]``); empty for rigid pivots.
    force_curves : dict
        Checked, SI non-linear spring, damper and stop curves (``[force_curves.*]``); empty when linear.
    """

    name: str
    template: str
    hardpoints: dict[str, np.ndarray]
    bodies: dict[str, BodyProperties]
    spring_stiffness: float
    spring_free_length: float
    spring_lower_body: str
    damping: float
    damper_lower_body: str
    bump_stop_stiffness: float | None
    bump_stop_clearance: float | None
    wheel_radius: float
    static_camber: float
    static_toe: float
    corner_load: float | None = None
    wheelbase: float | None = None
    cg_height: float | None = None
    brake_front_fraction: float = 0.6
    axle: str = "front"
    source: str = ""
    path: str = field(default="<memory>")
    bushings: dict = field(default_factory=dict)
    force_curves: dict = field(default_factory=dict)

    def hardpoints_for(self, side: str = "left") -> dict[str, np.ndarray]:
        """Hardpoints of ``side``; the right side mirrors the left (y -> -y).

        Parameters
        ----------
        side : {'left', 'right'}
            The corner.
        """
        if side == "left":
            return dict(self.hardpoints)
        if side == "right":
            return {k: v * np.array([1.0, -1.0, 1.0]) for k, v in self.hardpoints.items()}
        raise InputError(f"side must be 'left' or 'right', got '{side}'")


def load(path: str | Path) -> Suspension:
    """Read and check a suspension model file; errors name the file and the key.

    Parameters
    ----------
    path : str or pathlib.Path
        The suspension model file (TOML).
    """
    path = Path(path)
    return from_dict(read_toml(path, "model file"), where=str(path))


def from_dict(raw: dict, where: str = "<memory>") -> Suspension:
    """A :class:`Suspension` from the parsed contents of a model file.

    Parameters
    ----------
    raw : dict
        The parsed contents of a model file (tables as dicts).
    where : str
        Where the contents came from (a file name), used to begin an error message.
    """
    data = validate_file(_File, raw, "model file", where)
    section = data.model
    length = _unit_factor(section.length_unit, "length", where, "model.length_unit")
    angle = _unit_factor(section.angle_unit, "angle", where, "model.angle_unit")
    unknown = sorted(set(data.hardpoints) - set(HARDPOINT_NAMES))
    if unknown:
        raise FileFormatError(f"model file '{where}': unknown hardpoint(s) {', '.join(unknown)}; "
                              f"accepted: {', '.join(HARDPOINT_NAMES)}")
    missing = [n for n in TEMPLATE_HARDPOINTS[section.template] if n not in data.hardpoints]
    if missing:
        raise ModelError(f"model file '{where}': template '{section.template}' needs hardpoint(s) "
                         f"{', '.join(missing)} in [hardpoints]")
    hardpoints = {k: length * np.asarray(v, dtype=float) for k, v in data.hardpoints.items()}
    bodies = {}
    for name in TEMPLATE_BODIES[section.template]:
        body = data.bodies.get(name)
        if body is None:
            raise ModelError(f"model file '{where}': [bodies.{name}] is missing (mass, inertia)")
        com = None if body.center_of_mass is None else length * np.asarray(body.center_of_mass)
        bodies[name] = BodyProperties(body.mass, np.asarray(body.inertia, float), com)
    extra = sorted(set(data.bodies) - set(bodies))
    if extra:
        raise FileFormatError(f"model file '{where}': unknown bodies {', '.join(extra)} for template "
                              f"'{section.template}'; expected {', '.join(bodies)}")
    spring = data.spring
    for key, body in (("spring.lower_body", spring.lower_body),
                      ("damper.lower_body", data.damper.lower_body if data.damper else "lca")):
        if body not in bodies:
            raise FileFormatError(f"model file '{where}': key '{key}' = '{body}' is not a body of "
                                  f"template '{section.template}' ({', '.join(bodies)})")
    design_length = float(np.linalg.norm(hardpoints["spring_upper"] - hardpoints["spring_lower"]))
    if (spring.free_length is None) == (spring.preload is None):
        raise FileFormatError(f"model file '{where}': [spring] needs exactly one of free_length, preload")
    free = (length * spring.free_length if spring.free_length is not None
            else design_length + spring.preload / spring.stiffness)
    vehicle = data.vehicle
    return Suspension(
        name=section.name, template=section.template, hardpoints=hardpoints, bodies=bodies,
        spring_stiffness=spring.stiffness, spring_free_length=free, spring_lower_body=spring.lower_body,
        damping=data.damper.damping if data.damper else 0.0,
        damper_lower_body=data.damper.lower_body if data.damper else spring.lower_body,
        bump_stop_stiffness=data.bump_stop.stiffness if data.bump_stop else None,
        bump_stop_clearance=length * data.bump_stop.clearance if data.bump_stop else None,
        wheel_radius=length * data.wheel.radius, static_camber=angle * data.wheel.static_camber,
        static_toe=angle * data.wheel.static_toe,
        corner_load=vehicle.corner_load if vehicle else None,
        wheelbase=length * vehicle.wheelbase if vehicle and vehicle.wheelbase else None,
        cg_height=length * vehicle.cg_height if vehicle and vehicle.cg_height else None,
        brake_front_fraction=vehicle.brake_front_fraction if vehicle else 0.6,
        axle=section.axle, source=section.source, path=where,
        bushings=parse_bushings(data.bushings, length, angle, where, section.template),
        force_curves=parse_force_curves(data.force_curves, length, where),
    )


def _unit_factor(unit: str, expected: str, where: str, key: str) -> float:
    try:
        if dimension(unit) != expected:
            raise FileFormatError(f"model file '{where}': key '{key}' = '{unit}' is not a {expected} unit")
        return factor(unit)
    except InputError as exc:
        if isinstance(exc, FileFormatError):
            raise
        raise FileFormatError(f"model file '{where}': key '{key}': {exc}") from None
