"""What a DOE says: main effects, a quadratic response surface, Morris and Sobol' sensitivity.

* :func:`main_effects`: mean response over the upper half of each factor's range minus the mean
  over the lower half (for a two-level factorial this is the classical main effect,
  Montgomery ch. 6: mean at + minus mean at -).
* :class:`ResponseSurface`: full quadratic polynomial in the unit-cube coordinates fitted by least
  squares (Myers, Montgomery & Anderson-Cook, "Response Surface Methodology", ch. 6); the
  approximate model [SuspensionFatigueOpt] puts in place of the multibody model.
* :func:`morris_design` / :func:`morris_indices`: elementary effects (Morris 1991; mu* of
  Campolongo et al. 2007) through SALib; :func:`sobol_indices` first-order and total Sobol'
  indices (Saltelli 2002/2010 estimators, SALib) of any cheap function (e.g. the response surface).
* :func:`rank_variables`: the variables that matter most for the chosen outputs, for [SuspensionFatigueOpt]'s
  "DOE picks the design variables".
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from roadload.errors import InputError, require


def main_effects(unit_x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Main effect of each factor: mean(y | u > 0.5) - mean(y | u < 0.5), same unit as y."""
    unit_x, y = np.asarray(unit_x, float), np.asarray(y, float)
    ok = np.isfinite(y)
    unit_x, y = unit_x[ok], y[ok]
    effects = np.full(unit_x.shape[1], np.nan)
    for j in range(unit_x.shape[1]):
        high, low = unit_x[:, j] > 0.5, unit_x[:, j] < 0.5
        if high.any() and low.any():
            effects[j] = y[high].mean() - y[low].mean()
    return effects


def _quadratic_terms(u: np.ndarray) -> np.ndarray:
    u = np.atleast_2d(u)
    d = u.shape[1]
    columns = [np.ones(len(u))] + [u[:, j] for j in range(d)]
    columns += [u[:, i] * u[:, j] for i, j in itertools.combinations_with_replacement(range(d), 2)]
    return np.column_stack(columns)


@dataclass(frozen=True)
class ResponseSurface:
    """y ~ b0 + sum b_i u_i + sum_{i<=j} b_ij u_i u_j in unit-cube coordinates u."""

    coefficients: np.ndarray
    r_squared: float
    n_points: int

    @classmethod
    def fit(cls, unit_x: np.ndarray, y: np.ndarray) -> ResponseSurface:
        unit_x, y = np.atleast_2d(np.asarray(unit_x, float)), np.asarray(y, float)
        ok = np.isfinite(y)
        a = _quadratic_terms(unit_x[ok])
        if ok.sum() < a.shape[1]:
            raise InputError(f"a quadratic response surface in {unit_x.shape[1]} variables needs at least "
                             f"{a.shape[1]} successful designs, got {int(ok.sum())}")
        coef, *_ = np.linalg.lstsq(a, y[ok], rcond=None)
        residual = y[ok] - a @ coef
        total = np.sum((y[ok] - y[ok].mean()) ** 2)
        r2 = 1.0 - float(residual @ residual) / total if total > 0 else 1.0
        return cls(coef, r2, int(ok.sum()))

    def __call__(self, unit_x: np.ndarray) -> np.ndarray:
        return _quadratic_terms(np.asarray(unit_x, float)) @ self.coefficients


def _salib_problem(names) -> dict:
    return {"num_vars": len(names), "names": list(names), "bounds": [[0.0, 1.0]] * len(names)}


def morris_design(d: int, trajectories: int = 6, levels: int = 4, seed: int = 0) -> np.ndarray:
    """Morris one-at-a-time trajectories ((d + 1) * trajectories points) on the unit cube."""
    require("SALib", "study", "Morris sensitivity")
    from SALib.sample import morris

    names = [f"x{i}" for i in range(d)]
    return morris.sample(_salib_problem(names), trajectories, num_levels=levels, seed=seed)


def morris_indices(unit_x: np.ndarray, y: np.ndarray, names, levels: int = 4) -> dict[str, np.ndarray]:
    """mu, mu* and sigma of the elementary effects (SALib.analyze.morris), per variable."""
    require("SALib", "study", "Morris sensitivity")
    from SALib.analyze import morris

    y = np.asarray(y, float)
    if not np.all(np.isfinite(y)):
        raise InputError("Morris analysis needs every trajectory point evaluated (some designs failed)")
    result = morris.analyze(_salib_problem(names), np.asarray(unit_x, float), y, num_levels=levels,
                            print_to_console=False)
    return {"mu": np.asarray(result["mu"]), "mu_star": np.asarray(result["mu_star"]),
            "sigma": np.asarray(result["sigma"])}


def sobol_indices(function, names, n: int = 512, seed: int = 0) -> dict[str, np.ndarray]:
    """First-order S1 and total ST Sobol' indices of ``function(unit_x) -> y`` (SALib, Saltelli sampling)."""
    require("SALib", "study", "Sobol' sensitivity")
    from SALib.analyze import sobol as sobol_analyze
    from SALib.sample import sobol as sobol_sample

    problem = _salib_problem(names)
    x = sobol_sample.sample(problem, n, calc_second_order=False, seed=seed)
    y = np.asarray(function(x), float)
    result = sobol_analyze.analyze(problem, y, calc_second_order=False, print_to_console=False, seed=seed)
    return {"S1": np.asarray(result["S1"]), "ST": np.asarray(result["ST"])}


def rank_variables(scores: dict[str, np.ndarray], names) -> list[tuple[str, float]]:
    """Variables by importance: the largest score over outputs, each output's scores normalised
    by its own maximum (so a load in N and an error in arcmin^2 weigh alike); best first."""
    total = np.zeros(len(names))
    for values in scores.values():
        values = np.abs(np.asarray(values, float))
        top = values.max() if values.size and np.isfinite(values).all() else 0.0
        if top > 0:
            total = np.maximum(total, values / top)
    order = np.argsort(-total, kind="stable")
    return [(names[i], float(total[i])) for i in order]
