"""`roadload rainflow`: results folder contents, damage consistent with the library, exit codes."""

import json

import numpy as np
import pandas as pd
import pytest

from roadload import fatigue
from roadload.cli import main


@pytest.fixture()
def load_file(tmp_path):
    rng = np.random.default_rng(2)
    t = np.arange(4000) / 1000.0  # a 4 s block at 1 kHz, as in [SuspensionFatigueOpt]
    stress = 80.0 * np.sin(2 * np.pi * 3 * t) + 20.0 * rng.normal(size=t.size)  # MPa
    path = tmp_path / "bumper.csv"
    pd.DataFrame({"time [s]": t, "stress [MPa]": stress}).to_csv(path, index=False)
    return path, stress * 1e6


def test_rainflow_command_writes_matrix_damage_plot(load_file, tmp_path):
    """Exit 0; the JSON damage equals the library's on the SI-converted channel (1e-12)."""
    path, stress = load_file
    out = tmp_path / "res"
    code = main(["rainflow", str(path), "--channel", "stress", "--sn", "k=5,sd=50e6,nd=1e6",
                 "--out", str(out), "--residue", "repeat", "--critical", "0.8", "--speed", "20"])
    assert code == 0
    for name in ("cycles.csv", "range_mean.csv", "from_to.csv", "damage.json", "range_mean.png",
                 "from_to.png"):
        assert (out / name).is_file(), name
    summary = json.loads((out / "damage.json").read_text())
    cycles = fatigue.rainflow(stress, residue="repeat")
    d = fatigue.damage(cycles, fatigue.SNCurve(k=5, sd=50e6, nd=1e6))
    assert summary["damage"]["damage_per_block"] == pytest.approx(d, rel=1e-12)
    assert summary["damage"]["block_duration_s"] == pytest.approx(4.0)
    assert summary["damage"]["life_hours"] == pytest.approx(0.8 / d * 4.0 / 3600.0, rel=1e-12)
    matrix = pd.read_csv(out / "from_to.csv", index_col=0)
    assert matrix.to_numpy().sum() == pytest.approx(cycles.total_count)
    assert summary["unit"] == "Pa"


@pytest.mark.parametrize("args, message", [
    (["--channel", "strain"], "no channel 'strain'"),
    (["--channel", "stress", "--sn", "k=5,sd=50e6"], "missing nd"),
    (["--channel", "stress", "--method", "fast"], "method"),
    (["--channel", "stress", "--sn", "preset=nope"], "unknown"),
])
def test_bad_input_is_exit_2(load_file, tmp_path, capsys, args, message):
    path, _ = load_file
    assert main(["rainflow", str(path), "--out", str(tmp_path / "r"), *args]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_missing_file_and_bad_numbers_exit_2(tmp_path, capsys):
    assert main(["rainflow", str(tmp_path / "none.csv"), "--channel", "x"]) == 2
    bad = tmp_path / "bad.csv"
    bad.write_text("time,x\n0,1\n0.001,oops\n0.002,3\n")
    assert main(["rainflow", str(bad), "--channel", "x", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "none.csv" in err and "line 3" in err and "'oops' is not a number" in err


def test_reads_through_signals_read_in_si(tmp_path):
    """The command reads with roadload.signals.read, which converts units once at the edge: a
    stress channel written in MPa gives the damage of the same history in Pa."""
    stress_mpa = 60.0 * np.sin(2 * np.pi * np.arange(2000) / 100.0)
    path = tmp_path / "run.csv"
    rows = "\n".join(f"{i / 500.0:.6f},{v:.12g}" for i, v in enumerate(stress_mpa))
    path.write_text("time [s],stress [MPa]\n" + rows + "\n")
    out = tmp_path / "r"
    assert main(["rainflow", str(path), "--channel", "stress", "--sn", "k=5,sd=50e6,nd=1e6",
                 "--out", str(out), "--residue", "repeat"]) == 0
    summary = json.loads((out / "damage.json").read_text())
    d = fatigue.damage(fatigue.rainflow(stress_mpa * 1e6, residue="repeat"), fatigue.SNCurve(5, 50e6, 1e6))
    assert summary["damage"]["damage_per_block"] == pytest.approx(d, rel=1e-9)
    assert summary["damage"]["block_duration_s"] == pytest.approx(4.0)


def test_mean_stress_option(load_file, tmp_path, capsys):
    """--mean-stress goodman=S_u gives the library's Goodman-corrected damage; a bad name is exit 2."""
    path, stress = load_file
    out = tmp_path / "ms"
    assert main(["rainflow", str(path), "--channel", "stress", "--sn", "k=5,sd=50e6,nd=1e6",
                 "--mean-stress", "goodman=400e6", "--out", str(out)]) == 0
    summary = json.loads((out / "damage.json").read_text())
    d = fatigue.damage(fatigue.rainflow(stress), fatigue.SNCurve(5, 50e6, 1e6),
                       mean_stress=fatigue.Goodman(400e6))
    assert summary["damage"]["damage_per_block"] == pytest.approx(d, rel=1e-12)
    assert main(["rainflow", str(path), "--channel", "stress", "--sn", "k=5,sd=50e6,nd=1e6",
                 "--mean-stress", "soderberg=1", "--out", str(out)]) == 2
    assert "soderberg" in capsys.readouterr().err


@pytest.fixture()
def life_inputs(tmp_path):
    """A 4 s load block at 1 kHz (SuspensionFatigueOpt) with fz in kN and fx in N, and a scalar unit-load
    table in MPa per N for three elements (the third carries no stress)."""
    t = np.arange(4000) / 1000.0
    rng = np.random.default_rng(4)
    fz_kn = np.sin(2 * np.pi * 5 * t) + 0.2 * rng.normal(size=t.size)
    fx_n = 500.0 * np.sin(2 * np.pi * 13 * t)
    loads = tmp_path / "bumper_loads.csv"
    pd.DataFrame({"time [s]": t, "fz [kN]": fz_kn, "fx [N]": fx_n}).to_csv(loads, index=False)
    unit = tmp_path / "unit_loads.csv"
    unit.write_text("element,load,stress [MPa]\n1482,fz,0.010\n1482,fx,0.004\n"
                    "2059,fz,0.020\n2059,fx,0.008\n4993,fz,0\n4993,fx,0\n")
    f_si = np.column_stack([fz_kn * 1e3, fx_n])
    c_si = np.array([[0.010, 0.004], [0.020, 0.008], [0.0, 0.0]]) * 1e6
    return loads, unit, f_si, c_si


def test_fatigue_life_writes_the_element_table(life_inputs, tmp_path):
    """Exit 0; life_table.csv equals fatigue.life_table on the SI-converted loads and MPa -> Pa
    coefficients (rel 1e-12: the same arithmetic, only the CSV round trip of 17 digits); element
    2059 has twice the coefficients of 1482, so on a Basquin line its life is 2^5 shorter."""
    loads, unit, f_si, c_si = life_inputs
    out = tmp_path / "life"
    assert main(["fatigue", "life", "--loads", str(loads), "--influence", str(unit),
                 "--sn", "k=5,sd=20e6,nd=1e6,variant=elementary", "--block-duration", "4",
                 "--critical", "0.8", "--speed", "20", "--out", str(out)]) == 0
    frame = pd.read_csv(out / "life_table.csv", dtype={"element": str})
    table = fatigue.InfluenceTable(("1482", "2059", "4993"), ("fz", "fx"), c_si)
    expected = fatigue.life_table(table, f_si, fatigue.SNCurve.miner("elementary", 5.0, 20e6, 1e6),
                                  block_duration=4.0, rule=fatigue.PalmgrenMiner(critical=0.8),
                                  speed=20.0)
    assert list(frame["element"]) == ["1482", "2059", "4993"]
    np.testing.assert_allclose(frame["damage_per_block"], expected.damage_per_block, rtol=1e-12)
    np.testing.assert_allclose(frame["life_h"][:2], expected.hours[:2], rtol=1e-12)
    np.testing.assert_allclose(frame["life_km"][:2], expected.kilometres[:2], rtol=1e-12)
    assert np.isinf(frame["life_h"][2])
    assert frame["blocks"][0] / frame["blocks"][1] == pytest.approx(2.0**5, rel=1e-9)
    summary = json.loads((out / "life.json").read_text())
    assert summary["shortest_life"]["element"] == "2059"
    assert summary["shortest_life"]["hours"] == pytest.approx(expected.hours[1], rel=1e-12)
    assert summary["block_duration_s"] == 4.0 and summary["load_channels"] == ["fz", "fx"]


def test_fatigue_life_consistent_rule_and_defaults(life_inputs, tmp_path):
    """--rule consistent uses ConsistentMiner; without --block-duration the file's 4 s is used."""
    loads, unit, f_si, c_si = life_inputs
    out = tmp_path / "cons"
    assert main(["fatigue", "life", "--loads", str(loads), "--influence", str(unit),
                 "--sn", "k=5,sd=20e6,nd=1e6", "--rule", "consistent", "--elements", "2059",
                 "--out", str(out)]) == 0
    frame = pd.read_csv(out / "life_table.csv", dtype={"element": str})
    cycles = fatigue.rainflow(f_si @ c_si[1], residue="repeat")
    blocks = fatigue.ConsistentMiner().blocks_to_failure(cycles, fatigue.SNCurve(5.0, 20e6, 1e6))
    assert list(frame["element"]) == ["2059"]
    assert frame["life_h"][0] == pytest.approx(blocks * 4.0 / 3600.0, rel=1e-12)


@pytest.mark.parametrize("change, message", [
    ({"unit": "element,load,stress\n1482,fz,0.01\n1482,mz,0.02\n"}, "no load channel 'mz'"),
    ({"unit": "element,load,stress\n1482,fz,0.01\n1482,fx,abc\n"}, "line 3"),
    ({"args": ["--rule", "kinetic"]}, "--rule 'kinetic' is unknown"),
    ({"args": ["--rule", "consistent", "--critical", "1.5"]}, "Miner consistent"),
    ({"args": ["--elements", "9999"]}, "element '9999'"),
    ({"args": ["--block-duration", "0"]}, "block duration"),
])
def test_fatigue_life_bad_input_is_exit_2(life_inputs, tmp_path, capsys, change, message):
    loads, unit, _, _ = life_inputs
    if "unit" in change:
        unit.write_text(change["unit"])
    args = ["fatigue", "life", "--loads", str(loads), "--influence", str(unit),
            "--sn", "k=5,sd=20e6,nd=1e6", "--out", str(tmp_path / "bad"), *change.get("args", [])]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "bad").exists()


def test_sn_option_takes_an_en1999_curve(life_inputs, tmp_path, capsys):
    """--sn en1999=CAT,m1=..,m2=.. builds fatigue.eurocode9_detail (same damage); a missing slope
    is exit 2 with the form to use."""
    loads, unit, f_si, c_si = life_inputs
    out = tmp_path / "ec9"
    assert main(["fatigue", "life", "--loads", str(loads), "--influence", str(unit),
                 "--sn", "en1999=50,m1=4.3,m2=6.3", "--block-duration", "4", "--out", str(out)]) == 0
    frame = pd.read_csv(out / "life_table.csv", dtype={"element": str})
    cycles = fatigue.rainflow(f_si @ c_si[1], residue="repeat")
    d = fatigue.damage(cycles, fatigue.eurocode9_detail(50.0, 4.3, 6.3))
    assert frame["damage_per_block"][1] == pytest.approx(d, rel=1e-12)
    assert main(["fatigue", "life", "--loads", str(loads), "--influence", str(unit),
                 "--sn", "en1999=50,m1=4.3", "--out", str(tmp_path / "x")]) == 2
    assert "en1999=CATEGORY_MPA,m1=..,m2=.." in capsys.readouterr().err
