"""roadload.suspension: suspension templates from data, K&C curves, static loads, W = J^T R.

* ``load(path)`` reads a model file (TOML); ``build(susp)``
  gives the mbs model of a corner (templates: double wishbone,
  MacPherson, five-link);
* ``kinematics(susp, travel, rack)``: K&C curves;
  ``roll_kinematics(susp, roll_angle)``: opposite travel;
  ``compliance(susp, wheel_load, travel)``: compliance steer/camber on bushings;
* ``static_loads``, ``static_load_history``, ``design_load_cases``, ``design_loads``: reactions
  for a wheel load or a measured wheel-load history;
* ``kinetostatic_jacobian``, ``estimate_wheel_loads``: [Kluziewicz2015]'s W = J^T R;
  ``member_forces`` (R from a static solution), ``gravity_wrench`` (the weights' share of J^T R);
* ``read_adams_hardpoints``: the [HARDPOINT] table of an Adams/Car subsystem file.
* ``simulate(susp, drive)``: load histories of every element for a wheel-centre motion or a
  road.
"""

from roadload.suspension._adams import hardpoints_table, read_adams_hardpoints
from roadload.suspension._compliance import compliance
from roadload.suspension._kinematics import COLUMNS, kinematics
from roadload.suspension._kinetostatics import (
    PoorConditioningWarning,
    estimate_wheel_loads,
    kinetostatic_jacobian,
)
from roadload.suspension._loads import (
    StaticLoads,
    design_load_cases,
    design_loads,
    static_load_history,
    static_loads,
)
from roadload.suspension._member_forces import gravity_wrench, member_forces
from roadload.suspension._model_file import HARDPOINT_NAMES, Suspension, from_dict, load
from roadload.suspension._roll import roll_kinematics
from roadload.suspension._simulate import LoadHistories, simulate
from roadload.suspension._templates import Corner, build, spindle_axis

__all__ = [
    "COLUMNS", "HARDPOINT_NAMES", "Corner", "LoadHistories", "PoorConditioningWarning", "StaticLoads", "Suspension",
    "build", "compliance",
    "design_load_cases", "design_loads", "estimate_wheel_loads", "from_dict", "gravity_wrench", "hardpoints_table",
    "kinematics", "kinetostatic_jacobian", "load", "member_forces", "read_adams_hardpoints", "roll_kinematics",
    "simulate",
    "spindle_axis", "static_load_history", "static_loads",
]
