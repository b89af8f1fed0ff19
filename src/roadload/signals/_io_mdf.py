"""MDF4 (ASAM MDF, .mf4/.mdf) measurement files through the optional package asammdf (``[mdf]``).

MDF stores each channel with its own time stamps, and channels of one file are often sampled at
different rates. roadload's Signal is one uniform raster, so:

- without ``rate=`` the chosen channels must already share one uniform raster (same start,
  rate and length); the error names the first channel that does not and how it is sampled;
- with ``rate=`` (Hz) every chosen channel is linearly interpolated onto the raster
  ``t0 + i / rate`` over the time span that all of them cover. Linear interpolation does not
  filter: to go below a channel's own rate without aliasing, low-pass it first (or read at its
  rate and use :func:`roadload.signals.resample`).

Units are converted to SI (an empty unit is dimensionless; an unknown one is an error).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from roadload.errors import FileFormatError, InputError, require
from roadload.signals import _units
from roadload.signals._core import Signal, rate_from_time


def read_mdf(path, *, rate: float | None = None, channels=None) -> Signal:
    """Read channels of an MDF4 file into one Signal (see the module docstring)."""
    asammdf = require("asammdf", "mdf", "reading MDF4 files")
    path = Path(path)
    if not path.is_file():
        raise InputError(f"cannot read '{path}': no such file")
    try:
        mdf = asammdf.MDF(str(path))
    except Exception as exc:  # asammdf raises many types for a file it cannot parse
        raise FileFormatError(f"{path}: not a readable MDF file ({exc})") from None
    try:
        records = _channels(path, mdf, channels)
    finally:
        mdf.close()
    if not records:
        raise FileFormatError(f"{path}: the MDF file holds no data channel")
    if rate is None:
        time, rate = _common_raster(path, records)
        columns = [samples for _, samples, _, _ in records]
    else:
        rate = float(rate)
        if not np.isfinite(rate) or rate <= 0:
            raise InputError(f"rate must be a positive number of Hz; got {rate}")
        time = _raster(path, records, rate)
        columns = [np.interp(time, stamps, samples) for _, samples, stamps, _ in records]
    names, values, units = [], [], []
    for (name, _, _, unit), column in zip(records, columns, strict=True):
        converted, si = _units.to_si(column, unit or "1", f"{path}, channel '{name}'")
        names.append(name)
        values.append(converted)
        units.append(si)
    try:
        return Signal(np.column_stack(values), rate, tuple(names), tuple(units), float(time[0]))
    except InputError as exc:
        raise FileFormatError(f"{path}: {exc}") from None


def _channels(path: Path, mdf, channels) -> list[tuple[str, np.ndarray, np.ndarray, str]]:
    if channels is None:
        found = list(mdf.iter_channels(skip_master=True))
    else:
        wanted = [channels] if isinstance(channels, str) else list(channels)
        available = [n for n in mdf.channels_db if n]
        found = []
        for name in wanted:
            if name not in mdf.channels_db:
                raise InputError(
                    f"{path}: no channel '{name}' in the MDF file; its channels are: {', '.join(available)}"
                )
            if len(mdf.channels_db[name]) > 1:
                raise InputError(
                    f"{path}: channel name '{name}' appears in {len(mdf.channels_db[name])} groups "
                    "of the MDF file; roadload cannot tell which one is meant"
                )
            found.append(mdf.get(name))
    records = []
    for item in found:
        samples = np.asarray(item.samples)
        if samples.ndim != 1 or samples.dtype.kind not in "iufb":
            raise FileFormatError(
                f"{path}: channel '{item.name}' holds {samples.dtype} samples of shape "
                f"{samples.shape}; roadload reads numeric scalar channels only"
            )
        records.append(
            (item.name, samples.astype(float), np.asarray(item.timestamps, dtype=float), item.unit or "")
        )
    return records


def _common_raster(path: Path, records) -> tuple[np.ndarray, float]:
    first_name, _, first_time, _ = records[0]
    rate = rate_from_time(first_time, where=f"{path}, time stamps of channel '{first_name}'")
    for name, _, stamps, _ in records[1:]:
        same = stamps.size == first_time.size and np.allclose(stamps, first_time, rtol=0.0, atol=1e-6 / rate)
        if not same:
            own = rate_from_time(stamps, where=f"{path}, time stamps of channel '{name}'")
            raise InputError(
                f"{path}: channel '{name}' is sampled at {own:g} Hz from t={stamps[0]:g} s "
                f"({stamps.size} samples), channel '{first_name}' at {rate:g} Hz from "
                f"t={first_time[0]:g} s ({first_time.size} samples); "
                "they do not share one raster: pass rate= (Hz) to interpolate them onto one"
            )
    return first_time, rate


def _raster(path: Path, records, rate: float) -> np.ndarray:
    for name, _, stamps, _ in records:
        if stamps.size < 2 or np.any(np.diff(stamps) <= 0):
            raise FileFormatError(
                f"{path}: channel '{name}' has fewer than 2 samples or time stamps that do not "
                "increase; it cannot be interpolated"
            )
    start = max(stamps[0] for _, _, stamps, _ in records)
    stop = min(stamps[-1] for _, _, stamps, _ in records)
    if stop <= start:
        raise InputError(f"{path}: the chosen channels share no common time span")
    n = int(np.floor((stop - start) * rate * (1 + 1e-12))) + 1
    return start + np.arange(n) / rate
