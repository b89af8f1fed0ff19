"""CSV reading: units converted to SI at the edge (factors from ISO 80000 via roadload.signals._units,
checked here against the definitions: g = 9.80665 m/s^2, 1 mm = 1e-3 m, 1 kN = 1e3 N,
1 deg = pi/180 rad), and every bad input named in issue 2 gives one clear message naming the
file and the line/column/channel, through the API and through ``roadload signals info`` (exit 2)."""

import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roadload import signals
from roadload.cli import main
from roadload.errors import FileFormatError, InputError, UnitError
from roadload.signals import Signal


def write(tmp_path, text, name="run.csv"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_bracket_units_are_converted_to_si(tmp_path):
    path = write(
        tmp_path,
        "time [s], az [g], travel [mm], fz [kN], steer [deg]\n"
        "0.0, 1.0, 10, 2.5, 90\n0.0025, -0.5, 20, 3.0, 45\n0.005, 0, 30, 3.5, 0\n",
    )
    sig = signals.read(path)
    assert sig.names == ("az", "travel", "fz", "steer")
    assert sig.units == ("m/s^2", "m", "N", "rad")
    assert sig.rate == pytest.approx(400.0)
    np.testing.assert_allclose(sig["az"], [9.80665, -4.903325, 0.0])
    np.testing.assert_allclose(sig["travel"], [0.01, 0.02, 0.03])
    np.testing.assert_allclose(sig["fz"], [2500.0, 3000.0, 3500.0])
    np.testing.assert_allclose(sig["steer"], [np.pi / 2, np.pi / 4, 0.0])


def test_units_row_ms_time_comments_and_semicolons(tmp_path):
    path = write(
        tmp_path,
        "# wheel-centre run, Belgian road\nt;az;fz\nms;m/s^2;\n\n1000;0.5;1\n1002.5;0.25;2\n1005;0;3\n",
    )
    sig = signals.read(path)
    assert sig.t0 == pytest.approx(1.0) and sig.rate == pytest.approx(400.0)
    assert sig.units == ("m/s^2", "1")
    np.testing.assert_allclose(sig["fz"], [1, 2, 3])


def test_units_row_may_name_the_dimensionless_unit(tmp_path):
    """'1' in a units row is the dimensionless unit, not a number of a data row."""
    sig = signals.read(write(tmp_path, "time,ratio,fz\ns,1,kN\n0,0.5,1\n0.5,0.25,2\n"))
    assert sig.units == ("1", "N") and sig.n_samples == 2
    np.testing.assert_allclose(sig["fz"], [1e3, 2e3])
    with pytest.raises(InputError, match="rate must be a positive number"):
        signals.read(write(tmp_path, "az\n1\n2\n", "r.csv"), rate=-5.0)


def test_rate_without_time_column_and_channel_selection(tmp_path):
    path = write(tmp_path, "az [g],fz [N]\n1,10\n2,20\n3,30\n")
    sig = signals.read(path, rate=200.0, channels=["fz"], t0=0.5)
    assert sig.names == ("fz",) and sig.rate == 200.0 and sig.t0 == 0.5
    with pytest.raises(InputError, match=r"run\.csv: no channel 'nope'.*az, fz"):
        signals.read(path, rate=200.0, channels=["nope"])


@settings(max_examples=30, deadline=None)
@given(n=st.integers(2, 300), k=st.integers(1, 4), seed=st.integers(0, 2**31))
def test_write_then_read_is_exact(tmp_path_factory, n, k, seed):
    """17 significant digits reproduce every float64; rate and t0 come back from the time column."""
    rng = np.random.default_rng(seed)
    sig = Signal(
        rng.normal(size=(n, k)) * 1e3,
        400.0,
        tuple(f"c{i}" for i in range(k)),
        tuple(["m/s^2", "N", "m", "rad"][i] for i in range(k)),
        t0=1.25,
    )
    path = tmp_path_factory.mktemp("csv") / "rt.csv"
    signals.write(path, sig)
    back = signals.read(path)
    np.testing.assert_array_equal(back.data, sig.data)
    assert back.names == sig.names and back.units == sig.units
    assert back.rate == pytest.approx(400.0, rel=1e-9) and back.t0 == pytest.approx(1.25)


@settings(max_examples=40, deadline=None)
@given(
    n=st.integers(1, 60),
    units_row=st.booleans(),
    comment_at=st.one_of(st.none(), st.integers(0, 59)),
    blank_at=st.one_of(st.none(), st.integers(0, 59)),
    seed=st.integers(0, 2**31),
)
def test_fast_reader_agrees_with_the_cell_by_cell_reader(n, units_row, comment_at, blank_at, seed):
    """Invariant: the pandas fast path and the checked cell-by-cell reader give the same Signal
    (bit for bit) on clean files with comments, blank lines and either way of giving units."""
    from pathlib import Path

    from roadload.signals._io_csv import _read_checked, _read_fast

    rng = np.random.default_rng(seed)
    values = rng.normal(size=(n, 2)) * 10.0 ** rng.uniform(-5, 5, (n, 2))
    lines = ["# a comment", "time,az,fz", "ms,g,kN"] if units_row else ["time [ms],az [g],fz [kN]"]
    body = [f"{i * 2.5!r},{float(a)!r},{float(b)!r}" for i, (a, b) in enumerate(values)]
    if comment_at is not None:
        body.insert(min(comment_at, len(body)), "# operator note")
    if blank_at is not None:
        body.insert(min(blank_at, len(body)), "")
    text = "\n".join(lines + body) + "\n"
    path = Path("mem.csv")
    checked = _read_checked(path, text, None, None, None, 0.0) if n > 1 else None
    fast = _read_fast(path, text, None, None, None, 0.0)
    if checked is None:  # one sample has no rate: both refuse (the fast path by handing over)
        assert fast is None
        return
    if fast is not None:
        np.testing.assert_array_equal(fast.data, checked.data)
        assert (fast.rate, fast.t0, fast.names, fast.units) == (
            checked.rate,
            checked.t0,
            checked.names,
            checked.units,
        )
    if comment_at is None and blank_at is None:
        assert fast is not None  # a plain clean file does take the fast path


# (file content, exception type, pattern of the message, options)
BAD = {
    "empty": ("", FileFormatError, r"bad\.csv: the file is empty", {}),
    "blank": ("\n  \n", FileFormatError, r"bad\.csv: the file is empty", {}),
    "no header": ("0.0,1.0\n0.1,2.0\n", FileFormatError, r"bad\.csv, line 1: no header row", {}),
    "no data": ("time,az\n", FileFormatError, r"bad\.csv: no data rows below the header", {}),
    "nan": (
        "time,az\n0,1\n0.01,nan\n",
        FileFormatError,
        r"bad\.csv, line 3: channel 'az' has a non-finite value \(nan\) at row 2",
        {},
    ),
    "inf": (
        "time,az,fz\n0,1,2\n0.01,2,-inf\n",
        FileFormatError,
        r"bad\.csv, line 3: channel 'fz' has a non-finite value \(-inf\) at row 2",
        {},
    ),
    "non-numeric cell": (
        "time,az\n0,1\n0.01,1.2.3\n",
        FileFormatError,
        r"bad\.csv, line 3, column 2 \('az'\): '1\.2\.3' is not a number",
        {},
    ),
    "empty cell": (
        "time,az\n0,1\n0.01,\n",
        FileFormatError,
        r"bad\.csv, line 3, column 2 \('az'\): an empty cell is not a number",
        {},
    ),
    "non-monotonic time": (
        "time,az\n0,1\n0.02,1\n0.01,1\n0.03,1\n",
        FileFormatError,
        r"bad\.csv, column 'time': time is going backwards at sample 2.*\(line 4\)",
        {},
    ),
    "duplicated time": (
        "time,az\n0,1\n0.01,1\n0.01,1\n0.02,1\n",
        FileFormatError,
        r"bad\.csv, column 'time': time is duplicated at sample 2.*\(line 4\)",
        {},
    ),
    "irregular sampling": (
        "time,az\n0,1\n0.01,1\n0.02,1\n0.035,1\n0.04,1\n",
        FileFormatError,
        r"bad\.csv, column 'time': irregular sampling at sample 3.*\(line 5\)",
        {},
    ),
    "unknown unit": (
        "time [s],az [furlong/s]\n0,1\n0.01,2\n",
        UnitError,
        r"bad\.csv, column 'az': unknown unit 'furlong/s'; accepted units are",
        {},
    ),
    "time not in time unit": (
        "time [m],az\n0,1\n0.01,2\n",
        FileFormatError,
        r"bad\.csv, column 'time': the time column is in 'm'",
        {},
    ),
    "mixed row lengths": (
        "time,az,fz\n0,1,2\n0.01,1\n",
        FileFormatError,
        r"bad\.csv, line 3: the row has 2 fields but the header has 3 columns",
        {},
    ),
    "units row length": (
        "time,az,fz\ns,g\n0,1,2\n",
        FileFormatError,
        r"bad\.csv, line 2: the units row has 2 fields but the header has 3",
        {},
    ),
    "no time no rate": (
        "az,fz\n1,2\n3,4\n",
        FileFormatError,
        r"bad\.csv: no time column \('time' or 't'\) and no sample rate given",
        {},
    ),
    "rate disagrees": (
        "time,az\n0,1\n0.01,2\n",
        FileFormatError,
        r"bad\.csv: the time column gives 100 Hz but rate=200.0 Hz was stated",
        {"rate": 200.0},
    ),
    "t0 disagrees": (
        "time,az\n1.0,1\n1.01,2\n",
        FileFormatError,
        r"bad\.csv: the time column starts at 1 s but t0=0.0 s was stated",
        {"t0": 0.0},
    ),
    "duplicate names": (
        "time,az,az\n0,1,2\n",
        FileFormatError,
        r"bad\.csv, line 1: channel name 'az' appears twice",
        {},
    ),
    "units twice": ("time [s],az [g]\ns,g\n0,1\n", FileFormatError, r"units are given both", {}),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_csv_gives_its_message_from_the_api(tmp_path, case):
    text, error, pattern, opts = BAD[case]
    path = write(tmp_path, text, "bad.csv")
    with pytest.raises(error, match=pattern):
        signals.read(path, **opts)


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_csv_gives_exit_2_and_its_message_from_the_cli(tmp_path, capsys, case):
    text, _, pattern, opts = BAD[case]
    path = write(tmp_path, text, "bad.csv")
    if "t0" in opts:
        return  # an API option only; the CLI has no --t0
    argv = ["signals", "info", str(path)] + (["--rate", str(opts["rate"])] if "rate" in opts else [])
    assert main(argv) == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("roadload: error: ")
    assert re.search(pattern, lines[0]), lines[0]


def test_missing_file_and_unknown_extension(tmp_path, capsys):
    with pytest.raises(InputError, match="no such file"):
        signals.read(tmp_path / "absent.csv")
    (tmp_path / "run.xyz").write_text("x")
    with pytest.raises(InputError, match=r"unknown signal file type '\.xyz'"):
        signals.read(tmp_path / "run.xyz")
    assert main(["signals", "info", str(tmp_path / "absent.csv")]) == 2
    assert "no such file" in capsys.readouterr().err
    with pytest.raises(InputError, match="unknown option"):
        signals.read(write(tmp_path, "t,a\n0,1\n1,2\n"), bogus=1)


def test_cli_info_prints_channels_units_rate_and_statistics(tmp_path, capsys):
    path = write(tmp_path, "time [s],az [g]\n0,1\n0.5,-1\n1.0,1\n1.5,-1\n")
    assert main(["signals", "info", str(path)]) == 0
    out = capsys.readouterr().out
    assert "rate      2 Hz" in out and "duration  2 s" in out and "samples   4" in out
    row = next(line for line in out.splitlines() if line.startswith("az"))
    _, unit, lo, hi, rms = row.split()
    assert unit == "m/s^2"
    assert float(lo) == pytest.approx(-9.80665) and float(hi) == pytest.approx(9.80665)
    assert float(rms) == pytest.approx(9.80665)
