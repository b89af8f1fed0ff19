"""roadload.suspension: suspension templates from data, K&C curves, static loads, W = J^T R.

* ``load(path)`` reads a model file (TOML); ``build(susp)``
  gives the mbs model of a corner (templates: double wishbone,
  MacPherson, five-link); ``build_into(model, susp, side, prefix, chassis)`` adds the same
  template to a vehicle's model (names ``<prefix>.<name>``, its ground a chassis body);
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

from roadload._lazy import lazy_exports

#: where each public name lives, imported on first use: checking a job's element names against its model
#: file (the model file and the template) does not pay for scipy's K&C and statics machinery
_HOME = {
    "hardpoints_table": "_adams", "read_adams_hardpoints": "_adams",
    "compliance": "_compliance",
    "COLUMNS": "_kinematics", "kinematics": "_kinematics",
    **dict.fromkeys(("PoorConditioningWarning", "estimate_wheel_loads", "kinetostatic_jacobian"), "_kinetostatics"),
    **dict.fromkeys(("StaticLoads", "design_load_cases", "design_loads", "static_load_history", "static_loads"),
                    "_loads"),
    **dict.fromkeys(("HARDPOINT_NAMES", "Suspension", "from_dict", "load"), "_model_file"),
    "roll_kinematics": "_roll",
    "gravity_wrench": "_member_forces", "member_forces": "_member_forces",
    "LoadHistories": "_simulate", "simulate": "_simulate",
    "Corner": "_templates", "build": "_templates", "build_into": "_templates", "spindle_axis": "_templates",
}

__all__ = [
    "COLUMNS", "HARDPOINT_NAMES", "Corner", "LoadHistories", "PoorConditioningWarning", "StaticLoads", "Suspension",
    "build", "build_into", "compliance",
    "design_load_cases", "design_loads", "estimate_wheel_loads", "from_dict", "gravity_wrench", "hardpoints_table",
    "kinematics", "kinetostatic_jacobian", "load", "member_forces", "read_adams_hardpoints", "roll_kinematics",
    "simulate",
    "spindle_axis", "static_load_history", "static_loads",
]


__getattr__, __dir__ = lazy_exports(__name__, _HOME, __all__, globals())
