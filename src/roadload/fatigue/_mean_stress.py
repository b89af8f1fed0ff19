"""Mean-stress correction: equivalent fully reversed (R = -1) amplitude S_ar from (S_a, S_m).

Each correction is a small frozen object with ``equivalent_amplitude(amplitude, mean)``; pass one
to :func:`roadload.fatigue.damage` (``mean_stress=``) to use it. Stresses in Pa.

Formulas: Dowling, Mechanical Behavior of Materials, 4th ed. (2013), section 9.7, Eqs. 9.16-9.21
(Goodman, Gerber, Morrow, SWT) and Dowling, Calhoun, Arcari, Fatigue Fract. Eng. Mater. Struct.
32 (2009) 163 (Walker); FKM guideline (Rechnerischer Festigkeitsnachweis, 6th ed., 2012), section
4.4 (mean-stress sensitivity M with the four regimes of the Haibach diagram).

Checked against a peer where one implements the same thing (tests/test_fatigue_mean_stress.py):

- FKM regimes I-III (R > 1, -inf <= R <= 0, 0 < R < 0.5) agree with pyLife 2.3.1
  ``pylife.strength.meanstress.HaighDiagram.fkm_goodman`` (slope M for -inf <= R <= 0, M/3 for
  R > 0, horizontal for R > 1) transformed to R = -1, including the example of its docstring.
  pyLife keeps the slope M/3 up to R = 1; the FKM guideline makes the permissible amplitude
  constant from R = 0.5 on (regime IV), which is what :class:`FKMMeanStress` does, so the two
  part there on purpose.
- M = a_M 1e-3 R_m[MPa] + b_M with (a_M, b_M) = (0.35, -0.1) steel, (0.35, 0.05) cast steel,
  (1.0, -0.04) wrought aluminium as in pyLife ``pylife.strength.fkm_nonlinear.constants``
  (FKM nonlinear 2019, Table 2.14) and its use in ``pylife.strength.damage_parameter``.
- Goodman, Gerber, Morrow, SWT, Walker have no stress-based counterpart in pyLife; they are
  tested against hand values of the textbook equations and the published identities between
  them (Walker gamma = 0.5 is SWT; Morrow with sigma'_f = S_u is Goodman).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from roadload._validation import positive
from roadload.errors import InputError


def _arrays(amplitude, mean):
    a = np.asarray(amplitude, dtype=np.float64)
    m = np.asarray(mean, dtype=np.float64)
    if np.any(a < 0):
        raise InputError(f"stress amplitude {int(np.flatnonzero(a < 0)[0])} is negative")
    return np.broadcast_arrays(a, m)


def _check_below(mean: np.ndarray, limit: float, what: str) -> None:
    if np.any(mean >= limit):
        i = int(np.flatnonzero(mean >= limit)[0])
        raise InputError(f"cycle {i}: mean stress {mean[i]:.6g} Pa reaches the {what} {limit:.6g} Pa; "
                         "no equivalent amplitude exists (static failure)")


@dataclass(frozen=True)
class Goodman:
    """S_ar = S_a / (1 - S_m / S_u) (Dowling Eq. 9.16); compressive means kept (linear).

    Parameters
    ----------
    ultimate : float
        Ultimate tensile strength S_u, Pa (> 0).
    """

    ultimate: float

    def __post_init__(self) -> None:
        positive(self.ultimate, "Goodman ultimate strength", "Pa")

    def equivalent_amplitude(self, amplitude, mean) -> np.ndarray:
        """The equivalent fully reversed amplitude S_ar, Pa, of cycles of amplitude S_a and mean S_m.

        Parameters
        ----------
        amplitude : array_like of float
            Stress amplitudes S_a, Pa (>= 0).
        mean : array_like of float
            Mean stresses S_m, Pa, broadcastable with ``amplitude``.
        """
        a, m = _arrays(amplitude, mean)
        _check_below(m, self.ultimate, "ultimate strength")
        return a / (1.0 - m / self.ultimate)


@dataclass(frozen=True)
class Gerber:
    """S_ar = S_a / (1 - (S_m / S_u)^2) for S_m >= 0; S_ar = S_a for compressive means (the
    parabola would wrongly penalise them).

    Parameters
    ----------
    ultimate : float
        Ultimate tensile strength S_u, Pa (> 0).
    """

    ultimate: float

    def __post_init__(self) -> None:
        positive(self.ultimate, "Gerber ultimate strength", "Pa")

    def equivalent_amplitude(self, amplitude, mean) -> np.ndarray:
        """The equivalent fully reversed amplitude S_ar, Pa, of cycles of amplitude S_a and mean S_m.

        Parameters
        ----------
        amplitude : array_like of float
            Stress amplitudes S_a, Pa (>= 0).
        mean : array_like of float
            Mean stresses S_m, Pa, broadcastable with ``amplitude``.
        """
        a, m = _arrays(amplitude, mean)
        _check_below(m, self.ultimate, "ultimate strength")
        tensile = np.maximum(m, 0.0)
        return a / (1.0 - (tensile / self.ultimate) ** 2)


@dataclass(frozen=True)
class Morrow:
    """S_ar = S_a / (1 - S_m / sigma'_f), sigma'_f the fatigue strength coefficient (Eq. 9.21).

    Parameters
    ----------
    fatigue_strength_coefficient : float
        Fatigue strength coefficient sigma'_f, Pa (> 0).
    """

    fatigue_strength_coefficient: float

    def __post_init__(self) -> None:
        positive(self.fatigue_strength_coefficient, "Morrow fatigue strength coefficient", "Pa")

    def equivalent_amplitude(self, amplitude, mean) -> np.ndarray:
        """The equivalent fully reversed amplitude S_ar, Pa, of cycles of amplitude S_a and mean S_m.

        Parameters
        ----------
        amplitude : array_like of float
            Stress amplitudes S_a, Pa (>= 0).
        mean : array_like of float
            Mean stresses S_m, Pa, broadcastable with ``amplitude``.
        """
        a, m = _arrays(amplitude, mean)
        _check_below(m, self.fatigue_strength_coefficient, "fatigue strength coefficient")
        return a / (1.0 - m / self.fatigue_strength_coefficient)


@dataclass(frozen=True)
class SmithWatsonTopper:
    """S_ar = sqrt(S_max S_a), S_max = S_m + S_a (Eq. 9.18); 0 (no damage) when S_max <= 0."""

    def equivalent_amplitude(self, amplitude, mean) -> np.ndarray:
        """The equivalent fully reversed amplitude S_ar, Pa, of cycles of amplitude S_a and mean S_m.

        Parameters
        ----------
        amplitude : array_like of float
            Stress amplitudes S_a, Pa (>= 0).
        mean : array_like of float
            Mean stresses S_m, Pa, broadcastable with ``amplitude``.
        """
        a, m = _arrays(amplitude, mean)
        s_max = np.maximum(m + a, 0.0)
        return np.sqrt(s_max * a)


@dataclass(frozen=True)
class Walker:
    """S_ar = S_max^(1 - gamma) S_a^gamma (Dowling et al. 2009, Eq. 4); gamma = 0.5 is SWT.

    Parameters
    ----------
    gamma : float
        Walker exponent gamma, in (0, 1] (dimensionless; 0.5 is Smith-Watson-Topper).
    """

    gamma: float

    def __post_init__(self) -> None:
        if not (np.isfinite(self.gamma) and 0.0 < self.gamma <= 1.0):
            raise InputError(f"Walker gamma must lie in (0, 1], got {self.gamma!r}")

    def equivalent_amplitude(self, amplitude, mean) -> np.ndarray:
        """The equivalent fully reversed amplitude S_ar, Pa, of cycles of amplitude S_a and mean S_m.

        Parameters
        ----------
        amplitude : array_like of float
            Stress amplitudes S_a, Pa (>= 0).
        mean : array_like of float
            Mean stresses S_m, Pa, broadcastable with ``amplitude``.
        """
        a, m = _arrays(amplitude, mean)
        s_max = np.maximum(m + a, 0.0)
        return s_max ** (1.0 - self.gamma) * a**self.gamma


# (a_M, b_M) of M_sigma = a_M * 1e-3 * R_m[MPa] + b_M per material group: FKM nonlinear (2019)
# Table 2.14, as in pyLife 2.3.1 (pylife/strength/fkm_nonlinear/constants.py). Only the groups
# found in a stored source are listed; for cast iron or cast aluminium give M directly.
FKM_MATERIAL_CONSTANTS = {
    "steel": (0.35, -0.1),
    "cast_steel": (0.35, 0.05),
    "wrought_aluminium": (1.0, -0.04),
}


@dataclass(frozen=True)
class FKMMeanStress:
    """FKM mean-stress sensitivity M (Haibach diagram), load ratio R kept constant.

    The permissible amplitude S_A for a cycle of ratio R = S_min / S_max relative to the fully
    reversed S_W (FKM 2012, overload case F2, constant R):

    - regime I, R > 1 (fully compressive):   S_A / S_W = 1 / (1 - M)
    - regime II, -inf <= R <= 0:              S_A / S_W = 1 / (1 + M S_m / S_a)
    - regime III, 0 < R < 0.5:                S_A / S_W = (1 + M/3) / (1 + M) / (1 + M/3 S_m / S_a)
    - regime IV, R >= 0.5:                    S_A / S_W = (3 + M) / (3 (1 + M)^2)

    and S_ar = S_a S_W / S_A. The regimes join continuously at R = -inf, 0 and 0.5. Regimes I-III
    equal pyLife's ``HaighDiagram.fkm_goodman`` (M2 = M/3); regime IV (constant permissible
    amplitude) is the guideline's and differs from pyLife, which keeps the slope M/3 to R = 1.

    Parameters
    ----------
    m : float
        Mean-stress sensitivity M, in [0, 1) (dimensionless); see :meth:`FKMMeanStress.from_tensile_strength`.
    """

    m: float

    def __post_init__(self) -> None:
        if not (np.isfinite(self.m) and 0.0 <= self.m < 1.0):
            raise InputError(f"FKM mean-stress sensitivity M must lie in [0, 1), got {self.m!r}")

    @classmethod
    def from_tensile_strength(cls, rm: float, material: str = "steel") -> FKMMeanStress:
        """M = a_M 1e-3 R_m + b_M (R_m in Pa here, MPa in the guideline); see
        ``FKM_MATERIAL_CONSTANTS`` for the groups and their source.

        Parameters
        ----------
        rm : float
            Ultimate tensile strength R_m, Pa (> 0).
        material : {'steel', 'cast_steel', 'wrought_aluminium'}
            The FKM material group.
        """
        try:
            a_m, b_m = FKM_MATERIAL_CONSTANTS[material]
        except KeyError:
            raise InputError(f"FKM material group '{material}' is unknown; use one of "
                             f"{', '.join(FKM_MATERIAL_CONSTANTS)} or give M directly "
                             "(FKMMeanStress(m=...))") from None
        return cls(m=max(a_m * 1e-3 * positive(rm, "tensile strength R_m", "Pa") / 1e6 + b_m, 0.0))

    def equivalent_amplitude(self, amplitude, mean) -> np.ndarray:
        """The equivalent fully reversed amplitude S_ar, Pa, of cycles of amplitude S_a and mean S_m.

        Parameters
        ----------
        amplitude : array_like of float
            Stress amplitudes S_a, Pa (>= 0).
        mean : array_like of float
            Mean stresses S_m, Pa, broadcastable with ``amplitude``.
        """
        a, s_m = _arrays(amplitude, mean)
        m = self.m
        out = np.zeros(a.shape)
        live = a > 0
        a_l, s_l = a[live], s_m[live]
        ratio = s_l / a_l  # S_m / S_a; R = (ratio - 1) / (ratio + 1)
        factor = np.empty_like(a_l)  # S_A / S_W
        regime1 = ratio < -1.0                       # R > 1
        regime2 = (ratio >= -1.0) & (ratio <= 1.0)   # -inf <= R <= 0
        regime3 = (ratio > 1.0) & (ratio < 3.0)      # 0 < R < 0.5
        regime4 = ratio >= 3.0                       # R >= 0.5
        factor[regime1] = 1.0 / (1.0 - m)
        factor[regime2] = 1.0 / (1.0 + m * ratio[regime2])
        factor[regime3] = (1.0 + m / 3.0) / (1.0 + m) / (1.0 + m / 3.0 * ratio[regime3])
        factor[regime4] = (3.0 + m) / (3.0 * (1.0 + m) ** 2)
        out[live] = a_l / factor
        return out
