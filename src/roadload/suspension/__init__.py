"""roadload.suspension: suspension templates from data, K&C curves, static loads, W = J^T R.

* ``load(path)`` reads a model file (TOML, :mod:`roadload.suspension.model_file`); ``build(susp)``
  gives the mbs model of a corner (:mod:`roadload.suspension.templates`: double wishbone,
  MacPherson, five-link);
* ``kinematics(susp, travel, rack)``: K&C curves (:mod:`roadload.suspension.kinematics`);
  ``roll_kinematics(susp, roll_angle)``: opposite travel (:mod:`roadload.suspension.roll`);
  ``compliance(susp, wheel_load, travel)``: compliance steer/camber on bushings;
* ``static_loads``, ``static_load_history``, ``design_load_cases``, ``design_loads``: reactions
  for a wheel load or a measured wheel-load history
  (:mod:`roadload.suspension.loads`);
* ``kinetostatic_jacobian``, ``estimate_wheel_loads``: [Kluziewicz2015]'s W = J^T R
  (:mod:`roadload.suspension.kinetostatics`);
* ``read_adams_hardpoints``: the [HARDPOINT] table of an Adams/Car subsystem file.
* ``simulate(susp, drive)``: load histories of every element for a wheel-centre motion or a
  road (:mod:`roadload.suspension.simulate`).
"""

from roadload.suspension.adams import hardpoints_table, read_adams_hardpoints
from roadload.suspension.compliance import compliance
from roadload.suspension.kinematics import COLUMNS, kinematics
from roadload.suspension.kinetostatics import (
    PoorConditioningWarning,
    estimate_wheel_loads,
    kinetostatic_jacobian,
)
from roadload.suspension.loads import (
    StaticLoads,
    design_load_cases,
    design_loads,
    static_load_history,
    static_loads,
)
from roadload.suspension.model_file import HARDPOINT_NAMES, Suspension, from_dict, load
from roadload.suspension.roll import roll_kinematics
from roadload.suspension.simulate import LoadHistories, simulate
from roadload.suspension.templates import Corner, build, spindle_axis

__all__ = [
    "COLUMNS", "HARDPOINT_NAMES", "Corner", "LoadHistories", "PoorConditioningWarning", "StaticLoads", "Suspension",
    "build", "compliance",
    "design_load_cases", "design_loads", "estimate_wheel_loads", "from_dict", "hardpoints_table",
    "kinematics", "kinetostatic_jacobian", "load", "read_adams_hardpoints", "roll_kinematics", "simulate",
    "spindle_axis", "static_load_history", "static_loads",
]
