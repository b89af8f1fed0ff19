"""Benchmark: the double wishbone corner driven at the wheel centre, roadload vs exudyn.

1. Peer comparison (same run, same input): the example corner (rigid pivots, spring and damper,
   gravity), wheel-centre motion z(t) = A (1 - cos 2 pi f t)^2 plus a 17 Hz ripple, 1 kHz,
   2000 steps, generalized-alpha with rho_inf = 0.8 in both, index 3 in both. exudyn (J.
   Gerstmayr, pip ``exudyn``) builds the same bodies (Euler-parameter nodes), spherical joints,
   the lower and upper arm pivots (spherical + a generic joint free along the pivot axis, the
   engine's 'inline'), the rack's prismatic joint, the tie rod as a distance constraint, spring
   and damper.

   Why the exudyn set-up is the fair one (``exudyn_corner(setup="fair")``): it follows Exudyn's
   own "Performance and ways to speed up computations" (Exudyn documentation, Overview): the
   travel is an ``ObjectConnectorCoordinate`` on the wheel-centre z whose offset a pre-step user
   function writes once per step (no Python callback per Newton iteration), modified Newton,
   the Eigen dense LU, the module without range checks (``sys.exudynFast``), no solution file,
   no timing bookkeeping, sensors only on the two ball joints the accuracy check reads, kept in
   memory (not written to a file); its own default Newton tolerance (relative 1e-8, the same
   as roadload's). Of the variants tried on this machine (Exudyn's own dense LU, the sparse LU,
   full Newton, rotation-vector and Rxyz nodes, a constant mass matrix) none was faster. The
   old set-up (``setup="old"``: travel through a generic joint's ``offsetUserFunction``, a
   Python call at every iteration, sensors written to files, and a
   1e-10 tolerance) is timed beside it for the record.

   Timed: roadload's whole ``suspension.simulate`` (model building, the static start, the time
   loop, every element's loads as Signals) against exudyn's ``SolveDynamic`` alone (its model
   was built and assembled before the clock starts), interleaved, best of 3 each. Printed:
   steps per second (wall and CPU: the machine is shared, CPU time is the uncontended figure),
   the ratios, and the largest difference of the ball-joint forces relative to their peak.
2. The whole chain for one hour of 3-axis 1 kHz wheel-centre data: synthesise (seeded), band-
   pass, integrate, simulate, extract loads, rainflow-count and damage; wall time. With
   ``--hours`` smaller than 1 it runs that much and extrapolates linearly (the chain is linear
   in duration).

Run: ``python benchmarks/bench_dynamics.py [--hours 1.0] [--repeats 3]``.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from dataclasses import replace

import numpy as np

from roadload import fatigue, mbs, signals, suspension
from roadload.signals import Signal
from roadload.suspension import simulate

sys.exudynFast = True  # read by exudyn at its first import: its module without range checks (its docs)

MODEL = "examples/models/front_double_wishbone.toml"
RATE, STEPS, RHO = 1000.0, 2000, 0.8


def motion(t):
    return 0.005 * (1.0 - np.cos(2 * np.pi * 3.0 * t)) ** 2 + 0.002 * np.sin(2 * np.pi * 17.0 * t) ** 3


def roadload_run(susp):
    """roadload's whole ``suspension.simulate`` once: (wall s, CPU s, the load histories)."""
    t = np.arange(STEPS + 1) / RATE
    drive = Signal.from_channels({"wheel_center_z": motion(t)}, RATE, units={"wheel_center_z": "m"})
    simulate(susp, drive.slice_time(0.0, 0.01))  # compile (cached) outside the timing
    start, cpu = time.perf_counter(), time.process_time()
    h = simulate(susp, drive, rho_inf=RHO)
    return time.perf_counter() - start, time.process_time() - cpu, h


def roadload_solve_run(susp):
    """The scope of exudyn's clock: the model built beforehand (as exudyn's is built and assembled
    before ``SolveDynamic``), then the drive's spline, the static start, the time loop and every
    element's loads (``mbs.TimeLoop`` on the corner): (wall s, CPU s)."""
    from scipy.interpolate import make_interp_spline

    system = mbs.DynamicSystem.build(suspension.build(susp).model)
    t = np.arange(STEPS + 1) / RATE
    samples = motion(t)
    start, cpu = time.perf_counter(), time.process_time()
    spline = make_interp_spline(t, samples, k=5)  # s, s', s'' as suspension.simulate takes them
    travel = (spline(t), spline(t, 1), spline(t, 2))
    drive = tuple(np.column_stack([x, np.zeros_like(x)]) for x in travel)  # (travel, rack)
    loop, first, _ = mbs.TimeLoop.start(system, 1.0 / RATE, drive, rho_inf=RHO)
    loads, _ = loop.advance((drive[0][1:], drive[1][1:]))
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    assert loads.shape == (STEPS, 13, 7) and [d.name for d in system.model.drivers] == ["travel", "rack"]
    return wall, cpu


def exudyn_corner(susp, setup: str = "fair"):
    """The corner in exudyn: (mbs, settings, sensors), assembled and ready to solve.

    ``setup="fair"``: as Exudyn's documentation recommends for speed ("Performance and ways to
    speed up computations", Exudyn docs, Overview/Basics): the travel is a coordinate constraint
    (``ObjectConnectorCoordinate``, "computationally efficient") on the wheel-centre z whose
    offset a pre-step user function writes once per step ("instead of user functions in objects
    ... computed in every iteration ... updated in mbs.SetPreStepUserFunction"), the rack held
    by a coordinate constraint too, modified Newton (Jacobian only when needed), Exudyn's own
    default Newton tolerances (relative 1e-8, as roadload's), the Eigen dense LU, one thread
    (the system has 48 unknowns, below Exudyn's multithreading limits), no solution file,
    no computation-time bookkeeping, and only the two ball-joint force sensors the accuracy
    check reads (written every step: their values are needed every step). The module is the
    one without range checks (``sys.exudynFast = True``, set at the top of this script).

    ``setup="old"``: the set-up of the first figures: the travel through a generic joint with
    ``offsetUserFunction``, a Python callback Exudyn calls at every Newton iteration and Jacobian
    evaluation, and a tighter Newton tolerance (1e-10).
    """
    import exudyn as exu
    from exudyn.itemInterface import MarkerNodeCoordinate, NodePointGround, ObjectConnectorCoordinate
    from exudyn.utilities import RigidBodyInertia, SensorObject

    fair = setup == "fair"
    corner = suspension.build(susp)
    cm = corner.compiled
    hp = corner.hardpoints
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ground = mbs.CreateGround()
    body, node, origin = {}, {}, {}
    for b, name in enumerate(cm.body_names):
        # the fair set-up puts the upright's node at the wheel centre (its z is then the driven
        # coordinate), with the centre of mass offset from it; the others at their centre of mass
        at = np.asarray(hp["wheel_center"], float) if fair and name == "upright" else cm.r0[b]
        inertia = RigidBodyInertia(mass=cm.masses[b], inertiaTensor=cm.inertias[b], com=list(cm.r0[b] - at),
                                   inertiaTensorAtCOM=True)
        made = mbs.CreateRigidBody(referencePosition=list(at), inertia=inertia, gravity=list(cm.gravity),
                                   returnDict=True)
        body[name], node[name], origin[name] = made["bodyNumber"], made["nodeNumber"], at
    body["ground"], origin["ground"] = ground, np.zeros(3)

    def local(name, point):
        return list(np.asarray(point) - origin[name])

    joints = {}
    for j in cm.joints:
        a, b = body[j.parent], body[j.child]
        if j.kind == "spherical":
            joints[j.name] = mbs.CreateSphericalJoint(itemNumbers=[a, b], position=list(j.point))
        elif j.kind == "inline":
            frame = j.frame  # columns f, g, h (h the line): constrain the f and g translations
            joints[j.name] = mbs.CreateGenericJoint(itemNumbers=[a, b], position=list(j.point),
                                                    rotationMatrixAxes=frame, constrainedAxes=[1, 1, 0, 0, 0, 0])
        elif j.kind == "translational":
            joints[j.name] = mbs.CreatePrismaticJoint(itemNumbers=[a, b], position=list(j.point), axis=list(j.axis))
        elif j.kind == "distance":
            joints[j.name] = mbs.CreateDistanceConstraint(
                itemNumbers=[a, b], localPosition0=local(j.parent, j.point),
                localPosition1=local(j.child, j.point_child))
        else:
            raise RuntimeError(f"joint kind {j.kind} not mapped")

    if fair:
        fixed = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=mbs.AddNode(NodePointGround()), coordinate=0))
        travel = mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[fixed, mbs.AddMarker(
            MarkerNodeCoordinate(nodeNumber=node["upright"], coordinate=2))]))
        mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[fixed, mbs.AddMarker(
            MarkerNodeCoordinate(nodeNumber=node["rack"], coordinate=1))]))

        def pre_step(mbs_, t):  # t is the end of the step (Exudyn's documentation of the function)
            mbs_.SetObjectParameter(travel, "offset", float(motion(t)))
            return True

        mbs.SetPreStepUserFunction(pre_step)
    else:
        def offset(mbs_, t, item, params):
            return [0.0, 0.0, float(motion(t)), 0.0, 0.0, 0.0]

        mbs.CreateGenericJoint(itemNumbers=[ground, body["upright"]], position=list(hp["wheel_center"]),
                               constrainedAxes=[0, 0, 1, 0, 0, 0], offsetUserFunction=offset)
        mbs.CreateGenericJoint(itemNumbers=[ground, body["rack"]], position=list(hp["tierod_inner"]),
                               constrainedAxes=[0, 1, 0, 0, 0, 0])
    for e in cm.elements:
        if e.kind == "bump_stop":
            continue  # out of contact on this drive (checked on the roadload side)
        mbs.CreateSpringDamper(itemNumbers=[body[e.body_a], body[e.body_b]], localPosition0=local(e.body_a, e.point_a),
                               localPosition1=local(e.body_b, e.point_b),
                               referenceLength=e.free_length if e.kind == "spring" else
                               float(np.linalg.norm(e.point_b - e.point_a)),
                               stiffness=e.stiffness if e.kind == "spring" else 0.0,
                               damping=e.damping if e.kind == "damper" else 0.0)
    sensors = {n: mbs.AddSensor(SensorObject(objectNumber=joints[n], storeInternal=True, writeToFile=not fair,
                                             outputVariableType=exu.OutputVariableType.Force))
               for n in ("lca_outer", "uca_outer")}
    mbs.Assemble()
    settings = exu.SimulationSettings()
    settings.timeIntegration.numberOfSteps = STEPS
    settings.timeIntegration.endTime = STEPS / RATE
    settings.timeIntegration.generalizedAlpha.spectralRadius = RHO
    settings.timeIntegration.generalizedAlpha.useIndex2Constraints = False  # index 3, as roadload
    settings.timeIntegration.generalizedAlpha.useNewmark = False
    settings.timeIntegration.verboseMode = 0
    settings.solution.sensors.writePeriod = 1.0 / RATE  # the forces of every step
    settings.solution.file.write = False
    if fair:
        settings.timeIntegration.newton.useModifiedNewton = True
        settings.linearSolver.solverType = exu.LinearSolverType.EigenDense
        settings.parallel.numberOfThreads = 1
        settings.show.computationTime = False
    else:
        settings.timeIntegration.newton.relativeTolerance = 1e-10
    return mbs, settings, sensors


def exudyn_run(susp, setup: str = "fair"):
    """Solve the exudyn corner once: (wall s, CPU s, ball-joint forces {name: (n, 3)})."""
    mbs, settings, sensors = exudyn_corner(susp, setup)
    start, cpu = time.perf_counter(), time.process_time()
    mbs.SolveDynamic(settings)
    elapsed, cpu = time.perf_counter() - start, time.process_time() - cpu
    forces = {n: np.asarray(mbs.GetSensorStoredData(s))[:, 1:4] for n, s in sensors.items()}
    return elapsed, cpu, forces


def _ball_joint_difference(h, forces):
    """Largest difference of each ball-joint force from exudyn's, over its peak component."""
    out = {}
    for name, f in forces.items():
        ref = h[name].data[:, 0:3]
        n = min(len(ref), len(f))
        # exudyn's joint force acts on its first body (the arm): the opposite of ours (on the upright)
        sign = -1.0 if np.abs(ref[:n] + f[:n]).max() < np.abs(ref[:n] - f[:n]).max() else 1.0
        out[name] = (np.abs(ref[:n] - sign * f[:n]).max() / np.abs(ref[:n]).max(), sign,
                     np.linalg.norm(ref, axis=1).max())
    return out


def peer_comparison(repeats: int = 3):
    """roadload, the fair and the old exudyn set-up, interleaved, best of ``repeats`` each."""
    susp = replace(suspension.load(MODEL), bushings={})  # rigid pivots, as the Exudyn corner
    load_before = os.getloadavg()[0]
    runs = {"roadload": [], "roadload solve": [], "exudyn fair": [], "exudyn old": []}
    h = forces = None
    for _ in range(repeats):
        wall, cpu, h = roadload_run(susp)
        runs["roadload"].append((wall, cpu))
        runs["roadload solve"].append(roadload_solve_run(susp))
        try:
            for setup in ("fair", "old"):
                wall, cpu, f = exudyn_run(susp, setup)
                runs[f"exudyn {setup}"].append((wall, cpu))
                forces = f if setup == "fair" else forces
        except ImportError:
            runs.pop("exudyn fair"), runs.pop("exudyn old")
    assert np.abs(h["bump_stop"]["axial"]).max() == 0.0
    print(f"corner, {STEPS} steps at {RATE:.0f} Hz, generalized-alpha rho_inf = {RHO}, best of {repeats} "
          f"(interleaved); load average {load_before:.2f} before, {os.getloadavg()[0]:.2f} after (2 cores)")
    best = {k: (min(w for w, _ in v), min(c for _, c in v)) for k, v in runs.items()}
    for name, (wall, cpu) in best.items():
        extra = (f" (every element's loads, {len(h)} items; mean Newton iterations "
                 f"{h.monitor['newton_iterations'][1:].mean():.2f})") if name == "roadload" else ""
        print(f"  {name:12s} {wall:7.3f} s wall {cpu:7.3f} s CPU  {STEPS / wall:8.0f} steps/s wall "
              f"{STEPS / cpu:8.0f} steps/s CPU{extra}")
    if forces is None:
        print("  exudyn not installed (pip install exudyn): no peer figures")
        return
    ours = best["roadload"]
    solve = best["roadload solve"]
    for setup in ("fair", "old"):
        wall, cpu = best[f"exudyn {setup}"]
        print(f"  ratio roadload / exudyn {setup}: {wall / ours[0]:.2f}x (wall), {cpu / ours[1]:.2f}x (CPU); "
              f"same scope as exudyn's clock: {wall / solve[0]:.2f}x (wall), {cpu / solve[1]:.2f}x (CPU)")
    for name, (diff, sign, peak) in _ball_joint_difference(h, forces).items():
        print(f"  {name}: peak |F| {peak:8.1f} N, largest difference from exudyn (fair) {100 * diff:.3f} % of the "
              f"peak component (exudyn sign {sign:+.0f}; goal < 1 %)")


def whole_chain(hours: float):
    rate = 1000.0
    n = int(hours * 3600 * rate)
    rng = np.random.default_rng(1)
    # compile (numba, cached) outside the timing, as for the peer comparison: with --hours < 1 the
    # chain is extrapolated linearly, and a one-off compile would be multiplied by 1 / hours
    fatigue.pseudo_damage(fatigue.rainflow(np.sin(np.linspace(0.0, 20.0, 200))), 5.0)
    cpu_start = time.process_time()
    start = time.perf_counter()
    # a Belgian-block-like acceleration: white noise, 3 axes, m/s^2 (the band-pass shapes it)
    acc = rng.standard_normal((n, 3)) * np.array([8.0, 3.0, 15.0])
    raw = Signal(acc, rate, ("acc_x", "acc_y", "acc_z"), ("m/s^2", "m/s^2", "m/s^2"))
    t_read = time.perf_counter()
    band = signals.bandpass(raw, 4.0, 50.0, order=4)
    disp = signals.integrate(band, times=2, f_low=4.0)
    disp = disp.rename({"acc_x": "wheel_center_x", "acc_y": "wheel_center_y", "acc_z": "wheel_center_z"})
    t_cond = time.perf_counter()
    susp = replace(suspension.load(MODEL), bushings={})  # rigid pivots
    h = simulate(susp, disp, outputs=["lca_outer", "uca_outer", "spring", "tierod"])
    t_sim = time.perf_counter()
    damage = {}
    for name in ("lca_outer", "uca_outer"):
        cycles = fatigue.rainflow(h[name]["magnitude"])
        damage[name] = fatigue.pseudo_damage(cycles, 5.0)
    t_end = time.perf_counter()
    cpu = time.process_time() - cpu_start
    scale = 1.0 / hours
    print(f"whole chain, {hours:g} h of 3-axis {rate:.0f} Hz data ({n} samples/axis):")
    print(f"  synthesise {t_read - start:6.1f} s, filter+integrate {t_cond - t_read:6.1f} s, simulate+loads "
          f"{t_sim - t_cond:6.1f} s, rainflow+damage {t_end - t_sim:6.1f} s")
    print(f"  total {t_end - start:7.1f} s wall, {cpu:7.1f} s CPU (the machine is shared: CPU time is the "
          f"uncontended figure); for one hour: {scale * (t_end - start):7.1f} s wall, {scale * cpu:7.1f} s CPU "
          f"(goal < 60 s)")
    print(f"  "
          f"lower ball joint range {np.ptp(h['lca_outer']['fz']):.0f} N, pseudo-damage {damage}")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--hours", type=float, default=0.01, help="duration of the whole-chain run (h)")
    parser.add_argument("--repeats", type=int, default=3, help="timed runs of each, the best reported")
    args = parser.parse_args()
    peer_comparison(args.repeats)
    whole_chain(args.hours)


if __name__ == "__main__":
    main()
