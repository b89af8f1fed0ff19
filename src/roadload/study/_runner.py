"""A whole study, [SuspensionFatigueOpt]'s way: DOE -> sensitivity picks the variables -> GA on those.

1. DOE over every variable (deterministic from the study seed) and, for Morris, its trajectories;
2. main effects, a quadratic response surface per objective / constraint, sensitivity indices;
   the ``select`` most influential variables (or, with ``select_by = "hardpoint"``, every
   coordinate of the ``select`` most influential hardpoints; or the ones named) become the GA's
   variables, the others stay at the baseline;
3. the GA (the ``fatigue_optimization_ga`` preset by default); with ``surrogate = true`` the
   "improved GA based on DOE" of [SuspensionFatigueOpt]: half the first population comes from a GA
   run on the DOE response surfaces, and each generation one offspring is replaced by the feasible
   optimum of surfaces refitted on the GA's own evaluations (:func:`surface_infill`). On the
   bundled example (3 seeds) this converges a little faster in the first generations and ends
   level with the plain GA: no large gain;
4. the baseline and the best design, evaluated like any other design.

Every evaluation goes through :func:`roadload.study.run_designs` and so through the
journal: a restarted study replays these steps from the seed and evaluates only what is missing.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from roadload.errors import InputError
from roadload.study import _analysis as analysis
from roadload.study import _doe as doe
from roadload.study._execute import run_designs
from roadload.study._journal import Journal
from roadload.study._optimize import FAILED_VALUE, GASettings, Generation, OptimisationResult, minimise
from roadload.study._problem import OK, Problem, Record
from roadload.study._study_file import StudySpec


@dataclass
class StudyResult:
    """What a study found; every evaluation itself is in the journal.

    Attributes
    ----------
    name : str
        Name of the study.
    variables : tuple of str
        Names of the design variables.
    doe_records : list of Record
        Records of the design of experiments.
    morris_records : list of Record
        Records of the Morris trajectories (``sensitivity = 'morris'``).
    main_effects : dict
        Output -> variable -> main effect of the DOE (in the output's unit, over the variable's range).
    sensitivity : dict
        Output -> index name (e.g. ``mu_star``) -> variable -> value, from Morris or Sobol.
    ranking : list of (str, float)
        Variables ranked by their sensitivity score, most influential first.
    selected : tuple of str
        The variables kept for the optimisation.
    response_surfaces : dict
        Output -> quadratic response surface fitted to the evaluated designs.
    optimisation : OptimisationResult, optional
        Result of the GA; None without ``[optimisation]``.
    baseline : Record, optional
        Record of the baseline design.
    best : Record, optional
        Record of the best design found.
    """

    name: str
    variables: tuple[str, ...]
    doe_records: list[Record] = field(default_factory=list)
    morris_records: list[Record] = field(default_factory=list)
    main_effects: dict[str, dict[str, float]] = field(default_factory=dict)
    sensitivity: dict[str, dict[str, dict[str, float]]] = field(default_factory=dict)
    ranking: list[tuple[str, float]] = field(default_factory=list)
    selected: tuple[str, ...] = ()
    response_surfaces: dict[str, analysis.ResponseSurface] = field(default_factory=dict)
    optimisation: OptimisationResult | None = None
    baseline: Record | None = None
    best: Record | None = None


def goal_outputs(problem: Problem) -> list[str]:
    return list(dict.fromkeys(g.output for g in problem.objectives + problem.constraints))


def _matrix(records: list[Record], outputs: list[str]) -> np.ndarray:
    return np.array([[r.outputs.get(o, np.nan) if r.status == OK else np.nan for o in outputs] for r in records])


def run_doe(spec: StudySpec, journal: Journal, executor, progress=None, result: StudyResult | None = None):
    """DOE, response surfaces, sensitivity and the variable selection (steps 1-2)."""
    problem, space = spec.problem, spec.problem.space
    result = result or StudyResult(spec.name, space.names)
    settings = spec.doe
    outputs = goal_outputs(problem)
    unit = doe.make(settings.method, len(space.variables), settings.points, spec.seed,
                    levels=settings.levels, generators=settings.generators)
    designs = [space.design(x) for x in space.from_unit(unit)]
    result.doe_records = run_designs(problem, designs, journal, executor, stage="doe", progress=progress)
    y = _matrix(result.doe_records, outputs)
    scores = {}
    for j, name in enumerate(outputs):
        effects = analysis.main_effects(unit, y[:, j])
        result.main_effects[name] = dict(zip(space.names, effects.tolist()))
        try:
            result.response_surfaces[name] = analysis.ResponseSurface.fit(unit, y[:, j])
        except InputError:
            pass  # too few points for a quadratic in d variables: no surrogate, the GA runs plain
        scores[name] = np.abs(effects)
    # an output the sensitivity method cannot score (a failed trajectory point, no surface) keeps
    # its DOE main effects as its score, rather than dropping out of the ranking
    if settings.sensitivity == "morris":
        scores.update(_morris(spec, journal, executor, progress, outputs, result))
        _fit_surfaces(space, result.doe_records + result.morris_records, outputs, result)
    elif settings.sensitivity == "sobol":
        scores.update(_sobol_on_surface(spec, outputs, result))
    result.ranking = analysis.rank_variables(scores, list(space.names))
    result.selected = _select(settings, result.ranking, space.names)
    return result


def _fit_surfaces(space, records: list[Record], outputs: list[str], result: StudyResult) -> None:
    """Quadratic response surfaces on every evaluated design so far (DOE and Morris points)."""
    unit = space.to_unit(np.array([[r.design[n] for n in space.names] for r in records]))
    y = _matrix(records, outputs)
    for j, name in enumerate(outputs):
        try:
            result.response_surfaces[name] = analysis.ResponseSurface.fit(unit, y[:, j])
        except InputError:
            pass


def _morris(spec, journal, executor, progress, outputs, result) -> dict:
    space = spec.problem.space
    d = len(space.variables)
    unit = analysis.morris_design(d, spec.doe.trajectories, seed=spec.seed)
    designs = [space.design(x) for x in space.from_unit(unit)]
    records = run_designs(spec.problem, designs, journal, executor, stage="morris", progress=progress)
    result.morris_records = records
    y = _matrix(records, outputs)
    scores = {}
    for j, name in enumerate(outputs):
        if not np.all(np.isfinite(y[:, j])):
            continue  # a failed trajectory point: this output ranks by its main effects only
        # elementary effects per unit of the variable's full range, in the output's unit
        indices = analysis.morris_indices(unit, y[:, j], list(space.names))
        result.sensitivity[name] = {k: dict(zip(space.names, v.tolist())) for k, v in indices.items()}
        scores[name] = indices["mu_star"]
    return scores


def _sobol_on_surface(spec, outputs, result) -> dict:
    names = list(spec.problem.space.names)
    scores = {}
    for name in outputs:
        surface = result.response_surfaces.get(name)
        if surface is None:
            continue
        indices = analysis.sobol_indices(surface, names, n=256, seed=spec.seed)
        result.sensitivity[name] = {k: dict(zip(names, v.tolist())) for k, v in indices.items()}
        scores[name] = indices["ST"]
    return scores


def _select(settings, ranking, names) -> tuple[str, ...]:
    if settings.variables:
        unknown = sorted(set(settings.variables) - set(names))
        if unknown:
            raise InputError(f"[doe] variables names unknown design variable(s) {', '.join(unknown)}")
        return tuple(settings.variables)
    count = settings.select or len(names)
    if settings.select_by == "hardpoint":
        return _select_hardpoints(ranking, names, count)
    return tuple(name for name, _ in ranking[:count])


def hardpoint_of(name: str) -> str:
    """The hardpoint (or model entry) a variable belongs to: ``'uca_outer'`` for ``'uca_outer.y'``."""
    return name.rsplit(".", 1)[0]


def _select_hardpoints(ranking, names, count: int) -> tuple[str, ...]:
    """The ``count`` hardpoints whose most influential coordinate ranks highest; all of their
    coordinates, in the study file's order."""
    points: list[str] = []
    for name, _ in ranking:  # best first: a point enters with its best coordinate
        point = hardpoint_of(name)
        if point not in points:
            points.append(point)
    keep = set(points[:count])
    return tuple(name for name in names if hardpoint_of(name) in keep)


def batch_function(problem: Problem, journal: Journal, executor, progress=None, stage: str = "ga"):
    """X (rows in the problem's space) -> (F, G) through the journal and the executor."""
    def batch(x: np.ndarray, generation: int):
        designs = [problem.space.design(row) for row in x]
        records = run_designs(problem, designs, journal, executor, stage=f"{stage}-{generation:03d}",
                              progress=progress)
        return _objectives_constraints(problem, records)
    return batch


def _objectives_constraints(problem: Problem, records: list[Record]):
    f = np.array([problem.objective_values(r.outputs) if r.status == OK
                  else np.full(len(problem.objectives), FAILED_VALUE) for r in records])
    g = np.array([problem.constraint_values(r.outputs) if r.status == OK
                  else np.full(problem.n_constraints, FAILED_VALUE) for r in records]).reshape(len(records), -1)
    return f, g


def surrogate_population(spec: StudySpec, result: StudyResult, sub: Problem, settings: GASettings) -> np.ndarray | None:
    """Final population of a GA run on the DOE response surfaces (None when a surface is missing).

    The surfaces are in the full space's unit coordinates; the variables the GA does not move sit
    at their baseline."""
    full = spec.problem.space
    index = [full.names.index(n) for n in sub.space.names]
    base_unit = full.to_unit(full.baseline)
    surfaces = []
    for goal in sub.objectives + sub.constraints:
        if goal.output not in result.response_surfaces:
            return None
        surfaces.append(result.response_surfaces[goal.output])

    def predict(x: np.ndarray, generation: int):
        unit = np.tile(base_unit, (len(x), 1))
        unit[:, index] = sub.space.to_unit(x)
        values = [{g.output: s(unit) for g, s in zip(sub.objectives + sub.constraints, surfaces)}]
        f = np.column_stack([(-1.0 if g.sense == "max" else 1.0) * values[0][g.output] for g in sub.objectives])
        cols = []
        for g in sub.constraints:
            if g.upper is not None:
                cols.append(values[0][g.output] - g.upper)
            if g.lower is not None:
                cols.append(g.lower - values[0][g.output])
        return f, np.column_stack(cols) if cols else np.zeros((len(x), 0))

    cheap = GASettings(**{**settings.__dict__, "generations": spec.optimisation.surrogate_generations})
    found = minimise(predict, sub.space.lower, sub.space.upper, len(sub.objectives), sub.n_constraints, cheap)
    # The surface is only approximate (fitted over all variables): its best half seeds the real GA
    # where the surface says the optimum is, the other half stays uniform random for diversity.
    rng = np.random.default_rng(settings.seed)
    initial = sub.space.from_unit(rng.random((settings.population, len(sub.space.variables))))
    guided = found.population_x[: settings.population // 2]
    initial[: len(guided)] = guided
    return initial


def surface_infill(space):
    """[SuspensionFatigueOpt]'s DOE inside the GA's iterations: each generation, quadratic response surfaces of
    the objective and constraints are refitted on every design the GA has evaluated (in the GA's
    own variables, so local and accurate where the population is), and the surface's feasible
    optimum (best of a dense grid of the unit square/cube, then the best evaluated design when the
    surface finds nothing feasible) joins the next generation."""
    d = len(space.variables)
    grid = doe.full_factorial(d, levels=max(3, int(round(4096 ** (1.0 / d)))))

    def infill(x: np.ndarray, f: np.ndarray, g: np.ndarray):
        ok = np.all(f < FAILED_VALUE, axis=1) & np.all(g < FAILED_VALUE, axis=1)
        unit = space.to_unit(x[ok])
        if len(unit) < 3 * (d + 1) * (d + 2) // 2:
            return None
        objective = analysis.ResponseSurface.fit(unit, f[ok, 0])(grid)
        violation = np.zeros(len(grid))
        for j in range(g.shape[1]):
            violation = np.maximum(violation, analysis.ResponseSurface.fit(unit, g[ok, j])(grid))
        feasible = violation <= 0
        if not feasible.any():
            return None
        best = np.argmin(np.where(feasible, objective, np.inf))
        return space.from_unit(grid[best])

    return infill


def with_baseline(initial: np.ndarray | None, space, settings: GASettings) -> np.ndarray:
    """The first population with the baseline design in it (it is feasible for a constraint
    measured against the baseline, so the GA always holds a feasible design to improve on); the
    rest are the surrogate's population or uniform random designs (seeded)."""
    if initial is None:
        rng = np.random.default_rng(settings.seed)
        initial = space.from_unit(rng.random((settings.population, len(space.variables))))
    initial = np.array(initial, dtype=float)
    base = space.baseline
    if np.all((base >= space.lower) & (base <= space.upper)):
        initial[0] = base
    return initial


def run_optimisation(spec: StudySpec, journal: Journal, executor, result: StudyResult, progress=None,
                     on_generation=None) -> StudyResult:
    """GA / NSGA-II over the selected variables (step 3), then baseline and best (step 4)."""
    if spec.ga is None:
        raise InputError(f"study file '{spec.path}' has no [optimisation] section")
    sub = spec.problem.with_space(spec.problem.space.subspace(result.selected))
    initial = None
    if spec.optimisation.surrogate:
        initial = surrogate_population(spec, result, sub, spec.ga)
    initial = with_baseline(initial, sub.space, spec.ga)
    history: list[Generation] = []

    def record(generation: Generation) -> None:
        history.append(generation)
        if on_generation is not None:
            on_generation(generation)

    infill = surface_infill(sub.space) if spec.optimisation.surrogate and len(sub.objectives) == 1 else None
    result.optimisation = minimise(batch_function(sub, journal, executor, progress), sub.space.lower,
                                   sub.space.upper, len(sub.objectives), sub.n_constraints, spec.ga,
                                   initial=initial, on_generation=record, infill=infill)
    baseline, best = run_designs(spec.problem, [{}, sub.space.design(result.optimisation.x)], journal, executor,
                                 stage="final", progress=progress)
    result.baseline, result.best = baseline, best
    return result


def run_study(spec: StudySpec, journal: Journal, executor, progress=None, on_generation=None) -> StudyResult:
    """DOE and sensitivity (when the study has [doe]), then the GA (when it has [optimisation]).

    Parameters
    ----------
    spec : StudySpec
        The study (:func:`load_study`).
    journal : Journal
        Holds finished records; a study run again resumes from it.
    executor : SerialExecutor or DaskExecutor
        Where the evaluations run (:func:`make_executor`).
    progress : callable, optional
        Called as ``progress(stage, done, running, failed, total)``; default silent.
    on_generation : callable, optional
        Called with each generation's ``Generation`` of the optimisation.
    """
    result = StudyResult(spec.name, spec.problem.space.names)
    result.baseline = run_designs(spec.problem, [{}], journal, executor, stage="baseline", progress=progress)[0]
    if result.baseline.status != OK:  # the evaluators' set-up is wrong, not a design: stop here
        raise InputError(f"study '{spec.name}': the baseline model fails its evaluation: {result.baseline.reason}")
    if spec.doe is not None:
        run_doe(spec, journal, executor, progress, result)
    else:
        result.selected = spec.problem.space.names
    if spec.optimisation is not None:
        run_optimisation(spec, journal, executor, result, progress, on_generation)
    return result
