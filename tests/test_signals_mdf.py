"""MDF4 through asammdf (the ``[mdf]`` extra; the file is written by asammdf itself, the peer
implementation of the format): units to SI, one raster required unless rate= asks for
interpolation, and the channel that breaks the raster is named.

asammdf must be installed for the tests (it belongs in the ``[test]`` extra): a missing asammdf
fails this module on import, it is not skipped.
"""

import numpy as np
import pytest
from asammdf import MDF
from asammdf import Signal as MdfSignal

from roadload import signals
from roadload.errors import InputError, UnitError


def make_mf4(path, extra=()):
    t = np.arange(800) / 400.0
    mdf = MDF(version="4.10")
    mdf.append(
        [
            MdfSignal(np.sin(2 * np.pi * 5 * t), t, name="wheel_center_z", unit="g"),
            MdfSignal(1000 * t, t, name="travel", unit="mm"),
        ]
    )
    for item in extra:
        mdf.append([item])
    mdf.save(str(path), overwrite=True)
    mdf.close()
    return t


def test_mdf_channels_on_one_raster_are_read_in_si(tmp_path):
    t = make_mf4(tmp_path / "run.mf4")
    sig = signals.read(tmp_path / "run.mf4")
    assert sig.names == ("wheel_center_z", "travel") and sig.units == ("m/s^2", "m")
    assert sig.rate == pytest.approx(400.0) and sig.n_samples == 800
    np.testing.assert_allclose(sig["wheel_center_z"], 9.80665 * np.sin(2 * np.pi * 5 * t), rtol=1e-12)
    np.testing.assert_allclose(sig["travel"], t, rtol=1e-12)


def test_mdf_mixed_rates_need_rate_and_the_odd_channel_is_named(tmp_path):
    """A 100 Hz force next to 400 Hz accelerations: without rate= an error naming 'fz'; with
    rate=400 the linear ramp 'fz' = 50 N/s * t is interpolated exactly (linear interpolation of a
    line) over the common span."""
    slow = np.arange(200) / 100.0
    make_mf4(tmp_path / "mixed.mf4", extra=[MdfSignal(50.0 * slow, slow, name="fz", unit="kN")])
    with pytest.raises(InputError, match=r"mixed\.mf4: channel 'fz' is sampled at 100 Hz.*pass rate="):
        signals.read(tmp_path / "mixed.mf4")
    sig = signals.read(tmp_path / "mixed.mf4", rate=400.0, channels=["travel", "fz"])
    assert sig.names == ("travel", "fz") and sig.rate == 400.0
    assert sig.t0 == 0.0 and sig.time[-1] <= slow[-1] + 1e-12
    np.testing.assert_allclose(sig["fz"], 50e3 * sig.time, rtol=1e-12, atol=1e-9)


def test_mdf_unknown_channel_and_unit(tmp_path):
    t = make_mf4(
        tmp_path / "run.mf4",
        extra=[MdfSignal(np.ones(800), np.arange(800) / 400.0, name="odd", unit="furlong")],
    )
    assert t.size == 800
    with pytest.raises(InputError, match=r"no channel 'nope' in the MDF file"):
        signals.read(tmp_path / "run.mf4", channels=["nope"])
    with pytest.raises(UnitError, match=r"run\.mf4, channel 'odd': unknown unit 'furlong'"):
        signals.read(tmp_path / "run.mf4")


def _long_mf4(path, n=10_007, nan_at=None):
    rng = np.random.default_rng(2)
    t = 12.5 + np.arange(n) / 1000.0
    z = rng.normal(size=n)
    if nan_at is not None:
        z[nan_at] = np.nan
    mdf = MDF(version="4.10")
    mdf.append([MdfSignal(z.astype(np.float32), t, name="acc_z", unit="g"),
                MdfSignal(rng.normal(size=n), t, name="travel", unit="mm")])
    mdf.save(str(path), overwrite=True)
    mdf.close()


@pytest.mark.parametrize("block", [999, 10_007, 50_000])
def test_mdf_blocks_equal_the_whole_file_read(tmp_path, block):
    """Record ranges read through asammdf (MDF.get(record_offset, record_count)) and joined are
    the whole-file read (read_mdf, the same library reading it all) float for float."""
    from roadload.signals._io_mdf import Mdf4Blocks

    _long_mf4(tmp_path / "long.mf4")
    whole = signals.read(tmp_path / "long.mf4", channels=["travel", "acc_z"])
    reader = Mdf4Blocks(tmp_path / "long.mf4", ["travel", "acc_z"])
    assert reader.names == whole.names and reader.units == whole.units == ("m", "m/s^2")
    assert reader.n_samples == whole.n_samples and reader.t0 == whole.t0 and reader.rate == whole.rate
    parts = list(reader.blocks(block))
    assert [s for s, _ in parts] == list(range(0, whole.n_samples, block))
    np.testing.assert_array_equal(np.concatenate([d for _, d in parts]), whole.data)


def test_mdf_nan_in_a_later_block_is_named_with_channel_sample_and_time(tmp_path):
    from roadload.signals._io_mdf import Mdf4Blocks

    _long_mf4(tmp_path / "long.mf4", nan_at=7321)
    with pytest.raises(InputError, match=r"long\.mf4: channel 'acc_z' is not finite \(nan\) at sample 7321, "
                                         r"t = 19.821 s"):
        list(Mdf4Blocks(tmp_path / "long.mf4", ["acc_z", "travel"]).blocks(1000))


def test_mdf_blocks_name_a_missing_channel(tmp_path):
    from roadload.signals._io_mdf import Mdf4Blocks

    _long_mf4(tmp_path / "long.mf4")
    with pytest.raises(InputError, match="no channel 'acc_x' in the MDF file; its channels are: .*acc_z"):
        Mdf4Blocks(tmp_path / "long.mf4", ["acc_x"])


def test_mdf_truncated_file_is_named_before_any_block(tmp_path):
    """A file cut off (the logger stopped mid-write) is found when it is opened, before a block is read."""
    from roadload.errors import FileFormatError
    from roadload.signals._io_mdf import Mdf4Blocks

    _long_mf4(tmp_path / "long.mf4", n=100_000)
    data = (tmp_path / "long.mf4").read_bytes()
    (tmp_path / "cut.mf4").write_bytes(data[:len(data) // 2])
    with pytest.raises(FileFormatError, match=r"cut\.mf4: not a readable MDF file"):
        Mdf4Blocks(tmp_path / "cut.mf4", ["acc_z"])
    with pytest.raises(FileFormatError, match=r"cut\.mf4: not a readable MDF file"):
        signals.read(tmp_path / "cut.mf4")
