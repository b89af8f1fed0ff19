"""Benchmark: the double wishbone corner driven at the wheel centre, roadload vs exudyn.

1. Peer comparison (same run, same input): the example corner (rigid pivots, spring and damper,
   gravity), wheel-centre motion z(t) = A (1 - cos 2 pi f t)^2 plus a 17 Hz ripple, 1 kHz,
   2000 steps, generalized-alpha with rho_inf = 0.8 in both. exudyn (J. Gerstmayr, pip
   ``exudyn``) builds the same bodies (Euler-parameter nodes), spherical joints, the lower and
   upper arm pivots (spherical + a generic joint free along the pivot axis, the engine's
   'inline'), the rack's prismatic joint, the tie rod as a distance constraint, spring and
   damper; the travel motion is a generic joint constraining the wheel centre's z with an
   offset user function (a Python callback per Newton iteration: part of exudyn's cost here).
   Printed: steps per second of each and their ratio; the largest difference of the ball-joint
   forces relative to their peak.
2. The whole chain for one hour of 3-axis 1 kHz wheel-centre data: synthesise (seeded), band-
   pass, integrate, simulate, extract loads, rainflow-count and damage; wall time. With
   ``--hours`` smaller than 1 it runs that much and extrapolates linearly (the chain is linear
   in duration).

Run: ``python benchmarks/bench_dynamics.py [--hours 1.0]``.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

import numpy as np

from roadload import fatigue, signals, suspension
from roadload.signals import Signal
from roadload.suspension import simulate

MODEL = "examples/models/front_double_wishbone.toml"
RATE, STEPS, RHO = 1000.0, 2000, 0.8


def motion(t):
    return 0.005 * (1.0 - np.cos(2 * np.pi * 3.0 * t)) ** 2 + 0.002 * np.sin(2 * np.pi * 17.0 * t) ** 3


def roadload_run(susp):
    t = np.arange(STEPS + 1) / RATE
    drive = Signal.from_channels({"wheel_center_z": motion(t)}, RATE, units={"wheel_center_z": "m"})
    simulate(susp, drive.slice_time(0.0, 0.01))  # compile (cached) outside the timing
    start, cpu = time.perf_counter(), time.process_time()
    h = simulate(susp, drive, rho_inf=RHO)
    return time.perf_counter() - start, time.process_time() - cpu, h


def exudyn_run(susp):
    import exudyn as exu
    from exudyn.utilities import RigidBodyInertia, SensorObject

    corner = suspension.build(susp)
    cm = corner.compiled
    hp = corner.hardpoints
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ground = mbs.CreateGround()
    body = {}
    for b, name in enumerate(cm.body_names):
        inertia = RigidBodyInertia(mass=cm.masses[b], inertiaTensor=cm.inertias[b], com=[0, 0, 0],
                                   inertiaTensorAtCOM=True)
        body[name] = mbs.CreateRigidBody(referencePosition=list(cm.r0[b]), inertia=inertia,
                                         gravity=list(cm.gravity))
    body["ground"] = ground

    def local(name, point):
        return list(np.asarray(point) - (cm.r0[cm.index(name)] if name != "ground" else 0.0))

    joints = {}
    for j in cm.joints:
        a, b = body[j.parent], body[j.child]
        if j.kind == "spherical":
            joints[j.name] = mbs.CreateSphericalJoint(bodyNumbers=[a, b], position=list(j.point))
        elif j.kind == "inline":
            frame = j.frame  # columns f, g, h (h the line): constrain the f and g translations
            joints[j.name] = mbs.CreateGenericJoint(bodyNumbers=[a, b], position=list(j.point),
                                                    rotationMatrixAxes=frame, constrainedAxes=[1, 1, 0, 0, 0, 0])
        elif j.kind == "translational":
            joints[j.name] = mbs.CreatePrismaticJoint(bodyNumbers=[a, b], position=list(j.point), axis=list(j.axis))
        elif j.kind == "distance":
            joints[j.name] = mbs.CreateDistanceConstraint(
                bodyNumbers=[a, b], localPosition0=local(j.parent, j.point),
                localPosition1=local(j.child, j.point_child))
        else:
            raise RuntimeError(f"joint kind {j.kind} not mapped")

    def offset(mbs_, t, item, params):
        return [0.0, 0.0, float(motion(t)), 0.0, 0.0, 0.0]

    mbs.CreateGenericJoint(bodyNumbers=[ground, body["upright"]], position=list(hp["wheel_center"]),
                           constrainedAxes=[0, 0, 1, 0, 0, 0], offsetUserFunction=offset)
    mbs.CreateGenericJoint(bodyNumbers=[ground, body["rack"]], position=list(hp["tierod_inner"]),
                           constrainedAxes=[0, 1, 0, 0, 0, 0])
    for e in cm.elements:
        if e.kind == "bump_stop":
            continue  # out of contact on this drive (checked on the roadload side)
        mbs.CreateSpringDamper(bodyNumbers=[body[e.body_a], body[e.body_b]], localPosition0=local(e.body_a, e.point_a),
                               localPosition1=local(e.body_b, e.point_b),
                               referenceLength=e.free_length if e.kind == "spring" else
                               float(np.linalg.norm(e.point_b - e.point_a)),
                               stiffness=e.stiffness if e.kind == "spring" else 0.0,
                               damping=e.damping if e.kind == "damper" else 0.0)
    sensors = {n: mbs.AddSensor(SensorObject(objectNumber=joints[n], storeInternal=True,
                                             outputVariableType=exu.OutputVariableType.Force))
               for n in ("lca_outer", "uca_outer")}
    mbs.Assemble()
    settings = exu.SimulationSettings()
    settings.timeIntegration.numberOfSteps = STEPS
    settings.timeIntegration.endTime = STEPS / RATE
    settings.timeIntegration.generalizedAlpha.spectralRadius = RHO
    settings.timeIntegration.generalizedAlpha.useIndex2Constraints = False
    settings.timeIntegration.generalizedAlpha.useNewmark = False
    settings.timeIntegration.newton.relativeTolerance = 1e-10
    settings.timeIntegration.verboseMode = 0
    settings.solutionSettings.writeSolutionToFile = False  # (older name, still accepted)
    settings.solutionSettings.sensorsWritePeriod = 1.0 / RATE
    start, cpu = time.perf_counter(), time.process_time()
    mbs.SolveDynamic(settings)
    elapsed, cpu = time.perf_counter() - start, time.process_time() - cpu
    forces = {n: np.asarray(mbs.GetSensorStoredData(s))[:, 1:4] for n, s in sensors.items()}
    return elapsed, cpu, forces


def peer_comparison():
    susp = replace(suspension.load(MODEL), bushings={})  # rigid pivots, as the Exudyn corner
    ours, ours_cpu, h = roadload_run(susp)
    assert np.abs(h["bump_stop"]["axial"]).max() == 0.0
    print(f"corner, {STEPS} steps at {RATE:.0f} Hz, generalized-alpha rho_inf = {RHO}")
    print(f"  roadload: {ours:7.3f} s wall {ours_cpu:7.3f} s CPU  {STEPS / ours:9.0f} steps/s "
          f"(mean Newton iterations {h.monitor['newton_iterations'][1:].mean():.2f})")
    try:
        theirs, theirs_cpu, forces = exudyn_run(susp)
    except ImportError:
        print("  exudyn not installed (pip install exudyn): no peer figures")
        return
    print(f"  exudyn:   {theirs:7.3f} s wall {theirs_cpu:7.3f} s CPU  {STEPS / theirs:9.0f} steps/s")
    print(f"  speed ratio roadload / exudyn: {theirs / ours:.2f}x (wall), {theirs_cpu / ours_cpu:.2f}x (CPU)")
    for name, f in forces.items():
        ref = h[name].data[:, 0:3]
        n = min(len(ref), len(f))
        # exudyn's joint force acts on its first body (the arm): the opposite of ours (on the upright)
        sign = -1.0 if np.abs(ref[:n] + f[:n]).max() < np.abs(ref[:n] - f[:n]).max() else 1.0
        diff = np.abs(ref[:n] - sign * f[:n]).max() / np.abs(ref[:n]).max()
        print(f"  {name}: peak |F| {np.linalg.norm(ref, axis=1).max():8.1f} N, largest difference "
              f"{100 * diff:.3f} % of the peak component (exudyn sign {sign:+.0f})")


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
    args = parser.parse_args()
    peer_comparison()
    whole_chain(args.hours)


if __name__ == "__main__":
    main()
