"""The iteration matrix's LU in a fill-reducing order, with the factors' zeros skipped.

The iteration matrix of a multibody model is sparse (each body couples to the few it is joined
to: 7 % of the car's 202 x 202 entries are non-zero), but LU with partial pivoting in the
coordinates' natural order fills 74 % of its factors, and in the reverse Cuthill-McKee order of the
pattern of S + S^T (Cuthill & McKee 1969; George & Liu, "Computer Solution of Large Sparse Positive
Definite Systems", 1981, ch. 4: :func:`rcm_order`, the order before this one) still 27 %.

The order now: minimum degree (Tinney & Walker 1967; Rose 1972; George & Liu 1989, "The evolution
of the minimum degree ordering algorithm", SIAM Review 31) on the pattern of S + S^T with each
body's six coordinates taken as coupled to all six of every body they touch (:func:`min_degree_order`:
an exact zero of one matrix, e.g. a damping term at rest, is not a zero of the next). Symbolically
(every pivot on the diagonal) it would leave the car's factors 10.8 % full; but the constraint block
has a zero diagonal and the light bodies' rotations (inertia ~1e-3 kg m^2) are small against their
joints' rows, and partial pivoting by rows then fills them to 27-30 %, no better than reverse
Cuthill-McKee (or than scipy's SuperLU with COLAMD or MMD_AT_PLUS_A, 27-33 %). Hence threshold
partial pivoting (Duff, Erisman & Reid, "Direct Methods for Sparse Matrices", 1986, sec. 7.8; the
rule of MA48 and UMFPACK) in :func:`factor`: the diagonal is the pivot
when |a_kk| >= tau max_i |a_ik| (tau = 0.01), else the row with the fewest non-zeros among those
within tau of the column's largest. On the car's matrices (the Belgian block's and a level road's)
the factors are 10.4-10.9 % full (about the symbolic figure, though 180 of the 202 pivots are off
the diagonal: the sparsest qualifying row brings little fill) with an
element growth max|U| / max|S| of at most 1.15 (partial pivoting: 1.3), solutions within 1.0e-13 of
LAPACK's (numpy.linalg.solve) relative to the largest component, residuals below 1.3e-18 of
max|S| max|x|. Each multiplier is at most 1 / tau; a factorisation whose growth exceeds
:data:`MAX_GROWTH` is redone with partial pivoting (tau = 1), so a matrix unlike these loses at most
two digits more to element growth than partial pivoting would.

The factorisation and the solves skip the exact zeros (subtracting an exact zero changes nothing:
with a given order and pivots, the dense algorithm's factors to the bit). The factors stay in dense
storage (the time loop carries them from block to block); the solves read their non-zeros from a
compressed copy (:func:`compress`), made once per factorisation. The time loop orders its first
iteration matrix and keeps that order for the run (the pattern is the model's joints and elements).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def rcm_order(a):
    """Reverse Cuthill-McKee order of the pattern of ``a + a^T`` (n,): each component from a node of
    least degree, neighbours visited by increasing degree."""
    n = a.shape[0]
    deg = np.zeros(n, dtype=np.int64)
    for i in range(n):
        for j in range(n):
            if i != j and (a[i, j] != 0.0 or a[j, i] != 0.0):
                deg[i] += 1
    start = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        start[i + 1] = start[i] + deg[i]
    adj = np.empty(start[n], dtype=np.int64)
    fill = start[:n].copy()
    for i in range(n):
        for j in range(n):
            if i != j and (a[i, j] != 0.0 or a[j, i] != 0.0):
                adj[fill[i]] = j
                fill[i] += 1
    order = np.empty(n, dtype=np.int64)
    seen = np.zeros(n, dtype=np.bool_)
    head = tail = 0
    while tail < n:
        best = -1
        for i in range(n):
            if not seen[i] and (best < 0 or deg[i] < deg[best]):
                best = i
        seen[best] = True
        order[tail] = best
        tail += 1
        while head < tail:
            v = order[head]
            head += 1
            first = tail
            for k in range(start[v], start[v + 1]):
                u = adj[k]
                if not seen[u]:
                    seen[u] = True
                    order[tail] = u
                    tail += 1
            for x in range(first + 1, tail):  # by increasing degree (insertion sort: a few entries)
                u = order[x]
                y = x - 1
                while y >= first and deg[order[y]] > deg[u]:
                    order[y + 1] = order[y]
                    y -= 1
                order[y + 1] = u
    return order[::-1].copy()


#: threshold of the partial pivoting: the diagonal is kept while |a_kk| >= TAU max_i |a_ik|
TAU = 0.01
#: element growth max|U| / max|S| above which a threshold factorisation is redone with partial pivoting
#: (measured on the car and its corners: at most 1.3); a multiplier is at most 1 / TAU
MAX_GROWTH = 100.0


@njit(cache=True)
def body_pattern(a, nb):
    """The pattern of ``a + a^T`` (n, n) bool without the diagonal, each of the first ``nb`` bodies'
    six coordinates (rows and columns 6 b .. 6 b + 5) coupled as one: an entry of body b's block
    couples all of its six to all six (or to the one constraint row) of the other side."""
    n = a.shape[0]
    coords = 6 * nb
    pat = np.zeros((n, n), dtype=np.bool_)
    for i in range(n):
        i0, i1 = (i - i % 6, i - i % 6 + 6) if i < coords else (i, i + 1)
        for j in range(n):
            if a[i, j] != 0.0 or a[j, i] != 0.0:
                j0, j1 = (j - j % 6, j - j % 6 + 6) if j < coords else (j, j + 1)
                for u in range(i0, i1):
                    for w in range(j0, j1):
                        pat[u, w] = True
                        pat[w, u] = True
    for i in range(n):
        pat[i, i] = False
    return pat


@njit(cache=True)
def min_degree_order(a, nb):
    """Minimum degree order of :func:`body_pattern`: the node of least degree in the elimination graph
    is eliminated next (its neighbours become a clique), ties to the lowest index.

    The exact degrees are recounted for the eliminated node's neighbours (the graph is a dense bool
    matrix: ~1 ms for the car's 202 nodes, once per run).

    Parameters
    ----------
    a : ndarray (n, n)
        The iteration matrix (its pattern is used), the bodies' coordinates first.
    nb : int
        Number of bodies: rows and columns ``6 b .. 6 b + 5`` are body b's coordinates.

    Returns
    -------
    ndarray (n,) of int64
        The order: row and column i of ``permuted(a, order)`` are a's ``order[i]``.
    """
    adj = body_pattern(a, nb)
    n = adj.shape[0]
    deg = np.zeros(n, dtype=np.int64)
    for i in range(n):
        for j in range(n):
            if adj[i, j]:
                deg[i] += 1
    alive = np.ones(n, dtype=np.bool_)
    order = np.empty(n, dtype=np.int64)
    near = np.empty(n, dtype=np.int64)
    for step in range(n):
        v = -1
        for i in range(n):
            if alive[i] and (v < 0 or deg[i] < deg[v]):
                v = i
        order[step] = v
        alive[v] = False
        d = 0
        for u in range(n):
            if alive[u] and adj[v, u]:
                near[d] = u
                d += 1
        for x in range(d):
            for y in range(d):
                adj[near[x], near[y]] = x != y
        for x in range(d):
            u = near[x]
            c = 0
            for w in range(n):
                if alive[w] and adj[u, w]:
                    c += 1
            deg[u] = c
    return order


@njit(cache=True)
def factor(a):
    """LU of ``a`` with threshold partial pivoting by rows (see the module docstring), on a copy.

    A factorisation whose growth exceeds :data:`MAX_GROWTH` is redone with partial pivoting.

    Parameters
    ----------
    a : ndarray (n, n)
        The matrix (the iteration matrix in its fill-reducing order, :func:`permuted`).

    Returns
    -------
    lu : ndarray (n, n)
        Unit L below the diagonal, U on and above: ``a[piv] = L U`` (as
        ``roadload.mbs._integrator.lu_factor``).
    piv : ndarray (n,) of int64
        The rows' order.
    ok : bool
        False when a column's largest candidate is below 1e-13 of max|a| (singular).
    """
    lu, piv, ok, growth = _threshold_lu(a, TAU)
    if ok and growth > MAX_GROWTH:
        lu, piv, ok, growth = _threshold_lu(a, 1.0)
    return lu, piv, ok


@njit(cache=True)
def _threshold_lu(a, tau):
    """(lu, piv, ok, growth max|U| / max|a|) with the pivot threshold ``tau`` (1: partial pivoting).

    Among the rows within tau of the column's largest, the one with the fewest non-zeros right of the
    column is the pivot (ties: the larger entry, then the lower position); the diagonal when it qualifies.
    The rows stay where they are during the elimination (``at`` maps a position to its row, the
    row swaps are done on the map) and each column keeps the list of rows with a non-zero in it,
    so a column's candidates and the rows to update are read from the list, not from a strided scan
    of the whole column; the rows are put in their pivoted order at the end. The arithmetic is the
    one of swapping the rows in place."""
    n = a.shape[0]
    lu = a.copy()
    at = np.arange(n)  # at[position] = row
    where = np.arange(n)  # where[row] = position
    cols = np.empty(n, dtype=np.int64)
    count = np.zeros(n, dtype=np.int64)  # non-zeros of each row right of the eliminated columns
    rows = np.empty((n, n), dtype=np.int32)  # rows[c, :nrows[c]]: the rows with a non-zero in column c
    nrows = np.zeros(n, dtype=np.int64)
    listed = a != 0.0  # listed[i, c]: row i is in column c's list (an entry cancelled to zero stays listed)
    scale = 0.0
    for i in range(n):
        for j in range(n):
            v = lu[i, j]
            if v != 0.0:
                count[i] += 1
                rows[j, nrows[j]] = i
                nrows[j] += 1
                scale = max(scale, abs(v))
    if scale == 0.0:
        return lu, at, False, 0.0
    top = scale
    for col in range(n):
        big = 0.0
        for x in range(nrows[col]):
            i = rows[col, x]
            if where[i] >= col:
                big = max(big, abs(lu[i, col]))
        if big < 1e-13 * scale:
            return lu[at], at, False, top / scale
        k = at[col]
        if abs(lu[k, col]) < tau * big:
            k = -1
            for x in range(nrows[col]):
                i = rows[col, x]
                v = abs(lu[i, col])
                if where[i] > col and v >= tau * big:
                    if (k < 0 or count[i] < count[k] or (count[i] == count[k] and (
                            v > abs(lu[k, col]) or (v == abs(lu[k, col]) and where[i] < where[k])))):
                        k = i
        if where[k] != col:
            other = at[col]
            at[where[k]], where[other] = other, where[k]
            at[col], where[k] = k, col
        inv = 1.0 / lu[k, col]
        nc = 0  # the pivot row's non-zeros right of the diagonal: the others would subtract exact zeros
        for e in range(col + 1, n):
            if lu[k, e] != 0.0:
                cols[nc] = e
                nc += 1
        count[k] -= 1
        for x in range(nrows[col]):
            row = rows[col, x]
            if where[row] <= col:
                continue
            f = lu[row, col] * inv
            lu[row, col] = f
            if f == 0.0:
                continue
            count[row] -= 1
            for c in range(nc):
                e = cols[c]
                old = lu[row, e]
                new = old - f * lu[k, e]
                lu[row, e] = new
                if old == 0.0 and new != 0.0:
                    count[row] += 1
                    if not listed[row, e]:
                        listed[row, e] = True
                        rows[e, nrows[e]] = row
                        nrows[e] += 1
                top = max(top, abs(new))
    return lu[at], at, True, top / scale


@njit(cache=True)
def permuted(a, perm):
    """P a P^T: entry (i, j) is a[perm[i], perm[j]]."""
    n = a.shape[0]
    out = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            out[i, j] = a[perm[i], perm[j]]
    return out


@njit(cache=True)
def compress(lu):
    """The non-zeros of the factors by rows: (L start, L columns, L values, U start, U columns, U
    values, diagonal), L strictly lower (unit diagonal), U strictly upper."""
    n = lu.shape[0]
    nl = nu = 0
    for i in range(n):  # count first: arrays of the factors' size, not of the triangles'
        for j in range(n):
            if j != i and lu[i, j] != 0.0:
                if j < i:
                    nl += 1
                else:
                    nu += 1
    lstart, ustart = np.zeros(n + 1, dtype=np.int64), np.zeros(n + 1, dtype=np.int64)
    lcol, ucol = np.empty(nl, dtype=np.int64), np.empty(nu, dtype=np.int64)
    lval, uval, diag = np.empty(nl), np.empty(nu), np.empty(n)
    nl = nu = 0
    for i in range(n):
        for j in range(i):
            v = lu[i, j]
            if v != 0.0:
                lcol[nl], lval[nl] = j, v
                nl += 1
        diag[i] = lu[i, i]
        for j in range(i + 1, n):
            v = lu[i, j]
            if v != 0.0:
                ucol[nu], uval[nu] = j, v
                nu += 1
        lstart[i + 1], ustart[i + 1] = nl, nu
    return lstart, lcol, lval, ustart, ucol, uval, diag


def empty_factors(n: int) -> tuple:
    """Room for the compressed factors of an n x n matrix (:func:`compress`'s layout, no non-zeros yet):
    the time loop carries its factors' compressed copy from block to block in it (:func:`copy_factors`).

    Parameters
    ----------
    n : int
        Rows of the matrix.

    Returns
    -------
    tuple
        (L start, L columns, L values, U start, U columns, U values, diagonal), the column and value
        arrays of n (n - 1) / 2 entries each (a triangle's).
    """
    most = max(1, n * (n - 1) // 2)
    return (np.zeros(n + 1, dtype=np.int64), np.zeros(most, dtype=np.int64), np.zeros(most),
            np.zeros(n + 1, dtype=np.int64), np.zeros(most, dtype=np.int64), np.zeros(most), np.zeros(n))


@njit(cache=True)
def copy_factors(src, dst):
    """dst = src, compressed factors (:func:`compress`) into the room of :func:`empty_factors`."""
    n = src[6].shape[0]
    nl, nu = src[0][n], src[3][n]
    dst[0][:] = src[0]
    dst[3][:] = src[3]
    dst[6][:] = src[6]
    dst[1][:nl] = src[1][:nl]
    dst[2][:nl] = src[2][:nl]
    dst[4][:nu] = src[4][:nu]
    dst[5][:nu] = src[5][:nu]


@njit(cache=True)
def solve_into(factors, piv, perm, b, x, work):
    """x = S^-1 b from the compressed factors of P S P^T (rows pivoted by ``piv``), ``perm`` the
    symmetric permutation P; the same operations as the dense substitution less the zero terms."""
    lstart, lcol, lval, ustart, ucol, uval, diag = factors
    n = diag.shape[0]
    for i in range(n):
        work[i] = b[perm[piv[i]]]
    for i in range(n):
        s = work[i]
        for k in range(lstart[i], lstart[i + 1]):
            s -= lval[k] * work[lcol[k]]
        work[i] = s
    for i in range(n - 1, -1, -1):
        s = work[i]
        for k in range(ustart[i], ustart[i + 1]):
            s -= uval[k] * work[ucol[k]]
        work[i] = s / diag[i]
    for i in range(n):
        x[perm[i]] = work[i]
