"""Degrees of freedom, redundant constraints and the kinematic solution Phi(q, s) = 0.

* Gruebler's count (Rehnberg2008, eq. 9): ``dof = 6 nb - sum of joint equations``.
* The rank count: ``dof = 6 nb - rank(Phi_q)`` at the design position. Where the two differ, the
  joints are redundant; each redundant equation is found by adding the Jacobian rows one at a
  time (joint order) and keeping those that raise the rank, so the *later* of two dependent
  equations is named.
* Kinematics: a fully driven model (drivers = dof) is solved by Newton's method with a damped
  step (:func:`roadload.mbs._kernels.newton_kinematics`); a sweep continues from the previous
  position and halves its step before giving up with :class:`~roadload.errors.AssemblyError` naming the driver
  values.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from roadload.errors import AssemblyError, ModelError
from roadload.mbs import _kernels as kernels
from roadload.mbs._model import CompiledModel, Model, State
from roadload.mbs._singular import describe_free_motion

RANK_TOLERANCE = 1e-8  # of a unit-normalised row: far above round-off (1e-15), far below real coupling


@dataclass(frozen=True)
class DofReport:
    """Mobility of a model: Gruebler count, rank count and the redundant joint equations.

    Attributes
    ----------
    bodies : int
        Number of moving bodies nb.
    joint_equations : int
        Number of joint constraint equations.
    gruebler : int
        Gruebler count of the degrees of freedom, ``6 nb - joint_equations``.
    rank : int
        Rank of the joint constraint Jacobian at the checked position.
    dof : int
        Degrees of freedom from the rank, ``6 nb - rank``.
    drivers : int
        Number of drivers.
    redundant : tuple of (str, str)
        The redundant joint equations, ``(joint, equation)``.
    redundant_drivers : tuple of str
        Drivers that do not raise the rank (they repeat a constraint or another driver).
    """

    bodies: int
    joint_equations: int
    gruebler: int
    rank: int
    dof: int
    drivers: int
    redundant: tuple[tuple[str, str], ...]
    redundant_drivers: tuple[str, ...]


def _independent_rows(jac: np.ndarray) -> list[bool]:
    """For each row in order, whether it raises the rank of the rows before it.

    Gram-Schmidt against the orthonormal basis of the rows kept so far, the projection taken twice
    ("twice is enough": the basis stays orthonormal to round-off), against the whole basis at once."""
    basis = np.zeros((jac.shape[0], jac.shape[1]))
    count = 0
    keep = []
    for row in jac:
        norm = np.sqrt(row @ row)
        if norm == 0.0:
            keep.append(False)
            continue
        residual = row / norm
        b = basis[:count]
        residual = residual - (b @ residual) @ b
        residual = residual - (b @ residual) @ b
        rnorm = np.sqrt(residual @ residual)
        if rnorm > RANK_TOLERANCE:
            basis[count] = residual / rnorm
            count += 1
            keep.append(True)
        else:
            keep.append(False)
    return keep


def degrees_of_freedom(model: Model | CompiledModel, state: State | None = None) -> DofReport:
    """Gruebler and rank counts of the joints; which joint equations and drivers are redundant.

    Parameters
    ----------
    model : Model or CompiledModel
        The model; a :class:`Model` is compiled first.
    state : State, optional
        Position at which the rank of Phi_q is taken; default the design position.

    Returns
    -------
    DofReport
        The two counts and the redundant equations, named ``(joint, equation)``.
    """
    cm = model.compile() if isinstance(model, Model) else model
    return cm._design_dof if state is None else _dof_report(cm, state)


def _dof_report(cm: CompiledModel, state: State) -> DofReport:
    """:func:`degrees_of_freedom` of a compiled model at ``state``."""
    jac = kernels.constraint_jacobian(state.r, state.p, cm.pint, cm.pflt, cm.m)
    keep = _independent_rows(jac)
    nj = cm.n_joint_rows
    redundant = tuple(cm.rows[k] for k in range(nj) if not keep[k])
    rank = int(sum(keep[:nj]))
    redundant_drivers = tuple(cm.rows[k][0] for k in range(nj, cm.m) if not keep[k])
    return DofReport(bodies=cm.nb, joint_equations=nj, gruebler=6 * cm.nb - nj, rank=rank,
                     dof=6 * cm.nb - rank, drivers=cm.m - nj, redundant=redundant,
                     redundant_drivers=redundant_drivers)


def check_model(model: Model | CompiledModel, fully_driven: bool = True,
                point_names: Mapping[str, Sequence[str]] | None = None) -> DofReport:
    """Raise :class:`~roadload.errors.ModelError` for redundant joints, redundant drivers, or a driver count that
    does not match the degrees of freedom (when ``fully_driven``).

    A redundant driver of a model with as many drivers as degrees of freedom is nearly always a singular
    linkage (joint points on one line); the message then names the body left free, the joints whose
    equations are dependent and their points.

    Parameters
    ----------
    model : Model or CompiledModel
        The model to check.
    fully_driven : bool
        Require as many drivers as degrees of freedom (kinematics); False for statics or dynamics.
    point_names : mapping of str to sequence of str, optional
        Names of each joint's points for the messages (e.g. the hardpoints a template built the joint
        from: ``{"tierod": ("tierod_inner", "tierod_outer")}``); default the joint's name.

    Returns
    -------
    DofReport
        The mobility report of the accepted model.
    """
    cm = model.compile() if isinstance(model, Model) else model
    report = degrees_of_freedom(cm)
    name = model.name
    if report.redundant:
        listed = ", ".join(f"{joint} equation '{eq}'" for joint, eq in report.redundant)
        raise ModelError(
            f"model '{name}' has {len(report.redundant)} redundant constraint equation(s): {listed} "
            f"(Gruebler count {report.gruebler} dof, Jacobian rank gives {report.dof}); "
            f"replace a joint by one that removes fewer degrees of freedom")
    if report.redundant_drivers:
        drivers = ", ".join(report.redundant_drivers)
        free = None
        if report.drivers >= report.dof:  # else free motions are the undriven degrees of freedom
            state = cm.initial_state()
            jac = kernels.constraint_jacobian(state.r, state.p, cm.pint, cm.pflt, cm.m)
            free = describe_free_motion(cm, jac, RANK_TOLERANCE, point_names)
        if free is not None:
            what, advice = free
            every = ", ".join(d.name for d in cm.drivers)
            raise ModelError(f"model '{name}' is a singular linkage at its design position: {what}, so the "
                             f"drivers ({every}) cannot fix its position; {advice}")
        raise ModelError(f"model '{name}': driver(s) {drivers} prescribe a motion the joints already fix")
    if fully_driven and report.drivers != report.dof:
        word = "under" if report.drivers < report.dof else "over"
        raise ModelError(f"model '{name}' is {word}-driven: {report.dof} degree(s) of freedom, "
                         f"{report.drivers} driver(s)")
    return report


def solve_position(model: CompiledModel, drive, state: State | None = None, tol: float = 1e-10,
                   max_iter: int = 30) -> State:
    """Assemble a fully driven model at driver values ``drive`` (one per driver, SI).

    Parameters
    ----------
    model : CompiledModel
        The compiled model (``Model.compile()``).
    drive : array_like, shape (n_drivers,)
        One value per driver, in the driver's unit: m for a ``point`` driver, rad for an ``angle`` driver.
    state : State, optional
        Starting guess for Newton's method; default the model's design position.
    tol : float
        Convergence tolerance on the largest constraint residual ``max |Phi|``, m or rad.
    max_iter : int
        Most Newton iterations before giving up.

    Returns
    -------
    State
        The assembled position: body origins ``r`` (nb, 3) in m and Euler parameters ``p`` (nb, 4).

    Raises
    ------
    AssemblyError
        No position satisfies the joints at these driver values (lock-up, out of reach) or the
        position is singular; the message names the driver values.
    """
    drive = np.atleast_1d(np.asarray(drive, dtype=float))
    state = model.initial_state() if state is None else state
    r, p, status, _, resid = kernels.newton_kinematics(state.r, state.p, model.pint, model.pflt,
                                                       drive, model.m, tol, max_iter)
    if status != 0:
        raise AssemblyError(_failure_text(model, drive, status, resid))
    return State(r, p)


def _failure_text(model: CompiledModel, drive, status: int, resid: float) -> str:
    values = ", ".join(f"{d.name}={v:.6g}" for d, v in zip(model.drivers, drive, strict=True))
    why = ("singular Jacobian (lock-up or a singular position)" if status == 1
           else f"Newton did not converge (residual {resid:.3g})")
    return f"model '{model.name}' cannot be assembled at {values}: {why}"


def sweep_positions(model: CompiledModel, drive_table, state: State | None = None,
                    tol: float = 1e-10) -> list[State]:
    """Positions along a path of driver values ``drive_table`` (n, n_drivers), by continuation.

    A step that fails is retried in halves (down to 1/64 of it) before :class:`~roadload.errors.AssemblyError`.

    Parameters
    ----------
    model : CompiledModel
        The compiled model (``Model.compile()``).
    drive_table : array_like, shape (n, n_drivers)
        Driver values along the path, one row per position (m or rad per driver).
    state : State, optional
        Position to start the continuation from; default the model's design position.
    tol : float
        Newton tolerance on ``max |Phi|`` at each position, m or rad.

    Returns
    -------
    list of State
        One assembled position per row of ``drive_table``.
    """
    table = np.atleast_2d(np.asarray(drive_table, dtype=float))
    state = model.initial_state() if state is None else state
    previous = np.zeros(table.shape[1])
    out = []
    for target in table:
        state = _continue(model, state, previous, target, tol, depth=0)
        previous = target
        out.append(state)
    return out


def _continue(model, state, start, target, tol, depth):
    r, p, status, _, resid = kernels.newton_kinematics(state.r, state.p, model.pint, model.pflt,
                                                       target, model.m, tol, 30)
    if status == 0:
        return State(r, p)
    if depth >= 6:
        raise AssemblyError(_failure_text(model, target, status, resid))
    middle = 0.5 * (start + target)
    state = _continue(model, state, start, middle, tol, depth + 1)
    return _continue(model, state, middle, target, tol, depth + 1)


def solve_velocity(model: CompiledModel, state: State, drive_vel) -> np.ndarray:
    """Velocities (nb, 6) = (r', omega) from Phi_q v = nu for driver rates ``drive_vel``.

    Parameters
    ----------
    model : CompiledModel
        The compiled model (``Model.compile()``).
    state : State
        The assembled position (body origins in m, Euler parameters).
    drive_vel : array_like, shape (n_drivers,)
        Rate of each driver, m/s or rad/s.

    Returns
    -------
    numpy.ndarray, shape (nb, 6)
        Per body the origin velocity r' (m/s) and the angular velocity omega (rad/s), global axes.
    """
    jac = kernels.constraint_jacobian(state.r, state.p, model.pint, model.pflt, model.m)
    nu = kernels.driver_rates(model.pint, np.atleast_1d(np.asarray(drive_vel, float)), model.m)
    return _solve_square(model, jac, nu).reshape(model.nb, 6)


def solve_acceleration(model: CompiledModel, state: State, vel: np.ndarray, drive_acc) -> np.ndarray:
    """Accelerations (nb, 6) = (r'', omega') from Phi_q v' = gamma.

    Parameters
    ----------
    model : CompiledModel
        The compiled model (``Model.compile()``).
    state : State
        The assembled position (body origins in m, Euler parameters).
    vel : numpy.ndarray, shape (nb, 6)
        The velocities at ``state`` (:func:`solve_velocity`), m/s and rad/s.
    drive_acc : array_like, shape (n_drivers,)
        Second time derivative of each driver, m/s^2 or rad/s^2.

    Returns
    -------
    numpy.ndarray, shape (nb, 6)
        Per body the origin acceleration r'' (m/s^2) and the angular acceleration omega' (rad/s^2).
    """
    jac = kernels.constraint_jacobian(state.r, state.p, model.pint, model.pflt, model.m)
    gamma = kernels.acceleration_rhs(state.r, state.p, np.asarray(vel, float).reshape(model.nb, 6),
                                     model.pint, model.pflt,
                                     np.atleast_1d(np.asarray(drive_acc, float)), model.m)
    return _solve_square(model, jac, gamma).reshape(model.nb, 6)


def _solve_square(model, jac, rhs):
    if jac.shape[0] != jac.shape[1]:
        raise ModelError(f"model '{model.name}' is not fully driven ({jac.shape[0]} equations, "
                         f"{jac.shape[1]} coordinates)")
    x, ok = kernels.solve_dense(jac, rhs)
    if not ok:
        raise AssemblyError(f"model '{model.name}': singular position, velocities are not determined")
    return x


def sensitivity(model: CompiledModel, state: State) -> np.ndarray:
    """dq/ds (n_drivers, nb, 6): the velocity of every body per unit rate of each driver.

    Parameters
    ----------
    model : CompiledModel
        The compiled model (``Model.compile()``).
    state : State
        The assembled position (body origins in m, Euler parameters).

    Returns
    -------
    numpy.ndarray, shape (n_drivers, nb, 6)
        For each driver, the body velocities (m/s, rad/s) per unit driver rate (1 m/s or 1 rad/s).
    """
    nd = len(model.drivers)
    out = np.empty((nd, model.nb, 6))
    for k in range(nd):
        rate = np.zeros(nd)
        rate[k] = 1.0
        out[k] = solve_velocity(model, state, rate)
    return out


def driver_values(model: CompiledModel, time: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(s, s', s'') of every driver at ``time`` from the drivers' functions of time.

    Parameters
    ----------
    model : CompiledModel
        The compiled model (``Model.compile()``).
    time : float
        Time, s.

    Returns
    -------
    tuple of numpy.ndarray
        Values (m or rad), rates (per s) and accelerations (per s^2) of the drivers, each (n_drivers,).
    """
    values = np.array([d.state(time) for d in model.drivers], dtype=float).reshape(-1, 3)
    return values[:, 0], values[:, 1], values[:, 2]


def solve_motion(model: CompiledModel, time: float, state: State | None = None):
    """Position, velocities (nb, 6) and accelerations (nb, 6) of a time-driven model at ``time``.

    Parameters
    ----------
    model : CompiledModel
        The compiled model (``Model.compile()``).
    time : float
        Time at which the drivers' functions are evaluated, s.
    state : State, optional
        Starting guess for the position; default the design position.

    Returns
    -------
    tuple
        ``(state, velocities, accelerations)``: a :class:`State`, and (nb, 6) arrays in m/s, rad/s and m/s^2,
        rad/s^2.
    """
    s, s_dot, s_ddot = driver_values(model, time)
    state = solve_position(model, s, state)
    vel = solve_velocity(model, state, s_dot)
    return state, vel, solve_acceleration(model, state, vel, s_ddot)


def solve_kinematics(model: Model, drive, state: State | None = None) -> State:
    """Check the model once (redundancy, driver count) and assemble it at ``drive``.

    Parameters
    ----------
    model : Model or CompiledModel
        The model; a :class:`Model` is compiled first.
    drive : array_like, shape (n_drivers,)
        One value per driver, m or rad.
    state : State, optional
        Starting guess; default the design position.

    Returns
    -------
    State
        The assembled position.
    """
    cm = model.compile() if isinstance(model, Model) else model
    check_model(cm, fully_driven=True)
    return solve_position(cm, drive, state)
