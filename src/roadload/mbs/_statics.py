"""Static equilibrium and joint reactions.

Equilibrium (SuspensionLoadsMethod, eq. 1 with the inertia terms dropped) is the set

    Q(q) - Phi_q(q)^T lambda = 0,    Phi(q, s) = 0,

solved for the configuration q and the multipliers lambda by Newton's method. Q holds gravity,
the two-point force elements and applied point loads; its derivative and that of
``Phi_q^T lambda`` with respect to q are taken by central differences (the models are small).
For a driven coordinate the driver's multiplier is the force (or torque) the driver applies.

The reaction of a joint (SuspensionLoadsMethod, eq. 5) on its child body is ``g = -Phi_q,child^T lambda`` over the
joint's rows: a force and a moment about the child's centre of mass, moved here to the joint point
and expressed in the frame asked for.
"""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import dataclass

import numpy as np

from roadload.errors import InputError, ModelError, SolverError
from roadload.mbs import _kernels as kernels
from roadload.mbs._bushing import add_bushing_forces, bushing_wrenches
from roadload.mbs._forces import PointLoad, element_forces, element_states, gravity_forces
from roadload.mbs._kinematics import DofReport, check_model, solve_position
from roadload.mbs._model import CompiledModel, Model, State

FRAMES = ("global", "parent", "child", "joint")


@dataclass(frozen=True)
class StaticSolution:
    """Equilibrium configuration, multipliers (one per constraint row) and the residual norms.

    Attributes
    ----------
    state : State
        The equilibrium configuration.
    multipliers : numpy.ndarray
        Lagrange multipliers, one per constraint row (the constraint forces, N or N m), shape ``(m,)``.
    drive : numpy.ndarray
        The driver values held, m or rad.
    loads : tuple of PointLoad
        The point loads applied.
    force_residual : float
        Largest absolute force residual at the solution, N or N m.
    constraint_residual : float
        Largest absolute constraint residual at the solution, m or rad.
    """

    state: State
    multipliers: np.ndarray
    drive: np.ndarray
    loads: tuple[PointLoad, ...]
    force_residual: float
    constraint_residual: float


def applied_forces(model: CompiledModel, state: State, loads=(), gravity: bool = True) -> np.ndarray:
    """Q (6 nb): gravity, two-point elements and bushings (at rest) and point loads.

    Parameters
    ----------
    model : CompiledModel
        The compiled model.
    state : State
        Positions and orientations of the bodies (the velocities are taken as zero).
    loads : sequence of PointLoad
        Point loads (N, N m) on bodies; default none.
    gravity : bool
        Include the bodies' weights (the model's gravity vector, m/s^2).
    """
    vel = np.zeros((model.nb, 6))
    q = element_forces(state.r, state.p, vel, model.fint, model.fflt)
    add_bushing_forces(q, state.r, vel, kernels.body_frames(state.p), model.bint, model.bflt, model.bcurves)
    if gravity:
        q = q + gravity_forces(model.masses, model.gravity)
    return q + model.load_forces(state, list(loads))


def _residual(model, state, lam, drive, loads, gravity):
    jac = kernels.constraint_jacobian(state.r, state.p, model.pint, model.pflt, model.m)
    q = applied_forces(model, state, loads, gravity)
    phi = kernels.constraint_values(state.r, state.p, model.pint, model.pflt, drive, model.m)
    return q - jac.T @ lam, phi, jac, q


def solve_statics(model: Model | CompiledModel, drive=(), loads=(), state: State | None = None,
                  gravity: bool = True, tol: float = 1e-9, max_iter: int = 50,
                  report: DofReport | None = None) -> StaticSolution:
    """Static equilibrium with the drivers held at ``drive`` under gravity, elements and loads.

    Parameters
    ----------
    model : Model or CompiledModel
        The model; a :class:`Model` is compiled first.
    drive : one value per driver (SI); free degrees of freedom (dof > drivers) find their
        equilibrium from the forces.
    loads : sequence of :class:`roadload.mbs.PointLoad`.
    state : State, optional
        Starting guess; default the design position.
    gravity : bool
        Apply the bodies' weights (the model's gravity vector, m/s^2).
    tol : relative tolerance on the force residual (of the largest applied or constraint force)
        and absolute on Phi (m or rad).
    max_iter : int
        Most Newton iterations before giving up (:class:`~roadload.errors.SolverError`).
    report : the model's :func:`check_model` result, to skip checking it again in a loop.

    Returns
    -------
    StaticSolution
        The equilibrium position and the Lagrange multipliers of every constraint.
    """
    cm = model.compile() if isinstance(model, Model) else model
    report = check_model(cm, fully_driven=False) if report is None else report
    if report.drivers > report.dof:
        raise ModelError(f"model '{cm.name}' is over-driven: {report.dof} dof, {report.drivers} drivers")
    drive = np.atleast_1d(np.asarray(drive, dtype=float)).reshape(-1)
    if drive.size != len(cm.drivers):
        raise InputError(f"model '{cm.name}' has {len(cm.drivers)} driver(s) "
                         f"({', '.join(d.name for d in cm.drivers)}); got {drive.size} value(s)")
    loads = tuple(loads)
    state = cm.initial_state() if state is None else state.copy()
    if report.drivers == report.dof:
        state = solve_position(cm, drive, state)
    else:
        state = _assemble_min_norm(cm, state, drive)
    jac = kernels.constraint_jacobian(state.r, state.p, cm.pint, cm.pflt, cm.m)
    lam = np.linalg.lstsq(jac.T, applied_forces(cm, state, loads, gravity), rcond=None)[0]
    n = 6 * cm.nb
    for _ in range(max_iter):
        res_f, phi, jac, q = _residual(cm, state, lam, drive, loads, gravity)
        scale = max(1.0, np.max(np.abs(q)), np.max(np.abs(jac.T @ lam)))
        phi_norm = float(np.max(np.abs(phi), initial=0.0))
        if np.max(np.abs(res_f)) < tol * scale and phi_norm < 1e-10:
            return StaticSolution(state, lam, drive, loads, float(np.max(np.abs(res_f))), phi_norm)
        tangent = np.zeros((n + cm.m, n + cm.m))
        tangent[:n, :n] = _force_stiffness(cm, state, lam, drive, loads, gravity)
        tangent[:n, n:] = -jac.T
        tangent[n:, :n] = jac
        try:
            step = np.linalg.solve(tangent, -np.concatenate([res_f, phi]))
        except np.linalg.LinAlgError:
            raise SolverError(f"model '{cm.name}': the static tangent is singular at drive "
                              f"{drive.tolist()} (a free degree of freedom without stiffness)") from None
        r_new, p_new = kernels.apply_increment(state.r, state.p, step[:n])
        state, lam = State(r_new, p_new), lam + step[n:]
    raise SolverError(f"model '{cm.name}': static equilibrium not found in {max_iter} iterations "
                      f"(force residual {np.max(np.abs(res_f)):.3g} N)")


def _force_stiffness(cm, state, lam, drive, loads, gravity, h=1e-6):
    n = 6 * cm.nb
    out = np.empty((n, n))
    for k in range(n):
        dq = np.zeros(n)
        dq[k] = h
        plus = State(*kernels.apply_increment(state.r, state.p, dq))
        minus = State(*kernels.apply_increment(state.r, state.p, -dq))
        out[:, k] = (_residual(cm, plus, lam, drive, loads, gravity)[0]
                     - _residual(cm, minus, lam, drive, loads, gravity)[0]) / (2 * h)
    return out


def _assemble_min_norm(cm, state, drive, tol=1e-10):
    for _ in range(50):
        phi = kernels.constraint_values(state.r, state.p, cm.pint, cm.pflt, drive, cm.m)
        if np.max(np.abs(phi), initial=0.0) < tol:
            return state
        jac = kernels.constraint_jacobian(state.r, state.p, cm.pint, cm.pflt, cm.m)
        step = np.linalg.lstsq(jac, -phi, rcond=None)[0]
        state = State(*kernels.apply_increment(state.r, state.p, step))
    raise SolverError(f"model '{cm.name}': cannot assemble at drive {drive.tolist()}")


def reactions(model: Model | CompiledModel, solution: StaticSolution | State, frame: str = "global",
              on: str = "child", multipliers: np.ndarray | None = None,
              only: Collection[str] | None = None) -> dict[str, np.ndarray]:
    """Reaction of every joint and driver: ``[fx fy fz mx my mz]`` (N, N m) at the joint point.

    Parameters
    ----------
    model : Model or CompiledModel
        The model that was solved.
    solution : StaticSolution or State
        A static solution (its multipliers are used) or a bare position with ``multipliers``.
    frame : ``global``, ``parent`` or ``child`` (body axes), or ``joint`` (the parent's joint
        frame f, g, h with h along the joint axis).
    on : ``child`` (default; the force ON the child FROM the parent) or ``parent``.
    multipliers : override the solution's multipliers; required when ``solution`` is a bare
        :class:`State` (e.g. a step of a dynamic solution).
    only : collection of str, optional
        The joints and drivers to report (default every one); each is computed as in the full report.
    """
    cm = model.compile() if isinstance(model, Model) else model
    if frame not in FRAMES:
        raise InputError(f"frame '{frame}' unknown; accepted: {', '.join(FRAMES)}")
    if on not in ("child", "parent"):
        raise InputError(f"on='{on}': accepted 'child' or 'parent'")
    if isinstance(solution, State):
        if multipliers is None:
            raise InputError("reactions of a bare State need its multipliers (one per constraint row)")
        state = solution
    else:
        state = solution.state
    lam = solution.multipliers if multipliers is None else np.asarray(multipliers, float)
    if lam.shape != (cm.m,):
        raise InputError(f"model '{cm.name}' has {cm.m} constraint rows; got {lam.shape} multipliers")
    jac = kernels.constraint_jacobian(state.r, state.p, cm.pint, cm.pflt, cm.m)
    out = {}
    items = [(j, cm.joint_rows[j.name], j.point_child if j.kind == "distance" else j.point)
             for j in cm.joints]
    items += [(d, slice(cm.driver_rows[d.name], cm.driver_rows[d.name] + 1), d.point) for d in cm.drivers]
    if only is not None:
        unknown = set(only) - {element.name for element, _, _ in items}
        if unknown:
            raise InputError(f"model '{cm.name}' has no joint or driver {', '.join(sorted(unknown))}")
        items = [item for item in items if item[0].name in only]
    for element, rows, design_point in items:
        body = element.child if on == "child" else element.parent
        other = element.parent if on == "child" else element.child
        b = cm.index(body)
        if b < 0:  # the ground side: equal and opposite to the other side, at the same point
            wrench = _wrench_on(cm, state, jac, lam, rows, cm.index(other), other, design_point)
            wrench = -wrench
        else:
            wrench = _wrench_on(cm, state, jac, lam, rows, b, body, design_point)
        out[element.name] = _in_frame(cm, state, element, wrench, frame)
    return out


def _wrench_on(cm, state, jac, lam, rows, b, body, design_point):
    g = -jac[rows, 6 * b:6 * b + 6].T @ lam[rows]
    at = cm.point(state, body, cm.local(body, design_point))
    moment = g[3:6] - np.cross(at - state.r[b], g[0:3])
    return np.concatenate([g[0:3], moment])


def _in_frame(cm, state, element, wrench, frame):
    if frame == "global":
        return wrench
    if frame == "joint":
        rot = cm.rotation(state, element.parent) @ getattr(element, "frame", np.eye(3))
    else:
        rot = cm.rotation(state, element.parent if frame == "parent" else element.child)
    return np.concatenate([rot.T @ wrench[0:3], rot.T @ wrench[3:6]])


def bushing_results(model: Model | CompiledModel, state: State) -> dict[str, np.ndarray]:
    """Force and moment (global, N and N m) of every bushing ON its body b, at the bushing point.

    Parameters
    ----------
    model : Model or CompiledModel
        The model; a :class:`Model` is compiled first.
    state : State
        Positions and orientations of the bodies (at rest: no damping forces).
    """
    cm = model.compile() if isinstance(model, Model) else model
    wrenches = bushing_wrenches(state.r, state.p, np.zeros((cm.nb, 6)), cm.bint, cm.bflt, cm.bcurves)
    return {b.name: wrenches[k].copy() for k, b in enumerate(cm.bushings)}


def element_results(model: Model | CompiledModel, state: State) -> dict[str, tuple[float, float]]:
    """Length (m) and force (N, compression positive) of every two-point element at rest.

    Parameters
    ----------
    model : Model or CompiledModel
        The model; a :class:`Model` is compiled first.
    state : State
        Positions and orientations of the bodies (at rest: no damping forces).
    """
    cm = model.compile() if isinstance(model, Model) else model
    states = element_states(state.r, state.p, np.zeros((cm.nb, 6)), cm.fint, cm.fflt)
    return {e.name: (float(states[k, 0]), float(states[k, 2])) for k, e in enumerate(cm.elements)}
