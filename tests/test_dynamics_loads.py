"""Load extraction of the double wishbone corner driven at the wheel centre.

Outside references:
* the static solution of the kinematics issue (``suspension.static_loads``: the spring made a
  rigid link, the wheel load applied, solve_statics): a slow drive must reproduce its reactions;
* Newton-Euler per body: the reported wrenches (moved to the joint points, in global axes) plus
  gravity and the element forces balance m a and J omega' + omega x J omega at every step;
* the kinematic acceleration solution (Phi_q q'' = gamma of mbs.kinematics, exact for the exact
  drive acceleration) against the integrator's accelerations.
"""

from dataclasses import replace

import numpy as np
import pytest

from roadload import mbs, suspension
from roadload.signals import Signal
from roadload.suspension import _loads as loads
from roadload.suspension._simulate import simulate

MODEL = "examples/models/front_double_wishbone.toml"
JOINTS = ("lca_front", "lca_rear", "uca_front", "uca_rear", "lca_outer", "uca_outer", "tierod", "rack_housing")


@pytest.fixture(scope="module")
def susp():
    return replace(suspension.load(MODEL), bushings={})  # the rigid-pivot corner of the statics


def _drive(z, rate, **more):
    channels = {"wheel_center_z": z, **more}
    return Signal.from_channels(channels, rate, units={k: "m" for k in channels})


def test_slow_drive_reproduces_the_static_loads(susp):
    """Wheel centre raised 30 mm over 20 s (smooth cosine), damper off (statics has none): at
    five instants every joint reaction is within 0.5 % (of its magnitude) of static_loads with the
    wheel load the drive applies. Inertia is m a ~ 45 kg x 4e-4 m/s^2 ~ 0.02 N of ~4.4 kN, so
    the residual difference is the integrator's, far below the 0.5 % asked."""
    quiet = replace(susp, damping=0.0)
    rate, duration = 200.0, 20.0
    t = np.arange(int(duration * rate) + 1) / rate
    z = 0.015 * (1.0 - np.cos(np.pi * t / duration))
    histories = simulate(quiet, _drive(z, rate))
    for k in np.linspace(0, t.size - 1, 5).astype(int):
        fz = histories["wheel_center"]["fz"][k]
        static = loads.static_loads(quiet, [0.0, 0.0, fz], travel=z[k], at="wheel_center", gravity=True)
        for name in JOINTS:
            dynamic = histories[name].data[k, 0:6]
            expected = static.forces[name]
            size = np.linalg.norm(expected[0:3])
            assert np.linalg.norm(dynamic[0:3] - expected[0:3]) < 5e-3 * size, name
        assert histories["spring"]["axial"][k] == pytest.approx(static.axial["spring"], rel=5e-3)
        assert histories["tierod"]["axial"][k] == pytest.approx(static.axial["tierod"], abs=5e-3 * 200)


def test_lower_ball_joint_carries_the_corner_load_and_the_upper_about_none(susp):
    """[SuspensionLoadsMethod] (discussion of fig. 10-11): on a drive around the design position the lower ball
    joint carries the wheel load (its mean fz about the corner load, within the weights'
    and the motion ratio's share: 20 %), the upper ball joint's mean fz is near zero (< 5 %)."""
    rate = 1000.0
    t = np.arange(2001) / rate
    z = 0.01 * np.sin(2 * np.pi * 4.0 * t) * np.sin(np.pi * np.minimum(t / 0.5, 0.5)) ** 2
    h = simulate(susp, _drive(z, rate))
    lower, upper = -h["lca_outer"]["fz"].mean(), h["uca_outer"]["fz"].mean()
    assert abs(lower - susp.corner_load) < 0.2 * susp.corner_load
    assert abs(upper) < 0.05 * susp.corner_load


def test_newton_euler_balance_of_every_body_at_every_step(susp):
    """4 Hz, 20 mm wheel-centre motion with steering: sum F - m a and sum M - (J w' + w x J w) of
    every body, built from the reported joint wrenches, element forces and gravity, vanish at each
    of 1000 steps to 1e-6 of the largest force (Newton tolerance 1e-9 plus round-off)."""
    rate = 1000.0
    t = np.arange(1001) / rate
    z = 0.01 * (1.0 - np.cos(2 * np.pi * 4.0 * t))
    rack = 0.005 * (1.0 - np.cos(2 * np.pi * 2.0 * t))
    h = simulate(susp, _drive(z, rate, rack=rack), keep_states=True)
    res = h.result
    cm = res.system.model
    items = {j.name: (j.parent, j.child) for j in cm.joints}
    items.update({"wheel_center": ("ground", "upright"), "rack": ("ground", "rack")})
    points = {j.name: (j.point_child if j.kind == "distance" else j.point) for j in cm.joints}
    points.update({d.name: d.point for d in cm.drivers})
    points["wheel_center"] = points.pop("travel")
    elements = {e.name: e for e in cm.elements}
    worst = 0.0
    scale = max(np.abs(sig.data[:, 0:3]).max() for sig in h.values())
    for k in range(0, t.size, 1):
        state = res.state(k)
        vel = res.states[k, :, 7:13]
        acc = res.accelerations[k].reshape(cm.nb, 6)
        for b, body in enumerate(cm.body_names):
            force = cm.masses[b] * cm.gravity.copy()
            moment = np.zeros(3)
            com = state.r[b]

            def add(wrench, at, sign, com=com):
                nonlocal force, moment
                force = force + sign * wrench[0:3]
                moment = moment + sign * (wrench[3:6] + np.cross(at - com, wrench[0:3]))

            for name, (parent, child) in items.items():
                if body not in (parent, child):
                    continue
                on = child if child != "ground" else parent
                key = "travel" if name == "wheel_center" else name
                design = points[name] if name != "travel" else points[key]
                at = cm.point(state, on, cm.local(on, design))
                add(h[name].data[k, 0:6], at, 1.0 if body == child else -1.0)
            for name, el in elements.items():
                if body not in (el.body_a, el.body_b):
                    continue
                pb = cm.point(state, el.body_b, cm.local(el.body_b, el.point_b))
                add(h[name].data[k, 0:6], pb, 1.0 if body == el.body_b else -1.0)
            rot = cm.rotation(state, body)
            jg = rot @ cm.inertias[b] @ rot.T
            w = vel[b, 3:6]
            force_res = force - cm.masses[b] * acc[b, 0:3]
            moment_res = moment - (jg @ acc[b, 3:6] + np.cross(w, jg @ w))
            worst = max(worst, np.abs(force_res).max(), np.abs(moment_res).max())
    assert worst < 1e-6 * scale


def test_integrator_accelerations_agree_with_the_kinematic_solution(susp):
    """The corner is fully driven, so q'' follows from Phi_q q'' = gamma(q, v, s''); the
    integrator's q'' (from the generalized-alpha recursion on the positions) matches it within
    1 % of the peak acceleration at 4 Hz and h = 1 ms (its error is O((omega h)^2) ~ 6e-4), from
    the first step: the drive is smooth and the start consistent (q'' and lambda of the index-1
    system at t0). A drive whose acceleration jumps excites the scheme's decaying start-up
    oscillation instead (Arnold & Bruels 2007, sec. 4), which is why drives are splined."""
    rate = 1000.0
    t = np.arange(1001) / rate
    z = 0.01 * (1.0 - np.cos(2 * np.pi * 4.0 * t))  # smooth (C-infinity) from the static start
    h = simulate(susp, _drive(z, rate), keep_states=True)
    res = h.result
    cm = res.system.model
    from roadload.suspension._drive import channel_motion
    _, _, zdd = channel_motion(_drive(z, rate), "wheel_center_z", t)
    upright = cm.index("upright")
    exact = np.array([mbs.solve_acceleration(cm, res.state(k), res.states[k, :, 7:13], [zdd[k], 0.0])[upright]
                      for k in range(0, t.size, 10)])
    got = res.accelerations[0::10, 6 * upright:6 * upright + 6]
    peak = np.abs(exact[:, 0:3]).max()
    assert np.abs(got[:, 0:3] - exact[:, 0:3]).max() < 0.01 * peak


def test_starting_equilibrium_agrees_with_solve_statics(susp):
    """The dynamics' own static start (every force of the time loop) against mbs.solve_statics on
    the same corner with its travel free (held by the spring under gravity and a 4 kN wheel-centre
    load): same configuration (1e-9 m) and multipliers (1e-6 relative)."""
    from roadload.mbs._dynamics import DynamicSystem, equilibrium
    from roadload.suspension._simulate import corner_system

    system, hp = corner_system(replace(susp, bump_stop_stiffness=None), travel="free")
    cm = system.model
    load = mbs.PointLoad("upright", hp["wheel_center"], np.array([0.0, 0.0, 4000.0]))
    reference = mbs.solve_statics(cm, drive=[0.0], loads=[load])
    # the same load as a constant-force element pushing up from a ground point 10 km below (its
    # line turns by < 1e-6 rad as the wheel centre moves: the point load's fixed direction)
    from roadload.mbs._force_curves import CurveElement
    push = CurveElement("push", "damper_curve", "ground", hp["wheel_center"] - [0.0, 0.0, 1e4], "upright",
                        hp["wheel_center"], [-1.0, 1.0], [4000.0, 4000.0])
    loaded = DynamicSystem.build(cm, curve_elements=[push])
    state, lam = equilibrium(loaded, [0.0])
    assert np.allclose(state.r, reference.state.r, atol=1e-9)
    assert np.allclose(lam, reference.multipliers, rtol=1e-6, atol=1e-6 * np.abs(lam).max())


def test_body_and_joint_frames_are_the_global_wrench_rotated(susp):
    """frame='body' is the global wrench in the axes of the body it acts on (the upright for the
    ball joints), frame='joint' in the joint frame carried by the parent (the arm): F_frame =
    R^T F_global with R from the kept attitudes; magnitudes are frame-independent."""
    rate = 500.0
    t = np.arange(251) / rate
    drive = _drive(0.01 * (1.0 - np.cos(2 * np.pi * 3.0 * t)), rate, rack=0.004 * (1.0 - np.cos(2 * np.pi * t)))
    glob = simulate(susp, drive, keep_states=True)
    body = simulate(susp, drive, frame="body")
    joint = simulate(susp, drive, frame="joint")
    cm = glob.result.system.model
    joints = {j.name: j for j in cm.joints}
    for k in (0, 125, 250):
        state = glob.result.state(k)
        for name in ("lca_outer", "uca_outer", "tierod"):
            j = joints[name]
            g = glob[name].data[k]
            r_body = cm.rotation(state, j.child)
            r_joint = cm.rotation(state, j.parent) @ j.frame
            assert np.allclose(body[name].data[k, 0:3], r_body.T @ g[0:3], atol=1e-6 * abs(g[6]) + 1e-9)
            assert np.allclose(joint[name].data[k, 0:3], r_joint.T @ g[0:3], atol=1e-6 * abs(g[6]) + 1e-9)
            assert body[name]["magnitude"][k] == pytest.approx(g[6], rel=1e-9)
