"""The time loop: the compiled generalized-alpha integration of a :class:`DynamicSystem` in blocks.

:class:`TimeLoop` starts from a consistent state (the static equilibrium, the velocities and the
index-1 accelerations of :mod:`roadload.mbs._dynamics`) and advances block by block with inputs given
per block (drivers, road, wheel torques), carrying everything the loop reads from one step to the
next, including the rolling tyres' transient slip memory, so blocks in sequence give the one-block
result bit for bit and a failed block leaves the state at its start. :func:`simulate` is the one-block
run that returns a :class:`DynamicResult`. The equations, the outputs and their frames are those of
:mod:`roadload.mbs._dynamics`; the scheme and its iteration are :mod:`roadload.mbs._integrator`'s.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from roadload._io import interruptible
from roadload.errors import InputError, ModelError, SolverError
from roadload.mbs import _integrator as integrator
from roadload.mbs import _kernels as kernels
from roadload.mbs import _sparse_lu as sparse_lu
from roadload.mbs._dynamics import (
    DynamicResult,
    DynamicSystem,
    _drive_arrays,
    assemble,
    consistent_velocity,
    equilibrium,
    output_table,
)
from roadload.mbs._kinematics import degrees_of_freedom
from roadload.mbs._model import State
from roadload.mbs._rolling import (
    MEM_COL,
    MEMORY,
    STEP_COL,
    update_relaxation,
)

#: blocks of at most this many steps run without the interrupt's helper thread: the full car's pave
#: steps take about 0.5 ms, so such a block defers a signal ~10 ms (a step that iterates to its limit
#: with rebuilds, ~25 ms, would defer it half a second, still a fraction of one)
DIRECT_STEPS = 20


class TimeLoop:
    """The generalized-alpha time loop of a :class:`DynamicSystem`, run block by block.

    ``TimeLoop.start(...)`` finds the consistent start (as the one-block ``simulate`` does) and returns the
    loop with the outputs of step 0; each :meth:`advance` integrates the next block of steps from
    the carried state and returns that block's outputs. The state (positions, velocities, the
    pseudo-accelerations, the predictor's history, the iteration matrix's LU factors and the
    step counter that schedules its rebuilds) is carried whole, so any split into blocks gives
    the one-block ``simulate`` result bit for bit, and a caller can stop between blocks (an
    interrupt flag) with every finished block's outputs valid.

    Made by :meth:`start`; the constructor's arguments are its internals.

    Parameters
    ----------
    system : DynamicSystem
        The model being integrated.
    step : float
        Time step, s.
    t0 : float
        Time of step 0, s.
    names : tuple of str
        The output items, in the order of the loads' second axis.
    oint, oflt : numpy.ndarray
        The output table (integer and float parts) the kernel extracts the loads with.
    params : tuple
        The integrator's constants: step, alpha_m, alpha_f, beta, gamma, Newton tolerance, iteration
        limit, refresh interval of the iteration matrix, error limit.
    state : tuple of numpy.ndarray
        The carried state (``roadload.mbs._integrator.new_state``).
    memory : numpy.ndarray, optional
        The rolling tyres' transient slip memory, (u, du/dt, v, dv/dt) per tyre, m and m/s, shape
        ``(n_rolling_tyres, 4)`` (:meth:`tyre_memory`); default zeros.

    Attributes
    ----------
    steps_done : int
        Steps integrated so far (step 0 is the start).
    time : float
        Time of the last integrated step, s.
    """

    def __init__(self, system, step, t0, names, oint, oflt, params, state, memory=None):
        self.system, self.step, self.t0 = system, float(step), float(t0)
        self.names, self._oint, self._oflt = names, oint, oflt
        self._params, self._state = params, state
        # the compressed copy of the state's LU factors, carried with them (a rebuild in a block replaces
        # both): compressing 202 x 202 factors at every block's start cost more than the car's driver
        self._factors = sparse_lu.empty_factors(state[10].shape[0])
        if state[12][1]:
            sparse_lu.copy_factors(sparse_lu.compress(state[10]), self._factors)
        # a partial refresh's factors (roadload.mbs._integrator._refreshed) are computed into this room, in the
        # pivots of the last factorisation and the fill of the model's structure for them (the symbolic room)
        self._room = sparse_lu.empty_factors(state[10].shape[0])
        cm = system.model
        self._symbolic = sparse_lu.empty_symbolic(sparse_lu.model_pattern(system.tabs, cm.pint, cm.nb, cm.m))
        if state[12][1]:  # a carried tangent's stiffness part, which a partial refresh reuses, held to the structure
            sparse_lu.check_held(state[13], self._symbolic)
        self._refreshed = integrator.empty_refreshed(6 * cm.nb, cm.m)  # the partially refreshed matrix, in place
        # the loop's own memory, updated in place by every block that succeeds
        self._memory = np.zeros((len(system.rolling_tyres), MEMORY)) if memory is None else np.array(memory, float)
        # the kernel's arguments but a block's rows, in its order, made once: a driver's 10-step block spent
        # ~5 us building them (the loop's arrays and tuples are changed in place, never replaced)
        h, am, af, beta, gamma, tol, predicted, max_iter, refresh, max_error = params
        self._head = (*state, self._factors, self._room, self._symbolic, self._refreshed, cm.pint, cm.pflt, cm.m,
                      system.tabs)
        self._middle = (h, am, af, beta, gamma, tol, predicted, max_iter, refresh, oint, oflt)
        # the kernel's work room, carried from block to block (integrator.empty_scratch)
        self._tail = (max_error, *integrator.empty_scratch(cm.nb, cm.m, system.tabs[13].shape[0]))

    @classmethod
    def start(cls, system: DynamicSystem, step: float, drive=None, road=None, torque=None, *, t0: float = 0.0,
              frame: str = "global", outputs=None, rho_inf: float = 0.8, tol: float = 1e-8, max_iter: int = 25,
              refresh: int = 1000, state: State | None = None, equilibrate: bool = True, velocity=None,
              max_error: float = 0.0, tyre_memory=None,
              predicted: float = 0.0) -> tuple[TimeLoop, np.ndarray, np.ndarray]:
        """The consistent start at t0 and the outputs of step 0.

        The rolling tyres' transient slip memory starts at the steady state of the starting motion (a
        car at speed V with its wheels at V / R_e starts without a transient) unless ``tyre_memory``
        carries it on from another loop (:meth:`tyre_memory`: a block redone in finer steps, a
        restart); the consistent accelerations and step 0's outputs take the slips of that memory.

        Parameters
        ----------
        system : DynamicSystem
        step : float
            Time step, s.
        drive : (s, s', s'') arrays of at least 2 rows (steps 0 and 1) by n_drivers (SI): the
            start uses row 0 and the jerk estimate row 1.
        road : (z, z') arrays of at least 2 rows by n_tyres (m, m/s).
        torque : array of at least 2 rows by n_torques, optional
            The wheel torques' values (N m) at steps 0 and 1; default zero.
        t0, frame, outputs, rho_inf, tol, max_iter, refresh, state, equilibrate, velocity, max_error
            As for the one-block ``simulate``.
        tyre_memory : numpy.ndarray, optional
            The rolling tyres' deflections and their rates (u, du/dt, v, dv/dt), m and m/s, shape
            ``(n_rolling_tyres, 4)``, to start from (:meth:`tyre_memory`); default the steady state
            of the starting motion.
        predicted : float
            A step also ends on one more correction, not evaluated, when the force residual it would leave,
            predicted from the Newton iteration's contraction over its last two iterations, is below this many
            times ``tol``; 0 (the default) evaluates every step's last correction.

        Returns
        -------
        loop : TimeLoop
        loads : ndarray (1, items, 7)
            Step 0's outputs (fx fy fz mx my mz axial).
        monitor : ndarray (1, 4)
            Step 0's monitor row.
        """
        cm = system.model
        if not (step > 0 and np.isfinite(step)):
            raise InputError(f"step must be > 0 s, got {step}")
        if not 0.0 <= rho_inf <= 1.0:
            raise InputError(f"rho_inf must be in [0, 1], got {rho_inf}")
        report = degrees_of_freedom(cm)
        if report.redundant or report.redundant_drivers:
            raise ModelError(f"model '{cm.name}': redundant constraints {report.redundant} / drivers "
                             f"{report.redundant_drivers}: the multipliers would not be unique")
        s, sd, sdd = _drive_arrays(1, system.n_drivers, None if drive is None else [d[:2] for d in drive], "drive")
        road_z, road_v = _road_arrays(system, 1, None if road is None else [x[:2] for x in road],
                                      None if torque is None else np.asarray(torque, float)[:2])
        names, oint, oflt = output_table(system, frame, outputs)
        if equilibrate:
            state, _ = equilibrium(system, s[0], (road_z[0], road_v[0]), state)
        else:
            if state is None:
                raise InputError("equilibrate=False needs the starting state")
            state = assemble(cm, state, s[0])
        vel = consistent_velocity(system, state, sd[0], velocity)
        memory = _start_memory(system, state, vel, tyre_memory)
        rflt = system.tabs[14]  # the consistent start takes the tyres' slips of that memory, without a step
        rflt[:, STEP_COL] = -1.0
        rflt[:, MEM_COL:MEM_COL + MEMORY] = memory
        try:
            loop, out, monitor = cls._start_from(system, step, t0, state, vel, (s, sd, sdd), (road_z, road_v),
                                                 (names, oint, oflt), rho_inf, tol, predicted, max_iter,
                                                 refresh, max_error, memory)
        finally:
            rflt[:, STEP_COL] = 0.0
        return loop, out, monitor

    @classmethod
    def _start_from(cls, system, step, t0, state, vel, drive, road, table, rho_inf, tol, predicted, max_iter,
                    refresh, max_error, memory):
        """The consistent accelerations, step 0's outputs and the loop, from the assembled ``state`` and
        consistent ``vel`` (:meth:`start`)."""
        cm = system.model
        s, sd, sdd = drive
        road_z, road_v = road
        names, oint, oflt = table
        system.clear_surface_flag()
        acc, lam, ok = integrator.initial_accelerations(state.r, state.p, vel, cm.pint, cm.pflt, cm.m,
                                                        system.tabs, sdd[0], road_z[0], road_v[0])
        if system.off_surface() is not None:
            raise SolverError(f"model '{cm.name}': at t = {t0:.6g} s {system.off_surface()}")
        if not ok:
            raise SolverError(f"model '{cm.name}': singular mass/constraint matrix at t = {t0:.6g} s "
                              f"(a body without mass in a free direction, or a lock-up)")
        am, af, beta, gamma = integrator.alpha_parameters(rho_inf)
        # Arnold & Bruels (2007) sec. 4: start the pseudo-acceleration at q''(t0 + (am - af) h), the
        # jerk from the index-1 accelerations one step ahead on the Taylor-extrapolated state
        # (the tyres' slips there one step of the transient slip from the memory, as the loop will take them)
        r1, p1 = kernels.apply_increment(state.r, state.p, step * vel.reshape(-1) + 0.5 * step**2 * acc)
        rflt = system.tabs[14]
        rflt[:, STEP_COL] = step
        acc1, _, ok1 = integrator.initial_accelerations(r1, p1, vel + step * acc.reshape(cm.nb, 6), cm.pint,
                                                        cm.pflt, cm.m, system.tabs, sdd[1], road_z[1], road_v[1])
        rflt[:, STEP_COL] = -1.0
        a0 = acc + (am - af) * (acc1 - acc) if ok1 else acc.copy()
        out = np.zeros((1, len(names), 7))
        monitor = np.zeros((1, 4))
        integrator.first_outputs(state.r, state.p, vel, lam, cm.pint, cm.pflt, system.tabs, s[0], sd[0],
                                 road_z[0], road_v[0], oint, oflt, out[0], monitor[0])
        params = (float(step), am, af, beta, gamma, float(tol), float(predicted), int(max_iter), int(refresh),
                  float(max_error))
        loop = cls(system, step, t0, names, oint, oflt, params,
                   integrator.new_state(state.r, state.p, vel, acc, a0, lam), memory)
        return loop, out, monitor

    def tyre_memory(self) -> np.ndarray:
        """The rolling tyres' transient slip memory at the last integrated step: the deflections and
        their rates (u, du/dt, v, dv/dt) per tyre, m and m/s, shape ``(n_rolling_tyres, 4)`` (a copy;
        ``kappa = u / sigma_kappa``, ``tan(alpha) = v / sigma_alpha``).

        Returns
        -------
        numpy.ndarray
            u, du/dt, v, dv/dt per rolling tyre.
        """
        return self._memory.copy()

    @property
    def steps_done(self) -> int:
        return int(self._state[12][0])

    @property
    def time(self) -> float:
        return self.t0 + self.steps_done * self.step

    def current_state(self) -> tuple[State, np.ndarray]:
        """(positions, velocities (nb, 6)) at the last integrated step (copies)."""
        r, p, v = self._carried()
        return State(r.copy(), p.copy()), v.reshape(-1, 6).copy()

    def _carried(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The carried positions r (nb, 3), parameters p (nb, 4) and velocities (6 nb) at the last
        integrated step: the loop's own arrays, not copies (read them before the next block)."""
        return self._state[0], self._state[1], self._state[2]

    @property
    def newton_weights(self) -> tuple[float, float]:
        """(gamma', beta'): the weights of the damping and stiffness parts in the iteration matrix,
        ``h gamma (1 - alpha_f) / (1 - alpha_m)`` (s) and ``h^2 beta (1 - alpha_f) / (1 - alpha_m)`` (s^2)."""
        h, am, af, beta, gamma = self._params[:5]
        return h * gamma * (1 - af) / (1 - am), h * h * beta * (1 - af) / (1 - am)

    def carried_tangent(self, road_z: np.ndarray, road_v: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The iteration matrix by the full finite-difference tangent at the carried state (as a rebuild makes
        it, its rotation columns on the unturned frames), for inspecting the loop's matrices.

        Parameters
        ----------
        road_z, road_v : numpy.ndarray
            One input row (``system.n_inputs``,) of the road and torque values and their rates, m, m/s, N m.

        Returns
        -------
        matrix : numpy.ndarray
            (6 nb + m, 6 nb + m): [[M + gamma' C + beta' K, Phi_q^T], [Phi_q, 0]] with the constraint rows
            divided by beta'.
        mass : numpy.ndarray
            (6 nb, 6 nb): the mass matrix M at the carried state.
        jacobian : numpy.ndarray
            (m, 6 nb): Phi_q at the carried state.
        """
        system, cm = self.system, self.system.model
        r, p, v = self._carried()
        lam = self._state[5]
        mm = integrator.mass_matrix(kernels.body_frames(p), system.tabs[0], system.tabs[1])
        jac = kernels.constraint_jacobian(r, p, cm.pint, cm.pflt, cm.m)
        gp, bp = self.newton_weights
        matrix = integrator._tangent(r, p, v.reshape(-1, 6), lam, mm, jac, np.zeros(v.size), cm.pint, cm.pflt, cm.m,
                                     system.tabs, road_z, road_v, gp, bp)
        return matrix, mm, jac

    def advance(self, drive=None, road=None, torque=None, *, out: np.ndarray | None = None,
                monitor: np.ndarray | None = None, keep=None) -> tuple[np.ndarray, np.ndarray]:
        """Integrate the next block of steps from the carried state.

        Parameters
        ----------
        drive : (s, s') arrays (n, n_drivers): the drivers' values and rates at the block's steps
            ``steps_done + 1 .. steps_done + n`` (SI; s enters the loop, s' only the velocity
            residual of the monitor).
        road : (z, z') arrays (n, n_tyres): road height and rate under each tyre, m and m/s.
        torque : array (n, n_torques), optional
            The wheel torques' values at the block's steps, N m; default zero.
        out, monitor : optional preallocated (n, items, 7) and (n, 4) arrays to write into.
        keep : optional (states (n, nb, 13), accelerations (n, 6 nb), multipliers (n, m)) to fill.

        Returns
        -------
        loads : ndarray (n, items, 7)
            fx fy fz mx my mz axial of every output item at every step of the block.
        monitor : ndarray (n, 4)
            ``max |Phi|``, ``max |Phi_q v - nu|``, Newton iterations, local error estimate per step.

        Raises
        ------
        SolverError
            As the one-block ``simulate``; the loop's state is then the one at the block's start.
        """
        system = self.system
        cm = system.model
        if drive is not None:
            n = np.asarray(drive[0]).shape[0]
        elif road is not None:
            n = np.asarray(road[0]).shape[0]
        else:
            n = None if torque is None else np.asarray(torque).shape[0]
        if not n:
            raise InputError("advance needs a block of at least one step (drive, road or torque arrays)")
        s, sd = _drive_arrays(n - 1, system.n_drivers, None if drive is None else (drive[0], drive[1]), "drive")[:2]
        road_z, road_v = _road_arrays(system, n - 1, road, torque)
        out = np.zeros((n, len(self.names), 7)) if out is None else out
        monitor = np.zeros((n, 4)) if monitor is None else monitor
        if keep is None:
            keep = (np.zeros((0, cm.nb, 13)), np.zeros((0, 6 * cm.nb)), np.zeros((0, cm.m)))
        self._advance_rows(s, sd, road_z, road_v, out, monitor, keep)
        return out, monitor

    def _advance_rows(self, s, sd, road_z, road_v, out, monitor, keep) -> None:
        """:meth:`advance` on the kernel's own input rows, built and checked by the caller: the drivers'
        values and rates (n, max(1, n_drivers)), the road and torque rows (n, ``system.n_inputs``: the
        vertical tyres' z and z' (at least one column), then the wheel torques, their rates unused),
        C-contiguous float64 and finite (:func:`input_rows` lays them out for a whole run, and row
        slices of them are such views); ``out`` (n, items, 7), ``monitor`` (n, 4) and ``keep`` as for
        :meth:`advance`. A caller that advances in many short blocks (the car's driver at 100 Hz)
        skips the per-block checks and array building this way; the integration is the same.

        Raises
        ------
        SolverError
            As :meth:`advance`; the loop's state is then the one at the block's start.
        """
        system = self.system
        h = self._params[0]
        system.clear_surface_flag()
        rflt = system.tabs[14]  # the tyres' transient slip: this loop's step and memory, for this block
        _open_block(rflt, h, self._memory)
        args = (*self._head, s, sd, road_z, road_v, *self._middle, out, monitor, *keep, *self._tail)
        status = -1
        try:
            # a signal stops the run within 50 ms (roadload._io._interrupt); a block of at most
            # DIRECT_STEPS steps (a driver's update interval) ends sooner than that and runs directly (as
            # interruptible(..., direct=True) would, without its call)
            if s.shape[0] <= DIRECT_STEPS:
                status, k, row = integrator.advance(*args)
            else:
                status, k, row = interruptible(integrator.advance, *args)
        finally:
            # outside a block the tables give the steady-state slips; a failed block leaves the memory at the
            # block's start
            _close_block(rflt, self._memory, status == integrator.OK)
        if status != integrator.OK:
            raise SolverError(_failure(system, status, k, row, self.t0 + k * h, h))


@njit(cache=True)
def _open_block(rflt, step, memory):
    """The rolling tyres' tables ``rflt`` (roadload.mbs._rolling's layout) for a block of this loop: its step (s)
    and its transient slip memory (n_rolling_tyres, 4) in their columns (a few numpy slice assignments cost more
    than the driver's other work between two blocks)."""
    for k in range(rflt.shape[0]):
        rflt[k, STEP_COL] = step
        for c in range(MEMORY):
            rflt[k, MEM_COL + c] = memory[k, c]


@njit(cache=True)
def _close_block(rflt, memory, keep):
    """After a block: the tables' step back to 0 (the steady-state slips) and, when ``keep`` (the block
    succeeded), the memory the block moved to copied into ``memory`` (the loop's own array) in place."""
    for k in range(rflt.shape[0]):
        rflt[k, STEP_COL] = 0.0
        if keep:
            for c in range(MEMORY):
                memory[k, c] = rflt[k, MEM_COL + c]


def input_rows(system: DynamicSystem, n_steps: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Zeroed input rows of ``n_steps`` steps in the layout :meth:`TimeLoop._advance_rows` takes: the drivers'
    values and rates (n_steps, max(1, n_drivers)), the road and torque rows z and z' (n_steps,
    ``system.n_inputs``; the wheel torques are z's last ``len(system.torques)`` columns, N m). A row slice
    of each is a block's input.

    Parameters
    ----------
    system : DynamicSystem
        The model the rows are for.
    n_steps : int
        Steps (rows).

    Returns
    -------
    tuple of numpy.ndarray
        s (m or rad), s' (m/s or rad/s), z (m; torques N m), z' (m/s).
    """
    drivers = max(1, system.n_drivers)
    return (np.zeros((n_steps, drivers)), np.zeros((n_steps, drivers)), np.zeros((n_steps, system.n_inputs)),
            np.zeros((n_steps, system.n_inputs)))


def _start_memory(system: DynamicSystem, state: State, vel: np.ndarray, given=None) -> np.ndarray:
    """The rolling tyres' transient slip memory at the start: ``given`` (checked), or the deflections
    of the steady-state slips of the starting motion (u = sigma_kappa kappa, v = sigma_alpha tan(alpha),
    their rates zero)."""
    nk = len(system.rolling_tyres)
    if given is not None:
        arr = np.asarray(given, dtype=float)
        if arr.shape != (nk, MEMORY) or not np.all(np.isfinite(arr)):
            raise InputError(f"tyre_memory: expected ({nk}, {MEMORY}) finite values u, du/dt, v, dv/dt (m, m/s), "
                             f"one row per rolling tyre, got shape {arr.shape}")
        return arr.copy()
    if nk == 0:
        return np.zeros((0, MEMORY))
    tabs = system.tabs
    rflt = tabs[14]
    rflt[:, STEP_COL] = 0.0
    update_relaxation(state.r, np.ascontiguousarray(vel, dtype=float).reshape(-1, 6),
                      kernels.body_frames(state.p), tabs[13], rflt, tabs[15], tabs[16].copy(), tabs[17])
    return rflt[:, MEM_COL:MEM_COL + MEMORY].copy()


def _road_arrays(system: DynamicSystem, n_steps: int, road, torque=None):
    """The kernels' per-step input rows (z, z'): the vertical tyres' road (at least one column),
    then the wheel torques (N m; their rates are not used)."""
    road = _tyre_road(system, n_steps, road)
    values = _torque_values(system, n_steps, torque)
    if values is None:
        return road
    z = np.ascontiguousarray(np.concatenate([road[0], values], axis=1))
    v = np.ascontiguousarray(np.concatenate([road[1], np.zeros_like(values)], axis=1))
    return z, v


def _tyre_road(system: DynamicSystem, n_steps: int, road):
    """The vertical tyres' road (z, z'), (n_steps + 1, max(1, n_tyres)) each."""
    nt = max(1, len(system.tyres))
    if road is None:
        if system.tyres:
            raise InputError("the model has tyres: give road = (z, z') arrays")
        zeros = np.zeros((n_steps + 1, nt))
        return zeros, zeros
    return tuple(np.ascontiguousarray(np.asarray(x, float).reshape(n_steps + 1, nt)) for x in road)


def _torque_values(system: DynamicSystem, n_steps: int, torque) -> np.ndarray | None:
    """The wheel torques' values (n_steps + 1, n_torques), N m (zero when not given); None without torques."""
    nq = len(system.torques)
    if not nq:
        if torque is not None and np.asarray(torque).size:
            raise InputError("torque given, but the system has no wheel torques (DynamicSystem.build(torques=...))")
        return None
    if torque is None:
        return np.zeros((n_steps + 1, nq))
    arr = np.asarray(torque, dtype=float)
    if arr.ndim == 1 and nq == 1:
        arr = arr.reshape(-1, 1)
    if arr.shape != (n_steps + 1, nq) or not np.all(np.isfinite(arr)):
        names = ", ".join(t.name for t in system.torques)
        raise InputError(f"torque: expected ({n_steps + 1}, {nq}) finite values (N m, columns {names}), "
                         f"got shape {arr.shape}")
    return arr


def simulate(system: DynamicSystem, step: float, n_steps: int, drive=None, road=None, torque=None, *,
             t0: float = 0.0, frame: str = "global", outputs=None, rho_inf: float = 0.8,
             tol: float = 1e-8, max_iter: int = 25, refresh: int = 1000, keep_states: bool = False,
             state: State | None = None, equilibrate: bool = True, velocity=None,
             max_error: float = 0.0) -> DynamicResult:
    """Integrate ``n_steps`` steps of size ``step`` (s) from the static equilibrium at t0.

    One :class:`TimeLoop` advanced in one block.

    Parameters
    ----------
    drive : (s, s', s'') arrays of shape (n_steps + 1, n_drivers), the drivers' values at the
        step times (SI). Only s enters the time loop; s' and s'' make the initial state consistent.
    road : (z, z') arrays (n_steps + 1, n_tyres): road height under each tyre and its rate.
    torque : array (n_steps + 1, n_torques), optional: the wheel torques' values, N m (default 0).
    state, equilibrate, velocity : the start. By default the static equilibrium at the first
        drive value (``state`` only a first guess). With ``equilibrate=False`` the run starts
        from ``state`` (assembled onto the constraints) with ``velocity`` (nb, 6) projected onto
        Phi_q v = nu in the kinetic-energy norm (free-vibration tests).
    max_error : optional error control: stop (SolverError, "step too large") when the local
        error estimate of a step (Zienkiewicz & Xie 1991, m or rad) exceeds it; 0 = off. The
        estimate of every step is in ``monitor[:, 3]`` either way.
    rho_inf : spectral radius at infinite frequency, 0 (most damping) .. 1 (none: energy-
        conserving for linear systems, the trapezoidal rule).
    tol : Newton tolerance on the force residual relative to the largest force (1e-8: ~1e-4 N on
        a corner's ~10 kN, far below any load of interest; the position residual is held below
        1e-10 m or rad regardless).
    refresh : the iteration matrix's age (steps) at which it is rebuilt (also rebuilt at a quarter of
        that age after a step that needed more than one correction, and after a step that needed
        more than 5).

    Raises
    ------
    SolverError
        Newton failed, the iteration matrix is singular (lock-up) or a value is not finite; the
        message gives the time and the joint, driver or body where the residual is largest.
    """
    cm = system.model
    if not (step > 0 and np.isfinite(step)) or n_steps < 1:
        raise InputError(f"step must be > 0 s and n_steps >= 1, got {step}, {n_steps}")
    s, sd, sdd = _drive_arrays(n_steps, system.n_drivers, drive, "drive")
    road_z, road_v = _tyre_road(system, n_steps, road)
    torque = _torque_values(system, n_steps, torque)
    loop, first, first_monitor = TimeLoop.start(
        system, step, (s, sd, sdd), (road_z, road_v), torque, t0=t0, frame=frame, outputs=outputs, rho_inf=rho_inf,
        tol=tol, max_iter=max_iter, refresh=refresh, state=state, equilibrate=equilibrate, velocity=velocity,
        max_error=max_error)
    out = np.zeros((n_steps + 1, len(loop.names), 7))
    monitor = np.zeros((n_steps + 1, 4))
    out[0], monitor[0] = first[0], first_monitor[0]
    rows = n_steps + 1 if keep_states else 0
    keep_q = np.zeros((rows, cm.nb, 13))
    keep_acc = np.zeros((rows, 6 * cm.nb))
    keep_lam = np.zeros((rows, cm.m))
    if keep_states:
        start, vel = loop.current_state()
        keep_q[0, :, 0:3], keep_q[0, :, 3:7], keep_q[0, :, 7:13] = start.r, start.p, vel
        keep_acc[0], keep_lam[0] = loop._state[4], loop._state[5]
        keep = (keep_q[1:], keep_acc[1:], keep_lam[1:])
    else:
        keep = (keep_q, keep_acc, keep_lam)
    loop.advance((s[1:], sd[1:]), (road_z[1:], road_v[1:]), None if torque is None else torque[1:], out=out[1:],
                 monitor=monitor[1:], keep=keep)
    time = t0 + step * np.arange(n_steps + 1)
    return DynamicResult(system, time, loop.names, out, monitor, frame,
                         keep_q if keep_states else None, keep_acc if keep_states else None,
                         keep_lam if keep_states else None)


def _failure(system: DynamicSystem, status: int, k: int, row: int, time: float, step: float) -> str:
    cm = system.model
    n = 6 * cm.nb
    if row < n:
        where = f"body '{cm.body_names[row // 6]}' ({('fx fy fz mx my mz'.split())[row % 6]} balance)"
    else:
        element, equation = cm.rows[row - n]
        where = f"'{element}' (constraint equation '{equation}')"
    why = {integrator.SINGULAR: "the iteration matrix is singular (lock-up or a singular position)",
           integrator.NO_CONVERGENCE: "Newton did not converge (step too large for the forces, or a "
                                      "position out of reach)",
           integrator.NOT_FINITE: "a value became non-finite (divergence)",
           integrator.STEP_TOO_LARGE: "step too large: the local error estimate exceeds max_error"}[status]
    off = system.off_surface()
    if off is not None:
        return f"model '{cm.name}': dynamic solution stopped at t = {time:.6g} s (step {k}): {off}"
    return (f"model '{cm.name}': dynamic solution failed at t = {time:.6g} s (step {k}, h = {step:.3g} s): "
            f"{why}; largest residual at {where}")
