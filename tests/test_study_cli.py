"""`roadload study` and `roadload batch` through the command line: results folder, journal,
resume without new evaluations, one-line errors."""

from __future__ import annotations

import json
import re
import sqlite3
from pathlib import Path

import pandas as pd

from roadload.cli import main

SMALL = Path(__file__).parent / "data" / "study" / "small_hardpoint.toml"


def test_study_command_writes_journal_results_and_plots(tmp_path, capsys):
    out = tmp_path / "study"
    assert main(["study", str(SMALL), "--out", str(out), "--workers", "1", "--quiet"]) == 0
    # the closing lines: every output with its unit, and the best hardpoints against the baseline
    said = capsys.readouterr().out
    assert re.search(r"bumper_load: \S+ -> \S+ N\n", said) and re.search(r"toe_error: \S+ -> \S+ arcmin\^2", said)
    assert re.search(r"lca_outer\.y: \S+ -> \S+ mm", said) and re.search(r"tierod_outer\.z: \S+ -> \S+ mm", said)
    results = out / "results"
    for name in ("evaluations.csv", "evaluations.parquet", "convergence.csv", "before_after.csv", "summary.json",
                 "plots/convergence.png"):
        assert (results / name).is_file(), name
    table = pd.read_csv(results / "evaluations.csv")
    with sqlite3.connect(out / "journal.sqlite") as db:
        assert db.execute("SELECT COUNT(*) FROM evaluations").fetchone()[0] == len(table)
    convergence = pd.read_csv(results / "convergence.csv")
    assert len(convergence) == 6 and (convergence["g0"] <= 0).all()
    summary = json.loads((results / "summary.json").read_text())
    assert summary["best"]["outputs"]["toe_error"] <= 30
    # a second run of the finished study evaluates nothing new: every design is in the journal
    stamp = (out / "journal.sqlite").stat().st_size
    assert main(["study", str(SMALL), "--out", str(out), "--workers", "1", "--quiet"]) == 0
    assert len(pd.read_csv(results / "evaluations.csv")) == len(table)
    assert (out / "journal.sqlite").stat().st_size == stamp


def test_study_command_bad_input_is_one_line_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(SMALL.read_text().replace('upper = 30.0', 'uper = 30.0'))
    assert main(["study", str(bad), "--out", str(tmp_path / "o"), "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert "constraints.0" in err and "uper" in err
    assert main(["study", str(tmp_path / "missing.toml"), "--workers", "1"]) == 2


def test_batch_command_serial(tmp_path):
    job = tmp_path / "road.toml"
    job.write_text('name = "r"\n[source]\nkind = "road"\nlength = 50.0\nspeed = 20.0\nrate = 200.0\n'
                   '[outputs]\nplots = false\n')
    assert main(["batch", str(job), "--out", str(tmp_path / "b"), "--workers", "1"]) == 0
    table = pd.read_csv(tmp_path / "b" / "summary.csv")
    assert list(table["status"]) == ["ok"] and (tmp_path / "b" / "road" / "summary.json").is_file()


def test_bundled_example_study(tmp_path):
    """examples/studies/dw_bump_steer.toml end to end: DOE + Morris rank the six hardpoint
    coordinates, the GA moves the two first-ranked, the bumper load falls with the toe error
    within its budget, and the bumper's life (the quasi-static life table) rises."""
    root = Path(__file__).resolve().parents[1]
    out = tmp_path / "dw"
    assert main(["study", str(root / "examples" / "studies" / "dw_bump_steer.toml"), "--out", str(out),
                 "--workers", "1", "--quiet"]) == 0
    summary = json.loads((out / "results" / "summary.json").read_text())
    assert len(summary["selected"]) == 2 and len(summary["ranking"]) == 6
    before_after = pd.read_csv(out / "results" / "before_after.csv").set_index("output")
    assert before_after.loc["bumper_load", "after"] < before_after.loc["bumper_load", "before"]
    assert before_after.loc["toe_error", "after"] <= 30.0
    assert before_after.loc["bumper_life_hours", "after"] > before_after.loc["bumper_life_hours", "before"]
    life = pd.read_csv(out / "results" / "life_table.csv")
    assert list(life["element"]) == ["bumper_life"]
    assert life["life_after_h"].iloc[0] == before_after.loc["bumper_life_hours", "after"]


def test_study_writes_its_report_when_it_ends_and_on_resume(tmp_path):
    """OUT/results/report.html is there when `roadload study` returns: the page `roadload report`
    builds from the same folder (byte for byte), after a first run and after a resumed one (the
    journal cut back to its first half, so the resumed study evaluates again what was lost; the
    wall times of those differ, so the two pages differ in the files' sizes only)."""
    out = tmp_path / "study"
    page = out / "results" / "report.html"
    for resumed in (False, True):
        if resumed:
            with sqlite3.connect(out / "journal.sqlite") as db:
                total = db.execute("SELECT COUNT(*) FROM evaluations").fetchone()[0]
                db.execute("DELETE FROM evaluations WHERE seq >= ?", (total // 2,))
            page.unlink()
        assert main(["study", str(SMALL), "--out", str(out), "--workers", "1", "--quiet"]) == 0
        written = page.read_bytes()
        assert b'id="study"' in written and b'id="convergence"' in written
        assert main(["report", str(out), "--quiet"]) == 0
        assert page.read_bytes() == written
    with sqlite3.connect(out / "journal.sqlite") as db:
        assert db.execute("SELECT COUNT(*) FROM evaluations").fetchone()[0] == total
