"""Dynamic analysis: the dynamic system, its consistent initial conditions and its output tables.

The time loop (``TimeLoop`` of :mod:`roadload.mbs._timeloop`) integrates M q'' + Phi_q^T lambda = Q
(SuspensionLoadsMethod, eq. 1) with the generalized-alpha scheme of
:mod:`roadload.mbs._integrator` and returns, at every step, the reaction of every joint and
driver (g = Phi_q^T lambda, [SuspensionLoadsMethod] eq. 5, moved to the joint point) and the force of every
element, bushing and tyre: ``fx fy fz mx my mz`` on the body farther from the chassis (the
joint's child, the element's body b) from its partner, plus the axial force (tension positive
for a distance link, compression positive for springs, dampers, stops and tyres). A rolling tyre
gives its contact force and moment on the wheel at the contact point (axial: Fz; in the
``joint`` frame the contact frame e_x, e_y, n) and, under ``<name>.slip``, its slips
(``mbs.SLIP_CHANNELS``); a wheel torque its moment on body b (axial: the torque).

Initial conditions (consistent, Arnold & Bruels 2007 sec. 4): the static equilibrium at the
drive's first value (Newton on ``Q - Phi_q^T lambda = 0, Phi = 0`` with the same forces as the
time loop, so bushings and tyres count), the mass-weighted velocities that satisfy
``Phi_q v = nu`` (zero in every free direction), and q'', lambda from the index-1 system.

Frames: ``global``; ``body`` (axes of the body the force acts on); ``joint`` (the joint frame on
the parent for joints, the bushing frame on body a for bushings, body axes for the others).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from roadload.errors import InputError, ModelError, SolverError
from roadload.mbs import _integrator as integrator
from roadload.mbs import _kernels as kernels
from roadload.mbs._bushing import Bushing
from roadload.mbs._force_curves import CurveElement, Tyre, flatten_curves
from roadload.mbs._model import GROUND, CompiledModel, Model, State
from roadload.mbs._rolling import (
    RollingTyre,
    WheelTorque,
    rolling_tables,
    torque_tables,
)
from roadload.mbs._surface import OFF, OFF_TYRE, OFF_X, OFF_Y, RoadSurface, flat_tables

FRAMES = ("global", "body", "joint")
CHANNELS = ("fx", "fy", "fz", "mx", "my", "mz", "axial")
#: :func:`consistent_velocity` takes the least-squares solution when a pivot of the LU is below this fraction of
#: the largest: far below a well-posed model's (3e-6 on the car), far above a singular matrix's (~1e-16)
RANK_PIVOT = 1e-12


@dataclass(frozen=True)
class DynamicSystem:
    """A model plus the elements only the dynamics knows (curve elements, tyres, rolling tyres on a
    road surface, wheel torques); ``bushings`` are the compiled model's (one table for statics and
    dynamics).

    Attributes
    ----------
    model : CompiledModel
        The compiled model (its bushings included).
    curve_elements : tuple of CurveElement
        The non-linear two-point elements.
    bushings : tuple of Bushing
        The bushings of the compiled model.
    tyres : tuple of Tyre
        The vertical point-follower tyres.
    tabs : tuple
        The flat tables the integration kernel reads (built by :meth:`DynamicSystem.build`).
    rolling_tyres : tuple of RollingTyre
        The Magic Formula tyres on spinning wheels.
    surface : RoadSurface or None
        The road the rolling tyres roll on (None: the level road z = 0).
    torques : tuple of WheelTorque
        The applied torque pairs, their values an input per step.
    static_tabs : tuple or None
        The tables of the static equilibrium (the rolling tyres' vertical contact only).
    """

    model: CompiledModel
    curve_elements: tuple[CurveElement, ...]
    bushings: tuple[Bushing, ...]
    tyres: tuple[Tyre, ...]
    tabs: tuple
    rolling_tyres: tuple[RollingTyre, ...] = ()
    surface: RoadSurface | None = None
    torques: tuple[WheelTorque, ...] = ()
    static_tabs: tuple | None = None

    @classmethod
    def build(cls, model: Model | CompiledModel, curve_elements=(), bushings=(), tyres=(), rolling_tyres=(),
              surface: RoadSurface | None = None, torques=()) -> DynamicSystem:
        """The system of ``model`` (its bushings included) plus ``curve_elements``, further
        ``bushings`` (:class:`roadload.mbs.Bushing`, added to the model's tables), ``tyres``,
        ``rolling_tyres`` on ``surface`` and ``torques``.

        Parameters
        ----------
        model : Model or CompiledModel
            The model; a :class:`Model` is compiled first.
        curve_elements : iterable of CurveElement
            Non-linear two-point elements.
        bushings : iterable of Bushing
            Bushings added to the model's own.
        tyres : iterable of Tyre
            Vertical point-follower tyres (their road is an input per step).
        rolling_tyres : iterable of RollingTyre
            Magic Formula tyres on spinning wheel bodies (their road is ``surface``).
        surface : RoadSurface, optional
            The road of the rolling tyres, read at their contact points inside the force kernel;
            default the level road z = 0.
        torques : iterable of WheelTorque
            Applied torque pairs (drive and brake torques), their values an input per step.
        """
        cm = model.compile() if isinstance(model, Model) else model
        index = {name: k for k, name in enumerate(cm.body_names)}
        index[GROUND] = -1
        names = ({j.name for j in cm.joints} | {d.name for d in cm.drivers} | {e.name for e in cm.elements}
                 | {b.name for b in cm.bushings})
        rolling_tyres, torques = tuple(rolling_tyres), tuple(torques)
        if surface is not None and not isinstance(surface, RoadSurface):
            raise ModelError(f"surface must be a roadload.mbs.RoadSurface, got {type(surface).__name__}")
        for item in (*curve_elements, *bushings, *tyres, *rolling_tyres, *torques):
            bodies = [getattr(item, a) for a in ("body_a", "body_b", "body") if hasattr(item, a)]
            for body in bodies:
                if body not in index:
                    raise ModelError(f"'{item.name}' refers to body '{body}', which model '{cm.name}' "
                                     f"does not have; bodies: {', '.join(index)}")
            if item.name in names:
                raise ModelError(f"model '{cm.name}': element name '{item.name}' is used twice")
            names.add(item.name)
        if bushings:
            cm = cm.with_bushings(bushings)

        def mapper(body, point):
            b = index[body]
            return np.asarray(point, float) - (cm.r0[b] if b >= 0 else 0.0)

        cint, cflt, curves = flatten_curves(curve_elements, mapper, index)
        tint = np.array([[index[t.body]] for t in tyres], dtype=np.int64).reshape(-1, 1)
        tflt = np.array([[*mapper(t.body, t.wheel_center), t.radius, t.stiffness, t.damping]
                         for t in tyres], float).reshape(-1, 6)
        if any(index[t.body] < 0 for t in tyres):
            raise ModelError("a tyre must sit on a moving body, not the ground")
        inertia = np.ascontiguousarray(cm.inertias, dtype=float).reshape(-1, 3, 3)
        frames0 = kernels.body_frames(np.ascontiguousarray(cm.initial_state().p))
        sinfo, sz = flat_tables() if surface is None else surface.tables()
        rint, rflt, rcoef = rolling_tables(rolling_tyres, index, cm.r0, frames0, slip=True)
        qint, qflt = torque_tables(torques, index, frames0, max(1, len(tyres)))
        base = (cm.masses.astype(float), inertia, cm.gravity.astype(float), cm.fint, cm.fflt,
                cint, cflt, curves, cm.bint, cm.bflt, cm.bcurves, tint, tflt)
        tabs = (*base, rint, rflt, rcoef, sinfo, sz, qint, qflt)
        static_rint = rint.copy()
        static_rint[:, 1] = 0  # the static equilibrium: the rolling tyres' vertical contact only
        static_tabs = (*base, static_rint, rflt, rcoef, sinfo, sz, qint, qflt)
        return cls(cm, tuple(curve_elements), cm.bushings, tuple(tyres), tabs, rolling_tyres, surface, torques,
                   static_tabs)

    @property
    def n_drivers(self) -> int:
        return len(self.model.drivers)

    @property
    def n_inputs(self) -> int:
        """Width of the per-step input row of the kernels: the vertical tyres' road (at least one
        column), then the wheel torques."""
        return max(1, len(self.tyres)) + len(self.torques)

    def clear_surface_flag(self) -> None:
        """Reset the off-surface flag the force kernel writes (before a run)."""
        self.tabs[16][OFF] = 0.0

    def off_surface(self) -> str | None:
        """The message of a rolling tyre that left the road surface, None when none did."""
        info = self.tabs[16]
        if info[OFF] == 0.0:
            return None
        tyre = self.rolling_tyres[int(info[OFF_TYRE])]
        lo_x, hi_x, lo_y, hi_y = self.surface.extent
        return (f"rolling tyre '{tyre.name}' left the road surface: contact at x = {info[OFF_X]:.6g} m, "
                f"y = {info[OFF_Y]:.6g} m, outside the grid x {lo_x:.6g}..{hi_x:.6g} m, "
                f"y {lo_y:.6g}..{hi_y:.6g} m")


@dataclass(frozen=True)
class DynamicResult:
    """Histories of a dynamic run.

    ``loads[k, i]`` = (fx fy fz mx my mz axial) of output ``names[i]`` at step k (``frame``);
    ``monitor[k]`` = (``max |Phi|`` m or rad, ``max |Phi_q v - nu|`` m/s or rad/s, Newton iterations,
    local error estimate m or rad);
    ``states``/``accelerations``/``multipliers`` when asked for (keep_states=True):
    states[k, b] = (r(3), p(4), v(3), omega(3)).

    Attributes
    ----------
    system : DynamicSystem
        The system integrated.
    time : numpy.ndarray
        Times of the steps, s, shape ``(n_steps + 1,)``.
    names : tuple of str
        The outputs (joints, drivers, elements, bushings, tyres, rolling tyres and their
        ``<name>.slip``, wheel torques).
    loads : numpy.ndarray
        ``(fx fy fz mx my mz axial)`` per step and output (N, N m), in ``frame``, shape
        ``(n_steps + 1, n_outputs, 7)``.
    monitor : numpy.ndarray
        Per step: ``max |Phi|`` (m or rad), ``max |Phi_q v - nu|`` (m/s or rad/s), Newton iterations,
        local error estimate (m or rad); shape ``(n_steps + 1, 4)``.
    frame : str
        Axes of ``loads``.
    states : numpy.ndarray, optional
        Per step and body ``(r(3), p(4), v(3), omega(3))``, shape ``(n_steps + 1, nb, 13)``; with
        ``keep_states=True`` only.
    accelerations : numpy.ndarray, optional
        Per step the body accelerations ``(a, alpha)``, shape ``(n_steps + 1, 6 nb)``; with
        ``keep_states=True`` only.
    multipliers : numpy.ndarray, optional
        Per step the Lagrange multipliers, shape ``(n_steps + 1, m)``; with ``keep_states=True`` only.
    """

    system: DynamicSystem
    time: np.ndarray
    names: tuple[str, ...]
    loads: np.ndarray
    monitor: np.ndarray
    frame: str
    states: np.ndarray | None = None
    accelerations: np.ndarray | None = None
    multipliers: np.ndarray | None = None

    def load(self, name: str) -> np.ndarray:
        """The history of output ``name``: (fx fy fz mx my mz axial) per step, shape ``(n_steps + 1, 7)``.

        Parameters
        ----------
        name : str
            An output name (a joint, driver, element, bushing or tyre).
        """
        try:
            return self.loads[:, self.names.index(name)]
        except ValueError:
            raise InputError(f"no output '{name}'; outputs: {', '.join(self.names)}") from None

    def state(self, k: int) -> State:
        """The configuration at step ``k`` (needs ``keep_states=True``).

        Parameters
        ----------
        k : int
            Step index.
        """
        if self.states is None:
            raise InputError("the run kept no states: simulate(..., keep_states=True)")
        return State(self.states[k, :, 0:3].copy(), self.states[k, :, 3:7].copy())


def _drive_arrays(n_steps, n_drivers, drive, what):
    if n_drivers == 0:
        return (np.zeros((n_steps + 1, 1)),) * 3
    if drive is None:
        raise InputError(f"the model has {n_drivers} driver(s): give drive = (s, s', s'') arrays")
    out = []
    for part in drive:
        arr = np.asarray(part, dtype=float).reshape(n_steps + 1, -1)
        if arr.shape[1] != n_drivers or not np.all(np.isfinite(arr)):
            raise InputError(f"{what}: expected ({n_steps + 1}, {n_drivers}) finite values, got {arr.shape}")
        out.append(np.ascontiguousarray(arr))
    return tuple(out)


def equilibrium(system: DynamicSystem, drive0, road0=None, state: State | None = None,
                tol: float = 1e-10, max_iter: int = 60, *, exact_step: bool = False) -> tuple[State, np.ndarray]:
    """Static equilibrium (state, lambda) with every force of the time loop, drivers at drive0.

    Rolling tyres count with their vertical contact only (their slip forces need velocities) and
    wheel torques not at all; with rolling tyres the Newton step is the least-squares one, so the
    directions without stiffness (the wheels' spin, a free vehicle's x, y and yaw on a level road)
    stay where ``state`` puts them. ``exact_step=True`` takes the exact step all the same: for a model
    whose free directions are held by drivers (a car at rest), where it converges and the least-squares
    step stalls near 1e-10 of the largest force (the rolling contact's forward-difference tangent)."""
    cm = system.model
    tabs = system.tabs if system.static_tabs is None else system.static_tabs
    nt = max(1, len(system.tyres))
    road_z = np.zeros(system.n_inputs)
    if road0 is not None:
        road_z[:nt] = np.asarray(road0[0], float).reshape(-1)[:nt]
    road_v = np.zeros(system.n_inputs)
    system.clear_surface_flag()
    drive0 = np.atleast_1d(np.asarray(drive0, float)) if cm.drivers else np.zeros(1)
    state = cm.initial_state() if state is None else state.copy()
    state = assemble(cm, state, drive0)
    r, p = state.r, state.p
    n = 6 * cm.nb
    vel = np.zeros((cm.nb, 6))
    jac = kernels.constraint_jacobian(r, p, cm.pint, cm.pflt, cm.m)
    q0 = integrator.applied(r, p, vel, tabs, road_z, road_v)
    lam = np.linalg.lstsq(jac.T, q0, rcond=None)[0]
    for _ in range(max_iter):
        jac = kernels.constraint_jacobian(r, p, cm.pint, cm.pflt, cm.m)
        q0 = integrator.applied(r, p, vel, tabs, road_z, road_v)
        phi = kernels.constraint_values(r, p, cm.pint, cm.pflt, drive0, cm.m)
        res = np.concatenate([jac.T @ lam - q0, phi])
        scale = max(1.0, np.max(np.abs(q0)), np.max(np.abs(jac.T @ lam)))
        off = system.off_surface()
        if off is not None:
            raise SolverError(f"model '{cm.name}': no static equilibrium at the start: {off}")
        if np.max(np.abs(res[:n])) < tol * scale and np.max(np.abs(phi), initial=0.0) < 1e-11:
            return State(r, p), lam
        s = integrator._tangent(r, p, vel, lam, np.zeros((n, n)), jac, q0, cm.pint, cm.pflt, cm.m, tabs,
                                road_z, road_v, 0.0, 1.0)
        try:
            if system.rolling_tyres and not exact_step:
                # rcond: a direction whose stiffness is the round-off of the forward differences
                # (force round-off 1e-16 F over the 1e-7 perturbation: measured 1e-14 of the largest
                # singular value on a free car) is a free one, not one to move along; a weak physical
                # stiffness (a car's x-pitch coupling: 1e-10) is kept
                step = np.linalg.lstsq(s, -res, rcond=1e-12)[0]
            else:
                step = np.linalg.solve(s, -res)
        except np.linalg.LinAlgError:
            raise SolverError(f"model '{cm.name}': static tangent singular at the start: a free degree of "
                              f"freedom has no stiffness (add a spring, bushing or tyre)") from None
        r, p = kernels.apply_increment(r, p, step[:n])
        lam = lam + step[n:]
    raise SolverError(f"model '{cm.name}': no static equilibrium at the start in {max_iter} iterations "
                      f"(force residual {np.max(np.abs(res[:n])):.3g} N)")


def assemble(cm: CompiledModel, state: State, drive0, tol: float = 1e-12) -> State:
    """The configuration nearest ``state`` (minimum-norm Newton) with Phi(q, drive0) = 0."""
    r, p = state.r.copy(), state.p.copy()
    drive0 = np.atleast_1d(np.asarray(drive0, float))
    for _ in range(50):
        phi = kernels.constraint_values(r, p, cm.pint, cm.pflt, drive0, cm.m)
        if np.max(np.abs(phi), initial=0.0) < tol:
            return State(r, p)
        jac = kernels.constraint_jacobian(r, p, cm.pint, cm.pflt, cm.m)
        r, p = kernels.apply_increment(r, p, np.linalg.lstsq(jac, -phi, rcond=None)[0])
    raise SolverError(f"model '{cm.name}': cannot assemble the starting state (residual {np.max(np.abs(phi)):.3g})")


def consistent_velocity(system: DynamicSystem, state: State, drive_vel, guess=None) -> np.ndarray:
    """Velocities (nb, 6) nearest ``guess`` (default 0) in the kinetic-energy norm with Phi_q v = nu.

    The saddle-point system [[M, Phi_q^T], [Phi_q, 0]] is solved by LU with partial pivoting; when a pivot is
    below :data:`RANK_PIVOT` of the largest (redundant constraints: the matrix is singular) by the
    least-squares solution instead (SVD, minimum norm). On the car (202 rows, pivots down to 3e-6 of the
    largest) the LU takes 0.5 ms against the SVD's 4.3 ms, the velocities within 1e-12 of their largest."""
    cm = system.model
    n = 6 * cm.nb
    frames = kernels.body_frames(state.p)
    mm = integrator.mass_matrix(frames, system.tabs[0], system.tabs[1])
    jac = kernels.constraint_jacobian(state.r, state.p, cm.pint, cm.pflt, cm.m)
    nu = kernels.driver_rates(cm.pint, np.atleast_1d(np.asarray(drive_vel, float)), cm.m)
    s = np.block([[mm + 1e-12 * np.eye(n), jac.T], [jac, np.zeros((cm.m, cm.m))]])
    v0 = np.zeros(n) if guess is None else np.asarray(guess, float).reshape(n)
    rhs = np.concatenate([mm @ v0, nu])
    with warnings.catch_warnings():  # a singular matrix is expected here (redundant constraints): see below
        warnings.simplefilter("ignore", scipy.linalg.LinAlgWarning)
        lu, piv = scipy.linalg.lu_factor(s, check_finite=False)
    pivots = np.abs(np.diag(lu))
    if np.all(np.isfinite(lu)) and pivots.min() >= RANK_PIVOT * pivots.max():
        x = scipy.linalg.lu_solve((lu, piv), rhs, check_finite=False)
    else:
        x = np.linalg.lstsq(s, rhs, rcond=None)[0]
    return x[:n].reshape(cm.nb, 6)


def output_table(system: DynamicSystem, frame: str, names=None):
    """Output names and their flat tables (oint, oflt) for :func:`integrator.extract`."""
    if frame not in FRAMES:
        raise InputError(f"frame '{frame}' unknown; accepted: {', '.join(FRAMES)}")
    cm = system.model
    items = []
    eye = np.eye(3).reshape(-1)

    def frame_of(body_index, own_frame_body, own_frame):
        if frame == "global":
            return -1, eye
        if frame == "body":
            return body_index, eye
        return own_frame_body, own_frame.reshape(-1)

    for joint in cm.joints:
        rows = cm.joint_rows[joint.name]
        child, parent = cm.index(joint.child), cm.index(joint.parent)
        body, sign = (child, 1.0) if child >= 0 else (parent, -1.0)
        design = joint.point_child if joint.kind == "distance" else joint.point
        local = design - cm.r0[body]
        fb, fm = frame_of(child if child >= 0 else -1, parent, joint.frame)
        axial = rows.start if joint.kind == "distance" else -1
        items.append((joint.name, [integrator.JOINT, 0, body, rows.start, rows.stop - rows.start, fb, axial],
                      [*local, sign, *fm]))
    for driver in cm.drivers:
        row = cm.driver_rows[driver.name]
        child, parent = cm.index(driver.child), cm.index(driver.parent)
        body, sign = (child, 1.0) if child >= 0 else (parent, -1.0)
        fb, fm = frame_of(child, -1, np.eye(3))
        items.append((driver.name, [integrator.JOINT, 0, body, row, 1, fb, row],
                      [*(driver.point - cm.r0[body]), sign, *fm]))
    for k, el in enumerate(cm.elements):
        b = cm.index(el.body_b)
        fb, fm = frame_of(b, b, np.eye(3))
        items.append((el.name, [integrator.ELEMENT, k, b, 0, 0, fb, -1], [0, 0, 0, 1.0, *fm]))
    for k, el in enumerate(system.curve_elements):
        b = cm.index(el.body_b)
        fb, fm = frame_of(b, b, np.eye(3))
        items.append((el.name, [integrator.CURVE, k, b, 0, 0, fb, -1], [0, 0, 0, 1.0, *fm]))
    for k, bu in enumerate(system.bushings):
        b = cm.index(bu.body_b)
        fb, fm = frame_of(b, cm.index(bu.body_a), bu.frame)
        items.append((bu.name, [integrator.BUSHING, k, b, 0, 0, fb, -1], [0, 0, 0, 1.0, *fm]))
    for k, ty in enumerate(system.tyres):
        b = cm.index(ty.body)
        fb, fm = frame_of(b, b, np.eye(3))
        items.append((ty.name, [integrator.TYRE, k, b, 0, 0, fb, -1], [0, 0, 0, 1.0, *fm]))
    for k, ty in enumerate(system.rolling_tyres):  # the loads at the contact (joint frame: e_x, e_y, n)
        b = cm.index(ty.body)
        fb, fm = frame_of(b, b, np.eye(3))
        if frame == "joint":
            fb = integrator.CONTACT_FRAME
        items.append((ty.name, [integrator.ROLLING, k, b, 0, 0, fb, -1], [0, 0, 0, 1.0, *fm]))
        items.append((f"{ty.name}.slip", [integrator.SLIP, k, b, 0, 0, -1, -1], [0, 0, 0, 1.0, *eye]))
    for k, tq in enumerate(system.torques):
        b = cm.index(tq.body_b)
        fb, fm = frame_of(b, cm.index(tq.body_a), np.eye(3))
        items.append((tq.name, [integrator.TORQUE, k, b, 0, 0, fb, -1], [0, 0, 0, 1.0, *fm]))
    if names is not None:
        known = [it[0] for it in items]
        missing = [nm for nm in names if nm not in known]
        if missing:
            raise InputError(f"unknown output(s) {', '.join(missing)}; model '{cm.name}' has: {', '.join(known)}")
        items = [it for it in items if it[0] in set(names)]
    oint = np.array([it[1] for it in items], dtype=np.int64).reshape(-1, 7)
    oflt = np.array([it[2] for it in items], dtype=float).reshape(-1, 13)
    return tuple(it[0] for it in items), oint, oflt


def kinetic_energy(system: DynamicSystem, states: np.ndarray) -> np.ndarray:
    """Kinetic energy (J) per kept state row: 1/2 m v^2 + 1/2 omega^T J omega."""
    masses, inertia = system.tabs[0], system.tabs[1]
    out = np.zeros(states.shape[0])
    for k in range(states.shape[0]):
        frames = kernels.body_frames(np.ascontiguousarray(states[k, :, 3:7]))
        for b in range(masses.size):
            v, w = states[k, b, 7:10], states[k, b, 10:13]
            jg = frames[b] @ inertia[b] @ frames[b].T
            out[k] += 0.5 * masses[b] * v @ v + 0.5 * w @ jg @ w
    return out
