"""The report built from a results folder: the same bytes from `roadload run` and `roadload report`,
sections only where their data is, and chart data checked against independent computations."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import signal as sps

from roadload import fatigue, suspension
from roadload._io import STAMP
from roadload.cli import main
from roadload.report import build_report, kc_section, write_report
from roadload.report._charts import minmax_decimate
from roadload.signals._readers import read_parquet

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def charts_of(page: str) -> dict:
    """The chart specifications embedded in a report page."""
    found = re.search(r'<script type="application/json" id="roadload-charts">(.*?)</script>', page, re.S)
    assert found, "no chart data in the page"
    return json.loads(found.group(1).replace("<\\/", "</"))


def section_ids(page: str) -> list[str]:
    return re.findall(r'<section id="([^"]+)">', page)


@pytest.fixture(scope="module")
def belgian(tmp_path_factory):
    out = tmp_path_factory.mktemp("bb") / "results"
    assert main(["run", str(EXAMPLES / "belgian_block_wheel_center.toml"), "--out", str(out), "-q"]) == 0
    return out


@pytest.fixture(scope="module")
def quarter_car(tmp_path_factory):
    out = tmp_path_factory.mktemp("qc") / "results"
    assert main(["run", str(EXAMPLES / "quarter_car_road.toml"), "--out", str(out), "-q"]) == 0
    return out


def test_report_rebuilt_from_the_folder_equals_the_run_report(belgian, quarter_car, tmp_path):
    """`roadload report` on the folder (and on a copy under another name) gives the run's bytes."""
    for folder in (belgian, quarter_car):
        written = (folder / "report.html").read_bytes()
        copy = tmp_path / f"copy-of-{folder.parent.name}"
        shutil.copytree(folder, copy)
        (copy / "report.html").unlink()
        assert main(["report", str(copy), "-q"]) == 0
        assert (copy / "report.html").read_bytes() == written
        assert main(["report", str(folder), "-q"]) == 0
        assert (folder / "report.html").read_bytes() == written
        assert not [p.name for p in copy.iterdir() if p.name.startswith(".") and p.name != STAMP]  # no temporaries left


def test_report_is_self_contained(quarter_car):
    """Our markup refers to nothing outside the file; plotly.js is inline, once (what the bundle does
    at run time is checked in the browser test, which fails on any network request)."""
    page = (quarter_car / "report.html").read_text()
    assert page.count("<script>") == 2  # plotly.js, then the init script
    head, rest = page.split("<script>", 1)
    markup = head + rest.split("</script>", 1)[1]
    assert not re.search(r'(src|href)\s*=\s*"(https?:)?//', markup)
    assert "<script src" not in markup and "<link" not in markup
    # decimation bounds the size: 10001-sample records, 7 response channels
    assert len(page.encode()) < 4.8e6 + 1.5e6


def test_sections_appear_only_with_their_data(belgian, quarter_car):
    assert section_ids((belgian / "report.html").read_text()) == [
        "job", "input", "loads", "rainflow", "channels", "files"]
    assert section_ids((quarter_car / "report.html").read_text()) == [
        "job", "input", "loads", "rainflow", "comfort", "channels", "files"]


def test_plots_off_gives_tables_only(tmp_path):
    job = (EXAMPLES / "belgian_block_wheel_center.toml").read_text().replace(
        "sn_slope = 5.0", "sn_slope = 5.0\nplots = false")
    (tmp_path / "job.toml").write_text(job.replace("data/", str(EXAMPLES / "data") + "/"))
    assert main(["run", str(tmp_path / "job.toml"), "--out", str(tmp_path / "out"), "-q"]) == 0
    page = (tmp_path / "out" / "report.html").read_text()
    assert section_ids(page) == ["job", "rainflow", "channels", "files"]
    assert "roadload-charts" not in page and "Plotly" not in page
    assert len(page) < 50_000


def test_peaks_marked_are_the_records_extremes(belgian):
    """The marked peak of each load history is max |x| of the written Parquet record (its sign kept) over
    the trusted interval summary.json states (the edge zones excluded)."""
    charts = charts_of((belgian / "report.html").read_text())
    disp = read_parquet(belgian / "wheel_center_displacement.parquet")
    spec = charts["chart-loads-wheel_center_displacement-wheel_center"]
    peaks = [a for a in spec["layout"]["annotations"] if a["text"].startswith("peak")]
    magnitude = np.sqrt((disp.data**2).sum(axis=1))
    expected = [*(disp[n] for n in disp.names), magnitude]
    i0, i1 = json.loads((belgian / "summary.json").read_text())["edges"]["trusted_samples"]
    assert len(peaks) == 4
    for annotation, values in zip(peaks, expected):
        k = i0 + int(np.argmax(np.abs(values[i0:i1])))
        assert annotation["y"] == pytest.approx(values[k], rel=1e-5)  # 6 significant digits
        assert annotation["x"] == pytest.approx(disp.time[k], abs=1e-9)
    # [SuspensionLoadsMethod] figure 9 layout: x, y, z and magnitude panels
    assert [spec["layout"][k]["title"]["text"] for k in ("yaxis", "yaxis2", "yaxis3", "yaxis4")] == [
        "x [m]", "y [m]", "z [m]", "magnitude [m]"]


def test_psd_chart_matches_scipy_welch(belgian):
    """The plotted PSDs equal scipy.signal.welch (peer library) of the Parquet records, 1 Hz bins."""
    charts = charts_of((belgian / "report.html").read_text())
    traces = charts["chart-input-psd"]["data"]
    measured = read_parquet(belgian / "measured.parquet")
    conditioned = read_parquet(belgian / "conditioned.parquet")
    f, before = sps.welch(measured.data, fs=measured.rate, nperseg=256, axis=0)
    _, after = sps.welch(conditioned.data, fs=conditioned.rate, nperseg=256, axis=0)
    for i in range(3):
        grey, blue = traces[2 * i], traces[2 * i + 1]
        np.testing.assert_allclose(grey["x"], f[1:], rtol=1e-5)
        np.testing.assert_allclose(grey["y"], before[1:, i], rtol=1e-5)  # 6 significant digits
        np.testing.assert_allclose(blue["y"], after[1:, i], rtol=1e-5)
    band = charts["chart-input-psd"]["layout"]["shapes"][0]
    assert (band["x0"], band["x1"]) == (4.0, 50.0)


def test_rainflow_matrix_and_damage_table(quarter_car):
    """The heat map holds every counted cycle (summary.json's count, made by the run) and the
    equivalent range equals fatigue.equivalent_load on the record."""
    page = (quarter_car / "report.html").read_text()
    charts = charts_of(page)
    summary = json.loads((quarter_car / "summary.json").read_text())
    response = read_parquet(quarter_car / "response.parquet")
    for channel in ("tyre_force", "suspension_travel"):
        counts = np.array(charts[f"chart-rainflow-{channel}-matrix"]["data"][0]["customdata"], dtype=float)
        assert counts.sum() == pytest.approx(summary["rainflow"]["channels"][channel]["cycles"], abs=1e-9)
        s_eq = fatigue.equivalent_load(fatigue.rainflow(response[channel]), 5.0, 1e6)
        assert f"{s_eq:.5g}" in page
    spectrum = charts["chart-rainflow-tyre_force-spectrum"]["data"][0]
    assert spectrum["x"][-1] == pytest.approx(summary["rainflow"]["channels"]["tyre_force"]["cycles"])
    assert max(spectrum["y"]) == pytest.approx(summary["rainflow"]["channels"]["tyre_force"]["largest_range"],
                                               rel=1e-5)


def test_comfort_section_shows_the_iso_classification(quarter_car):
    page = (quarter_car / "report.html").read_text()
    comfort = json.loads((quarter_car / "summary.json").read_text())["comfort"]
    section = page[page.index('<section id="comfort">'):]
    section = section[:section.index("</section>")]
    for label in comfort["comfort_reaction"]:
        assert label in section
    assert f'v-{comfort["health_zone"]["verdict"]}' in section
    assert f"{comfort['vibration_total_value']:.5g}" in section
    assert "Wk" in section


@pytest.fixture(scope="module")
def kinematics_frame():
    model = suspension.load(EXAMPLES / "models" / "front_double_wishbone.toml")
    return suspension.kinematics(model, np.linspace(-0.08, 0.08, 17))


def test_kc_section_of_the_bundled_model(kinematics_frame, belgian, tmp_path):
    """K&C curves from the bundled model's kinematics: angles in degrees, lengths in m, and the
    section joins the report when the folder holds kinematics.parquet."""
    section = kc_section(kinematics_frame)
    charts = {c.id: c for c in section.charts()}
    assert len(charts) == 12
    camber = charts["chart-kc-camber"]
    np.testing.assert_allclose(camber.data[0]["x"], kinematics_frame["travel"], rtol=1e-6)
    np.testing.assert_allclose(camber.data[0]["y"], np.degrees(kinematics_frame["camber"]), rtol=1e-5)
    assert camber.layout["yaxis"]["title"]["text"] == "camber [deg]"
    assert camber.layout["xaxis"]["title"]["text"] == "wheel travel [m]"
    assert charts["chart-kc-wheel_rate"].layout["yaxis"]["title"]["text"] == "wheel rate [N/m]"
    folder = tmp_path / "with_kc"
    shutil.copytree(belgian, folder)
    kinematics_frame.to_parquet(folder / "kinematics.parquet")
    write_report(folder)
    page = (folder / "report.html").read_text()
    assert section_ids(page)[:3] == ["job", "input", "kc"]
    assert "chart-kc-toe" in charts_of(page)
    assert kc_section(kinematics_frame.iloc[:1]) is None


def test_not_a_results_folder_is_one_line_and_exit_2(tmp_path, capsys):
    assert main(["report", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not a roadload results folder" in err[0] and "summary.json" in err[0]
    assert main(["report", str(tmp_path / "missing")]) == 2
    (tmp_path / "summary.json").write_text("{not json")
    assert main(["report", str(tmp_path)]) == 2
    (tmp_path / "summary.json").write_text(json.dumps({"job": {"name": "x"}, "channels": {"response": {}}}))
    capsys.readouterr()
    assert main(["report", str(tmp_path)]) == 2
    assert "response.parquet is missing" in capsys.readouterr().err
    assert not (tmp_path / "report.html").exists()


def test_json_prints_the_summary_and_nothing_else(tmp_path, capsys):
    out = tmp_path / "r"
    assert main(["run", str(EXAMPLES / "belgian_block_wheel_center.toml"), "--out", str(out), "--json"]) == 0
    captured = capsys.readouterr()
    assert captured.out == (out / "summary.json").read_text()
    assert json.loads(captured.out)["job"]["name"] == "belgian_block_wheel_center"
    assert captured.err == ""


def test_progress_shows_each_stage_unless_quiet(tmp_path, capsys):
    assert main(["run", str(EXAMPLES / "belgian_block_wheel_center.toml"), "--out", str(tmp_path / "a")]) == 0
    captured = capsys.readouterr()
    assert captured.out == ""
    for stage in ("excitation", "band-pass filter", "integration to displacement", "writing results",
                  "building report", "done"):
        assert stage in captured.err, stage
    assert main(["run", str(EXAMPLES / "belgian_block_wheel_center.toml"), "--out", str(tmp_path / "b"), "-q"]) == 0
    assert capsys.readouterr() == ("", "")


def _brute_force_envelope(y, buckets):
    size = -(-y.size // buckets)
    return [(y[i:i + size].min(), y[i:i + size].max()) for i in range(0, y.size, size)]


@settings(max_examples=60, deadline=None)
@given(n=st.integers(1, 3000), max_points=st.integers(2, 400), seed=st.integers(0, 2**31 - 1))
def test_minmax_decimation_keeps_every_bucket_extreme(n, max_points, seed):
    """Against a plain loop over the buckets: each bucket's min and max survive, in time order."""
    y = np.random.default_rng(seed).standard_normal(n).cumsum()
    t = np.arange(n) * 0.01
    td, yd = minmax_decimate(t, y, max_points)
    assert np.all(np.diff(td) > 0)
    if n <= max_points:
        assert np.array_equal(yd, y)
        return
    assert yd.size <= max_points
    assert yd.max() == y.max() and yd.min() == y.min()
    size = -(-n // (max_points // 2))
    for i, (lo, hi) in enumerate(_brute_force_envelope(y, max_points // 2)):
        inside = yd[(td >= t[i * size] - 1e-12) & (td <= t[min(n, (i + 1) * size) - 1] + 1e-12)]
        assert inside.min() == lo and inside.max() == hi


def test_build_report_is_deterministic(belgian):
    assert build_report(belgian) == build_report(belgian)


def test_long_record_is_decimated_with_its_peaks(tmp_path):
    """A 200 s, 1 kHz three-axis joint force: every drawn trace holds at most MAX_POINTS points, the
    record's extremes are on the drawn lines, and fx/fy/fz get a magnitude panel."""
    from roadload._io import results_folder, write_json, write_parquet
    from roadload.jobs._pipeline import channel_statistics
    from roadload.report._charts import MAX_POINTS
    from roadload.signals import Signal

    rng = np.random.default_rng(7)
    loads = Signal(rng.standard_normal((200_000, 3)).cumsum(axis=0), 1000.0,
                   ("lca_outer_fx", "lca_outer_fy", "lca_outer_fz"), ("N", "N", "N"))
    with results_folder(tmp_path / "long") as folder:
        write_parquet(folder / "loads.parquet", loads)
        write_json(folder / "summary.json", {"job": {"name": "long", "source": "measurement", "model": None},
                                             "channels": {"loads": channel_statistics(loads)}})
    page = write_report(tmp_path / "long").read_text()
    spec = charts_of(page)["chart-loads-loads-lca_outer"]
    lines = [t for t in spec["data"] if t["mode"] == "lines"]
    assert len(lines) == 4  # fx, fy, fz, magnitude
    for trace, values in zip(lines, [*loads.data.T, np.sqrt((loads.data**2).sum(axis=1))]):
        assert len(trace["x"]) <= MAX_POINTS
        assert max(trace["y"]) == pytest.approx(values.max(), rel=1e-5)
        assert min(trace["y"]) == pytest.approx(values.min(), rel=1e-5)
    assert len(page.encode()) < 4.8e6 + 0.5e6


def test_sections_from_plain_data_without_conditioning():
    """A measured signal without a band-pass: one line per panel, no shaded band; element grouping
    takes x/y/z triples and leaves the rest single; no loads section without load data."""
    from roadload.report import input_section, loads_section
    from roadload.report._sections import element_groups
    from roadload.signals import Signal

    t = np.arange(512) / 256.0
    sig = Signal(np.column_stack([np.sin(2 * np.pi * 5 * t), np.cos(2 * np.pi * 7 * t)]), 256.0,
                 ("wheel_center_az", "spring_force"), ("m/s^2", "N"))
    section = input_section({"measured": sig}, {})
    time_chart, psd_chart = section.charts()
    assert [d["mode"] for d in time_chart.data] == ["lines", "markers", "lines", "markers"]
    assert psd_chart.layout["shapes"] == []
    f, psd = sps.welch(sig.data, fs=256.0, nperseg=256, axis=0)
    # the 5 Hz line carries the variance 1/2 of a unit sine (Parseval over the Hann main lobe)
    assert np.trapezoid(psd[:, 0], f) == pytest.approx(0.5, rel=0.02)
    # 6 significant digits; bins at 1e-34 are round-off of an exact sine, compared absolutely
    np.testing.assert_allclose(psd_chart.data[0]["y"], psd[1:, 0], rtol=1e-5, atol=1e-12 * psd.max())
    assert loads_section({"measured": sig}) is None
    vec = Signal(np.zeros((4, 5)), 10.0, ("a_x", "a_y", "a_z", "b_x", "tierod"), ("N",) * 5)
    assert element_groups(vec) == [("a", ["a_x", "a_y", "a_z"]), ("b_x", ["b_x"]), ("tierod", ["tierod"])]


def test_display_units_when_asked(quarter_car, tmp_path, capsys):
    """`roadload report --units kN,mm`: charts and tables in kN and mm (factors of
    roadload.signals._units: 1 kN = 1000 N, 1 mm = 0.001 m), pseudo-damage scaled by f^k; comfort
    stays in the ISO 2631-1 units; the default rebuild is SI again."""
    folder = tmp_path / "units"
    shutil.copytree(quarter_car, folder)
    assert main(["report", str(folder), "-q", "--units", "kN,mm"]) == 0
    page = (folder / "report.html").read_text()
    charts = charts_of(page)
    summary = json.loads((folder / "summary.json").read_text())
    response = read_parquet(folder / "response.parquet")
    spec = charts["chart-loads-response"]
    axis_titles = [spec["layout"][k]["title"]["text"] for k in spec["layout"] if k.startswith("yaxis")]
    assert "tyre_force [kN]" in axis_titles and "suspension_travel [mm]" in axis_titles
    tyre = next(t for t in spec["data"] if t["name"] == "tyre_force")
    assert max(tyre["y"]) == pytest.approx(response["tyre_force"].max() / 1000.0, rel=1e-5)
    peak = summary["channels"]["response"]["tyre_force"]["peak"]
    assert f"peak {-peak / 1000.0:.4g} kN" in [a["text"] for a in spec["layout"]["annotations"]]
    d = summary["rainflow"]["channels"]["tyre_force"]["pseudo_damage"]
    assert f"{d / 1e15:.5g}" in page
    assert f"{summary['rainflow']['channels']['suspension_travel']['largest_range'] * 1000:.5g}" in page
    assert f"{summary['comfort']['vibration_total_value']:.5g}" in page
    assert "display units kN, mm" in page
    assert main(["report", str(folder), "-q"]) == 0
    assert (folder / "report.html").read_bytes() == (quarter_car / "report.html").read_bytes()
    capsys.readouterr()
    assert main(["report", str(folder), "--units", "furlong"]) == 2
    assert "unknown unit 'furlong'" in capsys.readouterr().err


def test_kc_section_in_display_units(kinematics_frame):
    from roadload.report._display_units import DisplayUnits

    section = kc_section(kinematics_frame, units=DisplayUnits.parse(["mm", "N/mm"]))
    charts = {c.id: c for c in section.charts()}
    track = charts["chart-kc-track_change"]
    assert track.layout["xaxis"]["title"]["text"] == "wheel travel [mm]"
    assert track.layout["yaxis"]["title"]["text"] == "track change [mm]"
    np.testing.assert_allclose(track.data[0]["y"], kinematics_frame["track_change"] * 1000.0, rtol=1e-5)
    rate = charts["chart-kc-wheel_rate"]
    np.testing.assert_allclose(rate.data[0]["y"], kinematics_frame["wheel_rate"] / 1000.0, rtol=1e-5)
    assert rate.layout["yaxis"]["title"]["text"] == "wheel rate [N/mm]"
