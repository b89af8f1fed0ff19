"""Edge zones in a job (jobs/_edges.py): the figures exclude them, both chains alike, the report shades them.

Outside checks: the band-passed truth of the bundled Belgian-block record (its generator's simulated
wheel-centre displacement, band-passed here by scipy's ``sosfiltfilt`` with the job's sections, not through
the job); the same corner driven by that truth (a second, independent run: no integration, so no
integration artefact) for the ball-joint force; the Parquet files (read back) for what "whole record"
and "trusted interval" figures are; the in-memory chain for the streamed one.

Tolerances: a peak over the trusted interval may differ from the truth's by at most the largest error
there (|max|x| - max|t|| <= max|x - t|), which the in-band sensor noise sets: 2-3 % of the truth's
standard deviation RMS, up to ~4 times that at a sample (measured 6.6 % in z); so 10 % of the standard
deviation, for the displacement and, the corner being near linear over +-20 mm, for the ball-joint
force (measured 0.66 % and 4.4 %). Streamed against in-memory: 1e-6 of each figure (tests/test_streaming.py).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from scipy import signal as sps

from roadload import jobs
from roadload.errors import InputError
from roadload.signals._filters import design_sos
from roadload.signals._readers import read_parquet

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
DATA = EXAMPLES / "data"


def _truth_band_passed() -> tuple[np.ndarray, np.ndarray]:
    table = np.loadtxt(DATA / "belgian_block_wheel_center_truth.csv", delimiter=",", skiprows=1)
    sos = design_sos("bandpass", (4.0, 50.0), 400.0, 4)  # the job's sections (-3 dB at 4 and 50 Hz, zero phase)
    return table[:, 0], sps.sosfiltfilt(sos, table[:, 1:], axis=0)


def _within(time, interval):
    return (time >= interval[0] - 1e-9) & (time <= interval[1] + 1e-9)


@pytest.fixture(scope="module")
def loads_run(tmp_path_factory):
    return jobs.run(EXAMPLES / "belgian_block_loads.toml", tmp_path_factory.mktemp("edges") / "out")


@pytest.fixture(scope="module")
def truth_driven(tmp_path_factory):
    """The corner of the example driven by the band-passed truth z itself (quantity = displacement)."""
    folder = tmp_path_factory.mktemp("truth")
    job = folder / "job.toml"
    job.write_text(f"""name = "truth_driven"
[source]
kind = "measurement"
file = "{DATA / 'belgian_block_wheel_center_truth.csv'}"
channels = {{ z = "wheel_center_z" }}
quantity = "displacement"
[conditioning]
bandpass = [4.0, 50.0]
[model]
kind = "suspension"
file = "{EXAMPLES / 'models' / 'front_double_wishbone.toml'}"
bushings = false
rate = 1000.0
""")
    return jobs.run(job, folder / "out")


def test_the_flagship_example_no_longer_headlines_the_start_up_artefact(loads_run, truth_driven):
    summary = json.loads((loads_run / "summary.json").read_text())
    edges = summary["edges"]
    assert edges["zone_start_s"] == edges["zone_end_s"] == pytest.approx(1.31)
    assert edges["figures"] == "exclude"
    interval = edges["trusted_s"]
    assert interval == pytest.approx([1.31, 18.6875])

    # wheel-centre z against the truth's own peak over the same interval
    time, truth = _truth_band_passed()
    keep = _within(time, interval)
    z = summary["channels"]["wheel_center_displacement"]["wheel_center_z"]
    truth_z = truth[keep, 2]
    assert abs(z["peak"] - np.abs(truth_z).max()) <= 0.1 * truth_z.std()
    # the whole record still holds the artefact the figure leaves out
    disp = read_parquet(loads_run / "wheel_center_displacement.parquet")
    assert np.abs(disp["wheel_center_z"]).max() > z["peak"] + 0.5 * truth_z.std()
    assert z["peak"] == pytest.approx(np.abs(disp["wheel_center_z"][keep]).max(), rel=1e-12)

    # the upper ball joint against the truth-driven run, over the same interval
    ours = summary["loads"]["elements"]["uca_outer"]["magnitude"]["peak"]
    theirs = read_parquet(truth_driven / "loads_uca_outer.parquet")
    in_trusted = theirs["magnitude"][_within(theirs.time, interval)]
    assert abs(ours - in_trusted.max()) <= 0.1 * in_trusted.std()
    whole = read_parquet(loads_run / "loads_uca_outer.parquet")["magnitude"]
    assert whole.max() > ours  # the start-up peak the report used to headline


def test_truth_errors_in_the_summary_are_the_errors_of_the_written_displacement(loads_run):
    """The ``truth`` block against the Parquet displacement and scipy's band-passed truth."""
    summary = json.loads((loads_run / "summary.json").read_text())
    block = summary["truth"]
    assert block["file"] == "data/belgian_block_wheel_center_truth.csv"
    time, truth = _truth_band_passed()
    disp = read_parquet(loads_run / "wheel_center_displacement.parquet")
    keep = _within(time, summary["edges"]["trusted_s"])
    for column, axis in enumerate("xyz"):
        name = f"wheel_center_{axis}"
        error = disp[name] - truth[:, column]
        got = block["errors"][name]
        for where, rows in (("trusted", keep), ("whole", slice(None))):
            spread = truth[rows, column].std()
            assert got[where]["rms_error"] == pytest.approx(np.sqrt(np.mean(error[rows] ** 2)) / spread, rel=1e-6)
            assert got[where]["peak_error"] == pytest.approx(np.abs(error[rows]).max() / spread, rel=1e-6)
    # the figures on a 2 s record were 0.89 whole / 0.07 inside; the trusted interval now holds
    # the in-band noise only (test_run_examples: 3.3 % in x and z) and the whole record the artefact
    assert block["errors"]["wheel_center_z"]["trusted"]["rms_error"] < 0.05
    assert block["errors"]["wheel_center_z"]["whole"]["rms_error"] > 0.2


def test_the_report_shades_the_zones_in_every_time_plot_and_says_what_they_leave_out(loads_run):
    page = (loads_run / "report.html").read_text()
    found = re.search(r'<script type="application/json" id="roadload-charts">(.*?)</script>', page, re.S)
    charts = json.loads(found.group(1).replace("<\\/", "</"))
    summary = json.loads((loads_run / "summary.json").read_text())
    first, last = summary["edges"]["trusted_s"]
    timed = {k: c for k, c in charts.items() if c["layout"].get("xaxis", {}).get("title", {}).get("text") == "time [s]"}
    assert "chart-input-time" in timed and "chart-loads-loads_uca_outer" in timed and len(timed) > 5
    for chart_id, chart in timed.items():
        bands = [(s["x0"], s["x1"]) for s in chart["layout"].get("shapes", []) if s.get("name") == "edge zone"]
        assert len(bands) == 2, chart_id
        assert bands[0] == (0.0, pytest.approx(first)) and bands[1][0] == pytest.approx(last), chart_id
        for trace in chart["data"]:
            if trace["name"].startswith("peak"):
                assert first - 1e-9 <= trace["x"][0] <= last + 1e-9, (chart_id, trace["name"])
    assert page.count("Peaks, statistics, rainflow and damage exclude the edge zones") >= 2
    assert "Against the truth" in page


def test_include_restores_the_whole_record_figures():
    job = jobs.load_job(EXAMPLES / "belgian_block_wheel_center.toml")
    include = job.model_copy(update={"outputs": job.outputs.model_copy(update={"edges": "include"})})
    whole, trusted = jobs.run_job(include), jobs.run_job(job)
    from roadload import fatigue

    z = whole.signals["wheel_center_displacement"]["wheel_center_z"]
    assert whole.summary["channels"]["wheel_center_displacement"]["wheel_center_z"]["peak"] == np.abs(z).max()
    assert whole.summary["rainflow"]["channels"]["wheel_center_z"]["cycles"] == np.sum(fatigue.rainflow(z).counts)
    assert whole.summary["edges"]["figures"] == "include"
    i0, i1 = trusted.summary["edges"]["trusted_samples"]
    assert trusted.summary["channels"]["wheel_center_displacement"]["wheel_center_z"]["peak"] == np.abs(z[i0:i1]).max()
    assert trusted.summary["rainflow"]["channels"]["wheel_center_z"]["cycles"] == np.sum(
        fatigue.rainflow(z[i0:i1]).counts)


def test_streamed_chain_excludes_the_same_zones_as_the_in_memory_one():
    """The example streamed in 6 s blocks (at the record's rate: a streamed run integrates there)."""
    job = jobs.load_job(EXAMPLES / "belgian_block_loads.toml")
    job = job.model_copy(update={"model": job.model.model_copy(update={"rate": None, "newton_tol": 1e-11})})
    streamed_job = job.model_copy(update={"outputs": job.outputs.model_copy(update={"block": 6.0})})
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        folder = jobs.run(streamed_job, Path(tmp) / "out")
        streamed = json.loads((folder / "summary.json").read_text())
    memory = jobs.run_job(job).summary
    assert streamed["streaming"]["blocks"] == 4
    assert streamed["edges"] == memory["edges"]
    for name, channels in memory["channels"].items():
        if name.startswith("loads_"):  # the multibody loads' own streamed bound: tests/test_streaming.py
            continue
        # each figure to 1e-6 of its group's largest (for the loads the element's largest force, which the
        # Newton tolerance is relative to: tests/test_streaming.py's bound)
        scale = max(stats["peak"] for stats in channels.values())
        for channel, stats in channels.items():
            for key in ("min", "max", "peak", "rms"):
                assert streamed["channels"][name][channel][key] == pytest.approx(stats[key], abs=1e-6 * scale), (
                    name, channel, key)
    assert streamed["rainflow"]["channels"]["wheel_center_z"]["cycles"] == memory["rainflow"]["channels"][
        "wheel_center_z"]["cycles"]
    for name, ranges in memory["truth"]["errors"].items():
        for where in ("trusted", "whole"):
            for key, value in ranges[where].items():
                assert streamed["truth"]["errors"][name][where][key] == pytest.approx(value, rel=1e-6), (name, key)


def test_bad_edges_value_is_one_clear_error(tmp_path):
    text = (EXAMPLES / "belgian_block_loads.toml").read_text().replace('edges = "exclude"', 'edges = "exlude"')
    job = tmp_path / "job.toml"
    job.write_text(text)
    with pytest.raises(InputError, match=r"outputs\.edges.*'exclude' or 'include'"):
        jobs.load_job(job)


def test_a_record_shorter_than_its_two_zones_is_refused_before_the_run(tmp_path):
    rate = 400.0
    t = np.arange(int(2.0 * rate)) / rate
    np.savetxt(tmp_path / "short.csv", np.column_stack([t, np.sin(2 * np.pi * 10 * t)]), delimiter=",",
               header="time [s],acc_z [m/s^2]", comments="")
    (tmp_path / "job.toml").write_text('[source]\nkind = "measurement"\nfile = "short.csv"\n'
                                       'channels = { z = "acc_z" }\n')
    with pytest.raises(InputError, match=r'short\.csv: the record lasts 1\.9975 s.*1\.31 s at each end.*'
                                         r'edges = "include"'):
        jobs.run_job(jobs.load_job(tmp_path / "job.toml"))
    (tmp_path / "job.toml").write_text('[source]\nkind = "measurement"\nfile = "short.csv"\n'
                                       'channels = { z = "acc_z" }\n[outputs]\nedges = "include"\n')
    assert jobs.run_job(jobs.load_job(tmp_path / "job.toml")).summary["edges"]["figures"] == "include"


def test_a_truth_file_that_does_not_match_the_record_names_itself(tmp_path):
    job = jobs.load_job(EXAMPLES / "belgian_block_wheel_center.toml")
    wrong = job.model_copy(update={"outputs": job.outputs.model_copy(update={
        "truth": str(DATA / "belgian_block_wheel_center_truth.csv"), "truth_channels": {"z": "wheel_z"}})})
    with pytest.raises(InputError, match=r"belgian_block_wheel_center_truth\.csv: channel\(s\) wheel_z .* its "
                                         r"channels are: wheel_center_x"):
        jobs.run_job(wrong)
    rate = 400.0
    t = np.arange(4000) / rate
    np.savetxt(tmp_path / "t.csv", np.column_stack([t, 0 * t]), delimiter=",",
               header="time [s],wheel_center_z [m]", comments="")
    short = job.model_copy(update={"outputs": job.outputs.model_copy(update={
        "truth": str(tmp_path / "t.csv"), "truth_channels": {"z": "wheel_center_z"}})})
    with pytest.raises(InputError, match=r"t\.csv: the truth has 4000 samples at 400 Hz, the record 8000"):
        jobs.run_job(short)


def test_time_plot_marks_the_peak_inside_or_outside_the_zones_as_the_run_took_it():
    """A record whose largest value lies in the start zone: with the zones excluded the marked peak is the
    trusted middle's largest value, with them included the record's; the zones are shaded either way."""
    from roadload.report._charts import Edges, time_panels

    rate = 100.0
    time = np.arange(1000) / rate
    values = np.sin(2 * np.pi * time)
    values[20] = 5.0  # a start-up artefact at 0.2 s
    for exclude, peak_at in ((True, 0.25), (False, 0.2)):
        edges = Edges.from_summary({"edges": {"zone_start_s": 1.0, "trusted_s": [1.0, 8.99],
                                              "figures": "exclude" if exclude else "include"}})
        chart = time_panels("chart-x", time, [("x", "m", values)], edges=edges)
        marker = next(t for t in chart.data if t["name"] == "peak x")
        assert marker["x"][0] == pytest.approx(peak_at + (1.0 if exclude else 0.0))
        bands = [(s["x0"], s["x1"]) for s in chart.layout["shapes"]]
        assert bands == [(0.0, 1.0), (8.99, 9.99)]
        assert "edge zones (1 s at each end)" in chart.caption
