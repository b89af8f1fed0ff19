"""RPC III: a file laid out by hand from the format's facts (128-byte keyword records in 512-byte
blocks, demultiplexed groups, int16 counts times SCALE) is read back right; write -> read round
trips are exact within int16 quantisation (half a count) and exact for float32; a truncated file
is a clear error, from the API and from the CLI."""

import struct

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roadload import signals
from roadload.cli import main
from roadload.errors import FileFormatError, UnitError
from roadload.signals import Signal
from roadload.signals._io_rpc3 import INT_FULL_SCALE, read_rpc3_with_header


def rpc_bytes(params, data_bytes, endian="<"):
    """An RPC III file from keyword/value pairs (after the 3 fixed records) and raw data bytes."""
    n = len(params) + 3
    blocks = -(-n // 4)
    fmt = "BINARY_IEEE_LITTLE_END" if endian == "<" else "BINARY_IEEE_BIG_END"
    records = [("FORMAT", fmt), ("NUM_HEADER_BLOCKS", str(blocks)), ("NUM_PARAMS", str(n)), *params]
    header = b"".join(struct.pack("32s96s", k.encode(), str(v).encode()) for k, v in records)
    return header.ljust(512 * blocks, b"\0") + data_bytes


def test_hand_laid_int16_file_with_groups_of_two_frames_reads_right(tmp_path):
    """2 channels, frames of 4 points, 2 frames per group, 3 frames (the second group is half
    filled): per group, 8 counts of channel 1 then 8 of channel 2. Channel 1 in g with SCALE 0.001,
    channel 2 in mm with SCALE 0.5; values compared with counts * SCALE * SI factor."""
    counts1 = np.arange(1, 13, dtype=np.int16) * 100  # 12 = 3 frames x 4 points
    counts2 = -np.arange(1, 13, dtype=np.int16)
    pad = np.zeros(4, dtype=np.int16)
    groups = [
        np.concatenate([counts1[:8], counts2[:8]]),
        np.concatenate([counts1[8:], pad, counts2[8:], pad]),
    ]
    params = [
        ("FILE_TYPE", "TIME_HISTORY"),
        ("CHANNELS", 2),
        ("DELTA_T", "0.0025"),
        ("PTS_PER_FRAME", 4),
        ("PTS_PER_GROUP", 8),
        ("FRAMES", 3),
        ("DATA_TYPE", "SHORT_INTEGER"),
        ("INT_FULL_SCALE", 32752),
        ("DESC.CHAN_1", "wheel_center_z"),
        ("UNITS.CHAN_1", "g"),
        ("SCALE.CHAN_1", "0.001"),
        ("DESC.CHAN_2", "spring_travel"),
        ("UNITS.CHAN_2", "mm"),
        ("SCALE.CHAN_2", "0.5"),
    ]
    path = tmp_path / "hand.rsp"
    path.write_bytes(rpc_bytes(params, b"".join(g.astype("<i2").tobytes() for g in groups)))
    sig = signals.read(path)
    assert sig.names == ("wheel_center_z", "spring_travel")
    assert sig.units == ("m/s^2", "m")
    assert sig.rate == pytest.approx(400.0) and sig.n_samples == 12
    np.testing.assert_allclose(sig["wheel_center_z"], counts1 * 0.001 * 9.80665, rtol=1e-15)
    np.testing.assert_allclose(sig["spring_travel"], counts2 * 0.5 * 1e-3, rtol=1e-15)


def test_hand_laid_big_endian_float_file(tmp_path):
    """FLOATING_POINT data are physical values (SCALE not applied); big-endian by FORMAT."""
    values = np.array([1.5, -2.25, 3.0, 0.125], dtype=">f4")
    params = [
        ("CHANNELS", 1),
        ("DELTA_T", "0.001"),
        ("PTS_PER_FRAME", 4),
        ("PTS_PER_GROUP", 4),
        ("FRAMES", 1),
        ("DATA_TYPE", "FLOATING_POINT"),
        ("DESC.CHAN_1", "fz"),
        ("UNITS.CHAN_1", "kN"),
        ("SCALE.CHAN_1", "7"),
    ]
    path = tmp_path / "big.drv"
    path.write_bytes(rpc_bytes(params, values.tobytes(), endian=">"))
    sig = signals.read(path)
    np.testing.assert_array_equal(sig["fz"], values.astype(float) * 1e3)
    assert sig.units == ("N",) and sig.rate == pytest.approx(1000.0)


def random_signal(n, k, seed, rate=512.0):
    rng = np.random.default_rng(seed)
    scales = 10.0 ** rng.uniform(-3, 4, k)
    return Signal(
        rng.normal(size=(n, k)) * scales,
        rate,
        tuple(f"ch{i}" for i in range(k)),
        tuple(["m/s^2", "N", "m", "rad", "N*m"][i % 5] for i in range(k)),
    )


@settings(max_examples=40, deadline=None)
@given(
    n=st.integers(1, 3000),
    k=st.integers(1, 6),
    frame=st.sampled_from([1, 7, 256, 1024]),
    per_group=st.integers(1, 4),
    seed=st.integers(0, 2**31),
)
def test_int16_round_trip_is_exact_within_half_a_count(tmp_path_factory, n, k, frame, per_group, seed):
    """Every sample comes back within half a count of its channel, SCALE/2 = max|x| / 32752 / 2
    (plus 1e-12 relative for the float arithmetic), for any length, frame and group size."""
    sig = random_signal(n, k, seed)
    path = tmp_path_factory.mktemp("rpc") / "r.rsp"
    signals.write(path, sig, pts_per_frame=frame, frames_per_group=per_group)
    back, header = read_rpc3_with_header(path)
    assert back.names == sig.names and back.units == sig.units and back.n_samples == n
    assert back.rate == pytest.approx(sig.rate, rel=1e-12)
    half_count = np.abs(sig.data).max(axis=0) / INT_FULL_SCALE / 2
    assert np.all(np.abs(back.data - sig.data) <= half_count * (1 + 1e-9) + 1e-300)
    assert header["DATA_TYPE"] == "SHORT_INTEGER"


def test_int16_quantisation_is_really_used(tmp_path):
    """Not a float file in disguise: the error reaches a good part of half a count."""
    sig = random_signal(5000, 2, 1)
    signals.write(tmp_path / "q.rsp", sig)
    back = signals.read(tmp_path / "q.rsp")
    half_count = np.abs(sig.data).max(axis=0) / INT_FULL_SCALE / 2
    assert np.all(np.abs(back.data - sig.data).max(axis=0) > 0.9 * half_count)
    assert (tmp_path / "q.rsp").stat().st_size == 512 * 8 + 5 * 1024 * 2 * 2  # 5 frames of 1024, int16


@settings(max_examples=30, deadline=None)
@given(n=st.integers(1, 2000), k=st.integers(1, 4), seed=st.integers(0, 2**31))
def test_float32_round_trip_is_exact(tmp_path_factory, n, k, seed):
    """float32 numbers survive FLOATING_POINT bit for bit."""
    sig = random_signal(n, k, seed)
    sig = sig.with_data(sig.data.astype(np.float32).astype(float))
    path = tmp_path_factory.mktemp("rpc") / "f.tim"
    signals.write(path, sig, data_type="FLOATING_POINT", pts_per_frame=128)
    np.testing.assert_array_equal(signals.read(path).data, sig.data)


def test_all_zero_channel_and_channel_selection(tmp_path):
    sig = Signal(np.column_stack([np.zeros(10), np.arange(10.0)]), 100.0, ("idle", "ramp"), ("N", "m"))
    signals.write(tmp_path / "z.rsp", sig)
    back = signals.read(tmp_path / "z.rsp", channels=["ramp", "idle"])
    assert back.names == ("ramp", "idle")
    np.testing.assert_array_equal(back["idle"], 0.0)
    np.testing.assert_allclose(back["ramp"], np.arange(10.0), atol=9 / INT_FULL_SCALE / 2 * (1 + 1e-9))


def truncated_file(tmp_path, cut=100):
    sig = random_signal(3000, 3, 5)
    path = tmp_path / "cut.rsp"
    signals.write(path, sig, pts_per_frame=1024)
    full = path.read_bytes()
    path.write_bytes(full[:-cut])
    blocks = int(full[128 + 32 : 256].rstrip(b"\0"))  # record 2: NUM_HEADER_BLOCKS
    header_bytes = 512 * blocks
    expected = 3 * 1024 * 3 * 2  # 3 groups of one 1024-point frame, 3 channels, 2 bytes
    assert len(full) == header_bytes + expected
    return path, expected, expected - cut


def test_truncated_file_names_file_and_byte_counts(tmp_path):
    path, expected, found = truncated_file(tmp_path)
    with pytest.raises(
        FileFormatError,
        match=rf"cut\.rsp: truncated RPC III.*promises {expected} data bytes.*"
        rf"holds {found} after",
    ):
        signals.read(path)


def test_truncated_file_from_the_cli_is_exit_2_with_the_message(tmp_path, capsys):
    path, expected, found = truncated_file(tmp_path)
    assert main(["signals", "info", str(path)]) == 2
    err = capsys.readouterr().err
    assert "truncated RPC III" in err and str(expected) in err and str(found) in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_cli_info_of_a_good_rpc_file(tmp_path, capsys):
    sig = random_signal(800, 2, 9, rate=400.0)
    signals.write(tmp_path / "ok.rsp", sig)
    assert main(["signals", "info", str(tmp_path / "ok.rsp")]) == 0
    out = capsys.readouterr().out
    assert "400 Hz" in out and "ch0" in out and "ch1" in out and "duration  2 s" in out


def test_unknown_unit_and_bad_headers_are_clear_errors(tmp_path):
    params = [
        ("CHANNELS", 1),
        ("DELTA_T", "0.01"),
        ("PTS_PER_FRAME", 2),
        ("PTS_PER_GROUP", 2),
        ("FRAMES", 1),
        ("DESC.CHAN_1", "lever"),
        ("UNITS.CHAN_1", "furlong"),
        ("SCALE.CHAN_1", "1"),
    ]
    path = tmp_path / "unit.rsp"
    path.write_bytes(rpc_bytes(params, np.zeros(2, "<i2").tobytes()))
    with pytest.raises(UnitError, match=r"unit\.rsp, channel 1 'lever': unknown unit 'furlong'"):
        signals.read(path)
    path.write_bytes(rpc_bytes(params[:-1] + [("UNITS.CHAN_1", "N")], np.zeros(2, "<i2").tobytes()))
    with pytest.raises(FileFormatError, match="no SCALE.CHAN_1 keyword"):
        signals.read(path)
    (tmp_path / "not.rsp").write_bytes(b"hello" * 200)
    with pytest.raises(FileFormatError, match="not an RPC III file"):
        signals.read(tmp_path / "not.rsp")
    (tmp_path / "short.rsp").write_bytes(b"FORMAT")
    with pytest.raises(FileFormatError, match="too short"):
        signals.read(tmp_path / "short.rsp")


def test_lab_unit_spellings_are_mapped(tmp_path):
    """'N-m' and 'deg' as written by lab software become N*m and rad."""
    params = [
        ("CHANNELS", 2),
        ("DELTA_T", "0.01"),
        ("PTS_PER_FRAME", 2),
        ("PTS_PER_GROUP", 2),
        ("FRAMES", 1),
        ("DESC.CHAN_1", "my"),
        ("UNITS.CHAN_1", "N-m"),
        ("SCALE.CHAN_1", "1"),
        ("DESC.CHAN_2", "steer"),
        ("UNITS.CHAN_2", "deg"),
        ("SCALE.CHAN_2", "1"),
    ]
    path = tmp_path / "lab.rsp"
    path.write_bytes(rpc_bytes(params, np.array([3, 4, 90, 180], "<i2").tobytes()))
    sig = signals.read(path)
    assert sig.units == ("N*m", "rad")
    np.testing.assert_allclose(sig["steer"], [np.pi / 2, np.pi])
