"""Stress by superposition, the critical-plane normals and the screening bounds.

sigma(t) = sum_i c_i F_i(t) at every node ((SuspensionFatigueOpt): dynamic load -> finite-element
stress -> S-N -> Miner). The normal stress on a plane of unit normal n is linear in the tensor,
sigma_n = n^T sigma n = sum_i (n^T c_i n) F_i(t), so each plane is a scalar superposition.

Screening bound (why a skipped node is provably harmless). With F_i in [lo_i, hi_i], midpoint
m_i = (lo_i + hi_i) / 2 and half range h_i = (hi_i - lo_i) / 2, sigma(t) = sigma(m) + sum_i c_i
(F_i(t) - m_i). For any seminorm phi (triangle inequality, phi(a x) = |a| phi(x)):

    phi(sigma(t)) <= B = phi(sigma(m)) + sum_i phi(c_i) h_i.

The von Mises stress is a seminorm (sqrt(3/2) times the Frobenius norm of the deviator) and
the magnitude of the largest principal stress is the spectral norm, so every value of the
signed von Mises or signed largest principal stress lies in [-B, B]: every cycle has amplitude
<= B and mean <= B. For a plane, |n^T c n| <= ||c||_2, so amplitude <= sum_i ||c_i||_2 h_i and
mean <= B_2. A block of n samples closes fewer than n cycles (each closes on turning points),
the S-N life falls with amplitude and every mean-stress correction of roadload.fatigue grows
with amplitude and mean, so

    D_block <= n / N(S_ar(A, M)).
"""

from __future__ import annotations

import numpy as np


def superpose(coefficients: np.ndarray, loads: np.ndarray) -> np.ndarray:
    """sigma[t, m, :] = sum_i coefficients[m, :, i] F_i(t).

    Parameters
    ----------
    coefficients : array (m, 6, k)
        Stress per unit load, Pa per N.
    loads : array (n, k)
        Load histories, N.

    Returns
    -------
    array (n, m, 6)
        Stress tensors ``xx yy zz xy yz zx``, Pa.
    """
    return np.einsum("mck,nk->nmc", coefficients, loads)


def plane_normals() -> np.ndarray:
    """Unit normals over the hemisphere z >= 0 (138 planes).

    Rings every 10 degrees of polar angle, about 24 sin(theta) normals per ring, and 12 on the
    equator (every 15 degrees of azimuth, so the coordinate axes and the 45-degree directions
    between them are among the normals: a uniaxial or pure-shear state finds its plane exactly).

    Returns
    -------
    array (p, 3)
    """
    normals = [(0.0, 0.0, 1.0)]
    for ring in range(1, 10):
        theta = np.radians(10.0 * ring)
        count = 12 if ring == 9 else max(1, int(round(24 * np.sin(theta))))
        span = np.pi if ring == 9 else 2.0 * np.pi  # equator: n and -n are one plane
        for phi in np.arange(count) * span / count:
            normals.append((np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi),
                            0.0 if ring == 9 else np.cos(theta)))
    return np.array(normals)


def plane_weights(normals: np.ndarray) -> np.ndarray:
    """w[p, :] with sigma_n = w[p] . (xx, yy, zz, xy, yz, zx): (nx^2, ny^2, nz^2, 2 nx ny,
    2 ny nz, 2 nz nx)."""
    nx, ny, nz = normals.T
    return np.column_stack([nx * nx, ny * ny, nz * nz, 2 * nx * ny, 2 * ny * nz, 2 * nz * nx])


def _von_mises(s: np.ndarray) -> np.ndarray:
    xx, yy, zz, xy, yz, zx = np.moveaxis(s, -1, 0)
    return np.sqrt(0.5 * ((xx - yy) ** 2 + (yy - zz) ** 2 + (zz - xx) ** 2) + 3.0 * (xy**2 + yz**2 + zx**2))


def _spectral(s: np.ndarray) -> np.ndarray:
    xx, yy, zz, xy, yz, zx = np.moveaxis(s, -1, 0)
    matrix = np.stack([np.stack([xx, xy, zx], -1), np.stack([xy, yy, yz], -1),
                       np.stack([zx, yz, zz], -1)], -2)
    return np.abs(np.linalg.eigvalsh(matrix)).max(axis=-1)


def screening_bounds(coefficients: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                     equivalent: str) -> tuple[np.ndarray, np.ndarray]:
    """Upper bounds of every cycle's amplitude A and mean M at each node (module docstring).

    Parameters
    ----------
    coefficients : array (m, 6, k)
        Pa per unit load.
    lo, hi : array (k,)
        Smallest and largest value of each load channel over the record, N.
    equivalent : str
        ``signed_von_mises``, ``max_abs_principal`` or ``critical_plane``.

    Returns
    -------
    amplitude, mean : arrays (m,), Pa
    """
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    centre = np.einsum("mck,k->mc", coefficients, mid)
    per_load = np.moveaxis(coefficients, -1, 1)  # (m, k, 6)
    if equivalent == "signed_von_mises":
        bound = _von_mises(centre) + (_von_mises(per_load) * half).sum(axis=1)
        return bound, bound
    bound = _spectral(centre) + (_spectral(per_load) * half).sum(axis=1)
    if equivalent == "critical_plane":
        return (_spectral(per_load) * half).sum(axis=1), bound
    return bound, bound
