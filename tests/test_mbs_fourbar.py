"""A four-bar linkage through the 3-D engine against the closed-form (Freudenstein) solution.

Outside reference: the Freudenstein equation of the planar four-bar as solved in closed form in
R. L. Norton, *Design of Machinery*, 5th ed., eq. 4.10 (open and crossed branches). The spatial
model is the classic non-redundant R-S-U-R chain (revolute, spherical, universal, revolute:
5 + 3 + 4 + 5 = 17 equations on 3 bodies, one dof), so it moves exactly as the planar linkage.
The all-revolute version of the same linkage is the textbook over-constrained case: Gruebler
gives 6*3 - 20 = -2, the real mobility is 1, so exactly three equations must be named redundant.
"""

import numpy as np
import pytest

from roadload import mbs
from roadload.errors import AssemblyError, ModelError

A, B, C, D = 0.10, 0.35, 0.30, 0.40  # crank, coupler, rocker, ground link (m): Grashof crank-rocker
THETA2_DESIGN = np.radians(60.0)
Z = (0.0, 0.0, 1.0)


def freudenstein(theta2, a=A, b=B, c=C, d=D):
    """Both rocker angles theta4 (open, crossed) for crank angle theta2 (Norton eq. 4.10)."""
    k1, k2, k3 = d / a, d / c, (a**2 - b**2 + c**2 + d**2) / (2 * a * c)
    aa = np.cos(theta2) - k1 - k2 * np.cos(theta2) + k3
    bb = -2 * np.sin(theta2)
    cc = k1 - (k2 + 1) * np.cos(theta2) + k3
    root = np.sqrt(bb**2 - 4 * aa * cc)
    return 2 * np.arctan2(-bb - root, 2 * aa), 2 * np.arctan2(-bb + root, 2 * aa)


def fourbar(joint_at_b="universal", a=A, theta4=None):
    theta4 = freudenstein(THETA2_DESIGN, a=a)[0] if theta4 is None else theta4
    o2, o4 = np.zeros(3), np.array([D, 0.0, 0.0])
    pa = a * np.array([np.cos(THETA2_DESIGN), np.sin(THETA2_DESIGN), 0.0])
    pb = o4 + C * np.array([np.cos(theta4), np.sin(theta4), 0.0])
    m = mbs.Model("fourbar")
    m.add_body("crank", 1.0, (o2 + pa) / 2, inertia=(1e-3, 1e-3, 1e-3))
    m.add_body("coupler", 2.0, (pa + pb) / 2, inertia=(1e-2, 1e-2, 1e-2))
    m.add_body("rocker", 1.5, (pb + o4) / 2, inertia=(1e-2, 1e-2, 1e-2))
    m.add_joint("O2", "revolute", "ground", "crank", o2, axis=Z)
    if joint_at_b == "universal":
        m.add_joint("A", "spherical", "crank", "coupler", pa)
        coupler_pin = np.cross(Z, pb - pa)
        m.add_joint("B", "universal", "coupler", "rocker", pb, axis=coupler_pin, axis_child=Z)
    else:
        m.add_joint("A", "revolute", "crank", "coupler", pa, axis=Z)
        m.add_joint("B", "revolute", "coupler", "rocker", pb, axis=Z)
    m.add_joint("O4", "revolute", "ground", "rocker", o4, axis=Z)
    return m, pb


def test_rsur_fourbar_follows_freudenstein_over_a_full_crank_turn():
    """Rocker angle over 360 deg of crank against Norton eq. 4.10 (open branch).

    Tolerance 1e-8 rad: the position is solved to |Phi| < 1e-10 m and the linkage is far from
    its toggle positions (transmission angle within 30..150 deg for these lengths).
    """
    m, pb = fourbar()
    m.add_driver("crank", "ground", "crank", (0, 0, 0), Z, kind="angle")
    cm = m.compile()
    report = mbs.check_model(cm)
    assert (report.gruebler, report.dof, report.drivers) == (1, 1, 1)
    turns = np.linspace(0.0, 2 * np.pi, 73)
    states = mbs.sweep_positions(cm, turns[:, None])
    local_b = cm.local("rocker", pb)
    for s, state in zip(turns, states, strict=True):
        tip = cm.point(state, "rocker", local_b)
        theta4 = np.arctan2(tip[1], tip[0] - D)
        expected = freudenstein(THETA2_DESIGN + s)[0]
        assert abs(np.angle(np.exp(1j * (theta4 - expected)))) < 1e-8
        assert abs(tip[2]) < 1e-10  # stays planar


def test_velocity_of_rocker_matches_derivative_of_closed_form():
    """omega4 / omega2 against a central difference of the Freudenstein solution (h = 1e-6 rad,
    truncation ~1e-12): the velocity solution Phi_q v = nu is checked independently."""
    m, _ = fourbar()
    m.add_driver("crank", "ground", "crank", (0, 0, 0), Z, kind="angle")
    cm = m.compile()
    state = mbs.solve_kinematics(m, [0.3])
    vel = mbs.solve_velocity(cm, state, [1.0])
    h = 1e-6
    t2 = THETA2_DESIGN + 0.3
    ratio = (freudenstein(t2 + h)[0] - freudenstein(t2 - h)[0]) / (2 * h)
    assert vel[cm.index("rocker"), 5] == pytest.approx(ratio, abs=1e-8)
    assert vel[cm.index("crank"), 5] == pytest.approx(1.0, abs=1e-12)


def test_all_revolute_fourbar_names_three_redundant_equations():
    """Gruebler -2 vs rank mobility 1: three equations of the closing joint O4 are redundant."""
    m, _ = fourbar(joint_at_b="revolute")
    report = mbs.degrees_of_freedom(m)
    assert report.gruebler == -2
    assert report.dof == 1
    assert len(report.redundant) == 3
    assert {joint for joint, _ in report.redundant} == {"O4"}
    with pytest.raises(ModelError) as err:
        mbs.check_model(m, fully_driven=False)
    for joint, eq in report.redundant:
        assert f"{joint} equation '{eq}'" in str(err.value)


def test_the_design_mobility_report_follows_a_changed_model():
    """The design position's report is taken once per compiled model; a joint added afterwards compiles a new
    model, whose report counts it (the hand count: a second pin at O4 repeats its five equations)."""
    m, _ = fourbar()
    before = mbs.degrees_of_freedom(m)
    assert mbs.degrees_of_freedom(m) is before and before.redundant == () and before.dof == 1
    m.add_joint("O4_again", "revolute", "ground", "rocker", np.array([D, 0.0, 0.0]), axis=Z)
    after = mbs.degrees_of_freedom(m)
    assert after is not before
    assert after.joint_equations == before.joint_equations + 5 and len(after.redundant) == 5
    assert {name for name, _ in after.redundant} <= {"O4", "O4_again"}


def test_under_and_over_driven_are_model_errors():
    m, _ = fourbar()
    with pytest.raises(ModelError, match="under-driven: 1 degree"):
        mbs.solve_kinematics(m, [])
    m.add_driver("crank", "ground", "crank", (0, 0, 0), Z, kind="angle")
    m.add_driver("rocker", "ground", "rocker", (D, 0, 0), Z, kind="angle")
    with pytest.raises(ModelError, match="rocker"):
        mbs.solve_kinematics(m, [0.0, 0.0])


def test_crank_of_a_non_grashof_linkage_locks_up_with_the_driver_value():
    """With a 0.30 m crank (s + l = 0.7 > p + q = 0.65: no link turns fully) the crank reaches a
    toggle position; the sweep must stop with an AssemblyError naming the driver value."""
    m, _ = fourbar(a=0.30)
    m.add_driver("crank", "ground", "crank", (0, 0, 0), Z, kind="angle")
    cm = m.compile()
    with pytest.raises(AssemblyError, match=r"crank=\d"):
        mbs.sweep_positions(cm, np.linspace(0, np.pi, 37)[:, None])


def test_time_driven_crank_accelerations_match_the_closed_form():
    """A crank driven by theta(t) = 0.4 t + 0.3 sin(2 t): rocker angular velocity and acceleration
    from Phi_q v = nu and Phi_q v' = gamma against central differences of Freudenstein's solution
    in time (h = 1e-4 s: truncation ~h^2 ~ 1e-8, round-off ~1e-16/h^2 ~ 1e-8; tolerance 1e-6)."""
    m, _ = fourbar()

    def theta(t):
        return 0.4 * t + 0.3 * np.sin(2 * t)

    m.add_driver("crank", "ground", "crank", (0, 0, 0), Z, kind="angle", function=theta,
                 velocity=lambda t: 0.4 + 0.6 * np.cos(2 * t), acceleration=lambda t: -1.2 * np.sin(2 * t))
    cm = m.compile()
    mbs.check_model(cm)
    rocker = cm.index("rocker")
    state = None
    for t in (0.0, 0.7, 1.9):
        state, vel, acc = mbs.solve_motion(cm, t, state)
        h = 1e-4
        angles = [freudenstein(THETA2_DESIGN + theta(t + k * h))[0] for k in (-1, 0, 1)]
        rate = (angles[2] - angles[0]) / (2 * h)
        accel = (angles[2] - 2 * angles[1] + angles[0]) / h**2
        assert vel[rocker, 5] == pytest.approx(rate, abs=1e-6)
        assert acc[rocker, 5] == pytest.approx(accel, abs=1e-6)
        assert np.max(np.abs(acc[:, 0:3][:, 2])) < 1e-9  # planar: no out-of-plane acceleration
