"""Lumped vehicle models: the quarter car of [Kaka] (linear and non-linear) and its test rig; the
half and full car, the articulated single-track model and the gas spring of [Rehnberg2008]."""

from roadload.vehicle._articulated import ArticulatedVehicle, CriticalSpeeds, StabilityScan
from roadload.vehicle._full_car import FullCar
from roadload.vehicle._gas_spring import GasSpring, gas_spring_force, gas_spring_stiffness
from roadload.vehicle._half_car import BodyModes, HalfCar, dynamic_index
from roadload.vehicle._half_car_sim import road_under_wheels, simulate_half_car
from roadload.vehicle._linear_system import Modes, StateSpace
from roadload.vehicle._olley import OlleyRule, olley_check
from roadload.vehicle.quarter_car import (
    GRAVITY,
    Mode,
    NonlinearQuarterCar,
    QuarterCar,
    approximate_damping_ratios,
    approximate_frequencies,
    body_force_response,
    damping_share,
    rig_actuator_force,
    rig_body_velocity,
    rig_deflection,
    rig_simulate,
    rig_step_response,
    undamped_frequencies,
)

__all__ = [
    "ArticulatedVehicle",
    "BodyModes",
    "CriticalSpeeds",
    "FullCar",
    "GasSpring",
    "HalfCar",
    "Modes",
    "OlleyRule",
    "StabilityScan",
    "StateSpace",
    "dynamic_index",
    "gas_spring_force",
    "gas_spring_stiffness",
    "olley_check",
    "road_under_wheels",
    "simulate_half_car",
    "GRAVITY",
    "Mode",
    "NonlinearQuarterCar",
    "QuarterCar",
    "approximate_damping_ratios",
    "approximate_frequencies",
    "body_force_response",
    "damping_share",
    "rig_actuator_force",
    "rig_body_velocity",
    "rig_deflection",
    "rig_simulate",
    "rig_step_response",
    "undamped_frequencies",
]
