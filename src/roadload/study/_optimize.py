"""Optimisation with pymoo, generation by generation (ask and tell), constraints as constraints.

The loop asks pymoo for a population, evaluates it through a batch function (the study's Dask
path with its journal, or any function X -> (F, G)), tells the results back and records the
generation. Because pymoo's random state is seeded and every evaluation is looked up in the
journal by its design hash, a restarted study replays the same generations from its seed and the
journal, evaluating only what is missing: the population state is reconstructible from the
journal by replay (no pymoo checkpoint file is used).

Presets: ``fatigue_optimization_ga`` is the GA of [SuspensionFatigueOpt] (population 40, crossover
probability 0.9, mutation probability 0.05); deprecated names are in ``DEPRECATED_PRESETS``.
The GA is real-coded (simulated binary crossover, polynomial mutation; Deb & Agrawal 1995) where
[SuspensionFatigueOpt] codes binary strings; the mutation probability is per variable.
Constraint handling is pymoo's feasibility-first rule (Deb 2000): a feasible design beats an
infeasible one, two infeasible ones compare by total violation.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from roadload.errors import InputError, require

PRESETS = {"fatigue_optimization_ga": {"population": 40, "crossover": 0.9, "mutation": 0.05}}
#: deprecated preset names and the preset each now maps to
DEPRECATED_PRESETS = {"seed002": "fatigue_optimization_ga"}
FAILED_VALUE = 1e30  # objective and violation given to a design that could not be evaluated

BatchFunction = Callable[[np.ndarray, int], tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class GASettings:
    """GA / NSGA-II settings (``population`` individuals, ``generations``, probabilities).

    Parameters
    ----------
    algorithm : {'ga', 'nsga2'}
        Single-objective GA or NSGA-II (several objectives).
    population : int
        Individuals per generation (>= 2).
    generations : int
        Number of generations (>= 1).
    crossover : float
        Probability of simulated binary crossover (SBX), in [0, 1].
    mutation : float
        Probability that polynomial mutation changes a variable, in [0, 1].
    eta_crossover : float
        Distribution index of SBX (larger: children nearer their parents).
    eta_mutation : float
        Distribution index of polynomial mutation (larger: smaller steps).
    seed : int
        Seed of the random generator (same seed, same run).
    """

    algorithm: str = "ga"
    population: int = 40
    generations: int = 15
    crossover: float = 0.9
    mutation: float = 0.05
    eta_crossover: float = 15.0
    eta_mutation: float = 20.0
    seed: int = 1

    def __post_init__(self) -> None:
        if self.algorithm not in ("ga", "nsga2"):
            raise InputError(f"algorithm '{self.algorithm}': accepted ga, nsga2")
        if self.population < 2 or self.generations < 1:
            raise InputError("population must be >= 2 and generations >= 1")
        for key in ("crossover", "mutation"):
            if not 0.0 <= getattr(self, key) <= 1.0:
                raise InputError(f"{key} probability must be in [0, 1], got {getattr(self, key)}")

    @classmethod
    def preset(cls, name: str, **overrides) -> GASettings:
        """Settings of the named preset (see :data:`PRESETS`), with ``overrides`` on top.

        Parameters
        ----------
        name : str
            A key of :data:`PRESETS`; a deprecated name of ``DEPRECATED_PRESETS`` warns
            (``DeprecationWarning``) and gives its new preset.
        **overrides
            Fields of :class:`GASettings` to set instead of the preset's.

        Returns
        -------
        GASettings
        """
        name = cls.resolve_preset(name)
        if name not in PRESETS:
            raise InputError(f"GA preset '{name}': known {', '.join(PRESETS)}")
        return cls(**{**PRESETS[name], **overrides})

    @staticmethod
    def resolve_preset(name: str) -> str:
        """The current name of a preset: a deprecated name warns and maps to its new name.

        Parameters
        ----------
        name : str
            A preset name, current or deprecated.

        Returns
        -------
        str
            ``name`` itself unless it is deprecated, else the preset it now maps to.
        """
        if name in DEPRECATED_PRESETS:
            new = DEPRECATED_PRESETS[name]
            warnings.warn(f"GA preset '{name}' is deprecated; use '{new}' (the same settings)",
                          DeprecationWarning, stacklevel=3)
            return new
        return name


@dataclass
class Generation:
    """One generation: the best feasible design so far and its values (nan when none is feasible)."""

    index: int
    evaluations: int
    best_x: np.ndarray
    best_f: np.ndarray
    best_g: np.ndarray
    feasible: int
    min_violation: float


@dataclass
class OptimisationResult:
    """What :func:`minimise` found.

    Attributes
    ----------
    x : numpy.ndarray
        The best feasible design of the last generation, in the coordinates of ``lower``/``upper``,
        shape ``(n_var,)`` (nan when none is feasible).
    f : numpy.ndarray
        Its objective values, shape ``(n_obj,)``.
    g : numpy.ndarray
        Its constraint values (G <= 0 feasible), shape ``(n_constr,)``.
    history : list of Generation
        One entry per generation: the best feasible design so far and its values.
    pareto_x : numpy.ndarray, optional
        NSGA-II: the non-dominated designs, shape ``(n_pareto, n_var)``; None for the GA.
    pareto_f : numpy.ndarray, optional
        NSGA-II: their objective values, shape ``(n_pareto, n_obj)``; None for the GA.
    population_x : numpy.ndarray, optional
        The final population, shape ``(population, n_var)``.
    """

    x: np.ndarray
    f: np.ndarray
    g: np.ndarray
    history: list[Generation] = field(default_factory=list)
    pareto_x: np.ndarray | None = None
    pareto_f: np.ndarray | None = None
    population_x: np.ndarray | None = None


def _algorithm(settings: GASettings, n_var: int, initial: np.ndarray | None):
    require("pymoo", "study", "GA optimisation")
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.algorithms.soo.nonconvex.ga import GA
    from pymoo.operators.crossover.sbx import SBX
    from pymoo.operators.mutation.pm import PM
    from pymoo.operators.sampling.rnd import FloatRandomSampling

    sampling = FloatRandomSampling() if initial is None else np.asarray(initial, float)
    options = dict(pop_size=settings.population, sampling=sampling,
                   crossover=SBX(prob=settings.crossover, eta=settings.eta_crossover),
                   mutation=PM(prob=1.0, prob_var=settings.mutation, eta=settings.eta_mutation),
                   eliminate_duplicates=True)
    return GA(**options) if settings.algorithm == "ga" else NSGA2(**options)


def minimise(batch: BatchFunction, lower, upper, n_obj: int, n_constr: int, settings: GASettings,
             initial: np.ndarray | None = None,
             on_generation: Callable[[Generation], None] | None = None,
             infill: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray | None] | None = None,
             ) -> OptimisationResult:
    """Minimise F(x) subject to G(x) <= 0 within [lower, upper] with a pymoo GA or NSGA-II.

    Parameters
    ----------
    batch : ``batch(X, generation) -> (F (n, n_obj), G (n, n_constr))`` for a population X (n, n_var).
        Failed evaluations may return nan: they are given ``FAILED_VALUE`` (worst, infeasible).
    initial : optional first population (rows), e.g. from a response surface (surrogate variant).
    infill : optional ``infill(X, F, G) -> x`` over everything evaluated so far; from the second
        generation on its point replaces the last offspring (a surrogate's predicted optimum).
    lower : array_like of float
        Lower bounds of the variables, shape ``(n_var,)``.
    upper : array_like of float
        Upper bounds of the variables, shape ``(n_var,)``.
    n_obj : int
        Number of objectives (1 for ``'ga'``; NSGA-II for more).
    n_constr : int
        Number of constraints G <= 0.
    settings : GASettings
        Algorithm, population, generations and the operators' probabilities.
    on_generation : callable, optional
        Called with a ``Generation`` (the best feasible design so far) after each generation.
    """
    from pymoo.core.evaluator import Evaluator
    from pymoo.core.problem import Problem
    from pymoo.problems.static import StaticProblem

    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    if settings.algorithm == "ga" and n_obj != 1:
        raise InputError(f"the GA takes one objective, the study has {n_obj}: use algorithm = 'nsga2'")
    problem = Problem(n_var=lower.size, n_obj=n_obj, n_ieq_constr=n_constr, xl=lower, xu=upper)
    algorithm = _algorithm(settings, lower.size, initial)
    algorithm.setup(problem, termination=("n_gen", settings.generations), seed=settings.seed, verbose=False)
    history: list[Generation] = []
    evaluations = 0
    seen_x, seen_f, seen_g = [], [], []
    while algorithm.has_next():
        population = algorithm.ask()
        x = population.get("X")
        if infill is not None and history:
            point = infill(np.vstack(seen_x), np.vstack(seen_f), np.vstack(seen_g))
            if point is not None:
                x = x.copy()
                x[-1] = np.clip(point, lower, upper)
                population.set("X", x)
        f, g = batch(x, len(history))
        f = np.where(np.isfinite(f), f, FAILED_VALUE).reshape(len(x), n_obj)
        g = np.where(np.isfinite(g), g, FAILED_VALUE).reshape(len(x), n_constr)
        seen_x.append(x)
        seen_f.append(f)
        seen_g.append(g)
        evaluations += len(x)
        static = StaticProblem(problem, F=f, G=g) if n_constr else StaticProblem(problem, F=f)
        Evaluator().eval(static, population)
        algorithm.tell(infills=population)
        history.append(_generation(algorithm, len(history), evaluations, n_constr))
        if on_generation is not None:
            on_generation(history[-1])
    best = history[-1]
    result = OptimisationResult(best.best_x, best.best_f, best.best_g, history,
                                population_x=np.asarray(algorithm.pop.get("X"), float))
    if settings.algorithm == "nsga2":
        opt = algorithm.opt
        result.pareto_x, result.pareto_f = opt.get("X"), opt.get("F")
    return result


def _generation(algorithm, index: int, evaluations: int, n_constr: int) -> Generation:
    opt = algorithm.opt
    population = algorithm.pop
    cv = population.get("CV").reshape(-1)
    feasible = int(np.sum(cv <= 0))
    first = opt[0]
    feasible_best = bool(first.get("CV").reshape(-1)[0] <= 0)
    nan = lambda k: np.full(k, np.nan)  # noqa: E731
    return Generation(index=index, evaluations=evaluations, best_x=np.asarray(first.get("X"), float),
                      best_f=np.asarray(first.get("F"), float) if feasible_best else nan(len(first.get("F"))),
                      best_g=np.asarray(first.get("G"), float) if n_constr else np.zeros(0),
                      feasible=feasible, min_violation=float(cv.min()))
