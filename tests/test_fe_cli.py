"""``roadload fatigue map`` and a job's ``[fe]`` section on the bundled lower control arm.

References: the map's per-node damage equals the ``roadload fatigue life`` command's life table for
the same nodes (its unit-load CSV written from the same stress fields; 1e-12: both count the same
cycles, only the order of the damage sum differs), and pyLife 2.3.1's four-point rainflow and
Woehler damage per node (1e-6). (SuspensionFatigueOpt): load -> FE stress -> S-N -> Miner.
"""

from __future__ import annotations

import json
from pathlib import Path

import meshio
import numpy as np
import pandas as pd
import pytest

from roadload import fatigue, fe, signals
from roadload.cli import main

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
TABLE = EXAMPLES / "fe" / "lower_arm_unit_loads.toml"
SN = "k=5,sd=120e6,nd=2e6,k2=5"


@pytest.fixture(scope="module")
def loads_file(tmp_path_factory):
    """Random ball-joint loads (a 5 s block at 400 Hz, kN scale, static wheel load in z)."""
    rng = np.random.default_rng(5)
    n = 2000
    data = np.cumsum(rng.normal(size=(n, 3)), axis=0) * np.array([60.0, 60.0, 120.0]) + [0.0, 800.0, 4000.0]
    path = tmp_path_factory.mktemp("loads") / "ball_joint.csv"
    signals.write(path, signals.Signal(data, 400.0, ("lca_outer.fx", "lca_outer.fy", "lca_outer.fz"),
                                       ("N", "N", "N")))
    return path


@pytest.fixture(scope="module")
def mapped(loads_file, tmp_path_factory):
    out = tmp_path_factory.mktemp("map") / "arm"
    assert main(["fatigue", "map", "--loads", str(loads_file), "--unit-loads", str(TABLE), "--sn", SN,
                 "--critical", "0.8", "--block-duration", "5", "--out", str(out)]) == 0
    return out


def test_map_writes_vtu_hotspots_summary_and_report(mapped):
    model = fe.read_unit_loads(TABLE)
    assert model.mesh.n_points <= 20000
    data = meshio.read(mapped / "damage.vtu")
    for key in ("damage", "life_blocks", "largest_equivalent_range", "screened"):
        assert data.point_data[key].shape[0] == model.mesh.n_points
    hot = pd.read_csv(mapped / "hotspots.csv")
    assert list(hot.columns[:7]) == ["id", "x", "y", "z", "damage", "life_blocks", "life_h"]
    assert hot["damage"].iloc[0] == pytest.approx(data.point_data["damage"].max(), rel=1e-12)
    assert np.all(np.diff(hot["damage"]) <= 0)
    summary = json.loads((mapped / "summary.json").read_text())
    assert summary["worst"]["damage_per_block"] == pytest.approx(hot["damage"].iloc[0], rel=1e-12)
    assert summary["worst"]["life_h"] == pytest.approx(0.8 / hot["damage"].iloc[0] * 5 / 3600, rel=1e-12)
    page = (mapped / "report.html").read_text()
    assert '"type":"mesh3d"' in page and "Hot spots" in page


def test_map_equals_fatigue_life_command_per_node(mapped, loads_file, tmp_path):
    model = fe.read_unit_loads(TABLE)
    damage = meshio.read(mapped / "damage.vtu").point_data["damage"]
    nodes = np.argsort(-damage)[:15]
    rows = [[str(node), channel, *model.coefficients[node, :, j]] for node in nodes
            for j, channel in enumerate(model.channels)]
    influence = tmp_path / "influence.csv"
    pd.DataFrame(rows, columns=["element", "load", "xx", "yy", "zz", "xy", "yz", "zx"]).to_csv(influence, index=False)
    out = tmp_path / "life"
    assert main(["fatigue", "life", "--loads", str(loads_file), "--influence", str(influence), "--sn", SN,
                 "--critical", "0.8", "--out", str(out)]) == 0
    life = pd.read_csv(out / "life_table.csv", dtype={"element": str})
    np.testing.assert_allclose(damage[life["element"].astype(int)], life["damage_per_block"], rtol=1e-12, atol=0)


def test_map_equals_pylife_per_node_on_the_example(loads_file):
    import pylife.strength.fatigue  # noqa: F401  (in the [test] extra)
    import pylife.stress.collective  # noqa: F401  (registers the load_collective accessor)
    import pylife.stress.rainflow as rainflow

    model = fe.read_unit_loads(TABLE)
    loads = fe.read_load_histories(loads_file, model.channels)
    curve = fatigue.SNCurve(k=5.0, sd=120e6, nd=2e6, k2=5.0)
    result = fe.damage_map(model, loads, curve)
    woehler = pd.Series({"k_1": 5.0, "SD": 120e6, "ND": 2e6, "k_2": 5.0})
    for node in np.argsort(-result.damage)[:10]:
        history = fatigue.signed_von_mises(fe.superpose(model.coefficients[node:node + 1], loads.data)[:, 0])
        detector = rainflow.FourPointDetector(recorder=rainflow.FullRecorder())
        detector.process(history)
        detector.process(np.asarray(detector.residuals))
        expected = woehler.fatigue.damage(detector.recorder.collective.load_collective).sum()
        assert result.damage[node] == pytest.approx(expected, rel=1e-6)


def test_bad_input_on_the_command_line_is_one_line(loads_file, tmp_path, capsys):
    table = tmp_path / "unit.toml"
    table.write_text(f'[unit_loads]\n"lca_outer.mz" = {{ file = "{EXAMPLES / "fe" / "lower_arm_fx.vtu"}", '
                     "load = 1000.0 }\n")
    code = main(["fatigue", "map", "--loads", str(loads_file), "--unit-loads", str(table), "--sn", SN,
                 "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and err.count("\n") == 0
    assert "unit.toml" in err and "'lca_outer.mz'" in err and not (tmp_path / "out").exists()


def test_job_fe_section_runs_the_whole_chain(tmp_path):
    """examples/belgian_block_arm_damage.toml: Belgian-block loads -> arm damage map in fe/."""
    out = tmp_path / "run"
    assert main(["run", str(EXAMPLES / "belgian_block_arm_damage.toml"), "--out", str(out), "--quiet"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["fe"]["channels"] == ["lca_outer.fx", "lca_outer.fy", "lca_outer.fz"]
    arm = json.loads((out / "fe" / "summary.json").read_text())
    assert arm["worst"] == summary["fe"]["worst"]
    assert (out / "fe" / "damage.vtu").is_file() and (out / "fe" / "report.html").is_file()
    # the map of the run equals the command on the run's folder
    again = tmp_path / "again"
    assert main(["fatigue", "map", "--loads", str(out), "--unit-loads", str(TABLE),
                 "--sn", "k=5,sd=120e6,nd=2e6,k2=5", "--critical", "0.8", "--out", str(again)]) == 0
    np.testing.assert_array_equal(meshio.read(again / "damage.vtu").point_data["damage"],
                                  meshio.read(out / "fe" / "damage.vtu").point_data["damage"])
