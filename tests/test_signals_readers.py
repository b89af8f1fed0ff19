"""Dispatch by extension: Parquet through roadload._io, stated rates checked against the
file's own, names made unique, unknown formats and options refused with the accepted list."""

import numpy as np
import pytest

from roadload import signals
from roadload.errors import InputError
from roadload.signals import Signal


def sample_signal():
    t = np.arange(400) / 200.0
    return Signal(np.column_stack([np.sin(t), np.cos(t)]), 200.0, ("az", "fz"), ("m/s^2", "N"), t0=0.5)


def test_parquet_round_trip_and_channel_selection(tmp_path):
    sig = sample_signal()
    signals.write(tmp_path / "run.parquet", sig)
    back = signals.read(tmp_path / "run.parquet", channels=["fz"])
    assert back.names == ("fz",) and back.units == ("N",) and back.rate == 200.0 and back.t0 == 0.5
    np.testing.assert_array_equal(back["fz"], sig["fz"])


@pytest.mark.parametrize("name", ["run.parquet", "run.rsp"])
def test_a_stated_rate_must_agree_with_the_file(tmp_path, name):
    signals.write(tmp_path / name, sample_signal())
    assert signals.read(tmp_path / name, rate=200.0).rate == pytest.approx(200.0)
    with pytest.raises(InputError, match=r"sampled at 200 Hz but rate=100.0 Hz was stated"):
        signals.read(tmp_path / name, rate=100.0)


def test_write_refuses_unknown_formats_and_options(tmp_path):
    with pytest.raises(InputError, match=r"cannot write '\.mf4' files; it writes \.csv"):
        signals.write(tmp_path / "x.mf4", sample_signal())
    with pytest.raises(InputError, match="unknown option.*bits.*accepted: data_type"):
        signals.write(tmp_path / "x.rsp", sample_signal(), bits=12)
    with pytest.raises(InputError, match="SHORT_INTEGER"):
        signals.write(tmp_path / "x.rsp", sample_signal(), data_type="double")
    with pytest.raises(InputError, match="needs a roadload.signals.Signal"):
        signals.write(tmp_path / "x.csv", np.zeros(3))


def test_rpc_repeated_descriptions_become_unique_names(tmp_path):
    """Lab files often repeat a description; the channel number keeps the names unique."""
    sig = Signal(np.ones((4, 3)), 100.0, ("a", "b", "c"), ("N", "N", "N"))
    signals.write(tmp_path / "dup.rsp", sig)
    raw = (
        (tmp_path / "dup.rsp")
        .read_bytes()
        .replace(b"DESC.CHAN_2" + b"\0" * 21 + b"b", b"DESC.CHAN_2" + b"\0" * 21 + b"a")
    )
    (tmp_path / "dup.rsp").write_bytes(raw)
    assert signals.read(tmp_path / "dup.rsp").names == ("a_1", "a_2", "c")
