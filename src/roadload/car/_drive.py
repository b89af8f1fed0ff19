"""Driving the full car over a road: ``simulate(vehicle, surface, duration, step, speed=, steer=)``.

The run (the engine's generalized-alpha :class:`roadload.mbs.TimeLoop`, SuspensionLoadsMethod eq. 1):

1. the system: the car's model, its rolling Magic Formula tyres on the road surface and the wheel
   torques (:meth:`roadload.mbs.DynamicSystem.build`);
2. the start: the static equilibrium on the road (the rolling tyres' vertical contact; the free
   x, y, yaw and spins stay where the design puts them), every body moving forward at the profile's
   first speed and each wheel spinning at that speed over its effective radius, projected onto the
   constraints (``Phi_q v = nu``);
3. the time loop in blocks of one controller period (``control_rate``, 100 Hz by default,
   :mod:`roadload.car._control`): at each block's start the driver reads the chassis' forward speed
   and yaw rate (a lane keeper also the rear axle's middle and the heading), the speed controller gives
   the wheel torques (held over the block) and the steering the road-wheel angle, turned into rack travel
   by the front corners' steering ratio and moved there over the block on a cubic whose rate starts at the
   previous block's end rate and ends at the block's mean slope (:func:`_rack_block`; a rack step would
   be a velocity jump of the constrained rack, and so would a linear ramp's change of slope at each update:
   an impulse in the steering's reactions that the integrator leaves as an oscillation at the step's
   Nyquist frequency in the tie rods and ball joints, kilonewtons on pave under a lane keeper); the run's
   input rows (rack, its rate, the torques) are laid out once and each block is written into its rows and
   advanced on their slices (``TimeLoop._advance_rows``: the public ``advance`` less its per-block checks
   and array building, ~0.3 ms a block of Python in 10-step blocks);
4. the outputs (:mod:`roadload.car._drive_output`): load histories of every joint, bushing and
   element (``<corner>.<element>``, ``front_arb.bar``, ``rack_housing``, the tyres), chassis
   accelerations at the named points, the wheel-centre motion of each corner relative to the chassis
   (what :func:`roadload.suspension.simulate` takes), the tyres' forces and slips, the car's motion.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from roadload.car._control import LaneKeeper, SpeedController, SpeedProfile
from roadload.car._coverage import check_coverage
from roadload.car._drive_output import VehicleResult, vehicle_result
from roadload.errors import InputError, SolverError

#: outputs of the engine that are the steering's, not a corner's
CAR_LEVEL = ("rack_housing", "steer")
#: the car's Newton tolerance on the force residual, relative to the largest force. [HairerWanner1996] (sec. IV.8)
#: stop the Newton iteration at kappa = 0.1 to 0.01 of the step's error: on the Belgian block at 30 km/h and
#: 1 kHz the step's own error (the 1 ms run against a 0.5 ms one, over 1 s) is 0.04 % to 30 % of an item's peak,
#: and 1e-8 leaves every item within 1e-5 of its peak of a run at 1e-10 with a fresh matrix every step, 6e-4 of
#: that item's step error (tests/test_mbs_tangent.py). Looser is not better, though the pave's step error would
#: allow it: 1e-6 takes 2.56 corrections a step against 3.25 (9 % less time) and stays within 1.4 % of each
#: item's step error there, but it leaves an alternation at the step rate in the loads the multipliers carry
#: wherever the road is smooth: on a 20 mm bump at 10 m/s the tie rod's load 3e-3 of its peak off (0.75 N)
#: after the bump, 2e-4 at 1e-7, 4e-6 at 1e-8: each step stops short at the tolerance, and the quadratic
#: predictor (3, -3, 1) carries an alternating error into the next step 7 times over (with a linear one, 3 times:
#: 1e-3 at 1e-6, for 18 % more corrections at 1e-8 on that drive).
NEWTON_TOL = 1e-8
#: the car's predicted Newton test: a step also ends on one more correction, not evaluated, once the force
#: residual that correction would leave, predicted from the iteration's contraction (roadload.mbs._integrator), is
#: below this many times the tolerance. It saves most of the evaluation that would only confirm the test: on the
#: Belgian block at 30 km/h 3.38 evaluations a step against 4.25 (5-7 % less time: the Jacobian and the tyres'
#: contact are made again at the accepted state, for its outputs); the Newton error becomes 2.0e-3 of the
#: step's own error at most (6.4e-4 without; the bound is 1e-2: tests/test_mbs_tangent.py), and 3.9e-5 of a peak
#: where it was 1.0e-5. On a smooth road the steps end on the evaluated test after one correction, as before (a
#: 20 mm bump at 10 m/s: the tie rod 3.8e-6 of its peak from a tight run after the bump, 3.9e-6 without).
#: 1 (the predicted residual below the tolerance itself) saved half as much: 3.53 evaluations a step; 100 and
#: 1000 no more than 10 (2.86 against 2.87 corrections a step over 1 s), with the Newton error 2.7e-3 and 4.6e-3
#: of the step's.
NEWTON_PREDICTED = 10.0
#: the car's rebuild age (steps): the iteration matrix is rebuilt when it is this old, and at a quarter of it after
#: a step of more than one correction (besides the rebuilds after a step of more than 5 iterations and from a
#: step's 7th). Between rebuilds the partial refresh keeps its mass matrix and constraint blocks current, and the
#: stiffness part ages slowly: on the Belgian block at 30 km/h a rebuild every 250 steps (1000) against every
#: 1000 (4000) left the corrections the same, 3.25 a step over 3 s (13 against 3 rebuilds) and 3.45 against
#: 3.42 over 10 s (43 against 12 rebuilds, 7.15x against 7.78x real time); 8000 gave 3.42 with 7 rebuilds.
REFRESH_AGE = 4000


def steering_ratio(vehicle, delta: float = 0.002) -> float:
    """Rack travel per radian of mean front road-wheel angle (m/rad), at the design position.

    From the front corner's K&C curves (:func:`roadload.suspension.kinematics`): the toe of the left and
    right wheels at rack travels of +-``delta``; a left wheel's toe-in is a right steer, a right wheel's a
    left one, so the road-wheel angle (positive to the left) is ``(toe_right - toe_left) / 2``.

    Parameters
    ----------
    vehicle : roadload.car.Vehicle
        The built car.
    delta : float
        Rack travel of the central difference, m.

    Returns
    -------
    float
        m of rack travel (+y) per rad of road-wheel angle (+ left).
    """
    from roadload import suspension

    susp = vehicle.spec.corners["front"]
    rack = np.array([-delta, delta])
    toe = {side: suspension.kinematics(susp, np.zeros(2), rack=rack, side=side)["toe"].to_numpy()
           for side in ("left", "right")}
    angle = 0.5 * (toe["right"] - toe["left"])
    slope = (angle[1] - angle[0]) / (2.0 * delta)
    if not np.isfinite(slope) or abs(slope) < 1e-6:
        raise InputError(f"vehicle '{vehicle.spec.name}': the front corners do not steer with the rack")
    return float(1.0 / slope)


def simulate(vehicle, surface, duration: float, step: float = 1e-3, *, speed=None, steer=None,
             control_rate: float = 100.0, frame: str = "chassis", outputs=None, rho_inf: float = 0.8,
             tol: float = NEWTON_TOL, predicted: float = NEWTON_PREDICTED, refresh: int = REFRESH_AGE,
             speed_gains: tuple[float, float] = (2.0, 1.0),
             progress=None) -> VehicleResult:
    """Drive the car over ``surface`` for ``duration`` seconds: load histories at every part.

    Parameters
    ----------
    vehicle : roadload.car.Vehicle
        The built car (:func:`roadload.car.build_vehicle`); its front wheels stand at x = 0 at the start,
        the car drives towards +x.
    surface : roadload.car.RoadGrid or roadload.mbs.RoadSurface
        The road (:func:`roadload.car.belgian_block_surface` and the other surfaces); it must cover the
        wheels' paths over the whole run (checked before the run where the path is planned, else as it drives).
    duration : float
        Simulated time, s.
    step : float
        Integration step, s (1 ms: 1 kHz).
    speed : float, SpeedProfile or SpeedController
        The target speed, m/s (a constant), a profile (a braking event) or a configured controller.
    steer : StepSteer, SineSteer, ConstantRadius, LaneKeeper or None
        The steering input (road-wheel angle); None drives straight with the rack held at 0 (hands off the
        wheel: on a rough road the car drifts); :class:`roadload.car.LaneKeeper` follows a lane (measuring
        the rear axle's middle and the heading).
    control_rate : float
        Rate of the driver's controllers, Hz (a block of ``1 / (control_rate step)`` steps each).
    frame : {'chassis', 'global'}
        Axes of the load histories: the chassis' (the frame of a corner on a fixed ground) or global.
    outputs : sequence of str, optional
        The engine outputs to report (default all).
    rho_inf : float
        Spectral radius of the integrator at infinite frequency.
    tol : float
        Newton tolerance on the force residual relative to the largest force (1e-8: the Newton error is
        2e-3 of the 1 kHz step's own error on the Belgian block with the default ``predicted``, 6e-4 without;
        looser leaves the multipliers' loads alternating at the step rate on smooth stretches).
    predicted : float
        A step also ends on one more correction, not evaluated, when the force residual it would leave, predicted
        from the iteration's contraction, is below this many times ``tol`` (10: one evaluation in five saved on
        the Belgian block, 5-7 % of the time; 0 evaluates every step's last correction).
    refresh : int
        Age (steps) at which the iteration matrix is rebuilt (also at a quarter of it after a step that needed
        more than one Newton correction); 4000: between rebuilds its mass matrix and constraint blocks are
        refreshed, and its stiffness part ages slowly.
    speed_gains : (float, float)
        ``(kp, ki)`` of the speed controller made from ``speed`` (1/s, 1/s^2).
    progress : callable, optional
        ``progress(fraction)`` told after every block.

    Returns
    -------
    VehicleResult
        Loads, accelerations at the named points, wheel-centre motions, tyres and the car's motion.

    Raises
    ------
    InputError
        A bad duration, step, speed or frame; a road that does not cover the run's planned path (straight,
        or the circle of a constant radius; a step or sine steer only up to its start), or that a tyre left
        while driving (the tyre, the time, its contact's x and y).
    SolverError
        The integration failed (time, element).
    """
    from roadload import mbs
    from roadload.mbs._timeloop import TimeLoop, input_rows

    duration = _positive(duration, "duration", "s")
    step = _positive(step, "step", "s")
    if frame not in ("chassis", "global"):
        raise InputError(f"frame '{frame}' unknown; accepted: chassis, global")
    if not vehicle.rolling_tyres or not vehicle.torques:
        raise InputError(f"vehicle '{vehicle.spec.name}' has no rolling tyres or wheel torques: build it with "
                         f"roadload.car.build_vehicle from a vehicle file with [tyres]")
    road = surface.surface() if hasattr(surface, "surface") else surface
    if not isinstance(road, mbs.RoadSurface):
        raise InputError(f"surface must be a roadload.car.RoadGrid or roadload.mbs.RoadSurface; got "
                         f"{type(surface).__name__}")
    controller = _speed_controller(vehicle, speed, control_rate, speed_gains)
    check_coverage(vehicle, road, controller.profile, duration, steer)  # the planned path; the rest as it drives
    system = vehicle.dynamic_system(road)
    cm = system.model
    n_steps = int(round(duration / step))
    per_block = max(1, int(round(1.0 / (control_rate * step))))
    rack_gain = steering_ratio(vehicle) if steer is not None else 0.0
    torque_sign = [float(np.sign(np.asarray(t.axis, float)[1]) or 1.0) for t in system.torques]
    torque_corner = [t.name.split(".")[0] for t in system.torques]
    chassis = cm.index(vehicle.chassis)

    v0 = controller.profile.speed(0.0)
    statics = start_on_road(vehicle, road)
    zeros = np.zeros((2, system.n_drivers))
    # the time loop's options, the run's and a block's redone in finer steps alike
    options = dict(frame="global", outputs=outputs, rho_inf=rho_inf, tol=tol, predicted=predicted, refresh=refresh)
    loop, first, first_monitor = TimeLoop.start(
        system, step, (zeros, zeros, zeros), None, np.zeros((2, len(system.torques))), state=statics.state,
        equilibrate=False, velocity=_rolling_velocity(vehicle, cm, v0, statics.wheel_loads), **options)
    loads = np.empty((n_steps + 1, len(loop.names), 7))
    monitor = np.empty((n_steps + 1, 4))
    states = np.empty((n_steps + 1, cm.nb, 13))
    accelerations = np.empty((n_steps + 1, 6 * cm.nb))
    multipliers = np.empty((per_block, cm.m))  # the kernel's scratch: the run does not report them
    commands = np.zeros((n_steps + 1, 4))  # target speed, total torque, road-wheel angle, rack
    loads[0], monitor[0] = first[0], first_monitor[0]
    start, vel = loop.current_state()
    states[0, :, 0:3], states[0, :, 3:7], states[0, :, 7:13] = start.r, start.p, vel
    accelerations[0] = loop._state[4]
    # the whole run's input rows (row j: step j + 1), written block by block; a block advances on their row
    # slices (views), so the loop's checks and array building are done once here, not at every block
    drive, drive_rate, road_z, road_v = input_rows(system, n_steps)
    torques = road_z[:, system.n_inputs - len(system.torques):]
    rack = rack_rate = 0.0
    driver = []  # each block's target speed, total torque and road-wheel angle, held over its steps
    axle = _rear_axle(vehicle, start.r[chassis], start.p[chassis]) if isinstance(steer, LaneKeeper) else None
    # each block's first step, steps and row views of the input rows and the outputs, made before the run: made
    # between two blocks they cost ~3 times as much (the kernel's block has left the caches cold). Lists of views
    # (which the garbage collector does not track: a list of 300 blocks' tuples set off a full collection)
    starts = range(0, n_steps, per_block)
    lengths = [min(per_block, n_steps - done) for done in starts]
    block_inputs = [[rows[done:done + n] for done, n in zip(starts, lengths)]
                    for rows in (torques, drive, drive_rate, road_z, road_v)]
    block_outputs = [[rows[done + 1:done + n + 1] for done, n in zip(starts, lengths)]
                     for rows in (loads, monitor, states, accelerations)]
    for done, n, torque, s, sd, z, z_rate, block_loads, block_monitor, block_states, block_acc in zip(
            starts, lengths, *block_inputs, *block_outputs):
        keep = (block_states, block_acc, multipliers[:n])
        t = done * step
        r, p, v = loop._carried()
        forward, yaw_rate = _chassis_speed(p[chassis], v[6 * chassis:6 * chassis + 6])
        total = controller.update(t, forward)
        by_corner = controller.corner_torques(total)
        torque[:] = [sign * by_corner[c] for sign, c in zip(torque_sign, torque_corner)]
        if axle is not None:  # the lane keeper: the rear axle's middle and the heading
            angle = steer.update(t, forward, yaw_rate, *_axle_pose(r[chassis], p[chassis], axle))
        else:
            angle = steer.update(t, forward, yaw_rate) if steer is not None else 0.0
        if not (math.isfinite(total) and math.isfinite(angle)):
            raise InputError(f"the driver's output at t = {t:.6g} s is not finite: wheel torque {total} N m, "
                             f"road-wheel angle {angle} rad")
        target_rack = angle * rack_gain
        if steer is not None:  # else the rack stays at 0 (the rows' zeros)
            travel, travel_rate = _rack_block(rack, rack_rate, target_rack, n, step)
            s.T[:] = travel  # every driver column (the rack)
            sd.T[:] = travel_rate
        try:
            loop._advance_rows(s, sd, z, z_rate, block_loads, block_monitor, keep)
        except SolverError as failure:  # a landing or a kerb face within the block: that block in finer steps
            if system.off_surface() is not None:  # finer steps would leave the road the same way
                raise InputError(f"{failure}: the road does not hold the car's path; lengthen or widen the road, "
                                 f"or drive a shorter duration") from None
            loop = _finer_block(loop, failure, (rack, s, sd), torque, (block_loads, block_monitor, keep), t, options)
        driver.append((controller.profile.speed(t), total, angle))
        rack, rack_rate = target_rack, sd[-1, 0]
        if progress is not None:
            progress((done + n) / n_steps)
    counts = np.full(len(driver), per_block)
    counts[-1] = n_steps - per_block * (len(driver) - 1)
    commands[1:, :3] = np.repeat(np.array(driver, dtype=float), counts, axis=0)
    commands[1:, 3] = drive[:, 0]
    commands[0] = (v0, 0.0, 0.0, 0.0)
    return vehicle_result(vehicle, system, loop.names, loads, monitor, states, accelerations, commands, step,
                          frame, rack_gain)


def _rack_block(start: float, start_rate: float, target: float, n: int, step: float):
    """The rack's travel and rate at the ``n`` steps of a block: the cubic Hermite from (``start``,
    ``start_rate``) to (``target``, the block's mean slope), so the rack's rate is continuous from block to
    block (its acceleration jumps, finite); with ``start_rate`` equal to the slope it is the linear ramp.

    Parameters
    ----------
    start : float
        Rack travel at the block's start, m.
    start_rate : float
        Rack rate at the block's start (the previous block's end), m/s.
    target : float
        Rack travel at the block's end, m.
    n : int
        Steps in the block.
    step : float
        Integration step, s.

    Returns
    -------
    tuple of list of float
        Travel (m) and rate (m/s) at the steps 1..n of the block.
    """
    span = n * step
    slope = (target - start) / span
    # Python floats over the cached basis: the same IEEE products and sums, in the same order, as numpy's
    # arrays of the basis would give (bit for bit), without a dozen array operations of 10 elements a block
    basis = _hermite(n, step)
    travel = [a * start + b * start_rate + c * target + d * slope for a, b, c, d in zip(*basis[:4])]
    rate = [a * start / span + b * start_rate + c * target / span + d * slope for a, b, c, d in zip(*basis[4:])]
    return travel, rate


@functools.lru_cache(maxsize=8)
def _hermite(n: int, step: float) -> tuple[tuple[float, ...], ...]:
    """The cubic Hermite basis of :func:`_rack_block` at the steps 1..n of a block of ``n`` steps of ``step``
    (s), tau = 1/n .. 1: the travel's h00, h10 span, h01, h11 span and the rate's 6 tau^2 - 6 tau,
    3 tau^2 - 4 tau + 1, 6 tau - 6 tau^2, 3 tau^2 - 2 tau; each a tuple of n floats. The same for every block
    of a run, so made once (by the numpy expressions each block evaluated before)."""
    span = n * step
    tau = np.arange(1, n + 1) / n
    basis = ((2 * tau**3 - 3 * tau**2 + 1), (tau**3 - 2 * tau**2 + tau) * span, (3 * tau**2 - 2 * tau**3),
             (tau**3 - tau**2) * span, (6 * tau**2 - 6 * tau), (3 * tau**2 - 4 * tau + 1), (6 * tau - 6 * tau**2),
             (3 * tau**2 - 2 * tau))
    return tuple(tuple(b.tolist()) for b in basis)


#: sub-steps per step of a block the time loop failed on
FINER = 5


def _finer_block(loop, failure, rack, torque, into, t: float, options: dict):
    """The block the loop could not integrate, in ``FINER`` steps per step from its start; then a new loop
    at the run's step from the block's end (the outputs at the run's steps are the fine loop's every
    ``FINER``-th). The generalized-alpha history restarts twice (consistent accelerations from the state):
    each restart sets off a numerical transient of a few steps (about 2e-3 of the corner's largest load,
    tests/test_car_drive.py), where a landing wheel or a kerb face was anyway.

    Parameters
    ----------
    loop : roadload.mbs.TimeLoop
        The run's loop, at the block's start (a failed advance leaves it there).
    failure : SolverError
        What the loop reported.
    rack : tuple
        (rack at the block's start, rack per step (n, drivers), rack rate per step (n, drivers)), m, m/s.
    torque : numpy.ndarray
        Wheel torques per step, (n, torques), N m.
    into : tuple
        (loads, monitor, (states, accelerations, multipliers)) of the block's steps, filled here.
    t : float
        Time of the block's start, s.
    options : dict
        The loop's frame, outputs, rho_inf, tol, predicted and refresh (TimeLoop.start's keywords).

    Returns
    -------
    roadload.mbs.TimeLoop
        A loop at the run's step, at the block's end.
    """
    from roadload.mbs._timeloop import TimeLoop

    system, step = loop.system, loop.step
    rack0, s, sd = rack
    n = s.shape[0]
    fine = step / FINER
    state, vel = loop.current_state()
    t_fine = np.arange(1, n * FINER + 1) / FINER
    s_fine = np.column_stack([np.interp(t_fine, np.arange(n + 1), np.concatenate([[rack0], s[:, j]]))
                              for j in range(s.shape[1])])
    sd_fine = np.repeat(sd, FINER, axis=0)
    torque_fine = np.repeat(torque, FINER, axis=0)
    first = np.vstack([[np.full(s.shape[1], rack0)], s_fine[:1]])
    try:
        fine_loop, _, _ = TimeLoop.start(system, fine, (first, np.vstack([sd_fine[:1]] * 2), np.zeros_like(first)),
                                         None, torque_fine[:2], t0=t, state=state, equilibrate=False, velocity=vel,
                                         tyre_memory=loop.tyre_memory(), **options)
        keep = (np.empty((n * FINER, system.model.nb, 13)), np.empty((n * FINER, 6 * system.model.nb)),
                np.empty((n * FINER, system.model.m)))
        out, monitor = fine_loop.advance((s_fine, sd_fine), None, torque_fine, keep=keep)
    except SolverError as again:
        raise SolverError(f"{failure}; and in steps of {fine:.3g} s: {again}") from None
    loads, monitor_rows, (states, accelerations, multipliers) = into
    every = slice(FINER - 1, None, FINER)
    loads[:], monitor_rows[:] = out[every], monitor[every]
    states[:], accelerations[:], multipliers[:] = keep[0][every], keep[1][every], keep[2][every]
    end, end_vel = fine_loop.current_state()
    restarted, _, _ = TimeLoop.start(system, step, (np.vstack([s[-1:]] * 2), np.vstack([sd[-1:]] * 2),
                                                    np.zeros((2, s.shape[1]))), None, torque[:2] if n > 1
                                     else np.vstack([torque] * 2), t0=t + n * step, state=end, equilibrate=False,
                                     velocity=end_vel, tyre_memory=fine_loop.tyre_memory(), **options)
    return restarted


def start_on_road(vehicle, road):
    """The car at rest at the start: its static equilibrium on ``road`` on its rolling tyres' vertical
    contact (the car's statics, :func:`roadload.car.static_solution` with ``tyres='rolling'``).

    At rest no tyre carries a horizontal force, so the statics hold the chassis' x, y and yaw and each
    wheel's spin by drivers (``frozen_model`` of the statics) whose reactions are zero to round-off on a
    level road; the time loop starts from that state without them.

    Parameters
    ----------
    vehicle : roadload.car.Vehicle
        The built car.
    road : roadload.mbs.RoadSurface
        The road under it.

    Returns
    -------
    roadload.car.VehicleStatics
        The equilibrium configuration and its wheel loads.
    """
    from roadload import car

    return car.static_solution(vehicle, road, tyres="rolling")


def _positive(value: float, name: str, unit: str) -> float:
    if not (np.isfinite(value) and value > 0):
        raise InputError(f"{name} must be a positive number of {unit}; got {value}")
    return float(value)


def _speed_controller(vehicle, speed, control_rate: float, gains) -> SpeedController:
    """The speed controller of ``speed``: a configured one as it is, else PI on the car's mass."""
    if isinstance(speed, SpeedController):
        return speed
    if speed is None:
        raise InputError("simulate needs speed=: a target speed (m/s), a SpeedProfile or a SpeedController")
    profile = speed if isinstance(speed, SpeedProfile) else SpeedProfile.constant(_positive(speed, "speed", "m/s"))
    radius = float(np.mean([t.radius for t in vehicle.rolling_tyres]))
    return SpeedController(profile, vehicle.total_mass, radius, kp=gains[0], ki=gains[1], rate=control_rate)


def _rolling_velocity(vehicle, cm, v0: float, wheel_loads: dict) -> np.ndarray:
    """Every body moving at v0 along +x, each wheel spinning forward at v0 over its effective rolling radius
    at its static load (:func:`roadload.tyre.mf_effective_radius`): the free-rolling spin, no slip."""
    from roadload.tyre import mf_effective_radius

    vel = np.zeros((cm.nb, 6))
    vel[:, 0] = v0
    for tyre in vehicle.rolling_tyres:
        b = cm.index(tyre.body)
        axis = np.asarray(tyre.spin_axis, float)
        axis = axis / np.linalg.norm(axis) * (1.0 if axis[1] >= 0 else -1.0)
        radius = mf_effective_radius(tyre.coefficients, tyre.radius, wheel_loads[tyre.name.split(".")[0]])
        vel[b, 3:6] = axis * v0 / radius
    return vel

def _heading(p: np.ndarray) -> tuple[float, float]:
    """The global x and y of the chassis' x axis (unnormalised) from its Euler parameters, in Python floats
    (the same arithmetic as numpy's scalars, without their overhead)."""
    e0, e1, e2, e3 = p.tolist()
    return 2.0 * (e0 * e0 + e1 * e1) - 1.0, 2.0 * (e1 * e2 + e0 * e3)


def _chassis_speed(p: np.ndarray, vel: np.ndarray) -> tuple[float, float]:
    """Forward speed (along the chassis' horizontal heading, m/s) and yaw rate (rad/s) of the chassis, in
    Python floats: the heading's dot product with the velocity summed as numpy's dot of the two 2-vectors
    (from 0.0, in order; the same bits, without building the arrays at every block); the norm numpy's hypot
    (libm's: Python's math.hypot rounds otherwise)."""
    hx, hy = _heading(p)
    norm = float(np.hypot(hx, hy))
    vx, vy, _, _, _, yaw_rate = vel.tolist()
    return 0.0 + hx / norm * vx + hy / norm * vy, yaw_rate


def _rear_axle(vehicle, r: np.ndarray, p: np.ndarray) -> np.ndarray:
    """The rear axle's middle (the rear wheel centres' mean at the design) in chassis axes from the chassis
    origin, m (x, y): the point a lane keeper follows the lane with."""
    middle = 0.5 * (np.asarray(vehicle.wheel_centers["rl"], float) + np.asarray(vehicle.wheel_centers["rr"], float))
    e0, e1, e2, e3 = p
    yaw = np.arctan2(2.0 * (e1 * e2 + e0 * e3), 2.0 * (e0 * e0 + e1 * e1) - 1.0)
    c, s = np.cos(yaw), np.sin(yaw)
    d = middle[:2] - np.asarray(r, float)[:2]
    return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])


def _axle_pose(r: np.ndarray, p: np.ndarray, axle: np.ndarray) -> tuple[float, float, float]:
    """The rear axle's middle (global x, y, m) and the chassis' heading (yaw about the vertical, rad)."""
    hx, hy = _heading(p)
    yaw = float(np.arctan2(hy, hx))
    c, s = np.cos(yaw), np.sin(yaw)
    return float(r[0] + c * axle[0] - s * axle[1]), float(r[1] + s * axle[0] + c * axle[1]), yaw
