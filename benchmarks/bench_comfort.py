"""Benchmark: ISO 2631-1 weighting + metrics of 1 h of 3-axis 1 kHz data.

roadload: ``comfort.evaluate`` (pre-warped bilinear second-order sections, sosfilt, compiled
running r.m.s., VDV, MSDV with Wf on z, crest-factor rules).
Peer: the straightforward route, the same analogue weightings multiplied out into one transfer
function, ``scipy.signal.bilinear`` (no pre-warping) to (b, a) and ``scipy.signal.lfilter``, then
the metrics in numpy (running r.m.s. by cumulative sums).

Prints both times, the ratio and the differences of a_w, MTVV, VDV and MSDV.

    python benchmarks/bench_comfort.py [--hours 1.0]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy import signal as sp

from roadload import comfort
from roadload.comfort._weighting import _stages, parameters
from roadload.signals import Signal

RATE = 1000.0


def peer_ba(name: str, rate: float):
    """The weighting as one (b, a) pair: analogue polynomials multiplied out, plain bilinear."""
    num, den = np.array([parameters(name).k]), np.array([1.0])
    for n, _, d, _ in _stages(parameters(name)):
        num = np.polymul(num, n[::-1])
        den = np.polymul(den, d[::-1])
    return sp.bilinear(np.trim_zeros(num, "f"), den, fs=rate)


def peer_metrics(x, name, rate):
    b, a = peer_ba(name, rate)
    y = sp.lfilter(b, a, x - x.mean())
    aw = np.sqrt(np.mean(y * y))
    c = np.concatenate([[0.0], np.cumsum(y * y)])
    n = int(rate)
    run = np.sqrt(np.maximum((c[n:] - c[:-n]) / n, 0.0))
    vdv = (np.sum(y**4) / rate) ** 0.25
    return {"aw": aw, "mtvv": run.max(), "vdv": vdv}, y


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--hours", type=float, default=1.0)
    args = parser.parse_args()
    n = int(args.hours * 3600 * RATE)
    rng = np.random.default_rng(7)
    # random vibration shaped like a seat: second-order low-pass 3 Hz on z, 1.5 Hz on x, y; shocks on z
    sos_z = sp.butter(2, 3.0, fs=RATE, output="sos")
    sos_h = sp.butter(2, 1.5, fs=RATE, output="sos")
    data = np.column_stack([sp.sosfilt(sos_h, rng.standard_normal(n)) * 3.0,
                            sp.sosfilt(sos_h, rng.standard_normal(n)) * 3.0,
                            sp.sosfilt(sos_z, rng.standard_normal(n)) * 5.0 + 9.80665])
    data[::600_000, 2] += 30.0
    sig = Signal(data, RATE, ("ax", "ay", "az"), ("m/s^2",) * 3)
    axes = {"x": "ax", "y": "ay", "z": "az"}

    comfort.evaluate(Signal(data[:5000], RATE, sig.names, sig.units), axes=axes)  # compile / warm up

    def run_peer():
        out = {}
        for axis, ch, w in (("x", "ax", "Wd"), ("y", "ay", "Wd"), ("z", "az", "Wk")):
            out[axis], _ = peer_metrics(sig[ch], w, RATE)
        b, a = peer_ba("Wf", RATE)
        with np.errstate(over="ignore", invalid="ignore"):
            zf = sp.lfilter(b, a, sig["az"] - sig["az"].mean())
            msdv = np.sqrt(np.sum(zf * zf) / RATE)
        return out, msdv

    # best of 3 each, interleaved: the machine is shared, the minimum is the least disturbed run
    t_roadload = t_peer = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        res = comfort.evaluate(sig, axes=axes)
        t_roadload = min(t_roadload, time.perf_counter() - t0)
        t0 = time.perf_counter()
        peer, peer_msdv = run_peer()
        t_peer = min(t_peer, time.perf_counter() - t0)

    print(f"input: {args.hours:g} h, 3 axes, {RATE:g} Hz ({n} samples per axis)")
    print(f"{'best of 3':14s}{'peer lfilter(ba)':>18s}{'roadload':>12s}{'ratio':>8s}")
    print(f"{'time [s]':14s}{t_peer:18.2f}{t_roadload:12.2f}{t_peer / t_roadload:8.2f}")
    print("\nmetric        axis   peer            roadload        rel. difference")
    for axis in "xyz":
        r = res.axes[axis]
        for key, ours in (("aw", r.aw), ("mtvv", r.mtvv), ("vdv", r.vdv)):
            theirs = peer[axis][key]
            print(f"{key:14s}{axis:5s}{theirs:14.6g}  {ours:14.6g}  {(ours - theirs) / theirs:+.2e}")
    print(f"{'msdv (Wf)':14s}{'z':5s}{peer_msdv:14.6g}  {res.msdv_z:14.6g}  "
          f"{(res.msdv_z - peer_msdv) / peer_msdv:+.2e}")
    print("\nThe peer's single (b, a) of order 8 (Wf: poles at 0.06-0.6 Hz, 1e-3 of the sample rate)")
    print("loses precision in float64; its lack of pre-warping shifts corners by a few 0.1 %.")
    print("roadload's result does not depend on the filter form (second-order sections, pre-warped).")


if __name__ == "__main__":
    main()
