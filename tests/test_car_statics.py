"""The multibody car at rest on a flat road (roadload.car.static_solution).

Outside references: the conservation law of vertical equilibrium (the four tyre loads carry the
whole car's weight, m g, with the model's own masses summed independently of the solver) and the lever
rule of the CG (the front axle carries m g (l - a) / l with a the CG's distance behind the front axle,
from the vehicle file): Newton's laws for the rigid car, to 1e-6 and 0.1 %. The tolerances: the
Newton solution converges to 1e-10 of the largest force, so 1e-6 is met with room; the axle split
also moves with the CG's fore-aft shift as the car settles and pitches (the chassis' CG at 0.59 m
height moves 0.55 m x pitch), a few tenths of a millimetre here, 1e-4 of the split.
"""

from pathlib import Path

import numpy as np
import pytest

from roadload import car

VEHICLE = Path(__file__).resolve().parents[1] / "examples" / "models" / "vehicle_saloon.toml"
G = 9.81


@pytest.fixture(scope="module")
def vehicle():
    return car.build_vehicle(car.load_vehicle(VEHICLE))


@pytest.fixture(scope="module")
def statics(vehicle):
    return car.static_solution(vehicle)


def test_wheel_loads_carry_the_weight(vehicle, statics):
    weight = G * sum(b.mass for b in vehicle.model.bodies.values())
    assert sum(statics.wheel_loads.values()) == pytest.approx(weight, rel=1e-6)


def test_axle_split_is_the_cg_lever_rule(vehicle, statics):
    spec = vehicle.spec
    axles = statics.axle_loads()
    front_share = axles["front"] / (axles["front"] + axles["rear"])
    assert front_share == pytest.approx((spec.wheelbase - spec.cg_to_front) / spec.wheelbase, rel=1e-3)
    # left and right alike (the car is symmetric)
    assert statics.wheel_loads["fl"] == pytest.approx(statics.wheel_loads["fr"], rel=1e-9)
    assert statics.wheel_loads["rl"] == pytest.approx(statics.wheel_loads["rr"], rel=1e-9)


def test_horizontal_carcass_forces_balance(statics):
    """The carcass springs hold the settled car's track change, left against right: no net force."""
    total = sum(statics.horizontal_loads.values())
    assert np.abs(total) == pytest.approx([0.0, 0.0], abs=1e-6)


def test_static_equilibrium_is_the_state(vehicle, statics):
    state = car.static_equilibrium(vehicle)
    assert state.r == pytest.approx(statics.state.r, abs=1e-12)
