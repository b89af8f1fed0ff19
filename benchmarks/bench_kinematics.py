"""K&C sweep of the bundled double wishbone: 161 positions, -80..+80 mm wheel travel.

roadload: the compiled damped Newton (:func:`roadload.mbs.sweep_positions`) with the analytic
Jacobian, continued from position to position. Peers on the *same* equations Phi(q) = 0 (the
same compiled constraint function, the same continuation and starting points): SciPy's
``optimize.fsolve`` (MINPACK hybrd) and ``optimize.least_squares`` (trust region), both with
their own finite-difference Jacobians as a user without analytic derivatives would run them.
Also times the full K&C table (:func:`roadload.suspension.kinematics`, with all the curves) and,
when it is installed (``pip install '.[bench]'``), the same double wishbone built independently in
the published multibody code Exudyn (revolute arm pivots, spherical ball joints, prismatic rack,
distance tie rod, coordinate constraints for wheel-centre height and rack) and solved position by
position with its static solver: an outside check of the positions (camber and toe difference)
as well as a time ratio.

    python benchmarks/bench_kinematics.py
"""

from __future__ import annotations

import sys
import time
import warnings
from pathlib import Path

import numpy as np
from scipy import optimize

from roadload import mbs, suspension
from roadload.mbs import _kernels as kernels

sys.exudynFast = True  # read by exudyn at its first import: its module without range checks (its docs)

MODEL = Path(__file__).resolve().parents[1] / "examples" / "models" / "front_double_wishbone.toml"


def roadload_sweep(cm, table):
    return mbs.sweep_positions(cm, table)


def scipy_sweep(cm, table, method):
    state = cm.initial_state()
    out = []
    for drive in table:
        def residual(dq, state=state, drive=drive):
            r, p = kernels.apply_increment(state.r, state.p, dq)
            return kernels.constraint_values(r, p, cm.pint, cm.pflt, drive, cm.m)

        x0 = np.zeros(6 * cm.nb)
        if method == "fsolve":
            with warnings.catch_warnings():  # "not making good progress" once at round-off level
                warnings.simplefilter("ignore", RuntimeWarning)
                dq = optimize.fsolve(residual, x0, xtol=1e-12)
        else:
            dq = optimize.least_squares(residual, x0, xtol=1e-14, ftol=1e-14, gtol=1e-14).x
        state = mbs.State(*kernels.apply_increment(state.r, state.p, dq))
        out.append(state)
    return out


def exudyn_sweep(corner, travel):
    """Camber and toe over ``travel`` from the same corner modelled in Exudyn; None if absent."""
    try:
        import exudyn as exu
        import exudyn.itemInterface as items
        from exudyn.utilities import InertiaSphere
    except ImportError:
        return None
    hp = {k: np.asarray(v, float) for k, v in corner.hardpoints.items()}
    system = exu.SystemContainer()
    mbs_exu = system.AddSystem()
    ground = mbs_exu.CreateGround()

    def body(reference, mass=1.0):
        return mbs_exu.CreateRigidBody(referencePosition=list(reference), inertia=InertiaSphere(mass, 0.1))

    centroid = lambda *names: np.mean([hp[n] for n in names], axis=0)  # noqa: E731
    lca = body(centroid("lca_front", "lca_rear", "lca_outer"))
    uca = body(centroid("uca_front", "uca_rear", "uca_outer"))
    upright, rack = body(hp["wheel_center"], 30.0), body(hp["tierod_inner"])
    for arm, prefix in ((lca, "lca"), (uca, "uca")):
        mbs_exu.CreateRevoluteJoint(itemNumbers=[ground, arm], position=list(hp[f"{prefix}_front"]),
                                    axis=list(hp[f"{prefix}_rear"] - hp[f"{prefix}_front"]))
        mbs_exu.CreateSphericalJoint(itemNumbers=[arm, upright], position=list(hp[f"{prefix}_outer"]))
    mbs_exu.CreatePrismaticJoint(itemNumbers=[ground, rack], position=list(hp["tierod_inner"]),
                                 axis=[0, 1, 0])
    mbs_exu.CreateDistanceConstraint(itemNumbers=[rack, upright], localPosition0=[0, 0, 0],
                                     localPosition1=list(hp["tierod_outer"] - hp["wheel_center"]))
    fixed = mbs_exu.AddMarker(items.MarkerNodeCoordinate(nodeNumber=mbs_exu.AddNode(items.NodePointGround()),
                                                         coordinate=0))
    node_upright = mbs_exu.GetObject(upright)["nodeNumber"]
    node_rack = mbs_exu.GetObject(rack)["nodeNumber"]
    height = mbs_exu.AddMarker(items.MarkerNodeCoordinate(nodeNumber=node_upright, coordinate=2))
    lateral = mbs_exu.AddMarker(items.MarkerNodeCoordinate(nodeNumber=node_rack, coordinate=1))
    drive = mbs_exu.AddObject(items.ObjectConnectorCoordinate(markerNumbers=[fixed, height], offset=0.0))
    mbs_exu.AddObject(items.ObjectConnectorCoordinate(markerNumbers=[fixed, lateral], offset=0.0))
    mbs_exu.Assemble()
    settings = exu.SimulationSettings()
    settings.staticSolver.newton.relativeTolerance = 1e-12
    settings.staticSolver.newton.absoluteTolerance = 1e-12
    settings.staticSolver.verboseMode = 0
    settings.solutionSettings.writeSolutionToFile = False  # no solution/ folder in the working directory
    settings.linearSolver.solverType = exu.LinearSolverType.EigenDense
    out = []
    for half in (travel[80:], travel[:80][::-1]):
        mbs_exu.SetObjectParameter(drive, "offset", 0.0)  # back to the design position first
        exu.SolveStatic(mbs_exu, settings, updateInitialValues=True)
        for s in half:
            mbs_exu.SetObjectParameter(drive, "offset", float(s))
            exu.SolveStatic(mbs_exu, settings, updateInitialValues=True)
            rot = np.asarray(mbs_exu.GetNodeOutput(node_upright, exu.OutputVariableType.RotationMatrix))
            rot = rot.reshape(3, 3)
            spin = rot @ corner.spindle_local
            out.append((np.arcsin(-spin[2]), np.arctan2(spin[0], spin[1])))
    return np.array(out)


def exudyn_static_loads(corner, wheel_load):
    """Ball-joint forces, tie-rod and spring forces for a wheel-centre load, solved in Exudyn with
    the spring as a rigid link (as :func:`roadload.suspension.static_loads` does); None if absent."""
    try:
        import exudyn as exu
        import exudyn.itemInterface as items
        from exudyn.utilities import InertiaSphere
    except ImportError:
        return None
    hp = {k: np.asarray(v, float) for k, v in corner.hardpoints.items()}
    system = exu.SystemContainer()
    mbs_exu = system.AddSystem()
    ground = mbs_exu.CreateGround()
    centroid = lambda *names: np.mean([hp[n] for n in names], axis=0)  # noqa: E731
    lca_com = centroid("lca_front", "lca_rear", "lca_outer")
    lca = mbs_exu.CreateRigidBody(referencePosition=list(lca_com), inertia=InertiaSphere(1.0, 0.1))
    uca = mbs_exu.CreateRigidBody(referencePosition=list(centroid("uca_front", "uca_rear", "uca_outer")),
                                  inertia=InertiaSphere(1.0, 0.1))
    upright = mbs_exu.CreateRigidBody(referencePosition=list(hp["wheel_center"]),
                                      inertia=InertiaSphere(30.0, 0.1))
    rack = mbs_exu.CreateRigidBody(referencePosition=list(hp["tierod_inner"]),
                                   inertia=InertiaSphere(1.0, 0.1))
    joints = {}
    for arm, prefix in ((lca, "lca"), (uca, "uca")):
        mbs_exu.CreateRevoluteJoint(itemNumbers=[ground, arm], position=list(hp[f"{prefix}_front"]),
                                    axis=list(hp[f"{prefix}_rear"] - hp[f"{prefix}_front"]))
        joints[f"{prefix}_outer"] = mbs_exu.CreateSphericalJoint(itemNumbers=[arm, upright],
                                                                 position=list(hp[f"{prefix}_outer"]))
    mbs_exu.CreatePrismaticJoint(itemNumbers=[ground, rack], position=list(hp["tierod_inner"]),
                                 axis=[0, 1, 0])
    joints["tierod"] = mbs_exu.CreateDistanceConstraint(
        itemNumbers=[rack, upright], localPosition0=[0, 0, 0],
        localPosition1=list(hp["tierod_outer"] - hp["wheel_center"]))
    joints["spring"] = mbs_exu.CreateDistanceConstraint(
        itemNumbers=[ground, lca], localPosition0=list(hp["spring_upper"]),
        localPosition1=list(hp["spring_lower"] - lca_com))
    fixed = mbs_exu.AddMarker(items.MarkerNodeCoordinate(nodeNumber=mbs_exu.AddNode(items.NodePointGround()),
                                                         coordinate=0))
    lateral = mbs_exu.AddMarker(items.MarkerNodeCoordinate(nodeNumber=mbs_exu.GetObject(rack)["nodeNumber"],
                                                           coordinate=1))
    mbs_exu.AddObject(items.ObjectConnectorCoordinate(markerNumbers=[fixed, lateral]))
    mbs_exu.CreateForce(bodyNumber=upright, loadVector=list(wheel_load[0:3]))
    mbs_exu.CreateTorque(bodyNumber=upright, loadVector=list(wheel_load[3:6]))
    mbs_exu.Assemble()
    settings = exu.SimulationSettings()
    settings.staticSolver.newton.relativeTolerance = 1e-12
    settings.staticSolver.verboseMode = 0
    settings.solutionSettings.writeSolutionToFile = False  # no solution/ folder in the working directory
    settings.linearSolver.solverType = exu.LinearSolverType.EigenDense
    exu.SolveStatic(mbs_exu, settings)
    force = lambda name: np.asarray(mbs_exu.GetObjectOutput(joints[name], exu.OutputVariableType.Force))  # noqa: E731
    # Exudyn reports the ball-joint force on the upright as roadload does, and the distance-constraint
    # force with the opposite sign of a tension (so minus the tie-rod tension, plus the spring compression)
    return {"lca_outer": force("lca_outer"), "uca_outer": force("uca_outer"),
            "tierod": -float(force("tierod")), "spring": float(force("spring"))}


def best_of(fun, repeat):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        result = fun()
        times.append(time.perf_counter() - start)
    return min(times), result


def main() -> None:
    susp = suspension.load(MODEL)
    corner = suspension.build(susp)
    cm = corner.compiled
    travel = np.linspace(-0.08, 0.08, 161)
    # continuation from the design position: the positive half upwards, the negative half downwards
    up, down = travel[80:], travel[:80][::-1]
    halves = [np.column_stack([up, np.zeros(up.size)]), np.column_stack([down, np.zeros(down.size)])]

    def ours():
        return [s for half in halves for s in roadload_sweep(cm, half)]

    ours()  # warm the numba cache
    t_ours, states = best_of(ours, 5)
    t_table, _ = best_of(lambda: suspension.kinematics(susp, travel), 3)
    camber = lambda sts: np.array([np.arcsin(-corner.spindle(s)[2]) for s in sts])  # noqa: E731
    print(f"K&C sweep, {len(travel)} positions, double wishbone ({cm.nb} bodies, {cm.m} equations)")
    print(f"{'solver':<34}{'time [ms]':>12}{'ratio':>10}{'max |d camber| [rad]':>24}{'max |Phi|':>12}")
    print(f"{'roadload damped Newton (numba)':<34}{1e3 * t_ours:>12.2f}{1.0:>10.1f}{0.0:>24.2e}"
          f"{_max_phi(cm, states, halves):>12.1e}")
    for method in ("fsolve", "least_squares"):
        t_peer, peer = best_of(lambda m=method: [s for h in halves for s in scipy_sweep(cm, h, m)], 2)
        diff = np.max(np.abs(camber(peer) - camber(states)))
        print(f"{'scipy.optimize.' + method:<34}{1e3 * t_peer:>12.2f}{t_peer / t_ours:>10.1f}{diff:>24.2e}"
              f"{_max_phi(cm, peer, halves):>12.1e}")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        t_exu, exu_curves = best_of(lambda: exudyn_sweep(corner, travel), 2)
    if exu_curves is None:
        print(f"{'Exudyn':<34}{'not installed':>12}")
    else:
        toe = np.array([np.arctan2(corner.spindle(s)[0], corner.spindle(s)[1]) for s in states])
        diff = max(np.max(np.abs(exu_curves[:, 0] - camber(states))), np.max(np.abs(exu_curves[:, 1] - toe)))
        print(f"{'Exudyn static solver (C++)':<34}{1e3 * t_exu:>12.2f}{t_exu / t_ours:>10.1f}{diff:>24.2e}"
              "   (camber and toe)")
    print(f"{'full K&C table (all curves)':<34}{1e3 * t_table:>12.2f}")
    wheel_load = np.array([-2500.0, 1800.0, 6000.0, 150.0, -900.0, 80.0])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        peer = exudyn_static_loads(corner, wheel_load)
    if peer is not None:
        ours = suspension.static_loads(susp, wheel_load, at="wheel_center")
        joint = max(np.max(np.abs(peer[n] - ours[n][0:3])) for n in ("lca_outer", "uca_outer"))
        axial = max(abs(peer[n] - ours.axial[n]) for n in ("tierod", "spring"))
        print(f"static loads, W = {wheel_load.tolist()} at the wheel centre, vs Exudyn: ball joints "
              f"max |dF| = {joint:.2e} N, tie rod / spring max |dF| = {axial:.2e} N "
              f"(lower ball joint |F| = {np.linalg.norm(ours['lca_outer'][0:3]):.0f} N)")


def _max_phi(cm, states, halves):
    drives = np.vstack(halves)
    return max(np.max(np.abs(kernels.constraint_values(s.r, s.p, cm.pint, cm.pflt, d, cm.m)))
               for s, d in zip(states, drives, strict=True))


if __name__ == "__main__":
    main()
