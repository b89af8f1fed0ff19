"""Make the bundled instrumented-strut record of user story 3 ([Kluziewicz2015]'s test).

[Kluziewicz2015] put force sensors in the two wishbone rods, the steering rod and the top mount
(three components) of a MacPherson strut, calibrated each against a reference load cell, and
turned the six internal forces into the wheel load W = J^T R at the measured travel and rack. We
have no such record under a free licence, so this script synthesises one, once, with a fixed
seed, from the bundled corner examples/models/front_macpherson.toml; the example job
examples/macpherson_wheel_loads.toml then treats it as a measurement.

What is in the record (each part a stated model, not a measurement):

* the truth, a wheel load at the wheel centre, 4 s at 100 Hz: the static corner load (3350 N)
  plus a random vertical load (band-limited 0.5-8 Hz, 900 N r.m.s.), a braking pulse of
  0.6 g from 1.0 to 2.2 s (Fx < 0) and a left-hand bend, 0.5 g, from 2.0 to 3.6 s (Fy > 0,
  towards the turn's centre), the brake force acting at the contact patch (so My = -r Fx at the
  wheel centre, the brake torque reacted in the upright);
* the suspension travel s = (Fz - Fz0) / 25 kN/m (the corner's wheel rate; clipped to +-70 mm)
  and the rack p following the bend (up to 12 mm);
* the member forces R: the corner's own static solution of that wheel load at (s, p) WITH the
  weights of its bodies (:func:`roadload.suspension.static_loads`, ``gravity=True``), read the way
  the members measure them (:func:`roadload.suspension.member_forces`);
* the sensors: each channel is a piezoelectric sensor with a charge amplifier, output
  ``u = sensitivity * R + offset + noise`` in V (noise 0.2 mV r.m.s.); the sensitivity and offset
  of each come from a simulated press calibration against a reference load cell (11 steps of
  0-8 kN, :func:`roadload.signals.calibrate`), printed here as the job's ``[source.calibration]``.

Outputs beside this script: ``macpherson_member_forces.csv`` (the six sensor channels in V,
travel and rack in mm) and ``macpherson_member_forces_truth.csv`` (the wheel load, N and N m).

Run from the repository root: ``python examples/data/make_macpherson_member_forces.py``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from scipy import signal as sps

RATE = 100.0  # Hz
DURATION = 4.0  # s
SEED = 20260319
G0 = 9.80665
MEMBERS = ("lca_front", "lca_rear", "tierod", "top_mount_x", "top_mount_y", "top_mount_z")
#: sensor sensitivities (V/N) and offsets (V) of the instrumented strut before calibration
SENSITIVITY = {"lca_front": 2.1e-4, "lca_rear": 1.9e-4, "tierod": 5.0e-4, "top_mount_x": 1.0e-4,
               "top_mount_y": 1.05e-4, "top_mount_z": 0.95e-4}
OFFSET = {"lca_front": 0.012, "lca_rear": -0.008, "tierod": 0.004, "top_mount_x": -0.015, "top_mount_y": 0.006,
          "top_mount_z": 0.020}
NOISE_V = 2e-4


def wheel_load_history(susp, seed: int = SEED, rate: float = RATE, duration: float = DURATION):
    """(time, W (n, 6) in N and N m at the wheel centre, travel (n,) m, rack (n,) m)."""
    rng = np.random.default_rng(seed)
    n = int(round(duration * rate))
    t = np.arange(n) / rate
    b, a = sps.butter(2, [0.5, 8.0], btype="bandpass", fs=rate)
    dyn = sps.filtfilt(b, a, rng.standard_normal(n + 200))[100:-100]
    fz0 = susp.corner_load
    fz = fz0 + 900.0 * dyn / dyn.std()

    def window(start, end, ramp=0.25):
        return np.clip(np.minimum(t - start, end - t) / ramp, 0.0, 1.0)

    brake, bend = window(1.0, 2.2), window(2.0, 3.6)
    fx = -0.6 * fz * brake
    fy = 0.5 * fz * bend  # left-hand bend: the cornering force points to the turn's centre, +y
    my = -fx * susp.wheel_radius  # the brake force at the contact patch, reduced to the wheel centre
    w = np.column_stack([fx, fy, fz, np.zeros(n), my, np.zeros(n)])
    travel = np.clip((fz - fz0) / 25000.0, -0.07, 0.07)
    rack = 0.012 * bend
    return t, w, travel, rack


def member_force_history(susp, w, travel, rack) -> np.ndarray:
    """R (n, 6), N: the corner's static solution with gravity, read as the members measure it."""
    from roadload import suspension

    out = np.empty((len(travel), len(MEMBERS)))
    for k in range(len(travel)):
        solution = suspension.static_loads(susp, w[k], travel=float(travel[k]), rack=float(rack[k]),
                                           at="wheel_center", gravity=True)
        r = suspension.member_forces(susp, solution)
        out[k] = [r[m] for m in MEMBERS]
    return out


def press_calibration(seed: int = SEED):
    """Each sensor squeezed with a reference load cell, 0-8 kN in 11 steps: the fitted lines."""
    from roadload import signals

    rng = np.random.default_rng(seed + 1)
    reference = np.linspace(0.0, 8000.0, 11)
    lines = {}
    for m in MEMBERS:
        u = SENSITIVITY[m] * reference + OFFSET[m] + NOISE_V * rng.standard_normal(reference.size)
        lines[m] = signals.calibrate(u, reference)
    return lines


def write(folder: Path) -> list[Path]:
    from roadload import signals, suspension
    from roadload.signals import Signal

    model = Path(__file__).resolve().parents[1] / "models" / "front_macpherson.toml"
    susp = suspension.load(model)
    t, w, travel, rack = wheel_load_history(susp)
    r = member_force_history(susp, w, travel, rack)
    rng = np.random.default_rng(SEED + 2)
    volts = np.column_stack([SENSITIVITY[m] * r[:, i] + OFFSET[m] for i, m in enumerate(MEMBERS)])
    volts += NOISE_V * rng.standard_normal(volts.shape)
    record = Signal(np.column_stack([volts, 1e3 * travel, 1e3 * rack]), RATE,
                    tuple(f"u_{m}" for m in MEMBERS) + ("travel", "rack"), ("V",) * 6 + ("mm", "mm"))
    truth = Signal(w, RATE, ("fx", "fy", "fz", "mx", "my", "mz"), ("N", "N", "N", "N*m", "N*m", "N*m"))
    paths = [folder / "macpherson_member_forces.csv", folder / "macpherson_member_forces_truth.csv"]
    signals.write(paths[0], record)
    signals.write(paths[1], truth)
    print("[source.calibration]  # press calibration against the reference load cell")
    for m, line in press_calibration().items():
        print(f"{m} = {{ sensitivity = {line.sensitivity:.6e}, offset = {line.offset:.6f} }}"
              f"  # V/N, V; linearity {100 * line.linearity_error:.2f} % FS")
    return paths


if __name__ == "__main__":
    for path in write(Path(__file__).resolve().parent):
        print(f"wrote {path}", file=sys.stderr)
