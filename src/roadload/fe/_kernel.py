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

Layout of one series' state (float64[5]): ``[started, direction, candidate, first, stack_size]``.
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
def _fill(mode, coef, loads, t0, t1, buf):
    """Equivalent stress of samples ``t0:t1`` into ``buf``: sigma = sum_i coef[:, i] F_i(t)."""
    k = loads.shape[1]
    if mode == SCALAR:
        for t in range(t0, t1):
            s = 0.0
            for i in range(k):
                s += coef[0, i] * loads[t, i]
            buf[t - t0] = s
        return
    for t in range(t0, t1):
        xx = yy = zz = xy = yz = zx = 0.0
        for i in range(k):
            f = loads[t, i]
            xx += coef[0, i] * f
            yy += coef[1, i] * f
            zz += coef[2, i] * f
            xy += coef[3, i] * f
            yz += coef[4, i] * f
            zx += coef[5, i] * f
        if mode == MAX_ABS_PRINCIPAL:
            buf[t - t0] = _max_abs_principal(xx, yy, zz, xy, yz, zx)
            continue
        vm = math.sqrt(0.5 * ((xx - yy) ** 2 + (yy - zz) ** 2 + (zz - xx) ** 2)
                       + 3.0 * (xy * xy + yz * yz + zx * zx))
        trace = xx + yy + zz
        if trace == 0.0:  # pure shear: the sign of the largest-magnitude principal stress
            trace = _max_abs_principal(xx, yy, zz, xy, yz, zx)
        buf[t - t0] = -vm if trace < 0.0 else vm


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


@njit(cache=True)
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
def _grow(stack):
    bigger = np.empty(2 * stack.shape[0])
    bigger[: stack.shape[0]] = stack
    return bigger


@njit(cache=True)
def _feed(buf, m, gate, state, stack, acc, sn_curve, ms_code, ms):
    """Turning points of ``buf[:m]`` onto the stack; returns the (possibly grown) stack."""
    sn = int(state[4])
    direction = state[1]
    cand = state[2]
    first = state[3]
    j = 0
    if state[0] == 0.0 and m > 0:
        cand = first = buf[0]
        direction = 0.0
        sn = _push(first, stack, sn, acc, sn_curve, ms_code, ms)
        state[0] = 1.0
        j = 1
    for jj in range(j, m):
        v = buf[jj]
        turn = False
        if direction > 0.0:
            if v >= cand:
                cand = v
            elif cand - v > gate:
                turn = True
                direction = -1.0
        elif direction < 0.0:
            if v <= cand:
                cand = v
            elif v - cand > gate:
                turn = True
                direction = 1.0
        elif v - first > gate:
            direction = 1.0
            cand = v
        elif first - v > gate:
            direction = -1.0
            cand = v
        if turn:
            if sn + 1 > stack.shape[0]:
                stack = _grow(stack)
            sn = _push(cand, stack, sn, acc, sn_curve, ms_code, ms)
            cand = v
    state[1] = direction
    state[2] = cand
    state[3] = first
    state[4] = sn
    return stack


@njit(cache=True)
def _finish(gate, state, stack, acc, sn_curve, ms_code, ms):
    """Push the pending extremum, then close the residue as for a repeated block: count the
    residue followed by itself (four-point rule) and keep the closed cycles."""
    sn = int(state[4])
    if state[0] != 0.0 and state[1] != 0.0:
        if sn + 1 > stack.shape[0]:
            stack = _grow(stack)
        sn = _push(state[2], stack, sn, acc, sn_curve, ms_code, ms)
    if sn < 2:
        return
    doubled = np.empty(2 * sn)
    doubled[:sn] = stack[:sn]
    doubled[sn:] = stack[:sn]
    inner = np.zeros(5)
    inner_stack = np.empty(2 * sn + 1)
    _feed(doubled, 2 * sn, gate, inner, inner_stack, acc, sn_curve, ms_code, ms)
    if inner[1] != 0.0:
        _push(inner[2], inner_stack, int(inner[4]), acc, sn_curve, ms_code, ms)


@njit(cache=True)
def _series_damage(mode, coef, loads, gate, sn_curve, ms_code, ms, buf, acc):
    """Damage of one series over the whole record into ``acc`` (reset here)."""
    acc[0] = 0.0
    acc[1] = 0.0
    acc[2] = 0.0
    state = np.zeros(5)
    stack = np.empty(_STACK)
    n = loads.shape[0]
    for t0 in range(0, n, _BLOCK):
        t1 = min(n, t0 + _BLOCK)
        _fill(mode, coef, loads, t0, t1, buf)
        stack = _feed(buf, t1 - t0, gate, state, stack, acc, sn_curve, ms_code, ms)
    _finish(gate, state, stack, acc, sn_curve, ms_code, ms)


@njit(cache=True, parallel=True)
def tensor_damage(coef, loads, mode, gate, sn_curve, ms_code, ms, damage, largest_range, failed):
    """Damage per block of nodes ``coef`` (m, 6, k) under ``loads`` (n, k), signed equivalent
    ``mode``; writes ``damage``, ``largest_range`` (Pa) and ``failed`` (static limit reached)."""
    for node in prange(coef.shape[0]):
        buf = np.empty(_BLOCK)
        acc = np.zeros(3)
        _series_damage(mode, coef[node], loads, gate, sn_curve, ms_code, ms, buf, acc)
        damage[node] = acc[0]
        largest_range[node] = acc[1]
        failed[node] = acc[2] != 0.0


@njit(cache=True, parallel=True)
def plane_damage(plane_coef, loads, gate, sn_curve, ms_code, ms, damage, largest_range, plane, failed):
    """Critical plane: normal-stress coefficients ``plane_coef`` (m, planes, k); per node the
    damage of the worst plane, its largest range and the plane's index."""
    planes = plane_coef.shape[1]
    for node in prange(plane_coef.shape[0]):
        buf = np.empty(_BLOCK)
        acc = np.zeros(3)
        best, best_range, best_plane, bad = -1.0, 0.0, 0, False
        for p in range(planes):
            _series_damage(SCALAR, plane_coef[node, p:p + 1, :], loads, gate, sn_curve, ms_code, ms, buf, acc)
            bad |= acc[2] != 0.0
            if acc[0] > best:
                best, best_range, best_plane = acc[0], acc[1], p
        damage[node] = best
        largest_range[node] = best_range
        plane[node] = best_plane
        failed[node] = bad
