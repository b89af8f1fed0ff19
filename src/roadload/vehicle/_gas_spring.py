"""Hydropneumatic gas spring (Rehnberg2008, section 4.4, eq. 4-5).

A piston of area A displaces oil into an accumulator whose gas follows the polytropic law

    p V^kappa = p0 V0^kappa                                   (eq. 4)

(kappa = 1 isothermal, 1.4 adiabatic). With the deflection x (compression positive, from the
static position) the gas volume is V = V0 - A x and the force on the piston F = p A, so

    F(x) = p0 A (V0 / (V0 - A x))^kappa,     k(x) = dF/dx = kappa p A^2 / V.

At the static position (x = 0, N = p0 A) the linearised stiffness is

    k_lin = kappa p0 A^2 / V0 = kappa N^2 / (p0 V0)           (eq. 5)

(the two forms are the same because A = N / p0). Pressures are absolute and the force is the
gas pressure times the piston area (the rod side is not modelled).

Changing the static load N -> N' keeps the ride height in one of two ways (Rehnberg2008):

* constant gas mass: oil is added; the gas keeps p V^kappa = p0 V0^kappa, so p' = N'/A,
  V' = V0 (p0/p')^(1/kappa) and k' = kappa N'^2 / (p' V'); the spring stiffens strongly with
  load (k' ~ N'^(1 + 1/kappa));
* constant gas volume: gas is added; V' = V0, p' = N'/A and k' = kappa N' A / V0, so k'/m'
  and the ride frequency do not change with load.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numba import njit

from roadload.errors import InputError

__all__ = ["GasSpring", "gas_spring_force", "gas_spring_stiffness"]


@njit(cache=True)
def gas_spring_force(deflection: float, area: float, p0: float, v0: float, kappa: float) -> float:
    """Force of the gas spring (N, compression positive) at ``deflection`` (m); compiled.

    The caller guarantees V0 - A x > 0 (use :meth:`GasSpring.force` for checked input).

    Parameters
    ----------
    deflection : float
        Compression x from the static position, m (positive in compression).
    area : float
        Piston area A, m^2.
    p0 : float
        Absolute gas pressure at the static position, Pa.
    v0 : float
        Gas volume at the static position, m^3.
    kappa : float
        Polytropic exponent (1 isothermal, 1.4 adiabatic).
    """
    return p0 * area * (v0 / (v0 - area * deflection)) ** kappa


@njit(cache=True)
def gas_spring_stiffness(deflection: float, area: float, p0: float, v0: float, kappa: float) -> float:
    """Tangent stiffness dF/dx = kappa p A^2 / V (N/m) at ``deflection`` (m); compiled.

    Parameters
    ----------
    deflection : float
        Compression x from the static position, m (positive in compression).
    area : float
        Piston area A, m^2.
    p0 : float
        Absolute gas pressure at the static position, Pa.
    v0 : float
        Gas volume at the static position, m^3.
    kappa : float
        Polytropic exponent (1 isothermal, 1.4 adiabatic).
    """
    volume = v0 - area * deflection
    return kappa * p0 * (v0 / volume) ** kappa * area * area / volume


@dataclass(frozen=True)
class GasSpring:
    """Hydropneumatic gas spring at its static state.

    Parameters
    ----------
    piston_area : float
        A (m^2).
    static_pressure : float
        Absolute gas pressure p0 at the static position (Pa).
    static_volume : float
        Gas volume V0 at the static position (m^3).
    polytropic_exponent : float
        kappa, 1.0 (isothermal) to 1.4 (adiabatic) for air/nitrogen.
    """

    piston_area: float
    static_pressure: float
    static_volume: float
    polytropic_exponent: float = 1.4

    def __post_init__(self) -> None:
        for name in ("piston_area", "static_pressure", "static_volume"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0.0):
                raise InputError(f"GasSpring: {name} must be a positive finite number, got {value!r}")
        if not 1.0 <= self.polytropic_exponent <= 1.67:
            raise InputError(
                f"GasSpring: polytropic_exponent {self.polytropic_exponent} outside 1.0 (isothermal) .. 1.67"
            )

    @classmethod
    def from_precharge(
        cls,
        piston_diameter: float,
        precharge_pressure: float,
        precharge_volume: float,
        static_force: float,
        polytropic_exponent: float = 1.4,
    ) -> GasSpring:
        """Spring of an accumulator precharged to ``precharge_pressure`` (Pa, absolute) at
        ``precharge_volume`` (m^3), loaded by ``static_force`` (N) through a piston of
        ``piston_diameter`` (m): p0 = N / A, V0 = V_pre (p_pre / p0)^(1/kappa) (eq. 4).

        [Rehnberg2008] figure 16: 7 l, 9 bar, 75 kN, 0.125 m.

        Parameters
        ----------
        piston_diameter : float
            Piston diameter, m (> 0).
        precharge_pressure : float
            Accumulator precharge pressure, Pa (absolute, > 0).
        precharge_volume : float
            Accumulator gas volume at the precharge pressure, m^3 (> 0).
        static_force : float
            Static load on the spring, N; it must give at least the precharge pressure on the piston.
        polytropic_exponent : float
            Polytropic exponent kappa (1 isothermal, 1.4 adiabatic).
        """
        if not (piston_diameter > 0.0 and precharge_pressure > 0.0 and precharge_volume > 0.0):
            raise InputError("GasSpring.from_precharge: diameter, pressure and volume must be > 0")
        area = 0.25 * np.pi * piston_diameter**2
        p0 = static_force / area
        if not p0 >= precharge_pressure:
            raise InputError(
                f"GasSpring.from_precharge: the static force {static_force:.6g} N gives {p0:.6g} Pa on the "
                f"piston, below the precharge {precharge_pressure:.6g} Pa: the accumulator would be empty"
            )
        v0 = precharge_volume * (precharge_pressure / p0) ** (1.0 / polytropic_exponent)
        return cls(area, p0, v0, polytropic_exponent)

    @property
    def static_force(self) -> float:
        """N = p0 A (N)."""
        return self.static_pressure * self.piston_area

    @property
    def linear_stiffness(self) -> float:
        """k_lin = kappa N^2 / (p0 V0) (N/m), [Rehnberg2008] eq. 5."""
        n = self.static_force
        return self.polytropic_exponent * n * n / (self.static_pressure * self.static_volume)

    @property
    def max_compression(self) -> float:
        """Deflection at which the gas volume would vanish, V0 / A (m)."""
        return self.static_volume / self.piston_area

    def _deflection(self, deflection) -> np.ndarray:
        x = np.asarray(deflection, dtype=np.float64)
        if not np.all(np.isfinite(x)):
            raise InputError("GasSpring: deflection has non-finite values")
        if np.any(x >= self.max_compression):
            raise InputError(
                f"GasSpring: deflection {float(np.max(x)):.6g} m reaches the gas volume limit V0/A = "
                f"{self.max_compression:.6g} m"
            )
        return x

    def volume(self, deflection) -> np.ndarray:
        """Gas volume V = V0 - A x (m^3).

        Parameters
        ----------
        deflection : float or array_like of float
            Compression x from the static position, m (positive in compression).
        """
        return self.static_volume - self.piston_area * self._deflection(deflection)

    def pressure(self, deflection) -> np.ndarray:
        """Gas pressure p = p0 (V0 / V)^kappa (Pa), eq. 4.

        Parameters
        ----------
        deflection : float or array_like of float
            Compression x from the static position, m (positive in compression).
        """
        return (
            self.static_pressure * (self.static_volume / self.volume(deflection)) ** self.polytropic_exponent
        )

    def force(self, deflection) -> np.ndarray:
        """Spring force F = p A (N, compression positive) at deflection x (m, compression positive).

        Parameters
        ----------
        deflection : float or array_like of float
            Compression x from the static position, m (positive in compression).
        """
        return self.pressure(deflection) * self.piston_area

    def stiffness(self, deflection) -> np.ndarray:
        """Tangent stiffness dF/dx = kappa p A^2 / V (N/m).

        Parameters
        ----------
        deflection : float or array_like of float
            Compression x from the static position, m (positive in compression).
        """
        return (
            self.polytropic_exponent
            * self.pressure(deflection)
            * self.piston_area**2
            / self.volume(deflection)
        )

    def at_load(self, static_force: float, *, mode: str = "constant_mass") -> GasSpring:
        """The spring re-levelled to a new static load (N) at the same ride height.

        ``mode="constant_mass"``: oil added, same gas: p' = N'/A, V' = V0 (p0/p')^(1/kappa).
        ``mode="constant_volume"``: gas added: p' = N'/A, V' = V0.

        Parameters
        ----------
        static_force : float
            The new static load N', N (> 0).
        mode : {'constant_mass', 'constant_volume'}
            How the spring is re-levelled (above).
        """
        if not static_force > 0.0:
            raise InputError(f"GasSpring.at_load: static_force must be > 0 N, got {static_force!r}")
        p_new = static_force / self.piston_area
        if mode == "constant_mass":
            v_new = self.static_volume * (self.static_pressure / p_new) ** (1.0 / self.polytropic_exponent)
        elif mode == "constant_volume":
            v_new = self.static_volume
        else:
            raise InputError(
                f"GasSpring.at_load: mode {mode!r} unknown; accepted: 'constant_mass', 'constant_volume'"
            )
        return replace(self, static_pressure=p_new, static_volume=v_new)
