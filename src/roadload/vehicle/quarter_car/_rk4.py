"""Compiled fixed-step RK4 integration of the non-linear quarter car (flat float arrays only).

Parameter vector ``p`` (all SI): 0 m_s, 1 m_u, 2 k, 3 k_t, 4 c_t, 5 static wheel load W,
6 bump-stop clearance, 7 bump-stop stiffness, 8 bump-stop cubic coefficient, 9 rebound-stop
clearance, 10 rebound-stop stiffness, 11 lift-off flag (1.0 on). Clearances of inactive stops are
+inf. The damper is the piecewise-linear curve (``damper_v``, ``damper_f``), extension velocity
positive, tension force positive, extrapolated along its end segments.
"""

from __future__ import annotations

from numba import njit

N_CHANNELS = 9  # the 7 linear outputs, the tyre contact force and the contact flag


@njit(cache=True)
def damper_curve(v, damper_v, damper_f):  # pragma: no cover - compiled
    n = damper_v.shape[0]
    if v <= damper_v[0]:
        i = 0
    elif v >= damper_v[n - 1]:
        i = n - 2
    else:
        lo, hi = 0, n - 1
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if damper_v[mid] <= v:
                lo = mid
            else:
                hi = mid
        i = lo
    slope = (damper_f[i + 1] - damper_f[i]) / (damper_v[i + 1] - damper_v[i])
    return damper_f[i] + slope * (v - damper_v[i])


@njit(cache=True)
def _forces(x0, x1, x2, x3, road, road_rate, p, damper_v, damper_f):  # pragma: no cover - compiled
    """Suspension force on the body (up positive) and total tyre contact force (compression positive)."""
    extension = x0 - x1
    suspension = -p[2] * extension - damper_curve(x2 - x3, damper_v, damper_f)
    bump = -extension - p[6]
    if bump > 0.0:
        suspension += p[7] * bump + p[8] * bump * bump * bump
    rebound = extension - p[9]
    if rebound > 0.0:
        suspension -= p[10] * rebound
    deflection = p[5] / p[3] + road - x1
    tyre = p[3] * deflection + p[4] * (road_rate - x3)
    if p[11] > 0.0:
        if deflection <= 0.0 or tyre < 0.0:
            tyre = 0.0
    return suspension, tyre, deflection


@njit(cache=True)
def run_rk4(z, z_rate_out, dt, substeps, x_start, p, damper_v, damper_f, out):  # pragma: no cover - compiled
    """Integrate over the samples of ``z``; the road is the straight line between samples.

    Writes ``out`` (n, 9): body_z, wheel_z, body_velocity, wheel_velocity, suspension_travel,
    tyre_force (dynamic, total - W), body_acceleration, tyre_contact_force, contact (1/0).
    ``z_rate_out`` is the road velocity used for the tyre-damper term of the sampled outputs.
    """
    n = z.shape[0]
    ms, mu, w = p[0], p[1], p[5]
    h = dt / substeps
    x0, x1, x2, x3 = x_start[0], x_start[1], x_start[2], x_start[3]
    for k in range(n):
        suspension, tyre, deflection = _forces(x0, x1, x2, x3, z[k], z_rate_out[k], p, damper_v, damper_f)
        out[k, 0] = x0
        out[k, 1] = x1
        out[k, 2] = x2
        out[k, 3] = x3
        out[k, 4] = x0 - x1
        out[k, 5] = tyre - w
        out[k, 6] = suspension / ms
        out[k, 7] = tyre
        out[k, 8] = 1.0 if (deflection > 0.0 and tyre > 0.0) else 0.0
        if k == n - 1:
            break
        slope = (z[k + 1] - z[k]) / dt
        for j in range(substeps):
            road0 = z[k] + slope * (j * h)
            road_half = road0 + slope * (0.5 * h)
            road1 = road0 + slope * h
            s1, t1, _ = _forces(x0, x1, x2, x3, road0, slope, p, damper_v, damper_f)
            k1a, k1b, k1c, k1d = x2, x3, s1 / ms, (t1 - s1 - w) / mu
            s2, t2, _ = _forces(x0 + 0.5 * h * k1a, x1 + 0.5 * h * k1b, x2 + 0.5 * h * k1c,
                                x3 + 0.5 * h * k1d, road_half, slope, p, damper_v, damper_f)
            k2a, k2b = x2 + 0.5 * h * k1c, x3 + 0.5 * h * k1d
            k2c, k2d = s2 / ms, (t2 - s2 - w) / mu
            s3, t3, _ = _forces(x0 + 0.5 * h * k2a, x1 + 0.5 * h * k2b, x2 + 0.5 * h * k2c,
                                x3 + 0.5 * h * k2d, road_half, slope, p, damper_v, damper_f)
            k3a, k3b = x2 + 0.5 * h * k2c, x3 + 0.5 * h * k2d
            k3c, k3d = s3 / ms, (t3 - s3 - w) / mu
            s4, t4, _ = _forces(x0 + h * k3a, x1 + h * k3b, x2 + h * k3c, x3 + h * k3d,
                                road1, slope, p, damper_v, damper_f)
            k4a, k4b = x2 + h * k3c, x3 + h * k3d
            k4c, k4d = s4 / ms, (t4 - s4 - w) / mu
            x0 += h / 6.0 * (k1a + 2.0 * k2a + 2.0 * k3a + k4a)
            x1 += h / 6.0 * (k1b + 2.0 * k2b + 2.0 * k3b + k4b)
            x2 += h / 6.0 * (k1c + 2.0 * k2c + 2.0 * k3c + k4c)
            x3 += h / 6.0 * (k1d + 2.0 * k2d + 2.0 * k3d + k4d)
