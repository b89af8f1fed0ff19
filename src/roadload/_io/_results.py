"""Results folders written atomically: a run writes into a staging folder next to the target and
renames it into place only when everything is written, so a failed or killed run never leaves a
half-written results folder and a re-run never corrupts a finished one.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from roadload.errors import InputError


@contextmanager
def results_folder(target: str | os.PathLike) -> Iterator[Path]:
    """Yield a staging folder; on success it replaces ``target`` (an old one is removed last)."""
    target = Path(target)
    parent = target.resolve().parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create the results folder '{target}': {exc.strerror}") from None
    if target.exists() and not target.is_dir():
        raise InputError(f"results path '{target}' exists and is not a folder")
    staging = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".partial", dir=parent))
    os.chmod(staging, 0o777 & ~_umask())  # mkdtemp makes it private; a results folder is not
    try:
        yield staging
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    old = None
    if target.exists():
        old = parent / f".{target.name}.old-{os.getpid()}"
        os.replace(target, old)
    os.replace(staging, target)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and a rename."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def to_jsonable(value):
    """Plain JSON types from numpy scalars/arrays, dataclasses' dicts, tuples; NaN/inf -> None."""
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        value = float(value)
        return value if math.isfinite(value) else None
    if isinstance(value, (np.bool_,)):
        return bool(value)
    if isinstance(value, Path):
        return str(value)
    return value


def write_json(path: str | os.PathLike, obj) -> None:
    atomic_write_text(path, json.dumps(to_jsonable(obj), indent=2, sort_keys=False) + "\n")


def write_parquet(path: str | os.PathLike, signal, *, float32: bool = False) -> None:
    """A Signal as a Parquet table: a ``time`` column, one column per channel, units in metadata
    (channels as float32 with ``float32=True``; time stays float64)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    dtype = np.float32 if float32 else np.float64
    columns = {"time": signal.time}
    columns.update({name: np.asarray(signal[name], dtype=dtype) for name in signal.names})
    table = pa.table(columns)
    meta = {
        b"roadload.units": json.dumps(dict(zip(signal.names, signal.units))).encode(),
        b"roadload.rate": repr(signal.rate).encode(),
    }
    table = table.replace_schema_metadata({**(table.schema.metadata or {}), **meta})
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    pq.write_table(table, tmp, use_dictionary=False)  # measured floats are distinct: a dictionary only costs
    os.replace(tmp, path)


def read_parquet_columns(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray, list[str], list[str], float | None]:
    """The columns of a Parquet file written by :func:`write_parquet`.

    Parameters
    ----------
    path : str or os.PathLike
        The Parquet file.

    Returns
    -------
    time : ndarray (n,)
        The ``time`` column, s.
    data : ndarray (n, k)
        The other columns, one per channel.
    names : list of str
        The channel names.
    units : list of str
        The unit of each channel (``"1"`` where the file names none).
    rate : float or None
        The sample rate in Hz stored in the metadata, or None when absent.
    """
    import pyarrow.parquet as pq

    table = pq.read_table(path)
    meta = table.schema.metadata or {}
    units = json.loads(meta.get(b"roadload.units", b"{}"))
    rate = float(meta[b"roadload.rate"]) if b"roadload.rate" in meta else None
    names = [n for n in table.column_names if n != "time"]
    time = table.column("time").to_numpy()
    data = np.column_stack([table.column(n).to_numpy() for n in names])
    return time, data, names, [units.get(n, "1") for n in names], rate
