"""The Signal container and unit conversion (checked against definitions: ISO 80000 factors)."""

import numpy as np
import pytest

from roadload.errors import InputError, UnitError
from roadload.signals import Signal, rate_from_time
from roadload.signals import _units as units


def test_signal_shape_time_and_access():
    sig = Signal(np.arange(12.0).reshape(6, 2), rate=200.0, names=("a", "b"), units=("m", "N"), t0=1.0)
    assert sig.n_samples == 6 and sig.n_channels == 2
    np.testing.assert_allclose(sig.time, 1.0 + np.arange(6) / 200.0)
    np.testing.assert_array_equal(sig["b"], [1, 3, 5, 7, 9, 11])
    assert sig.unit("b") == "N"
    with pytest.raises(ValueError):
        sig.data[0, 0] = 5.0  # read-only: a stage cannot change another stage's input


def test_trusted_signal_takes_over_only_an_array_it_can_own():
    """Signal._trusted(owned=True) makes the caller's array the Signal's, read-only and not copied, as the
    constructor's own copy would be (owning its memory, C order, float64); a view, another dtype or Fortran
    order would leave the Signal sharing or unlike the constructor's, and is refused."""
    data = np.arange(12.0).reshape(6, 2).copy()
    sig = Signal._trusted(data, 100.0, ("a", "b"), ("m", "N"), owned=True)
    assert sig.data is data and not data.flags.writeable
    checked = Signal(np.arange(12.0).reshape(6, 2), 100.0, ("a", "b"), ("m", "N"))
    for flag in ("c_contiguous", "owndata", "writeable"):
        assert getattr(sig.data.flags, flag) == getattr(checked.data.flags, flag)
    base = np.zeros((6, 4))
    for bad in (base[:, :2], np.zeros((6, 2), dtype=np.float32), np.asfortranarray(np.zeros((6, 2)))):
        with pytest.raises(ValueError, match="owning its memory"):
            Signal._trusted(bad, 100.0, ("a", "b"), ("m", "N"), owned=True)
    copied = Signal._trusted(base[:, :2], 100.0, ("a", "b"), ("m", "N"))  # the default copies
    assert copied.data.flags.owndata and base.flags.writeable


def test_signal_rejects_nan_with_channel_and_sample():
    data = np.zeros((10, 2))
    data[7, 1] = np.nan
    with pytest.raises(InputError, match=r"channel 'b'.*sample 7"):
        Signal(data, 100.0, ("a", "b"))


def test_unknown_channel_lists_existing():
    sig = Signal(np.zeros(4), 10.0, ("wheel_center_z",), ("m",))
    with pytest.raises(InputError, match="wheel_center_z"):
        sig["wheel_centre_z"]


def test_slice_time_and_pandas_round_trip():
    sig = Signal(np.arange(100.0), 50.0, ("x",), ("m",))
    part = sig.slice_time(0.5, 1.0)
    assert part.n_samples == 25 and part.t0 == pytest.approx(0.5)
    back = Signal.from_pandas(sig.to_pandas())
    np.testing.assert_array_equal(back.data, sig.data)
    assert back.rate == pytest.approx(50.0) and back.units == ("m",)


def test_rate_from_time_errors_name_the_sample():
    with pytest.raises(InputError, match="duplicated at sample 2"):
        rate_from_time(np.array([0.0, 0.1, 0.1, 0.3]))
    with pytest.raises(InputError, match="irregular sampling at sample 3"):
        rate_from_time(np.array([0.0, 0.1, 0.2, 0.35, 0.4]))
    assert rate_from_time(np.arange(5) / 400.0) == pytest.approx(400.0)


def test_units_to_si():
    # ISO 80000-3: standard gravity 9.80665 m/s^2; 1 deg = pi/180 rad; 1 lbf = 4.4482216152605 N
    value, si = units.to_si([1.0, 2.0], "g")
    np.testing.assert_allclose(value, [9.80665, 19.6133])
    assert si == "m/s^2"
    assert units.to_si(180.0, "deg")[0] == pytest.approx(np.pi)
    assert units.to_si(25.4, "[mm]")[0] == pytest.approx(0.0254)
    with pytest.raises(UnitError, match="furlong"):
        units.to_si(1.0, "furlong", where="channel 'x'")
