"""The iteration matrix's element-local finite-difference tangent against the whole-vector one.

roadload.mbs._integrator._tangent perturbs one body at a time and evaluates only the elements and
joints touching it (roadload.mbs._incidence). The independent second method here is the plain
forward difference of the whole force vector Q and of Phi_q^T lambda, one coordinate at a time
over all 2 x 6 nb coordinates (the engine's tangent before the local one), built from the same
kernels: the two must agree to the round-off of the differences.

Tolerance: both take the same perturbations (1e-7 of a position or rotation, 1e-6 m/s or rad/s of a
velocity), so they differ only by round-off. The whole-vector difference subtracts two values of a
body's total force and reaction, each a sum rounded to ~2.2e-16 of its largest terms (``scale``: the
largest |Q| or row of |Phi_q|^T |lambda|); the local one sums fewer terms. An entry may then differ by
a few times 2.2e-16 scale / eps. Bound: 50 x 2.2e-16 x scale x (bp / 1e-7 + gp / 1e-6), with bp and gp
the weights of K and C in S (1e-8 to 1e-3 here, against entries of 1e2-1e8 of a stiffness or damping
times its weight: the test fails on any missing or double-counted element). The reference keeps the
unperturbed bodies' Euler parameters as they are (the engine's whole-vector increment renormalised
them all, a 1e-16 change of every frame that a slipping tyre's slip stiffness turns into 1e-10 N of
noise on every column: 1e-3 of an entry, larger than the bound, and no property of the tangent).
"""

from pathlib import Path

import numpy as np
import pytest

from roadload.mbs import _fastpath as fastpath
from roadload.mbs import _integrator as integrator
from roadload.mbs import _kernels as kernels
from roadload.mbs._inertia import mass_matrix_from_frames
from roadload.mbs._timeloop import TimeLoop

ROOT = Path(__file__).resolve().parents[1]


def whole_tangent(r, p, vel, lam, mm, pint, pflt, m, tabs, road_z, road_v, gp, bp):
    """S by forward differences of the whole force vector and of Phi_q^T lambda, one coordinate at a
    time (every element evaluated for every column)."""
    nb = r.shape[0]
    n = 6 * nb
    s = np.zeros((n + m, n + m))
    eps_q, eps_v = 1e-7, 1e-6
    frames0 = kernels.body_frames(p)
    t = np.zeros((12, 3))
    no_drive = np.zeros(max(1, m))
    jac = np.zeros((m, n))
    phi = np.zeros(m)
    fastpath.constraints_into(r, frames0, pint, pflt, no_drive, phi, jac, t)
    q0 = np.zeros(n)
    integrator.forces_into(r, frames0, vel, tabs, road_z, road_v, q0, t)
    jtl0 = jac.T @ lam
    r1, p1, frames1, q1, jac1 = r.copy(), p.copy(), frames0.copy(), np.zeros(n), np.zeros((m, n))
    for c in range(n):
        dq = np.zeros(n)
        dq[c] = eps_q
        fastpath.increment_into(r, p, dq, r1, p1)
        others = np.arange(nb) != c // 6
        p1[others] = p[others]  # increment_into renormalises every body's Euler parameters: keep them as they were
        fastpath.frames_into(p1, frames1)
        fastpath.constraints_into(r1, frames1, pint, pflt, no_drive, phi, jac1, t)
        integrator.forces_into(r1, frames1, vel, tabs, road_z, road_v, q1, t)
        s[:n, c] = mm[:, c] + bp * ((jac1.T @ lam - q1) - (jtl0 - q0)) / eps_q
        vel1 = vel.copy()
        vel1.reshape(-1)[c] += eps_v
        integrator.forces_into(r, frames0, vel1, tabs, road_z, road_v, q1, t)
        s[:n, c] += gp * (q0 - q1) / eps_v
    s[:n, n:] = jac.T
    s[n:, :n] = jac
    return s, max(np.max(np.abs(q0)), np.max(np.abs(jac).T @ np.abs(lam)))


def _compare(system, r, p, vel, lam, road_z, road_v):
    cm = system.model
    r, p, vel = (np.ascontiguousarray(x, dtype=float) for x in (r, p, vel))
    n = 6 * cm.nb
    mm = mass_matrix_from_frames(kernels.body_frames(p), system.tabs[0], system.tabs[1])
    jac = kernels.constraint_jacobian(r, p, cm.pint, cm.pflt, cm.m)
    q0 = integrator.applied(r, p, vel, system.tabs, road_z, road_v)
    h, rho = 1e-3, 0.8
    am, af, beta, gamma = integrator.alpha_parameters(rho)
    gp = h * gamma * (1.0 - af) / (1.0 - am)
    bp = h * h * beta * (1.0 - af) / (1.0 - am)
    for g, b in ((gp, bp), (0.0, 1.0)):  # the time loop's weights, and the statics' (K alone)
        local = integrator._tangent(r, p, vel, lam, mm, jac, q0, cm.pint, cm.pflt, cm.m, system.tabs,
                                    road_z, road_v, g, b)
        whole, scale = whole_tangent(r, p, vel, lam, mm, cm.pint, cm.pflt, cm.m, system.tabs, road_z, road_v,
                                     g, b)
        bound = 50 * 2.2e-16 * scale * (b / 1e-7 + g / 1e-6)
        assert np.max(np.abs(local - whole)) < bound
        assert np.max(np.abs(whole[:n, :n] - mm)) > 1e6 * bound  # the forces' part is there to compare
    return local


def _car_running(level: bool = False):
    """The full car 0.2 s into a run on the Belgian block (or a level road): (system, state, velocities,
    multipliers, the inputs row, the loop)."""
    from roadload import car
    from roadload.car._drive import _rolling_velocity, start_on_road
    from roadload.car._roads import belgian_block_surface, event_surface
    from roadload.mbs._timeloop import TimeLoop

    vehicle = car.build_vehicle(car.load_vehicle(ROOT / "examples" / "models" / "vehicle_saloon.toml"))
    road = (event_surface(12.0, 0.01, [], 1.56, lead_in=4.5) if level
            else belgian_block_surface(12.0, 0.01, 1, 1.56, x0=0.5, lead_in=4.5)).surface()
    system = vehicle.dynamic_system(road)
    statics = start_on_road(vehicle, road)
    zeros = np.zeros((2, system.n_drivers))
    torques = len(system.torques)
    loop, _, _ = TimeLoop.start(system, 1e-3, (zeros, zeros, zeros), None, np.zeros((2, torques)),
                                state=statics.state, equilibrate=False,
                                velocity=_rolling_velocity(vehicle, system.model, 8.0, statics.wheel_loads))
    steps = 200
    loop.advance((np.zeros((steps, system.n_drivers)),) * 2, None, np.full((steps, torques), 30.0))
    state, vel = loop.current_state()
    lam = loop._state[5].copy()
    vel = vel + np.random.default_rng(1).normal(0.0, 0.05, vel.shape)
    inputs = np.zeros(system.n_inputs)
    inputs[max(1, len(system.tyres)):] = 30.0  # the wheel torques' column
    return system, state, vel, lam, inputs, loop


def test_local_tangent_of_the_car_equals_the_whole_vector_one():
    """The full car (18 bodies, 94 rows: corners, rack, anti-roll bars, four MF 6.1 rolling tyres on the
    Belgian block, wheel torques) at a state of its run, velocities perturbed so that the tyres slip
    (the slip forces' damping) and the multipliers of the run (the geometric stiffness)."""
    system, state, vel, lam, inputs, loop = _car_running()
    _compare(system, state.r, state.p, vel, lam, inputs, np.zeros(system.n_inputs))
    # and as the loop iterates: the tyres' transient slip over a 1 ms step from the run's memory (outside a
    # block the tables give the steady-state slips, which the comparison above saw)
    from roadload.mbs._rolling import MEM_COL, MEMORY, STEP_COL

    rflt = system.tabs[14]
    rflt[:, STEP_COL] = 1e-3
    rflt[:, MEM_COL:MEM_COL + MEMORY] = loop.tyre_memory()
    try:
        _compare(system, state.r, state.p, vel, lam, inputs, np.zeros(system.n_inputs))
    finally:
        rflt[:, STEP_COL] = 0.0


def test_local_tangent_of_a_corner_on_bushings_curves_and_a_vertical_tyre():
    """The example double wishbone on its bushings (progressive radial curves), with the model file's
    damper, jounce bumper and rebound stop as force curves and a vertical point-follower tyre in
    contact (the road 5 mm above the wheel's static contact), at its static state with random
    velocities and multipliers."""
    from roadload import suspension
    from roadload.mbs._dynamics import equilibrium
    from roadload.suspension._simulate import corner_system

    model = suspension.load(ROOT / "examples" / "models" / "front_double_wishbone_bushings.toml")
    system, _ = corner_system(model, "left", travel="road", tyre=(2.5e5, 200.0))
    assert len(system.curve_elements) >= 3 and system.model.bint.shape[0] >= 2 and len(system.tyres) == 1
    road = np.array([[0.005, 0.005]])[:, : system.n_inputs]
    state, lam = equilibrium(system, np.zeros(max(1, system.n_drivers)), road0=(road[0], road[0]))
    rng = np.random.default_rng(2)
    vel = rng.normal(0.0, 0.3, (system.model.nb, 6))
    lam = lam * (1.0 + 0.1 * rng.standard_normal(lam.shape))
    local = _compare(system, state.r, state.p, vel, lam, road[0], np.full(system.n_inputs, 0.1))
    assert np.all(np.isfinite(local))


def test_point_follower_tyre_columns_follow_their_road_input():
    """Two vertical tyres on one body read their own road columns in the local tangent (the sliced
    tables renumber the tyres): a block on two point followers of different stiffness, the roads at
    different heights, against the whole-vector tangent."""
    from roadload import mbs
    from roadload.mbs._dynamics import DynamicSystem
    from roadload.mbs._force_curves import Tyre

    m = mbs.Model("block")
    m.add_body("block", 300.0, (0.0, 0.0, 0.3), inertia=(10.0, 20.0, 25.0))
    m.add_body("other", 30.0, (1.0, 0.0, 0.3), inertia=(1.0, 1.0, 1.0))
    m.add_joint("hinge", "revolute", "block", "other", (0.5, 0.0, 0.3), axis=(0.0, 1.0, 0.0))
    tyres = [Tyre("t0", "other", (1.0, 0.0, 0.3), 0.3, 2e5, 300.0),
             Tyre("t1", "block", (0.0, 0.5, 0.3), 0.3, 1e5, 100.0),
             Tyre("t2", "block", (0.0, -0.5, 0.3), 0.3, 3e5, 500.0)]
    system = DynamicSystem.build(m, tyres=tyres)
    state = system.model.initial_state()
    vel = np.random.default_rng(3).normal(0.0, 0.2, (2, 6))
    lam = np.random.default_rng(4).normal(0.0, 1e3, system.model.m)
    _compare(system, state.r, state.p, vel, lam, np.array([0.01, 0.004, 0.02]), np.array([0.1, -0.2, 0.3]))



def _turned(p, b, turn):
    """Euler parameters with body b's row quat(turn) (x) p[b], the others as they are."""
    out = p.copy()
    fastpath.increment_body_into(np.zeros((p.shape[0], 3)), p, b, 0.0, 0.0, 0.0, turn[0], turn[1], turn[2],
                                 np.zeros((p.shape[0], 3)), out)
    return out


def _rolling_arrays():
    """The car rolling on a level road (:func:`_car_running`) as the kernels take it: (system, compiled model,
    r, p, velocities, multipliers, the inputs row), the arrays contiguous float64."""
    system, state, vel, lam, inputs, _ = _car_running(level=True)
    r, p, vel = (np.ascontiguousarray(a, dtype=float) for a in (state.r, state.p, vel))
    return system, system.model, r, p, vel, lam, inputs


def test_turned_tangent_is_the_derivative_along_the_step_increment():
    """The time loop's iteration matrix is taken with respect to the step's increments: the iterate is
    p = quat(delta pi) (x) p_n (a Lie-group update), so d(delta pi) turns a body by J_l(delta pi) d(delta pi)
    (Bruls, Cardona & Arnold 2012). Second method: the forward difference through that update itself,
    quat(delta pi + eps e_k) (x) p_n, of the constraints and of Phi_q^T lambda - Q, on the car rolling
    on a level road (a smooth surface: on the pave a contact's reading point crosses the grid's cells,
    where a difference along a direction 1.5 % apart is no longer the same number) with every body
    turned by a random increment of 0.03 rad (a wheel's turn in a 1 ms step at 30 km/h).

    Tolerance: the tangent perturbs the iterate by quat(eps J_l e_k), the reference by the update of
    delta pi + eps e_k; the two rotations differ at second order, eps |delta pi| / 2 relative (1.5e-9
    with eps = 1e-7), and both differences carry the round-off of the comparison above (50 x 2.2e-16
    x scale / eps, scale the largest force or reaction). 1e-6 of each column's largest entry plus that
    bound holds both with margin, against a 1.5 % (|delta pi| / 2) error of the rotation columns
    without J_l, which the test also shows."""
    system, cm, r, p_n, vel, lam, inputs = _rolling_arrays()
    nb, m = cm.nb, cm.m
    n = 6 * nb
    tabs, zero = system.tabs, np.zeros(system.n_inputs)
    rng = np.random.default_rng(5)
    turn = rng.normal(0.0, 1.0, (nb, 3))
    turn *= 0.03 / np.linalg.norm(turn, axis=1)[:, None]
    p = p_n.copy()
    for b in range(nb):
        p = _turned(p, b, turn[b])
    t = np.zeros((12, 3))

    def residual(p_at):
        frames = kernels.body_frames(p_at)
        jac, phi, q = np.zeros((m, n)), np.zeros(m), np.zeros(n)
        fastpath.constraints_into(r, frames, cm.pint, cm.pflt, np.zeros(max(1, m)), phi, jac, t)
        integrator.forces_into(r, frames, vel, tabs, inputs, zero, q, t)
        return np.concatenate((jac.T @ lam - q, phi)), jac

    base, jac = residual(p)
    q0 = integrator.applied(r, p, vel, tabs, inputs, zero)
    args = (r, p, vel, lam, np.zeros((n, n)), jac, q0, cm.pint, cm.pflt, m, tabs, inputs, zero, 0.0, 1.0)
    turned = integrator._tangent_turned(*args, turn)
    plain = integrator._tangent(*args)
    eps = 1e-7
    roundoff = 50 * 2.2e-16 * max(np.max(np.abs(q0)), np.max(np.abs(jac).T @ np.abs(lam))) / eps
    worst = worst_plain = 0.0
    for b in range(nb):
        p_b = p.copy()
        for k in range(3):
            step = turn[b].copy()
            step[k] += eps
            p_b[b] = _turned(p_n, b, step)[b]
            column = (residual(p_b)[0] - base) / eps
            c = 6 * b + 3 + k
            got = np.concatenate((turned[:n, c], turned[n:, c]))
            size = 1e-6 * np.max(np.abs(column)) + roundoff
            worst = max(worst, np.max(np.abs(got - column)) / size)
            worst_plain = max(worst_plain, np.max(np.abs(np.concatenate((plain[:n, c], plain[n:, c])) - column))
                              / size)
    assert worst < 1.0
    assert worst_plain > 100.0  # without J_l the columns are off by ~|delta pi| / 2: the check can fail
    # the translation columns and the velocity part are those of the plain tangent
    same = np.r_[np.concatenate([np.arange(6 * b, 6 * b + 3) for b in range(nb)]), np.arange(n, n + m)]
    assert np.array_equal(turned[:, same], plain[:, same])


def test_refreshed_matrix_at_the_tangent_state_is_the_tangent():
    """The time loop's partial refresh (roadload.mbs._integrator._refreshed) keeps the last tangent's
    stiffness and damping part and takes the mass matrix and the constraint blocks (Phi_q J_l, Phi_q^T)
    at the current iterate. Second method: the full turned tangent at one state; given that tangent's own
    stiffness part (S less M) and the same state, the refresh must give the same matrix.

    Tolerance: the force block is (M + (S - M)), one rounding of each entry's larger term; the
    constraint rows are Phi_q J_l in one product where the tangent adds Phi_q (J_l - I) to Phi_q, a
    rounding of each of three terms. 8 ulp (8 x 2.2e-16) of each entry's magnitude, or of the largest
    of its terms, holds both; a missing block or J_l, or a transposed block, is off by O(1) of the entry."""
    system, cm, r, p, vel, lam, inputs = _rolling_arrays()
    nb, m = cm.nb, cm.m
    n = 6 * nb
    tabs, zero = system.tabs, np.zeros(system.n_inputs)
    rng = np.random.default_rng(7)
    turn = rng.normal(0.0, 0.01, (nb, 3))
    frames = kernels.body_frames(p)
    jac, phi = np.zeros((m, n)), np.zeros(m)
    fastpath.constraints_into(r, frames, cm.pint, cm.pflt, np.zeros(max(1, m)), phi, jac, np.zeros((12, 3)))
    mm = mass_matrix_from_frames(frames, tabs[0], tabs[1])
    q0 = integrator.applied(r, p, vel, tabs, inputs, zero)
    s = integrator._tangent_turned(r, p, vel, lam, mm, jac, q0, cm.pint, cm.pflt, m, tabs, inputs, zero,
                                   2.6e-4, 2.6e-7, turn)
    got = integrator._refreshed(s[:n, :n] - mm, mm, jac, turn, np.zeros((3, 3)))
    jl = np.zeros((3, 3))
    size = np.abs(s)
    size[:n, :n] = np.maximum(size[:n, :n], np.abs(mm))
    for b in range(nb):  # the constraint rows' terms: |Phi_q| |J_l| on the rotation columns
        integrator._left_jacobian(*turn[b], jl)
        c = slice(6 * b + 3, 6 * b + 6)
        size[n:, c] = np.maximum(size[n:, c], np.abs(jac[:, c]) @ np.abs(jl))
    assert np.all(np.abs(got - s) <= 8 * 2.2e-16 * size)
    assert np.max(np.abs(s[n:, :n] - jac)) > 1e-6 * np.max(np.abs(jac))  # J_l is there: the rows are turned


@pytest.fixture(scope="module")
def pave_second():
    """The saloon on the Belgian block at 30 km/h for 1 s: (run at the defaults, the partial refreshes it made,
    the tight reference: a fresh tangent at every step (refresh = 1) and the Newton tolerance 1e-10, vehicle,
    road)."""
    from roadload import car
    from roadload.car._roads import belgian_block_surface

    vehicle = car.build_vehicle(car.load_vehicle(ROOT / "examples" / "models" / "vehicle_saloon.toml"))
    road = belgian_block_surface(18.0, 0.01, 1, 1.56, x0=2.0, lead_in=5.75)
    loops = []
    advance = TimeLoop._advance_rows

    def counted(loop, *args, **kwargs):
        loops.append(loop)
        return advance(loop, *args, **kwargs)

    TimeLoop._advance_rows = counted
    try:
        run = car.simulate(vehicle, road, 1.0, 1e-3, speed=30.0 / 3.6)
    finally:
        TimeLoop._advance_rows = advance
    partials = int(loops[-1]._state[12][5])
    reference = car.simulate(vehicle, road, 1.0, 1e-3, speed=30.0 / 3.6, tol=1e-10, refresh=1)
    return run, partials, reference, vehicle, road


def load_errors(run, reference, stride: int = 1):
    """Per item of the reference and per group (forces, moments) with a peak of at least 10 N or 10 N m:
    ``max |run - reference| / peak`` over the run, the run's rows taken every ``stride``-th."""
    errors = {}
    for name in reference.loads:
        if name == "steer":
            continue
        got, want = run.loads[name].data[::stride, :6], reference.loads[name].data[:, :6]
        for group, cols in (("force", slice(0, 3)), ("moment", slice(3, 6))):
            peak = np.max(np.abs(want[:, cols]))
            if peak >= 10.0:
                errors[name, group] = np.max(np.abs(got[:, cols] - want[:, cols])) / peak
    return errors


def test_the_cars_newton_error_is_a_small_part_of_the_steps_own_error(pave_second):
    """The car's default Newton tolerance (roadload.car._drive.NEWTON_TOL, 1e-8 of the largest force) leaves a
    Newton error that is a small part of the 1 kHz step's own discretisation error: [HairerWanner1996] (sec.
    IV.8) stop the simplified Newton iteration at kappa = 0.1 to 0.01 of the step's error. The Newton error is
    the default run's distance from the tight reference (1e-10, a fresh matrix every step); the step's error is
    the reference's distance from the same drive at 0.5 ms (an independent second method: half the step, its
    every other row), per item and group with a peak of at least 10 N or 10 N m.

    Measured: the step's error 0.04 % to 30 % of an item's peak; the Newton error at most 4.2e-3 of that item's
    step error (the upper ball joint's force of the right front; 4.2e-5 in the median), 2.0e-3 with the partial
    refresh at 16 steps old rather than 8 (roadload.mbs._integrator.PARTIAL_EVERY), 6.4e-4 with every step's
    last correction evaluated too (predicted = 0, roadload.car._drive.NEWTON_PREDICTED). Bound: kappa 0.01 on every
    item, the low end of [HairerWanner1996]'s range (a tolerance of 1e-6, which would save 21 % of the
    corrections, is at 1.4e-2 here and fails it; NEWTON_TOL's note says why it is not taken)."""
    from roadload import car

    run, _, reference, vehicle, road = pave_second
    half = car.simulate(vehicle, road, 1.0, 5e-4, speed=30.0 / 3.6, tol=1e-10)
    newton, step = load_errors(run, reference), load_errors(half, reference, stride=2)
    assert len(newton) == 66  # the groups of the four corners, the bars and the rack with a real peak
    assert min(step.values()) > 1e-4  # a step error far above round-off: the ratio is meaningful
    worst = max(newton, key=lambda item: newton[item] / step[item])
    assert newton[worst] <= 0.01 * step[worst], worst


def test_partial_refresh_in_the_loop_lands_where_a_fresh_matrix_does(pave_second):
    """The time loop refreshes the iteration matrix partly (the mass matrix and the constraint blocks at the
    iterate, the stiffness part of the last tangent, refactored in the last pivots: roadload.mbs._sparse_lu
    .refactor_into). The matrix only steers the Newton iteration: the accepted state must satisfy the same
    residual test. Second method: the same drive with a fresh tangent at every step (refresh = 1) and the
    tolerance 100 times tighter (1e-10), the Belgian block at 30 km/h for 1 s.

    Tolerance: both runs stop at a residual test, the default at a force residual of 1e-8 of the largest force
    (or on a last correction whose residual, predicted from the contraction, is below 10 times that), so they
    differ by what that leaves. The loop without the partial refresh (a full tangent only, the code before it,
    every last correction evaluated) is 2.9e-5 of an item's peak from this reference; with it, 1.0e-5, and
    3.9e-5 with the default's unchecked last corrections, 4.8e-5 with the refresh at 8 steps old rather than 16
    (peaks of at least 10 N, 10 N m, per item's forces and moments). The bound 1e-4 is 3.5 times the full-tangent
    loop's own distance; a wrong solve would leave a residual that fails the acceptance test (the run stops) or
    loads off by O(1)."""
    run, partials, reference, _, _ = pave_second
    assert partials > 20  # the partial refresh ran (111 times in this run)
    assert max(load_errors(run, reference).values()) < 1e-4
