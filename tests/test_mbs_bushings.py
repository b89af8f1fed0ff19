"""Linear bushings against their defining law (Hooke's law per axis).

Outside reference: a body held only by a bushing and loaded at the bushing point by a constant
global force deflects by F_i / K_i on each axis without turning; loaded by a moment about one axis
it turns by M / K_r about that axis without moving (the rotation vector of a rotation about a
fixed axis is exact); a translating body feels -C v. Tolerances: the static solution is converged
to 1e-9 relative in force, so displacements agree to ~1e-12 m; 1e-10 is used.
"""

import numpy as np
import pytest

from roadload import mbs
from roadload.errors import ModelError
from roadload.mbs._bushing import bushing_wrenches

K = np.array([2.0e6, 5.0e5, 1.0e6])
KR = np.array([3.0e3, 1.0e3, 2.0e3])
C = np.array([100.0, 200.0, 300.0])


def _mounted(com=(0.1, 0.2, 0.3), point=(0.0, 0.0, 0.0)):
    m = mbs.Model("mount", gravity=(0, 0, 0))
    m.add_body("part", 4.0, com, inertia=(0.1, 0.1, 0.1))
    m.add_bushing("mount", "ground", "part", point, [*K, *KR], damping=[*C, 0.0, 0.0, 0.0], frame="global")
    return m


def test_force_at_the_bushing_point_deflects_by_f_over_k():
    force = np.array([1200.0, -800.0, 2500.0])
    m = _mounted()
    solution = mbs.solve_statics(m, loads=[mbs.PointLoad("part", (0, 0, 0), force)])
    cm = m.compile()
    np.testing.assert_allclose(solution.state.r[0] - cm.r0[0], force / K, atol=1e-10)
    np.testing.assert_allclose(solution.state.p[0], [1, 0, 0, 0], atol=1e-10)
    np.testing.assert_allclose(mbs.bushing_results(cm, solution.state)["mount"][0:3], -force, rtol=1e-9)


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_moment_turns_the_body_by_m_over_kr(axis):
    moment = np.zeros(3)
    moment[axis] = 150.0
    m = _mounted(com=(0.0, 0.0, 0.0))
    solution = mbs.solve_statics(m, loads=[mbs.PointLoad("part", (0, 0, 0), np.zeros(3), moment)])
    angle = 2 * np.arctan2(np.linalg.norm(solution.state.p[0, 1:]), solution.state.p[0, 0])
    assert angle == pytest.approx(150.0 / KR[axis], rel=1e-9)
    np.testing.assert_allclose(solution.state.r[0], 0.0, atol=1e-10)


def test_damping_opposes_the_velocity():
    cm = _mounted().compile()
    vel = np.array([[0.3, -0.2, 0.5, 0.0, 0.0, 0.0]])
    wrench = bushing_wrenches(cm.r0, cm.p0, vel, cm.bint, cm.bflt, cm.bcurves)[0]
    np.testing.assert_allclose(wrench[0:3], -C * vel[0, 0:3], rtol=1e-12)


def test_negative_stiffness_is_refused():
    m = mbs.Model("bad")
    m.add_body("part", 1.0, (0, 0, 0))
    with pytest.raises(ModelError, match="bushing 'b'"):
        m.add_bushing("b", "ground", "part", (0, 0, 0), (-1.0, 1.0, 1.0, 1.0, 1.0, 1.0), frame="global")
