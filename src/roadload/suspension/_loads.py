"""Loads without dynamics: joint and element reactions for a wheel load, and the design cases.

For ``static_loads`` the corner is put at (travel, rack) by kinematics; then the spring is made
a rigid link of its current length and the travel driver removed, so the vertical wheel load is
carried where it is in the car, through the arms and the spring; the rack driver holds the
steering (its multiplier is the rack force). Equilibrium and reactions come from
:func:`roadload.mbs.solve_statics` / :func:`roadload.mbs.reactions` (SuspensionLoadsMethod, eq. 5).

Reported forces follow docs/architecture.md: the force ON the body farther from the chassis FROM its partner
(the arm at its pivots, the upright at the ball joints and the tie rod, the rack in its housing),
as ``fx fy fz mx my mz`` at the joint point; ``axial`` gives tierod tension (positive) and spring
compression (positive). The spring link stands for spring, damper and bump stop together.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from roadload import mbs
from roadload.errors import InputError
from roadload.mbs._forces import element_states
from roadload.signals import Signal
from roadload.suspension._kinematics import corner_positions
from roadload.suspension._model_file import Suspension
from roadload.suspension._templates import RACK, Corner, build

WRENCH = ("fx", "fy", "fz", "mx", "my", "mz")


@dataclass(frozen=True)
class StaticLoads:
    """Reactions of one static load case (N, N m) at the joint points, in ``frame``.

    Attributes
    ----------
    case : str
        Name of the load case (empty when not named).
    travel : float
        Wheel travel of the position, m.
    rack : float
        Rack position, m.
    at : {'wheel_center', 'contact_patch'}
        Where the wheel load acted.
    wheel_load : numpy.ndarray
        The wheel load ``Fx Fy Fz Mx My Mz``, N and N m, global, shape ``(6,)``.
    forces : dict of str to numpy.ndarray
        Element or joint name -> wrench ``fx fy fz mx my mz`` (N, N m) in ``frame``, shape ``(6,)``.
    axial : dict of str to float
        Axial forces, N: ``tierod`` tension and ``spring`` compression (positive).
    frame : str
        Axes of the wrenches in ``forces``.
    """

    case: str
    travel: float
    rack: float
    at: str
    wheel_load: np.ndarray
    forces: dict
    axial: dict
    frame: str

    def __getitem__(self, name: str) -> np.ndarray:
        """``fx fy fz mx my mz`` of one element (a mapping element name -> wrench)."""
        try:
            return self.forces[name]
        except KeyError:
            raise InputError(f"no element '{name}' in this load case; elements: "
                             f"{', '.join(self.forces)}") from None

    def __iter__(self):
        return iter(self.forces)

    def __len__(self) -> int:
        return len(self.forces)

    def keys(self):
        return self.forces.keys()

    def to_frame(self) -> pd.DataFrame:
        """One row per element: fx fy fz mx my mz and the axial force where there is one."""
        table = pd.DataFrame.from_dict(self.forces, orient="index", columns=list(WRENCH))
        table["axial"] = [self.axial.get(name, np.nan) for name in table.index]
        table.index.name = "element"
        return table


def _wheel_load(wheel_load) -> np.ndarray:
    load = np.asarray(wheel_load, dtype=float).reshape(-1)
    if load.size == 3:
        load = np.concatenate([load, np.zeros(3)])
    if load.size != 6 or not np.all(np.isfinite(load)):
        raise InputError(f"wheel_load must be 3 or 6 finite values (Fx Fy Fz [Mx My Mz], N and N m), "
                         f"got {np.asarray(wheel_load).tolist()}")
    return load


def design_point_of(corner: Corner, state: mbs.State, body: str, current) -> np.ndarray:
    """The design-position point of ``body`` that is at global ``current`` in ``state``."""
    cm = corner.compiled
    b = cm.index(body)
    return cm.r0[b] + cm.rotation(state, body).T @ (np.asarray(current) - state.r[b])


def static_loads(susp: Suspension, wheel_load, travel: float = 0.0, rack: float = 0.0,
                 at: str = "wheel_center", side: str = "left", frame: str = "global",
                 gravity: bool = False, case: str = "") -> StaticLoads:
    """Reactions at every joint and element for a wheel load at (travel, rack).

    Parameters
    ----------
    wheel_load : Fx Fy Fz [Mx My Mz] (N, N m), global directions, the load of the road on the wheel.
    at : ``wheel_center`` or ``contact_patch``: where the wheel load acts.
    gravity : include the weights of the corner's bodies.
    susp : Suspension
        The corner model (:func:`roadload.suspension.load`).
    travel : float
        Wheel-centre vertical displacement from the design position, m.
    rack : float
        Rack displacement from the design position, m (+y).
    side : {'left', 'right'}
        The corner; the right mirrors the left (y -> -y).
    frame : {'global', 'parent', 'child', 'joint'}
        Axes of the reported wrenches (as :func:`roadload.mbs.reactions`).
    case : str
        Name of the load case, kept in the result.
    """
    if at not in ("wheel_center", "contact_patch"):
        raise InputError(f"at='{at}': accepted 'wheel_center' or 'contact_patch'")
    load = _wheel_load(wheel_load)
    kin = build(susp, side)
    state = corner_positions(kin, np.array([float(travel)]), np.array([float(rack)]))[0]
    lengths = element_states(state.r, state.p, np.zeros((kin.compiled.nb, 6)), kin.compiled.fint,
                             kin.compiled.fflt)
    spring_length = float(lengths[[e.name for e in kin.compiled.elements].index("spring"), 0])
    held = build(susp, side, hold_travel="spring", spring_length=spring_length)
    where = kin.wheel_center(state) if at == "wheel_center" else kin.contact_patch(state)
    point = design_point_of(held, state, "upright", where)
    loads = [mbs.PointLoad("upright", point, load[0:3], load[3:6])]
    drive = [rack] if held.steered else []
    solution = mbs.solve_statics(held.compiled, drive=drive, loads=loads, state=state, gravity=gravity)
    forces = mbs.reactions(held.compiled, solution, frame=frame)
    lam = solution.multipliers
    axial = {"tierod": float(lam[held.compiled.joint_rows["tierod"]][0]),
             "spring": -float(lam[held.compiled.joint_rows["spring"]][0])}
    return StaticLoads(case, float(travel), float(rack), at, load, forces, axial, frame)


def static_load_history(susp: Suspension, wheel_load: Signal, travel, rack=0.0, at: str = "wheel_center",
                        side: str = "left", frame: str = "global") -> dict[str, Signal]:
    """Quasi-static load histories: :func:`static_loads` at every sample of a measured wheel load.

    Parameters
    ----------
    wheel_load : Signal with channels ``fx fy fz`` (and optionally ``mx my mz``), N and N m.
    travel, rack : Signals (first channel) or arrays of one value per sample (m).
    susp : Suspension
        The corner model (:func:`roadload.suspension.load`).
    at : {'wheel_center', 'contact_patch'}
        Where the wheel load acts.
    side : {'left', 'right'}
        The corner; the right mirrors the left (y -> -y).
    frame : {'global', 'parent', 'child', 'joint'}
        Axes of the reported wrenches (as :func:`roadload.mbs.reactions`).

    Returns
    -------
    dict element name -> Signal ``fx fy fz mx my mz`` (as :func:`static_loads`), plus
    ``tierod_axial`` (tension) and ``spring_axial`` (compression) one-channel Signals.
    The corner is compiled once; per sample only the spring link's length changes.
    """
    import dataclasses

    from roadload.suspension._kinetostatics import _samples

    if at not in ("wheel_center", "contact_patch"):
        raise InputError(f"at='{at}': accepted 'wheel_center' or 'contact_patch'")
    missing = [c for c in ("fx", "fy", "fz") if c not in wheel_load.names]
    if missing:
        raise InputError(f"wheel_load signal lacks channel(s) {', '.join(missing)} (has "
                         f"{', '.join(wheel_load.names)})")
    comps = [wheel_load[c] if c in wheel_load.names else np.zeros(wheel_load.n_samples) for c in WRENCH]
    load = np.column_stack(comps)
    n = load.shape[0]
    travel, rack = _samples(travel, n, "travel"), _samples(rack, n, "rack")
    kin = build(susp, side)
    states = corner_positions(kin, travel, rack)
    held = build(susp, side, hold_travel="spring")
    cm = held.compiled
    spring_prim = int(np.flatnonzero(cm.pint[:, 3] == cm.joint_rows["spring"].start)[0])
    spring_index = [e.name for e in kin.compiled.elements].index("spring")
    names = [j.name for j in cm.joints] + [d.name for d in cm.drivers]
    out = {name: np.empty((n, 6)) for name in names}
    report = mbs.check_model(cm, fully_driven=False)
    axial = np.empty((n, 2))
    for k, state in enumerate(states):
        length = element_states(state.r, state.p, np.zeros((cm.nb, 6)), kin.compiled.fint,
                                kin.compiled.fflt)[spring_index, 0]
        pflt = cm.pflt.copy()
        pflt[spring_prim, 15] = length
        sample_model = dataclasses.replace(cm, pflt=pflt)
        where = kin.wheel_center(state) if at == "wheel_center" else kin.contact_patch(state)
        applied = [mbs.PointLoad("upright", design_point_of(held, state, "upright", where),
                                 load[k, 0:3], load[k, 3:6])]
        drive = [rack[k]] if held.steered else []
        solution = mbs.solve_statics(sample_model, drive=drive, loads=applied, state=state, gravity=False,
                                     report=report)
        for name, wrench in mbs.reactions(sample_model, solution, frame=frame).items():
            out[name][k] = wrench
        lam = solution.multipliers
        axial[k] = lam[cm.joint_rows["tierod"]][0], -lam[cm.joint_rows["spring"]][0]
    units = ("N", "N", "N", "N*m", "N*m", "N*m")
    result = {name: Signal(data, wheel_load.rate, WRENCH, units, wheel_load.t0) for name, data in out.items()}
    result["tierod_axial"] = Signal(axial[:, 0], wheel_load.rate, ("tierod",), ("N",), wheel_load.t0)
    result["spring_axial"] = Signal(axial[:, 1], wheel_load.rate, ("spring",), ("N",), wheel_load.t0)
    return result


def design_load_cases(susp: Suspension, corner_load: float | None = None,
                      side: str = "left") -> dict[str, np.ndarray]:
    """[SuspensionLoadsMethod] design loads at the contact patch from a static corner load Fz0 (N).

    * ``braking_cornering_bump``: 1 g braking (Fx = -Fz0), 1 g cornering with this wheel on the
      outside of the turn (Fy = Fz0 towards the car's centreline) and 3 g bump (Fz = 3 Fz0);
    * ``vertical_6g``: Fz = 6 Fz0; ``longitudinal_6g``: Fx = -6 Fz0 and ``lateral_6g``:
      Fy = 6 Fz0 inboard, each with the static Fz = Fz0 (a tyre needs vertical load to carry them).

    Parameters
    ----------
    susp : Suspension
        The corner model (:func:`roadload.suspension.load`).
    corner_load : float, optional
        Static vertical corner load Fz0, N (> 0); default the model file's ``[vehicle] corner_load``.
    side : {'left', 'right'}
        The corner: sets which way is inboard for the lateral loads.
    """
    fz0 = susp.corner_load if corner_load is None else float(corner_load)
    if fz0 is None or not fz0 > 0:
        raise InputError("design load cases need a corner load > 0 (N): give corner_load or set "
                         "[vehicle] corner_load in the model file")
    inboard = -1.0 if side == "left" else 1.0
    return {
        "braking_cornering_bump": np.array([-fz0, inboard * fz0, 3 * fz0, 0, 0, 0]),
        "vertical_6g": np.array([0, 0, 6 * fz0, 0, 0, 0]),
        "longitudinal_6g": np.array([-6 * fz0, 0, fz0, 0, 0, 0]),
        "lateral_6g": np.array([0, inboard * 6 * fz0, fz0, 0, 0, 0]),
    }


def design_loads(susp: Suspension, corner_load: float | None = None, side: str = "left",
                 frame: str = "global") -> dict[str, StaticLoads]:
    """:func:`static_loads` of each [SuspensionLoadsMethod] design case at the contact patch, design position.

    Parameters
    ----------
    susp : Suspension
        The corner model (:func:`roadload.suspension.load`).
    corner_load : float, optional
        Static vertical corner load Fz0, N (> 0); default the model file's ``[vehicle] corner_load``.
    side : {'left', 'right'}
        The corner; the right mirrors the left (y -> -y).
    frame : {'global', 'parent', 'child', 'joint'}
        Axes of the reported wrenches (as :func:`roadload.mbs.reactions`).
    """
    return {name: static_loads(susp, load, at="contact_patch", side=side, frame=frame, case=name)
            for name, load in design_load_cases(susp, corner_load, side).items()}


__all__ = ["WRENCH", "RACK", "StaticLoads", "design_load_cases", "design_loads", "static_load_history",
           "static_loads"]
