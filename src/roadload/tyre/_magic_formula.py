"""Magic Formula tyre model, steady state: MF 5.2 and MF 6.1 (MF 6.2 files use the 6.1 set).

The generic formula (Rehnberg2008, eq. 3)

    F = D sin(C arctan(B q - E (B q - arctan(B q))))

with load, camber and pressure dependent factors B, C, D, E and shifts SH, SV, for pure slip
Fx0(kappa), Fy0(alpha); combined slip by the weighting functions G_xa, G_yk and the kappa induced
side force SV_yk; aligning moment Mz = -t Fy' + Mzr + s Fx from the pneumatic trail t and the
residual torque Mzr.

Equations
---------
MF 6.1: Pacejka, *Tire and Vehicle Dynamics*, 3rd ed. (2012), section 4.3.2 and the equation
list 4.E1-4.E78, without turn slip (all zeta = 1) and without the low-speed reductions. Where
the published MF-Tyre 6.1 equations (Besselink, Schmeitz, Pacejka 2010, appendix) differ from
the book and the .tir files carry the paper's coefficients, the paper is followed: the trail
factors Bt (A58, QBZ4 gamma + QBZ5 ``|gamma|``, no QBZ6) and Dt (A60, QDZ3 gamma), the equivalent
slip angles for Mz (A54, A55) and the moment arm s (A56). Mz' uses Fy' = G_yk Fy0 (4.E74), Fy0
at zero camber.

MF 5.2: the MF-Tyre 5.2 equation manual (Pacejka 2002 form): no pressure terms, camber through
LGAX / LGAY / LGAZ, PHY3 in SH_y, PVY3/PVY4 in SV_y, K_ya = PKY1 Fz0 sin(2 atan(Fz /
(PKY2 Fz0))) (1 - PKY3 ``|gamma*|``), Mz' = -t (Fy - SV_yk).

Where these sources leave room, the choices are MFeval's (Furlan's MATLAB toolbox, which its
author validated against TNO's MF-Tyre, and its Julia port MFeval.jl), whose outputs on the
three example files these equations reproduce to round-off (tests/test_tyre_mfeval.py):
camber enters the lateral terms and SHt, Et, Dr as gamma*, also for MF 5.2, and Fx, Bt, Dt and
s as gamma itself; in Mz' = -t Fy' of MF 6.1, Fy' = G_yk Fy0(gamma = 0) with G_yk at the actual
camber; the trail t carries the factor LFZO.

Options fixed here: forward rolling (V_cx > 0), A_mu = 1 in the LMU' scaling (4.E8: the book
suggests 10; MFeval takes 1, which its author found to match TNO, so LMUX' = LMUX), no speed
dependence of the friction (LMUV, absent from the example files, is not used). By default
alpha* = alpha and gamma* = gamma (MFeval's useMode x1x, "revoke alpha_star");
``alpha_star=True`` takes alpha* = tan(alpha), gamma* = sin(gamma) (4.E3, 4.E4; MFeval's x2x).
The validity ranges of the file are ignored, clamped or enforced on request (``limits=``). A
tyre mounted on the side opposite to TYRESIDE is evaluated as the mirror image.

Sign convention
---------------
ISO-W (TYDEX W-axis system, as in MF-Tyre and MFeval): x along the wheel heading, y to the left,
z up; Fz > 0 is a load (compression); kappa > 0 driving; alpha > 0 when the contact point slides
to the left (V_cy > 0), which gives Fy < 0 for a .tir fit with PKY1 < 0; Mz about the upward
z-axis.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from roadload.errors import InputError
from roadload.tyre._tir import TirFile

__all__ = ["MagicFormula", "MFForces", "magic_formula"]

_A_MU = 1.0  # 4.E8 as MFeval (the book suggests 10); LMU' = LMU
_EPS = 1e-6  # the epsilon_x, epsilon_y, epsilon_K guards of 4.E6 / 4.E18 / 4.E26 / 4.E39


def magic_formula(q, b, c, d, e):
    """The generic Magic Formula D sin(C atan(B q - E (B q - atan(B q)))) (Rehnberg2008, eq. 3).

    Parameters
    ----------
    q : float or array_like of float
        The input quantity: longitudinal slip kappa (dimensionless) or slip angle alpha (rad).
    b : float or array_like of float
        Stiffness factor B, in 1 over the unit of ``q``.
    c : float or array_like of float
        Shape factor C (dimensionless).
    d : float or array_like of float
        Peak value D, in the unit of the output (N for a force, N m for a moment).
    e : float or array_like of float
        Curvature factor E (dimensionless).
    """
    bq = b * q
    return d * np.sin(c * np.arctan(bq - e * (bq - np.arctan(bq))))


def _sign(x):
    return np.where(x >= 0.0, 1.0, -1.0)


@dataclass(frozen=True)
class MFForces:
    """Forces and moment of :meth:`MagicFormula.forces` in the ISO-W axes (N, N m).

    Also the slip stiffnesses at the operating point: ``kxk`` dFx0/dkappa (N), ``kya``
    dFy0/dalpha (N/rad), the friction coefficients ``mux``, ``muy``, and the two parts of the
    aligning moment: the pneumatic trail ``trail`` t (m, 4.E73) and the residual torque ``mzr``
    (N m, 4.E75), Mz = -t Fy' + Mzr + s Fx.

    Attributes
    ----------
    fx : numpy.ndarray
        Longitudinal force, N (ISO-W axes).
    fy : numpy.ndarray
        Lateral force, N.
    mz : numpy.ndarray
        Aligning moment, N m.
    kxk : numpy.ndarray
        Longitudinal slip stiffness dFx0/dkappa, N.
    kya : numpy.ndarray
        Cornering stiffness dFy0/dalpha, N/rad.
    mux : numpy.ndarray
        Longitudinal friction coefficient.
    muy : numpy.ndarray
        Lateral friction coefficient.
    trail : numpy.ndarray
        Pneumatic trail t, m.
    mzr : numpy.ndarray
        Residual torque Mzr, N m.
    """

    fx: np.ndarray
    fy: np.ndarray
    mz: np.ndarray
    kxk: np.ndarray
    kya: np.ndarray
    mux: np.ndarray
    muy: np.ndarray
    trail: np.ndarray
    mzr: np.ndarray


class MagicFormula:
    """Steady-state Magic Formula from a .tir property file.

    Parameters
    ----------
    tir : TirFile
        Parsed property file (:func:`roadload.tyre.read_tir`). FITTYP selects the equations.
    side : {'left', 'right'}, optional
        The side the tyre is mounted on; one mounted opposite to the file's TYRESIDE is evaluated
        as its mirror image (y -> -y). Default the file's side (no mirroring).

    Attributes
    ----------
    version : str
        ``"5.2"`` or ``"6.1"``.
    fz0 : float
        Nominal load FNOMIN (N).
    r0 : float
        Unloaded radius (m).
    limits : dict
        Validity ranges in the file (``FZMIN``, ``FZMAX``, ``KPUMIN``, ... when present).
    """

    def __init__(self, tir: TirFile, *, side: str | None = None) -> None:
        self.source = tir.source
        measured = str(tir.get("MODEL", "TYRESIDE", "LEFT")).strip().upper()
        if measured not in ("LEFT", "RIGHT", "SYMMETRIC"):
            raise InputError(f"{tir.source}: TYRESIDE = {measured!r}; accepted: 'LEFT', 'RIGHT', 'SYMMETRIC'")
        if side is not None and side.upper() not in ("LEFT", "RIGHT"):
            raise InputError(f"MagicFormula: side {side!r} unknown; accepted: 'left', 'right' or None")
        self.measured_side = measured
        self.side = measured if side is None else side.upper()
        # a tyre mounted on the other side than measured is the mirror image (y -> -y)
        self._mirror = measured != "SYMMETRIC" and self.side != measured
        self.version = tir.version
        self.fittyp = tir.fittyp
        self._p = tir.parameters()
        self.fz0 = self._p["FNOMIN"]
        self.r0 = self._p["UNLOADED_RADIUS"]
        if self.fz0 <= 0.0 or self.r0 <= 0.0:
            raise InputError(f"{tir.source}: FNOMIN and UNLOADED_RADIUS must be positive")
        if self._p["PKY2"] == 0.0 or self._p["PCX1"] == 0.0 or self._p["PCY1"] == 0.0:
            raise InputError(
                f"{tir.source}: PKY2, PCX1 and PCY1 must be non-zero (they divide in 4.E16, 4.E25, 4.E26)"
            )
        self.nominal_pressure = self._p.get("NOMPRES", 0.0)
        self.inflation_pressure = self._p.get("INFLPRES", self.nominal_pressure)
        self.limits: dict[str, float] = {
            key: self._p[key]
            for key in ("FZMIN", "FZMAX", "KPUMIN", "KPUMAX", "ALPMIN", "ALPMAX", "CAMMIN", "CAMMAX")
            if key in self._p
        }

    def _low_load_scale(self, fz, mode: str):
        """Below FZMIN the clamped evaluation runs at FZMIN and the forces are scaled by
        Fz / FZMIN (as TU/e's MF5ss_eval does), so a lifted tyre (Fz = 0) still carries nothing."""
        fz_min = self.limits.get("FZMIN", 0.0)
        if mode != "clamp" or fz_min <= 0.0:
            return 1.0
        return np.where(fz < fz_min, fz / fz_min, 1.0)

    def _apply_limits(self, mode: str, **inputs):
        """Inputs checked or clipped against the validity ranges of the file (FZMIN..FZMAX,
        KPUMIN..KPUMAX, ALPMIN..ALPMAX, CAMMIN..CAMMAX); ranges absent from the file are open."""
        if mode == "ignore":
            return inputs
        if mode not in ("clamp", "raise"):
            raise InputError(f"MagicFormula: limits {mode!r} unknown; accepted: 'ignore', 'clamp', 'raise'")
        keys = {
            "fz": ("FZMIN", "FZMAX"),
            "kappa": ("KPUMIN", "KPUMAX"),
            "alpha": ("ALPMIN", "ALPMAX"),
            "gamma": ("CAMMIN", "CAMMAX"),
        }
        out = {}
        for name, value in inputs.items():
            lo = self.limits.get(keys[name][0], -np.inf)
            hi = self.limits.get(keys[name][1], np.inf)
            outside = (value < lo) | (value > hi)
            if mode == "raise" and np.any(outside):
                index = int(np.flatnonzero(np.ravel(outside))[0])
                bad = float(np.ravel(value)[index])
                raise InputError(
                    f"Magic Formula ({self.source}): {name} = {bad:.6g} at sample {index} outside the "
                    f"file's valid range {keys[name][0]}..{keys[name][1]} = {lo:.6g}..{hi:.6g}"
                )
            out[name] = np.clip(value, lo, hi)
        return out

    # -- coefficient access: scaling factors default to 1, coefficients to 0 ----------------
    def c(self, name: str) -> float:
        """A Magic Formula coefficient; 0 when the file does not give it.

        Parameters
        ----------
        name : str
            Name of the coefficient in the file (e.g. ``'PCX1'``).
        """
        return self._p.get(name, 0.0)

    def s(self, name: str) -> float:
        """A scaling factor (LMUY, LKY, ...); 1 when the file does not give it.

        Parameters
        ----------
        name : str
            Name of the scaling factor in the file (e.g. ``'LMUY'``).
        """
        return self._p.get(name, 1.0)

    @property
    def is_mf52(self) -> bool:
        return self.version == "5.2"

    # -- common variables -----------------------------------------------------------------
    def _basics(self, fz, pressure):
        fz0p = self.fz0 * self.s("LFZO")  # 4.E1
        dfz = (fz - fz0p) / fz0p  # 4.E2a
        if self.is_mf52 or self.nominal_pressure <= 0.0:
            dpi = 0.0
        else:
            p = self.inflation_pressure if pressure is None else np.asarray(pressure, dtype=np.float64)
            if not np.all(np.isfinite(p) & (p > 0.0)):
                raise InputError(f"Magic Formula ({self.source}): pressure must be finite and > 0 Pa")
            dpi = (np.asarray(p, dtype=np.float64) - self.nominal_pressure) / self.nominal_pressure  # 4.E2b
        return fz0p, dfz, dpi

    @staticmethod
    def _prime(scale: float) -> float:
        return _A_MU * scale / (1.0 + (_A_MU - 1.0) * scale)  # 4.E8

    # -- pure longitudinal slip ------------------------------------------------------------
    def _fx0(self, fz, kappa, gamma, dfz, dpi):
        c, s = self.c, self.s
        gx = gamma * s("LGAX") if self.is_mf52 else gamma
        cx = c("PCX1") * s("LCX")  # 4.E11
        mux = (
            (c("PDX1") + c("PDX2") * dfz)
            * (1.0 + c("PPX3") * dpi + c("PPX4") * dpi**2)
            * (1.0 - c("PDX3") * gx**2)
            * s("LMUX")
        )  # 4.E13
        dx = mux * fz  # 4.E12
        kxk = (
            fz
            * (c("PKX1") + c("PKX2") * dfz)
            * np.exp(c("PKX3") * dfz)
            * (1.0 + c("PPX1") * dpi + c("PPX2") * dpi**2)
            * s("LKX")
        )  # 4.E15
        bx = kxk / (cx * dx + _EPS * _sign(dx))  # 4.E16
        shx = (c("PHX1") + c("PHX2") * dfz) * s("LHX")  # 4.E17
        svx = fz * (c("PVX1") + c("PVX2") * dfz) * s("LVX") * self._prime(s("LMUX"))  # 4.E18
        kx = kappa + shx  # 4.E10
        ex = (
            (c("PEX1") + c("PEX2") * dfz + c("PEX3") * dfz**2) * (1.0 - c("PEX4") * _sign(kx)) * s("LEX")
        )  # 4.E14
        ex = np.minimum(ex, 1.0)
        fx0 = magic_formula(kx, bx, cx, dx, ex) + svx  # 4.E9
        return fx0, kxk, mux

    # -- pure lateral slip -----------------------------------------------------------------
    def _fy0(self, fz, alpha, gamma_star, dfz, dpi, fz0p):
        """Return Fy0 and the intermediates the combined slip and Mz need; camber enters only
        as gamma* (4.E4)."""
        c, s = self.c, self.s
        cy = c("PCY1") * s("LCY")  # 4.E21
        lmuy_prime = self._prime(s("LMUY"))
        if self.is_mf52:
            g = gamma_star * s("LGAY")
            kya = (
                c("PKY1")
                * fz0p
                * np.sin(2.0 * np.arctan(fz / (c("PKY2") * fz0p)))
                * (1.0 - c("PKY3") * np.abs(g))
                * s("LKY")
            )
            shy = (c("PHY1") + c("PHY2") * dfz) * s("LHY") + c("PHY3") * g
            svy = (
                fz * (c("PVY1") + c("PVY2") * dfz + (c("PVY3") + c("PVY4") * dfz) * g) * s("LVY") * lmuy_prime
            )
            muy = (c("PDY1") + c("PDY2") * dfz) * (1.0 - c("PDY3") * g**2) * s("LMUY")
            ay = alpha + shy
            ey = (c("PEY1") + c("PEY2") * dfz) * (1.0 - (c("PEY3") + c("PEY4") * g) * _sign(ay)) * s("LEY")
        else:
            g = gamma_star
            pky4 = c("PKY4") if "PKY4" in self._p else 2.0
            kya = (
                c("PKY1")
                * fz0p
                * (1.0 + c("PPY1") * dpi)
                * (1.0 - c("PKY3") * np.abs(g))
                * np.sin(
                    pky4 * np.arctan(fz / ((c("PKY2") + c("PKY5") * g**2) * (1.0 + c("PPY2") * dpi) * fz0p))
                )
                * s("LKY")
            )  # 4.E25
            kyg0 = fz * (c("PKY6") + c("PKY7") * dfz) * (1.0 + c("PPY5") * dpi) * s("LKYC")  # 4.E30
            svyg = fz * (c("PVY3") + c("PVY4") * dfz) * g * s("LKYC") * lmuy_prime  # 4.E28
            kya_e = kya + _EPS * _sign(kya)
            shy = (c("PHY1") + c("PHY2") * dfz) * s("LHY") + (kyg0 * g - svyg) / kya_e  # 4.E27
            svy = fz * (c("PVY1") + c("PVY2") * dfz) * s("LVY") * lmuy_prime + svyg  # 4.E29
            muy = (
                (c("PDY1") + c("PDY2") * dfz)
                * (1.0 + c("PPY3") * dpi + c("PPY4") * dpi**2)
                * (1.0 - c("PDY3") * g**2)
                * s("LMUY")
            )  # 4.E23
            ay = alpha + shy  # 4.E20
            ey = (
                (c("PEY1") + c("PEY2") * dfz)
                * (1.0 + c("PEY5") * g**2 - (c("PEY3") + c("PEY4") * g) * _sign(ay))
                * s("LEY")
            )  # 4.E24
        ey = np.minimum(ey, 1.0)
        dy = muy * fz  # 4.E22
        by = kya / (cy * dy + _EPS * _sign(dy))  # 4.E26
        fy0 = magic_formula(ay, by, cy, dy, ey) + svy  # 4.E19
        return fy0, {"kya": kya, "shy": shy, "svy": svy, "by": by, "cy": cy, "muy": muy, "g": g}

    # -- combined slip weighting -----------------------------------------------------------
    def _gxa(self, kappa, alpha, gamma_star, dfz):
        c, s = self.c, self.s
        rbx = c("RBX1") if self.is_mf52 else c("RBX1") + c("RBX3") * gamma_star**2
        bxa = rbx * np.cos(np.arctan(c("RBX2") * kappa)) * s("LXAL")  # 4.E54
        cxa = c("RCX1")  # 4.E55
        exa = np.minimum(c("REX1") + c("REX2") * dfz, 1.0)  # 4.E56
        shxa = c("RHX1")  # 4.E57
        return _weight(alpha + shxa, shxa, bxa, cxa, exa)  # 4.E52-53

    def _gyk(self, kappa, alpha, gamma_star, dfz):
        c, s = self.c, self.s
        rby = c("RBY1") if self.is_mf52 else c("RBY1") + c("RBY4") * gamma_star**2
        byk = rby * np.cos(np.arctan(c("RBY2") * (alpha - c("RBY3")))) * s("LYKA")  # 4.E62
        cyk = c("RCY1")  # 4.E63
        eyk = np.minimum(c("REY1") + c("REY2") * dfz, 1.0)  # 4.E64
        shyk = c("RHY1") + c("RHY2") * dfz  # 4.E65
        return _weight(kappa + shyk, shyk, byk, cyk, eyk)  # 4.E58-60

    def _svyk(self, fz, kappa, alpha, gamma_star, dfz, muy):
        c, s = self.c, self.s
        dvyk = (
            muy
            * fz
            * (c("RVY1") + c("RVY2") * dfz + c("RVY3") * gamma_star)
            * np.cos(np.arctan(c("RVY4") * alpha))
        )  # 4.E67
        return dvyk * np.sin(c("RVY5") * np.arctan(c("RVY6") * kappa)) * s("LVYKA")  # 4.E66

    # -- public evaluation -----------------------------------------------------------------
    def _inputs(self, fz, kappa, alpha, gamma):
        """Checked float arrays, not broadcast (factors of a scalar load stay scalars), and the
        common shape of the results."""
        arrays = [np.asarray(v, dtype=np.float64) for v in (fz, kappa, alpha, gamma)]
        try:
            shape = np.broadcast_shapes(*(a.shape for a in arrays))
        except ValueError:
            shapes = ", ".join(
                f"{n} {a.shape}" for n, a in zip(("fz", "kappa", "alpha", "gamma"), arrays, strict=True)
            )
            raise InputError(
                f"Magic Formula ({self.source}): input shapes do not broadcast: {shapes}"
            ) from None
        for name, arr in zip(("fz", "kappa", "alpha", "gamma"), arrays, strict=True):
            if not np.all(np.isfinite(arr)):
                raise InputError(f"Magic Formula ({self.source}): {name} has non-finite values")
        if np.any(arrays[0] < 0.0):
            raise InputError(
                f"Magic Formula ({self.source}): fz must be >= 0 N (a load); a lifted tyre carries fz = 0"
            )
        return arrays, shape

    def fx0(self, fz, kappa, gamma=0.0, pressure=None, *, limits: str = "ignore") -> np.ndarray:
        """Pure longitudinal force Fx0(kappa) (N), 4.E9 (even in gamma: no mirroring needed).

        Parameters
        ----------
        fz : float or array_like of float
            Vertical load, N (> 0).
        kappa : float or array_like of float
            Longitudinal slip ratio (dimensionless; > 0 driving).
        gamma : float or array_like of float
            Inclination (camber) angle, rad.
        pressure : float or array_like of float, optional
            Inflation pressure, Pa (MF 6.1 only); default the file's INFLPRES.
        limits : {'ignore', 'clamp', 'raise'}
            What to do with inputs outside the file's validity ranges (see :meth:`MagicFormula.forces`).
        """
        (fz, kappa, _, gamma), shape = self._inputs(fz, kappa, 0.0, gamma)
        lim = self._apply_limits(limits, fz=fz, kappa=kappa, gamma=gamma)
        fz, kappa, gamma = lim["fz"], lim["kappa"], lim["gamma"]
        _, dfz, dpi = self._basics(fz, pressure)
        return _full(self._fx0(fz, kappa, gamma, dfz, dpi)[0], shape)

    def fy0(
        self, fz, alpha, gamma=0.0, pressure=None, *, limits: str = "ignore", alpha_star: bool = False
    ) -> np.ndarray:
        """Pure lateral force Fy0(alpha) (N), 4.E19 (``alpha_star`` as in :meth:`forces`).

        Parameters
        ----------
        fz : float or array_like of float
            Vertical load, N (> 0).
        alpha : float or array_like of float
            Slip angle, rad (> 0 gives Fy < 0, ISO-W).
        gamma : float or array_like of float
            Inclination (camber) angle, rad.
        pressure : float or array_like of float, optional
            Inflation pressure, Pa (MF 6.1 only); default the file's INFLPRES.
        limits : {'ignore', 'clamp', 'raise'}
            What to do with inputs outside the file's validity ranges (see :meth:`MagicFormula.forces`).
        alpha_star : bool
            Use alpha* = tan(alpha) and gamma* = sin(gamma) in the slip and camber terms (see
            :meth:`MagicFormula.forces`).
        """
        (fz, _, alpha, gamma), shape = self._inputs(fz, 0.0, alpha, gamma)
        lim = self._apply_limits(limits, fz=fz, alpha=alpha, gamma=gamma)
        fz, alpha, gamma = lim["fz"], lim["alpha"], lim["gamma"]
        alpha, gamma_star = _star(alpha, gamma, alpha_star)
        sign = -1.0 if self._mirror else 1.0
        fz0p, dfz, dpi = self._basics(fz, pressure)
        return sign * _full(self._fy0(fz, sign * alpha, sign * gamma_star, dfz, dpi, fz0p)[0], shape)

    def forces(
        self,
        fz,
        kappa,
        alpha,
        gamma=0.0,
        pressure=None,
        *,
        limits: str = "ignore",
        alpha_star: bool = False,
    ) -> MFForces:
        """Combined-slip Fx, Fy, Mz at load ``fz`` (N), slip ratio ``kappa``, slip angle ``alpha``
        (rad), inclination ``gamma`` (rad) and inflation ``pressure`` (Pa, MF 6.1 only; default
        INFLPRES). Arrays broadcast against each other.

        ``limits``: ``"ignore"`` (default) evaluates the formula anywhere; ``"clamp"`` clips
        the inputs to the file's validity ranges (as MFeval's limit checks do; below FZMIN the
        forces are scaled by Fz / FZMIN); ``"raise"`` raises InputError naming the first input
        outside them.
        ``alpha_star``: False (default) puts the slip angle and the inclination themselves into
        the formulas (alpha* = alpha, gamma* = gamma: MFeval's useMode x1x, "revoke
        alpha_star"); True uses alpha* = tan(alpha) and gamma* = sin(gamma) (4.E3, 4.E4, forward
        rolling; MFeval's useMode x2x) in every slip and camber term, while the cos(alpha)
        factors of the trail stay cos(alpha) (MFeval's cos alpha' = V_cx / V_c) and the residual
        torque peak Dr carries cos(alpha*) as MFeval writes 4.E47.
        A tyre used on the other side than TYRESIDE is evaluated as the mirror image:
        Fy(alpha, gamma) -> -Fy(-alpha, -gamma), Mz likewise, Fx(-alpha, -gamma).

        Parameters
        ----------
        fz : float or array_like of float
            Vertical load, N (> 0).
        kappa : float or array_like of float
            Longitudinal slip ratio (dimensionless; > 0 driving).
        alpha : float or array_like of float
            Slip angle, rad (> 0 gives Fy < 0, ISO-W).
        gamma : float or array_like of float
            Inclination (camber) angle, rad.
        pressure : float or array_like of float, optional
            Inflation pressure, Pa (MF 6.1 only); default the file's INFLPRES.
        limits : {'ignore', 'clamp', 'raise'}
            What to do with inputs outside the file's validity ranges (above).
        alpha_star : bool
            Use alpha* = tan(alpha) and gamma* = sin(gamma) in the slip and camber terms (above).
        """
        (fz, kappa, alpha, gamma), shape = self._inputs(fz, kappa, alpha, gamma)
        load_scale = self._low_load_scale(fz, limits)
        lim = self._apply_limits(limits, fz=fz, kappa=kappa, alpha=alpha, gamma=gamma)
        fz, kappa, alpha, gamma = lim["fz"], lim["kappa"], lim["alpha"], lim["gamma"]
        if self._mirror:
            alpha, gamma = -alpha, -gamma
        cos_alpha = np.cos(alpha)  # cos alpha' = V_cx / V_c (4.E6)
        alpha, gamma_star = _star(alpha, gamma, alpha_star)
        fz0p, dfz, dpi = self._basics(fz, pressure)
        fx0, kxk, mux = self._fx0(fz, kappa, gamma, dfz, dpi)
        fy0, lat = self._fy0(fz, alpha, gamma_star, dfz, dpi, fz0p)
        g_star = lat["g"]
        fx = self._gxa(kappa, alpha, g_star, dfz) * fx0  # 4.E50
        svyk = self._svyk(fz, kappa, alpha, g_star, dfz, lat["muy"])
        fy = self._gyk(kappa, alpha, g_star, dfz) * fy0 + svyk  # 4.E58
        if self.is_mf52:
            fy_prime = fy - svyk
        else:
            # 4.E74: Fy' = G_yk Fy0 with Fy0 at zero camber, but G_yk at the actual camber (its
            # RBY4 gamma*^2 term kept), as MFeval evaluates it to match TNO's MF-Tyre.
            fy0_g0, _ = self._fy0(fz, alpha, np.zeros_like(gamma), dfz, dpi, fz0p)
            fy_prime = self._gyk(kappa, alpha, g_star, dfz) * fy0_g0
        mz, trail, mzr = self._mz(
            fz, kappa, alpha, cos_alpha, gamma, gamma_star, dfz, dpi, fz0p, kxk, lat, fx, fy, fy_prime
        )
        if self._mirror:
            fy, mz, mzr = -fy, -mz, -mzr
        fx, fy, mz, mzr = fx * load_scale, fy * load_scale, mz * load_scale, mzr * load_scale
        return MFForces(
            fx=_full(fx, shape),
            fy=_full(fy, shape),
            mz=_full(mz, shape),
            kxk=_full(kxk, shape),
            kya=_full(lat["kya"], shape),
            mux=_full(mux, shape),
            muy=_full(lat["muy"], shape),
            trail=_full(trail, shape),
            mzr=_full(mzr, shape),
        )

    def cornering_stiffness(self, fz, gamma=0.0, pressure=None) -> np.ndarray:
        """Linear-tyre cornering stiffness C_alpha = -dFy0/dalpha at the load ``fz`` (N/rad,
        positive for a normal tyre): -K_ya of 4.E25, for the linear single-track models (which
        take F_y = -C_alpha alpha).

        Parameters
        ----------
        fz : float or array_like of float
            Vertical load, N (> 0).
        gamma : float or array_like of float
            Inclination (camber) angle, rad.
        pressure : float or array_like of float, optional
            Inflation pressure, Pa (MF 6.1 only); default the file's INFLPRES.
        """
        return -self.forces(fz, 0.0, 0.0, gamma, pressure).kya

    def slip_stiffness(self, fz, gamma=0.0, pressure=None) -> np.ndarray:
        """Longitudinal slip stiffness C_kappa = dFx0/dkappa = K_xk (4.E15) at the load ``fz`` (N).

        Parameters
        ----------
        fz : float or array_like of float
            Vertical load, N (> 0).
        gamma : float or array_like of float
            Inclination (camber) angle, rad.
        pressure : float or array_like of float, optional
            Inflation pressure, Pa (MF 6.1 only); default the file's INFLPRES.
        """
        return self.forces(fz, 0.0, 0.0, gamma, pressure).kxk

    # -- aligning moment -------------------------------------------------------------------
    def _mz(self, fz, kappa, alpha, cos_alpha, gamma, gamma_star, dfz, dpi, fz0p, kxk, lat, fx, fy, fy_prime):
        c, s = self.c, self.s
        # gamma in Bt, Dt and s (A56, A58, A60), gamma* = sin(gamma) in SHt, Et and Dr
        g = gamma * s("LGAZ") if self.is_mf52 else gamma
        g_star = gamma_star * (s("LGAZ") if self.is_mf52 else 1.0)
        lmuy = s("LMUY")
        kya_e = lat["kya"] + _EPS * _sign(lat["kya"])  # 4.E39
        sht = c("QHZ1") + c("QHZ2") * dfz + (c("QHZ3") + c("QHZ4") * dfz) * g_star  # 4.E35
        alpha_t = alpha + sht  # 4.E34
        alpha_r = alpha + lat["shy"] + lat["svy"] / kya_e  # 4.E37-38
        bt = (
            (c("QBZ1") + c("QBZ2") * dfz + c("QBZ3") * dfz**2)
            * (1.0 + c("QBZ4") * g + c("QBZ5") * np.abs(g))
            * s("LKY")
            / lmuy
        )  # A58
        ct = c("QCZ1")  # 4.E41
        dt = (
            (c("QDZ1") + c("QDZ2") * dfz)
            * (1.0 - c("PPZ1") * dpi)
            * (1.0 + c("QDZ3") * g + c("QDZ4") * g**2)
            * fz
            * (self.r0 / fz0p)
            * s("LTR")
        )  # A60
        et = (c("QEZ1") + c("QEZ2") * dfz + c("QEZ3") * dfz**2) * (
            1.0 + (c("QEZ4") + c("QEZ5") * g_star) * (2.0 / np.pi) * np.arctan(bt * ct * alpha_t)
        )  # 4.E44
        et = np.minimum(et, 1.0)
        br = c("QBZ9") * s("LKY") / lmuy + c("QBZ10") * lat["by"] * lat["cy"]  # 4.E45
        if self.is_mf52:
            dr = (
                fz
                * self.r0
                * ((c("QDZ6") + c("QDZ7") * dfz) * s("LRES") + (c("QDZ8") + c("QDZ9") * dfz) * g_star)
                * lmuy
                * np.cos(alpha)
            )
        else:
            dr = (
                fz
                * self.r0
                * (
                    (c("QDZ6") + c("QDZ7") * dfz) * s("LRES")
                    + (
                        (c("QDZ8") + c("QDZ9") * dfz) * (1.0 + c("PPZ2") * dpi)
                        + (c("QDZ10") + c("QDZ11") * dfz) * np.abs(g_star)
                    )
                    * g_star
                    * s("LKZC")
                )
                * lmuy
                * np.cos(alpha)
            )  # 4.E47
        ratio_sq = (kxk / kya_e) ** 2 * kappa**2
        alpha_t_eq = np.arctan(np.sqrt(np.tan(alpha_t) ** 2 + ratio_sq)) * _sign(alpha_t)  # A55
        alpha_r_eq = np.arctan(np.sqrt(np.tan(alpha_r) ** 2 + ratio_sq)) * _sign(alpha_r)  # A54
        # 4.E73; the factor LFZO on the trail is MFeval's (found there to match TNO's solver)
        t = dt * _cos_formula(alpha_t_eq, bt, ct, et) * cos_alpha * s("LFZO")
        mzr = dr * np.cos(np.arctan(br * alpha_r_eq))  # 4.E75, Cr = 1
        arm = (
            self.r0 * (c("SSZ1") + c("SSZ2") * (fy / self.fz0) + (c("SSZ3") + c("SSZ4") * dfz) * g) * s("LS")
        )  # A56
        return -t * fy_prime + mzr + arm * fx, t, mzr  # 4.E71-72


def _star(alpha, gamma, on: bool):
    """alpha*, gamma*: tan(alpha), sin(gamma) (4.E3, 4.E4, forward rolling) when ``on``, else
    alpha, gamma themselves (MFeval ties both to its alpha_star switch)."""
    return (np.tan(alpha), np.sin(gamma)) if on else (alpha, gamma)


def _full(values, shape) -> np.ndarray:
    values = np.asarray(values, dtype=np.float64)
    return values if values.shape == shape else np.broadcast_to(values, shape).copy()


def _weight(q, q0, b, c, e):
    """cos-type weighting G = cos(C atan(B q - E(B q - atan B q))) / (same at q0), 4.E52 / 4.E60."""

    return _cos_formula(q, b, c, e) / _cos_formula(q0, b, c, e)


def _cos_formula(q, b, c, e):
    """The cosine version of the Magic Formula, cos(C atan(B q - E (B q - atan(B q))))."""
    bq = b * q
    return np.cos(c * np.arctan(bq - e * (bq - np.arctan(bq))))
