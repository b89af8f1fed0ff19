"""Rubber bushings at the chassis pivots (SuspensionLoadsMethod: "the part of lower and upper arms mounted on
the vehicle" is a bush, not a rigid pivot): the model file's ``[bushings]`` for the compliance
(:func:`roadload.suspension.compliance`, K&C under a wheel load) and the dynamics
(:func:`roadload.suspension.simulate`), one schema and one element (:mod:`roadload.mbs._bushing`).

Model file section (a pivot without one stays a rigid joint)::

    [bushings.lca_front]            # double wishbone: lca_front lca_rear uca_front uca_rear;
                                    # MacPherson: lca_front lca_rear top_mount
    stiffness = [kx, ky, kz, krx, kry, krz]   # N/m, N m/rad in the bushing frame
    damping   = [cx, cy, cz, crx, cry, crz]   # N s/m, N m s/rad (optional, default 0)
    axes = "pivot"                  # or "global" (optional, default "pivot")
    [bushings.lca_front.curves.x]   # optional progressive curve per direction x y z rx ry rz
    deflection = [...]              # length unit (x y z) or angle unit (rx ry rz)
    force = [...]                   # N or N m, added to the linear part

Bushing frame, ``axes = "pivot"``: ``h`` (the third direction, z / rz) along the pivot axis (an
arm's front -> rear pivot; for a MacPherson top mount the strut, strut_lower -> top_mount),
``f, g`` across it (:func:`roadload.mbs._joints.axis_frame`): so ``krz`` is the torsional rate
about the pivot, ``kx, ky`` the radial rates, ``kz`` the axial one. ``axes = "global"``: the
vehicle axes x y z at the design position (carried by the chassis). The bushing joins the
chassis (ground, body a) and the arm or a MacPherson's strut rod (body b); its reported force is
the force ON the arm (or strut rod).
"""

from __future__ import annotations

import numpy as np

from roadload.errors import FileFormatError
from roadload.mbs._bushing import DIRECTIONS, Bushing

PIVOTS = {"lca_front": "lca", "lca_rear": "lca", "uca_front": "uca", "uca_rear": "uca"}
BODIES = {**PIVOTS, "top_mount": "strut_rod"}  # pivot -> the body the bushing holds
BUSHABLE = {"double_wishbone": ("lca_front", "lca_rear", "uca_front", "uca_rear"),
            "macpherson": ("lca_front", "lca_rear", "top_mount"), "five_link": ()}
AXES = ("pivot", "global")
_KEYS = {"stiffness", "damping", "axes", "curves"}


def parse_bushings(raw: dict, length: float, angle: float, where: str, template: str) -> dict:
    """Checked, SI bushing properties {pivot: {stiffness, damping, axes, curves}} of a model file."""
    out = {}
    accepted = BUSHABLE[template]
    for name, section in raw.items():
        key = f"bushings.{name}"
        if name not in accepted:
            raise FileFormatError(f"model file '{where}': [{key}]: a bushing replaces a pivot joint; accepted "
                                  f"names for template '{template}': {', '.join(accepted) or 'none'}")
        if not isinstance(section, dict) or set(section) - _KEYS:
            extra = sorted(set(section) - _KEYS) if isinstance(section, dict) else section
            raise FileFormatError(f"model file '{where}': [{key}]: unknown key(s) {extra}; accepted: "
                                  f"{', '.join(sorted(_KEYS))}")
        props = {}
        for part, required in (("stiffness", True), ("damping", False)):
            values = section.get(part, None if required else [0.0] * 6)
            if values is None:
                raise FileFormatError(f"model file '{where}': [{key}] needs 'stiffness' (6 values)")
            arr = np.asarray(values, dtype=float) if _numbers(values) else None
            if arr is None or arr.shape != (6,) or not np.all(np.isfinite(arr)) or np.any(arr < 0):
                raise FileFormatError(f"model file '{where}': key '{key}.{part}': expected 6 finite values "
                                      f">= 0 (x y z N/m, rx ry rz N m/rad), got {values!r}")
            props[part] = arr
        axes = section.get("axes", "pivot")
        if axes not in AXES:
            raise FileFormatError(f"model file '{where}': key '{key}.axes' = {axes!r}: accepted "
                                  f"{', '.join(repr(a) for a in AXES)}")
        props["axes"] = axes
        curves = {}
        raw_curves = section.get("curves", {})
        if not isinstance(raw_curves, dict):
            raise FileFormatError(f"model file '{where}': [{key}.curves]: expected sub-tables per direction "
                                  f"({', '.join(DIRECTIONS)})")
        for direction, curve in raw_curves.items():
            ckey = f"{key}.curves.{direction}"
            if direction not in DIRECTIONS or not isinstance(curve, dict) or set(curve) != {"deflection", "force"}:
                raise FileFormatError(f"model file '{where}': [{ckey}]: direction one of {', '.join(DIRECTIONS)} "
                                      f"with exactly 'deflection' and 'force'")
            x, y = curve["deflection"], curve["force"]
            if not (_numbers(x) and _numbers(y)) or len(x) != len(y) or len(x) < 2 or np.any(np.diff(x) <= 0):
                raise FileFormatError(f"model file '{where}': [{ckey}]: 'deflection' must increase strictly and "
                                      f"match 'force' in length (>= 2 points)")
            unit = length if direction in ("x", "y", "z") else angle
            curves[direction] = (unit * np.asarray(x, float), np.asarray(y, float))
        props["curves"] = curves
        out[name] = props
    return out


def _numbers(values) -> bool:
    return isinstance(values, (list, tuple)) and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                     for v in values)


def pivot_axis(name: str, hp: dict) -> np.ndarray:
    """The pivot axis of a bushable joint: an arm's front -> rear pivot, a top mount's strut."""
    if name == "top_mount":
        return hp["top_mount"] - hp["strut_lower"]
    arm = PIVOTS[name]
    return hp[f"{arm}_rear"] - hp[f"{arm}_front"]


def bushing_elements(susp, side: str = "left", scale: float = 1.0) -> dict[str, Bushing]:
    """The mbs bushings of a suspension's ``[bushings]`` (stiffness and curves times ``scale``)."""
    hp = susp.hardpoints_for(side)
    out = {}
    for name, props in getattr(susp, "bushings", {}).items():
        curves = {d: (x, scale * y) for d, (x, y) in props["curves"].items()}
        frame = dict(frame="global") if props.get("axes", "pivot") == "global" else dict(axis=pivot_axis(name, hp))
        out[name] = Bushing(name, "ground", BODIES[name], hp[name], scale * props["stiffness"], props["damping"],
                            curves=curves, **frame)
    return out


CURVE_SECTIONS = {"spring": ("deflection", "spring_curve"), "damper": ("velocity", "damper_curve"),
                  "bump_stop": ("deflection", "bump_stop_curve"), "rebound_stop": ("deflection", "rebound_stop")}


def parse_force_curves(raw: dict, length: float, where: str) -> dict:
    """Checked, SI ``[force_curves.*]`` of a model file: non-linear spring, damper, jounce bumper
    and rebound stop for the dynamics (see :func:`curve_elements`)::

        [force_curves.spring]        deflection = [...] (length unit, from the free length), force = [...] N
        [force_curves.damper]        velocity = [...] (m/s, compression positive), force = [...] N
        [force_curves.bump_stop]     clearance (length unit, damper-length travel to contact),
                                     deflection = [...] (from contact), force = [...] N
        [force_curves.rebound_stop]  clearance (damper-length extension to contact), deflection, force
    """
    out = {}
    for name, section in raw.items():
        key = f"force_curves.{name}"
        if name not in CURVE_SECTIONS:
            raise FileFormatError(f"model file '{where}': [{key}] unknown; accepted: {', '.join(CURVE_SECTIONS)}")
        xname = CURVE_SECTIONS[name][0]
        allowed = {xname, "force"} | ({"clearance"} if name in ("bump_stop", "rebound_stop") else set())
        if not isinstance(section, dict) or set(section) != allowed:
            found = sorted(section) if isinstance(section, dict) else section
            raise FileFormatError(f"model file '{where}': [{key}] needs exactly the keys {', '.join(sorted(allowed))}; "
                                  f"found {found}")
        x, y = section[xname], section["force"]
        if not (_numbers(x) and _numbers(y)) or len(x) != len(y) or len(x) < 2 or np.any(np.diff(x) <= 0):
            raise FileFormatError(f"model file '{where}': [{key}]: '{xname}' must increase strictly and match "
                                  f"'force' in length (>= 2 points)")
        scale = 1.0 if name == "damper" else length
        entry = {"x": scale * np.asarray(x, float), "y": np.asarray(y, float)}
        if "clearance" in section:
            clearance = section["clearance"]
            if not isinstance(clearance, (int, float)) or clearance < 0:
                raise FileFormatError(f"model file '{where}': key '{key}.clearance' must be a number >= 0")
            entry["clearance"] = length * float(clearance)
        out[name] = entry
    return out


def curve_elements(susp, side: str = "left") -> list:
    """The :class:`roadload.mbs.CurveElement` of a suspension's ``[force_curves]``,
    on the spring's and damper's attachment points (bump and rebound stops act along the damper)."""
    from roadload.mbs._force_curves import CurveElement
    from roadload.suspension._templates import upper_body

    hp = susp.hardpoints_for(side)
    top = upper_body(susp)
    damper_upper = hp.get("damper_upper", hp.get("top_mount"))
    damper_lower = hp.get("damper_lower", hp.get("strut_lower"))
    damper_length = float(np.linalg.norm(damper_upper - damper_lower))
    out = []
    for name, entry in getattr(susp, "force_curves", {}).items():
        kind = CURVE_SECTIONS[name][1]
        if name == "spring":
            ends = (top, hp["spring_upper"], susp.spring_lower_body, hp["spring_lower"])
            reference = susp.spring_free_length
        else:
            ends = (top, damper_upper, susp.damper_lower_body, damper_lower)
            reference = {"damper": 0.0, "bump_stop": damper_length - entry.get("clearance", 0.0),
                         "rebound_stop": damper_length + entry.get("clearance", 0.0)}[name]
        out.append(CurveElement(name, kind, ends[0], ends[1], ends[2], ends[3], entry["x"], entry["y"], reference))
    return out
