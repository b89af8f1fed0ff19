"""International Roughness Index per ASTM E1926 (Sayers' quarter-car "golden car").

The golden car (Rehnberg2008, section 4.5.1; Sayers, "On the calculation of International Roughness
Index from longitudinal road profile", TRR 1501, 1995; ASTM E1926) is a quarter car with the
parameters per unit sprung mass k1 = 653 s^-2 (tyre), k2 = 63.3 s^-2 (spring), c = 6.0 s^-1
(damper), mu = 0.15 (unsprung / sprung mass), driven at V = 80 km/h. With the states taken as
slopes (velocities divided by V),

    Z = [zs'/V, zs''/V, zu'/V, zu''/V],   dZ/dt = A Z + B s,

the input is the profile slope s, which is constant across each sample interval when the profile
is linear between samples. The exact discrete step over dt = dx / V is therefore

    Z_i = S Z_(i-1) + P s_i,   S = expm(A dt),   P = A^-1 (S - I) B,

and the rectified slope ``|Z3 - Z1|`` (suspension stroke rate over V) averaged over the intervals is
the IRI in m/m (x 1000 -> m/km). Following ASTM E1926:

* profiles sampled finer than 250 mm are first smoothed by a 250 mm moving average
  (k = round(0.25 / dx) samples);
* the car starts at rest on the road's mean slope over the first 11 m:
  Z1 = Z3 = (y(11 m) - y(0)) / 11 m, Z2 = Z4 = 0;
* the IRI of a segment is the mean rectified slope of the steps whose slope lies in it; the
  simulation runs on across segment boundaries (initialised once, at the start);
* segments are fixed sections of the stated length from the profile's start, as pavement
  management systems report them; a shorter rest at the end is a section of its own, with its
  own length (:attr:`IRIResult.length`), not merged into the one before (only a rest that holds
  no step, shorter than half the 250 mm base, is left in the last full section).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy.linalg import expm

from roadload.errors import InputError
from roadload.road._profile import Profile

K1 = 653.0  # tyre stiffness / sprung mass, 1/s^2
K2 = 63.3  # suspension stiffness / sprung mass, 1/s^2
C = 6.0  # suspension damping / sprung mass, 1/s
MU = 0.15  # unsprung mass / sprung mass
SPEED = 80.0 / 3.6  # m/s
BASE_LENGTH = 0.25  # moving-average base length, m
INIT_LENGTH = 11.0  # initialisation length, m


@dataclass(frozen=True)
class IRIResult:
    """Per-segment IRI of :func:`iri`.

    Attributes
    ----------
    start, end : ndarray
        Segment limits in m (profile coordinate).
    iri : ndarray
        IRI of each segment in m/km.
    overall : float
        IRI of the whole profile in m/km.
    """

    start: np.ndarray
    end: np.ndarray
    iri: np.ndarray
    overall: float

    @property
    def length(self) -> np.ndarray:
        """Length of each segment, m: the stated segment length, the last one shorter where the
        profile ends inside a section."""
        return self.end - self.start


def golden_car_matrices() -> tuple[np.ndarray, np.ndarray]:
    """State matrix A (4x4) and input vector B (4,) of the golden car, states as in the module doc."""
    a = np.array([
        [0.0, 1.0, 0.0, 0.0],
        [-K2, -C, K2, C],
        [0.0, 0.0, 0.0, 1.0],
        [K2 / MU, C / MU, -(K1 + K2) / MU, -C / MU],
    ])
    b = np.array([0.0, 0.0, 0.0, K1 / MU])
    return a, b


def transition_matrices(dx: float, speed: float = SPEED) -> tuple[np.ndarray, np.ndarray]:
    """Exact state-transition matrix S = expm(A dx/V) and input vector P = A^-1 (S - I) B."""
    a, b = golden_car_matrices()
    s = expm(a * (dx / speed))
    p = np.linalg.solve(a, (s - np.eye(4)) @ b)
    return s, p


def smoothed_slopes(z: np.ndarray, dx: float) -> np.ndarray:
    """Interval slopes of the profile after the 250 mm moving average (ASTM E1926).

    The slope of the k-sample moving average between samples i and i+1 equals the mean
    slope over k dx, (y[i+k] - y[i]) / (k dx); with dx >= 250 mm (k = 1) it is the plain slope.
    """
    k = max(1, int(round(BASE_LENGTH / dx)))
    return (z[k:] - z[:-k]) / (k * dx)


def initial_state(z: np.ndarray, dx: float) -> np.ndarray:
    """Golden car at rest on the mean slope of the first 11 m: Z1 = Z3 = slope, Z2 = Z4 = 0."""
    i11 = min(int(round(INIT_LENGTH / dx)), z.size - 1)
    slope = (z[i11] - z[0]) / (i11 * dx)
    return np.array([slope, 0.0, slope, 0.0])


@njit(cache=True)
def rectified_slopes(s: np.ndarray, p: np.ndarray, z0: np.ndarray, slopes: np.ndarray) -> np.ndarray:
    """|Z3 - Z1| after each step Z_i = S Z_(i-1) + P s_i (the hot loop, flat float arrays)."""
    n = slopes.size
    out = np.empty(n)
    z1, z2, z3, z4 = z0[0], z0[1], z0[2], z0[3]
    for i in range(n):
        u = slopes[i]
        n1 = s[0, 0] * z1 + s[0, 1] * z2 + s[0, 2] * z3 + s[0, 3] * z4 + p[0] * u
        n2 = s[1, 0] * z1 + s[1, 1] * z2 + s[1, 2] * z3 + s[1, 3] * z4 + p[1] * u
        n3 = s[2, 0] * z1 + s[2, 1] * z2 + s[2, 2] * z3 + s[2, 3] * z4 + p[2] * u
        n4 = s[3, 0] * z1 + s[3, 1] * z2 + s[3, 2] * z3 + s[3, 3] * z4 + p[3] * u
        z1, z2, z3, z4 = n1, n2, n3, n4
        out[i] = abs(z3 - z1)
    return out


def rectified_slope_profile(profile: Profile, track: str = "left") -> tuple[np.ndarray, np.ndarray]:
    """Rectified slope ``|Z3 - Z1|`` (m/m) of each step and the position (m) of the step's slope.

    Step i uses the slope over [x_i, x_(i+k)] (k = 1 without moving average); its position is
    the middle of that base, x_i + k dx / 2.
    """
    z = profile.track(track)
    dx = profile.dx
    k = max(1, int(round(BASE_LENGTH / dx)))
    if z.size < k + 2 or profile.length < INIT_LENGTH:
        raise InputError(f"IRI needs a profile of at least {INIT_LENGTH:g} m (ASTM E1926 initialisation); "
                         f"got {profile.length:g} m")
    slopes = smoothed_slopes(z, dx)
    s, p = transition_matrices(dx)
    rs = rectified_slopes(s, p, initial_state(z, dx), np.ascontiguousarray(slopes))
    return rs, profile.x[: slopes.size] + 0.5 * k * dx


def iri(profile: Profile, segment: float | None = None, track: str = "left"):
    """International Roughness Index in m/km (ASTM E1926).

    Parameters
    ----------
    profile : Profile
        Longitudinal profile, at least 11 m long.
    segment : float, optional
        Segment length in m. Without it the overall IRI (a float) is returned; with it an
        :class:`IRIResult` with one IRI per segment (fixed sections from the start; where the
        profile ends inside a section, that shorter last section is a segment of its own, with its
        length) and the overall IRI.
    track : str
        ``'left'`` or ``'right'``.

    Returns
    -------
    float or IRIResult
        The overall IRI in m/km, or with ``segment`` the per-segment result.

    Examples
    --------
    A road of constant grade gives the golden car no stroke (ASTM E1926 starts it on the mean slope), so its IRI
    is 0; a 1 km ISO 8608 class C road is about 8-9 m/km, per 100 m and overall:

    >>> import numpy as np
    >>> from roadload import road
    >>> grade = road.Profile.from_heights(0.03 * 0.25 * np.arange(2000), 0.25)
    >>> round(road.iri(grade), 9)
    0.0
    >>> result = road.iri(road.iso8608("C", length=1000.0, dx=0.25, seed=1), segment=100.0)
    >>> result.iri.round(1)
    array([8.7, 8.2, 7.8, 9.2, 8.7, 7.7, 8.8, 9.1, 7.8, 9.9])
    >>> round(result.overall, 2)
    8.59
    """
    rs, x_step = rectified_slope_profile(profile, track)
    overall = 1000.0 * float(rs.mean())
    if segment is None:
        return overall
    if not np.isfinite(segment) or segment <= 0:
        raise InputError(f"segment must be a positive length in m; got {segment}")
    x0 = profile.x[0]
    edges = x0 + segment * np.arange(int(np.floor(profile.length / segment + 1e-9)) + 1)
    if edges.size < 2:
        edges = np.array([x0, profile.x[-1]])
    elif np.any(x_step > edges[-1]):  # the profile ends inside a section: a shorter last segment of its own
        edges = np.append(edges, profile.x[-1])
    else:  # it ends on a section boundary (to round-off, or within half the moving-average base)
        edges[-1] = profile.x[-1]
    which = np.clip(np.searchsorted(edges, x_step, side="right") - 1, 0, edges.size - 2)
    sums = np.bincount(which, weights=rs, minlength=edges.size - 1)
    counts = np.bincount(which, minlength=edges.size - 1)
    with np.errstate(invalid="ignore"):
        values = 1000.0 * sums / counts
    return IRIResult(edges[:-1].copy(), edges[1:].copy(), values, overall)
