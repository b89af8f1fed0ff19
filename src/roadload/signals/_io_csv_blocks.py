"""CSV time histories read block by block: the layout and the rules of :mod:`roadload.signals._io_csv`.

:class:`CsvBlocks` reads a file of any length in constant memory. A first pass over the lines
finds the header (names, units), counts the data rows and keeps the last one (for the time
column's span); :meth:`CsvBlocks.blocks` then parses ``block_samples`` data rows at a time with
pandas' C reader and ``float_precision="round_trip"`` (the whole-file reader's exact parsing:
the values are the same floats), and a block that pandas does not parse into finite numbers of
the right shape is read again cell by cell, which names the line and the column of the first
problem with the whole-file reader's own message. A non-finite value is named with its line,
channel, sample and time; so is a time that stops increasing uniformly.

The one difference from the whole-file reader: the sample rate is one over the median interval
of the first 60 000 rows' time column (the whole-file reader takes the median over the whole record);
for uniform time the two agree to the rounding of the written times. Each interval of every
block is held to the whole-file reader's tolerance (1e-6 of the largest time, at least 1e-3 of
the interval).
"""

from __future__ import annotations

import csv
import io
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from roadload.errors import FileFormatError, InputError
from roadload.signals import _units
from roadload.signals._io_csv import (
    _TIME_NAMES,
    _check_length,
    _exact_float_option,
    _guess_delimiter,
    _is_number,
    _is_units_row,
    _names_and_units,
    _parse_body,
    _split,
)

#: accepted jitter of a time interval relative to the largest time (as :func:`rate_from_time`)
_RTOL = 1e-6


def _kept(line: str) -> bool:
    stripped = line.strip()
    return bool(stripped) and not stripped.startswith("#")


class CsvBlocks:
    """A CSV time history (see :mod:`roadload.signals._io_csv`) read ``block_samples`` rows at a time.

    ``names``, ``units`` (SI), ``rate``, ``t0`` and ``n_samples`` are known after opening; the
    time column is not a channel.

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file.
    rate : float, optional
        Sample rate, Hz: needed without a time column; with one it must agree.
    delimiter : str, optional
        ``,`` ``;`` or tab; default found from the header.
    t0 : float, optional
        Time of the first sample without a time column, s (default 0).
    """

    def __init__(self, path, *, rate: float | None = None, delimiter: str | None = None,
                 t0: float | None = None) -> None:
        self.path = path = Path(path)
        if not path.is_file():
            raise InputError(f"cannot read '{path}': no such file")
        self._encoding = "utf-8-sig"
        try:
            head, self.n_samples, last = self._scan()
        except UnicodeDecodeError:
            self._encoding = "latin-1"
            head, self.n_samples, last = self._scan()
        if not head:
            raise FileFormatError(f"{path}: the file is empty or holds only comments; expected a header row of "
                                  "channel names and data rows")
        header_line, header_text = head[0]
        self._delimiter = delimiter or _guess_delimiter(header_text)
        header = _split(header_text, self._delimiter)
        if all(_is_number(cell) for cell in header):
            raise FileFormatError(f"{path}, line {header_line}: no header row; the first row must name the channels "
                                  f"(e.g. 'time [s]{self._delimiter}wheel_center_z [g]'), found numbers")
        names, units = _names_and_units(path, header_line, header)
        self._skip = header_line  # the last line that is not data
        if len(head) > 1 and _is_units_row(_split(head[1][1], self._delimiter)):
            units_line, units_row = head[1][0], _split(head[1][1], self._delimiter)
            _check_length(path, units_line, units_row, len(names), "units row")
            if any(u is not None for u in units):
                raise FileFormatError(f"{path}, line {units_line}: units are given both in the header (name [unit]) "
                                      "and in a units row; give them once")
            units = [cell.strip() or None for cell in units_row]
            self._skip, self.n_samples = units_line, self.n_samples - 1
        if self.n_samples <= 0:
            raise FileFormatError(f"{path}: no data rows below the header (line {header_line})")
        self._names, self._units = names, units
        self._time = next((i for i, n in enumerate(names) if n.lower() in _TIME_NAMES), None)
        self._keep = [i for i in range(len(names)) if i != self._time]
        if not self._keep:
            raise FileFormatError(f"{path}: the file has a time column but no data channel")
        self.names = tuple(names[i] for i in self._keep)
        self.units = tuple(_units.to_si(np.zeros(1), units[i] or "1", f"{path}, column '{names[i]}'")[1]
                           for i in self._keep)
        if self._time is None:
            if rate is None:
                raise FileFormatError(f"{path}: no time column ('time' or 't') and no sample rate given; add a "
                                      "time column or pass rate= (Hz)")
            self.rate, self.t0 = float(rate), 0.0 if t0 is None else float(t0)
            return
        time_unit = units[self._time] or "s"
        where = f"{path}, column '{names[self._time]}'"
        if _units.dimension(time_unit, where) != "time":
            raise FileFormatError(f"{where}: the time column is in '{time_unit}', which is not a unit of time "
                                  "(use s or ms)")
        if self.n_samples < 2:
            raise FileFormatError(f"{where}: at least two samples are needed to know the sample rate; got 1")
        numbers, first = next(self._parsed(max(2, min(self.n_samples, 60_000))))
        first_time = first[:, self._time]
        bad = np.flatnonzero(~np.isfinite(first_time))
        if bad.size:
            raise FileFormatError(f"{where}: time is not a finite number at sample {bad[0]} (line {numbers[bad[0]]})")
        steps = np.diff(first_time)
        self.t0, self.rate = float(first_time[0]), 1.0 / float(np.median(steps))  # as rate_from_time
        last_time = _units.to_si(np.array([float(_split(last, self._delimiter)[self._time])]), time_unit, where)[0]
        self._tol = max(_RTOL * max(abs(self.t0), abs(last_time)), 1e-3 / abs(self.rate))
        self._check_time(numbers, first_time, 0, None)  # names a bad interval's line
        if t0 is not None and not np.isclose(float(t0), self.t0, rtol=0.0, atol=1e-9 * max(1.0, abs(self.t0))):
            raise FileFormatError(f"{path}: the time column starts at {self.t0:.9g} s but t0={t0} s was stated; the "
                                  "start time of a file with a time column is taken from it: drop t0=")
        if rate is not None and abs(self.rate - float(rate)) > 1e-6 * float(rate):
            raise FileFormatError(f"{path}: the time column gives {self.rate:.9g} Hz but rate={rate} Hz was stated; "
                                  "drop rate= or correct the file")

    @property
    def duration(self) -> float:
        """Time from the first to the last sample, s."""
        return (self.n_samples - 1) / self.rate

    def _scan(self) -> tuple[list[tuple[int, str]], int, str]:
        """The first two kept lines (number, text), the number of kept lines after the header, the last one."""
        head: list[tuple[int, str]] = []
        count, last = 0, ""
        with self.path.open(encoding=self._encoding, newline="") as handle:
            for number, line in enumerate(handle, start=1):
                if _kept(line):
                    if len(head) < 2:
                        head.append((number, line.rstrip("\r\n")))
                    count += 1
                    last = line
        return head, count - 1 if count else 0, last

    def _lines(self, block_samples: int) -> Iterator[list[tuple[int, str]]]:
        """The data lines (number, text), ``block_samples`` at a time."""
        batch: list[tuple[int, str]] = []
        with self.path.open(encoding=self._encoding, newline="") as handle:
            for number, line in enumerate(handle, start=1):
                if number > self._skip and _kept(line):
                    batch.append((number, line))
                    if len(batch) == block_samples:
                        yield batch
                        batch = []
        if batch:
            yield batch

    def _parsed(self, block_samples: int) -> Iterator[tuple[np.ndarray, np.ndarray]]:
        """(line numbers, values in SI units incl. the time column) of each block."""
        import pandas as pd

        for lines in self._lines(block_samples):
            numbers = np.array([n for n, _ in lines])
            try:
                frame = pd.read_csv(io.StringIO("".join(text for _, text in lines)), sep=self._delimiter,
                                    header=None, skipinitialspace=True, dtype=float, engine="c",
                                    **_exact_float_option())
                data = frame.to_numpy(dtype=float)
                if data.shape != (len(lines), len(self._names)) or not np.isfinite(data).all():
                    data = None  # a short row reads as NaN: only the cells tell it from a written 'nan'
            except (ValueError, pd.errors.ParserError, pd.errors.EmptyDataError):
                data = None
            if data is None:
                data = self._checked(numbers, lines)
            elif not data.flags.writeable:  # a one-column frame hands out its (read-only) buffer
                data = data.copy()
            for col, (name, unit) in enumerate(zip(self._names, self._units, strict=True)):
                where = f"{self.path}, column '{name}'"
                data[:, col] = _units.to_si(data[:, col], unit or ("s" if col == self._time else "1"), where)[0]
            yield numbers, data

    def _checked(self, numbers: np.ndarray, lines: list[tuple[int, str]]) -> np.ndarray:
        """A block cell by cell: a row of the wrong length or a cell that is no number is named with
        the whole-file reader's message (line, column); a written non-finite value is kept for
        :meth:`blocks`, which names its sample and time."""
        rows = list(csv.reader((text for _, text in lines), delimiter=self._delimiter, skipinitialspace=True))
        for number, row in zip(numbers.tolist(), rows, strict=True):
            _check_length(self.path, number, row, len(self._names), "row")
        try:
            return np.array(rows, dtype=float)
        except ValueError:
            _parse_body(self.path, list(zip(numbers.tolist(), rows, strict=True)), self._names)
            raise  # pragma: no cover (_parse_body names the cell)

    def blocks(self, block_samples: int) -> Iterator[tuple[int, np.ndarray]]:
        """Yield ``(start, data)``: the channels (n, k) in SI units, ``block_samples`` rows at a time.

        Parameters
        ----------
        block_samples : int
            Rows per block (the last block is shorter).

        Yields
        ------
        start : int
            Sample index of the block's first row.
        data : ndarray (n, k)
            The channels (the time column left out), SI units.
        """
        start, previous = 0, None
        for numbers, data in self._parsed(max(1, int(block_samples))):
            bad = np.argwhere(~np.isfinite(data))
            if bad.size:
                row, col = bad[0]
                sample = start + int(row)
                raise FileFormatError(f"{self.path}, line {numbers[row]}: channel '{self._names[col]}' has a "
                                      f"non-finite value ({data[row, col]}) at sample {sample}, t = "
                                      f"{self.t0 + sample / self.rate:.9g} s; roadload needs finite samples "
                                      "(repair or cut the record first)")
            if self._time is not None:
                previous = self._check_time(numbers, data[:, self._time], start, previous)
            yield start, np.ascontiguousarray(data[:, self._keep])
            start += data.shape[0]
        if start != self.n_samples:  # the file changed since it was opened
            raise FileFormatError(f"{self.path}: the data end at sample {start} of {self.n_samples}: the file "
                                  "changed while it was read")

    def _check_time(self, numbers: np.ndarray, time: np.ndarray, start: int, previous: float | None) -> float:
        """Every interval of the block (and across the joint) positive and uniform; the block's last time."""
        joined = time if previous is None else np.concatenate([[previous], time])
        offset = start if previous is None else start - 1
        steps = np.diff(joined)
        where = f"{self.path}, column '{self._names[self._time]}'"
        back = np.flatnonzero(steps <= 0)
        if back.size:
            i = back[0] + 1
            kind = "duplicated" if steps[back[0]] == 0 else "going backwards"
            raise FileFormatError(f"{where}: time is {kind} at sample {offset + i} (t={joined[i]:.9g} s after "
                                  f"{joined[i - 1]:.9g} s, line {numbers[i - (joined.size - time.size)]}); time "
                                  "must increase strictly")
        off = np.flatnonzero(np.abs(steps - 1.0 / self.rate) > self._tol)
        if off.size:
            i = off[0] + 1
            line = numbers[i - (joined.size - time.size)]
            raise FileFormatError(f"{where}: irregular sampling at sample {offset + i} (interval {steps[off[0]]:.9g} "
                                  f"s, expected {1.0 / self.rate:.9g} s, line {line}); "
                                  "roadload needs uniform sampling: resample the file first")
        return float(time[-1])
