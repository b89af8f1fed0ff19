"""A study problem: design space + evaluators + objectives and constraints; one evaluation.

:func:`evaluate` is the function the executors map over designs (serially or on Dask workers).
It never raises for a bad design: a design that cannot be built or assembled, or whose evaluator
fails numerically, comes back with ``status = "failed"`` and the reason, and the study goes on.
"""

from __future__ import annotations

import time
import traceback
from dataclasses import dataclass, field

import numpy as np

from roadload.errors import InputError, RoadloadError
from roadload.study._evaluators import output_names
from roadload.study._space import DesignSpace, design_hash
from roadload.suspension import from_dict

OK, FAILED = "ok", "failed"


@dataclass(frozen=True)
class Goal:
    """An objective (``sense`` min/max) or a constraint (``lower`` <= output <= ``upper``) on an output.

    Parameters
    ----------
    output : str
        Name of an evaluator output.
    sense : {'min', 'max'}
        For an objective: minimise or maximise the output.
    lower : float, optional
        For a constraint: smallest accepted value, in the output's unit.
    upper : float, optional
        For a constraint: largest accepted value, in the output's unit.
    """

    output: str
    sense: str = "min"
    lower: float | None = None
    upper: float | None = None


@dataclass(frozen=True)
class Record:
    """One finished evaluation (what the journal stores).

    Parameters
    ----------
    hash : str
        Identity of the design (:func:`design_hash`).
    design : dict of str to float
        Variable name -> value (in the variable's unit); ``{}`` for the baseline.
    status : {'ok', 'failed'}
        Whether every evaluator gave a finite output.
    outputs : dict of str to float
        Output name -> value (empty for a failed design).
    reason : str
        Why the design failed (error type and message); empty when it did not.
    wall_time : float
        Time the evaluation took, s.
    stage : str
        The stage that asked for the design (``'baseline'``, ``'doe'``, ...).
    """

    hash: str
    design: dict[str, float]
    status: str
    outputs: dict[str, float] = field(default_factory=dict)
    reason: str = ""
    wall_time: float = 0.0
    stage: str = ""


@dataclass(frozen=True)
class Problem:
    """What to evaluate on each design; evaluators already prepared (``prepare``) on the baseline.

    Parameters
    ----------
    space : DesignSpace
        The design variables over the baseline model.
    evaluators : tuple
        The evaluators, each prepared on the baseline (``prepare``).
    objectives : tuple of Goal
        The objectives.
    constraints : tuple of Goal
        The constraints; default none.
    where : str
        Where the problem comes from (the study file), used to begin an error message.
    """

    space: DesignSpace
    evaluators: tuple
    objectives: tuple[Goal, ...]
    constraints: tuple[Goal, ...] = ()
    where: str = "<study>"

    def __post_init__(self) -> None:
        known = self.output_names
        for goal in self.objectives + self.constraints:
            if goal.output not in known:
                raise InputError(f"{self.where}: objective/constraint on '{goal.output}', which no evaluator "
                                 f"gives; outputs: {', '.join(known)}")
        if not self.objectives:
            raise InputError(f"{self.where}: a study needs at least one objective")

    @property
    def output_names(self) -> tuple[str, ...]:
        return tuple(n for e in self.evaluators for n in output_names(e))

    def with_space(self, space: DesignSpace) -> Problem:
        """The same problem over another design space (e.g. a :meth:`DesignSpace.subspace`).

        Parameters
        ----------
        space : DesignSpace
            The new design space.
        """
        return Problem(space, self.evaluators, self.objectives, self.constraints, self.where)

    def objective_values(self, outputs: dict) -> np.ndarray:
        """Objectives as minimisation values (a maximised output is negated); nan when missing.

        Parameters
        ----------
        outputs : dict of str to float
            A record's outputs.
        """
        return np.array([(-1.0 if g.sense == "max" else 1.0) * outputs.get(g.output, np.nan)
                         for g in self.objectives])

    def constraint_values(self, outputs: dict) -> np.ndarray:
        """Constraint violations g <= 0 (pymoo's convention), one per bound.

        Parameters
        ----------
        outputs : dict of str to float
            A record's outputs.
        """
        values = []
        for g in self.constraints:
            v = outputs.get(g.output, np.nan)
            if g.upper is not None:
                values.append(v - g.upper)
            if g.lower is not None:
                values.append(g.lower - v)
        return np.array(values)

    @property
    def n_constraints(self) -> int:
        return sum((g.upper is not None) + (g.lower is not None) for g in self.constraints)


def evaluate(problem: Problem, design: dict[str, float], stage: str = "") -> Record:
    """Apply ``design`` to the baseline model, build it and run every evaluator.

    Parameters
    ----------
    problem : Problem
        The design problem (variables, evaluators, goals).
    design : dict of str to float
        Variable name -> value (in the variable's unit); ``{}`` is the baseline.
    stage : str
        Name of the stage, kept in the record.
    """
    start = time.perf_counter()
    key = design_hash(design)
    try:
        susp = from_dict(problem.space.apply(design), where=f"design {key}")
        outputs: dict[str, float] = {}
        for evaluator in problem.evaluators:
            outputs.update(evaluator(susp))
        bad = [k for k, v in outputs.items() if not np.isfinite(v)]
        if bad:
            raise RoadloadError(f"non-finite output(s) {', '.join(bad)}")
        return Record(key, dict(design), OK, outputs, "", time.perf_counter() - start, stage)
    except (RoadloadError, ArithmeticError, np.linalg.LinAlgError, ValueError) as exc:
        reason = f"{type(exc).__name__}: {exc}"
    except Exception as exc:  # noqa: BLE001 - a design must never stop the study; the reason is kept
        reason = f"{type(exc).__name__}: {exc} | {traceback.format_exc(limit=3)}"
    return Record(key, dict(design), FAILED, {}, reason, time.perf_counter() - start, stage)


def evaluate_many(problem: Problem, designs: list[dict], stage: str = "") -> list[Record]:
    """:func:`evaluate` over a chunk of designs (one Dask task per chunk keeps overhead low)."""
    return [evaluate(problem, d, stage) for d in designs]
