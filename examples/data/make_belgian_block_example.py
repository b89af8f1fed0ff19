"""Make the bundled [SuspensionLoadsMethod]-style measurement: 3-axis wheel-centre acceleration on Belgian block.

[SuspensionLoadsMethod] measured the wheel-centre accelerations of a car on a Belgian road at 30 km/h, 400 Hz,
for 2 s, and band-passed them at 4-50 Hz because the record also holds the 0-4 Hz rigid-body
motion of the vehicle and sensor / charge-amplifier noise. We have no such record under a free
licence, so this script synthesises one, once, with a fixed seed, and the example job then
treats it exactly like a real measurement.

What is in the record (each part is a stated model, not a measurement):

* z: the wheel-hop response of a passenger-car quarter car (roadload.vehicle.QuarterCar, [Kaka]
  eq. 1-5) on a Belgian-block profile (roadload.road.belgian_block) enveloped by the tyre,
  simulated at 2 kHz; the wheel acceleration follows from the two force balances
  m_u a_wheel = F_tyre - m_s a_body.
* x: the longitudinal reaction of the block edges, F_x = F_z dz/dx of the enveloped profile, on
  a 14 Hz, 20 %-damped longitudinal wheel mode (the compliance of the arm bushings).
* y: a smaller lateral response, the left-right height difference of the two tracks acting on a
  20 Hz, 20 %-damped lateral mode.
* body motion (the part the 4 Hz high-pass must remove): 1.1 Hz heave and 2.3 Hz pitch in z,
  a 0.35 Hz speed change in x, a constant sensor offset on every axis.
* noise (the part the 50 Hz low-pass must remove): white sensor noise and a 120 Hz tone.

The truth the example's result can be checked against, the simulated wheel-centre displacement
(unfiltered, in m), is written beside it (``*_truth.csv``); band-passed like the record, it is what
the pipeline must recover.

Four corners, several laps (``examples/four_corner_laps.toml``): :func:`write_laps` writes one RPC III
file a lap, ``laps/belgian_block_lap<N>.rsp``, holding the three axes of each of the four corners
(``fl_acc_x`` ... ``rr_acc_z``, m/s^2, vehicle axes ISO 8855 on every corner), ``LAP_DURATION`` = 6 s
each (long enough that the conditioning's start and stop, about 1.3 s at each end for the 4 Hz
band-pass, leave the middle trusted; short enough for a quick example). Each (corner, lap) is the
record above made with its own seed, ``SEED + 100 * corner + lap`` (corners in the order fl, fr, rl,
rr; laps from 0). The corners and laps are independent draws of the same stated model, not a
measured car (no wheelbase delay between front and rear, no left-right correlation beyond the
model's).

Run from the repository root: ``python examples/data/make_belgian_block_example.py`` (the single
record and its truth) and ``python examples/data/make_belgian_block_example.py --laps 3`` (also the
four-corner laps).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from scipy import signal as sps

G0 = 9.80665
SPEED = 30.0 / 3.6  # m/s
RATE = 400.0  # Hz, as measured in [SuspensionLoadsMethod]
DURATION = 2.0  # s
SIM_RATE = 2000.0  # Hz, simulation rate before decimation to the measured rate
SEED = 20260000


def synthesise(seed: int = SEED, duration: float = DURATION) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return (time, acceleration (n, 3) in m/s^2, true displacement (n, 3) in m) of ``duration`` s."""
    from roadload import road, vehicle
    from roadload.signals import Signal

    rng = np.random.default_rng(seed)
    lead_in = 1.0  # s of road before the record starts, so the record holds no start-up transient
    length = SPEED * (duration + lead_in) + 1.0
    profile = road.belgian_block(length, 0.005, seed=seed, two_tracks=True)
    profile = road.envelope(profile, 0.12)
    z_left = np.asarray(profile.z_left if hasattr(profile, "z_left") else profile.z[:, 0])
    z_right = np.asarray(profile.z_right if hasattr(profile, "z_right") else profile.z[:, 1])
    x = np.asarray(profile.x)

    n_sim = int(round((duration + lead_in) * SIM_RATE))
    t_sim = np.arange(n_sim) / SIM_RATE
    road_left = np.interp(SPEED * t_sim, x, z_left)
    road_right = np.interp(SPEED * t_sim, x, z_right)
    slope = np.gradient(road_left, SPEED * t_sim)

    corner = vehicle.QuarterCar(sprung_mass=350.0, unsprung_mass=40.0, spring_stiffness=25000.0,
                                damping=1800.0, tyre_stiffness=200000.0)
    response = corner.simulate(Signal(road_left, SIM_RATE, ("road_z",), ("m",)))
    a_z = (response["tyre_force"] - corner.sprung_mass * response["body_acceleration"]) / corner.unsprung_mass
    static_load = (corner.sprung_mass + corner.unsprung_mass) * G0
    wheel_z = response["wheel_z"]

    f_x = (static_load + response["tyre_force"]) * slope
    a_x = _mode_response(f_x / corner.unsprung_mass, 14.0, 0.2, SIM_RATE)
    f_y = 0.3 * corner.tyre_stiffness * (road_left - road_right)
    a_y = _mode_response(f_y / corner.unsprung_mass, 20.0, 0.2, SIM_RATE) * 0.3

    # the record: decimate the simulation to the measured rate with an anti-alias filter
    start = int(lead_in * SIM_RATE)
    step = int(SIM_RATE / RATE)
    accel = np.column_stack([a_x, a_y, a_z])
    accel = sps.decimate(accel, step, ftype="fir", axis=0, zero_phase=True)[start // step:]
    n = int(duration * RATE)
    accel = accel[:n]
    t = np.arange(n) / RATE

    body = np.zeros_like(accel)
    body[:, 2] = 0.8 * np.sin(2 * np.pi * 1.1 * t + 0.3) + 0.4 * np.sin(2 * np.pi * 2.3 * t + 1.1)
    body[:, 0] = 0.3 * np.sin(2 * np.pi * 0.35 * t)
    offset = np.array([0.02, -0.015, 0.03]) * G0
    noise = rng.normal(0.0, 0.25, size=accel.shape) + 0.5 * np.sin(2 * np.pi * 120.0 * t)[:, None]
    measured = accel + body + offset + noise

    # truth: the simulated wheel-centre displacement (x, y: the exact periodic double integral of
    # the simulated accelerations; z: the quarter car's wheel state), unfiltered
    disp_sim = np.column_stack([_double_integral(a_x, SIM_RATE), _double_integral(a_y, SIM_RATE), wheel_z])
    truth = disp_sim[start::step][:n]
    return t, measured, truth


def _mode_response(force_per_mass: np.ndarray, f_n: float, zeta: float, rate: float) -> np.ndarray:
    """Absolute acceleration of a 1-DOF mode driven by a force (per unit mass): exact ZOH discretisation."""
    w = 2 * np.pi * f_n
    system = sps.StateSpace([[0, 1], [-w * w, -2 * zeta * w]], [[0], [1]], [[-w * w, -2 * zeta * w]], [[1]])
    discrete = system.to_discrete(1.0 / rate)
    _, y, _ = sps.dlsim(discrete, force_per_mass)
    return y[:, 0]


def _double_integral(acc: np.ndarray, rate: float) -> np.ndarray:
    spectrum = np.fft.rfft(acc)
    w = 2 * np.pi * np.fft.rfftfreq(acc.size, 1.0 / rate)
    w[0] = np.inf
    return np.fft.irfft(-spectrum / w**2, acc.size)


#: the corners of the lap files, in seed order, and their channel prefixes
CORNERS = (("front_left", "fl"), ("front_right", "fr"), ("rear_left", "rl"), ("rear_right", "rr"))


def lap_seed(corner: int, lap: int) -> int:
    """The seed of one corner's record on one lap (corner 0..3 in the order of :data:`CORNERS`, lap from 0)."""
    return SEED + 100 * corner + lap


#: duration of each lap file of the four-corner example, s
LAP_DURATION = 6.0


def write_laps(folder: Path, laps: int = 3, duration: float = LAP_DURATION) -> list[Path]:
    """Write ``laps`` RPC III files ``belgian_block_lap<N>.rsp`` (N from 1), each the four corners' 3-axis records."""
    from roadload import signals
    from roadload.signals import Signal

    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for lap in range(laps):
        columns, names = [], []
        for corner, (_, prefix) in enumerate(CORNERS):
            _, measured, _ = synthesise(seed=lap_seed(corner, lap), duration=duration)
            columns.append(measured)
            names += [f"{prefix}_acc_{axis}" for axis in "xyz"]
        path = folder / f"belgian_block_lap{lap + 1}.rsp"
        signals.write(path, Signal(np.hstack(columns), RATE, tuple(names), ("m/s^2",) * len(names)))
        paths.append(path)
    return paths


def write(folder: Path, duration: float = DURATION) -> list[Path]:
    """Write the record as CSV (in g, as an accelerometer logger would) and as RPC III, and the truth."""
    from roadload import signals
    from roadload.signals import Signal

    t, measured, truth = synthesise(duration=duration)
    folder.mkdir(parents=True, exist_ok=True)
    csv = folder / "belgian_block_wheel_center.csv"
    header = "time [s],acc_x [g],acc_y [g],acc_z [g]"
    np.savetxt(csv, np.column_stack([t, measured / G0]), delimiter=",", header=header, comments="", fmt="%.8g")
    rsp = folder / "belgian_block_wheel_center.rsp"
    signals.write(rsp, Signal(measured, RATE, ("acc_x", "acc_y", "acc_z"), ("m/s^2",) * 3))
    truth_csv = folder / "belgian_block_wheel_center_truth.csv"
    np.savetxt(truth_csv, np.column_stack([t, truth]), delimiter=",",
               header="time [s],wheel_center_x [m],wheel_center_y [m],wheel_center_z [m]", comments="", fmt="%.8g")
    return [csv, rsp, truth_csv]


if __name__ == "__main__":
    root = Path(__file__).resolve().parents[2]
    sys.path.insert(0, str(root / "src"))
    here = Path(__file__).resolve().parent
    written = write(here)
    if "--laps" in sys.argv:
        written += write_laps(here / "laps", laps=int(sys.argv[sys.argv.index("--laps") + 1]))
    for path in written:
        print(path)
