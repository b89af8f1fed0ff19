"""Study files (TOML): design space, evaluators, objectives, constraints, DOE and GA settings.

Layout (see ``examples/studies/dw_bump_steer.toml``)::

    [study]          name, model (model file, relative to the study file), seed
    [[variables]]    name ('uca_outer.y', 'spring.stiffness', 'damper.scale', any path into the
                     model data), one of bounds / offset / scale = [low, high], unit ('mm', 'N/m', ...)
    [[evaluators]]   name, kind (bump_stop_force | peak_static_load | curve_error | bump_stop_life
                     | dynamic_load | any registered kind), the kind's options in SI units (m, N);
                     ``history`` (bump_stop_life) and ``drive_file`` / ``drive_channel``
                     (dynamic_load) are files relative to the study file
    [[objectives]]   output, sense ('min' | 'max')
    [[constraints]]  output, upper and/or lower
    [doe]            method (lhs | sobol | full_factorial | fractional_factorial), points, levels,
                     generators, sensitivity (morris | sobol | none), trajectories, select (how
                     many variables the GA moves) or variables (named); select_by = 'hardpoint':
                     select counts hardpoints ('uca_outer' for 'uca_outer.y' and 'uca_outer.z'),
                     ranked by their most influential coordinate, and the GA moves all of their
                     coordinates ([SuspensionFatigueOpt]: the y and z of two ball joints)
    [optimisation]   preset ('fatigue_optimization_ga'), algorithm (ga | nsga2), population, generations,
                     crossover, mutation, surrogate (start from the DOE response surface), seed

Checked once here by pydantic; every error names the file and the key. This module is the file
edge of :mod:`roadload.study`: it reads the study file, the model file and a travel history.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from roadload._io import StrictModel, read_toml, validate_file
from roadload.errors import InputError
from roadload.study._evaluators import make_evaluator
from roadload.study._optimize import PRESETS, GASettings
from roadload.study._problem import Goal, Problem
from roadload.study._space import DesignSpace, make_variable
from roadload.suspension import from_dict

_Strict = StrictModel


class _Study(_Strict):
    name: str
    model: str
    seed: int = 1


class _Variable(_Strict):
    name: str
    bounds: tuple[float, float] | None = None
    offset: tuple[float, float] | None = None
    scale: tuple[float, float] | None = None
    unit: str = ""


class _Evaluator(BaseModel):
    model_config = ConfigDict(extra="allow")
    name: str
    kind: str


class _Objective(_Strict):
    output: str
    sense: Literal["min", "max"] = "min"


class _Constraint(_Strict):
    output: str
    upper: float | None = None
    lower: float | None = None


class _DOE(_Strict):
    method: Literal["lhs", "sobol", "full_factorial", "fractional_factorial"] = "lhs"
    points: int = Field(20, ge=1)
    levels: int = Field(2, ge=2)
    generators: str | None = None
    sensitivity: Literal["morris", "sobol", "none"] = "morris"
    trajectories: int = Field(6, ge=2)
    select: int | None = Field(None, ge=1)
    select_by: Literal["variable", "hardpoint"] = "variable"
    variables: list[str] | None = None


class _Optimisation(_Strict):
    preset: str | None = "fatigue_optimization_ga"
    algorithm: Literal["ga", "nsga2"] = "ga"
    population: int | None = Field(None, ge=2)
    generations: int = Field(12, ge=1)
    crossover: float | None = Field(None, ge=0, le=1)
    mutation: float | None = Field(None, ge=0, le=1)
    surrogate: bool = False
    surrogate_generations: int = Field(30, ge=1)
    seed: int | None = None


class _File(_Strict):
    study: _Study
    variables: list[_Variable] = Field(min_length=1)
    evaluators: list[_Evaluator] = Field(min_length=1)
    objectives: list[_Objective] = Field(min_length=1)
    constraints: list[_Constraint] = []
    doe: _DOE | None = None
    optimisation: _Optimisation | None = None


@dataclass(frozen=True)
class StudySpec:
    """A checked study: the problem to evaluate and the DOE / GA settings.

    Attributes
    ----------
    name : str
        Name of the study.
    path : str
        The study file read.
    seed : int
        Seed of the DOE and the GA.
    problem : Problem
        Variables, evaluators, objectives and constraints.
    doe : optional
        The ``[doe]`` settings; None without one.
    optimisation : optional
        The ``[optimisation]`` settings; None without one.
    ga : GASettings, optional
        The GA settings derived from ``[optimisation]``.
    fingerprint : str
        Identity of the study (variables, bounds, model, evaluators) that its journal must match.
    """

    name: str
    path: str
    seed: int
    problem: Problem
    doe: _DOE | None
    optimisation: _Optimisation | None
    ga: GASettings | None
    fingerprint: str


def load_study(path: str | Path) -> StudySpec:
    """Read a study file and its model file; errors name the file and the key.

    Parameters
    ----------
    path : str or pathlib.Path
        The study file (TOML); its ``study.model`` path is relative to the study file's folder.
    """
    path = Path(path)
    return study_from_dict(read_toml(path, "study file"), path.resolve().parent, where=str(path))


def study_from_dict(raw: dict, base_dir: Path, where: str = "<study>") -> StudySpec:
    """A study from the parsed contents of a study file (see :func:`load_study`).

    Parameters
    ----------
    raw : dict
        The parsed study file (tables as dicts).
    base_dir : pathlib.Path
        Folder against which relative paths (``study.model``, evaluators' files) are resolved.
    where : str
        Where the contents came from (a file name), used to begin an error message.
    """
    data = validate_file(_File, raw, "study file", where)
    model_path = Path(data.study.model)
    model_path = model_path if model_path.is_absolute() else base_dir / model_path
    model_data = read_toml(model_path, f"study file '{where}': key 'study.model': model file")
    baseline = from_dict(model_data, where=str(model_path))
    variables = []
    for i, v in enumerate(data.variables):
        try:
            variables.append(make_variable(v.name, model_data, bounds=v.bounds, offset=v.offset, scale=v.scale,
                                           unit=v.unit))
        except InputError as exc:
            raise InputError(f"study file '{where}': key 'variables.{i}': {exc}") from None
    names = [v.name for v in variables]
    if len(set(names)) != len(names):
        raise InputError(f"study file '{where}': a design variable is named twice ({', '.join(names)})")
    space = DesignSpace(tuple(variables), model_data)
    evaluators = []
    for i, e in enumerate(data.evaluators):
        options = _evaluator_options(dict(e.model_extra or {}), base_dir, where, i)
        try:
            evaluators.append(make_evaluator(e.kind, e.name, options).prepare(baseline))
        except InputError as exc:
            raise InputError(f"study file '{where}': key 'evaluators.{i}': {exc}") from None
    objectives = tuple(Goal(o.output, o.sense) for o in data.objectives)
    constraints = []
    for i, c in enumerate(data.constraints):
        if c.upper is None and c.lower is None:
            raise InputError(f"study file '{where}': key 'constraints.{i}': give upper and/or lower")
        constraints.append(Goal(c.output, lower=c.lower, upper=c.upper))
    problem = Problem(space, tuple(evaluators), objectives, tuple(constraints), where=f"study file '{where}'")
    ga = _ga_settings(data.optimisation, data.study.seed, where) if data.optimisation else None
    fingerprint = _fingerprint(raw, model_data, evaluators)
    return StudySpec(data.study.name, where, data.study.seed, problem, data.doe, data.optimisation, ga, fingerprint)


def _evaluator_options(options: dict, base_dir: Path, where: str, index: int) -> dict:
    """Turn list options into tuples and a ``history`` file into a travel history (bump_stop_life)."""
    for key, value in list(options.items()):
        if isinstance(value, list):
            options[key] = tuple(value)
    if "history" in options:
        options.update(_read_history(options.pop("history"), options.pop("channel", "travel"), base_dir,
                                     where, index))
    if "drive_file" in options:
        options.update(_read_drive(options.pop("drive_file"), options.pop("drive_channel", "wheel_center_z"),
                                   base_dir, where, index))
    return options


def _read_drive(file: str, channel: str, base_dir: Path, where: str, index: int) -> dict[str, Any]:
    """A measured wheel-centre channel for ``dynamic_load``: samples (SI), rate and quantity
    (displacement for m, acceleration for m/s^2; the file reader converts g and mm)."""
    from roadload.signals import read

    path = Path(file) if Path(file).is_absolute() else base_dir / file
    key = f"study file '{where}': key 'evaluators.{index}"
    try:
        sig = read(path)
    except FileNotFoundError:
        raise InputError(f"{key}.drive_file': '{path}' does not exist") from None
    if channel not in sig.names:
        raise InputError(f"{key}.drive_channel': '{channel}' is not in '{path}' (channels: {', '.join(sig.names)})")
    unit = sig.units[sig.names.index(channel)]
    quantity = {"m": "displacement", "m/s^2": "acceleration"}.get(unit)
    if quantity is None:
        raise InputError(f"{key}.drive_channel': channel '{channel}' of '{path}' is in '{unit}'; a wheel-centre "
                         "displacement (m) or acceleration (m/s^2) is needed")
    return {"samples": tuple(np.asarray(sig[channel], float).tolist()), "sample_rate": float(sig.rate),
            "quantity": quantity, "source": "measurement"}


def _read_history(file: str, channel: str, base_dir: Path, where: str, index: int) -> dict[str, Any]:
    from roadload.signals import read

    path = Path(file) if Path(file).is_absolute() else base_dir / file
    try:
        sig = read(path)
    except FileNotFoundError:
        raise InputError(f"study file '{where}': key 'evaluators.{index}.history': '{path}' does not exist") from None
    if channel not in sig.names:
        raise InputError(f"study file '{where}': key 'evaluators.{index}.channel': '{channel}' is not in '{path}' "
                         f"(channels: {', '.join(sig.names)})")
    unit = sig.units[sig.names.index(channel)]
    if unit not in ("m", "1"):
        raise InputError(f"study file '{where}': evaluators.{index}: channel '{channel}' is in '{unit}', "
                         "a wheel travel in m is needed")
    return {"travel_history": tuple(np.asarray(sig[channel], float).tolist()), "rate": float(sig.rate)}


def _ga_settings(opt: _Optimisation, seed: int, where: str) -> GASettings:
    if opt.preset:
        opt = opt.model_copy(update={"preset": GASettings.resolve_preset(opt.preset)})
    if opt.preset and opt.preset not in PRESETS:
        raise InputError(f"study file '{where}': key 'optimisation.preset': '{opt.preset}' unknown; "
                         f"known: {', '.join(PRESETS)}")
    base = dict(PRESETS[opt.preset]) if opt.preset else {}
    for key in ("population", "crossover", "mutation"):
        if getattr(opt, key) is not None:
            base[key] = getattr(opt, key)
    try:
        return GASettings(algorithm=opt.algorithm, generations=opt.generations,
                          seed=seed if opt.seed is None else opt.seed, **base)
    except InputError as exc:
        raise InputError(f"study file '{where}': [optimisation]: {exc}") from None


def _fingerprint(raw: dict, model_data: dict, evaluators: list) -> str:
    """Identity of a study's problem for its journal: model data, variables, evaluators, goals.

    The DOE and GA settings are left out: a design's result does not depend on them, so a study
    may grow (more DOE points, more generations) and keep its journal.
    """
    problem = {k: v for k, v in raw.items() if k not in ("doe", "optimisation")}
    problem["study"] = {k: v for k, v in raw.get("study", {}).items() if k != "seed"}
    # the prepared evaluators carry what was read from files (a travel history, a target curve)
    text = json.dumps({"study": problem, "model": model_data, "evaluators": [repr(e) for e in evaluators]},
                      sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()
