"""Linear quarter car, 1e6 steps: roadload QuarterCar.simulate against scipy.signal.lsim and dlsim.

Same car (QuarterCar.passenger_car()), same road (a seeded random-walk profile at 1 kHz, starting
at 0 with the car at rest in equilibrium), same run. lsim (interp=True, its default) holds the
input linearly between samples, the same first-order hold roadload discretises exactly, so both
solve the same problem; dlsim gets roadload's own discrete matrices (discrete_state_space), so its
difference to roadload is round-off only. The numba kernel is compiled (or loaded from its cache)
by a warm-up call before timing: compile time is excluded. roadload's time is the whole public
call (input checks, the matrix exponential, the recursion, building the output Signal).

Relative difference: max over samples of |roadload - peer| divided by the channel's peak |peer|
(a per-sample ratio would be meaningless at zero crossings); the largest over the 7 channels.

Run: python benchmarks/bench_quarter_car.py [n_steps]
"""

from __future__ import annotations

import sys
import time

import numpy as np
from scipy import signal as sps

from roadload.signals import Signal
from roadload.vehicle import QuarterCar
from roadload.vehicle.quarter_car._discrete import run_four_states


def _median_time(fn, repeat: int) -> tuple[float, object]:
    """Median wall time of ``repeat`` calls (the median, not the best, so that a shared machine's
    quiet moments do not flatter the short roadload call against the long single peer run)."""
    times, result = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
    return float(np.median(times)), result


def _relative_difference(ours: np.ndarray, reference: np.ndarray) -> float:
    peak = np.abs(reference).max(axis=0)
    return float((np.abs(ours - reference).max(axis=0) / peak).max())


def main(n_steps: int = 1_000_000) -> None:
    rate = 1000.0
    car = QuarterCar.passenger_car()
    rng = np.random.default_rng(20261213)
    z = np.cumsum(rng.normal(0.0, 2e-4, n_steps))
    z -= z[0]
    road = Signal(z, rate, ("road_z",), ("m",))
    t = np.arange(n_steps) / rate

    car.simulate(Signal(z[:100], rate, ("road_z",), ("m",)))  # warm-up: numba compile / cache load
    t_ours, ours = _median_time(lambda: car.simulate(road), repeat=5)
    y_ours = np.asarray(ours.data)

    a, b, c, d = car.state_space()
    t_lsim, (_, y_lsim, _) = _median_time(lambda: sps.lsim((a, b, c, d), z, t, X0=np.zeros(4)), repeat=1)

    ad, bd, cd, dd = car.discrete_state_space(rate)
    t_dlsim, (_, y_dlsim, _) = _median_time(
        lambda: sps.dlsim((ad, bd[:, :1], cd, dd[:, :1], 1.0 / rate), z[:, None], x0=np.zeros(4)), repeat=1)

    # the compiled recursion alone, on prepared inputs (no checks, no expm, no output Signal)
    u = np.ascontiguousarray(z[:, None])
    def recursion():
        run_four_states(ad, bd, cd, dd, u, np.zeros(4), np.empty((n_steps, 7)))

    t_kernel, _ = _median_time(recursion, repeat=5)

    print(f"linear quarter car, {n_steps:,} steps at {rate:g} Hz, 7 outputs (numba compile excluded)")
    print(f"{'peer':<34}{'peer s':>8}{'roadload s':>12}{'ratio':>8}{'max rel diff':>14}")
    for name, t_peer, y_peer in (("scipy.signal.lsim (FOH)", t_lsim, y_lsim),
                                 ("scipy.signal.dlsim (same Ad..Dd)", t_dlsim, y_dlsim)):
        print(f"{name:<34}{t_peer:>8.3f}{t_ours:>12.4f}{t_peer / t_ours:>7.0f}x"
              f"{_relative_difference(y_ours, np.asarray(y_peer)):>14.2e}")
    print(f"{'lsim vs the recursion alone':<34}{t_lsim:>8.3f}{t_kernel:>12.4f}{t_lsim / t_kernel:>7.0f}x")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1_000_000)
