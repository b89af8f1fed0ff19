"""Schedules: four corners and three laps in one job, checked against the single-corner single-lap jobs.

The outside checks: Palmgren-Miner damage is additive (SuspensionFatigueOpt, eq. 2), so a schedule's
total per corner and channel must equal the sum of the same laps run one by one as ordinary jobs
(the independent path: one job file per lap, ``roadload.jobs.run``); the tolerance 1e-12 relative is
the round-off of adding three numbers (math.fsum against a plain sum), nothing more. Peaks are the
maximum over the laps' own summaries. A right corner is the left mirrored (y -> -y): driven by the
same record, its force magnitudes, and so their damage, equal the left's (mirror symmetry). The two
sides are solved separately, each to the integrator's Newton tolerance (model.newton_tol = 1e-8 of the
largest force): the forces agree to 1e-8 of the largest force, and pseudo-damage, a sum of ranges to
the power k = 5, to k times that, 5e-8 relative.

The lap files are made here by the documented generator (examples/data/make_belgian_block_example.py,
fixed seeds) and must equal the bundled ones.
"""

from __future__ import annotations

import importlib.util
import json
import math
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from roadload import jobs, signals
from roadload._io import tomllib
from roadload.cli import main
from roadload.errors import InputError, Interrupted
from roadload.jobs import _schedule_run
from roadload.jobs._totals import channel_damage, element_channel, scale_factor, totals

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
CORNERS = ("front_left", "front_right", "rear_left", "rear_right")
LAPS = ("lap_01", "lap_02", "lap_03")


def _generator():
    spec = importlib.util.spec_from_file_location("make_bb", EXAMPLES / "data" / "make_belgian_block_example.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def example(tmp_path_factory):
    """The bundled example's job and models in a tmp folder, its lap files made by the generator."""
    base = tmp_path_factory.mktemp("schedule")
    shutil.copy(EXAMPLES / "four_corner_laps.toml", base / "four_corner_laps.toml")
    shutil.copytree(EXAMPLES / "models", base / "models")
    _generator().write_laps(base / "data" / "laps", laps=3)
    return base


@pytest.fixture(scope="module")
def ran(example):
    """The four-corner, three-lap job in one command (serially: the pieces are the same on Dask, see below)."""
    out = example / "out"
    assert main(["run", str(example / "four_corner_laps.toml"), "--out", str(out), "--workers", "1", "--quiet"]) == 0
    return out, json.loads((out / "summary.json").read_text())


def test_generated_laps_equal_the_bundled_ones(example):
    for lap in (1, 2, 3):
        made = signals.read(example / "data" / "laps" / f"belgian_block_lap{lap}.rsp")
        bundled = signals.read(EXAMPLES / "data" / "laps" / f"belgian_block_lap{lap}.rsp")
        assert made.names == bundled.names and made.rate == bundled.rate == 400.0
        # int16 counts times a scale written with 16 digits: equal to the last digit of the scale
        np.testing.assert_allclose(made.data, bundled.data, rtol=1e-12, atol=0.0)


def test_four_corners_three_laps_damage_per_corner_channel_and_lap(ran):
    out, summary = ran
    assert list(summary["damage"]) == list(CORNERS)
    for corner in CORNERS:
        channels = summary["damage"][corner]
        assert len(channels) == 3 and all("." in name for name in channels)  # element.channel
        for name, row in channels.items():
            assert list(row["per_lap"]) == list(LAPS)
            # each lap's figure is that lap's own summary's (read back from its folder)
            for lap in LAPS:
                own = json.loads((out / corner / lap / "summary.json").read_text())
                key = next(k for k in own["rainflow"]["channels"] if element_channel(k, own) == name)
                assert row["per_lap"][lap] == channel_damage(own["rainflow"]["channels"][key])[1]
            assert row["total"] == pytest.approx(sum(row["per_lap"].values()), rel=1e-12)
            assert row["scaled"] == pytest.approx(row["total"] * 40 / 3, rel=1e-12)
            assert row["worst_lap"] == max(row["per_lap"], key=row["per_lap"].get)
    assert summary["schedule"]["scaling"]["factor"] == pytest.approx(40 / 3, rel=1e-15)
    assert "40 laps" in summary["schedule"]["scaling"]["statement"]
    table = (out / "damage.csv").read_text().splitlines()
    assert len(table) == 1 + 4 * 3 * (3 + 2)  # header, per corner and channel: 3 laps, total, scaled
    assert (out / "report.html").is_file() and not _schedule_run.work_folder(out).exists()


def test_peaks_are_the_largest_over_the_laps(ran):
    out, summary = ran
    for corner in CORNERS:
        laps = {lap: json.loads((out / corner / lap / "summary.json").read_text()) for lap in LAPS}
        for name in ("lca_outer.magnitude", "tierod.axial") if corner.startswith("front") else ("tierod.axial",):
            element, channel = name.split(".")
            values = {lap: s["channels"][f"loads_{element}"][channel]["peak"] for lap, s in laps.items()}
            row = summary["peaks"][corner][name]
            assert row["peak"] == max(values.values()) and row["lap"] == max(values, key=values.get)


def _single_job(folder: Path, lap: int, channels: str, side: str) -> Path:
    """The example's job file cut to one corner on one lap: its sections before [corners.*], one file, the
    corner's channels and side (so the single jobs count what the schedule counts, with its curves)."""
    text = (folder / "four_corner_laps.toml").read_text()
    text = text[:text.index("[corners.")]
    text = re.sub(r"^files = .*$", f'file = "data/laps/belgian_block_lap{lap}.rsp"', text, flags=re.M)
    text = re.sub(r"^channels = .*$", f"channels = {channels}", text, count=1, flags=re.M)
    path = folder / f"single_lap{lap}_{side}.toml"
    path.write_text(text.replace("[model]\n", f'[model]\nside = "{side}"\n', 1))
    return path


def test_lap_sums_equal_the_single_lap_runs(example, ran):
    """The mirrored front-right corner, each lap run alone as an ordinary job file: the sums agree to 1e-12."""
    _, summary = ran
    singles = []
    for lap in (1, 2, 3):
        job = _single_job(example, lap, '{ x = "fr_acc_x", y = "fr_acc_y", z = "fr_acc_z" }', "right")
        singles.append(json.loads((jobs.run(job, example / f"single_{lap}") / "summary.json").read_text()))
    for name, row in summary["damage"]["front_right"].items():
        alone = []
        for s in singles:
            key = next(k for k in s["rainflow"]["channels"] if element_channel(k, s) == name)
            alone.append(channel_damage(s["rainflow"]["channels"][key])[1])
        assert row["total"] == pytest.approx(sum(alone), rel=1e-12), name


def test_a_right_corner_on_the_left_record_mirrors_the_left(example, tmp_path):
    """Mirror symmetry: both sides driven by the same record give the same force magnitudes and damage."""
    job = example / "mirror.toml"
    text = _single_job(example, 1, '{ x = "fl_acc_x", y = "fl_acc_y", z = "fl_acc_z" }', "left").read_text()
    job.write_text(text + '\n[corners.left]\nside = "left"\n\n[corners.right]\nside = "right"\n')
    out = jobs.run(job, tmp_path / "mirror")
    summary = json.loads((out / "summary.json").read_text())
    for name, row in summary["damage"]["left"].items():
        assert summary["damage"]["right"][name]["total"] == pytest.approx(row["total"], rel=5 * 1e-8)
    left = signals.read(out / "left" / "loads_lca_outer.parquet")
    right = signals.read(out / "right" / "loads_lca_outer.parquet")
    scale = float(np.max(left["magnitude"]))
    for channel, sign in (("fx", 1.0), ("fy", -1.0), ("fz", 1.0)):
        np.testing.assert_allclose(right[channel], sign * left[channel], rtol=0, atol=1e-8 * scale)


def _bad(example: Path, text: str, name: str) -> Path:
    path = example / name
    path.write_text((example / "four_corner_laps.toml").read_text().replace(*text.split(" => ")))
    return path


def test_a_missing_channel_is_named_before_anything_runs(example, tmp_path, capsys):
    job = _bad(example, 'rr_acc_z" } => rr_acc_q" }', "bad_channel.toml")
    with pytest.raises(InputError, match=r"\[corners.rear_right\]: channel 'rr_acc_q' is not in 'data/laps/"
                                         r"belgian_block_lap1.rsp' \(did you mean 'rr_acc_z'\?"):
        jobs.load_schedule(job)
    assert main(["run", str(job), "--out", str(tmp_path / "out"), "--workers", "1", "--quiet"]) == 2
    assert "rr_acc_q" in capsys.readouterr().err
    assert not (tmp_path / "out").exists() and not _schedule_run.work_folder(tmp_path / "out").exists()


def test_a_missing_corner_file_and_an_empty_glob_are_named(example, tmp_path):
    job = _bad(example, '[corners.rear_left] => [corners.rear_left]\nfile = ["data/laps/lap1.rsp", '
                        '"data/laps/lap2.rsp", "data/laps/none.rsp"]', "bad_file.toml")
    with pytest.raises(InputError, match=r"\[corners.rear_left\]: measurement file 'data/laps/lap1.rsp' does "
                                         "not exist"):
        jobs.load_schedule(job)
    job = _bad(example, 'belgian_block_lap*.rsp => track_day_*.rsp', "empty_glob.toml")
    with pytest.raises(InputError, match=r"files = 'data/laps/track_day_\*.rsp' matches no file"):
        jobs.load_schedule(job)
    job = _bad(example, 'side = "right"\nchannels = { x = "fr => side = "rigth"\nchannels = { x = "fr',
               "bad_side.toml")
    with pytest.raises(InputError, match=r"corners.front_right.side"):
        jobs.load_schedule(job)


def test_laps_sort_by_number_and_a_listed_file_keeps_its_place(tmp_path):
    from roadload.jobs._schedule import lap_files

    for name in ("lap10.rsp", "lap2.rsp", "lap1.rsp"):
        (tmp_path / name).write_bytes(b"")
    assert lap_files(None, "lap*.rsp", tmp_path, "[source]") == ["lap1.rsp", "lap2.rsp", "lap10.rsp"]
    assert lap_files(["lap10.rsp", "lap1.rsp"], None, tmp_path, "[source]") == ["lap10.rsp", "lap1.rsp"]
    with pytest.raises(InputError, match="more than once"):
        lap_files(["lap1.rsp", "lap1.rsp"], None, tmp_path, "[source]")


def _two_by_two(example: Path) -> Path:
    """The example cut to the front corners on laps 1 and 2 (given as a list)."""
    job = _bad(example, 'files = "data/laps/belgian_block_lap*.rsp" => file = ["data/laps/belgian_block_lap1.rsp", '
                        '"data/laps/belgian_block_lap2.rsp"]', "two_laps.toml")
    text = job.read_text()
    job.write_text(text[:text.index("[corners.rear_left]")] + text[text.index("[schedule]"):])
    return job


def _same_laps(summary: dict, full: dict) -> None:
    for corner, channels in summary["damage"].items():
        for name, row in channels.items():
            assert row["per_lap"] == {lap: full["damage"][corner][name]["per_lap"][lap] for lap in row["per_lap"]}


def test_an_interrupted_schedule_leaves_no_folder_and_resumes_its_finished_laps(example, ran, tmp_path, monkeypatch):
    job, out = _two_by_two(example), tmp_path / "out"
    real, ran_now = _schedule_run.run_pieces, []

    def stop_after_two(work, chunk):
        if len(ran_now) == 2:
            raise Interrupted(130)
        ran_now.extend(p.folder for p in chunk)
        return real(work, chunk)

    monkeypatch.setattr(_schedule_run, "run_pieces", stop_after_two)
    with pytest.raises(Interrupted):
        jobs.run(job, out)
    assert not out.exists()  # nothing half-written where the results go
    assert [p.name for p in out.parent.iterdir() if p.name.startswith(".out")] == [".out.pieces"]
    finished = list(ran_now)
    ran_now.clear()
    monkeypatch.setattr(_schedule_run, "run_pieces", lambda work, chunk: (ran_now.extend(p.folder for p in chunk),
                                                                          real(work, chunk))[1])
    jobs.run(job, out)
    assert len(finished) == 2
    assert sorted(ran_now + finished) == sorted(f"{c}/{lap}" for c in CORNERS[:2] for lap in LAPS[:2])
    _same_laps(json.loads((out / "summary.json").read_text()), ran[1])
    # a finished results folder is resumed from too: a changed lap file runs that lap's pieces only
    ran_now.clear()
    lap2 = example / "data" / "laps" / "belgian_block_lap2.rsp"
    lap2.write_bytes(lap2.read_bytes())  # same data, a new time: its pieces are no longer known
    jobs.run(job, out)
    assert sorted(ran_now) == sorted(f"{c}/lap_02" for c in CORNERS[:2])
    assert not _schedule_run.work_folder(out).exists()


def test_scaling_is_stated():
    assert scale_factor({}, 3) == (1.0, "damage of the 3 laps as run, not scaled ([schedule] repeats, laps or "
                                        "distance_km would scale it)")
    assert scale_factor({"repeats": 10}, 3)[0] == 10.0
    factor, statement = scale_factor({"distance_km": 1000.0, "lap_length_km": 2.5}, 4)
    assert factor == 100.0 and "scaled to 1000 km" in statement and "4 x 2.5 km = 10 km" in statement


def test_totals_read_the_damage_of_named_element_channels_first():
    """The named-channel summary (an S-N curve per channel: ``damage``) is summed, not its pseudo-damage;
    a summary of bare channel names sums ``pseudo_damage``, named by the element the run counted."""
    named = {"rainflow": {"channels": {"lca_outer.magnitude": {
        "unit": "N", "cycles": 10.0, "largest_range": 5.0, "pseudo_damage": 7.0, "sn": "steel_joint",
        "damage": 0.25, "life_repeats": 4.0, "del": {"n_eq": 1e6, "range": 3.0}}}}, "channels": {}}
    named["rainflow"]["channels"]["lca_outer.magnitude"]["life_repeats"] = 0.8 / 0.25  # relative Miner, a = 0.8
    second = json.loads(json.dumps(named))
    second["rainflow"]["channels"]["lca_outer.magnitude"].update(damage=0.5, life_repeats=0.8 / 0.5)
    damage, _ = totals({("fl", "a"): named, ("fl", "b"): second}, ["fl"], ["a", "b"], 2.0)
    row = damage["fl"]["lca_outer.magnitude"]
    assert row["kind"] == "damage" and row["total"] == 0.75 and row["scaled"] == 1.5
    assert row["worst_lap"] == "b" and math.isclose(row["life"], 0.8 / 1.5)
    bare = {"rainflow": {"channels": {"magnitude": {"cycles": 1.0, "largest_range": 2.0, "pseudo_damage": 3.0}}},
            "channels": {"wheel_center_displacement": {"wheel_center_z": {"unit": "m", "peak": 0.01}},
                         "loads_uca_outer": {"magnitude": {"unit": "N", "peak": 100.0}}}}
    damage, peaks = totals({("fl", "a"): bare}, ["fl"], ["a"], 1.0)
    assert damage["fl"]["uca_outer.magnitude"]["kind"] == "pseudo_damage"
    assert damage["fl"]["uca_outer.magnitude"]["unit"] == "N"
    assert peaks["fl"]["uca_outer.magnitude"] == {"unit": "N", "peak": 100.0, "lap": "a", "per_lap": {"a": 100.0}}


def test_batch_writes_the_schedule_report_with_the_jobs_as_laps(example, ran, tmp_path):
    """`roadload batch` of the three single-lap jobs of the front-right corner: its totals are the schedule's."""
    paths = [_single_job(example, lap, '{ x = "fr_acc_x", y = "fr_acc_y", z = "fr_acc_z" }', "right")
             for lap in (1, 2, 3)]
    out = tmp_path / "batch"
    assert main(["batch", *map(str, paths), "--out", str(out), "--workers", "1"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["schedule"]["kind"] == "batch" and list(summary["damage"]) == ["jobs"]
    for name, row in ran[1]["damage"]["front_right"].items():
        batch = summary["damage"]["jobs"][name]
        assert list(batch["per_lap"]) == [p.stem for p in paths]
        assert batch["total"] == pytest.approx(row["total"], rel=1e-12)
    assert (out / "report.html").is_file() and (out / "damage.csv").is_file() and (out / "summary.csv").is_file()


@pytest.mark.slow  # a local cluster's start and its workers' first compile
def test_the_pieces_on_dask_workers_give_the_serial_results(example, ran, tmp_path):
    """Two corners on two laps on a 2-process local cluster reached through its address, as --scheduler does:
    the same damage and peaks, bit for bit, as the serial run of the same pieces."""
    from distributed import LocalCluster

    job = _two_by_two(example)
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    try:
        assert main(["run", str(job), "--out", str(tmp_path / "dask"), "--scheduler", cluster.scheduler_address,
                     "--quiet"]) == 0
    finally:
        cluster.close()
    dask = json.loads((tmp_path / "dask" / "summary.json").read_text())
    assert list(dask["damage"]) == ["front_left", "front_right"]
    _same_laps(dask, ran[1])


def test_a_misspelt_corner_key_is_named_with_the_closest_valid_one(example):
    job = _bad(example, 'side = "right"\nchannels = { x = "fr => sidee = "right"\nchannels = { x = "fr',
               "typo_side.toml")
    with pytest.raises(InputError, match=r"key 'corners.front_right.sidee' is unknown: did you mean 'side'\?"):
        jobs.load_schedule(job)


def test_flip_names_only_measured_axes(tmp_path):
    job = tmp_path / "flip.toml"
    job.write_text('[source]\nkind = "measurement"\nfile = "a.csv"\nchannels = { z = "az" }\nflip = ["y"]\n')
    with pytest.raises(InputError, match="flip names the ax"):
        jobs.load_job(job)


def test_the_report_is_built_from_the_folder_alone(ran, tmp_path):
    """`roadload report` on a copy of the folder (elsewhere) writes the page the run wrote, byte for byte."""
    out, _ = ran
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    (copy / "report.html").unlink()
    assert main(["report", str(copy), "--quiet"]) == 0
    assert (copy / "report.html").read_bytes() == (out / "report.html").read_bytes()


def test_a_corner_may_count_its_own_channels_and_a_top_level_typo_is_named(example):
    job = _bad(example, 'model = "models/rear_five_link.toml" => model = "models/rear_five_link.toml"\n'
                        'rainflow = ["wheel_center_z"]', "own_rainflow.toml")
    schedule = jobs.load_schedule(job)
    counted = {p.corner: p.job.outputs.rainflow for p in schedule.pieces}
    assert counted["rear_left"] == counted["rear_right"] == ["wheel_center_z"]
    assert counted["front_left"] == tomllib.loads(job.read_text())["outputs"]["rainflow"]
    job = _bad(example, "[schedule] => [schedul]", "typo_schedule.toml")
    with pytest.raises(InputError, match=r"key 'schedul' is unknown: did you mean 'schedule'\?"):
        jobs.load_schedule(job)


def test_streamed_laps_sum_as_the_in_memory_ones(example, tmp_path):
    """The front-left corner's two laps through the streamed chain ([outputs] block = 2 s) and in memory (both at
    the record's rate, as a stream integrates): each lap's damage agrees within the streamed chain's own bound
    (tests/test_streaming.py: loads within 1e-6 of their peak) times the S-N slope k = 5 that a range's relative
    error is raised to in the damage, 5e-6; the sums alike."""
    text = _two_by_two(example).read_text().replace("rate = 1000.0\n", "")
    text = text[:text.index("[corners.front_right]")] + text[text.index("[schedule]"):]
    summaries = {}
    for how, extra in (("memory", ""), ("streamed", "block = 2.0\n")):
        job = example / f"{how}.toml"
        job.write_text(text.replace("[outputs]\n", f"[outputs]\n{extra}", 1))
        summaries[how] = json.loads((jobs.run(job, tmp_path / how) / "summary.json").read_text())
    assert "streaming" in json.loads((tmp_path / "streamed" / "front_left" / "lap_01" / "summary.json").read_text())
    for name, row in summaries["streamed"]["damage"]["front_left"].items():
        memory = summaries["memory"]["damage"]["front_left"][name]
        for lap, value in row["per_lap"].items():
            assert value == pytest.approx(memory["per_lap"][lap], rel=5e-6), (name, lap)
        assert row["total"] == pytest.approx(memory["total"], rel=5e-6)
