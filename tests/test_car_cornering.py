"""Steady cornering at 0.7 g: lateral load transfer per axle of the multibody car against the hand
calculation of Milliken & Milliken (MillikenMilliken1995, ch. 18: geometric, elastic and unsprung parts
from the roll-centre heights of roadload.suspension.kinematics and the axles' roll stiffnesses), with
its two first-order terms (module docstring of roadload.car._cornering).

Outside references: that hand calculation, an independent second method (a few lines of statics over
numbers the suspension's kinematics give) within 2 % per axle; and the moment balance of the whole car
(the conservation law the textbook's three parts rest on: the total load transfer times the track is
the inertial load's moment about the road, m a_y h, plus the weights' sideways shifts), which the
textbook parts alone meet to within the two terms' size, a few per cent.
"""

from pathlib import Path

import pytest

from roadload import car

VEHICLE = Path(__file__).resolve().parents[1] / "examples" / "models" / "vehicle_saloon.toml"
G = 9.81


@pytest.fixture(scope="module")
def vehicle():
    return car.build_vehicle(car.load_vehicle(VEHICLE))


@pytest.fixture(scope="module")
def transfer(vehicle):
    return car.lateral_load_transfer(vehicle, 0.7 * G)


@pytest.mark.parametrize("axle", ["front", "rear"])
def test_load_transfer_per_axle_within_two_percent(transfer, axle):
    assert transfer.multibody[axle] == pytest.approx(transfer.hand[axle], rel=0.02)


def test_the_outer_wheels_gain_and_the_weight_is_kept(vehicle, transfer):
    loads = transfer.statics.wheel_loads
    assert loads["fr"] > loads["fl"] and loads["rr"] > loads["rl"]  # a left turn loads the right wheels
    weight = G * vehicle.total_mass
    assert sum(loads.values()) == pytest.approx(weight, rel=1e-6)
    # the lateral inertial load is reacted at the contact patches, by the tyres
    lateral = sum(f[1] for f in transfer.statics.horizontal_loads.values())
    assert lateral == pytest.approx(vehicle.total_mass * 0.7 * G, rel=1e-6)


def test_textbook_parts_and_the_two_terms(transfer):
    """The three textbook parts alone stay within a few per cent (what the two first-order terms are worth)."""
    for axle in ("front", "rear"):
        assert transfer.textbook[axle] == pytest.approx(transfer.multibody[axle], rel=0.05)
        assert transfer.parts[f"{axle}_wheel_lean"] < 0 < transfer.parts[f"{axle}_elastic"]


def test_right_turn_mirrors_the_left(vehicle, transfer):
    right = car.lateral_load_transfer(vehicle, -0.7 * G)
    for axle in ("front", "rear"):
        assert right.multibody[axle] == pytest.approx(transfer.multibody[axle], rel=1e-6)
