"""Report drawing cost against peers, on the same input in the same run.

1. min/max decimation (roadload.report._charts.minmax_decimate, vectorised) against a plain loop
   over the buckets (what the previous matplotlib report did), on a 10-minute 1 kHz record;
   the kept points must be the same.
2. One stacked time-history chart (x, y, z, magnitude of a 600 000-sample force) built as a plain
   dict and JSON-encoded by roadload against plotly's own path (plotly.graph_objects.Figure with
   make_subplots, then plotly.io.to_json) on the same decimated data: time and JSON size.

Run: python benchmarks/bench_report.py
"""

from __future__ import annotations

import json
import time

import numpy as np

from roadload.report import _charts as charts


def loop_decimate(t, y, max_points):
    buckets = max_points // 2
    size = -(-y.size // buckets)
    keep = []
    for lo in range(0, y.size, size):
        seg = y[lo:lo + size]
        a, b = lo + int(np.argmin(seg)), lo + int(np.argmax(seg))
        keep.extend(sorted({a, b}))
    keep = np.asarray(keep)
    return t[keep], y[keep]


def best_of(fn, repeat=3):
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - start)
    return best, out


def main() -> None:
    rng = np.random.default_rng(3)
    n = 600_000
    t = np.arange(n) / 1000.0
    y = rng.standard_normal(n).cumsum()
    ours, (td, yd) = best_of(lambda: charts.minmax_decimate(t, y, charts.MAX_POINTS))
    peer, (tp, yp) = best_of(lambda: loop_decimate(t, y, charts.MAX_POINTS))
    same = np.array_equal(td, tp) and np.array_equal(yd, yp)
    print(f"decimation of {n} samples to {yd.size} points: roadload {ours * 1e3:.1f} ms, loop {peer * 1e3:.1f} ms, "
          f"speed-up {peer / ours:.1f}x, identical points: {same}")

    forces = rng.standard_normal((n, 3)).cumsum(axis=0)
    panels = [(f"lca_outer_f{a}", "N", forces[:, i]) for i, a in enumerate("xyz")]
    panels.append(("lca_outer_magnitude", "N", np.sqrt((forces**2).sum(axis=1))))

    def roadload_chart():
        chart = charts.time_panels("bench", t, panels, title="lca_outer")
        return json.dumps(chart.spec(), sort_keys=True, separators=(",", ":"))

    def plotly_chart():
        import plotly.graph_objects as go
        import plotly.io as pio
        from plotly.subplots import make_subplots

        fig = make_subplots(rows=4, cols=1, shared_xaxes=True)
        for i, (name, unit, values) in enumerate(panels):
            tx, ty = charts.minmax_decimate(t, values)
            fig.add_trace(go.Scatter(x=tx, y=ty, mode="lines", name=name), row=i + 1, col=1)
            k = int(np.argmax(np.abs(values)))
            fig.add_trace(go.Scatter(x=[t[k]], y=[values[k]], mode="markers"), row=i + 1, col=1)
            fig.update_yaxes(title_text=f"{name} [{unit}]", row=i + 1, col=1)
        return pio.to_json(fig)

    ours, text_ours = best_of(roadload_chart)
    peer, text_peer = best_of(plotly_chart)
    print(f"one 4-panel chart of {n} samples: roadload {ours * 1e3:.0f} ms, {len(text_ours) / 1e3:.0f} kB JSON; "
          f"plotly.graph_objects {peer * 1e3:.0f} ms, {len(text_peer) / 1e3:.0f} kB JSON; "
          f"time ratio {peer / ours:.2f}, size ratio {len(text_peer) / len(text_ours):.2f}")


if __name__ == "__main__":
    main()
