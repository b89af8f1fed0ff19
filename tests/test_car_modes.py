"""Vertical ride modes of the multibody car against the lumped seven-freedom full car.

Outside reference: :class:`roadload.vehicle.FullCar` (the textbook seven-DOF ride model, Rehnberg2008
section 4.1), an independent second method built from the same data: sprung mass and inertias, the
unsprung masses, the wheel rates of the corner's spring and motion ratio (``wheel_rate`` of
:func:`roadload.suspension.kinematics`), the .tir's tyre rate, the anti-roll bars' wheel-rate
equivalents. Tolerance 2 %: what the lumped car leaves out (the roll mode's tyre loads moving sideways
with the wheels as the body rolls, a destabilising moment of about 3 % of the roll stiffness; the arms'
inner ends moving with the body) is worth about 1.5 % in roll and under 1 % elsewhere (module docstring
of roadload.car._modes).
"""

from pathlib import Path

import pytest

from roadload import car
from roadload.car import _modes

VEHICLE = Path(__file__).resolve().parents[1] / "examples" / "models" / "vehicle_saloon.toml"


@pytest.fixture(scope="module")
def comparison():
    return car.vertical_modes(car.build_vehicle(car.load_vehicle(VEHICLE)))


@pytest.mark.parametrize("mode", _modes.MODE_NAMES)
def test_mode_within_two_percent_of_the_full_car(comparison, mode):
    assert comparison.multibody[mode] == pytest.approx(comparison.full_car[mode], rel=0.02)
    assert comparison.mac[mode] > 0.99  # the same shape, so the pairing is the mode's own


def test_the_modes_are_those_of_a_saloon(comparison):
    """Sanity of the data, not of the method: body modes near 1-2.5 Hz, wheel hop near 15 Hz."""
    assert 1.0 < comparison.multibody["bounce"] < comparison.multibody["pitch"] < comparison.multibody["roll"] < 3.0
    assert 10.0 < comparison.multibody["front_hop"] < 20.0


def test_rates_come_from_the_corner_kinematics(comparison):
    """The lumped car's wheel rate is the kinematics' own; the spring's rate times the motion ratio
    squared is its first-order part (virtual work), within the preload's motion-ratio term."""
    from roadload import suspension
    susp = suspension.load(VEHICLE.parent / "front_double_wishbone.toml")
    s = comparison.rates["front_static_travel"]
    table = suspension.kinematics(susp, [s])
    first_order = susp.spring_stiffness * float(table["spring_motion_ratio"].iloc[0]) ** 2
    assert comparison.lumped.front_stiffness == pytest.approx(first_order, rel=0.1)


def test_macpherson_front_within_two_percent_too():
    """The comparison is not one car's: with the MacPherson front every mode stays within 2 %."""
    from roadload._io import read_toml
    raw = read_toml(VEHICLE, "vehicle file")
    raw["corners"]["front"] = {"model": "front_macpherson.toml"}
    strut = car.vertical_modes(car.build_vehicle(car.vehicle_from_dict(raw, where="macpherson", base=VEHICLE.parent)))
    for mode in _modes.MODE_NAMES:
        assert strut.multibody[mode] == pytest.approx(strut.full_car[mode], rel=0.02), mode
