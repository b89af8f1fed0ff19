"""Vertical tyre: road contact height (point follower or enveloping) and the radial force.

[Rehnberg2008], section 4.3: Fiala and Magic Formula compute the vertical force
"using a point follower model combined with a linear spring and damper"; enveloping of short
obstacles (SWIFT) is approximated here by the mean road height over the contact length, a moving
average of the profile, which filters wavelengths shorter than the contact patch.

The force is Fz = k d + c d_dot for a penetration d = z_road - (z_wheel - R0) > 0 and zero when
the tyre leaves the road (lift-off), never a pulling force.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from roadload.errors import FileFormatError, InputError
from roadload.tyre._tir import TirFile

__all__ = ["VerticalTyre", "contact_height", "vertical_force"]


def _check_profile(x, z):
    x = np.asarray(x, dtype=np.float64)
    z = np.asarray(z, dtype=np.float64)
    if x.ndim != 1 or x.shape != z.shape or x.size < 2:
        raise InputError("road profile: x and z must be 1-D arrays of the same length >= 2")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(z))):
        bad = int(np.flatnonzero(~(np.isfinite(x) & np.isfinite(z)))[0])
        raise InputError(f"road profile: non-finite value at sample {bad}")
    steps = np.diff(x)
    if np.any(steps <= 0.0):
        bad = int(np.flatnonzero(steps <= 0.0)[0])
        raise InputError(f"road profile: x must increase strictly; it does not at sample {bad + 1}")
    return x, z


def contact_height(
    profile_x, profile_z, x, *, method: str = "point", contact_length: float = 0.0
) -> np.ndarray:
    """Effective road height under the wheel centre at longitudinal positions ``x`` (m).

    Parameters
    ----------
    profile_x, profile_z : array (n,)
        Road profile, positions strictly increasing (m) and heights (m).
    x : array
        Wheel positions (m), within the profile.
    method : {"point", "envelope"}
        ``"point"``: the height at the contact point (linear interpolation).
        ``"envelope"``: the mean height over a window of ``contact_length`` centred on the
        contact point (exact integral of the piecewise linear profile).
    contact_length : float
        Contact patch length 2a (m), > 0 for ``"envelope"``.
    """
    px, pz = _check_profile(profile_x, profile_z)
    x = np.asarray(x, dtype=np.float64)
    if method not in ("point", "envelope"):
        raise InputError(f"contact_height: method {method!r} unknown; accepted: 'point', 'envelope'")
    if method == "envelope" and not contact_length > 0.0:
        raise InputError("contact_height: contact_length must be > 0 m for method='envelope'")
    if x.size == 0:
        return np.empty_like(x)
    half = 0.5 * contact_length if method == "envelope" else 0.0
    lo, hi = float(x.min()) - half, float(x.max()) + half
    if lo < px[0] - 1e-12 or hi > px[-1] + 1e-12:
        raise InputError(
            f"contact_height: positions {lo:.3f}..{hi:.3f} m (with the contact window) leave the "
            f"profile {px[0]:.3f}..{px[-1]:.3f} m"
        )
    if method == "point":
        return np.interp(x, px, pz)
    # cumulative integral of the linear interpolant; its value between nodes is quadratic
    cumulative = np.concatenate(([0.0], np.cumsum(0.5 * (pz[1:] + pz[:-1]) * np.diff(px))))
    return (
        _integral(px, pz, cumulative, x + half) - _integral(px, pz, cumulative, x - half)
    ) / contact_length


def _integral(px, pz, cumulative, xq):
    """Integral of the piecewise linear profile from px[0] to xq."""
    idx = np.clip(np.searchsorted(px, xq, side="right") - 1, 0, px.size - 2)
    dx = xq - px[idx]
    slope = (pz[idx + 1] - pz[idx]) / (px[idx + 1] - px[idx])
    return cumulative[idx] + pz[idx] * dx + 0.5 * slope * dx**2


@njit(cache=True)
def vertical_force(penetration: float, penetration_rate: float, stiffness: float, damping: float) -> float:
    """Radial force of a linear spring-damper tyre with lift-off (N); compiled for time loops.

    ``penetration`` d > 0 when the tyre is compressed (m), ``penetration_rate`` its rate (m/s).
    Returns k d + c d_dot, or 0 when d <= 0 (in the air) or when the damper would pull.

    Parameters
    ----------
    penetration : float
        Tyre compression d, m (> 0 in contact).
    penetration_rate : float
        Rate of the compression, m/s.
    stiffness : float
        Radial stiffness k, N/m.
    damping : float
        Radial damping c, N s/m.
    """
    if penetration <= 0.0:
        return 0.0
    force = stiffness * penetration + damping * penetration_rate
    return force if force > 0.0 else 0.0


@dataclass(frozen=True)
class VerticalTyre:
    """Linear spring-damper tyre with lift-off (point follower or enveloping contact).

    Parameters
    ----------
    stiffness : float
        Radial stiffness k (N/m), > 0.
    damping : float
        Radial damping c (N s/m), >= 0.
    unloaded_radius : float
        Free radius R0 (m), > 0.
    contact_length : float
        Contact length 2a (m) for the enveloping contact; 0 means point follower.
    """

    stiffness: float
    damping: float = 0.0
    unloaded_radius: float = 0.3
    contact_length: float = 0.0

    def __post_init__(self) -> None:
        if not self.stiffness > 0.0 or self.damping < 0.0 or not self.unloaded_radius > 0.0:
            raise InputError("VerticalTyre: stiffness and unloaded_radius must be > 0 and damping >= 0")
        if self.contact_length < 0.0:
            raise InputError("VerticalTyre: contact_length must be >= 0 m")

    @classmethod
    def from_tir(cls, tir: TirFile, contact_length: float = 0.0) -> VerticalTyre:
        """Vertical stiffness, damping and free radius of a .tir file: [VERTICAL] of a Magic
        Formula file or [PARAMETER] of a Fiala file, converted to SI with its [UNITS].

        Parameters
        ----------
        tir : TirFile
            A parsed Magic Formula or Fiala property file (:func:`roadload.tyre.read_tir`).
        contact_length : float
            Contact length for the enveloping road height, m; 0 (default) for a point follower.
        """
        section = "PARAMETER" if tir.model == "FIALA" else "VERTICAL"
        length, force, time = tir.units["LENGTH"], tir.units["FORCE"], tir.units["TIME"]
        values = tir.sections.get(section, {})
        stiffness, damping = values.get("VERTICAL_STIFFNESS"), values.get("VERTICAL_DAMPING", 0.0)
        radius = tir.sections["DIMENSION"]["UNLOADED_RADIUS"]
        if not isinstance(stiffness, float) or not isinstance(damping, float):
            raise FileFormatError(
                f"{tir.source}: [{section}] needs numeric VERTICAL_STIFFNESS (and VERTICAL_DAMPING)"
            )
        return cls(
            stiffness=stiffness * force / length,
            damping=damping * force * time / length,
            unloaded_radius=float(radius) * length,
            contact_length=contact_length,
        )

    def road_height(self, profile_x, profile_z, x) -> np.ndarray:
        """Road height the tyre sees at positions ``x`` (m).

        Parameters
        ----------
        profile_x : array_like of float
            Positions of the road profile, m, shape ``(m,)``, increasing.
        profile_z : array_like of float
            Road heights at ``profile_x``, m, shape ``(m,)``.
        x : float or array_like of float
            Positions of the contact centre, m.
        """
        if self.contact_length > 0.0:
            return contact_height(
                profile_x, profile_z, x, method="envelope", contact_length=self.contact_length
            )
        return contact_height(profile_x, profile_z, x, method="point")

    def force(self, penetration, penetration_rate=0.0) -> np.ndarray:
        """Vectorised radial force (N) for arrays of penetration (m) and its rate (m/s).

        Parameters
        ----------
        penetration : float or array_like of float
            Tyre compression d, m (> 0 in contact).
        penetration_rate : float or array_like of float
            Rate of the compression, m/s.
        """
        d, v = np.broadcast_arrays(np.asarray(penetration, float), np.asarray(penetration_rate, float))
        f = self.stiffness * d + self.damping * v
        return np.where((d > 0.0) & (f > 0.0), f, 0.0)
