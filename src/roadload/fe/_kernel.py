"""Compiled damage kernel: stress superposition, equivalent stress, rainflow and Miner in one pass.

For each series (a node's signed equivalent, or a node's normal stress on one plane) the load
histories are read in time blocks; a block's equivalent stress goes into a small buffer, which is
fed through turning-point detection and the rainflow stack, and every closed cycle adds its damage
at once. No cycle table is stored, so memory does not grow with the record length.

The counting is that of :func:`roadload.fatigue.rainflow` with ``residue="repeat"`` (a block
repeated to failure): turning points with a hysteresis gate (first sample one, the last sample of
a plateau the extremum), the four-point rule, then the residue counted twice over and its closed
cycles kept. Damage per cycle is that of :class:`roadload.fatigue.SNCurve` and the mean-stress
corrections of :mod:`roadload.fatigue`; the tests hold both to the fatigue package's own path.

Layout of one series' state (float64[7]): ``[started, direction, candidate, first, -, last step,
previous sample]`` (direction and candidate for a gate > 0, last step and previous sample for
gate 0).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

SIGNED_VON_MISES, MAX_ABS_PRINCIPAL, SCALAR = 0, 1, 2
MS_NONE, MS_GOODMAN, MS_GERBER, MS_MORROW, MS_SWT, MS_WALKER, MS_FKM = range(7)
_BLOCK = 2048
_STACK = 64


@njit(cache=True, inline="always")
def _max_abs_principal(xx, yy, zz, xy, yz, zx):
    """Principal stress of largest magnitude (closed form for a symmetric 3x3, Smith 1961)."""
    p1 = xy * xy + yz * yz + zx * zx
    q = (xx + yy + zz) / 3.0
    dx, dy, dz = xx - q, yy - q, zz - q
    p2 = dx * dx + dy * dy + dz * dz + 2.0 * p1
    if p2 == 0.0:
        return q
    p = math.sqrt(p2 / 6.0)
    bxx, byy, bzz, bxy, byz, bzx = dx / p, dy / p, dz / p, xy / p, yz / p, zx / p
    det = (bxx * (byy * bzz - byz * byz) - bxy * (bxy * bzz - byz * bzx) + bzx * (bxy * byz - byy * bzx))
    r = min(max(0.5 * det, -1.0), 1.0)
    phi = math.acos(r) / 3.0
    largest = q + 2.0 * p * math.cos(phi)
    smallest = q + 2.0 * p * math.cos(phi + 2.0 * math.pi / 3.0)
    return smallest if abs(smallest) > abs(largest) else largest


@njit(cache=True)
def _fill(mode, coef, loads_t, t0, t1, comp, buf):
    """Equivalent stress of samples ``t0:t1`` into ``buf``: sigma = sum_i coef[:, i] F_i(t).

    ``loads_t`` is channel-major (k, n), so each component is a vectorisable sweep over the
    block (into ``comp``, (6, block)); the equivalent is a second sweep.
    """
    k = loads_t.shape[0]
    m = t1 - t0
    if k == 3 and mode == SIGNED_VON_MISES:
        _fill_von_mises3(coef, loads_t, t0, m, buf)
        return
    if k == 3 and mode == SCALAR:  # a plane's normal stress: same arithmetic as the rows below
        a0, a1, a2 = coef[0, 0], coef[0, 1], coef[0, 2]
        f0, f1, f2 = loads_t[0], loads_t[1], loads_t[2]
        for t in range(m):
            buf[t] = a0 * f0[t0 + t] + a1 * f1[t0 + t] + a2 * f2[t0 + t]
        return
    rows = 1 if mode == SCALAR else 6
    for c in range(rows):
        row = comp[c]
        a = coef[c, 0]
        f = loads_t[0]
        for t in range(m):
            row[t] = a * f[t0 + t]
        for i in range(1, k):
            a = coef[c, i]
            f = loads_t[i]
            for t in range(m):
                row[t] += a * f[t0 + t]
    if mode == SCALAR:
        first = comp[0]
        for t in range(m):
            buf[t] = first[t]
        return
    xx, yy, zz, xy, yz, zx = comp[0], comp[1], comp[2], comp[3], comp[4], comp[5]
    if mode == MAX_ABS_PRINCIPAL:
        for t in range(m):
            buf[t] = _max_abs_principal(xx[t], yy[t], zz[t], xy[t], yz[t], zx[t])
        return
    zero_trace = False
    for t in range(m):
        vm = math.sqrt(0.5 * ((xx[t] - yy[t]) ** 2 + (yy[t] - zz[t]) ** 2 + (zz[t] - xx[t]) ** 2)
                       + 3.0 * (xy[t] * xy[t] + yz[t] * yz[t] + zx[t] * zx[t]))
        trace = xx[t] + yy[t] + zz[t]
        buf[t] = -vm if trace < 0.0 else vm
        zero_trace |= trace == 0.0
    if zero_trace:  # pure shear: the sign of the largest-magnitude principal stress (rare path)
        for t in range(m):
            if xx[t] + yy[t] + zz[t] == 0.0 and _max_abs_principal(xx[t], yy[t], zz[t], xy[t], yz[t], zx[t]) < 0.0:
                buf[t] = -abs(buf[t])


@njit(cache=True)
def _fill_von_mises3(coef, loads_t, t0, m, buf):
    """Signed von Mises of three load channels in one vectorisable sweep (coefficients in
    registers, no component rows written); same arithmetic as the general path."""
    a0, a1, a2 = coef[0, 0], coef[0, 1], coef[0, 2]
    b0, b1, b2 = coef[1, 0], coef[1, 1], coef[1, 2]
    c0, c1, c2 = coef[2, 0], coef[2, 1], coef[2, 2]
    d0, d1, d2 = coef[3, 0], coef[3, 1], coef[3, 2]
    e0, e1, e2 = coef[4, 0], coef[4, 1], coef[4, 2]
    g0, g1, g2 = coef[5, 0], coef[5, 1], coef[5, 2]
    f0, f1, f2 = loads_t[0], loads_t[1], loads_t[2]
    zero_trace = False
    for t in range(m):
        x, y, z = f0[t0 + t], f1[t0 + t], f2[t0 + t]
        xx = a0 * x + a1 * y + a2 * z
        yy = b0 * x + b1 * y + b2 * z
        zz = c0 * x + c1 * y + c2 * z
        xy = d0 * x + d1 * y + d2 * z
        yz = e0 * x + e1 * y + e2 * z
        zx = g0 * x + g1 * y + g2 * z
        vm = math.sqrt(0.5 * ((xx - yy) ** 2 + (yy - zz) ** 2 + (zz - xx) ** 2)
                       + 3.0 * (xy * xy + yz * yz + zx * zx))
        trace = xx + yy + zz
        buf[t] = -vm if trace < 0.0 else vm
        zero_trace |= trace == 0.0
    if zero_trace:  # pure shear: the sign of the largest-magnitude principal stress (rare path)
        for t in range(m):
            x, y, z = f0[t0 + t], f1[t0 + t], f2[t0 + t]
            xx = a0 * x + a1 * y + a2 * z
            yy = b0 * x + b1 * y + b2 * z
            zz = c0 * x + c1 * y + c2 * z
            if xx + yy + zz == 0.0:
                xy = d0 * x + d1 * y + d2 * z
                yz = e0 * x + e1 * y + e2 * z
                zx = g0 * x + g1 * y + g2 * z
                if _max_abs_principal(xx, yy, zz, xy, yz, zx) < 0.0:
                    buf[t] = -abs(buf[t])


@njit(cache=True, inline="always")
def _cycle_damage(stress_range, mean, sn, ms_code, ms):
    """Damage n / N of one closed cycle; -1.0 flags a mean stress at or past the static limit.

    ``sn = (k, sd, nd, k2, n_cutoff)`` as :class:`roadload.fatigue.SNCurve`; ``ms`` the
    correction's parameter (ultimate, sigma'_f, gamma or M).
    """
    a = stress_range * 0.5
    if ms_code == MS_GOODMAN or ms_code == MS_MORROW:
        if mean >= ms[0]:
            return -1.0
        a = a / (1.0 - mean / ms[0])
    elif ms_code == MS_GERBER:
        if mean >= ms[0]:
            return -1.0
        tensile = max(mean, 0.0)
        a = a / (1.0 - (tensile / ms[0]) ** 2)
    elif ms_code == MS_SWT:
        a = math.sqrt(max(mean + a, 0.0) * a)
    elif ms_code == MS_WALKER:
        a = max(mean + a, 0.0) ** (1.0 - ms[0]) * a ** ms[0]
    elif ms_code == MS_FKM:
        if a > 0.0:
            m = ms[0]
            ratio = mean / a
            if ratio < -1.0:
                factor = 1.0 / (1.0 - m)
            elif ratio <= 1.0:
                factor = 1.0 / (1.0 + m * ratio)
            elif ratio < 3.0:
                factor = (1.0 + m / 3.0) / (1.0 + m) / (1.0 + m / 3.0 * ratio)
            else:
                factor = (3.0 + m) / (3.0 * (1.0 + m) ** 2)
            a = a / factor
        else:
            a = 0.0
    if not a > 0.0:
        return 0.0
    ratio = a / sn[1]
    if ratio >= 1.0:
        n = sn[2] * ratio ** (-sn[0])
    elif math.isinf(sn[3]):
        return 0.0
    else:
        n = sn[2] * ratio ** (-sn[3])
    if n > sn[4]:
        return 0.0
    return 1.0 / n


@njit(cache=True, inline="always")
def _push(v, stack, sn, acc, sn_curve, ms_code, ms):
    """Put turning point ``v`` on the stack, closing cycles by the four-point rule.

    ``acc = [damage, largest range, static-failure flag]`` is updated in place; returns the new
    stack size. The caller has made room for one more point.
    """
    b = stack[sn - 1] if sn >= 1 else 0.0
    r_top = abs(b - stack[sn - 2]) if sn >= 2 else 0.0
    x = abs(v - b)
    while sn >= 3 and x >= r_top:
        if r_top > abs(stack[sn - 2] - stack[sn - 3]):
            break
        a = stack[sn - 2]
        d = _cycle_damage(r_top, (a + b) * 0.5, sn_curve, ms_code, ms)
        if d < 0.0:
            acc[2] = 1.0
        else:
            acc[0] += d
        acc[1] = max(acc[1], r_top)
        sn -= 2
        b = stack[sn - 1]
        if sn >= 2:
            r_top = abs(b - stack[sn - 2])
        x = abs(v - b)
    stack[sn] = v
    return sn + 1


@njit(cache=True)
def _grow(stack, needed):
    bigger = np.empty(max(2 * stack.shape[0], needed))
    bigger[: stack.shape[0]] = stack
    return bigger


@njit(cache=True)
def _turns(buf, m, gate, state, turn):
    """Turning points of ``buf[:m]`` into ``turn``; returns how many.

    Gate 0: a turning point is the previous sample wherever the step changes sign against the
    last non-zero step, found without a branch (the candidate is written every time and the
    count advanced by the 0/1 test). A gate > 0 keeps the running extremum until the signal has
    moved back from it by more than the gate. Both give the turning points of
    roadload.fatigue.rainflow (first sample one, the last sample of a plateau the extremum).
    """
    n = 0
    j = 0
    if state[0] == 0.0 and m > 0:
        state[0] = 1.0
        state[2] = state[3] = state[6] = buf[0]
        state[1] = state[5] = 0.0
        turn[0] = buf[0]
        n = 1
        j = 1
    if gate == 0.0:
        last = state[5]
        prev = state[6]
        for jj in range(j, m):
            v = buf[jj]
            step = v - prev
            turn[n] = prev
            n += ((step > 0.0) & (last < 0.0)) | ((step < 0.0) & (last > 0.0))
            last = step if step != 0.0 else last
            prev = v
        state[5] = last
        state[6] = prev
        return n
    direction, cand, first = state[1], state[2], state[3]
    for jj in range(j, m):
        v = buf[jj]
        if direction > 0.0:
            if v >= cand:
                cand = v
            elif cand - v > gate:
                turn[n] = cand
                n += 1
                direction = -1.0
                cand = v
        elif direction < 0.0:
            if v <= cand:
                cand = v
            elif v - cand > gate:
                turn[n] = cand
                n += 1
                direction = 1.0
                cand = v
        elif v - first > gate:
            direction = 1.0
            cand = v
        elif first - v > gate:
            direction = -1.0
            cand = v
    state[1], state[2] = direction, cand
    return n


@njit(cache=True)
def _push_all(turn, n, stack, sn, acc, sn_curve, ms_code, ms):
    """Turning points ``turn[:n]`` onto the stack (room made by the caller); the four-point rule
    closes cycles, each adding its damage to ``acc``. Returns the new stack size."""
    for q in range(n):
        sn = _push(turn[q], stack, sn, acc, sn_curve, ms_code, ms)
    return sn


@njit(cache=True)
def _pending(gate, state):
    """The extremum not yet pushed when the signal ends (NaN if none)."""
    if state[0] == 0.0:
        return np.nan
    if gate == 0.0:
        return state[6] if state[5] != 0.0 else np.nan
    return state[2] if state[1] != 0.0 else np.nan


@njit(cache=True)
def _count(x, gate, acc, sn_curve, ms_code, ms):
    """Closed cycles of ``x`` (a whole signal) with its last extremum, the stack dropped."""
    state = np.zeros(7)
    turn = np.empty(x.shape[0] + 1)
    stack = np.empty(x.shape[0] + 2)
    n = _turns(x, x.shape[0], gate, state, turn)
    sn = _push_all(turn, n, stack, 0, acc, sn_curve, ms_code, ms)
    last = _pending(gate, state)
    if last == last:
        _push(last, stack, sn, acc, sn_curve, ms_code, ms)


@njit(cache=True)
def _close(gate, state, stack, sn, acc, sn_curve, ms_code, ms):
    """End of the record: push the pending extremum (``stack`` has room for it), then close the
    residue as for a repeated block: count it twice over and keep the closed cycles."""
    last = _pending(gate, state)
    if last == last:
        sn = _push(last, stack, sn, acc, sn_curve, ms_code, ms)
    if sn >= 2:
        doubled = np.empty(2 * sn)
        doubled[:sn] = stack[:sn]
        doubled[sn:] = stack[:sn]
        _count(doubled, gate, acc, sn_curve, ms_code, ms)


@njit(cache=True)
def _series_damage(mode, coef, loads_t, gate, sn_curve, ms_code, ms, comp, buf, turn, acc):
    """Damage of one series over the whole record into ``acc`` (reset here)."""
    acc[0] = 0.0
    acc[1] = 0.0
    acc[2] = 0.0
    state = np.zeros(7)  # started, direction, candidate, first, -, last step, previous sample
    stack = np.empty(_STACK)
    sn = 0
    n = loads_t.shape[1]
    for t0 in range(0, n, _BLOCK):
        t1 = min(n, t0 + _BLOCK)
        _fill(mode, coef, loads_t, t0, t1, comp, buf)
        count = _turns(buf, t1 - t0, gate, state, turn)
        if sn + count + 1 > stack.shape[0]:
            stack = _grow(stack, sn + count + 1)
        sn = _push_all(turn, count, stack, sn, acc, sn_curve, ms_code, ms)
    _close(gate, state, stack, sn, acc, sn_curve, ms_code, ms)


@njit(cache=True)
def _grow_rows(stacks, needed):
    bigger = np.empty((stacks.shape[0], max(2 * stacks.shape[1], needed)))
    bigger[:, : stacks.shape[1]] = stacks
    return bigger


@njit(cache=True, parallel=True)
def tensor_damage(coef, loads_t, mode, gate, sn_curve, ms_code, ms, damage, largest_range, failed):
    """Damage per block of nodes ``coef`` (m, 6, k) under ``loads_t`` (k, n, channel-major),
    signed equivalent ``mode``; writes ``damage``, ``largest_range`` (Pa) and ``failed`` (a mean
    stress at the correction's static limit)."""
    for node in prange(coef.shape[0]):
        comp, buf, turn = np.empty((6, _BLOCK)), np.empty(_BLOCK), np.empty(_BLOCK + 1)
        acc = np.zeros(3)
        _series_damage(mode, coef[node], loads_t, gate, sn_curve, ms_code, ms, comp, buf, turn, acc)
        damage[node] = acc[0]
        largest_range[node] = acc[1]
        failed[node] = acc[2] != 0.0


@njit(cache=True, parallel=True)
def plane_damage(plane_coef, loads_t, gate, sn_curve, ms_code, ms, damage, largest_range, plane, failed):
    """Critical plane: normal-stress coefficients ``plane_coef`` (m, planes, k); per node the
    damage of the worst plane, its largest range and the plane's index.

    Each time block of the loads is read once per node and serves every plane (it stays in
    cache); each plane carries its own turning-point state and rainflow stack across blocks.
    """
    planes = plane_coef.shape[1]
    n = loads_t.shape[1]
    for node in prange(plane_coef.shape[0]):
        comp, buf, turn = np.empty((6, _BLOCK)), np.empty(_BLOCK), np.empty(_BLOCK + 1)
        states = np.zeros((planes, 7))
        acc = np.zeros((planes, 3))
        stacks = np.empty((planes, _STACK))
        sizes = np.zeros(planes, dtype=np.int64)
        for t0 in range(0, n, _BLOCK):
            t1 = min(n, t0 + _BLOCK)
            for p in range(planes):
                _fill(SCALAR, plane_coef[node, p:p + 1, :], loads_t, t0, t1, comp, buf)
                count = _turns(buf, t1 - t0, gate, states[p], turn)
                if sizes[p] + count + 1 > stacks.shape[1]:
                    stacks = _grow_rows(stacks, sizes[p] + count + 1)
                sizes[p] = _push_all(turn, count, stacks[p], sizes[p], acc[p], sn_curve, ms_code, ms)
        best, best_range, best_plane, bad = -1.0, 0.0, 0, False
        for p in range(planes):
            _close(gate, states[p], stacks[p], sizes[p], acc[p], sn_curve, ms_code, ms)
            bad |= acc[p, 2] != 0.0
            if acc[p, 0] > best:
                best, best_range, best_plane = acc[p, 0], acc[p, 1], p
        damage[node] = best
        largest_range[node] = best_range
        plane[node] = best_plane
        failed[node] = bad
