"""Reading and writing Signals, the format chosen by the file's extension.

=====================  ============================  ==============================
extension              format                        module
=====================  ============================  ==============================
.csv, .txt             CSV (names, units, time)      :mod:`roadload.signals._io_csv`
.rsp, .drv, .tim, .rpc RPC III (MTS)                 :mod:`roadload.signals._io_rpc3`
.mf4, .mdf             ASAM MDF4 (extra ``[mdf]``)   :mod:`roadload.signals._io_mdf` (read only)
.parquet               roadload Parquet              :mod:`roadload._io`
=====================  ============================  ==============================
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from roadload.errors import FileFormatError, InputError
from roadload.signals._core import Signal, rate_from_time

_CSV = (".csv", ".txt")
_RPC = (".rsp", ".drv", ".tim", ".rpc")
_MDF = (".mf4", ".mdf")
_PARQUET = (".parquet",)
_KNOWN = _CSV + _RPC + _MDF + _PARQUET


def read(path, *, rate: float | None = None, channels=None, **opts) -> Signal:
    """Read a measurement file into a :class:`Signal` in SI units.

    Parameters
    ----------
    path : str or Path
    rate : float, optional
        CSV without a time column: the sample rate in Hz (with a time column it must agree).
        MDF4: interpolate the channels onto one raster at this rate. RPC III / Parquet carry
        their own rate; a different stated rate is an error (use :func:`resample`).
    channels : names, optional
        Channels to keep, in this order (default all).
    **opts
        Format options: CSV ``delimiter``, ``t0``.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in _KNOWN:
        raise InputError(f"{path}: unknown signal file type '{suffix}'; roadload reads {', '.join(_KNOWN)}")
    if not path.is_file():
        raise InputError(f"cannot read '{path}': no such file")
    _no_opts(path, opts, ("delimiter", "t0") if suffix in _CSV else ())
    if rate is not None and not (isinstance(rate, (int, float)) and np.isfinite(rate) and rate > 0):
        raise InputError(f"{path}: rate must be a positive number of Hz; got {rate!r}")
    if suffix in _CSV:
        from roadload.signals._io_csv import read_csv

        return read_csv(path, rate=rate, channels=channels, **opts)
    if suffix in _MDF:
        from roadload.signals._io_mdf import read_mdf

        return read_mdf(path, rate=rate, channels=channels)
    if suffix in _RPC:
        from roadload.signals._io_rpc3 import read_rpc3

        sig = read_rpc3(path, channels=channels)
    else:
        sig = read_parquet(path)
        if channels is not None:
            sig = sig.select(channels)
    if rate is not None and not np.isclose(float(rate), sig.rate, rtol=1e-6, atol=0.0):
        raise InputError(
            f"{path}: the file is sampled at {sig.rate:.9g} Hz but rate={rate} Hz was stated; "
            "drop rate= or resample with roadload.signals.resample"
        )
    return sig


def write(path, signal: Signal, **opts) -> None:
    """Write ``signal`` in the format of the extension (CSV, RPC III, Parquet).

    RPC III options: ``data_type`` ('SHORT_INTEGER' default, or 'FLOATING_POINT'),
    ``pts_per_frame``, ``frames_per_group``. CSV: ``delimiter``.

    Parameters
    ----------
    path : str or os.PathLike
        File to write; its extension picks the format: ``.csv``/``.txt`` (CSV), ``.rsp``/``.drv``/``.tim``/``.rpc``
        (RPC III) or ``.parquet``.
    signal : Signal
        The signal to write.
    **opts
        Format options (above); an option the format does not take is an error.
    """
    path = Path(path)
    if not isinstance(signal, Signal):
        raise InputError(f"write needs a roadload.signals.Signal; got {type(signal).__name__}")
    suffix = path.suffix.lower()
    if suffix in _CSV:
        from roadload.signals._io_csv import write_csv

        _no_opts(path, opts, ("delimiter",))
        write_csv(path, signal, **opts)
    elif suffix in _RPC:
        from roadload.signals._io_rpc3 import write_rpc3

        _no_opts(path, opts, ("data_type", "pts_per_frame", "frames_per_group"))
        write_rpc3(path, signal, **opts)
    elif suffix in _PARQUET:
        from roadload._io import write_parquet

        _no_opts(path, opts, ())
        write_parquet(path, signal)
    else:
        writable = _CSV + _RPC + _PARQUET
        raise InputError(f"{path}: roadload cannot write '{suffix}' files; it writes {', '.join(writable)}")


def _no_opts(path: Path, opts: dict, allowed: tuple[str, ...]) -> None:
    unknown = sorted(set(opts) - set(allowed))
    if unknown:
        accepted = ", ".join(allowed) if allowed else "none"
        raise InputError(
            f"{path}: unknown option(s) {', '.join(unknown)} for a '{path.suffix}' file; accepted: {accepted}"
        )


def read_parquet(path) -> Signal:
    """Read back a Signal written as Parquet (:func:`write`): a ``time`` column, one per channel.

    Parameters
    ----------
    path : str or os.PathLike
        The Parquet file.

    Returns
    -------
    Signal
        The channels with their units; the rate from the file's metadata, else from its time column.
    """
    from roadload._io import read_parquet_columns

    time, data, names, units, rate = read_parquet_columns(path)
    if rate is None:
        rate = rate_from_time(time, where=str(path))
    return Signal(data, rate, tuple(names), tuple(units), float(time[0]))


class ParquetBlocks:
    """A Parquet time history (as :func:`write` makes it) read row group by row group.

    ``names``, ``units``, ``rate``, ``t0`` and ``n_samples`` come from the file's metadata and its
    first two times; :meth:`blocks` yields ``(start, data (n, k))`` in SI units, about
    ``block_samples`` rows at a time (whole row groups).

    Parameters
    ----------
    path : str or os.PathLike
        The Parquet file.
    """

    def __init__(self, path) -> None:
        import json

        import pyarrow.parquet as pq

        self.path = Path(path)
        try:
            self._file = pq.ParquetFile(self.path)
        except (OSError, ValueError) as exc:
            raise FileFormatError(f"{self.path}: cannot be read as Parquet: {exc}") from None
        meta = self._file.schema_arrow.metadata or {}
        units = json.loads(meta.get(b"roadload.units", b"{}"))
        self.names = tuple(n for n in self._file.schema_arrow.names if n != "time")
        self.units = tuple(units.get(n, "1") for n in self.names)
        self.n_samples = self._file.metadata.num_rows
        head = self._file.read_row_group(0, columns=["time"]).column("time").to_numpy()
        self.t0 = float(head[0])
        if b"roadload.rate" in meta:
            self.rate = float(meta[b"roadload.rate"])
        elif head.size >= 2:
            self.rate = 1.0 / float(head[1] - head[0])
        else:
            raise FileFormatError(f"{self.path}: no sample rate in the metadata and a first row group of one row")

    @property
    def duration(self) -> float:
        return (self.n_samples - 1) / self.rate

    def blocks(self, block_samples: int):
        """Yield ``(start, data)`` blocks of ``block_samples`` rows (the last one shorter).

        The file is read one row group at a time (a group longer than a block in batches of a
        block): pyarrow's ``iter_batches`` over the whole file reads ahead, and its pool kept
        0.6 GB for 12 million rows of 8 channels (a 10 h report read back 2.1 GB), against 7 MB
        one group at a time (and 2.7x faster).
        """
        block_samples = max(1, int(block_samples))
        start, parts, held = 0, [], 0
        for part in self._parts(block_samples):
            parts.append(part)
            held += part.shape[0]
            while held >= block_samples:
                joined = parts[0] if len(parts) == 1 else np.concatenate(parts)
                yield start, joined[:block_samples]
                start += block_samples
                parts = [joined[block_samples:]] if joined.shape[0] > block_samples else []
                held = joined.shape[0] - block_samples
        if held:
            yield start, parts[0] if len(parts) == 1 else np.concatenate(parts)
            start += held
        if start != self.n_samples:
            raise FileFormatError(f"{self.path}: truncated: the data end at sample {start} of {self.n_samples}")

    def _parts(self, block_samples: int):
        """The file's rows as arrays (n, k), group by group (a long group in batches)."""
        columns = list(self.names)
        meta = self._file.metadata
        for group in range(meta.num_row_groups):
            if meta.row_group(group).num_rows <= block_samples:
                tables = [self._file.read_row_group(group, columns=columns)]
            else:
                tables = self._file.iter_batches(batch_size=block_samples, row_groups=[group], columns=columns)
            for table in tables:
                yield (np.column_stack([table.column(n).to_numpy(zero_copy_only=False).astype(float)
                                        for n in columns]) if columns else np.empty((table.num_rows, 0)))


def read_parquet_envelope(path, max_rows: int, buckets: int = 10_000) -> tuple[Signal, bool]:
    """A Parquet time history, or for a longer one its min/max envelope, read in constant memory.

    Parameters
    ----------
    path : str or os.PathLike
        The Parquet file (as :func:`write` makes it).
    max_rows : int
        Longest record read whole.
    buckets : int
        Buckets of the envelope of a longer record (two rows each: a chart draws a few thousand points).

    Returns
    -------
    Signal
        The record; or, with more than ``max_rows`` rows, the minimum and the maximum of each
        channel over consecutive buckets of samples (two rows a bucket, at the bucket's rate x 2):
        every peak kept, to the bucket's time; a picture of the record, not a signal to
        analyse (no spectra or counts from it).
    bool
        True for an envelope.
    """
    reader = ParquetBlocks(path)
    n = reader.n_samples
    if n <= max_rows:
        return read_parquet(path), False
    bucket = -(-n // max(1, min(buckets, max_rows // 2)))
    lows, highs = [], []
    for _, data in reader.blocks(bucket * max(1, 1_000_000 // bucket)):
        full = data.shape[0] // bucket * bucket
        parts = [data[:full].reshape(-1, bucket, data.shape[1])]
        if full < data.shape[0]:
            parts.append(data[full:][None])
        for part in parts:
            lows.append(part.min(axis=1))
            highs.append(part.max(axis=1))
    low, high = np.concatenate(lows), np.concatenate(highs)
    envelope = np.empty((2 * low.shape[0], low.shape[1]))
    envelope[0::2], envelope[1::2] = low, high
    return Signal(envelope, 2.0 * reader.rate / bucket, reader.names, reader.units, reader.t0), True
