"""CSV time histories: one header row of channel names, units, one row per sample.

Accepted layout::

    time [s], wheel_center_z [g], spring_force [kN]      <- names, units in brackets, or
    time, wheel_center_z, spring_force                    <- names ...
    s, g, kN                                              <- ... and a units row
    0.0000, 0.012, 3.41
    0.0025, 0.015, 3.44

- A units row may leave a cell empty or write ``1`` for a dimensionless channel.
- Delimiter ``,`` ``;`` or tab (found from the header, or ``delimiter=``); lines starting with
  ``#`` and blank lines are skipped.
- Time: a column named ``time`` or ``t`` (any case) in any unit of time (default s); it must
  increase uniformly. Without one, the sample rate must be given (``rate=`` in Hz, and ``t0=``).
  With both, they must agree.
- Units are converted to SI once, here (``g`` -> m/s^2, ``mm`` -> m, ``kN`` -> N, ``deg`` -> rad,
  ...); a column without a unit is dimensionless; an unknown unit is an error.

Every error names the file and the line, the column or the channel, and what would be accepted.
"""

from __future__ import annotations

import csv
import functools
import io
import os
import re
from pathlib import Path

import numpy as np

from roadload.errors import FileFormatError, InputError
from roadload.signals import _units
from roadload.signals._core import Signal, rate_from_time

_TIME_NAMES = ("time", "t")
_NAME_UNIT = re.compile(r"^(?P<name>.*?)\s*[\[(](?P<unit>[^\])]*)[\])]\s*$")


def read_csv(
    path, *, rate: float | None = None, channels=None, delimiter: str | None = None, t0: float | None = None
) -> Signal:
    """Read a CSV time history into a :class:`Signal` (SI units). See the module docstring.

    A clean file is parsed by pandas' C reader (exact round-trip float parsing); a file that it
    does not parse into finite numbers of the right shape is read again cell by cell, which finds
    and reports the first problem with its line and column.
    """
    path = Path(path)
    text = _read_text(path)
    if text.strip():
        fast = _read_fast(path, text, rate, channels, delimiter, t0)
        if fast is not None:
            return fast
    return _read_checked(path, text, rate, channels, delimiter, t0)


def _read_checked(path: Path, text: str, rate, channels, delimiter, t0) -> Signal:
    lines = [
        (i + 1, line)
        for i, line in enumerate(text.splitlines())
        if line.strip() and not line.lstrip().startswith("#")
    ]
    if not text.strip():
        raise FileFormatError(
            f"{path}: the file is empty; expected a header row of channel names and data rows"
        )
    if not lines:
        raise FileFormatError(f"{path}: the file holds only comments; expected a header row of channel names")
    delimiter = delimiter or _guess_delimiter(lines[0][1])
    cells = csv.reader((line for _, line in lines), delimiter=delimiter, skipinitialspace=True)
    rows = [(number, row) for (number, _), row in zip(lines, cells, strict=True)]
    header_line, header = rows[0]
    if all(_is_number(cell) for cell in header):
        raise FileFormatError(
            f"{path}, line {header_line}: no header row; the first row must name the channels "
            f"(e.g. 'time [s]{delimiter}wheel_center_z [g]'), found numbers"
        )
    names, units = _names_and_units(path, header_line, header)
    body = rows[1:]
    if body and _is_units_row(body[0][1]):
        units_line, units_row = body[0]
        _check_length(path, units_line, units_row, len(names), "units row")
        if any(u is not None for u in units):
            raise FileFormatError(
                f"{path}, line {units_line}: units are given both in the header (name [unit]) "
                "and in a units row; "
                "give them once"
            )
        units = [cell.strip() or None for cell in units_row]
        body = body[1:]
    if not body:
        raise FileFormatError(f"{path}: no data rows below the header (line {header_line})")
    data, row_lines = _parse_body(path, body, names)
    return _to_signal(path, data, row_lines, names, units, rate, channels, t0)


def write_csv(path, signal: Signal, *, delimiter: str = ",") -> None:
    """Write ``signal`` as CSV: a ``time [s]`` column, then ``name [unit]`` columns, 17 digits."""
    path = Path(path)
    columns = [f"{n} [{u}]" for n, u in zip(signal.names, signal.units, strict=True)]
    header = delimiter.join(["time [s]", *columns])
    buffer = io.StringIO()
    np.savetxt(
        buffer,
        np.column_stack([signal.time, signal.data]),
        fmt="%.17g",
        delimiter=delimiter,
        header=header,
        comments="",
    )
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(buffer.getvalue(), encoding="utf-8")
    os.replace(tmp, path)


# ---------------------------------------------------------------------------- parsing helpers
@functools.cache
def _exact_float_option() -> dict:
    """The read_csv option that parses floats exactly. Before pandas 3.1 only float_precision='round_trip' did:
    the default parser was off by an ulp for some values (pandas 2, and 3.0.6 measured). pandas 3.1 made the
    exact parser its default and deprecated the option (a warning per call; measured exact with 3.1.2 on 200 000
    random values written by repr and with 7 significant digits), so from 3.1 no option is given."""
    import pandas as pd

    major, minor = (int("".join(ch for ch in part if ch.isdigit()) or 0) for part in pd.__version__.split(".")[:2])
    return {} if (major, minor) >= (3, 1) else {"float_precision": "round_trip"}


def _read_fast(path: Path, text: str, rate, channels, delimiter, t0) -> Signal | None:
    """The same reading for a clean file, at C speed; None when anything is amiss."""
    import pandas as pd

    kept: list[str] = []
    pos = body = 0
    while pos < len(text) and len(kept) < 2:
        end = text.find("\n", pos)
        end = len(text) if end < 0 else end + 1
        line = text[pos:end].strip()
        if line and not line.startswith("#"):
            kept.append(line)
            body = pos if len(kept) == 2 else end
        pos = end
    if not kept:
        return None
    delimiter = delimiter or _guess_delimiter(kept[0])
    try:
        header = _split(kept[0], delimiter)
        if all(_is_number(cell) for cell in header):
            return None
        names, units = _names_and_units(path, 1, header)
        if len(kept) == 2 and _is_units_row(_split(kept[1], delimiter)):
            units_row = _split(kept[1], delimiter)
            if len(units_row) != len(names) or any(u is not None for u in units):
                return None
            units = [cell.strip() or None for cell in units_row]
            body = pos
        frame = pd.read_csv(
            io.StringIO(text[body:]),
            sep=delimiter,
            header=None,
            skip_blank_lines=True,
            skipinitialspace=True,
            dtype=float,
            engine="c",
            **_exact_float_option(),
        )
        data = frame.to_numpy(dtype=float)
    except (ValueError, InputError, pd.errors.ParserError, pd.errors.EmptyDataError):
        return None
    if data.ndim != 2 or data.shape[0] == 0 or data.shape[1] != len(names) or not np.isfinite(data).all():
        return None
    try:
        return _to_signal(path, data, None, names, units, rate, channels, t0)
    except InputError:
        return None


def _split(line: str, delimiter: str) -> list[str]:
    return next(csv.reader([line], delimiter=delimiter, skipinitialspace=True))


def _read_text(path: Path) -> str:
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise InputError(f"cannot read '{path}': {exc.strerror}") from None
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        return raw.decode("latin-1")


def _guess_delimiter(header: str) -> str:
    counts = {d: header.count(d) for d in (",", ";", "\t")}
    best = max(counts, key=counts.get)
    return best if counts[best] else ","


def _is_number(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return True


def _is_units_row(cells: list[str]) -> bool:
    """The row under the header holds units when it is not all numbers and its only numeric
    cells are the dimensionless unit '1' (a data row with a bad cell is therefore data)."""
    numeric = [cell.strip() for cell in cells if _is_number(cell)]
    return len(numeric) < len(cells) and all(cell == "1" for cell in numeric)


def _names_and_units(path: Path, line: int, header: list[str]) -> tuple[list[str], list[str | None]]:
    names: list[str] = []
    units: list[str | None] = []
    for col, cell in enumerate(header, start=1):
        cell = cell.strip()
        match = _NAME_UNIT.match(cell)
        name, unit = (match["name"].strip(), match["unit"].strip()) if match else (cell, None)
        if not name:
            raise FileFormatError(
                f"{path}, line {line}: column {col} has no name; every column needs a channel name"
            )
        if name in names:
            raise FileFormatError(
                f"{path}, line {line}: channel name '{name}' appears twice (columns "
                f"{names.index(name) + 1} and {col}); names must be unique"
            )
        names.append(name)
        units.append(unit)
    return names, units


def _check_length(path: Path, line: int, row: list[str], expected: int, what: str) -> None:
    if len(row) != expected:
        raise FileFormatError(
            f"{path}, line {line}: the {what} has {len(row)} fields but the header has {expected} columns; "
            "every row needs one value per column"
        )


def _parse_body(path: Path, body, names: list[str]) -> tuple[np.ndarray, np.ndarray]:
    ncols = len(names)
    for number, row in body:
        _check_length(path, number, row, ncols, "row")
    cells = [row for _, row in body]
    row_lines = np.array([number for number, _ in body])
    try:
        data = np.array(cells, dtype=float)
    except ValueError:
        data = None
    if data is None:
        for number, row in body:
            for col, cell in enumerate(row):
                if not _is_number(cell):
                    shown = repr(cell.strip()) if cell.strip() else "an empty cell"
                    raise FileFormatError(
                        f"{path}, line {number}, column {col + 1} ('{names[col]}'): {shown} is not a number; "
                        "every data cell must be a decimal number"
                    )
        raise FileFormatError(f"{path}: data cells could not be read as numbers")  # pragma: no cover
    bad = np.argwhere(~np.isfinite(data))
    if bad.size:
        row, col = bad[0]
        raise FileFormatError(
            f"{path}, line {row_lines[row]}: channel '{names[col]}' has a non-finite value "
            f"({data[row, col]}) "
            f"at row {row + 1} of the data; roadload needs finite samples (repair or cut the record first)"
        )
    return data, row_lines


def _to_signal(
    path: Path,
    data: np.ndarray,
    row_lines: np.ndarray,
    names: list[str],
    units: list[str | None],
    rate,
    channels,
    t0: float | None,
) -> Signal:
    time_col = next((i for i, n in enumerate(names) if n.lower() in _TIME_NAMES), None)
    values = []
    si_units = []
    for col, (name, unit) in enumerate(zip(names, units, strict=True)):
        where = f"{path}, column '{name}'"
        if col == time_col:
            unit = unit or "s"
            if _units.dimension(unit, where) != "time":
                raise FileFormatError(
                    f"{where}: the time column is in '{unit}', which is not a unit of time (use s or ms)"
                )
        converted, si = _units.to_si(data[:, col], unit or "1", where)
        values.append(converted)
        si_units.append(si)
    if time_col is None:
        if rate is None:
            raise FileFormatError(
                f"{path}: no time column ('time' or 't') and no sample rate given; add a time column or "
                "pass rate= (Hz)"
            )
        file_rate, start = float(rate), 0.0 if t0 is None else float(t0)
    else:
        time = values[time_col]
        file_rate = _rate_of(path, names[time_col], time, row_lines)
        start = float(time[0])
        if t0 is not None and not np.isclose(float(t0), start, rtol=0.0, atol=1e-9 * max(1.0, abs(start))):
            raise FileFormatError(
                f"{path}: the time column starts at {start:.9g} s but t0={t0} s was stated; the start time "
                "of a file with a time column is taken from it: drop t0="
            )
        if rate is not None and abs(file_rate - float(rate)) > 1e-6 * float(rate):
            raise FileFormatError(
                f"{path}: the time column gives {file_rate:.9g} Hz but rate={rate} Hz was stated; drop rate= "
                "or correct the file"
            )
    keep = [i for i in range(len(names)) if i != time_col]
    if not keep:
        raise FileFormatError(f"{path}: the file has a time column but no data channel")
    sig = Signal(
        np.column_stack([values[i] for i in keep]),
        file_rate,
        tuple(names[i] for i in keep),
        tuple(si_units[i] for i in keep),
        start,
    )
    if channels is not None:
        try:
            sig = sig.select(channels)
        except InputError as exc:
            raise InputError(f"{path}: {exc}") from None
    return sig


def _rate_of(path: Path, name: str, time: np.ndarray, row_lines: np.ndarray) -> float:
    where = f"{path}, column '{name}'"
    try:
        return rate_from_time(time, where=where)
    except InputError as exc:
        match = re.search(r"at sample (\d+)", str(exc))
        known = match is not None and row_lines is not None and int(match.group(1)) < len(row_lines)
        line = f" (line {row_lines[int(match.group(1))]})" if known else ""
        raise FileFormatError(f"{exc}{line}") from None
