"""Benchmark: the wheel loader's non-linear multibody ride run (roadload.mbs generalized-alpha)
against the same vehicle's linearised model integrated by scipy.signal.lsim (the peer), same
road, same seat output.

The linear model is independent of the time loop: M, C, K from the linearisation about the
static state (wheel_loader_modes.linearise), the road entering through the tyre springs and
dampers at the wheel centres (generalised force k_t z_r + c_t z_r' per tyre), the seat's
vertical acceleration as c^T N x''. The difference measures the model's non-linearity at this
road (gas springs, geometry, lift-off: none here) plus the integrators' errors.

Run: PYTHONPATH=src python benchmarks/bench_wheel_loader.py
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from roadload.models.wheel_loader import build_wheel_loader, linearise, load_wheel_loader
from roadload.models.wheel_loader._ride import linear_seat_az, ride_run, road_inputs
from roadload.road import iso8608

MODEL = Path(__file__).parent.parent / "examples" / "models" / "wheel_loader.toml"


def main() -> None:
    spec = load_wheel_loader(MODEL)
    road = iso8608("D", 60.0, 0.05, seed=4, track_width=spec.track)
    speed, step, duration = 10 / 3.6, 0.004, 12.0
    for suspended in (False, True):
        wl = build_wheel_loader(spec, suspended=suspended)
        ride_run(wl, road, speed, step=step, duration=0.2)  # compile
        t0 = time.perf_counter()
        run = ride_run(wl, road, speed, step=step, duration=duration)
        t_mbs = time.perf_counter() - t0
        t0 = time.perf_counter()
        lin = linearise(wl)
        z, zd = road_inputs(wl, road, speed, step)
        n = run.seat.data.shape[0]
        y = linear_seat_az(wl, lin, z[:n], zd[:n], step)
        t_lin = time.perf_counter() - t0
        az = run.seat["az"]
        skip = int(2.0 / step)  # start-up transient
        rms_mbs, rms_lin = np.sqrt(np.mean(az[skip:] ** 2)), np.sqrt(np.mean(y[skip:] ** 2))
        diff = np.sqrt(np.mean((az[skip:] - y[skip:]) ** 2)) / rms_lin
        label = "suspended" if suspended else "unsuspended"
        print(f"{label:12s} mbs {t_mbs:6.2f} s  scipy lsim (linearised) {t_lin:6.2f} s  ratio {t_mbs / t_lin:6.2f}  "
              f"seat az rms {rms_mbs:.4f} vs {rms_lin:.4f} m/s^2  difference rms/rms {diff:.3%}")


if __name__ == "__main__":
    main()
