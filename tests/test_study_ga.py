"""The GA and NSGA-II loop (pymoo, ask and tell) on analytic constrained problems with known optima."""

from __future__ import annotations

import numpy as np
import pytest

from roadload.errors import InputError
from roadload.study._optimize import PRESETS, GASettings, minimise

G08_X = np.array([1.2279713, 4.2453733])
G08_F = -0.095825041


def g08(x, generation):
    """Problem g08 of Michalewicz & Schoenauer (1996), optimum listed by Runarsson & Yao (2000)
    Table I: f* = -0.095825 at (1.2279713, 4.2453733)."""
    x1, x2 = x[:, 0], x[:, 1]
    f = -(np.sin(2 * np.pi * x1) ** 3 * np.sin(2 * np.pi * x2)) / (x1 ** 3 * (x1 + x2))
    g = np.column_stack([x1 ** 2 - x2 + 1, 1 - x1 + (x2 - 4) ** 2])
    return f[:, None], g


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_ga_finds_the_g08_optimum(seed):
    """Population 40, crossover 0.9 (SuspensionFatigueOpt), per-variable mutation 0.5 (= 1/n_var, Deb's
    recommendation for a 2-variable problem), 50 generations. g08's optimum sits in a narrow
    feasible peak; a converged real-coded GA lands within 2e-4 of f* (0.2 %) and 0.01 of x*
    (the spread of its last population around the peak)."""
    result = minimise(g08, [0.0, 0.0], [10.0, 10.0], 1, 2,
                      GASettings(population=40, crossover=0.9, mutation=0.5, generations=50, seed=seed))
    assert result.f[0] == pytest.approx(G08_F, abs=2e-4)
    assert np.allclose(result.x, G08_X, atol=1e-2)
    assert np.all(result.g <= 0)


def test_fatigue_optimization_ga_preset_on_a_constrained_quadratic():
    """[SuspensionFatigueOpt]'s preset (population 40, crossover 0.9, mutation 0.05) on min (x1-2)^2 + (x2-1)^2
    s.t. x1^2 - x2 <= 0, x1 + x2 <= 2 (Bracken & McCormick 1968; the KKT point (1, 1), f* = 1,
    both constraints active). With mutation 0.05 the GA closes in slowly: after 60 generations
    within 0.05 of f* and 0.03 of x* for this seed; feasible throughout."""
    def quadratic(x, generation):
        x1, x2 = x[:, 0], x[:, 1]
        return ((x1 - 2) ** 2 + (x2 - 1) ** 2)[:, None], np.column_stack([x1 ** 2 - x2, x1 + x2 - 2])

    settings = GASettings.preset("fatigue_optimization_ga", generations=60, seed=1)
    assert (settings.population, settings.crossover, settings.mutation) == (40, 0.9, 0.05)
    result = minimise(quadratic, [-3.0, -3.0], [3.0, 3.0], 1, 2, settings)
    assert result.f[0] == pytest.approx(1.0, abs=0.05)
    assert np.allclose(result.x, [1.0, 1.0], atol=0.03)
    assert np.all(result.g <= 0)
    best = [h.best_f[0] for h in result.history if np.isfinite(h.best_f[0])]
    assert np.all(np.diff(best) <= 0)  # elitist: the best feasible never gets worse


def test_nsga2_front_of_schaffer_problem():
    """Schaffer's SCH (Deb, Multi-Objective Optimization using EAs, 2001): f1 = x^2, f2 = (x-2)^2,
    Pareto set x in [0, 2]. Every front member within 0.02 of that set, and the front spans it."""
    def sch(x, generation):
        return np.column_stack([x[:, 0] ** 2, (x[:, 0] - 2) ** 2]), np.zeros((len(x), 0))

    result = minimise(sch, [-10.0], [10.0], 2, 0, GASettings(algorithm="nsga2", population=40, generations=40,
                                                             mutation=1.0, seed=4))
    x = result.pareto_x[:, 0]
    assert np.all((x > -0.02) & (x < 2.02))
    assert x.min() < 0.1 and x.max() > 1.9


def test_ga_is_reproducible_for_a_seed():
    """The same seed gives the same generations bit for bit (what resuming from a journal relies on)."""
    runs = [minimise(g08, [0.0, 0.0], [10.0, 10.0], 1, 2, GASettings(generations=5, seed=9)) for _ in range(2)]
    assert np.array_equal(runs[0].x, runs[1].x)
    for a, b in zip(runs[0].history, runs[1].history):
        assert np.array_equal(a.best_f, b.best_f, equal_nan=True) and np.array_equal(a.best_x, b.best_x)


def test_failed_evaluations_lose_against_feasible_ones():
    """A design whose evaluation failed (nan) is worst and infeasible, never the optimum."""
    def half_failing(x, generation):
        f, g = g08(x, generation)
        f[x[:, 0] > 5] = np.nan
        return f, g

    result = minimise(half_failing, [0.0, 0.0], [10.0, 10.0], 1, 2, GASettings(mutation=0.5, generations=30, seed=2))
    assert result.x[0] <= 5 and np.isfinite(result.f[0])


def test_the_deprecated_preset_name_warns_and_gives_the_same_settings():
    """The old preset name ``seed002`` still works: a DeprecationWarning, then exactly the settings of
    ``fatigue_optimization_ga`` (the GA of [SuspensionFatigueOpt]: population 40, crossover 0.9,
    mutation 0.05), overrides included."""
    with pytest.warns(DeprecationWarning, match="fatigue_optimization_ga"):
        old = GASettings.preset("seed002", generations=7, seed=3)
    assert old == GASettings.preset("fatigue_optimization_ga", generations=7, seed=3)
    assert "seed002" not in PRESETS  # error messages list only the current names


def test_settings_are_checked():
    assert PRESETS["fatigue_optimization_ga"] == {"population": 40, "crossover": 0.9, "mutation": 0.05}
    with pytest.raises(InputError, match="probability"):
        GASettings(crossover=1.5)
    with pytest.raises(InputError, match="preset"):
        GASettings.preset("nope")
    with pytest.raises(InputError, match="nsga2"):
        minimise(g08, [0, 0], [1, 1], 2, 2, GASettings())


def test_response_surface_infill_lands_on_a_quadratic_optimum():
    """[SuspensionFatigueOpt]'s "improved GA based on DOE": when the responses are exactly quadratic/linear the
    refitted surfaces are exact, so the infill point is the best feasible point of the infill grid
    (64 x 64 on the unit square, spacing h = 1/63). Problem: min (x1 - 0.3)^2 + (x2 - 0.6)^2 s.t.
    x1 + x2 >= 1.1; KKT: the projection (0.4, 0.7), f* = 0.02 = (1.1 - 0.9)^2 / 2. The feasible
    grid points nearest the line have x1 + x2 <= 1.1 + h, so f* <= f <= (0.2 + h)^2 / 2."""
    from roadload.study._runner import surface_infill
    from roadload.study._space import DesignSpace, Variable

    space = DesignSpace((Variable("a", ("a",), 0.0, 1.0, 0.5), Variable("b", ("b",), 0.0, 1.0, 0.5)), {})

    def problem(x, generation):
        return ((x[:, 0] - 0.3) ** 2 + (x[:, 1] - 0.6) ** 2)[:, None], (1.1 - x[:, 0] - x[:, 1])[:, None]

    settings = GASettings.preset("fatigue_optimization_ga", generations=3, seed=5)
    guided = minimise(problem, space.lower, space.upper, 1, 1, settings, infill=surface_infill(space))
    plain = minimise(problem, space.lower, space.upper, 1, 1, settings)
    h = 1 / 63
    assert 0.02 - 1e-12 <= guided.f[0] <= (0.2 + h) ** 2 / 2
    assert np.allclose(guided.x, [0.4, 0.7], atol=h)
    assert guided.f[0] < plain.f[0]
