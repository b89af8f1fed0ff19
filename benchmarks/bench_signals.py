"""Reading speed of roadload's signal readers against the plainest peer on the same bytes.

- RPC III (int16, 16 channels x 2^20 samples, 32 MiB): ``roadload.signals.read`` (header parsing,
  checks, demultiplexing, scaling, unit conversion, Signal) against ``numpy.fromfile`` of the data
  bytes with the same demultiplexing reshape and scale (the floor any reader can reach).
- CSV (4 columns x 1e6 rows): ``roadload.signals.read`` against ``pandas.read_csv``.

Prints peer time, roadload time, their ratio and the largest difference of the results.
Run: ``python benchmarks/bench_signals.py`` (about 30 s).
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

from roadload import signals
from roadload.signals import Signal
from roadload.signals._io_rpc3 import read_rpc3_with_header


def best_of(repeats, func):
    best, result = np.inf, None
    for _ in range(repeats):
        start = time.perf_counter()
        result = func()
        best = min(best, time.perf_counter() - start)
    return best, result


def bench_rpc(folder: Path) -> None:
    rng = np.random.default_rng(0)
    n, k = 2**20, 16
    sig = Signal(rng.normal(size=(n, k)), 512.0, tuple(f"ch{i}" for i in range(k)), ("N",) * k)
    path = folder / "bench.rsp"
    signals.write(path, sig, pts_per_frame=1024)
    _, header = read_rpc3_with_header(path)
    blocks, ppg = int(header["NUM_HEADER_BLOCKS"]), int(header["PTS_PER_GROUP"])
    scales = np.array([float(header[f"SCALE.CHAN_{c + 1}"]) for c in range(k)])

    def plain():
        counts = np.fromfile(path, dtype="<i2", offset=512 * blocks)
        return counts.reshape(-1, k, ppg).transpose(1, 0, 2).reshape(k, -1)[:, :n].T * scales

    t_peer, ref = best_of(5, plain)
    t_ours, ours = best_of(5, lambda: signals.read(path))
    diff = np.abs(np.asarray(ours.data) - ref).max()
    print(
        f"RPC III read {n}x{k} int16: numpy.fromfile {t_peer * 1e3:8.1f} ms  "
        f"roadload {t_ours * 1e3:8.1f} ms  "
        f"ratio roadload/peer {t_ours / t_peer:5.2f}  max |diff| {diff:.3g}"
    )


def bench_csv(folder: Path) -> None:
    import pandas as pd

    rng = np.random.default_rng(1)
    n = 10**6
    sig = Signal(rng.normal(size=(n, 3)), 400.0, ("az", "fz", "travel"), ("m/s^2", "N", "m"))
    path = folder / "bench.csv"
    signals.write(path, sig)
    t_peer, frame = best_of(3, lambda: pd.read_csv(path))
    t_ours, ours = best_of(3, lambda: signals.read(path))
    diff = np.abs(np.asarray(ours.data) - frame.to_numpy()[:, 1:]).max()
    print(
        f"CSV read {n}x4:             pandas.read_csv {t_peer * 1e3:8.1f} ms  "
        f"roadload {t_ours * 1e3:8.1f} ms  "
        f"ratio roadload/peer {t_ours / t_peer:5.2f}  max |diff| {diff:.3g}"
    )


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        bench_rpc(Path(tmp))
        bench_csv(Path(tmp))


if __name__ == "__main__":
    main()
