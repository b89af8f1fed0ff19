"""roadload.study: design studies at scale ([SuspensionFatigueOpt]'s DOE + GA hardpoint optimisation).

* design space and study files: :func:`load_study` (TOML), :class:`DesignSpace`, :func:`design_hash`;
* evaluators (plug in more with :func:`register`): quasi-static ``bump_stop_force``,
  ``peak_static_load``, ``bump_stop_life``; ``curve_error``; dynamic ``dynamic_load``
  (:class:`DynamicLoad`: suspension.simulate under a wheel-centre drive) with the isolation
  ratio of a fixed-chassis run (:func:`isolation`, [SuspensionFatigueOpt] fig. 14);
* DOE, main effects / response surface / Morris / Sobol';
* pymoo GA / NSGA-II with the [SuspensionFatigueOpt] preset: :func:`minimise`, :class:`GASettings`;
* parallel evaluation (serial, worker processes or Dask) through a crash-safe SQLite journal:
  :func:`make_executor`, :class:`Journal`, :func:`run_designs`; a design that kills its worker
  (segfault, out-of-memory kill) is a failed design with its reason (:class:`ProcessExecutor`,
  :class:`DaskExecutor`), and the study goes on; a whole study: :func:`run_study`, written by
  :func:`write_study`; batches of ``roadload run`` jobs are :func:`roadload.jobs.run_batch`.
"""

from roadload.study._dynamic import DynamicLoad, Isolation, chassis_force, isolation
from roadload.study._evaluators import (
    BumpStopForce,
    BumpStopLife,
    CurveError,
    PeakStaticLoad,
    bump_stop_forces,
    evaluator_kinds,
    make_evaluator,
    register,
)
from roadload.study._execute import DaskExecutor, SerialExecutor, make_executor, run_designs
from roadload.study._journal import Journal
from roadload.study._optimize import PRESETS, GASettings, OptimisationResult, minimise
from roadload.study._output import write_study
from roadload.study._problem import Goal, Problem, Record
from roadload.study._problem import evaluate as evaluate_design
from roadload.study._processes import ProcessExecutor
from roadload.study._runner import StudyResult, run_study
from roadload.study._space import DesignSpace, Variable, design_hash, make_variable
from roadload.study._study_file import StudySpec, load_study, study_from_dict

__all__ = [
    "DynamicLoad", "Isolation", "chassis_force", "isolation",
    "BumpStopForce", "BumpStopLife", "CurveError", "PeakStaticLoad", "bump_stop_forces", "evaluator_kinds",
    "make_evaluator", "register",
    "DaskExecutor", "ProcessExecutor", "SerialExecutor", "make_executor", "run_designs",
    "Journal",
    "PRESETS", "GASettings", "OptimisationResult", "minimise",
    "write_study",
    "Goal", "Problem", "Record", "evaluate_design",
    "StudyResult", "run_study",
    "DesignSpace", "Variable", "design_hash", "make_variable",
    "StudySpec", "load_study", "study_from_dict",
]


def __getattr__(name: str):
    if name == "evaluate":  # 0.2.0: comfort.evaluate is the other one
        import warnings

        warnings.warn("roadload.study.evaluate is now roadload.study.evaluate_design", DeprecationWarning, stacklevel=2)
        return evaluate_design
    if name == "run_batch":  # moved in 0.2.0: a batch runs job files, the jobs layer above study
        import importlib
        import warnings

        warnings.warn("roadload.study.run_batch moved to roadload.jobs.run_batch", DeprecationWarning, stacklevel=2)
        return importlib.import_module("roadload.jobs").run_batch
    raise AttributeError(f"module 'roadload.study' has no attribute '{name}'")
