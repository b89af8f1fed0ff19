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

import gc
import sys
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
    mdf = _open_mdf(asammdf, path)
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


def _open_mdf(asammdf, path: Path):
    """``asammdf.MDF(path)``, or one FileFormatError naming the file. A file asammdf cannot parse
    (e.g. cut off) leaves a half-built object whose ``__del__`` fails in turn ("Exception
    ignored in MDF4.__del__"): it is collected here with that noise silenced."""
    try:
        return asammdf.MDF(str(path))
    except Exception as exc:  # asammdf raises many types for a file it cannot parse
        message = f"{path}: not a readable MDF file ({exc})"
    hook = sys.unraisablehook
    sys.unraisablehook = lambda _unraisable: None
    try:
        gc.collect()
    finally:
        sys.unraisablehook = hook
    raise FileFormatError(message)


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


class Mdf4Blocks:
    """Channels of an MDF4 file on one raster, read ``block_samples`` records at a time.

    asammdf reads a record range of a channel (``MDF.get(..., record_offset, record_count)``),
    so an hours-long file is never held whole. As for :func:`read_mdf` without ``rate=``, the
    chosen channels must share one uniform raster; it is checked block by block (time stamps
    equal across channels within 1e-6 of an interval, every interval within 1e-6 of the largest
    time or 1e-3 of the interval of the first block's median interval). ``names``, ``units``
    (SI), ``rate``, ``t0`` and ``n_samples`` are known after opening.

    Parameters
    ----------
    path : str or os.PathLike
        The MDF4 file (.mf4, .mdf).
    channels : sequence of str
        The channels to read (each must appear once in the file).
    """

    def __init__(self, path, channels) -> None:
        asammdf = require("asammdf", "mdf", "reading MDF4 files")
        self.path = path = Path(path)
        if not path.is_file():
            raise InputError(f"cannot read '{path}': no such file")
        self._mdf = _open_mdf(asammdf, path)
        self.names = tuple([channels] if isinstance(channels, str) else channels)
        self._where: list[tuple[int, int]] = []
        counts = []
        available = [n for n in self._mdf.channels_db if n]
        for name in self.names:
            if name not in self._mdf.channels_db:
                raise InputError(f"{path}: no channel '{name}' in the MDF file; its channels are: "
                                 f"{', '.join(available)}")
            if len(self._mdf.channels_db[name]) > 1:
                raise InputError(f"{path}: channel name '{name}' appears in {len(self._mdf.channels_db[name])} "
                                 "groups of the MDF file; roadload cannot tell which one is meant")
            group, index = self._mdf.channels_db[name][0]
            self._where.append((group, index))
            counts.append(int(self._mdf.groups[group].channel_group.cycles_nr))
        if len(set(counts)) > 1:
            raise InputError(f"{path}: the channels {', '.join(self.names)} hold {', '.join(map(str, counts))} "
                             "samples: they do not share one raster (read the file with rate= to interpolate)")
        self.n_samples = counts[0]
        head = [self._get(k, 0, min(self.n_samples, 60_000)) for k in range(len(self.names))]
        first = head[0][1]
        self.rate = rate_from_time(first, where=f"{path}, time stamps of channel '{self.names[0]}'")
        self.t0 = float(first[0])
        self._units = [unit for _, _, unit in head]
        self.units = tuple(_units.to_si(np.zeros(1), unit or "1", f"{path}, channel '{name}'")[1]
                           for name, unit in zip(self.names, self._units, strict=True))
        last = self._get(0, self.n_samples - 1, 1)[1]
        self._tol = max(1e-6 * max(abs(self.t0), abs(float(last[-1]))), 1e-3 / self.rate)
        self._mdf.close()  # each pass of :meth:`blocks` opens the file again (a chain may read it twice)
        self._asammdf = asammdf

    @property
    def duration(self) -> float:
        """Time from the first to the last sample, s."""
        return (self.n_samples - 1) / self.rate

    def _get(self, k: int, start: int, count: int) -> tuple[np.ndarray, np.ndarray, str]:
        group, index = self._where[k]
        item = self._mdf.get(group=group, index=index, record_offset=start, record_count=count)
        samples = np.asarray(item.samples)
        if samples.ndim != 1 or samples.dtype.kind not in "iufb":
            raise FileFormatError(f"{self.path}: channel '{self.names[k]}' holds {samples.dtype} samples of shape "
                                  f"{samples.shape}; roadload reads numeric scalar channels only")
        if samples.shape[0] != count:
            raise FileFormatError(f"{self.path}: truncated: channel '{self.names[k]}' ends at sample "
                                  f"{start + samples.shape[0]} of the {self.n_samples} its header announces")
        return samples.astype(float), np.asarray(item.timestamps, dtype=float), item.unit or ""

    def blocks(self, block_samples: int):
        """Yield ``(start, data)``: the channels (n, k) in SI units, ``block_samples`` records at a time.

        Parameters
        ----------
        block_samples : int
            Records per block (the last block is shorter).
        """
        block_samples = max(1, int(block_samples))
        previous = None
        self._mdf = _open_mdf(self._asammdf, self.path)
        try:
            for start in range(0, self.n_samples, block_samples):
                count = min(block_samples, self.n_samples - start)
                columns, stamps = [], None
                for k, name in enumerate(self.names):
                    samples, times, _ = self._get(k, start, count)
                    if stamps is None:
                        stamps = times
                        self._check_time(stamps, start, previous)
                    elif not np.allclose(times, stamps, rtol=0.0, atol=1e-6 / self.rate):
                        i = int(np.flatnonzero(~np.isclose(times, stamps, rtol=0.0, atol=1e-6 / self.rate))[0])
                        raise InputError(f"{self.path}: channel '{name}' is stamped t = {times[i]:.9g} s at sample "
                                         f"{start + i}, channel '{self.names[0]}' t = {stamps[i]:.9g} s: they do "
                                         "not share one raster (read the file with rate= to interpolate)")
                    bad = np.flatnonzero(~np.isfinite(samples))
                    if bad.size:
                        raise FileFormatError(f"{self.path}: channel '{name}' is not finite ({samples[bad[0]]}) at "
                                              f"sample {start + bad[0]}, t = {stamps[bad[0]]:.9g} s; roadload needs "
                                              "finite samples (repair or cut the record first)")
                    columns.append(_units.to_si(samples, self._units[k] or "1", f"{self.path}, channel '{name}'")[0])
                previous = float(stamps[-1])
                yield start, np.column_stack(columns)
        finally:
            self._mdf.close()

    def _check_time(self, stamps: np.ndarray, start: int, previous: float | None) -> None:
        joined = stamps if previous is None else np.concatenate([[previous], stamps])
        offset = start if previous is None else start - 1
        steps = np.diff(joined)
        off = np.flatnonzero((steps <= 0) | (np.abs(steps - 1.0 / self.rate) > self._tol))
        if off.size:
            i = int(off[0]) + 1
            raise InputError(f"{self.path}, time stamps of channel '{self.names[0]}': irregular sampling at sample "
                             f"{offset + i} (interval {steps[off[0]]:.9g} s, expected {1.0 / self.rate:.9g} s); "
                             "roadload needs uniform sampling: resample the file first")
