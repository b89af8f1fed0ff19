"""roadload.car: the full multibody car assembled from four suspension corners.

* ``load_vehicle(path)`` reads a vehicle file (TOML: ``[vehicle]`` wheelbase, tracks, CG; ``[chassis]``;
  ``[corners.front|rear]`` corner model files; ``[anti_roll_bar.front|rear]``; ``[tyres]`` .tir files;
  ``[wheels]``; ``[points]``) into a :class:`VehicleSpec`;
* ``build_vehicle(spec)`` assembles the :class:`Vehicle`: its chassis, the four corners' templates
  (``<corner>.<name>``), the shared steering rack with the driver ``steer``, a wheel per corner on a
  revolute to its upright, the anti-roll bars (bar arms, torsion spring, drop links).
"""

from roadload.car._assembly import CORNERS, Vehicle, build_vehicle
from roadload.car._statics import (
    VehicleStatics,
    static_equilibrium,
    static_solution,
    static_system,
    wheel_loads,
)
from roadload.car._vehicle_file import AntiRollBarSpec, VehicleSpec, load_vehicle, vehicle_from_dict

__all__ = ["AntiRollBarSpec", "CORNERS", "Vehicle", "VehicleSpec", "VehicleStatics", "build_vehicle",
           "load_vehicle", "static_equilibrium", "static_solution", "static_system", "vehicle_from_dict",
           "wheel_loads"]
