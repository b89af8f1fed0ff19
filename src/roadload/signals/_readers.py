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

from roadload.errors import InputError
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
