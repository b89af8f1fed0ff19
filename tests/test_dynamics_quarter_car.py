"""The corner on a road through its tyre against the equivalent linear quarter car (Kaka).

Equivalent quarter car (roadload.vehicle.QuarterCar, [Kaka] eq. 1-5) from independent paths:
wheel rate d(wheel_load_z)/d(travel) of the K&C table (virtual work, suspension.kinematics),
damping c x (damper motion ratio)^2 from the same table, unsprung mass the kinetic energy of
the corner per unit wheel-centre velocity (mbs.solve_velocity: arms, upright, their rotations),
the tyre's stiffness, and a sprung mass of 1e6 kg for the fixed chassis.

At 1-4 Hz (below wheel hop, ~11 Hz) and 2 mm road amplitude the steady tyre-force amplitude and
phase agree within 2 % and 0.02 rad: the corner is non-linear only through its geometry (the
motion ratio changes by < 0.5 % over +-2 mm) and the integrator's period error at 4 Hz, 1 kHz is
(omega h)^2/12 ~ 5e-5.
"""

from dataclasses import replace

import numpy as np
import pytest

from roadload import mbs, suspension, vehicle
from roadload.signals import Signal
from roadload.suspension._simulate import simulate

TYRE_K = 2.0e5


@pytest.fixture(scope="module")
def corner_run():
    susp = replace(suspension.load("examples/models/front_double_wishbone.toml"), bushings={})  # rigid pivots
    rate, duration, amp = 1000.0, 6.0, 0.002
    t = np.arange(int(rate * duration) + 1) / rate
    out = {}
    for f in (1.0, 4.0):
        z = amp * (1.0 - np.cos(2 * np.pi * f * t))
        road = Signal.from_channels({"road_z": z}, rate, units={"road_z": "m"})
        out[f] = simulate(susp, road, tyre=(TYRE_K, 0.0), keep_states=True, outputs=["tyre"])
    return susp, t, amp, out


def _fit(t, y, f):
    basis = np.column_stack([np.cos(2 * np.pi * f * t), np.sin(2 * np.pi * f * t), np.ones_like(t)])
    a, b, _ = np.linalg.lstsq(basis, y, rcond=None)[0]
    return a - 1j * b  # y ~ Re(X e^{i w t})


def test_tyre_force_response_matches_the_equivalent_quarter_car(corner_run):
    susp, t, amp, out = corner_run
    first = next(iter(out.values()))
    res = first.result
    cm = res.system.model
    state = res.state(0)
    corner = suspension.build(susp)
    travel = corner.wheel_center(state)[2] - corner.hardpoints["wheel_center"][2]
    table = suspension.kinematics(corner, np.array([travel - 1e-3, travel, travel + 1e-3]))
    wheel_rate = float(table["wheel_rate"].iloc[1])
    damper_ratio = float(table["damper_motion_ratio"].iloc[1])
    vel = mbs.solve_velocity(corner.compiled, state, [1.0, 0.0])
    mass = 0.0
    for b in range(cm.nb):
        rot = cm.rotation(state, cm.body_names[b])
        mass += cm.masses[b] * vel[b, 0:3] @ vel[b, 0:3] + vel[b, 3:6] @ rot @ cm.inertias[b] @ rot.T @ vel[b, 3:6]
    qc = vehicle.QuarterCar(sprung_mass=1e6, unsprung_mass=mass, spring_stiffness=wheel_rate,
                            damping=susp.damping * damper_ratio**2, tyre_stiffness=TYRE_K)
    assert 38.0 < mass < 45.0 and 2.0e4 < wheel_rate < 4.0e4  # the corner's own figures
    for f, hist in out.items():
        late = t > 3.0  # the wheel-hop transient (damping ratio ~0.2 at 11 Hz) has died out
        force = hist["tyre"]["axial"]
        got = _fit(t[late], force[late], f)
        # the road is amp (1 - cos): its oscillating part is -amp cos(w t), i.e. phasor -amp
        expected = qc.frequency_response([f])["tyre_force"][0] * (-amp)
        assert abs(got) == pytest.approx(abs(expected), rel=0.02), f
        assert abs(np.angle(got / expected)) < 0.02, f
