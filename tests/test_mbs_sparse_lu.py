"""The iteration matrix's LU in a fill-reducing order with the zeros skipped (roadload.mbs._sparse_lu).

References outside the code under test: numpy.linalg.solve (LAPACK gesv) for the solutions, a
textbook dense LU with partial pivoting (written out below, every entry updated) for the factors,
and a textbook dense LU with threshold partial pivoting (the rule of Duff, Erisman & Reid, "Direct
Methods for Sparse Matrices", sec. 7.8, written out below) for the threshold factors;
scipy.sparse.csgraph.reverse_cuthill_mckee and scipy's SuperLU (COLAMD and MMD_AT_PLUS_A, partial
pivoting) as the peers of the fill. Tolerances: solutions 1e-12 relative (the matrices' condition
numbers are ~1e3 to 1e5: LAPACK's own round-off ~1e-13); the factors equal to the bit (skipping a
zero term changes no floating-point result; the column lists change only where the rows are read).
"""

from pathlib import Path

import numpy as np
import pytest

from roadload.mbs import _integrator as integrator
from roadload.mbs import _sparse_lu as sparse_lu

ROOT = Path(__file__).resolve().parents[1]


def saddle_point(seed: int, bodies: int = 12, rows: int = 20) -> np.ndarray:
    """[[K, J^T], [J, 0]] with the block sparsity of a multibody model: bodies in a chain plus a hub
    (the chassis) joined to all, each constraint row on two bodies, K symmetric positive definite."""
    rng = np.random.default_rng(seed)
    n = 6 * bodies
    k = np.zeros((n, n))
    pairs = [(b, b + 1) for b in range(1, bodies - 1)] + [(0, b) for b in range(1, bodies)]
    for b in range(bodies):
        blk = rng.standard_normal((6, 6))
        k[6 * b:6 * b + 6, 6 * b:6 * b + 6] += blk @ blk.T + 6 * np.eye(6)
    for a, b in pairs:
        blk = 0.3 * rng.standard_normal((6, 6))
        k[6 * a:6 * a + 6, 6 * b:6 * b + 6] += blk
        k[6 * b:6 * b + 6, 6 * a:6 * a + 6] += blk.T
    jac = np.zeros((rows, n))
    for row in range(rows):
        a, b = pairs[rng.integers(len(pairs))]
        jac[row, 6 * a:6 * a + 6] = rng.standard_normal(6)
        jac[row, 6 * b:6 * b + 6] = rng.standard_normal(6)
    s = np.zeros((n + rows, n + rows))
    s[:n, :n], s[:n, n:], s[n:, :n] = k, jac.T, jac
    return s


def dense_lu(a):
    """Textbook LU with partial pivoting, every entry of the trailing block updated."""
    lu = a.copy()
    n = lu.shape[0]
    piv = np.arange(n)
    for col in range(n):
        k = col + int(np.argmax(np.abs(lu[col:, col])))
        lu[[col, k]] = lu[[k, col]]
        piv[[col, k]] = piv[[k, col]]
        inv = 1.0 / lu[col, col]
        for row in range(col + 1, n):
            f = lu[row, col] * inv
            lu[row, col] = f
            lu[row, col + 1:] -= f * lu[col, col + 1:]
    return lu, piv


def test_ordered_solve_equals_lapack():
    for seed in range(3):
        s = saddle_point(seed)
        b = np.random.default_rng(10 + seed).standard_normal(s.shape[0])
        perm = sparse_lu.rcm_order(s)
        assert sorted(perm.tolist()) == list(range(s.shape[0]))
        lu, piv, ok = integrator.lu_factor(sparse_lu.permuted(s, perm))
        assert ok
        x, work = np.zeros_like(b), np.zeros_like(b)
        sparse_lu.solve_into(sparse_lu.compress(lu), piv, perm, b, x, work)
        ref = np.linalg.solve(s, b)
        assert np.max(np.abs(x - ref)) < 1e-12 * np.max(np.abs(ref))


def test_zero_skipping_factors_are_the_dense_ones_to_the_bit():
    s = saddle_point(4, bodies=5, rows=8)
    perm = sparse_lu.rcm_order(s)
    a = sparse_lu.permuted(s, perm)
    lu, piv, _ = integrator.lu_factor(a)
    ref_lu, ref_piv = dense_lu(a)
    assert np.array_equal(piv, ref_piv)
    assert np.array_equal(lu, ref_lu)
    # and the compressed substitution is the dense one's
    b = np.random.default_rng(5).standard_normal(a.shape[0])
    x, work = np.zeros_like(b), np.zeros_like(b)
    sparse_lu.solve_into(sparse_lu.compress(lu), piv, np.arange(a.shape[0]), b, x, work)
    assert np.array_equal(x, integrator.lu_solve(lu, piv, b))


def test_the_ordering_cuts_the_fill_as_scipys_rcm():
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import reverse_cuthill_mckee

    s = saddle_point(6, bodies=16, rows=40)

    def fill(a):
        lu, _, _ = integrator.lu_factor(a)
        return np.count_nonzero(lu)

    natural = fill(s)
    ours = fill(sparse_lu.permuted(s, sparse_lu.rcm_order(s)))
    pattern = csr_matrix(((s != 0) | (s.T != 0)).astype(float))
    scipy_perm = reverse_cuthill_mckee(pattern, symmetric_mode=True).astype(np.int64)
    theirs = fill(sparse_lu.permuted(s, scipy_perm))
    assert ours < 0.8 * natural
    assert ours < 1.25 * theirs  # the same method; start nodes and ties may differ


def threshold_lu(a, tau):
    """Textbook LU with threshold partial pivoting on a dense copy, every entry of the trailing block
    updated: the diagonal while |a_kk| >= tau max|column|, else the candidate row (|a_ik| >= tau max)
    with the fewest non-zeros right of the column, then the larger entry, then the lower row."""
    lu = a.copy()
    n = lu.shape[0]
    piv = np.arange(n)
    for col in range(n):
        column = np.abs(lu[col:, col])
        k = col
        if column[0] < tau * column.max():
            keys = [(np.count_nonzero(lu[i, col:]), -abs(lu[i, col]), i) for i in range(col + 1, n)
                    if abs(lu[i, col]) >= tau * column.max()]
            k = min(keys)[2]
        lu[[col, k]] = lu[[k, col]]
        piv[[col, k]] = piv[[k, col]]
        inv = 1.0 / lu[col, col]
        for row in range(col + 1, n):
            f = lu[row, col] * inv
            lu[row, col] = f
            if f != 0.0:
                lu[row, col + 1:] -= f * lu[col, col + 1:]
    return lu, piv


def solve(s, perm, lu, piv, b):
    x, work = np.zeros_like(b), np.zeros_like(b)
    sparse_lu.solve_into(sparse_lu.compress(lu), piv, perm, b, x, work)
    return x


def test_min_degree_order_is_a_permutation_and_keeps_bodies_together():
    """Each body's six coordinates are one node of the pattern: they come out consecutive."""
    for seed in range(3):
        s = saddle_point(seed)
        perm = sparse_lu.min_degree_order(s, 12)
        assert sorted(perm.tolist()) == list(range(s.shape[0]))
        position = np.argsort(perm)
        for body in range(12):
            at = np.sort(position[6 * body:6 * body + 6])
            assert at[-1] - at[0] == 5


def test_threshold_factors_are_the_textbook_ones_to_the_bit():
    """The column lists and the row map change where the rows are read, not the arithmetic: the
    factors and pivots of the textbook threshold LU, and with tau = 1 those of partial pivoting."""
    for seed in range(3):
        s = saddle_point(seed, bodies=8, rows=14)
        a = sparse_lu.permuted(s, sparse_lu.min_degree_order(s, 8))
        lu, piv, ok, growth = sparse_lu._threshold_lu(a, sparse_lu.TAU)
        ref_lu, ref_piv = threshold_lu(a, sparse_lu.TAU)
        assert ok and growth < sparse_lu.MAX_GROWTH
        assert np.array_equal(piv, ref_piv)
        assert np.array_equal(lu, ref_lu)
        lu1, piv1, _, _ = sparse_lu._threshold_lu(a, 1.0)
        ref_lu, ref_piv = dense_lu(a)
        assert np.array_equal(piv1, ref_piv)
        assert np.array_equal(lu1, ref_lu)
        b = np.random.default_rng(seed).standard_normal(a.shape[0])
        ref = np.linalg.solve(s, b)
        x = solve(s, sparse_lu.min_degree_order(s, 8), *sparse_lu.factor(a)[:2], b)
        assert np.max(np.abs(x - ref)) < 1e-12 * np.max(np.abs(ref))


def test_growth_above_the_bound_falls_back_to_partial_pivoting():
    """Column 0: the diagonal is zero, the sparsest qualifying row has 0.0101 (>= 0.01 of the largest, 1):
    its multiplier 99.01 makes row 1's second entry 1 + 99.01 = 100.01 > MAX_GROWTH, so the
    factorisation is redone with partial pivoting (LAPACK's rows: 1, 2, 0)."""
    a = np.array([[0.0, 1.0, 1.0], [1.0, 1.0, 1.0], [0.0101, -1.0, 0.0]])
    _, piv, ok, growth = sparse_lu._threshold_lu(a, sparse_lu.TAU)
    assert ok and growth == pytest.approx(1.0 + 1.0 / 0.0101, rel=1e-12) and piv.tolist() == [2, 1, 0]
    lu, piv, ok = sparse_lu.factor(a)
    ref_lu, ref_piv = dense_lu(a)
    assert ok and np.array_equal(piv, ref_piv) and np.array_equal(lu, ref_lu)
    a[2, 0] = 0.0102  # growth 99.04: the threshold's pivots are kept
    assert sparse_lu.factor(a)[1].tolist() == [2, 1, 0]


@pytest.fixture(scope="module")
def car_matrices():
    """Iteration matrices of the bundled saloon on the Belgian block at 30 km/h (1 s: level lead-in, then
    the pave) by the loop's own tangent at the states of every 10th 10-step block, and the carried
    factors and order of the run's loop at its end."""
    from roadload import car
    from roadload.car._roads import belgian_block_surface
    from roadload.mbs._inertia import mass_matrix_from_frames
    from roadload.mbs._kernels import body_frames, constraint_jacobian
    from roadload.mbs._timeloop import TimeLoop

    vehicle = car.build_vehicle(car.load_vehicle(ROOT / "examples" / "models" / "vehicle_saloon.toml"))
    pave = belgian_block_surface(14.0, 0.01, 1, 1.56, x0=2.0, lead_in=5.75)
    matrices, loops = [], []
    advance = TimeLoop._advance_rows  # car.simulate's blocks enter the loop here

    def capture(loop, s, sd, road_z, road_v, *args, **kwargs):
        out = advance(loop, s, sd, road_z, road_v, *args, **kwargs)
        loops.append(loop)
        if len(loops) % 10 == 0:
            system, cm = loop.system, loop.system.model
            h, am, af, beta, gamma = loop._params[:5]
            r, p, v, lam = loop._state[0], loop._state[1], loop._state[2], loop._state[5]
            frames = body_frames(p)
            mm = mass_matrix_from_frames(frames, system.tabs[0], system.tabs[1])
            jac = constraint_jacobian(r, p, cm.pint, cm.pflt, cm.m)
            matrices.append(integrator._tangent(
                r, p, v.reshape(-1, 6), lam, mm, jac, np.zeros(v.size), cm.pint, cm.pflt, cm.m, system.tabs,
                road_z[-1], road_v[-1], h * gamma * (1 - af) / (1 - am), h * h * beta * (1 - af) / (1 - am)))
        return out

    TimeLoop._advance_rows = capture
    try:
        car.simulate(vehicle, pave, 1.0, 1e-3, speed=30.0 / 3.6)
    finally:
        TimeLoop._advance_rows = advance
    loop = loops[-1]
    compressed = tuple(a.copy() for a in loop._factors)
    return vehicle.dynamic_system().model.nb, matrices, loop._state[10].copy(), loop._state[11].copy(), compressed


def test_car_fill_solutions_and_growth(car_matrices):
    """The car's matrices (202 x 202, 94 constraint rows): the factors after pivoting hold at most 0.45 of
    the non-zeros of reverse Cuthill-McKee with partial pivoting (the order before; measured 0.35-0.39 on 40
    matrices of the pave and a level road), and less than half of scipy's SuperLU's with COLAMD or
    MMD_AT_PLUS_A (measured 0.38-0.43 of the better of the two: its fill moves with its pivots); solutions
    within 1e-12 of LAPACK's; element growth below 2 (measured at most 1.15; partial pivoting's 1.0-1.3)."""
    from scipy.sparse import csc_matrix
    from scipy.sparse.linalg import splu

    nb, matrices, _, _, _ = car_matrices
    assert len(matrices) >= 8 and matrices[0].shape == (202, 202)
    perm = sparse_lu.min_degree_order(matrices[0], nb)
    old = sparse_lu.rcm_order(matrices[0])
    rng = np.random.default_rng(7)
    for s in matrices:
        a = sparse_lu.permuted(s, perm)
        lu, piv, ok, growth = sparse_lu._threshold_lu(a, sparse_lu.TAU)
        assert ok and growth < 2.0
        fill = np.count_nonzero(lu)
        assert fill < 0.45 * np.count_nonzero(integrator.lu_factor(sparse_lu.permuted(s, old))[0])
        superlu = [splu(csc_matrix(s), permc_spec=spec, diag_pivot_thresh=1.0) for spec in ("COLAMD", "MMD_AT_PLUS_A")]
        assert fill < 0.5 * min(f.L.nnz + f.U.nnz - s.shape[0] for f in superlu)
        for _ in range(3):
            b = rng.standard_normal(s.shape[0])
            ref = np.linalg.solve(s, b)
            assert np.max(np.abs(solve(s, perm, lu, piv, b) - ref)) < 1e-12 * np.max(np.abs(ref))


def test_the_loops_carried_factors_are_the_sparse_ones(car_matrices):
    """The run's own factors (the loop's state after 1 s): a permutation for the order, the rows' pivots a
    permutation, and at most 12 % of the entries non-zero (measured 10.5-11 %; 27-30 % before); the
    compressed copy the loop carries from block to block (made in the block of the last rebuild, not at
    every block's start) holds exactly the non-zeros of those factors, as a fresh compression of them does."""
    _, matrices, lu, order, carried = car_matrices
    size = lu.shape[0]
    piv, perm = order[:size], order[size:]
    assert sorted(perm.tolist()) == list(range(size)) and sorted(piv.tolist()) == list(range(size))
    assert np.count_nonzero(lu) < 0.12 * size * size
    fresh = sparse_lu.compress(lu)
    nl, nu = fresh[0][size], fresh[3][size]
    assert nl + nu + size > 0.05 * size * size
    for got, want, used in zip(carried, fresh, (size + 1, nl, nl, size + 1, nu, nu, size)):
        assert np.array_equal(got[:used], want)


def test_corner_on_bushings_solutions():
    """The example double wishbone on its bushings (the loop's general path: 4 bodies, 14 constraint rows),
    at its static state with the time loop's weights: solutions within 1e-12 of LAPACK's and the fill
    at most RCM's with partial pivoting."""
    from roadload import suspension
    from roadload.mbs._dynamics import equilibrium
    from roadload.mbs._inertia import mass_matrix_from_frames
    from roadload.mbs._kernels import body_frames, constraint_jacobian
    from roadload.suspension._simulate import corner_system

    model = suspension.load(ROOT / "examples" / "models" / "front_double_wishbone_bushings.toml")
    system, _ = corner_system(model, "left")
    cm = system.model
    state, lam = equilibrium(system, np.zeros(max(1, system.n_drivers)))
    r, p = np.ascontiguousarray(state.r), np.ascontiguousarray(state.p)
    vel = np.random.default_rng(3).normal(0.0, 0.3, (cm.nb, 6))
    mm = mass_matrix_from_frames(body_frames(p), system.tabs[0], system.tabs[1])
    jac = constraint_jacobian(r, p, cm.pint, cm.pflt, cm.m)
    am, af, beta, gamma = integrator.alpha_parameters(0.8)
    h = 1e-3
    zeros = np.zeros(max(1, system.n_inputs))
    s = integrator._tangent(r, p, vel, lam, mm, jac, np.zeros(6 * cm.nb), cm.pint, cm.pflt, cm.m, system.tabs,
                            zeros, zeros, h * gamma * (1 - af) / (1 - am), h * h * beta * (1 - af) / (1 - am))
    assert cm.m < 6 * cm.nb  # not fully driven: the iteration matrix is factored
    perm = sparse_lu.min_degree_order(s, cm.nb)
    lu, piv, ok = sparse_lu.factor(sparse_lu.permuted(s, perm))
    assert ok
    rcm = sparse_lu.rcm_order(s)
    assert np.count_nonzero(lu) <= np.count_nonzero(integrator.lu_factor(sparse_lu.permuted(s, rcm))[0])
    b = np.random.default_rng(4).standard_normal(s.shape[0])
    ref = np.linalg.solve(s, b)
    assert np.max(np.abs(solve(s, perm, lu, piv, b) - ref)) < 1e-12 * np.max(np.abs(ref))
