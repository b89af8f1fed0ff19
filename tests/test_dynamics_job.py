"""``roadload run`` with a suspension model: filter -> integrate -> multibody -> load histories.

Outside checks: the lower ball joint's mean vertical force is the corner's static load path
(SuspensionLoadsMethod: it "always carries a quarter of the weight of the vehicle"; here the spring preload
sets ~4.2 kN, within the arms' weights: 10 %), the upper one's mean is near zero (< 3 % of it);
the written Parquet equals the summary's statistics; a run that locks up exits 2 and leaves no
results folder.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from roadload.cli import main
from roadload.jobs._schema import load_job
from roadload.signals._readers import read_parquet

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("loads") / "results"
    assert main(["run", str(EXAMPLES / "belgian_block_loads.toml"), "--out", str(out), "--quiet"]) == 0
    return out


def test_every_element_gets_a_parquet_file_and_statistics(run):
    """The statistics are those of the written history over the trusted interval summary.json states
    (the edge zones of the conditioning excluded: jobs/_edges.py)."""
    summary = json.loads((run / "summary.json").read_text())
    elements = summary["loads"]["elements"]
    first, last = summary["edges"]["trusted_s"]
    for name in ("lca_outer", "uca_outer", "lca_front", "lca_rear", "uca_front", "uca_rear", "tierod", "spring",
                 "damper", "bump_stop", "wheel_center", "rack"):
        sig = read_parquet(run / f"loads_{name}.parquet")
        assert sig.names[:7] == ("fx", "fy", "fz", "mx", "my", "mz", "magnitude")
        keep = (sig.time >= first - 1e-9) & (sig.time <= last + 1e-9)
        assert elements[name]["fz"]["peak"] == pytest.approx(np.abs(sig["fz"][keep]).max(), rel=1e-12)
        assert elements[name]["magnitude"]["rms"] == pytest.approx(
            np.sqrt(np.mean(sig["magnitude"][keep] ** 2)), rel=1e-12)
    assert summary["loads"]["ignored_drive_channels"] == ["wheel_center_x", "wheel_center_y"]
    assert summary["loads"]["constraint_drift"]["max_position_residual"] < 1e-9
    assert summary["model"]["kind"] == "suspension"


def test_ball_joint_loads_follow_the_suspension_loads_method(run):
    lower = read_parquet(run / "loads_lca_outer.parquet")
    upper = read_parquet(run / "loads_uca_outer.parquet")
    corner_load = 4200.0
    assert -lower["fz"].mean() == pytest.approx(corner_load, rel=0.1)
    assert abs(upper["fz"].mean()) < 0.03 * corner_load
    # the dynamic part is there: the lower joint's vertical force varies by more than 20 %
    assert np.ptp(lower["fz"]) > 0.2 * corner_load
    page = (run / "report.html").read_text()
    assert page.index("loads_uca_outer") < page.index("loads_spring")


def test_lock_up_exits_2_and_writes_nothing(tmp_path, capsys):
    rate = 200.0
    t = np.arange(401) / rate
    z = 0.3 * np.sin(2 * np.pi * 10.0 * t)  # inside the 4-50 Hz band; beyond the arms' reach
    csv = tmp_path / "big.csv"
    csv.write_text("time [s],z [m]\n" + "\n".join(f"{a:.6f},{b:.9f}" for a, b in zip(t, z, strict=True)))
    job = tmp_path / "job.toml"
    job.write_text(f"""name = "lockup"
[source]
kind = "measurement"
file = "big.csv"
channels = {{ z = "z" }}
quantity = "displacement"
[model]
kind = "suspension"
file = "{(EXAMPLES / 'models' / 'front_double_wishbone.toml').as_posix()}"
bushings = false
""")
    load_job(job)
    out = tmp_path / "out"
    assert main(["run", str(job), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "t = " in err and "failed" in err
    assert not out.exists() and not list(tmp_path.glob(".*partial*"))


def test_suspension_model_keys_are_checked(tmp_path):
    from roadload.errors import InputError
    job = tmp_path / "job.toml"
    job.write_text("""[source]
kind = "measurement"
file = "x.csv"
channels = { z = "z" }
[model]
kind = "suspension"
file = "m.toml"
frame = "chassis"
""")
    with pytest.raises(InputError, match="model.frame"):
        load_job(job)


@pytest.mark.parametrize(("model", "bushings", "ignored"), [
    ("front_double_wishbone_bushings.toml", None, []),
    ("front_double_wishbone.toml", "false", ["wheel_center_x", "wheel_center_y"]),
    ("front_double_wishbone.toml", "true", []),
])
def test_model_bushings_key_chooses_bushed_or_rigid_pivots(tmp_path, model, bushings, ignored):
    """model.bushings (default true) puts the model file's [bushings] at the pivots, where x and
    y drive the wheel centre too; false keeps the rigid pivots, where x and y are ignored (the
    drive's module docstring)."""
    rate = 200.0
    t = np.arange(61) / rate
    z = 0.002 * (1 - np.cos(2 * np.pi * 5.0 * t))
    csv = tmp_path / "xyz.csv"
    csv.write_text("time [s],x [m],y [m],z [m]\n" + "\n".join(
        f"{a:.6f},{0.1 * b:.9f},{0.05 * b:.9f},{b:.9f}" for a, b in zip(t, z, strict=True)))
    job = tmp_path / "job.toml"
    key = "" if bushings is None else f"bushings = {bushings}\n"
    job.write_text(f"""name = "xyz"
[source]
kind = "measurement"
file = "xyz.csv"
channels = {{ x = "x", y = "y", z = "z" }}
quantity = "displacement"
[outputs]
edges = "include"   # a 0.3 s drive: shorter than the band-pass's edge zones
[model]
kind = "suspension"
file = "{(EXAMPLES / 'models' / model).as_posix()}"
{key}""")
    out = tmp_path / "out"
    assert main(["run", str(job), "--out", str(out), "--quiet"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["loads"]["ignored_drive_channels"] == ignored
    assert (summary["model"]["bushings"] == []) == (bushings == "false")


def test_road_source_drives_the_corner_through_its_tyre(tmp_path):
    """An ISO 8608 class-C road at 10 m/s through a 200 kN/m tyre: the tyre's mean force is the
    equilibrium at t0 shifted by the series rate of wheel rate and tyre (K&C table) times the
    road's mean height above its first value (within 3 % of that shift plus 1 % of the load: the
    wheel rate varies with travel), and its fluctuation is there (DLC > 1 %)."""
    job = tmp_path / "road.toml"
    job.write_text(f"""name = "road_corner"
[source]
kind = "road"
road_class = "C"
length = 60.0
speed = 10.0
rate = 500.0
[model]
kind = "suspension"
file = "{(EXAMPLES / 'models' / 'front_double_wishbone.toml').as_posix()}"
bushings = false
tyre_stiffness = 200000.0
[outputs]
plots = false
""")
    out = tmp_path / "out"
    assert main(["run", str(job), "--out", str(out), "--quiet"]) == 0
    from roadload import suspension

    tyre = read_parquet(out / "loads_tyre.parquet")
    road_z = read_parquet(out / "excitation.parquet")["road_z"]
    static = tyre["axial"][0]
    wheel_rate = float(suspension.kinematics(suspension.load(EXAMPLES / "models" / "front_double_wishbone.toml"),
                                             [-0.01, 0.0, 0.01])["wheel_rate"].iloc[1])
    series = wheel_rate * 2.0e5 / (wheel_rate + 2.0e5)
    shift = series * (road_z.mean() - road_z[0])
    assert 3000.0 < static < 6000.0
    assert abs(tyre["axial"].mean() - (static + shift)) < 0.03 * abs(shift) + 0.01 * static
    assert np.std(tyre["axial"]) > 0.01 * static
