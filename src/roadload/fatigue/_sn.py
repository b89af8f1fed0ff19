"""S-N (Woehler) curves: Basquin lines with a knee point, an endurance limit and the Miner variants.

The curve is written in stress *amplitude* S_a (half the rainflow range), as in FKM and pyLife:

    N(S_a) = N_D (S_a / S_D)^(-k)     for S_a >= S_D          (Basquin)
    N(S_a) = N_D (S_a / S_D)^(-k2)    for S_a <  S_D          (below the knee)

What happens below the knee is the choice between the Miner variants (Haibach, Betriebsfestigkeit,
3rd ed., 2006, ch. 3.2):

- Miner original: k2 = inf, amplitudes below S_D do no damage (endurance limit);
- Miner elementary: k2 = k, the Basquin line goes on;
- Miner Haibach: k2 = 2k - 1 (as pyLife's ``WoehlerCurve.miner_haibach``; tested against it).

Miner consistent (Miner-konsequent) is a damage rule, not a curve shape: the knee point falls as
damage accumulates; see :class:`roadload.fatigue.ConsistentMiner`.

A cut-off ``n_cutoff`` (e.g. N_L = 1e8 of EN 1993-1-9) makes amplitudes whose life exceeds it
harmless.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from roadload.errors import InputError

MINER_VARIANTS = ("original", "elementary", "haibach")


@dataclass(frozen=True)
class SNCurve:
    """Basquin S-N curve with a knee point.

    Parameters
    ----------
    k : float
        Slope (Basquin exponent) above the knee, N ~ S_a^-k.
    sd : float
        Stress amplitude at the knee point S_D, Pa (the endurance limit for Miner original).
    nd : float
        Cycles at the knee point N_D.
    k2 : float
        Slope below the knee; ``math.inf`` (default) for an endurance limit.
    n_cutoff : float
        Amplitudes with N > n_cutoff do no damage (``inf``: no cut-off).
    name, source : str
        What the curve is and where its numbers come from.
    """

    k: float
    sd: float
    nd: float
    k2: float = math.inf
    n_cutoff: float = math.inf
    name: str = "user"
    source: str = "user input"

    def __post_init__(self) -> None:
        for key in ("k", "sd", "nd", "k2", "n_cutoff"):
            value = getattr(self, key)
            try:
                number = float(value)
            except (TypeError, ValueError):
                number = math.nan
            if not number > 0:  # also rejects NaN
                raise InputError(f"S-N curve '{self.name}': {key} must be a number > 0, got {value!r}")
            object.__setattr__(self, key, number)
        for key in ("k", "sd", "nd"):
            if math.isinf(getattr(self, key)):
                raise InputError(f"S-N curve '{self.name}': {key} must be finite")
        if self.n_cutoff < self.nd:
            raise InputError(f"S-N curve '{self.name}': n_cutoff {self.n_cutoff:g} is below the knee "
                             f"at nd = {self.nd:g} cycles")

    @classmethod
    def miner(cls, variant: str, k: float, sd: float, nd: float, **kwargs) -> SNCurve:
        """Curve for a Miner variant: 'original' (k2 = inf), 'elementary' (k2 = k), 'haibach'
        (k2 = 2k - 1).

        Parameters
        ----------
        variant : {'original', 'elementary', 'haibach'}
            Slope below the knee: none (no damage, k2 = inf), k, or 2k - 1.
        k : float
            Slope above the knee.
        sd : float
            Stress amplitude at the knee S_D, Pa.
        nd : float
            Cycles at the knee N_D.
        **kwargs
            Further fields of :class:`SNCurve` (``n_cutoff``, ``name``, ``source``).
        """
        return cls(k=k, sd=sd, nd=nd, k2=_variant_slope(variant, k), **kwargs)

    def variant(self, variant: str) -> SNCurve:
        """The same curve above the knee with the slope below it of a Miner variant.

        Parameters
        ----------
        variant : {'original', 'elementary', 'haibach'}
            Slope below the knee: none (k2 = inf), k, or 2k - 1.
        """
        return replace(self, k2=_variant_slope(variant, self.k))

    def cycles(self, amplitude) -> np.ndarray:
        """Cycles to failure N at stress amplitude(s) S_a (Pa); ``inf`` where no damage.

        Parameters
        ----------
        amplitude : float or array_like of float
            Stress amplitudes S_a, Pa.
        """
        s = np.asarray(amplitude, dtype=np.float64)
        ratio = np.divide(s, self.sd)
        with np.errstate(divide="ignore", over="ignore"):
            above = self.nd * ratio ** (-self.k)
            if math.isinf(self.k2):
                below = np.full_like(ratio, np.inf)
            else:
                below = self.nd * ratio ** (-self.k2)
        n = np.where(ratio >= 1.0, above, below)
        n = np.where(s > 0, n, np.inf)
        if not math.isinf(self.n_cutoff):
            n = np.where(n > self.n_cutoff, np.inf, n)
        return n

    def amplitude(self, cycles) -> np.ndarray:
        """Stress amplitude S_a (Pa) at N cycles (inverse of :meth:`cycles`; S_D beyond the
        knee for an endurance limit).

        Parameters
        ----------
        cycles : float or array_like of float
            Cycle numbers N (> 0).
        """
        n = np.asarray(cycles, dtype=np.float64)
        if np.any(n <= 0):
            raise InputError("cycle numbers must be > 0")
        above = self.sd * (n / self.nd) ** (-1.0 / self.k)
        if math.isinf(self.k2):
            below = np.full_like(n, self.sd)
        else:
            below = self.sd * (n / self.nd) ** (-1.0 / self.k2)
        return np.where(n <= self.nd, above, below)


def _variant_slope(variant: str, k: float) -> float:
    if variant == "original":
        return math.inf
    if variant == "elementary":
        return float(k)
    if variant == "haibach":
        return 2.0 * k - 1.0
    raise InputError(f"Miner variant '{variant}' is unknown; use one of {', '.join(MINER_VARIANTS)} "
                     "(Miner consistent is the damage rule ConsistentMiner)")


def _eurocode_curve(category_mpa: float, m1: float, m2: float, name: str, source: str) -> SNCurve:
    """Range curve through (2e6, category) with slope m1 to the knee at N_D = 5e6, slope m2 to the
    cut-off at N_L = 1e8, no damage beyond; returned in amplitudes (ranges halved), Pa."""
    try:
        category = float(category_mpa)
    except (TypeError, ValueError):
        category = math.nan
    if not (math.isfinite(category) and category > 0):
        raise InputError(f"detail category must be a positive range in MPa, got {category_mpa!r}")
    for key, value in (("m1", m1), ("m2", m2)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise InputError(f"{name}: slope {key} must be a finite number > 0, got {value!r}")
    range_limit = category * 1e6 * (2e6 / 5e6) ** (1.0 / m1)
    return SNCurve(k=float(m1), sd=0.5 * range_limit, nd=5e6, k2=float(m2), n_cutoff=1e8,
                   name=name, source=source)


def eurocode3_detail(category_mpa: float) -> SNCurve:
    """EN 1993-1-9:2005 S-N curve of a normal-stress detail category (Fig. 7.1, Eq. 7.1-7.2).

    The category is the stress *range* at 2e6 cycles in MPa (slope m = 3); the constant-amplitude
    fatigue limit is at 5e6 cycles (range 0.737 of the category), slope m = 5 down to the
    cut-off at 1e8 cycles (0.549 of the limit). Returned in amplitudes, Pa.

    Parameters
    ----------
    category_mpa : float
        Detail category: the stress range at 2e6 cycles, MPa (e.g. 71, 160).
    """
    return _eurocode_curve(category_mpa, 3.0, 5.0, f"EN 1993-1-9 detail category {category_mpa:g}",
                           "EN 1993-1-9:2005, 7.1 and Fig. 7.1 (ranges halved to amplitudes)")


def eurocode9_detail(category_mpa: float, m1: float, m2: float) -> SNCurve:
    """EN 1999-1-3 (Eurocode 9, aluminium) S-N curve of a detail category ``Delta sigma_C-m1``.

    The category Delta sigma_C is the stress *range* at N_C = 2e6 cycles in MPa; slope m1 down
    to the constant-amplitude fatigue limit at N_D = 5e6 cycles, slope m2 down to the cut-off at
    N_L = 1e8 cycles, no damage below it (EN 1999-1-3:2007, 6.2.1 and Fig. 6.1: the same three-
    part shape as EN 1993-1-9, whose m1 = 3, m2 = 5 it reproduces). Returned in amplitudes, Pa.

    The detail categories and slopes of the aluminium details (EN 1999-1-3 Annex J tables) are
    not built in: they could not be checked against a stored copy of the standard, so read
    Delta sigma_C, m1 and m2 for the detail from the standard and pass them here.

    Parameters
    ----------
    category_mpa : float
        Detail category Delta sigma_C: the stress range at 2e6 cycles, MPa.
    m1 : float
        Slope m1 of the curve up to N_D = 5e6 cycles (through the category at N_C = 2e6), > 0.
    m2 : float
        Slope m2 of the curve from N_D = 5e6 to the cut-off at N_L = 1e8 cycles, > 0.
    """
    return _eurocode_curve(category_mpa, m1, m2,
                           f"EN 1999-1-3 detail category {category_mpa:g}-{m1:g} (m2 = {m2:g})",
                           "EN 1999-1-3:2007, 6.2.1 and Fig. 6.1: N_C = 2e6, N_D = 5e6, N_L = 1e8; "
                           "category and slopes given by the user (ranges halved to amplitudes)")


PRESETS: dict[str, SNCurve] = {
    "en1993_71": eurocode3_detail(71.0),
    "en1993_160": eurocode3_detail(160.0),
}


def preset(name: str) -> SNCurve:
    """A named S-N curve; see :data:`SN_PRESETS` (each carries its source).

    Parameters
    ----------
    name : str
        Key of :data:`SN_PRESETS`.
    """
    try:
        return PRESETS[name]
    except KeyError:
        raise InputError(f"S-N preset '{name}' is unknown; known: {', '.join(sorted(PRESETS))}") from None
