"""Fiala tyre model as implemented in Adams/Tire (Rehnberg2008, section 4.3.1).

Few physical parameters: longitudinal slip stiffness C_kappa (CSLIP), cornering stiffness
C_alpha (CALPHA), the friction coefficients mu_max (full adhesion, UMAX) and mu_min (full
sliding, UMIN), the tyre width for the aligning moment and a rolling resistance coefficient.
No camber.

Equations (Adams/Tire "Using the Fiala Tire Model"):

* comprehensive slip S = min(1, sqrt(kappa^2 + tan^2 alpha)) and the friction
  mu = mu_max - (mu_max - mu_min) S (linear interpolation by combined slip);
* longitudinal: critical slip kappa_c = mu Fz / (2 C_kappa); below it Fx = C_kappa kappa
  (elastic), above it Fx = sign(kappa) (mu Fz - (mu Fz)^2 / (4 ``|kappa|`` C_kappa)) (sliding);
* lateral: critical angle alpha_c = atan(3 mu Fz / C_alpha), H = 1 - C_alpha ``|tan alpha|`` /
  (3 mu Fz); for ``|alpha|`` <= alpha_c Fy = -sign(alpha) mu Fz (1 - H^3), beyond it
  Fy = -sign(alpha) mu Fz;
* aligning moment: Mz = 2 mu Fz width (1 - H) H^3 sign(alpha) below alpha_c, 0 beyond;
* rolling resistance My = -r_rr Fz with the moment arm r_rr (Adams ROLLING_RESISTANCE, a
  length), forward rolling.

The longitudinal and lateral forces are computed independently (the model "does not adequately
represent combined slip", [Rehnberg2008]) except for the shared mu(S).

Sign convention: ISO-W as in :func:`roadload.tyre.magic_formula`: kappa > 0 driving gives Fx > 0,
alpha > 0 gives Fy < 0, Fz > 0 a load.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from roadload.errors import FileFormatError, InputError
from roadload.tyre._tir import TirFile

__all__ = ["FialaTyre", "FialaForces"]


@dataclass(frozen=True)
class FialaForces:
    """Forces and moments of the Fiala model (N, N m) and the friction coefficient used.

    Attributes
    ----------
    fx : numpy.ndarray
        Longitudinal force, N (ISO-W axes).
    fy : numpy.ndarray
        Lateral force, N.
    mz : numpy.ndarray
        Aligning moment, N m.
    my : numpy.ndarray
        Rolling-resistance moment, N m.
    mu : numpy.ndarray
        Friction coefficient used (between mu_min and mu_max).
    """

    fx: np.ndarray
    fy: np.ndarray
    mz: np.ndarray
    my: np.ndarray
    mu: np.ndarray


@dataclass(frozen=True)
class FialaTyre:
    """Fiala tyre parameters (SI).

    Parameters
    ----------
    cornering_stiffness : float
        C_alpha = -dFy/dalpha at zero slip (N/rad), > 0.
    longitudinal_stiffness : float
        C_kappa = dFx/dkappa at zero slip (N), > 0.
    mu_max, mu_min : float
        Friction at full adhesion and at full sliding, 0 < mu_min <= mu_max.
    width : float
        Tyre width used as the aligning-moment length scale (m), as Adams does.
    rolling_resistance_arm : float
        Rolling resistance moment arm r_rr (m): My = -r_rr Fz.
    """

    cornering_stiffness: float
    longitudinal_stiffness: float
    mu_max: float
    mu_min: float
    width: float = 0.0
    rolling_resistance_arm: float = 0.0

    def __post_init__(self) -> None:
        for name in ("cornering_stiffness", "longitudinal_stiffness", "mu_max", "mu_min"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0.0):
                raise InputError(f"FialaTyre: {name} must be a positive finite number, got {value!r}")
        if self.mu_min > self.mu_max:
            raise InputError(f"FialaTyre: mu_min ({self.mu_min}) must not exceed mu_max ({self.mu_max})")
        if self.width < 0.0 or self.rolling_resistance_arm < 0.0:
            raise InputError("FialaTyre: width and rolling_resistance_arm must be >= 0")

    @classmethod
    def from_tir(cls, tir: TirFile) -> FialaTyre:
        """Parameters of an Adams/Tire Fiala property file ([PARAMETER] CSLIP, CALPHA, UMAX,
        UMIN, ROLLING_RESISTANCE; [DIMENSION] WIDTH), converted to SI with the file's [UNITS].

        Parameters
        ----------
        tir : TirFile
            A parsed Fiala property file (:func:`roadload.tyre.read_tir`).
        """
        if tir.model != "FIALA":
            raise FileFormatError(f"{tir.source}: not a Fiala property file (PROPERTY_FILE_FORMAT = 'FIALA')")
        length, force, angle = tir.units["LENGTH"], tir.units["FORCE"], tir.units["ANGLE"]
        par = tir.sections["PARAMETER"]

        def number(section: dict, key: str, default: float | None = None) -> float:
            value = section.get(key, default)
            if not isinstance(value, float):
                raise FileFormatError(f"{tir.source}: {key} must be a number, got {value!r}")
            return value

        try:
            return cls(
                cornering_stiffness=number(par, "CALPHA") * force / angle,
                longitudinal_stiffness=number(par, "CSLIP") * force,
                mu_max=number(par, "UMAX"),
                mu_min=number(par, "UMIN"),
                width=number(tir.sections["DIMENSION"], "WIDTH", 0.0) * length,
                rolling_resistance_arm=number(par, "ROLLING_RESISTANCE", 0.0) * length,
            )
        except InputError as exc:
            raise FileFormatError(f"{tir.source}: {exc}") from exc

    def friction(self, kappa, alpha) -> np.ndarray:
        """mu interpolated between mu_max and mu_min by the comprehensive slip.

        Parameters
        ----------
        kappa : float or array_like of float
            Longitudinal slip ratio (dimensionless).
        alpha : float or array_like of float
            Slip angle, rad.
        """
        slip = np.minimum(1.0, np.sqrt(np.asarray(kappa) ** 2 + np.tan(np.asarray(alpha)) ** 2))
        return self.mu_max - (self.mu_max - self.mu_min) * slip

    def forces(self, fz, kappa, alpha) -> FialaForces:
        """Fx, Fy, Mz, My at load ``fz`` (N, >= 0), slip ratio ``kappa`` and slip angle
        ``alpha`` (rad, ``|alpha|`` < pi/2). Arrays broadcast against each other.

        Parameters
        ----------
        fz : float or array_like of float
            Vertical load, N (>= 0).
        kappa : float or array_like of float
            Longitudinal slip ratio (dimensionless; > 0 driving).
        alpha : float or array_like of float
            Slip angle, rad, ``|alpha| < pi/2``.
        """
        fz, kappa, alpha = np.broadcast_arrays(*(np.asarray(v, dtype=np.float64) for v in (fz, kappa, alpha)))
        if np.any(fz < 0.0) or not np.all(np.isfinite(fz)):
            raise InputError("FialaTyre.forces: fz must be finite and >= 0 N")
        if not (np.all(np.isfinite(kappa)) and np.all(np.abs(alpha) < 0.5 * np.pi)):
            raise InputError("FialaTyre.forces: kappa must be finite and |alpha| < pi/2 rad")
        mu = self.friction(kappa, alpha)
        mu_fz = mu * fz

        ck = self.longitudinal_stiffness
        kappa_crit = mu_fz / (2.0 * ck)
        abs_k = np.abs(kappa)
        sliding = abs_k > kappa_crit
        safe_k = np.where(sliding, abs_k, 1.0)
        fx_sliding = np.sign(kappa) * (mu_fz - mu_fz**2 / (4.0 * safe_k * ck))
        fx = np.where(sliding, fx_sliding, ck * kappa)

        ca = self.cornering_stiffness
        tan_a = np.abs(np.tan(alpha))
        safe_mu_fz = np.where(mu_fz > 0.0, mu_fz, 1.0)
        with np.errstate(over="ignore"):  # a vanishing load overflows to -inf: full sliding
            h = np.where(mu_fz > 0.0, 1.0 - ca * tan_a / (3.0 * safe_mu_fz), 0.0)
        adhesion = h > 0.0
        h = np.maximum(h, 0.0)
        fy = -np.sign(alpha) * mu_fz * np.where(adhesion, 1.0 - h**3, 1.0)
        mz = np.where(adhesion, 2.0 * mu_fz * self.width * (1.0 - h) * h**3 * np.sign(alpha), 0.0)
        my = -self.rolling_resistance_arm * fz
        return FialaForces(fx=fx, fy=fy, mz=mz, my=my, mu=mu)
