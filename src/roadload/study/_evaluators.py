"""Evaluators: what a study measures on one design (a :class:`~roadload.suspension.Suspension`).

An evaluator is a small frozen (picklable) object with a ``name``, ``prepare(baseline)`` and
``__call__(susp) -> dict[str, float]``. ``prepare`` sees the baseline model once, before any
design is evaluated (it computes a target curve of the baseline, for instance) and returns the
evaluator ready to ship to the workers. New kinds register with :func:`register`. The dynamic
load evaluator ``dynamic_load`` (:mod:`roadload.study._dynamic`, [SuspensionFatigueOpt]'s dynamic jounce-bumper
load) runs ``suspension.simulate`` on every design under a prepared wheel-centre drive.

The loads of this module are quasi-static (cheap, for a first screening):

* ``bump_stop_force``: the bump-stop (jounce-bumper) force when the wheel is pushed kinematically
  to a given travel, i.e. the stop's stiffness times its compression from the suspension geometry
  (the damper-axis motion ratio sets how far the stop is squeezed). It is the peak the bumper sees
  in a quasi-static full-bump event, not a dynamic peak.
* ``peak_static_load``: the largest reaction at a named element over the [SuspensionLoadsMethod] design load
  cases (1 g brake + 1 g corner + 3 g bump; 6 g in each direction), from
  :func:`roadload.suspension.static_loads`.
* ``curve_error``: summed squared error of a K&C curve (toe vs travel = bump steer, camber, ...)
  against a target (the baseline's curve by default), in a chosen unit squared ([SuspensionFatigueOpt]'s toe
  constraint: sum of squared toe error < 30).
* ``bump_stop_life``: a wheel-travel history mapped through the quasi-static bump-stop force,
  rainflow counted and turned into damage and life by :mod:`roadload.fatigue` (SuspensionFatigueOpt, eq. 2-3,
  block repeated to failure).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from roadload import fatigue
from roadload.errors import InputError, ModelError
from roadload.mbs._forces import element_states
from roadload.signals._units import factor
from roadload.suspension import COLUMNS, Suspension, build, kinematics
from roadload.suspension._kinematics import corner_positions
from roadload.suspension._loads import design_loads

_REGISTRY: dict[str, type] = {}


@runtime_checkable
class Evaluator(Protocol):
    """What a study needs of an evaluator (a frozen dataclass; it is pickled to the workers).

    A dynamic evaluator reads, e.g. (the bundled one is :mod:`roadload.study._dynamic`)::

        @register("dynamic_peak_load")
        @dataclass(frozen=True)
        class DynamicPeakLoad:
            name: str
            element: str = "bump_stop"
            drive: tuple[float, ...] = ()     # wheel-centre z history, m (read by the study file)
            rate: float = 400.0

            def prepare(self, baseline): return self
            def __call__(self, susp):
                loads = suspension.simulate(susp, Signal(...drive...))
                return {self.name: float(np.abs(loads[self.element]["fz"]).max())}

    Study-file options are the dataclass fields; ``output_names`` says what ``__call__`` returns
    (default: ``(name,)``).
    """

    name: str

    def prepare(self, baseline: Suspension) -> Evaluator:
        """Check options against the baseline model and precompute what every design needs."""
        ...

    def __call__(self, susp: Suspension) -> dict[str, float]:
        """Outputs (floats) of one design; raise a RoadloadError when it cannot be evaluated."""
        ...


def register(kind: str):
    """Class decorator: make an evaluator class available to study files as ``kind``.

    Parameters
    ----------
    kind : str
        The name study files use for the class (``kind = ...`` of an ``[[evaluators]]`` entry).
    """
    def wrap(cls):
        _REGISTRY[kind] = cls
        cls.kind = kind
        return cls
    return wrap


def evaluator_kinds() -> tuple[str, ...]:
    return tuple(sorted(_REGISTRY))


def make_evaluator(kind: str, name: str, options: dict):
    """An evaluator of ``kind`` from study-file options (errors name the option).

    Parameters
    ----------
    kind : str
        A registered evaluator kind (:func:`register`).
    name : str
        The evaluator's name in the study (names its outputs).
    options : dict
        The evaluator's other keys from the study file, passed to its constructor.
    """
    if kind not in _REGISTRY:
        raise InputError(f"evaluator '{name}': unknown kind '{kind}'; known: {', '.join(evaluator_kinds())}")
    cls = _REGISTRY[kind]
    known = {f.name for f in dataclasses.fields(cls)} - {"name"}
    unknown = sorted(set(options) - known)
    if unknown:
        raise InputError(f"evaluator '{name}' ({kind}): unknown option(s) {', '.join(unknown)}; "
                         f"accepted: {', '.join(sorted(known - {'target_values'}))}")
    try:
        return cls(name=name, **options)
    except TypeError as exc:
        raise InputError(f"evaluator '{name}' ({kind}): {exc}") from None


def _sweep(travel_end: float, points: int = 9) -> np.ndarray:
    return np.linspace(0.0, travel_end, max(points, 2))


def bump_stop_forces(susp: Suspension, travel: np.ndarray) -> np.ndarray:
    """Quasi-static bump-stop force (compression positive, N) at each wheel travel (m).

    The travel path must start at (or near) the design position: positions are continued along it.

    Parameters
    ----------
    susp : Suspension
        The corner model; it needs a ``[bump_stop]``.
    travel : numpy.ndarray
        Wheel travels from the design position, m (bump positive), shape ``(n,)``, starting at or near 0.
    """
    corner = build(susp)
    names = [e.name for e in corner.compiled.elements]
    if "bump_stop" not in names:
        raise ModelError(f"model '{susp.name}' has no [bump_stop]: the bump-stop force is undefined")
    index = names.index("bump_stop")
    states = corner_positions(corner, travel, np.zeros_like(travel))
    zero = np.zeros((corner.compiled.nb, 6))
    return np.array([element_states(s.r, s.p, zero, corner.compiled.fint, corner.compiled.fflt)[index, 2]
                     for s in states])


@register("bump_stop_force")
@dataclass(frozen=True)
class BumpStopForce:
    """Jounce-bumper force at wheel travel ``travel`` (m, bump positive), quasi-static (see module).

    Output ``<name>`` in N.

    Parameters
    ----------
    name : str
        Name of the evaluator and of its output.
    travel : float
        Wheel travel at which the force is taken, m (bump, > 0).
    points : int
        Positions of the kinematic sweep from the design position to ``travel``.
    """

    name: str
    travel: float = 0.08
    points: int = 9

    def prepare(self, baseline: Suspension) -> BumpStopForce:
        """The evaluator checked against the baseline model (this one, or an error naming the option).

        Parameters
        ----------
        baseline : Suspension
            The baseline model of the study.
        """
        if not self.travel > 0:
            raise InputError(f"evaluator '{self.name}': travel must be > 0 m (bump), got {self.travel}")
        return self

    def __call__(self, susp: Suspension) -> dict[str, float]:
        return {self.name: float(bump_stop_forces(susp, _sweep(self.travel, self.points))[-1])}


@register("peak_static_load")
@dataclass(frozen=True)
class PeakStaticLoad:
    """Largest reaction at ``element`` over the [SuspensionLoadsMethod] design load cases (N), quasi-static.

    ``component``: ``magnitude`` (``|f|``), ``fx``/``fy``/``fz`` (absolute value) or ``axial``.

    Parameters
    ----------
    name : str
        Name of the evaluator and of its output.
    element : str
        The joint or element whose reaction is evaluated.
    component : {'magnitude', 'fx', 'fy', 'fz', 'axial'}
        Force magnitude, the absolute value of one global component, or the axial force; N.
    """

    name: str
    element: str = "lca_outer"
    component: str = "magnitude"

    def prepare(self, baseline: Suspension) -> PeakStaticLoad:
        """The evaluator checked against the baseline model (this one, or an error naming the option).

        Parameters
        ----------
        baseline : Suspension
            The baseline model of the study.
        """
        if self.component not in ("magnitude", "fx", "fy", "fz", "axial"):
            raise InputError(f"evaluator '{self.name}': component '{self.component}': accepted magnitude, "
                             "fx, fy, fz, axial")
        return self

    def __call__(self, susp: Suspension) -> dict[str, float]:
        peaks = []
        for case in design_loads(susp).values():
            if self.element not in case.forces:
                raise InputError(f"evaluator '{self.name}': no element '{self.element}'; known: "
                                 f"{', '.join(case.forces)}")
            f = np.asarray(case.forces[self.element])
            if self.component == "magnitude":
                peaks.append(float(np.linalg.norm(f[0:3])))
            elif self.component == "axial":
                peaks.append(abs(case.axial.get(self.element, np.nan)))
            else:
                peaks.append(abs(float(f["xyz".index(self.component[1])])))
        return {self.name: max(peaks)}


@register("curve_error")
@dataclass(frozen=True)
class CurveError:
    """Summed squared error of a K&C column against a target over a wheel-travel sweep.

    sum_i (c_i - c_target,i)^2 with c in ``unit`` (e.g. arcmin, deg, mm), so the output is in
    unit^2. The target is the baseline's own curve (``prepare``) unless ``target_values`` is given.
    ``travel``: [lowest, highest] wheel travel (m), ``points`` samples.

    Parameters
    ----------
    name : str
        Name of the evaluator and of its output.
    column : str
        The K&C column (:data:`roadload.suspension.COLUMNS`), e.g. ``'toe'``.
    travel : (float, float)
        Lowest and highest wheel travel of the sweep, m.
    points : int
        Samples of the sweep (>= 2).
    unit : str
        Unit in which the column is compared (e.g. ``'arcmin'``, ``'deg'``, ``'mm'``).
    target_values : tuple of float, optional
        The target curve at the ``points`` travels, in ``unit``; default the baseline's own curve.
    """

    name: str
    column: str = "toe"
    travel: tuple[float, float] = (-0.08, 0.08)
    points: int = 17
    unit: str = "arcmin"
    target_values: tuple[float, ...] | None = None

    def grid(self) -> np.ndarray:
        return np.linspace(self.travel[0], self.travel[1], self.points)

    def curve(self, susp: Suspension) -> np.ndarray:
        """The K&C column over the sweep, in ``unit``, shape ``(points,)``.

        Parameters
        ----------
        susp : Suspension
            The corner model of a design.
        """
        return kinematics(susp, self.grid())[self.column].to_numpy() / _unit_factor(self.unit, self.name)

    def prepare(self, baseline: Suspension) -> CurveError:
        """The evaluator ready for the study: checked, and with the baseline's curve as target unless one was given.

        Parameters
        ----------
        baseline : Suspension
            The baseline model of the study.
        """
        if self.column not in COLUMNS:
            raise InputError(f"evaluator '{self.name}': column '{self.column}' is not a K&C curve; "
                             f"known: {', '.join(COLUMNS)}")
        if not (len(self.travel) == 2 and self.travel[0] < self.travel[1] and self.points >= 2):
            raise InputError(f"evaluator '{self.name}': travel must be [low, high] with low < high, points >= 2")
        if self.target_values is not None:
            if len(self.target_values) != self.points:
                raise InputError(f"evaluator '{self.name}': target_values needs {self.points} values")
            return self
        return dataclasses.replace(self, travel=tuple(self.travel),
                                   target_values=tuple(self.curve(baseline).tolist()))

    def __call__(self, susp: Suspension) -> dict[str, float]:
        error = self.curve(susp) - np.asarray(self.target_values)
        return {self.name: float(error @ error)}


@register("bump_stop_life")
@dataclass(frozen=True)
class BumpStopLife:
    """Damage and life of the jounce bumper under a repeated wheel-travel block, quasi-static.

    The travel history (m, ``travel_history``, sampled at ``rate`` Hz, one block) is mapped
    through the bump-stop force vs travel of the design (a kinematic sweep, interpolated), rainflow
    counted (residue repeated: the block repeats), and damaged on a force-based S-N curve
    (``sn_slope`` k, ``sn_load`` amplitude in N at ``sn_cycles``): D_block by Palmgren-Miner
    (SuspensionFatigueOpt, eq. 2), life = a / D_block blocks with ``critical_damage`` a
    (SuspensionFatigueOpt, eq. 3, a = 0.8).
    Outputs ``<name>_damage`` (per block) and ``<name>_hours``.

    Parameters
    ----------
    name : str
        Name of the evaluator; its outputs are ``<name>_damage`` and ``<name>_hours``.
    travel_history : tuple of float
        Wheel travel of one block, m (bump positive), at least 3 samples.
    rate : float
        Sample rate of ``travel_history``, Hz (> 0).
    sn_slope : float
        Slope k of the force-based S-N line.
    sn_load : float
        Reference force amplitude of the S-N line, N.
    sn_cycles : float
        Cycles to failure at ``sn_load``.
    critical_damage : float
        Damage sum at failure a, in (0, 1] ([SuspensionFatigueOpt]: 0.8).
    points : int
        Positions of the kinematic sweep that gives the force vs travel.
    """

    name: str
    travel_history: tuple[float, ...] = ()
    rate: float = 100.0
    sn_slope: float = 5.0
    sn_load: float = 1000.0
    sn_cycles: float = 1e6
    critical_damage: float = 0.8
    points: int = 25

    def output_names(self) -> tuple[str, str]:
        return (f"{self.name}_damage", f"{self.name}_hours")

    def prepare(self, baseline: Suspension) -> BumpStopLife:
        """The evaluator checked (travel history, rate, critical damage); an error names the option.

        Parameters
        ----------
        baseline : Suspension
            The baseline model of the study.
        """
        history = np.asarray(self.travel_history, dtype=float)
        if history.size < 3 or not np.all(np.isfinite(history)):
            raise InputError(f"evaluator '{self.name}': travel_history needs >= 3 finite samples (m)")
        if not (self.rate > 0 and 0 < self.critical_damage <= 1):
            raise InputError(f"evaluator '{self.name}': rate must be > 0 Hz and critical_damage in (0, 1]")
        return self

    def __call__(self, susp: Suspension) -> dict[str, float]:
        history = np.asarray(self.travel_history)
        top = max(float(history.max()), 1e-3)
        grid = np.linspace(0.0, top, self.points)
        force = np.interp(history, grid, bump_stop_forces(susp, grid))  # zero below design: no contact there
        curve = fatigue.SNCurve(k=self.sn_slope, sd=self.sn_load, nd=self.sn_cycles, k2=self.sn_slope,
                                name=f"{self.name} S-N (force)")
        cycles = fatigue.rainflow(force, residue="repeat")
        result = fatigue.life(cycles, curve, block_duration=history.size / self.rate,
                              rule=fatigue.PalmgrenMiner(critical=self.critical_damage))
        return {f"{self.name}_damage": result.damage_per_block, f"{self.name}_hours": result.hours}


_LOCAL_UNITS = {"arcmin": np.pi / 180.0 / 60.0}  # not (yet) in roadload.signals._units


def _unit_factor(unit: str, name: str) -> float:
    if unit in _LOCAL_UNITS:
        return _LOCAL_UNITS[unit]
    try:
        return factor(unit)
    except InputError as exc:
        raise InputError(f"evaluator '{name}': unit '{unit}': {exc}") from None


def output_names(evaluator) -> tuple[str, ...]:
    """Names an evaluator's call returns: its ``output_names()`` when it has one, else ``(name,)``."""
    if hasattr(evaluator, "output_names"):
        return tuple(evaluator.output_names())
    return (evaluator.name,)


# the dynamic evaluator registers itself on import (it needs ``register`` from this module)
from roadload.study import _dynamic  # noqa: E402,F401
