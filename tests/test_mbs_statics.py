"""Statics and reactions of the engine against conservation laws and a hand-solved equilibrium.

Outside references:
* Newton-Euler balance of every free body: applied forces plus the joint reactions (as reported,
  moved back to the centre of mass) sum to zero force and moment.
* The principle of virtual work: for a driven mechanism the driver's effort equals minus the
  power of the applied forces per unit driver rate, computed from the velocity solution, an
  independent path from the multipliers.
* A pinned arm held by a spring: its equilibrium angle from the scalar moment balance solved by
  scipy's brentq (independent of the engine).
"""

import numpy as np
import pytest
from scipy.optimize import brentq

from roadload import mbs
from roadload.errors import InputError
from test_mbs_fourbar import Z, fourbar

G = 9.81


def _applied_by_body(cm, state, loads):
    """Force and moment about each centre of mass from gravity, loads and elements, by hand."""
    out = {name: np.zeros(6) for name in cm.body_names}
    for k, name in enumerate(cm.body_names):
        out[name][0:3] += cm.masses[k] * cm.gravity
    for load in loads:
        at = cm.point(state, load.body, cm.local(load.body, load.point))
        com = state.r[cm.index(load.body)]
        out[load.body] += np.concatenate([load.force, np.cross(at - com, load.force) + load.moment])
    results = mbs.element_results(cm, state)
    for element in cm.elements:
        pa = cm.point(state, element.body_a, cm.local(element.body_a, element.point_a))
        pb = cm.point(state, element.body_b, cm.local(element.body_b, element.point_b))
        force_b = results[element.name][1] * (pb - pa) / np.linalg.norm(pb - pa)
        for body, at, f in ((element.body_b, pb, force_b), (element.body_a, pa, -force_b)):
            if body != "ground":
                out[body] += np.concatenate([f, np.cross(at - state.r[cm.index(body)], f)])
    return out


def _balance(cm, solution, loads):
    """Residual force/moment on each body: applied + reactions (both sides of every joint)."""
    state = solution.state
    total = _applied_by_body(cm, state, loads)
    on_child = mbs.reactions(cm, solution, on="child")
    on_parent = mbs.reactions(cm, solution, on="parent")
    elements = [(j, j.point_child if j.kind == "distance" else j.point) for j in cm.joints]
    elements += [(d, d.point) for d in cm.drivers]
    for element, design_point in elements:
        sides = ((element.child, on_child[element.name]), (element.parent, on_parent[element.name]))
        for body, wrench in sides:
            if body == "ground":
                continue
            at = cm.point(state, body, cm.local(body, design_point))
            com = state.r[cm.index(body)]
            total[body] += np.concatenate([wrench[0:3], wrench[3:6] + np.cross(at - com, wrench[0:3])])
    return total


def test_driven_fourbar_balances_every_body_and_obeys_virtual_work():
    """Balance residual < 1e-9 of the load scale (solver tolerance); virtual work to 1e-9 N m."""
    m, pb = fourbar()
    m.add_driver("crank", "ground", "crank", (0, 0, 0), Z, kind="angle")
    loads = [mbs.PointLoad("rocker", pb, np.array([120.0, -40.0, 0.0]), np.array([0.0, 0.0, 3.0]))]
    cm = m.compile()
    solution = mbs.solve_statics(cm, drive=[0.7], loads=loads)
    for body, residual in _balance(cm, solution, loads).items():
        assert np.max(np.abs(residual)) < 1e-9 * 150, body
    vel = mbs.solve_velocity(cm, solution.state, [1.0]).reshape(-1)
    power = mbs.applied_forces(cm, solution.state, loads) @ vel
    torque = mbs.reactions(cm, solution)["crank"][5]  # driver torque on the crank about z
    assert torque == pytest.approx(-power, abs=1e-9)


def test_free_arm_on_a_spring_finds_the_hand_solved_equilibrium_angle():
    """Arm pinned at the origin about y, mass 2 kg at 0.5 m, spring (1000 N/m, free 0.5 m) from
    (1, 0, -0.5) to the tip (1, 0, 0). Moment balance about the pin, solved by brentq."""
    mass, k, free = 2.0, 1000.0, 0.5
    m = mbs.Model("arm")
    m.add_body("arm", mass, (0.5, 0, 0), inertia=(0.01, 0.1, 0.1))
    m.add_joint("pin", "revolute", "ground", "arm", (0, 0, 0), axis=(0, 1, 0))
    m.add_element("spring", "spring", "ground", (1, 0, -0.5), "arm", (1, 0, 0), stiffness=k, free_length=free)
    solution = mbs.solve_statics(m)

    def moment(phi):  # arm turned down by phi; moments about +y at the pin
        tip = np.array([np.cos(phi), 0.0, -np.sin(phi)])
        d = tip - np.array([1.0, 0.0, -0.5])
        force = k * (free - np.linalg.norm(d)) * d / np.linalg.norm(d)
        weight = np.array([0.0, 0.0, -mass * G])
        return np.cross(tip, force)[1] + np.cross(0.5 * tip, weight)[1]

    phi = brentq(moment, -0.3, 0.3, xtol=1e-14)
    com = solution.state.r[0]
    assert np.arctan2(-com[2], com[0]) == pytest.approx(phi, abs=1e-10)
    assert solution.force_residual < 1e-8
    pin = mbs.reactions(m, solution)["pin"]
    spring_force = mbs.element_results(m, solution.state)["spring"][1]
    # vertical balance of the arm: pin + spring + weight = 0 (Newton)
    tip = m.compile().point(solution.state, "arm", (0.5, 0, 0))
    d = tip - np.array([1.0, 0.0, -0.5])
    assert pin[2] + spring_force * d[2] / np.linalg.norm(d) - mass * G == pytest.approx(0.0, abs=1e-8)


def test_reaction_frames_rotate_the_same_wrench():
    """The child-frame reaction is the global one rotated into the child's axes (orthogonality)."""
    m, _ = fourbar()
    m.add_driver("crank", "ground", "crank", (0, 0, 0), Z, kind="angle")
    cm = m.compile()
    solution = mbs.solve_statics(cm, drive=[1.1])
    glob = mbs.reactions(cm, solution)["B"]
    local = mbs.reactions(cm, solution, frame="child")["B"]
    rot = cm.rotation(solution.state, "rocker")
    np.testing.assert_allclose(rot @ local[0:3], glob[0:3], atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(local[3:6]), np.linalg.norm(glob[3:6]), atol=1e-9)
    with pytest.raises(InputError, match="frame"):
        mbs.reactions(cm, solution, frame="body")


def test_wrong_number_of_driver_values_is_an_input_error():
    m, _ = fourbar()
    m.add_driver("crank", "ground", "crank", (0, 0, 0), Z, kind="angle")
    with pytest.raises(InputError, match="1 driver"):
        mbs.solve_statics(m, drive=[0.0, 1.0])


def test_reactions_from_a_state_and_multipliers_equal_the_solution_ones():
    """The dynamics path (a State plus multipliers) gives the same reactions as the static one."""
    m, _ = fourbar()
    m.add_driver("crank", "ground", "crank", (0, 0, 0), Z, kind="angle")
    cm = m.compile()
    solution = mbs.solve_statics(cm, drive=[0.4])
    direct = mbs.reactions(cm, solution)
    again = mbs.reactions(cm, solution.state, multipliers=solution.multipliers)
    for name, wrench in direct.items():
        np.testing.assert_array_equal(again[name], wrench)
    with pytest.raises(InputError, match="multipliers"):
        mbs.reactions(cm, solution.state)


def test_reactions_of_some_joints_are_those_of_the_full_report():
    """``only=`` reports the named joints and drivers, each the full report's wrench bit for bit (the same
    computation, the others skipped); a name the model does not have is an input error naming it."""
    m, _ = fourbar()
    m.add_driver("crank", "ground", "crank", (0, 0, 0), Z, kind="angle")
    cm = m.compile()
    solution = mbs.solve_statics(cm, drive=[0.4])
    full = mbs.reactions(cm, solution, frame="child")
    some = mbs.reactions(cm, solution, frame="child", only=("crank", cm.joints[0].name))
    assert set(some) == {"crank", cm.joints[0].name}
    for name, wrench in some.items():
        np.testing.assert_array_equal(wrench, full[name])
    with pytest.raises(InputError, match="no joint or driver spoke"):
        mbs.reactions(cm, solution, only=("spoke",))
