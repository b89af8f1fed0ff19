"""Analytic constraint Jacobians and acceleration right sides against finite differences.

Outside reference: the definition of the derivative. For every joint type and both driver types,
at random (not necessarily assembled) configurations:

* ``Phi_q`` column k against the central difference ``(Phi(q + h e_k) - Phi(q - h e_k)) / 2h``
  with the increment applied as the engine applies it (delta r, global rotation delta pi);
  h = 1e-6, so the truncation error is ~h^2 |Phi'''| ~ 1e-12 and round-off ~1e-16/h ~ 1e-10:
  tolerance 1e-7 (relative to the largest entry, at least 1).
* ``gamma`` against minus the second central difference of Phi along the motion with constant
  velocities (r(t) = r + t r', A(t) = exp(t omega~) A), which has v' = 0 so that
  d2Phi/dt2 = Phi_q v' - gamma = -gamma; h = 1e-4: truncation ~h^2 ~ 1e-8, round-off
  ~1e-16/h^2 ~ 1e-8: tolerance 1e-5.
"""

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from roadload import mbs
from roadload.mbs import _kernels as kernels
from roadload.mbs._rotation import rotate_quaternions

KINDS = ["spherical", "universal", "revolute", "cylindrical", "translational", "inline", "fixed",
         "distance", "driver_point", "driver_angle"]


def _two_body_model(kind: str, rng) -> mbs.Model:
    m = mbs.Model(kind)
    m.add_body("a", mass=1.0, center_of_mass=rng.normal(size=3))
    m.add_body("b", mass=1.0, center_of_mass=rng.normal(size=3))
    point = rng.normal(size=3)
    axis = rng.normal(size=3)
    if kind == "universal":
        other = np.cross(axis, rng.normal(size=3))
        m.add_joint("j", kind, "a", "b", point, axis=axis, axis_child=other)
    elif kind == "distance":
        m.add_joint("j", kind, "a", "b", point, point_child=point + rng.normal(size=3))
    elif kind == "driver_point":
        m.add_driver("j", "a", "b", point, axis)
    elif kind == "driver_angle":
        m.add_driver("j", "a", "b", point, axis, kind="angle")
    else:
        m.add_joint("j", kind, "a", "b", point, axis=axis)
    return m


def _random_state(cm, rng, spread=0.4):
    r = cm.r0 + spread * rng.normal(size=cm.r0.shape)
    p = rotate_quaternions(cm.p0, spread * rng.normal(size=(cm.nb, 3)))
    return r, p


@pytest.mark.parametrize("kind", KINDS)
@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_jacobian_matches_finite_differences(kind, seed):
    """Phi_q of every joint type against central differences of Phi (definition of the derivative)."""
    rng = np.random.default_rng(seed)
    cm = _two_body_model(kind, rng).compile()
    r, p = _random_state(cm, rng)
    drive = rng.normal(size=len(cm.drivers))
    jac = kernels.constraint_jacobian(r, p, cm.pint, cm.pflt, cm.m)
    h = 1e-6
    numeric = np.empty_like(jac)
    for k in range(6 * cm.nb):
        dq = np.zeros(6 * cm.nb)
        dq[k] = h
        rp, pp = kernels.apply_increment(r, p, dq)
        rm, pm = kernels.apply_increment(r, p, -dq)
        phi_p = kernels.constraint_values(rp, pp, cm.pint, cm.pflt, drive, cm.m)
        phi_m = kernels.constraint_values(rm, pm, cm.pint, cm.pflt, drive, cm.m)
        numeric[:, k] = (phi_p - phi_m) / (2 * h)
    scale = max(1.0, np.max(np.abs(jac)))
    np.testing.assert_allclose(jac, numeric, atol=1e-7 * scale, rtol=0)


@pytest.mark.parametrize("kind", KINDS)
@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
@example(seed=659)  # near a singular angle of driver_angle: the case the extrapolations below are for
def test_gamma_matches_second_difference(kind, seed):
    """gamma = -d2Phi/dt2 along a constant-velocity motion (v' = 0), and Phi_q v = dPhi/dt."""
    rng = np.random.default_rng(seed)
    cm = _two_body_model(kind, rng).compile()
    r, p = _random_state(cm, rng)
    vel = rng.normal(size=(cm.nb, 6))
    drive = rng.normal(size=len(cm.drivers))
    gamma = kernels.acceleration_rhs(r, p, vel, cm.pint, cm.pflt, np.zeros(len(cm.drivers)), cm.m)
    jac = kernels.constraint_jacobian(r, p, cm.pint, cm.pflt, cm.m)

    def phi_at(t):
        rt = r + t * vel[:, 0:3]
        pt = rotate_quaternions(p, t * vel[:, 3:6].copy())
        return kernels.constraint_values(rt, pt, cm.pint, cm.pflt, drive, cm.m)

    def second_difference(h):
        return (phi_at(h) - 2 * phi_at(0.0) + phi_at(-h)) / h**2

    def first_difference(h):
        return (phi_at(h) - phi_at(-h)) / (2 * h)

    h = 1e-4
    # Richardson extrapolation cancels the h^2 truncation term, which near a singular angle
    # (atan2 of a short projection) reached 4e-4 of gamma at h = 1e-4 (hypothesis, seed 659), and
    # 1.3e-4 of the largest gamma in the first difference at the same seed; what remains is O(h^4) and
    # the round-off of about eps |Phi| / h^2 (eps |Phi| / h in the first difference).
    second = (4.0 * second_difference(h / 2) - second_difference(h)) / 3.0
    first = (4.0 * first_difference(h / 2) - first_difference(h)) / 3.0
    scale = max(1.0, np.max(np.abs(gamma)))
    np.testing.assert_allclose(-gamma, second, atol=1e-5 * scale, rtol=0)
    np.testing.assert_allclose(jac @ vel.reshape(-1), first, atol=1e-6 * scale, rtol=0)


def test_ground_joint_has_no_ground_columns():
    """A joint to the ground constrains only the body: its Jacobian has 6 columns (one body)."""
    m = mbs.Model("g")
    m.add_body("a", mass=1.0, center_of_mass=(1, 0, 0))
    m.add_joint("j", "revolute", "ground", "a", (0, 0, 0), axis=(0, 0, 1))
    cm = m.compile()
    jac = kernels.constraint_jacobian(cm.r0, cm.p0, cm.pint, cm.pflt, cm.m)
    assert jac.shape == (5, 6)
    assert np.linalg.matrix_rank(jac) == 5
