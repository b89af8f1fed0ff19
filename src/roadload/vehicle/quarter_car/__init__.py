"""roadload.vehicle.quarter_car: the quarter car (linear and non-linear) and its test rig.

:class:`QuarterCar` (frequency responses, modes, simulation over a road or a rig input),
:class:`NonlinearQuarterCar` (progressive spring, bump stop, tyre lift-off), their modes and the
rig functions (``rig_*``: the car on a shaker or a force actuator).
"""

from roadload.vehicle.quarter_car._model import GRAVITY, OUTPUT_UNITS, OUTPUTS, RESPONSES, STATES, QuarterCar
from roadload.vehicle.quarter_car._modes import (
    Mode,
    approximate_damping_ratios,
    approximate_frequencies,
    undamped_frequencies,
)
from roadload.vehicle.quarter_car._nonlinear import NonlinearQuarterCar
from roadload.vehicle.quarter_car._rig import (
    body_force_response,
    damping_share,
    rig_actuator_force,
    rig_body_velocity,
    rig_deflection,
    rig_simulate,
    rig_step_response,
)

__all__ = [
    "GRAVITY", "OUTPUTS", "OUTPUT_UNITS", "RESPONSES", "STATES", "Mode", "NonlinearQuarterCar", "QuarterCar",
    "approximate_damping_ratios", "approximate_frequencies", "body_force_response", "damping_share",
    "rig_actuator_force", "rig_body_velocity", "rig_deflection", "rig_simulate", "rig_step_response",
    "undamped_frequencies",
]
