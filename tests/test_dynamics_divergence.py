"""Divergence stops with the time and the element where it happened, and returns nothing.

The upper arm (about 0.22 m from pivot axis to ball joint) cannot follow the wheel centre
0.4 m up: the mechanism locks up (the arm stretches straight, the Jacobian loses rank) near
+0.2 m of travel. The run must stop there with a SolverError naming a time inside the drive and
a joint of the corner, not return a partial history.
"""

import re
from dataclasses import replace

import numpy as np
import pytest

from roadload import suspension
from roadload.errors import SolverError
from roadload.signals import Signal
from roadload.suspension._simulate import simulate


def test_lock_up_names_time_and_joint():
    susp = replace(suspension.load("examples/models/front_double_wishbone.toml"), bushings={})  # rigid pivots
    rate = 500.0
    t = np.arange(1001) / rate
    z = 0.2 * (1.0 - np.cos(np.pi * t / 2.0))
    drive = Signal.from_channels({"wheel_center_z": z}, rate, units={"wheel_center_z": "m"})
    with pytest.raises(SolverError) as info:
        simulate(susp, drive)
    text = str(info.value)
    time = float(re.search(r"t = ([0-9.]+) s", text).group(1))
    assert 0.0 < time < 2.0
    # the time is where the travel passes the arms' reach, not the start or the end
    assert 0.05 < z[int(round(time * rate))] < 0.4
    joints = ("lca_front", "lca_rear", "uca_front", "uca_rear", "lca_outer", "uca_outer", "tierod",
              "rack_housing", "travel", "rack", "upright", "lca", "uca")
    assert any(f"'{j}'" in text for j in joints), text


def test_bad_drive_is_refused_at_the_door():
    """A drive channel in the wrong unit or unknown is an InputError naming the channel."""
    from roadload.errors import InputError
    susp = replace(suspension.load("examples/models/front_double_wishbone.toml"), bushings={})  # rigid pivots
    z = np.zeros(100)
    with pytest.raises(InputError, match="wheel_center_z"):
        simulate(susp, Signal.from_channels({"wheel_center_z": z}, 100.0, units={"wheel_center_z": "N"}))
    with pytest.raises(InputError, match="wheel_centre_z"):
        simulate(susp, Signal.from_channels({"wheel_centre_z": z}, 100.0, units={"wheel_centre_z": "m"}))
    with pytest.raises(InputError, match="wheel_center_x"):
        simulate(susp, Signal.from_channels({"wheel_center_z": z, "wheel_center_x": z}, 100.0,
                                            units={"wheel_center_z": "m", "wheel_center_x": "m"}), xy="error")


def test_error_estimate_falls_with_the_step_and_error_control_stops_a_coarse_run():
    """The local error estimate h^2 |beta - 1/6| |a_{n+1} - a_n| (Zienkiewicz & Xie 1991) is
    O(h^3) on a smooth drive: halving the step divides its peak by about 8 (between 5 and 11);
    with max_error below the coarse run's peak the run stops with 'step too large' and a time."""
    susp = replace(suspension.load("examples/models/front_double_wishbone.toml"), bushings={})  # rigid pivots
    peaks = []
    for rate in (250.0, 500.0):
        t = np.arange(int(rate) + 1) / rate
        z = 0.005 * (1.0 - np.cos(2 * np.pi * 6.0 * t)) ** 2
        drive = Signal.from_channels({"wheel_center_z": z}, rate, units={"wheel_center_z": "m"})
        peaks.append(simulate(susp, drive).monitor["error_estimate"].max())
    assert 5.0 < peaks[0] / peaks[1] < 11.0
    t = np.arange(251) / 250.0
    z = 0.005 * (1.0 - np.cos(2 * np.pi * 6.0 * t)) ** 2
    drive = Signal.from_channels({"wheel_center_z": z}, 250.0, units={"wheel_center_z": "m"})
    with pytest.raises(SolverError, match=r"step too large.*|t = [0-9.]+ s.*step too large"):
        simulate(susp, drive, max_error=0.5 * peaks[0])
