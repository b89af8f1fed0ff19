"""The bundled example jobs, run end to end through the command line, against outside checks."""

import json
import re
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

from roadload import road, signals, vehicle
from roadload.cli import main
from roadload.signals import Signal
from roadload.signals._readers import read_parquet

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
G0 = 9.80665


@pytest.fixture(scope="module")
def quarter_car_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("qc") / "results"
    assert main(["run", str(EXAMPLES / "quarter_car_road.toml"), "--out", str(out), "--quiet"]) == 0
    return out


def test_quarter_car_job_writes_every_result(quarter_car_run):
    names = sorted(p.name for p in quarter_car_run.iterdir())
    assert names == [".roadload-results", "excitation.parquet", "rainflow", "report.html", "response.parquet",
                     "summary.json"]
    matrices = sorted(p.name for p in (quarter_car_run / "rainflow").iterdir())
    assert matrices == [f"{c}.{m}.parquet" for c in ("suspension_travel", "tyre_force")
                        for m in ("from_to", "range_mean")]
    page = (quarter_car_run / "report.html").read_text()
    for section in ('id="job"', 'id="input"', 'id="loads"', 'id="rainflow"', 'id="comfort"', 'id="channels"',
                    'id="chart-loads-response"'):
        assert section in page
    assert not list(quarter_car_run.parent.glob(".*partial"))


def test_quarter_car_rms_equals_spectral_integral(quarter_car_run):
    """Time simulation vs frequency domain (an independent second method).

    An ISO 8608 road is a sum of harmonics with the class's PSD Gd(n) = Gd(n0) (n/n0)^-2 ([Rehnberg2008]
    eq. 7) over 0.011-2.83 cycles/m; the variance of a linear response is then
    int |H(v n)|^2 Gd(n) dn with H of [Kaka] eq. 3/5. The harmonics have fixed amplitudes, so
    the record's variance has no sampling scatter; what remains is the start-up transient (body
    mode time constant 0.5 s of a 20 s record) and the linear interpolation of the profile: 2 %.
    """
    summary = json.loads((quarter_car_run / "summary.json").read_text())
    qc = vehicle.QuarterCar(350.0, 40.0, 25000.0, 1800.0, 200000.0)
    n = np.linspace(0.011, 2.83, 100001)
    response = qc.frequency_response(20.0 * n)
    gd = road.GD_N0["C"] * (n / 0.1) ** -2.0
    stats = summary["channels"]["response"]
    for output, channel in (("tyre_force", "tyre_force"), ("body_acceleration", "body_acceleration"),
                            ("travel", "suspension_travel")):
        expected = np.sqrt(np.trapezoid(np.abs(response[output]) ** 2 * gd, n))
        assert stats[channel]["rms"] == pytest.approx(expected, rel=0.02), channel


def test_quarter_car_summary_modes_and_dlc(quarter_car_run):
    """Modes against the undamped 2-DOF closed form; DLC against its definition on the written history."""
    summary = json.loads((quarter_car_run / "summary.json").read_text())
    ms, mu, k, kt = 350.0, 40.0, 25000.0, 200000.0
    # det(K - w^2 M) = 0 for M = diag(ms, mu), K = [[k, -k], [-k, k + kt]]
    a, b, c = ms * mu, -(ms * (k + kt) + mu * k), k * kt
    w2 = np.sort(np.roots([a, b, c]).real)
    modes = summary["model"]["modes"]
    assert modes["body"]["undamped_frequency_hz"] == pytest.approx(np.sqrt(w2[0]) / (2 * np.pi), rel=1e-9)
    assert modes["wheel_hop"]["undamped_frequency_hz"] == pytest.approx(np.sqrt(w2[1]) / (2 * np.pi), rel=1e-9)
    response = read_parquet(quarter_car_run / "response.parquet")
    dlc = np.std(response["tyre_force"]) / ((ms + mu) * G0)
    assert summary["model"]["dynamic_load_coefficient"] == pytest.approx(dlc, rel=1e-12)


def test_belgian_block_job_runs(tmp_path):
    out = tmp_path / "bb"
    assert main(["run", str(EXAMPLES / "belgian_block_wheel_center.toml"), "--out", str(out), "-q"]) == 0
    disp = read_parquet(out / "wheel_center_displacement.parquet")
    assert disp.names == ("wheel_center_x", "wheel_center_y", "wheel_center_z")
    assert disp.units == ("m", "m", "m")
    # [SuspensionLoadsMethod] figure 9: wheel-centre displacement of the order of 0.02 m on Belgian road
    assert 0.005 < np.abs(disp["wheel_center_z"]).max() < 0.05
    summary = json.loads((out / "summary.json").read_text())
    assert summary["conditioning"]["bandpass_hz"] == [4.0, 50.0]
    assert "wheel_center_z" in summary["rainflow"]["channels"]


def _generator():
    sys.path.insert(0, str(EXAMPLES / "data"))
    try:
        import make_belgian_block_example as generator
    finally:
        sys.path.pop(0)
    return generator


def test_bundled_measurement_is_reproduced_by_its_script(tmp_path):
    """The bundled record is what its documented script makes with its fixed seed.

    Not byte for byte: the script's numbers pass through numpy/scipy numerics whose last bits may change
    between library versions, and then through float formatters (the CSV's %.8g, the RPC III header's
    repr). So the layout is compared exactly (CSV header line and row count; RPC III keywords, integer
    fields and names) and the numbers within what a last-bit difference can move them: one unit in the
    8th significant digit for the CSV text (relative 1e-7), 1e-12 relative for RPC III header floats, and
    one int16 count (the channel's SCALE) for the RPC III data.
    """
    generator = _generator()
    for made in generator.write(tmp_path):
        bundled = EXAMPLES / "data" / made.name
        if made.suffix == ".csv":
            _assert_same_csv(made, bundled)
        else:
            _assert_same_rpc3(made, bundled)


def _assert_same_csv(made: Path, bundled: Path) -> None:
    made_lines, bundled_lines = made.read_text().splitlines(), bundled.read_text().splitlines()
    assert made_lines[0] == bundled_lines[0], made.name
    assert len(made_lines) == len(bundled_lines), made.name
    ours = np.loadtxt(made, delimiter=",", skiprows=1)
    theirs = np.loadtxt(bundled, delimiter=",", skiprows=1)
    np.testing.assert_allclose(ours, theirs, rtol=1e-7, atol=1e-300, err_msg=made.name)


def _assert_same_rpc3(made: Path, bundled: Path) -> None:
    from roadload.signals._io_rpc3 import read_rpc3_with_header

    ours, our_header = read_rpc3_with_header(made)
    theirs, their_header = read_rpc3_with_header(bundled)
    assert our_header.keys() == their_header.keys(), made.name
    for key, value in their_header.items():
        if re.fullmatch(r"[+-]?\d+", value):
            assert our_header[key] == value, key
        elif re.fullmatch(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?", value):
            assert float(our_header[key]) == pytest.approx(float(value), rel=1e-12, abs=0.0), key
        else:
            assert our_header[key] == value, key
    assert ours.names == theirs.names and ours.units == theirs.units and ours.rate == theirs.rate
    for c, name in enumerate(theirs.names):
        count = float(their_header[f"SCALE.CHAN_{c + 1}"])
        np.testing.assert_allclose(ours[name], theirs[name], rtol=0.0, atol=1.0001 * count, err_msg=name)


def test_pipeline_recovers_the_true_wheel_centre_displacement(tmp_path):
    """Filter -> integrate recovers the simulated wheel displacement (the generator's truth).

    A 20 s record of the same synthetic Belgian-block run goes through the job as a measurement
    (CSV in g); the truth, band-passed by the same 4-50 Hz filter, must be matched in the record's
    interior (0.5 s cut at each end for the filter and integration end effects). Measured error:
    3.3 % RMS in x and z, from the sensor noise in band; bound 5 %. (A 2 s record, the bundled
    one, has only 8 cycles of the lowest band frequency and is dominated by end effects.)
    The lateral channel is held to 15 % (measured 10.6 %): its in-band signal is small against the
    sensor noise, which the band-pass cannot remove in band.
    """
    generator = _generator()
    data = tmp_path / "data"
    generator.write(data, duration=20.0)
    job = (EXAMPLES / "belgian_block_wheel_center.toml").read_text()
    (tmp_path / "job.toml").write_text(job)
    assert main(["run", str(tmp_path / "job.toml"), "--out", str(tmp_path / "out"), "-q"]) == 0
    disp = read_parquet(tmp_path / "out" / "wheel_center_displacement.parquet")
    truth_table = np.loadtxt(data / "belgian_block_wheel_center_truth.csv", delimiter=",", skiprows=1)
    truth = signals.bandpass(Signal(truth_table[:, 1:], disp.rate, ("x", "y", "z"), ("m",) * 3), 4.0, 50.0)
    cut = int(0.5 * disp.rate)
    for axis, column, bound in (("x", 0, 0.05), ("y", 1, 0.15), ("z", 2, 0.05)):
        error = disp[f"wheel_center_{axis}"][cut:-cut] - truth.data[cut:-cut, column]
        assert np.std(error) / np.std(truth.data[cut:-cut, column]) < bound, axis
    shutil.rmtree(data)


def test_rpc_and_csv_copies_of_the_record_agree():
    """The RPC III copy (int16) and the CSV copy (8 digits, in g) hold the same record."""
    csv = signals.read(EXAMPLES / "data" / "belgian_block_wheel_center.csv")
    rsp = signals.read(EXAMPLES / "data" / "belgian_block_wheel_center.rsp")
    assert rsp.rate == pytest.approx(csv.rate)
    for name in csv.names:
        full_scale = np.abs(csv[name]).max()
        # int16 quantisation: half a count of the channel's full scale
        assert np.abs(rsp[name] - csv[name]).max() <= full_scale / 32767 * 0.5 + 1e-7 * full_scale
