"""Designs of experiments on the unit cube [0, 1]^d (map to a design space with ``DesignSpace.from_unit``).

* :func:`latin_hypercube`: McKay, Beckman & Conover (1979); one point in each of the n strata of
  every dimension (scipy.stats.qmc.LatinHypercube).
* :func:`sobol`: scrambled Sobol' sequence (Owen scrambling, scipy.stats.qmc.Sobol); 2^m points
  keep its balance: every elementary interval of the base-2 net holds its share of points.
* :func:`full_factorial`: every combination of L levels per factor.
* :func:`fractional_factorial`: two-level 2^(k-p) design from generators (Montgomery, "Design and
  Analysis of Experiments", ch. 8; default generators from its table of resolution IV/V designs).

Every design is deterministic for a given seed, so a restarted study regenerates the same points.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from scipy.stats import qmc

from roadload.errors import InputError

# Montgomery (8th ed.) Table 8.14: minimum-aberration 2^(k-p) designs
DEFAULT_GENERATORS = {
    4: "a b c abc",            # 2^(4-1), resolution IV
    5: "a b c d abcd",         # 2^(5-1), resolution V
    6: "a b c d abc bcd",      # 2^(6-2), resolution IV
    7: "a b c d abc bcd acd",  # 2^(7-3), resolution IV
    8: "a b c d bcd acd abc abd",  # 2^(8-4), resolution IV
}


def _check(n: int, d: int) -> None:
    if d < 1 or n < 1:
        raise InputError(f"a design needs >= 1 point and >= 1 dimension, got n={n}, d={d}")


def latin_hypercube(n: int, d: int, seed: int = 0, optimization: str | None = None) -> np.ndarray:
    """n x d Latin hypercube in [0, 1)^d; ``optimization='random-cd'`` improves space filling."""
    _check(n, d)
    return qmc.LatinHypercube(d=d, seed=np.random.default_rng(seed), optimization=optimization).random(n)


def sobol(n: int, d: int, seed: int = 0, scramble: bool = True) -> np.ndarray:
    """First n points of a (scrambled) Sobol' sequence; n must be a power of two (balance)."""
    _check(n, d)
    m = int(round(math.log2(n)))
    if 2 ** m != n:
        raise InputError(f"a Sobol' design needs a power of two points (balance), got {n}; "
                         f"use {2 ** m} or {2 ** (m + 1)}")
    return qmc.Sobol(d=d, scramble=scramble, seed=np.random.default_rng(seed)).random_base2(m)


def full_factorial(d: int, levels: int = 2) -> np.ndarray:
    """All levels^d combinations of ``levels`` equally spaced levels in [0, 1] (first factor slowest)."""
    _check(levels, d)
    if levels < 2:
        raise InputError(f"a factorial design needs >= 2 levels, got {levels}")
    values = np.linspace(0.0, 1.0, levels)
    return np.array(list(itertools.product(values, repeat=d)))


def fractional_factorial(d: int, generators: str | None = None) -> np.ndarray:
    """Two-level fractional factorial (levels 0 and 1) from generator words, e.g. ``"a b c abc"``.

    Single letters are the base factors of a full 2^k design; a word is the product (in +-1
    coding) of its letters. With d <= 3 and no generators the full factorial is returned.
    """
    if generators is None:
        if d <= 3:
            return full_factorial(d, 2)
        if d not in DEFAULT_GENERATORS:
            raise InputError(f"no default fractional factorial for {d} factors; give generators")
        generators = DEFAULT_GENERATORS[d]
    words = generators.split()
    if len(words) != d:
        raise InputError(f"generators '{generators}' name {len(words)} columns, the design has {d} factors")
    base = sorted({w for w in words if len(w) == 1})
    if any(not w.isalpha() or not set(w) <= set(base) for w in words):
        raise InputError(f"generators '{generators}': every word must be made of the base letters {base}")
    signs = 2.0 * full_factorial(len(base), 2) - 1.0
    columns = [np.prod([signs[:, base.index(letter)] for letter in word], axis=0) for word in words]
    return (np.column_stack(columns) + 1.0) / 2.0


def make(method: str, d: int, n: int = 0, seed: int = 0, **options) -> np.ndarray:
    """A design by name: ``lhs``, ``sobol``, ``full_factorial``, ``fractional_factorial``."""
    if method == "lhs":
        return latin_hypercube(n, d, seed, options.get("optimization"))
    if method == "sobol":
        return sobol(n, d, seed)
    if method == "full_factorial":
        return full_factorial(d, int(options.get("levels", 2)))
    if method == "fractional_factorial":
        return fractional_factorial(d, options.get("generators"))
    raise InputError(f"DOE method '{method}': accepted lhs, sobol, full_factorial, fractional_factorial")
