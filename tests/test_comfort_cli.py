"""``roadload comfort``: exit 0 with metrics/classification/plot, exit 2 with one line on bad input."""

import json
import math

import numpy as np
import pytest

from roadload.cli import main
from roadload.comfort._weighting import weighting_factor


def _write_csv(path, rate=500.0, duration=60.0, z_header="az [g]"):
    t = np.arange(int(rate * duration)) / rate
    ax = 0.3 * np.sin(2 * np.pi * 1.0 * t)
    ay = 0.2 * np.sin(2 * np.pi * 2.0 * t)
    az_g = (1.0 + 0.1 * np.sin(2 * np.pi * 5.0 * t))  # in g, with gravity
    rows = "\n".join(f"{a:.6f},{b:.9g},{c:.9g},{d:.9g}" for a, b, c, d in zip(t, ax, ay, az_g, strict=True))
    path.write_text(f"time,ax [m/s^2],ay,{z_header}\n{rows}\n")
    return path


def test_cli_writes_metrics_classification_and_plot(tmp_path, capsys):
    """Exit 0; metrics.json holds per-axis a_w equal to A |W(f)| / sqrt(2) (z converted from g once
    at the edge: 0.1 g = 0.980665 m/s^2) within 0.5 % (60 s record at 500 Hz, resampled x2 to
    1 kHz for the filters; start-up transient < 0.5 %), plus classification.txt and comfort.png."""
    csv = _write_csv(tmp_path / "run.csv")
    out = tmp_path / "res"
    assert main(["comfort", str(csv), "--axes", "x=ax,y=ay,z=az", "--out", str(out)]) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    expected = {"x": 0.3 * weighting_factor("Wd", 1.0), "y": 0.2 * weighting_factor("Wd", 2.0),
                "z": 0.980665 * weighting_factor("Wk", 5.0)}
    for axis, amp in expected.items():
        assert metrics["axes"][axis]["aw"] == pytest.approx(amp / math.sqrt(2), rel=5e-3)
    assert metrics["comfort_reaction"]
    assert metrics["health_zone"]["verdict"] in {"below", "caution", "above"}
    assert "comfort:" in (out / "classification.txt").read_text()
    assert (out / "comfort.png").stat().st_size > 1000


@pytest.mark.parametrize("args, message", [
    (["--axes", "x=ax,y=ay,z=nope"], "channel 'nope' (axis z) is not in the signal"),
    (["--axes", "x:ax"], "is not AXIS=CHANNEL"),
    (["--axes", "z=az", "--posture", "lying"], "unknown posture 'lying'"),
])
def test_cli_bad_arguments_exit_2_with_one_line(tmp_path, capsys, args, message):
    csv = _write_csv(tmp_path / "run.csv", duration=4.0)
    assert main(["comfort", str(csv), *args, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err
    assert not (tmp_path / "o").exists()


def test_cli_bad_files_exit_2(tmp_path, capsys):
    """Missing file, a non-number cell (line named), an unknown unit, irregular time."""
    assert main(["comfort", str(tmp_path / "none.csv"), "--axes", "z=az"]) == 2
    assert "none.csv" in capsys.readouterr().err
    bad = tmp_path / "bad.csv"
    bad.write_text("time,az\n0,1\n0.01,x\n0.02,3\n")
    assert main(["comfort", str(bad), "--axes", "z=az"]) == 2
    assert "line 3, column 2 ('az'): 'x' is not a number" in capsys.readouterr().err
    unit = _write_csv(tmp_path / "unit.csv", duration=2.0, z_header="az [furlong]")
    assert main(["comfort", str(unit), "--axes", "z=az"]) == 2
    assert "furlong" in capsys.readouterr().err
    jitter = tmp_path / "jitter.csv"
    jitter.write_text("time,az\n0,1\n0.01,2\n0.05,3\n0.06,1\n")
    assert main(["comfort", str(jitter), "--axes", "z=az"]) == 2
    assert "irregular sampling at sample 2" in capsys.readouterr().err
