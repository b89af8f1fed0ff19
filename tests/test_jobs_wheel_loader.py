"""The wheel loader as a job kind (``[model] kind = "wheel_loader"``), through ``roadload run``.

Checked against paths outside the job chain: the ride values against :func:`ride_run` called
directly on the same road (the model's own API, itself checked against a linearised model in
scipy and finite differences in tests/test_models_wheel_loader_ride.py); the a_w in summary.json
against ISO 2631-1 evaluated again from the seat Parquet files the folder holds
(:func:`roadload.comfort.evaluate`); Olley's verdicts against :func:`roadload.vehicle.olley_check`
on the reported frequencies; the direction [Rehnberg2008] reports (axle suspension lowers the seat
vibration greatly); and ``roadload wheel-loader ride`` against ``roadload run`` on the same job.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from roadload.cli import main

ROOT = Path(__file__).resolve().parents[1]
TINY = Path(__file__).parent / "data" / "report" / "tiny_wheel_loader.toml"
MODEL = ROOT / "examples" / "models" / "wheel_loader.toml"


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("wl") / "results"
    assert main(["run", str(TINY), "--out", str(out), "--quiet"]) == 0
    return out, json.loads((out / "summary.json").read_text())


def test_results_folder_holds_every_file(run):
    out, summary = run
    names = sorted(p.name for p in out.iterdir())
    assert names == [".roadload-results", "modes.parquet", "report.html", "ride.parquet",
                     "seat_suspended_constant_mass_unloaded_10kmh.parquet", "seat_unsuspended_unloaded_10kmh.parquet",
                     "summary.json"]
    assert summary["job"]["model"] == "wheel_loader"
    page = (out / "report.html").read_text()
    for section in ('id="job"', 'id="ride"', 'id="modes"', 'id="stability"', 'id="channels"', 'id="files"'):
        assert section in page


def test_ride_values_equal_the_model_api(run):
    """The job's chain adds nothing to the numbers: ride_run on the same road gives the same values, bit for bit."""
    from roadload import road
    from roadload.models.wheel_loader import build_wheel_loader, load_wheel_loader, ride_run

    _, summary = run
    spec = load_wheel_loader(MODEL)
    profile = road.iso8608("D", length=20.0, dx=0.05, seed=4, track_width=spec.track)
    rows = {r["key"]: r for r in summary["wheel_loader"]["ride"].values()}
    for key, suspended in (("unsuspended_unloaded", False), ("suspended_constant_mass_unloaded", True)):
        direct = ride_run(build_wheel_loader(spec, suspended=suspended), profile, 10.0 / 3.6, step=0.004,
                          duration=1.5).values
        assert {k: rows[key][k] for k in direct} == direct


def test_summary_aw_is_iso2631_of_the_seat_files(run):
    """a_w per axis recomputed from each seat Parquet file (ISO 2631-1 weightings) equals the summary's.
    Tolerance 1e-9 relative: float64 files, the same evaluation."""
    from roadload import comfort
    from roadload.signals._readers import read_parquet

    out, summary = run
    for row in summary["wheel_loader"]["ride"].values():
        sig = read_parquet(out / f"seat_{row['key']}_10kmh.parquet")
        metrics = comfort.evaluate(sig.select(["ax", "ay", "az"]), axes={"x": "ax", "y": "ay", "z": "az"})
        for axis in ("x", "y", "z"):
            assert metrics.axes[axis].aw == pytest.approx(row[f"aw_{axis}"], rel=1e-9)


def test_suspension_lowers_seat_vibration_as_rehnberg_reports(run):
    """[Rehnberg2008] (abstract, sec. 5): axle suspension reduces the vertical and longitudinal seat
    levels greatly. Threshold 0.6 of the unsuspended as in tests/test_models_wheel_loader_ride.py
    (a ~0.9 Hz suspension against ~2.4 Hz tyres); the ratio shown is suspended / unsuspended."""
    _, summary = run
    (pair,) = summary["wheel_loader"]["suspended_vs_unsuspended"].values()
    assert pair["load"] == "unloaded" and pair["speed_kmh"] == 10.0
    assert pair["aw_z_ratio"] == pytest.approx(pair["aw_z_suspended"] / pair["aw_z_unsuspended"], rel=1e-15)
    assert pair["aw_z_ratio"] < 0.6 and pair["aw_x_ratio"] < 0.6


def test_olley_verdicts_follow_the_reported_frequencies(run):
    from roadload.vehicle import olley_check

    _, summary = run
    for m in summary["wheel_loader"]["modes"].values():
        rules = olley_check(m["bounce_hz"], m["pitch_hz"], roll_frequency=m["roll_hz"])
        assert [(r.name, r.passed) for r in rules] == [(r["name"], r["passed"]) for r in m["olley"]]
        assert m["stability"]["searched_kmh"] == pytest.approx(60.0)


def test_variant_keys_name_the_standard_variants():
    from roadload.models.wheel_loader import VARIANT_KEYS, load_wheel_loader, standard_variants, variant_key

    assert tuple(variant_key(label) for label in standard_variants(load_wheel_loader(MODEL))) == VARIANT_KEYS


def test_cli_ride_is_the_same_chain(run, tmp_path):
    """``roadload wheel-loader ride`` with the options of the tiny job: the same ride and modes."""
    _, summary = run
    out = tmp_path / "cli"
    assert main(["wheel-loader", "ride", "--model", str(MODEL), "--out", str(out), "--length", "20", "--seed", "4",
                 "--speeds", "10", "--duration", "1.5", "--quiet"]) == 0
    cli = json.loads((out / "summary.json").read_text())
    rows = {r["key"]: r for r in cli["wheel_loader"]["ride"].values()}
    for row in summary["wheel_loader"]["ride"].values():
        assert rows[row["key"]] == row
    assert len(rows) == 6  # the command runs every standard variant
    assert (out / "report.html").is_file()


@pytest.mark.parametrize(("change", "words"), [
    ({"speed": "speed = 3.0\n"}, "source.speed is not used by a wheel-loader model"),
    ({"variants": 'variants = ["unsuspended", "suspended_constant_mass_unloaded"]\n'}, "unsuspended_unloaded"),
    ({"speeds_kmh": "speeds_kmh = []\n"}, "model.speeds_kmh"),
    ({"rainflow": '[outputs]\nrainflow = ["az"]\n'}, "outputs.rainflow"),
])
def test_bad_wheel_loader_job_is_one_clear_error(tmp_path, capsys, change, words):
    text = TINY.read_text().replace('file = "../../../', f'file = "{ROOT.as_posix()}/')
    (key, line), = change.items()
    if key == "speed":
        text = text.replace("rate = 250.0\n", "rate = 250.0\n" + line)
    elif key == "rainflow":
        text += line
    else:
        text = "\n".join(ln for ln in text.splitlines() if not ln.startswith(f"{key} =")) + "\n"
        text = text.replace('kind = "wheel_loader"\n', f'kind = "wheel_loader"\n{line}')
    job = tmp_path / "bad.toml"
    job.write_text(text)
    assert main(["run", str(job), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert words in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()


def test_bundled_example_job_is_valid():
    """examples/wheel_loader_ride.toml loads (its run, minutes long, is the tiny job's chain at full size)."""
    from roadload.jobs import load_job

    job = load_job(ROOT / "examples" / "wheel_loader_ride.toml")
    assert job.model.kind == "wheel_loader" and job.source.speed is None
    assert job.resolve(job.model.file).resolve() == MODEL


def test_batch_table_has_the_ride_values(run, tmp_path):
    """`roadload batch` over a wheel-loader job: its row holds each run's seat values, equal to summary.json's."""
    import pandas as pd

    _, summary = run
    assert main(["batch", str(TINY), "--out", str(tmp_path / "b"), "--workers", "1"]) == 0
    (row,) = pd.read_csv(tmp_path / "b" / "summary.csv").to_dict(orient="records")
    for run_name, values in summary["wheel_loader"]["ride"].items():
        assert row[f"wheel_loader.ride.{run_name}.aw_z"] == pytest.approx(values["aw_z"], rel=1e-12)
