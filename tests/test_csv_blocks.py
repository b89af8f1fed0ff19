"""The block-by-block CSV reader against the whole-file reader (signals.read) on multi-block files."""

from __future__ import annotations

import numpy as np
import pytest

from roadload import signals
from roadload.errors import FileFormatError, InputError
from roadload.signals._io_csv_blocks import CsvBlocks

RATE = 500.0


def _write(path, n=5003, *, units_row=False, noise=None, edit=None):
    """A CSV of time [ms] and three channels in g, mm and kN, with comments and blank lines inside."""
    rng = np.random.default_rng(3)
    data = rng.normal(size=(n, 3)) * [0.5, 20.0, 3.0]
    header = "time,acc_z,travel,force" if units_row else "time [ms],acc_z [g],travel [mm],force [kN]"
    lines = ["# a measurement", header]
    if units_row:
        lines.append("ms,g,mm,kN")
    for i, row in enumerate(data):
        lines.append(",".join(f"{v:.17g}" for v in (1000.0 * i / RATE, *row)))
        if i in (10, 2500):
            lines += ["", "# a remark in the middle"]
    if edit:
        edit(lines)
    path.write_text("\n".join(lines) + "\n")
    return path


def _joined(reader, block):
    parts = list(reader.blocks(block))
    assert [start for start, _ in parts] == list(range(0, reader.n_samples, block))
    return np.concatenate([d for _, d in parts])


@pytest.mark.parametrize("units_row", [False, True])
@pytest.mark.parametrize("block", [777, 5003, 10_000])
def test_blocks_equal_the_whole_file_read(tmp_path, units_row, block):
    """Same floats (pandas' round-trip parsing in both), names, SI units, start time; the rate from
    the first block's intervals agrees with the whole record's to the rounding of the times."""
    path = _write(tmp_path / "m.csv", units_row=units_row)
    whole = signals.read(path)
    reader = CsvBlocks(path)
    assert reader.names == whole.names and reader.units == whole.units == ("m/s^2", "m", "N")
    assert reader.n_samples == whole.n_samples and reader.t0 == whole.t0
    assert reader.rate == pytest.approx(whole.rate, rel=1e-12)
    np.testing.assert_array_equal(_joined(reader, block), whole.data)


def test_bad_cell_in_a_later_block_is_named_as_the_whole_read_names_it(tmp_path):
    def edit(lines):
        lines[4000] = lines[4000].replace(",", ",x", 1)

    path = _write(tmp_path / "m.csv", edit=edit)
    with pytest.raises(FileFormatError) as whole:
        signals.read(path)
    with pytest.raises(FileFormatError) as chunked:
        list(CsvBlocks(path).blocks(1000))
    assert str(chunked.value) == str(whole.value)
    assert "line 4001, column 2 ('acc_z')" in str(chunked.value)


def test_truncated_last_line_is_named(tmp_path):
    """A record cut off mid-row (the writer stopped): the last line has too few fields."""
    def edit(lines):
        lines[-1] = lines[-1].rsplit(",", 2)[0]

    path = _write(tmp_path / "m.csv", edit=edit)
    with pytest.raises(FileFormatError) as whole:
        signals.read(path)
    with pytest.raises(FileFormatError) as chunked:
        list(CsvBlocks(path).blocks(1000))
    assert str(chunked.value) == str(whole.value)
    assert f"line {5003 + 6}" in str(chunked.value) and "has 2 fields" in str(chunked.value)


def test_nan_in_block_k_is_named_with_line_channel_sample_and_time(tmp_path):
    def edit(lines):
        cells = lines[3702].split(",")  # sample 3696 (6 lines of header, comments and blanks above)
        cells[3] = "nan"
        lines[3702] = ",".join(cells)

    path = _write(tmp_path / "m.csv", edit=edit)
    with pytest.raises(FileFormatError, match=r"line 3703: channel 'force' has a non-finite value \(nan\) at "
                                              r"sample 3696, t = 7.392 s"):
        list(CsvBlocks(path).blocks(1000))


def test_a_gap_in_time_across_a_block_joint_is_named(tmp_path):
    def edit(lines):
        for k in range(1004, len(lines)):  # from sample 1000 on, time is 2 ms late
            cells = lines[k].split(",")
            if len(cells) == 4:
                cells[0] = repr(float(cells[0]) + 2.0)
                lines[k] = ",".join(cells)

    path = _write(tmp_path / "m.csv", edit=edit)
    with pytest.raises(FileFormatError, match=r"irregular sampling at sample 1000 .*line 1005"):
        list(CsvBlocks(path).blocks(1000))
    with pytest.raises(InputError, match="irregular sampling at sample 1000"):
        signals.read(path)


def test_header_problems_are_the_whole_readers(tmp_path):
    path = tmp_path / "m.csv"
    path.write_text("# nothing\n\n")
    with pytest.raises(FileFormatError, match="empty or holds only comments"):
        CsvBlocks(path)
    path.write_text("time [s],z [m]\n")
    with pytest.raises(FileFormatError, match="no data rows below the header"):
        CsvBlocks(path)
    path.write_text("z [m]\n0.1\n0.2\n")
    with pytest.raises(FileFormatError, match="no sample rate given"):
        CsvBlocks(path)
    np.testing.assert_array_equal(_joined(CsvBlocks(path, rate=100.0), 1), [[0.1], [0.2]])
