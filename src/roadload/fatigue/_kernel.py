"""Compiled one-pass kernel: turning points (with a hysteresis gate) and the rainflow stack.

The samples are read once, in blocks of a few thousand: the turning points of a block go into a
small cache-resident buffer, which is then pushed through the rainflow stack. Everything needed to
continue with the next block or the next chunk lives in arrays owned by the caller, so counting a
signal in chunks performs exactly the same floating-point operations as counting it at once.

Layout
------
state : float64[8]
    ``[started, direction, cand_value, cand_index, error_index, stack_size, cycles, first]``;
    ``direction`` is +1 (rising: the candidate is a running maximum), -1 (falling) or 0 (no
    excursion beyond the gate from the first sample yet); ``error_index`` is -1 or the index of
    a non-finite sample; ``first`` the value of the first sample.
stack_v, stack_i : float64[cap], int64[cap]
    Turning points not yet closed into cycles (value, sample index).
out : float64[5, cap], out_i : int64[2, cap]
    Cycles, one per column: (from value, to value, count, range, mean) and (from index, to
    index); count is 1.0 for a closed cycle and 0.5 for an ASTM half cycle at the starting
    point; range = ``|to - from|`` and mean = (from + to) * 0.5, written while the pair is in
    registers (the range is the top range the stack test has just used) instead of a second
    pass over the written columns.
"""

from __future__ import annotations

import numpy as np
from numba import njit

_STARTED, _DIRECTION, _CAND_V, _CAND_I, _ERROR, _STACK_N, _CYCLES, _FIRST = range(8)
_BLOCK = 4096


def new_state() -> np.ndarray:
    state = np.zeros(8)
    state[_ERROR] = -1.0
    return state


def new_buffers(stack: int = 64, cycles: int = 1024):
    return (np.empty(stack), np.empty(stack, dtype=np.int64), np.empty((5, cycles)),
            np.empty((2, cycles), dtype=np.int64))


@njit(cache=True)
def _room(stack_v, stack_i, out, out_i, stack_needed, cycles_needed):
    if stack_needed > stack_v.shape[0]:
        size = max(2 * stack_v.shape[0], stack_needed)
        new_v = np.empty(size)
        new_i = np.empty(size, dtype=np.int64)
        new_v[: stack_v.shape[0]] = stack_v
        new_i[: stack_i.shape[0]] = stack_i
        stack_v, stack_i = new_v, new_i
    if cycles_needed > out.shape[1]:
        size = max(2 * out.shape[1], cycles_needed)
        new_out = np.empty((5, size))
        new_out_i = np.empty((2, size), dtype=np.int64)
        new_out[:, : out.shape[1]] = out
        new_out_i[:, : out_i.shape[1]] = out_i
        out, out_i = new_out, new_out_i
    return stack_v, stack_i, out, out_i


@njit(cache=True)
def _push_all(turn_v, turn_i, m, astm, sv, si, sn, out, out_i, no):
    """Put turning points ``turn_*[:m]`` on the stack one by one, closing every cycle each one
    closes (room made by the caller). Called once per block: a call per turning point would pay
    the array reference counting each time (several times slower).

    ASTM E1049-85 clause 5.4.4 (three-point rule with the starting-point half cycle) when
    ``astm``; otherwise the four-point rule (inner range <= both neighbouring ranges).

    The new point v is compared before it is stored: X = ``|v - top|`` against Y = ``|top - below|``
    (three-point) or the inner range ``|top - below|`` against X and ``|below - third|`` (four-point).
    The top value ``b`` and the top range ``r_top`` live in registers, so the common case (no
    cycle closes; about half the turning points of a random walk) reads no stack memory, and a
    popped pair is reloaded from the stack only when a cycle closes. A branch-free first test
    (write the candidate cycle, advance by the 0/1 outcome) was tried and is slower: it turns the
    data-dependent branch into a dependency of every next stack address on the comparison.
    """
    o_from, o_to, o_count, o_range, o_mean = out[0], out[1], out[2], out[3], out[4]
    o_ifrom, o_ito = out_i[0], out_i[1]  # row views: one index computation per store
    b = sv[sn - 1] if sn >= 1 else 0.0
    r_top = abs(b - sv[sn - 2]) if sn >= 2 else 0.0
    for k in range(m):
        v = turn_v[k]
        x = abs(v - b)
        if astm:
            while sn >= 2 and x >= r_top:
                if sn == 2:  # Y contains the starting point: half cycle, drop the start
                    o_from[no] = sv[0]
                    o_to[no] = b
                    o_count[no] = 0.5
                    o_range[no] = r_top
                    o_mean[no] = (sv[0] + b) * 0.5
                    o_ifrom[no] = si[0]
                    o_ito[no] = si[1]
                    no += 1
                    sv[0] = b
                    si[0] = si[1]
                    sn = 1
                    break
                a = sv[sn - 2]
                o_from[no] = a
                o_to[no] = b
                o_count[no] = 1.0
                o_range[no] = r_top
                o_mean[no] = (a + b) * 0.5
                o_ifrom[no] = si[sn - 2]
                o_ito[no] = si[sn - 1]
                no += 1
                sn -= 2
                b = sv[sn - 1]
                if sn >= 2:
                    r_top = abs(b - sv[sn - 2])
                x = abs(v - b)
        else:
            while sn >= 3 and x >= r_top:
                if r_top > abs(sv[sn - 2] - sv[sn - 3]):
                    break
                a = sv[sn - 2]
                o_from[no] = a
                o_to[no] = b
                o_count[no] = 1.0
                o_range[no] = r_top
                o_mean[no] = (a + b) * 0.5
                o_ifrom[no] = si[sn - 2]
                o_ito[no] = si[sn - 1]
                no += 1
                sn -= 2
                b = sv[sn - 1]
                if sn >= 2:
                    r_top = abs(b - sv[sn - 2])
                x = abs(v - b)
        sv[sn] = v
        si[sn] = turn_i[k]
        sn += 1
        b = v
        r_top = x
    return sn, no


# Lowest set bit of a 64-bit word by de Bruijn multiplication (Leiserson, Prokop, Randall 1998):
# (w & -w) * C >> 58 is distinct for the 64 single-bit words, so a 64-entry table gives its index.
_DEBRUIJN = 0x03F79D71B4CB0A89
_DEBRUIJN_INDEX = np.zeros(64, dtype=np.int64)
for _bit in range(64):
    _DEBRUIJN_INDEX[(((1 << _bit) * _DEBRUIJN) & 0xFFFFFFFFFFFFFFFF) >> 58] = _bit
_DEBRUIJN_U64 = np.uint64(_DEBRUIJN)


@njit(cache=True)
def _turns_no_gate(x, j, stop, offset, direction, prev_v, prev_i, turn_v, turn_i, m):
    """Turning points of ``x[j:stop]`` for gate 0 once the direction is known.

    With no gate the running extremum is always the previous sample (a rise or a tie moves it
    on, a fall commits it), so a turning point is the previous sample wherever the step changes
    sign against the last non-zero step. Same turning points as the general loop of :func:`scan`.

    Words of 64 samples without a zero or NaN step go the fast way: the sign changes of the 64
    steps are set as bits of one word (no branch, nothing carried but the previous sign), then
    the set bits are taken out lowest first (one loop turn per turning point). A word with a
    tie or a non-finite step, and the tail of the block, go through the per-sample loop, which
    carries the last non-zero step (a select) and writes the candidate every time, advancing the
    count by the 0/1 test, so it has no unpredictable branch either.
    """
    last_neg = direction < 0
    jj = j
    while jj + 64 <= stop:
        mask = np.uint64(0)
        tie = False
        pv = prev_v
        neg_prev = last_neg
        for i in range(64):
            v = x[jj + i]
            step = v - pv
            neg = step < 0.0
            mask |= np.uint64(neg != neg_prev) << np.uint64(i)
            tie |= (step == 0.0) | (step != step)
            neg_prev = neg
            pv = v
        if tie:
            break
        while mask != np.uint64(0):
            low = mask & (~mask + np.uint64(1))
            i = _DEBRUIJN_INDEX[(low * _DEBRUIJN_U64) >> np.uint64(58)]
            turn_v[m] = x[jj + i - 1] if i > 0 else prev_v
            turn_i[m] = offset + jj + i - 1
            m += 1
            mask ^= low
        prev_v = pv
        prev_i = offset + jj + 63
        last_neg = neg_prev
        jj += 64
    last = -1.0 if last_neg else 1.0
    bad = False
    for k in range(jj, stop):
        v = x[k]
        step = v - prev_v
        flip = ((step > 0.0) & (last < 0.0)) | ((step < 0.0) & (last > 0.0))
        turn_v[m] = prev_v
        turn_i[m] = prev_i
        m += flip
        last = step if step != 0.0 else last
        bad |= step != step
        prev_v = v
        prev_i = offset + k
    direction = 1 if last > 0.0 else -1
    error = -1
    if bad:  # rare path: name the first non-finite sample, keep only what came before it
        for k in range(j, stop):
            if not np.isfinite(x[k]):
                error = offset + k
                break
        while m > 0 and turn_i[m - 1] >= error:
            m -= 1
    return m, direction, prev_v, prev_i, error


@njit(cache=True)
def scan(x, offset, gate, astm, state, stack_v, stack_i, out, out_i):
    """Feed samples ``x`` (global index of ``x[0]`` is ``offset``) through the counter.

    Returns the (possibly grown) ``(stack_v, stack_i, out, out_i)``; ``state`` is updated in
    place. Stops at the first non-finite sample and stores its global index in ``state[4]``.

    Turning points: the first sample is one (ASTM E1049-85); a running extremum becomes a turning
    point when the signal moves back from it by more than ``gate`` (gate 0: any reversal). On a
    plateau the extremum is the last sample of the plateau (as in the ``rainflow`` package).
    """
    n = x.shape[0]
    sn = int(state[_STACK_N])
    no = int(state[_CYCLES])
    direction = int(state[_DIRECTION])
    cand_v = state[_CAND_V]
    cand_i = int(state[_CAND_I])
    first = state[_FIRST]
    turn_v = np.empty(_BLOCK + 1)
    turn_i = np.empty(_BLOCK + 1, dtype=np.int64)
    error = -1
    j = 0
    while j < n and error < 0:
        stop = min(n, j + _BLOCK)
        m = 0
        if state[_STARTED] == 0.0:
            v = x[0]
            if not np.isfinite(v):
                error = offset
                break
            turn_v[0] = v
            turn_i[0] = offset
            m = 1
            first = v
            cand_v = v
            cand_i = offset
            direction = 0
            state[_STARTED] = 1.0
            j = 1
        if gate == 0.0 and direction != 0:
            m, direction, cand_v, cand_i, error = _turns_no_gate(x, j, stop, offset, direction, cand_v,
                                                                 cand_i, turn_v, turn_i, m)
            j = stop
        for jj in range(j, stop):
            v = x[jj]
            if direction > 0:
                if v >= cand_v:
                    cand_v = v
                    cand_i = offset + jj
                elif cand_v - v > gate:
                    turn_v[m] = cand_v
                    turn_i[m] = cand_i
                    m += 1
                    direction = -1
                    cand_v = v
                    cand_i = offset + jj
                elif v != v:
                    error = offset + jj
                    break
            elif direction < 0:
                if v <= cand_v:
                    cand_v = v
                    cand_i = offset + jj
                elif v - cand_v > gate:
                    turn_v[m] = cand_v
                    turn_i[m] = cand_i
                    m += 1
                    direction = 1
                    cand_v = v
                    cand_i = offset + jj
                elif v != v:
                    error = offset + jj
                    break
            else:
                if v - first > gate:
                    direction = 1
                    cand_v = v
                    cand_i = offset + jj
                elif first - v > gate:
                    direction = -1
                    cand_v = v
                    cand_i = offset + jj
                elif v != v:
                    error = offset + jj
                    break
        for k in range(m):  # +inf passes the comparisons above; it is caught as a turning point
            if not np.isfinite(turn_v[k]):
                error = turn_i[k]
                m = k
                break
        if sn + m > stack_v.shape[0] or no + sn + m > out.shape[1]:
            stack_v, stack_i, out, out_i = _room(stack_v, stack_i, out, out_i, sn + m, no + sn + m)
        sn, no = _push_all(turn_v, turn_i, m, astm, stack_v, stack_i, sn, out, out_i, no)
        j = stop
    if error >= 0:
        state[_ERROR] = error
    state[_DIRECTION] = direction
    state[_CAND_V] = cand_v
    state[_CAND_I] = cand_i
    state[_STACK_N] = sn
    state[_CYCLES] = no
    state[_FIRST] = first
    return stack_v, stack_i, out, out_i


@njit(cache=True)
def finish(astm, state, stack_v, stack_i, out, out_i):
    """Push the pending extremum (the last turning point) once the signal has ended."""
    sn = int(state[_STACK_N])
    no = int(state[_CYCLES])
    if state[_STARTED] != 0.0 and state[_DIRECTION] != 0.0:
        if not np.isfinite(state[_CAND_V]):
            state[_ERROR] = state[_CAND_I]
            return stack_v, stack_i, out, out_i
        stack_v, stack_i, out, out_i = _room(stack_v, stack_i, out, out_i, sn + 1, no + sn + 1)
        turn_v = np.full(1, state[_CAND_V])
        turn_i = np.full(1, int(state[_CAND_I]), dtype=np.int64)
        sn, no = _push_all(turn_v, turn_i, 1, astm, stack_v, stack_i, sn, out, out_i, no)
        state[_DIRECTION] = 0.0
    state[_STACK_N] = sn
    state[_CYCLES] = no
    return stack_v, stack_i, out, out_i


@njit(cache=True)
def turning_points(x, gate):
    """Turning points of ``x`` (values and sample indices), same rule as :func:`scan`."""
    n = x.shape[0]
    values = np.empty(n)
    index = np.empty(n, dtype=np.int64)
    if n == 0:
        return values[:0], index[:0]
    values[0] = x[0]
    index[0] = 0
    m = 1
    direction = 0
    cand_v = x[0]
    cand_i = 0
    for j in range(1, n):
        v = x[j]
        if direction > 0:
            if v >= cand_v:
                cand_v = v
                cand_i = j
            elif cand_v - v > gate:
                values[m] = cand_v
                index[m] = cand_i
                m += 1
                direction = -1
                cand_v = v
                cand_i = j
        elif direction < 0:
            if v <= cand_v:
                cand_v = v
                cand_i = j
            elif v - cand_v > gate:
                values[m] = cand_v
                index[m] = cand_i
                m += 1
                direction = 1
                cand_v = v
                cand_i = j
        else:
            if v - x[0] > gate:
                direction = 1
                cand_v = v
                cand_i = j
            elif x[0] - v > gate:
                direction = -1
                cand_v = v
                cand_i = j
    if direction != 0:
        values[m] = cand_v
        index[m] = cand_i
        m += 1
    return values[:m].copy(), index[:m].copy()
