"""roadload.study: design studies at scale ([SuspensionFatigueOpt]'s DOE + GA hardpoint optimisation).

* design space and study files: :func:`load_study` (TOML), :class:`DesignSpace`, :func:`design_hash`;
* evaluators (plug in more with :func:`register`): quasi-static ``bump_stop_force``,
  ``peak_static_load``, ``bump_stop_life``; ``curve_error``; dynamic ``dynamic_load``
  (:class:`DynamicLoad`: suspension.simulate under a wheel-centre drive) with the isolation
  ratio of a fixed-chassis run (:func:`isolation`, [SuspensionFatigueOpt] fig. 14);
* DOE (:mod:`roadload.study.doe`), main effects / response surface / Morris / Sobol'
  (:mod:`roadload.study.analysis`);
* pymoo GA / NSGA-II with the [SuspensionFatigueOpt] preset: :func:`minimise`, :class:`GASettings`;
* parallel evaluation (serial or Dask) through a crash-safe SQLite journal: :func:`make_executor`,
  :class:`Journal`, :func:`run_designs`; a whole study: :func:`run_study`, written by
  :func:`write_study`; batches of ``roadload run`` jobs: :func:`run_batch`.
"""

from roadload.study.batch import run_batch
from roadload.study.dynamic import DynamicLoad, Isolation, chassis_force, isolation
from roadload.study.evaluators import (
    BumpStopForce,
    BumpStopLife,
    CurveError,
    PeakStaticLoad,
    bump_stop_forces,
    evaluator_kinds,
    make_evaluator,
    register,
)
from roadload.study.execute import DaskExecutor, SerialExecutor, make_executor, run_designs
from roadload.study.journal import Journal
from roadload.study.optimize import PRESETS, GASettings, OptimisationResult, minimise
from roadload.study.output import write_study
from roadload.study.problem import Goal, Problem, Record, evaluate
from roadload.study.runner import StudyResult, run_study
from roadload.study.space import DesignSpace, Variable, design_hash, make_variable
from roadload.study.study_file import StudySpec, load_study, study_from_dict

__all__ = [
    "run_batch",
    "DynamicLoad", "Isolation", "chassis_force", "isolation",
    "BumpStopForce", "BumpStopLife", "CurveError", "PeakStaticLoad", "bump_stop_forces", "evaluator_kinds",
    "make_evaluator", "register",
    "DaskExecutor", "SerialExecutor", "make_executor", "run_designs",
    "Journal",
    "PRESETS", "GASettings", "OptimisationResult", "minimise",
    "write_study",
    "Goal", "Problem", "Record", "evaluate",
    "StudyResult", "run_study",
    "DesignSpace", "Variable", "design_hash", "make_variable",
    "StudySpec", "load_study", "study_from_dict",
]
