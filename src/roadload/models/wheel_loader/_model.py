"""Full-vehicle multibody model of a wheel loader (Rehnberg2008, ch. 1-5).

The model file (``examples/models/wheel_loader.toml``) is data; :func:`build_wheel_loader`
turns it into an :class:`roadload.mbs.Model` plus the elements only the dynamics knows (tyres,
bushings, gas-spring curves), for four variants: unsuspended or suspended axles, unloaded or
loaded, and for the suspended one a constant-mass or a constant-volume gas spring ([Rehnberg2008]
sec. 4.4, eq. 4-5).

Bodies and joints (Rehnberg2008, sec. 5.2, figure 19)
-------------------------------------------------
* front frame and rear frame joined by the articulation joint (revolute about z); on a straight
  path the steering system holds it through its torsional flexibility K_R, C_R (Rehnberg2008, fig. 10),
  here a bushing with only the rz terms;
* front axle fixed to the front frame (unsuspended) or on a vertical guide with a roll pivot
  (suspended); rear axle on a pivot about x (the oscillating axle) or on a guide with a roll
  pivot; each suspended axle carries two gas springs (force table of :class:`GasSpring`) and
  two linear dampers;
* lifting arms + bucket as one body on a revolute about y on the front frame, held by the lift
  cylinder as a linear spring-damper (its hydraulic compliance) preloaded to hold the design
  position;
* cab on four elastic mounts (bushings) on the rear frame;
* four tyres: vertical point followers with lift-off at the wheel centres on the axles, and the
  carcass's horizontal compliance as a ground-to-axle bushing at the contact point (x and y
  terms only). The road moves under the vehicle (the model's frame travels with it); these
  horizontal springs are what holds the vehicle's x, y and yaw, which vertical tyres leave free.
  Laterally the carcass stiffness is used; longitudinally a weak spring only (a free-rolling,
  driven wheel rolls instead of deflecting): a stiff one at the ground, ~1.4 m below the CG,
  would add k_x h^2 to the pitch stiffness and shift the pitch mode (tests show the effect).

Bushing stiffnesses in the model file are along the global axes; :func:`in_bushing_frame`
maps them to the bushing frame of :mod:`roadload.mbs._bushing` (for the z axis f = -y, g = x).

Wheels are not separate bodies: their spin is a free coordinate no ride force acts on, so they
would add four zero-stiffness degrees of freedom and nothing else ([Rehnberg2008]'s count includes
them: see :func:`seed_gruebler`).

[Rehnberg2008] Table 1, loaded wheel loader: Iyy = 20 000 kg m^2 cannot be right. (1) The DI of
2.378 would need a b = Iyy / (m DI) = 0.30 m^2, i.e. the CG 0.085 m behind the front axle; (2)
adding a payload cannot lower the pitch inertia below the unloaded 91 400 kg m^2 (parallel-axis
theorem). With 200 000 kg m^2 the DI gives a b = 3.004 m^2, a = 1.314 m, a forward shift of the
CG from the unloaded a = 2.428 m that a payload ahead of the front axle produces. We read it as
200 000; the model puts its 6 t payload where the loaded Iyy is 200 000 kg m^2 (its a and DI
then follow from the geometry: a = 1.41 m, DI = 2.31, 2.7 % below the table's 2.378, since a
point payload cannot match both numbers of the row).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from roadload._io import TrackedTable, read_toml, unknown_keys
from roadload.errors import FileFormatError, InputError
from roadload.mbs._bushing import Bushing
from roadload.mbs._dynamics import DynamicSystem
from roadload.mbs._force_curves import CurveElement, Tyre
from roadload.mbs._joints import axis_frame
from roadload.mbs._model import GROUND, Model
from roadload.vehicle._gas_spring import GasSpring

GRAVITY = 9.81
BODY_NAMES = ("front_frame", "rear_frame", "boom", "cab", "front_axle", "rear_axle")
TYRE_NAMES = ("tyre_front_left", "tyre_front_right", "tyre_rear_left", "tyre_rear_right")
GAS_MODES = ("constant_mass", "constant_volume")


@dataclass(frozen=True)
class BodyData:
    """Mass properties of one body of the model file.

    Attributes
    ----------
    mass : float
        Mass, kg.
    center_of_mass : numpy.ndarray
        Centre of mass, m, global at the design position, shape ``(3,)``.
    inertia : numpy.ndarray
        Moments of inertia ``(Ixx, Iyy, Izz)`` about the centre of mass, global axes, kg m^2, shape ``(3,)``.
    """

    mass: float
    center_of_mass: np.ndarray
    inertia: np.ndarray  # (3,) Ixx Iyy Izz


@dataclass(frozen=True)
class StrutData:
    """One axle's gas-spring struts (``[suspension.front]`` or ``[suspension.rear]``).

    Attributes
    ----------
    piston_diameter : float
        Piston diameter of each strut, m.
    precharge_pressure : float
        Accumulator precharge pressure, Pa (absolute).
    precharge_volume : float
        Accumulator gas volume at the precharge pressure, m^3.
    polytropic_exponent : float
        Polytropic exponent kappa of the gas (1 isothermal, 1.4 adiabatic).
    damping : float
        Damper coefficient per strut, N s/m.
    roll_stiffness : float
        Anti-roll torsion spring on the axle's roll pivot, N m/rad (0: none).
    """

    piston_diameter: float
    precharge_pressure: float
    precharge_volume: float
    polytropic_exponent: float
    damping: float
    roll_stiffness: float


@dataclass(frozen=True)
class WheelLoaderSpec:
    """The contents of a wheel-loader model file (SI units, design-position global coordinates).

    Attributes
    ----------
    name : str
        Name of the machine.
    wheelbase : float
        Wheelbase, m (front axle at x = 0, rear axle at x = -wheelbase).
    track : float
        Track width, tyre centre to centre, m.
    wheel_radius : float
        Unloaded tyre radius, m.
    articulation : numpy.ndarray
        Centre (steering) joint position, m, shape ``(3,)``.
    rear_pivot_height : float
        Height of the oscillating rear axle's pivot axis (along x), m.
    seat : numpy.ndarray
        Seat reference point on the cab (the ISO 2631-1 measuring point), m, shape ``(3,)``.
    bodies : dict of str to BodyData
        Mass properties per body (frames, axles, boom, cab).
    payload : BodyData
        The payload carried by the boom in the loaded variants.
    tyres : dict of str to float
        ``vertical_stiffness`` (N/m), ``vertical_damping`` (N s/m), ``longitudinal_stiffness`` and
        ``lateral_stiffness`` (N/m), ``horizontal_damping`` (N s/m), ``cornering_stiffness`` (N/rad),
        each per tyre.
    steering : dict of str to float
        ``stiffness`` K_R (N m/rad) and ``damping`` C_R (N m s/rad) of the steering about the centre joint.
    boom_support : dict
        ``pivot``, ``cylinder_frame``, ``cylinder_boom`` points (m) and the lift cylinder's ``stiffness``
        (N/m) and ``damping`` (N s/m).
    cab_mounts : dict
        ``points`` (m, at least 3) and per-mount ``stiffness`` and ``damping`` (6 values each, global
        axes: N/m, N m/rad and N s/m, N m s/rad).
    suspension : dict of str to float
        ``guide_mass`` (kg), ``spring_half_track`` and ``strut_top_height`` (m) of the suspended axles.
    struts : dict of str to StrutData
        ``'front'`` and ``'rear'`` gas-spring struts.
    """

    name: str
    wheelbase: float
    track: float
    wheel_radius: float
    articulation: np.ndarray
    rear_pivot_height: float
    seat: np.ndarray
    bodies: dict
    payload: BodyData
    tyres: dict
    steering: dict
    boom_support: dict
    cab_mounts: dict
    suspension: dict
    struts: dict  # "front"/"rear" -> StrutData


def _section(table: dict, key: str, where: str) -> dict:
    value = table.get(key)
    if not isinstance(value, dict):
        raise FileFormatError(f"{where}: missing table [{key}]")
    return value


def _number(table: dict, key: str, where: str, positive: bool = True) -> float:
    if key not in table:
        raise FileFormatError(f"{where}: missing key '{key}'")
    value = table[key]
    if isinstance(value, bool) or not isinstance(value, int | float) or not np.isfinite(value):
        raise FileFormatError(f"{where}: key '{key}' must be a finite number, got {value!r}")
    if positive and not value > 0:
        raise FileFormatError(f"{where}: key '{key}' must be > 0, got {value!r}")
    return float(value)


def _vector(table: dict, key: str, where: str, n: int = 3) -> np.ndarray:
    value = table.get(key)
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        arr = np.zeros(0)
    if arr.shape != (n,) or not np.all(np.isfinite(arr)):
        raise FileFormatError(f"{where}: key '{key}' must be {n} finite numbers, got {value!r}")
    return arr


def _body(table: dict, where: str) -> BodyData:
    inertia = _vector(table, "inertia", where)
    if np.any(inertia < 0):
        raise FileFormatError(f"{where}: key 'inertia' must be >= 0")
    return BodyData(_number(table, "mass", where), _vector(table, "center_of_mass", where), inertia)


def parse_wheel_loader(data: dict, where: str = "wheel loader model") -> WheelLoaderSpec:
    """Validate the tables of a wheel-loader model (see the bundled example for the keys).

    Parameters
    ----------
    data : dict
        The parsed model file (tables as dicts).
    where : str
        What the data are (file name), used to begin an error message.
    """
    veh = _section(data, "vehicle", where)
    w = f"{where} [vehicle]"
    bodies_t = _section(data, "bodies", where)
    bodies = {}
    for name in BODY_NAMES:
        bodies[name] = _body(_section(bodies_t, name, f"{where} [bodies]"), f"{where} [bodies.{name}]")
    extra = set(bodies_t) - set(BODY_NAMES)
    if extra:
        raise FileFormatError(f"{where} [bodies]: unknown bodies {sorted(extra)}; accepted: {', '.join(BODY_NAMES)}")
    tyres_t = _section(data, "tyres", where)
    tyres = {k: _number(tyres_t, k, f"{where} [tyres]") for k in (
        "vertical_stiffness", "vertical_damping", "longitudinal_stiffness", "lateral_stiffness",
        "horizontal_damping", "cornering_stiffness")}
    steer_t = _section(data, "steering", where)
    steering = {k: _number(steer_t, k, f"{where} [steering]") for k in ("stiffness", "damping")}
    boom_t = _section(data, "boom_support", where)
    wb = f"{where} [boom_support]"
    boom = {k: _vector(boom_t, k, wb) for k in ("pivot", "cylinder_frame", "cylinder_boom")}
    boom.update({k: _number(boom_t, k, wb) for k in ("stiffness", "damping")})
    cab_t = _section(data, "cab_mounts", where)
    wc = f"{where} [cab_mounts]"
    try:
        points = np.asarray(cab_t.get("points", []), dtype=float)
    except (TypeError, ValueError):  # text, tables or rows of unequal length
        points = np.zeros((0, 3))
    if points.ndim != 2 or points.shape[1] != 3 or points.shape[0] < 3 or not np.all(np.isfinite(points)):
        raise FileFormatError(f"{wc}: key 'points' must be >= 3 points [x, y, z] of finite numbers, got "
                              f"{cab_t.get('points')!r}")
    cab = {"points": points, "stiffness": _vector(cab_t, "stiffness", wc, 6),
           "damping": _vector(cab_t, "damping", wc, 6)}
    sus_t = _section(data, "suspension", where)
    ws = f"{where} [suspension]"
    suspension = {k: _number(sus_t, k, ws) for k in ("guide_mass", "spring_half_track", "strut_top_height")}
    struts = {}
    for end in ("front", "rear"):
        st = _section(sus_t, end, ws)
        we = f"{where} [suspension.{end}]"
        struts[end] = StrutData(*(_number(st, k, we) for k in (
            "piston_diameter", "precharge_pressure", "precharge_volume", "polytropic_exponent", "damping")),
            _number(st, "roll_stiffness", we, positive=False))
    spec = WheelLoaderSpec(
        name=str(veh.get("name", "wheel loader")), wheelbase=_number(veh, "wheelbase", w),
        track=_number(veh, "track", w), wheel_radius=_number(veh, "wheel_radius", w),
        articulation=_vector(veh, "articulation", w), rear_pivot_height=_number(veh, "rear_pivot_height", w),
        seat=_vector(veh, "seat", w), bodies=bodies,
        payload=_body(_section(data, "payload", where), f"{where} [payload]"), tyres=tyres,
        steering=steering, boom_support=boom, cab_mounts=cab, suspension=suspension, struts=struts)
    for end, axle in (("front", "front_axle"), ("rear", "rear_axle")):
        if suspension["guide_mass"] >= bodies[axle].mass:
            raise FileFormatError(f"{ws}: guide_mass must be below the {end} axle mass")
    return spec


def load_wheel_loader(path: str | Path) -> WheelLoaderSpec:
    """Read and validate a wheel-loader model file (TOML).

    Parameters
    ----------
    path : str or pathlib.Path
        The wheel-loader model file (TOML).
    """
    path = Path(path)
    raw = TrackedTable(read_toml(path, "wheel-loader model file"))
    try:
        spec = parse_wheel_loader(raw, str(path))
    except FileFormatError as exc:
        typos = unknown_keys(raw, typos_only=True)  # a missing key is often a misspelt one
        if typos:
            raise FileFormatError(f"wheel-loader model file '{path}': {'; '.join(typos)}; {exc}") from None
        raise
    unknown = unknown_keys(raw)
    if unknown:  # the same words as the pydantic-checked files (roadload._io._schema)
        raise FileFormatError(f"wheel-loader model file '{path}': {'; '.join(unknown)}")
    return spec


def combine(parts: list[BodyData]) -> BodyData:
    """One rigid body of several (mass, centre of mass, inertia tensor diagonal about it).

    Parallel-axis theorem; the parts' own tensors are diagonal in global axes and the offsets
    lie in the x-z plane (the symmetric vehicle), so the result stays diagonal."""
    mass = sum(p.mass for p in parts)
    com = sum(p.mass * p.center_of_mass for p in parts) / mass
    tensor = np.zeros((3, 3))
    for p in parts:
        d = p.center_of_mass - com
        tensor += np.diag(p.inertia) + p.mass * (d @ d * np.eye(3) - np.outer(d, d))
    return BodyData(mass, com, np.diag(tensor).copy())


@dataclass(frozen=True)
class WheelLoader:
    """A built variant: the multibody system and what the analyses need to read it.

    Attributes
    ----------
    spec : WheelLoaderSpec
        The model file it was built from.
    suspended : bool
        Both axles on gas springs (True) or the unsuspended machine.
    loaded : bool
        The payload is carried.
    gas_spring : {'constant_mass', 'constant_volume'}
        How the springs were re-levelled to the loaded axle loads.
    model : roadload.mbs.Model
        The multibody model.
    system : roadload.mbs.DynamicSystem
        The system integrated (with tyres, bushings and gas-spring curves).
    sprung_bodies : tuple of str
        The bodies carried by the suspension.
    struts : dict of str to GasSpring
        Element name -> gas spring at the static position.
    axle_loads : (float, float)
        Static sprung load on the front and on the rear struts, N per axle.
    """

    spec: WheelLoaderSpec
    suspended: bool
    loaded: bool
    gas_spring: str
    model: Model
    system: DynamicSystem
    sprung_bodies: tuple[str, ...]
    struts: dict  # element name -> GasSpring at the design (static) position
    axle_loads: tuple[float, float]  # static sprung load on the front and rear struts (N per axle)

    @property
    def tyre_names(self) -> tuple[str, ...]:
        return TYRE_NAMES


def _ends(spec: WheelLoaderSpec):
    return {"front": ("front_frame", "front_axle", 0.0), "rear": ("rear_frame", "rear_axle", -spec.wheelbase)}


def build_wheel_loader(spec: WheelLoaderSpec, *, suspended: bool = False, loaded: bool = False,
                       gas_spring: str = "constant_mass", rigid_attachments: bool = False,
                       horizontal_tyre_scale: float = 1.0) -> WheelLoader:
    """The multibody wheel loader of a model file for one variant.

    Parameters
    ----------
    suspended : bool
        False: front axle fixed, rear axle oscillating (Rehnberg2008, sec. 5.2). True: both axles on
        gas springs and dampers.
    loaded : bool
        Adds the payload to the boom body.
    gas_spring : ``"constant_mass"`` or ``"constant_volume"``
        How the spring is re-levelled to the loaded axle loads (Rehnberg2008, sec. 4.4): oil added
        (same gas, k ~ N^2, eq. 5) or gas added (same volume, k ~ N). The unloaded spring is the
        accumulator of the model file at the unloaded static load.
    rigid_attachments : bool
        Fix the boom and the cab to their frames (fixed joints instead of the boom pivot with its
        cylinder and the cab mounts): the reduced model used to check the full model against the
        half car.
    horizontal_tyre_scale : float
        Factor on the tyres' horizontal stiffness and damping (1 = model file).
    spec : WheelLoaderSpec
        The validated model file (:func:`load_wheel_loader`).
    """
    if gas_spring not in GAS_MODES:
        raise InputError(f"gas_spring '{gas_spring}' unknown; accepted: {', '.join(GAS_MODES)}")
    if not horizontal_tyre_scale > 0:
        raise InputError(f"horizontal_tyre_scale must be > 0, got {horizontal_tyre_scale}")
    b = dict(spec.bodies)
    if loaded:
        b["boom"] = combine([b["boom"], spec.payload])
    guide = spec.suspension["guide_mass"] if suspended else 0.0
    ends = _ends(spec)
    model = Model(f"{spec.name} ({'suspended' if suspended else 'unsuspended'}, "
                  f"{'loaded' if loaded else 'unloaded'})")
    for name in BODY_NAMES:
        data = b[name]
        mass = data.mass - (guide if name.endswith("_axle") else 0.0)
        model.add_body(name, mass, data.center_of_mass, data.inertia)
    radius, half = spec.wheel_radius, 0.5 * spec.track
    model.add_joint("articulation", "revolute", "front_frame", "rear_frame", spec.articulation, axis=(0, 0, 1))
    bushings = [Bushing("steering", "front_frame", "rear_frame", spec.articulation,
                        stiffness=[0, 0, 0, 0, 0, spec.steering["stiffness"]],
                        damping=[0, 0, 0, 0, 0, spec.steering["damping"]])]
    curves, struts, axle_loads = [], {}, (0.0, 0.0)
    if suspended:
        for end, (frame, axle, x) in ends.items():
            centre = (x, 0.0, radius)
            model.add_body(f"{end}_guide", guide, centre, np.full(3, 1e-3 * guide))
            model.add_joint(f"{end}_guide", "translational", frame, f"{end}_guide", centre, axis=(0, 0, 1))
            model.add_joint(f"{end}_axle_roll", "revolute", f"{end}_guide", axle, centre, axis=(1, 0, 0))
            bushings.append(Bushing(f"antiroll_{end}", f"{end}_guide", axle, centre, stiffness=in_bushing_frame(
                [0, 0, 0, spec.struts[end].roll_stiffness, 0, 0]), damping=np.zeros(6)))
        axle_loads = static_strut_loads(spec, b)
        unloaded_loads = static_strut_loads(spec, spec.bodies)
        for (end, (frame, axle, x)), load, load0 in zip(ends.items(), axle_loads, unloaded_loads, strict=True):
            strut = spec.struts[end]
            base = GasSpring.from_precharge(strut.piston_diameter, strut.precharge_pressure,
                                            strut.precharge_volume, 0.5 * load0, strut.polytropic_exponent)
            spring = base.at_load(0.5 * load, mode=gas_spring) if loaded else base
            top_z = spec.suspension["strut_top_height"]
            for side, y in (("left", spec.suspension["spring_half_track"]),
                            ("right", -spec.suspension["spring_half_track"])):
                name = f"gas_{end}_{side}"
                pa, pb = (x, y, top_z), (x, y, radius)
                xs = np.linspace(-0.3, 0.8 * spring.max_compression, 81)
                curves.append(CurveElement(name, "spring_curve", frame, np.array(pa), axle, np.array(pb),
                                           xs, spring.force(xs), reference_length=top_z - radius))
                model.add_element(f"damper_{end}_{side}", "damper", frame, pa, axle, pb, damping=strut.damping)
                struts[name] = spring
    else:
        model.add_joint("front_axle_mount", "fixed", "front_frame", "front_axle", (0.0, 0.0, radius))
        model.add_joint("rear_axle_pivot", "revolute", "rear_frame", "rear_axle",
                        (-spec.wheelbase, 0.0, spec.rear_pivot_height), axis=(1, 0, 0))
    bs = spec.boom_support
    if rigid_attachments:
        model.add_joint("boom_fixed", "fixed", "front_frame", "boom", bs["pivot"])
        model.add_joint("cab_fixed", "fixed", "rear_frame", "cab", spec.bodies["cab"].center_of_mass)
    else:
        model.add_joint("boom_pivot", "revolute", "front_frame", "boom", bs["pivot"], axis=(0, 1, 0))
        preload = _cylinder_preload(b["boom"], bs)
        model.add_element("boom_cylinder", "spring", "front_frame", bs["cylinder_frame"], "boom",
                          bs["cylinder_boom"], stiffness=bs["stiffness"], preload=preload)
        model.add_element("boom_damper", "damper", "front_frame", bs["cylinder_frame"], "boom",
                          bs["cylinder_boom"], damping=bs["damping"])
        cm = spec.cab_mounts
        for k, point in enumerate(cm["points"]):
            bushings.append(Bushing(f"cab_mount_{k + 1}", "rear_frame", "cab", point,
                                    stiffness=in_bushing_frame(cm["stiffness"]),
                                    damping=in_bushing_frame(cm["damping"])))
    ty = spec.tyres
    tyres = []
    kx, ky = ty["longitudinal_stiffness"] * horizontal_tyre_scale, ty["lateral_stiffness"] * horizontal_tyre_scale
    ch = ty["horizontal_damping"] * horizontal_tyre_scale
    for name, (axle, x, y) in zip(TYRE_NAMES, (("front_axle", 0.0, half), ("front_axle", 0.0, -half),
                                               ("rear_axle", -spec.wheelbase, half),
                                               ("rear_axle", -spec.wheelbase, -half)), strict=True):
        tyres.append(Tyre(name, axle, np.array([x, y, radius]), radius, ty["vertical_stiffness"],
                          ty["vertical_damping"]))
        bushings.append(Bushing(f"{name}_carcass", GROUND, axle, (x, y, 0.0),
                                stiffness=in_bushing_frame([kx, ky, 0, 0, 0, 0]),
                                damping=in_bushing_frame([ch, ch, 0, 0, 0, 0])))
    system = DynamicSystem.build(model, curve_elements=curves, bushings=bushings, tyres=tyres)
    sprung = ("front_frame", "rear_frame", "boom", "cab") + (() if suspended else ("front_axle", "rear_axle"))
    return WheelLoader(spec, suspended, loaded, gas_spring, model, system, sprung, struts, axle_loads)


def in_bushing_frame(global_diagonal, axis=(0.0, 0.0, 1.0)) -> np.ndarray:
    """Diagonal stiffness (or damping) given along the global x y z (translations, then rotations)
    expressed in the frame of a bushing with ``axis`` (:func:`roadload.mbs._joints.axis_frame`:
    for the z axis f = -y, g = x). Exact for frames aligned with the global axes."""
    values = np.asarray(global_diagonal, dtype=float).reshape(6)
    weights = axis_frame(axis) ** 2  # weights[j, i] = (e_j . f_i)^2
    return np.concatenate([weights.T @ values[0:3], weights.T @ values[3:6]])


def static_strut_loads(spec: WheelLoaderSpec, bodies: dict) -> tuple[float, float]:
    """Static load (N) carried by the front and by the rear suspension (both struts together):
    the weight of the sprung bodies (frames, boom, cab) split by the lever rule between the
    axle lines x = 0 and x = -L (the articulation carries pitch moment, so the sprung bodies
    act as one rigid body in the vertical plane).

    Parameters
    ----------
    spec : WheelLoaderSpec
        The validated model file (its wheelbase).
    bodies : dict of str to BodyData
        The bodies by name; ``front_frame``, ``rear_frame``, ``boom`` and ``cab`` are the sprung ones.
    """
    sprung = combine([bodies[n] for n in ("front_frame", "rear_frame", "boom", "cab")])
    weight = sprung.mass * GRAVITY
    front = weight * (sprung.center_of_mass[0] + spec.wheelbase) / spec.wheelbase
    return float(front), float(weight - front)


def _cylinder_preload(boom: BodyData, support: dict) -> float:
    """Cylinder force (compression positive) whose moment about the boom pivot (y axis) balances
    the boom's weight at the design position."""
    pivot = support["pivot"]
    weight_moment = np.cross(boom.center_of_mass - pivot, [0.0, 0.0, -boom.mass * GRAVITY])[1]
    n = support["cylinder_boom"] - support["cylinder_frame"]
    length = float(np.linalg.norm(n))
    if not length > 1e-6:  # m; both ends at one point: the cylinder has no line of action
        raise InputError(f"boom_support: the lift cylinder's ends cylinder_frame and cylinder_boom coincide "
                         f"({support['cylinder_frame'].tolist()} m); give two points at least 1 mm apart")
    n = n / length
    unit_moment = np.cross(support["cylinder_boom"] - pivot, n)[1]
    if abs(unit_moment) < 1e-9:
        raise InputError("boom_support: the lift cylinder passes through the boom pivot (no moment arm)")
    return float(-weight_moment / unit_moment)


def vehicle_properties(spec: WheelLoaderSpec, loaded: bool = False) -> dict:
    """Whole-vehicle mass (kg), CG distance behind the front axle a (m), CG height (m), pitch
    inertia Iyy about the CG (kg m^2) and dynamic index DI = Iyy / (m a b) (Rehnberg2008, eq. 8).

    Parameters
    ----------
    spec : WheelLoaderSpec
        The validated model file.
    loaded : bool
        Include the payload.
    """
    parts = [spec.bodies[n] for n in BODY_NAMES] + ([spec.payload] if loaded else [])
    whole = combine(parts)
    a = -float(whole.center_of_mass[0])
    b = spec.wheelbase - a
    return {"mass": whole.mass, "a": a, "b": b, "cg_height": float(whole.center_of_mass[2]),
            "Iyy": float(whole.inertia[1]), "Ixx": float(whole.inertia[0]), "Izz": float(whole.inertia[2]),
            "DI": float(whole.inertia[1] / (whole.mass * a * b))}

