"""Design spaces: named variables with bounds, applied to a copy of a model file's data.

A variable is a number somewhere in the parsed model file (the dict a TOML model file reads to):

* ``<hardpoint>.<x|y|z>`` (e.g. ``uca_outer.y``): a hardpoint coordinate;
* ``damper.scale``: a factor on ``damper.damping`` (1 = the baseline damper);
* any dotted path into the data (``spring.stiffness``, ``bump_stop.clearance``,
  ``bodies.upright.mass``, ``hardpoints.lca_outer.2``; a bushing's stiffness once a template
  has bushings): list entries by index.

A variable's values are in its ``unit``: a length unit is converted to the model file's
``length_unit``, an angle unit to its ``angle_unit``, any other unit to SI (the model file's
properties are SI); without a unit the value is in the file's own units. A design is one value per
variable; applying it returns a modified deep copy of the data that :func:`roadload.suspension.from_dict`
turns into a :class:`~roadload.suspension.Suspension` (a design that cannot assemble fails there
or in the evaluators, and is recorded as failed by the runner).
"""

from __future__ import annotations

import copy
import hashlib
import json
from dataclasses import dataclass

import numpy as np

from roadload.errors import InputError
from roadload.signals._units import dimension, factor

AXES = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class Variable:
    """One design variable: where it lives in the model data, its bounds and its unit.

    ``lower``/``upper`` and ``baseline`` are in ``unit`` (absolute values, not offsets).

    Parameters
    ----------
    name : str
        Name of the variable in the study file (e.g. ``'lca_outer.z'``).
    path : tuple
        Key path to the value in the model data.
    lower : float
        Lower bound, in ``unit``.
    upper : float
        Upper bound, in ``unit``.
    baseline : float
        Value of the baseline model, in ``unit`` (1 for a factor).
    unit : str
        Unit of the bounds and values; empty: the model file's own unit.
    to_file : float
        Factor from ``unit`` to the model file's unit.
    multiplies : bool
        The variable is a factor on the baseline value (``damper.scale``) rather than the value.
    """

    name: str
    path: tuple
    lower: float
    upper: float
    baseline: float
    unit: str = ""
    to_file: float = 1.0
    multiplies: bool = False

    def file_value(self, value: float, base_file_value: float) -> float:
        """The number written into the model data for ``value`` (in ``unit``).

        Parameters
        ----------
        value : float
            The variable's value, in ``unit`` (a factor for a multiplying variable).
        base_file_value : float
            The baseline value in the model file's unit (what a factor multiplies).
        """
        if self.multiplies:
            return base_file_value * value
        return value * self.to_file


def resolve_path(name: str, data: dict) -> tuple[tuple, bool]:
    """The key path into the model data of variable ``name`` and whether it is a factor."""
    parts = name.split(".")
    if name == "damper.scale":
        return ("damper", "damping"), True
    if len(parts) == 2 and parts[1] in AXES and parts[0] in data.get("hardpoints", {}):
        return ("hardpoints", parts[0], AXES[parts[1]]), False
    path = tuple(int(p) if p.isdigit() else p for p in parts)
    return path, False


def get_path(data, path: tuple, name: str):
    node = data
    for i, key in enumerate(path):
        try:
            node = node[key]
        except (KeyError, IndexError, TypeError):
            where = ".".join(str(p) for p in path[:i + 1])
            raise InputError(f"design variable '{name}': the model has no '{where}'") from None
    if isinstance(node, bool) or not isinstance(node, (int, float)):
        raise InputError(f"design variable '{name}': '{'.'.join(map(str, path))}' is not a number "
                         f"in the model (found {node!r})")
    return float(node)


def set_path(data, path: tuple, value: float) -> None:
    node = data
    for key in path[:-1]:
        node = node[key]
    if isinstance(node, tuple):  # pragma: no cover - TOML gives lists
        raise InputError(f"cannot set {path}")
    node[path[-1]] = float(value)


def unit_to_file(unit: str, data: dict, name: str) -> float:
    """Factor from the variable's unit to the model file's units for that quantity."""
    if not unit:
        return 1.0
    try:
        dim = dimension(unit)
        si = factor(unit)
    except InputError as exc:
        raise InputError(f"design variable '{name}': unit '{unit}': {exc}") from None
    model = data.get("model", {})
    if dim == "length":
        return si / factor(model.get("length_unit", "mm"))
    if dim == "angle":
        return si / factor(model.get("angle_unit", "deg"))
    return si


def make_variable(name: str, data: dict, *, bounds=None, offset=None, scale=None, unit: str = "") -> Variable:
    """A :class:`Variable` from a study file entry; exactly one of bounds / offset / scale.

    ``bounds`` are absolute values, ``offset`` is added to the baseline, ``scale`` multiplies it
    (all in ``unit``).

    Parameters
    ----------
    name : str
        The variable: a dotted key path into the model file (``'spring.stiffness'``), a hardpoint
        coordinate (``'lca_outer.z'``) or ``'damper.scale'`` (a factor on ``damper.damping``).
    data : dict
        The parsed model file (the baseline).
    bounds : (float, float), optional
        Absolute ``(lower, upper)`` values, in ``unit``.
    offset : (float, float), optional
        ``(lower, upper)`` added to the baseline value, in ``unit``.
    scale : (float, float), optional
        ``(lower, upper)`` factors on the baseline value.
    unit : str
        Unit of the bounds and values (e.g. ``'mm'``, ``'N/m'``); empty: the model file's own unit.
    """
    path, multiplies = resolve_path(name, data)
    base_file = get_path(data, path, name)
    given = [b for b in (bounds, offset, scale) if b is not None]
    if len(given) != 1:
        raise InputError(f"design variable '{name}': give exactly one of bounds, offset, scale")
    to_file = 1.0 if multiplies else unit_to_file(unit, data, name)
    baseline = 1.0 if multiplies else base_file / to_file
    lo, hi = (float(v) for v in given[0])
    if offset is not None:
        lo, hi = baseline + lo, baseline + hi
    elif scale is not None:
        lo, hi = baseline * lo, baseline * hi
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
        raise InputError(f"design variable '{name}': lower bound {lo:g} must be below the upper {hi:g}")
    return Variable(name, path, lo, hi, baseline, unit, to_file, multiplies)


@dataclass(frozen=True)
class DesignSpace:
    """The variables of a study over the baseline model data (the parsed model file).

    Parameters
    ----------
    variables : tuple of Variable
        The design variables, in order.
    baseline_data : dict
        The parsed baseline model file that designs modify.
    """

    variables: tuple[Variable, ...]
    baseline_data: dict

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.variables)

    @property
    def lower(self) -> np.ndarray:
        return np.array([v.lower for v in self.variables])

    @property
    def upper(self) -> np.ndarray:
        return np.array([v.upper for v in self.variables])

    @property
    def baseline(self) -> np.ndarray:
        return np.array([v.baseline for v in self.variables])

    def subspace(self, names) -> DesignSpace:
        """The space of ``names`` only; the other variables stay at the baseline.

        Parameters
        ----------
        names : iterable of str
            The variables to keep (each a variable of this space).
        """
        chosen = [v for v in self.variables if v.name in set(names)]
        missing = sorted(set(names) - {v.name for v in chosen})
        if missing:
            raise InputError(f"unknown design variable(s) {', '.join(missing)}; known: {', '.join(self.names)}")
        return DesignSpace(tuple(chosen), self.baseline_data)

    def from_unit(self, u: np.ndarray) -> np.ndarray:
        """Designs from points of the unit cube [0, 1]^d (rows).

        Parameters
        ----------
        u : array_like of float
            Points of the unit cube, shape ``(n, d)`` (or ``(d,)``), one column per variable.
        """
        return self.lower + np.asarray(u, dtype=float) * (self.upper - self.lower)

    def to_unit(self, x: np.ndarray) -> np.ndarray:
        """Points of the unit cube [0, 1]^d from designs (the inverse of :meth:`DesignSpace.from_unit`).

        Parameters
        ----------
        x : array_like of float
            Variable values in their units, shape ``(n, d)`` (or ``(d,)``).
        """
        return (np.asarray(x, dtype=float) - self.lower) / (self.upper - self.lower)

    def design(self, x) -> dict[str, float]:
        """A design as {variable name: value in its unit}.

        Parameters
        ----------
        x : array_like of float
            One value per variable, in its unit, shape ``(d,)``.
        """
        x = np.asarray(x, dtype=float).reshape(-1)
        if x.size != len(self.variables):
            raise InputError(f"a design needs {len(self.variables)} values ({', '.join(self.names)}), got {x.size}")
        return {v.name: float(value) for v, value in zip(self.variables, x)}

    def apply(self, design: dict[str, float]) -> dict:
        """A deep copy of the baseline model data with ``design`` written in.

        Parameters
        ----------
        design : dict of str to float
            Variable name -> value in its unit; variables not given keep their baseline value.
        """
        data = copy.deepcopy(self.baseline_data)
        for v in self.variables:
            if v.name in design:
                base_file = get_path(self.baseline_data, v.path, v.name)
                set_path(data, v.path, v.file_value(design[v.name], base_file))
        return data


def design_hash(design: dict[str, float]) -> str:
    """Identity of a design: SHA-256 of its variables and exact float values (repr round-trips).

    Parameters
    ----------
    design : dict of str to float
        Design-variable name -> value (in the variable's unit).
    """
    text = json.dumps({k: repr(float(v)) for k, v in sorted(design.items())}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:24]
