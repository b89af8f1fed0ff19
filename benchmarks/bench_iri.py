"""IRI of a 100 km profile at 0.25 m spacing: roadload (numba state loop) against a
straightforward vectorised implementation on the same discrete system (scipy.signal.lfilter on
the transfer function of the same exact transition matrices, plus the free response of the
ASTM E1926 initial state by eigen-decomposition).

Run: python benchmarks/bench_iri.py [--km 100]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy import signal

from roadload import road
from roadload.road._iri import initial_state, smoothed_slopes, transition_matrices


def iri_lfilter(profile: road.Profile) -> float:
    """IRI (m/km) with scipy: y_i = C Z_i, Z_i = S Z_(i-1) + P s_i, C = [-1, 0, 1, 0]."""
    z, dx = profile.z_left, profile.dx
    slopes = smoothed_slopes(z, dx)
    s, p = transition_matrices(dx)
    c = np.array([[-1.0, 0.0, 1.0, 0.0]])
    # with x_k = Z_(k-1): x_(k+1) = S x_k + P u_k, y_k = C S x_k + C P u_k
    b, a = signal.ss2tf(s, p[:, None], c @ s, c @ p[:, None])
    forced = signal.lfilter(b[0], a, slopes)
    eigenvalues, vectors = np.linalg.eig(s)
    weights = np.linalg.solve(vectors, initial_state(z, dx))
    # the free response decays as |lambda|^k: evaluate it only until it is below 1e-18
    decay = np.max(np.abs(eigenvalues))
    steps = np.arange(1, min(slopes.size, int(np.log(1e-18) / np.log(decay)) + 2) + 1)
    forced[: steps.size] += np.real((c @ vectors)[0] * weights @ np.power.outer(eigenvalues, steps))
    return 1000.0 * float(np.mean(np.abs(forced)))


def best_of(function, repeat: int) -> tuple[float, float]:
    times, value = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        value = function()
        times.append(time.perf_counter() - start)
    return min(times), value


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--km", type=float, default=100.0, help="profile length in km")
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    profile = road.iso8608("C", length=1000.0 * args.km, dx=0.25, seed=1)
    start = time.perf_counter()
    road.iri(profile)  # first call: loads (or compiles) the numba kernel
    first = time.perf_counter() - start
    t_roadload, iri_roadload = best_of(lambda: road.iri(profile), args.repeat)
    t_peer, iri_peer = best_of(lambda: iri_lfilter(profile), args.repeat)
    t_segments, _ = best_of(lambda: road.iri(profile, segment=100.0), args.repeat)
    print(f"IRI of a {args.km:g} km ISO 8608 class C profile at 0.25 m ({profile.n_samples} samples)")
    print(f"{'method':40s} {'time [s]':>10s} {'IRI [m/km]':>14s}")
    print(f"{'scipy lfilter (vectorised peer)':40s} {t_peer:10.4f} {iri_peer:14.8f}")
    print(f"{'roadload.road.iri (numba)':40s} {t_roadload:10.4f} {iri_roadload:14.8f}")
    print(f"{'roadload.road.iri, 100 m segments':40s} {t_segments:10.4f}")
    print(f"first roadload call (kernel load/compile): {first:.3f} s")
    print(f"ratio peer / roadload: {t_peer / t_roadload:.2f}")
    print(f"result difference: {abs(iri_roadload - iri_peer):.3e} m/km "
          f"({abs(iri_roadload - iri_peer) / iri_peer:.2e} relative)")


if __name__ == "__main__":
    main()
