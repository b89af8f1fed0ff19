"""The allocation-free time-loop kernels equal the reference kernels (a second implementation).

mbs.fastpath rewrites Phi, Phi_q, the force vector, M a and the configuration update with scalar
arithmetic; the reference is mbs.kernels / mbs.forces / mbs.integrator.mass_matrix. Random
configurations and velocities of the corner (all five constraint primitives' kinds that the
corner and a driver-angle model use); agreement to 1e-12 relative (round-off of different
operation orders).
"""

from dataclasses import replace

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from roadload import mbs, suspension
from roadload.mbs import _fastpath as fastpath
from roadload.mbs import _integrator as integrator
from roadload.mbs import _kernels as kernels
from roadload.mbs._rotation import rotate_quaternions
from roadload.suspension._simulate import corner_system

SUSP = replace(suspension.load("examples/models/front_double_wishbone.toml"), bushings={})  # rigid pivots
SYSTEM, _ = corner_system(SUSP)


def _angle_model():
    m = mbs.Model("angle")
    m.add_body("arm", 1.0, (0.3, 0.1, 0.0), inertia=(0.1, 0.2, 0.3))
    m.add_joint("pivot", "revolute", "ground", "arm", (0, 0, 0), axis=(0.2, 1.0, 0.1))
    m.add_driver("turn", "ground", "arm", (0, 0, 0), (0.2, 1.0, 0.1), kind="angle")
    return m.compile()


@settings(max_examples=50, deadline=None)
@given(st.integers(0, 2**31 - 1))
def test_constraints_forces_and_mass_action_match_the_reference(seed):
    rng = np.random.default_rng(seed)
    for cm in (SYSTEM.model, _angle_model()):
        nb = cm.nb
        r = cm.r0 + 0.02 * rng.standard_normal((nb, 3))
        p = rotate_quaternions(cm.p0, 0.3 * rng.standard_normal((nb, 3)))
        vel = rng.standard_normal((nb, 6))
        drive = rng.standard_normal(max(1, len(cm.drivers))) * 0.01
        frames = np.zeros((nb, 3, 3))
        fastpath.frames_into(p, frames)
        phi, jac = np.zeros(cm.m), np.zeros((cm.m, 6 * nb))
        fastpath.constraints_into(r, frames, cm.pint, cm.pflt, drive, phi, jac, np.zeros((12, 3)))
        assert np.allclose(phi, kernels.constraint_values(r, p, cm.pint, cm.pflt, drive, cm.m), rtol=1e-12,
                           atol=1e-13)
        assert np.allclose(jac, kernels.constraint_jacobian(r, p, cm.pint, cm.pflt, cm.m), rtol=1e-12,
                           atol=1e-13)
        acc = rng.standard_normal(6 * nb)
        out = np.zeros(6 * nb)
        fastpath.mass_action_into(frames, cm.masses, cm.inertias, acc, out)
        assert np.allclose(out, integrator.mass_matrix(frames, cm.masses, cm.inertias) @ acc, rtol=1e-12)
        dq = 0.1 * rng.standard_normal(6 * nb)
        r1, p1 = np.zeros_like(r), np.zeros_like(p)
        fastpath.increment_into(r, p, dq, r1, p1)
        r2, p2 = kernels.apply_increment(r, p, dq)
        assert np.allclose(r1, r2, atol=1e-15) and np.allclose(p1, p2, atol=1e-15)
        if cm is not SYSTEM.model:
            continue
        q = np.zeros(6 * nb)
        integrator.forces_into(r, frames, vel, SYSTEM.tabs, np.zeros(1), np.zeros(1), q, np.zeros((12, 3)))
        ref = (mbs._forces.element_forces(r, p, vel, cm.fint, cm.fflt)
               + mbs._forces.gravity_forces(cm.masses, cm.gravity))
        for b in range(nb):
            jg = frames[b] @ cm.inertias[b] @ frames[b].T
            ref[6 * b + 3:6 * b + 6] -= np.cross(vel[b, 3:6], jg @ vel[b, 3:6])
        assert np.allclose(q, ref, rtol=1e-12, atol=1e-9)


def _dense_reactions(jac, lam):
    """Phi_q^T lambda over every entry of the dense Jacobian, each column's rows in order."""
    out = np.zeros(jac.shape[1])
    for row in range(jac.shape[0]):
        for c in range(jac.shape[1]):
            out[c] += jac[row, c] * lam[row]
    return out


def _dense_velocity_residual(jac, v, pint, drive_vel):
    """max |Phi_q v - nu| over every entry of each dense row, its columns in order."""
    worst = 0.0
    for k in range(pint.shape[0]):
        for row in range(pint[k, 3], pint[k, 3] + kernels.ROWS[int(pint[k, 0])]):
            acc = 0.0
            for c in range(jac.shape[1]):
                acc += jac[row, c] * v[c]
            if pint[k, 4] >= 0:
                acc -= drive_vel[pint[k, 4]]
            worst = max(worst, abs(acc))
    return worst


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 2**31 - 1))
def test_the_jacobian_rows_reactions_and_velocity_residual_equal_the_dense_ones_to_the_bit(seed):
    # constraints_into writes only the columns of each row's bodies (the rest of jac keeps its zeros), and
    # _reactions / _monitor skip the entries it writes as zeros: the reference is the dense matrix from
    # zeros (kernels.constraint_jacobian, to round-off) and the dense sums over every entry, in the same
    # order: equal to the bit (an added +-0 leaves such a sum unchanged)
    rng = np.random.default_rng(seed)
    for cm in (SYSTEM.model, _angle_model()):
        nb, m = cm.nb, cm.m
        jac = np.zeros((m, 6 * nb))
        phi = np.zeros(m)
        for _ in range(2):  # the second state into the Jacobian the first filled
            r = cm.r0 + 0.02 * rng.standard_normal((nb, 3))
            p = rotate_quaternions(cm.p0, 0.3 * rng.standard_normal((nb, 3)))
            frames = np.zeros((nb, 3, 3))
            fastpath.frames_into(p, frames)
            drive = rng.standard_normal(max(1, len(cm.drivers))) * 0.01
            fastpath.constraints_into(r, frames, cm.pint, cm.pflt, drive, phi, jac, np.zeros((12, 3)))
            fresh, phi_fresh = np.zeros_like(jac), np.zeros(m)
            fastpath.constraints_into(r, frames, cm.pint, cm.pflt, drive, phi_fresh, fresh, np.zeros((12, 3)))
            assert np.array_equal(jac, fresh) and np.array_equal(phi, phi_fresh)
            assert np.allclose(jac, kernels.constraint_jacobian(r, p, cm.pint, cm.pflt, m), rtol=1e-12,
                               atol=1e-13)
            lam = rng.standard_normal(m) * 10.0 ** rng.uniform(-3, 4, m)
            out = np.full(6 * nb, np.nan)
            integrator._reactions(jac, lam, cm.pint, out)
            assert out.tobytes() == _dense_reactions(jac, lam).tobytes()
            v = rng.standard_normal((nb, 6))
            drive_vel = rng.standard_normal(max(1, len(cm.drivers)))
            row = np.zeros(4)
            integrator._monitor(phi, v, jac, cm.pint, m, drive_vel, row, 3)
            assert row[0] == np.max(np.abs(phi)) and row[2] == 3
            assert row[1] == _dense_velocity_residual(jac, v.reshape(-1), cm.pint, drive_vel)
