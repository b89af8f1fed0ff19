"""``roadload road generate`` and ``roadload road iri``: results written, exit 0; bad input exit 2.

The numbers written are checked against the library calls they stand for (which are checked
against outside sources in the other road tests).
"""

import json
from pathlib import Path

import numpy as np
import pytest

from roadload import road
from roadload.cli import main
from roadload.road._io import read_xz

DATA = Path(__file__).parent / "data" / "iri"


def test_generate_writes_profile_summary_and_plot(tmp_path):
    out = tmp_path / "gen"
    assert main(["road", "generate", "--class", "C", "--length", "500", "--dx", "0.05", "--seed", "1",
                 "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["road_class"] == "C" and summary["classified_as"] == "C"
    assert summary["gd_n0_target_m3"] == pytest.approx(256e-6)
    prof = read_xz(out / "profile.csv")
    expected = road.iso8608("C", length=500.0, dx=0.05, seed=1)
    np.testing.assert_allclose(prof.z_left, expected.z_left, rtol=1e-9, atol=1e-15)
    assert summary["iri_m_per_km"] == pytest.approx(road.iri(expected), rel=1e-6)
    assert (out / "psd.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_iri_writes_segments_summary_and_plot(tmp_path):
    out = tmp_path / "iri"
    assert main(["road", "iri", str(DATA / "profile_1.txt"), "--segment", "100", "--out", str(out)]) == 0
    summary = json.loads((out / "iri.json").read_text())
    expected = road.iri(read_xz(DATA / "profile_1.txt"), segment=100.0)
    assert summary["tracks"]["left"]["overall_m_per_km"] == pytest.approx(expected.overall, rel=1e-12)
    rows = (out / "iri.csv").read_text().splitlines()
    assert rows[0] == "start_m,end_m,length_m,iri_left_m_per_km" and len(rows) == 1 + expected.iri.size
    assert float(rows[1].split(",")[3]) == pytest.approx(expected.iri[0], rel=1e-5)
    last = summary["tracks"]["left"]["segments"][-1]
    assert last["length_m"] == pytest.approx(last["end_m"] - last["start_m"], rel=1e-12)
    assert (out / "iri.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_bad_input_exits_2_and_leaves_no_results(tmp_path, capsys):
    out = tmp_path / "bad"
    assert main(["road", "generate", "--class", "Q", "--length", "500", "--dx", "0.05", "--seed", "1",
                 "--out", str(out)]) == 2
    assert "road class 'Q'" in capsys.readouterr().err
    assert main(["road", "generate", "--class", "C", "--length", "-5", "--dx", "0.05", "--seed", "1",
                 "--out", str(out)]) == 2
    assert main(["road", "iri", str(tmp_path / "missing.txt"), "--out", str(out)]) == 2
    bad = tmp_path / "irregular.txt"
    bad.write_text("0 0\n0.25 1\n0.5 2\n0.9 3\n1.0 4\n")
    assert main(["road", "iri", str(bad), "--out", str(out)]) == 2
    assert "irregular spacing at sample 3" in capsys.readouterr().err
    assert main(["road", "iri", str(DATA / "profile_1.txt"), "--segment", "0", "--out", str(out)]) == 2
    assert not out.exists()


def test_classify_writes_the_class_of_a_profile_file(tmp_path):
    """A generated class D profile written to CSV reads back as class D through the command."""
    from roadload.road._io import write_xz

    path = tmp_path / "d.csv"
    write_xz(path, road.iso8608("D", length=500.0, dx=0.05, seed=3))
    out = tmp_path / "cls"
    assert main(["road", "classify", str(path), "--out", str(out)]) == 0
    summary = json.loads((out / "classification.json").read_text())
    assert summary["tracks"]["left"]["road_class"] == "D"
    assert (out / "psd.png").exists()
    assert main(["road", "classify", str(tmp_path / "none.csv"), "--out", str(out)]) == 2
