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
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from roadload.errors import InputError

STAMP = ".roadload-results"
"""The file roadload writes into every folder it owns; only such a folder may be replaced."""

_STAMP_TEXT = ("This folder was written by roadload. A later run with the same --out replaces it whole;\n"
               "remove this file to keep roadload from ever replacing the folder.\n")


def _inside(path: Path, folder: Path) -> bool:
    return path == folder or folder in path.parents


def check_results_target(target: str | os.PathLike, inputs: Iterable[str | os.PathLike] = (),
                         force: bool = False) -> Path:
    """Refuse, before anything is computed, a results folder that would destroy what roadload did not write.

    The rule: ``target`` may be a new path, an empty folder, or a folder holding the stamp file
    :data:`STAMP` (a folder roadload wrote); a non-empty folder without the stamp is refused unless
    ``force``. Never accepted, even with ``force``: an existing file, the current folder or a folder
    holding it, and a folder holding one of ``inputs`` (replacing it would delete the input). Stale
    staging folders of killed runs next to the target are removed.

    Parameters
    ----------
    target : str or os.PathLike
        The results folder a command is about to write.
    inputs : iterable of str or os.PathLike
        The files the command reads (job, model, measurement files).
    force : bool
        Replace a non-empty folder without the stamp (``--force``).

    Returns
    -------
    Path
        ``target`` as given.

    Raises
    ------
    InputError
        One line naming the path and what would be accepted.
    """
    target = Path(target)
    resolved = target.resolve()
    if resolved == Path(resolved.anchor):
        raise InputError(f"results folder '{target}' is the root folder; name a new folder, e.g. --out results")
    if _inside(Path.cwd().resolve(), resolved):
        raise InputError(f"results folder '{target}' is (or holds) the current folder, which a results folder "
                         "would replace; name a new folder, e.g. --out results")
    if target.exists() and not target.is_dir():
        raise InputError(f"results path '{target}' exists and is a file, not a folder; name a folder, "
                         "e.g. --out results")
    for path in inputs:
        if path is not None and _inside(Path(path).resolve(), resolved):
            raise InputError(f"results folder '{target}' holds the input '{path}', which replacing the folder "
                             "would delete; name another folder for the results")
    if target.is_dir() and not (target / STAMP).is_file() and any(target.iterdir()) and not force:
        raise InputError(f"results folder '{target}' exists, is not empty and was not written by roadload "
                         f"(no {STAMP} file): refusing to replace it; name a new folder, or add --force "
                         "to replace it")
    _remove_stale(resolved)
    return target


def _remove_stale(resolved: Path) -> None:
    """Staging and old folders of killed runs (their process is gone) next to ``resolved``."""
    parent = resolved.parent
    if not parent.is_dir():
        return
    for pattern in (f".{resolved.name}.*.partial", f".{resolved.name}.old-*"):
        for path in parent.glob(pattern):
            pid = _pid_of(path.name[len(resolved.name) + 2:])
            if pid is not None and not _alive(pid):
                shutil.rmtree(path, ignore_errors=True)


def _pid_of(tail: str) -> int | None:
    head = tail[4:] if tail.startswith("old-") else tail.split(".", 1)[0].split("-", 1)[0]
    return int(head) if head.isdigit() else None


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def stamp(folder: str | os.PathLike) -> None:
    """Write the stamp :data:`STAMP` into ``folder``: roadload owns it and may replace it."""
    atomic_write_text(Path(folder) / STAMP, _STAMP_TEXT)


def prepare_folder(target: str | os.PathLike, inputs: Iterable[str | os.PathLike] = (),
                   force: bool = False) -> Path:
    """A folder roadload fills in place (a study's journal, a batch's job folders): checked, created, stamped.

    Parameters
    ----------
    target : str or os.PathLike
        The output folder.
    inputs : iterable of str or os.PathLike
        The files the command reads.
    force : bool
        Accept a non-empty folder without the stamp (its files are kept; the stamp is added).

    Returns
    -------
    Path
        The folder, existing and stamped.
    """
    target = check_results_target(target, inputs, force)
    try:
        target.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create the output folder '{target}': {exc.strerror}") from None
    stamp(target)
    return target


@contextmanager
def results_folder(target: str | os.PathLike, inputs: Iterable[str | os.PathLike] = (),
                   force: bool = False) -> Iterator[Path]:
    """Yield a staging folder; on success it replaces ``target`` (an old one is removed last).

    ``target`` is checked by :func:`check_results_target` (call it before computing, too: this
    check at the end only guards against a folder that appeared meanwhile). The staging folder
    gets the stamp :data:`STAMP`; it is removed on any exception, an interrupt included.

    Parameters
    ----------
    target : str or os.PathLike
        The results folder.
    inputs : iterable of str or os.PathLike
        The files the command read (never inside the folder).
    force : bool
        Replace a non-empty folder without the stamp.

    Yields
    ------
    Path
        The staging folder to write into.
    """
    target = check_results_target(target, inputs, force)
    resolved = target.resolve()
    parent = resolved.parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create the results folder '{target}': {exc.strerror}") from None
    staging = Path(tempfile.mkdtemp(prefix=f".{resolved.name}.{os.getpid()}-", suffix=".partial", dir=parent))
    try:
        os.chmod(staging, 0o777 & ~_umask())  # mkdtemp makes it private; a results folder is not
        stamp(staging)
        yield staging
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    old = None
    try:
        if resolved.exists():
            old = parent / f".{resolved.name}.old-{os.getpid()}"
            os.replace(resolved, old)
        os.replace(staging, resolved)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        if old is not None and not resolved.exists():
            os.replace(old, resolved)
        raise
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
