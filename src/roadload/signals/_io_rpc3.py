"""RPC III time histories (.rsp, .drv, .tim): the MTS binary format of durability test labs.

Layout (MTS RPC III file format; facts as implemented by the open-source readers pyRpc3 / rpc3 /
rpc-reader):

- A header of ``NUM_HEADER_BLOCKS`` blocks of 512 bytes, each holding four 128-byte records: a
  32-byte keyword and a 96-byte value, ASCII, padded with NUL. The first three records are
  always ``FORMAT`` (``BINARY_IEEE_LITTLE_END``, ``BINARY`` = little-endian, or
  ``BINARY_IEEE_BIG_END``), ``NUM_HEADER_BLOCKS`` and ``NUM_PARAMS`` (records in use).
- Keywords roadload reads: ``CHANNELS``, ``DELTA_T`` (s), ``PTS_PER_FRAME``, ``PTS_PER_GROUP``
  (a multiple of the frame), ``FRAMES``, ``DATA_TYPE`` (``SHORT_INTEGER``, the default, or
  ``FLOATING_POINT``), ``INT_FULL_SCALE``, ``SAMPLES`` (optional: samples actually measured,
  <= FRAMES * PTS_PER_FRAME), and per channel n (from 1) ``DESC.CHAN_n`` (name), ``UNITS.CHAN_n``,
  ``SCALE.CHAN_n``, ``UPPER_LIMIT.CHAN_n``, ``LOWER_LIMIT.CHAN_n``; ``FILE_TYPE`` must be
  ``TIME_HISTORY`` if present. Other keywords are kept in the header dict and not interpreted
  (``HALF_FRAMES``, ``REPEATS``, partitions ...).
- Data from byte ``512 * NUM_HEADER_BLOCKS``, demultiplexed in groups: each group holds
  ``PTS_PER_GROUP`` points of channel 1, then of channel 2, ...; the last group is filled up.
  Values are int16 with ``physical = count * SCALE.CHAN_n`` or float32 physical values (SCALE
  is not applied to them).

INT_FULL_SCALE: the writer uses counts within +-32752 (the MTS value written to INT_FULL_SCALE)
and ``physical = count * SCALE`` both ways. Some readers multiply by INT_FULL_SCALE / 32768 as
well; roadload does not (that would be a 0.05 % gain error on files written this way).

Channel names are the ``DESC`` values; a repeated or empty description gets ``_n`` (the channel
number) appended so that names stay unique. Units are converted to SI; the file's t0 is 0.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from roadload.errors import FileFormatError, InputError
from roadload.signals import _units
from roadload.signals._core import Signal

_RECORD = 128
_KEY = 32
_BLOCK = 512
INT_FULL_SCALE = 32752
_DTYPES = {"SHORT_INTEGER": "i2", "FLOATING_POINT": "f4"}
_ENDIAN = {"BINARY_IEEE_LITTLE_END": "<", "BINARY": "<", "BINARY_IEEE_BIG_END": ">"}
# spellings met in lab files -> the unit string roadload knows
_UNIT_ALIASES = {
    "N-m": "N*m",
    "N-mm": "N*mm",
    "kN-m": "kN*m",
    "degrees": "deg",
    "DEG": "deg",
    "MM": "mm",
    "m/s/s": "m/s^2",
    "mm/s/s": "mm/s^2",
    "uE": "ue",
    "UE": "ue",
    "volts": "V",
    "VOLTS": "V",
    "none": "1",
    "NONE": "1",
}


def read_rpc3(path, *, channels=None) -> Signal:
    """Read an RPC III time history into a Signal in SI units (see the module docstring)."""
    sig, _ = read_rpc3_with_header(path, channels=channels)
    return sig


def read_rpc3_with_header(path, *, channels=None) -> tuple[Signal, dict[str, str]]:
    """As :func:`read_rpc3`, also returning the header keywords and their (string) values."""
    path = Path(path)
    try:
        size = path.stat().st_size
        with path.open("rb") as handle:
            header, header_bytes = _read_header(path, handle, size)
            layout = _layout(path, header)
            expected = layout["groups"] * layout["pts_per_group"] * layout["channels"] * layout["itemsize"]
            found = size - header_bytes
            if found < expected:
                raise FileFormatError(
                    f"{path}: truncated RPC III file: the header promises {expected} data bytes "
                    f"({layout['channels']} channels x {layout['frames']} frames of "
                    f"{layout['pts_per_frame']} "
                    f"points, {layout['itemsize']} bytes each, in groups of {layout['pts_per_group']}) "
                    f"but the file holds {found} after its {header_bytes}-byte header"
                )
            handle.seek(header_bytes)
            raw = np.fromfile(handle, dtype=layout["dtype"], count=expected // layout["itemsize"])
    except OSError as exc:
        raise InputError(f"cannot read '{path}': {exc.strerror}") from None
    k, n = layout["channels"], layout["samples"]
    info = [_channel(path, header, c + 1, layout["data_type"]) for c in range(k)]
    all_names = _unique([name for name, _, _ in info])
    cols = _chosen(path, all_names, channels)
    gains, units = [], []
    for c in cols:
        _, unit, scale = info[c]
        where = f"{path}, channel {c + 1} '{all_names[c]}'"
        known = _UNIT_ALIASES.get(unit, unit)
        gains.append(scale * _units.factor(known, where))
        units.append(_units.si_unit(known, where))
    # file order is (group, channel, point); (sample, channel) is a transpose within each group
    by_sample = raw.reshape(layout["groups"], k, layout["pts_per_group"]).transpose(0, 2, 1).reshape(-1, k)
    data = np.multiply(by_sample[:n, cols], np.asarray(gains))
    names = tuple(all_names[c] for c in cols)
    sig = Signal(data, 1.0 / layout["delta_t"], names, tuple(units), 0.0)
    return sig, header


def write_rpc3(
    path,
    signal: Signal,
    *,
    data_type: str = "SHORT_INTEGER",
    pts_per_frame: int = 1024,
    frames_per_group: int = 1,
) -> None:
    """Write ``signal`` as an RPC III time history (little-endian).

    Parameters
    ----------
    data_type : {'SHORT_INTEGER', 'FLOATING_POINT'} (also 'int16', 'float32')
        int16 with one scale per channel, ``SCALE = max|x| / 32752``, so every sample is
        reproduced within half a count (``SCALE / 2``); or float32 (exact for values that are
        float32 numbers, else rounded to float32).
    pts_per_frame, frames_per_group : int
        Frame size and frames per group. The last frame is filled by repeating the last sample;
        ``SAMPLES`` records the true length.

    The signal's ``t0`` is not stored (it reads back as 0); names and values must fit the 96
    characters of a header value.
    """
    kind = {"int16": "SHORT_INTEGER", "float32": "FLOATING_POINT"}.get(data_type, data_type)
    if kind not in _DTYPES:
        raise InputError(
            f"RPC III data_type must be 'SHORT_INTEGER' (int16) or 'FLOATING_POINT' (float32); "
            f"got {data_type!r}"
        )
    for value, name in ((pts_per_frame, "pts_per_frame"), (frames_per_group, "frames_per_group")):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
            raise InputError(f"{name} must be a positive integer; got {value!r}")
    path = Path(path)
    n, k = signal.n_samples, signal.n_channels
    if n == 0:
        raise InputError(f"{path}: cannot write an RPC III file of a signal without samples")
    pts_per_group = pts_per_frame * frames_per_group
    frames = -(-n // pts_per_frame)
    groups = -(-frames // frames_per_group)
    data = np.asarray(signal.data)
    padded = np.vstack([data, np.repeat(data[-1:], groups * pts_per_group - n, axis=0)])
    if kind == "SHORT_INTEGER":
        peak = np.abs(data).max(axis=0)
        scales = np.where(peak > 0, peak / INT_FULL_SCALE, 1.0)
        stored = np.clip(np.rint(padded / scales), -INT_FULL_SCALE, INT_FULL_SCALE).astype("<i2")
    else:
        too_big = np.flatnonzero(np.abs(data).max(axis=0) > np.finfo(np.float32).max)
        if too_big.size:
            raise InputError(
                f"{path}: channel '{signal.names[too_big[0]]}' exceeds the float32 range of FLOATING_POINT "
                "RPC III data; write it as SHORT_INTEGER"
            )
        scales = np.ones(k)
        stored = padded.astype("<f4")
    params = [
        ("FILE_TYPE", "TIME_HISTORY"),
        ("TIME_TYPE", "RESPONSE"),
        ("DELTA_T", repr(1.0 / signal.rate)),
        ("CHANNELS", k),
        ("PTS_PER_FRAME", pts_per_frame),
        ("PTS_PER_GROUP", pts_per_group),
        ("FRAMES", frames),
        ("SAMPLES", n),
        ("DATA_TYPE", kind),
        ("INT_FULL_SCALE", INT_FULL_SCALE),
        ("BYPASS_FILTER", 0),
        ("HALF_FRAMES", 0),
        ("REPEATS", 1),
        ("PARTITIONS", 1),
        ("PART.CHAN_1", 1),
        ("PART.NCHAN_1", k),
        ("OPERATION", "roadload"),
    ]
    for c in range(k):
        params += [
            (f"DESC.CHAN_{c + 1}", signal.names[c]),
            (f"UNITS.CHAN_{c + 1}", signal.units[c]),
            (f"SCALE.CHAN_{c + 1}", repr(float(scales[c]))),
            (f"UPPER_LIMIT.CHAN_{c + 1}", repr(float(data[:, c].max()))),
            (f"LOWER_LIMIT.CHAN_{c + 1}", repr(float(data[:, c].min()))),
            (f"MAP.CHAN_{c + 1}", c + 1),
        ]
    num_params = len(params) + 3
    blocks = -(-num_params // 4)
    records = [
        ("FORMAT", "BINARY_IEEE_LITTLE_END"),
        ("NUM_HEADER_BLOCKS", blocks),
        ("NUM_PARAMS", num_params),
    ]
    header = b"".join(_record(path, key, value) for key, value in records + params)
    header = header.ljust(blocks * _BLOCK, b"\0")
    body = stored.reshape(groups, pts_per_group, k).transpose(0, 2, 1).tobytes()
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        tmp.write_bytes(header + body)
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise InputError(f"cannot write '{path}': {exc.strerror}") from None


# ---------------------------------------------------------------------------- helpers
def _record(path: Path, key: str, value) -> bytes:
    key_bytes, value_bytes = key.encode("latin-1"), str(value).encode("latin-1", errors="replace")
    if len(value_bytes) > _RECORD - _KEY:
        raise InputError(
            f"{path}: RPC III value of {key} is longer than {_RECORD - _KEY} characters: {value!r}"
        )
    return key_bytes.ljust(_KEY, b"\0") + value_bytes.ljust(_RECORD - _KEY, b"\0")


def _decode(raw: bytes) -> str:
    return raw.split(b"\0", 1)[0].decode("latin-1").strip()


def _read_header(path: Path, handle, size: int) -> tuple[dict[str, str], int]:
    first = handle.read(3 * _RECORD)
    if len(first) < 3 * _RECORD:
        raise FileFormatError(f"{path}: {size} bytes is too short for an RPC III header (needs at least 512)")
    fixed = [
        (_decode(first[i : i + _KEY]), _decode(first[i + _KEY : i + _RECORD]))
        for i in range(0, 3 * _RECORD, _RECORD)
    ]
    expected_keys = ("FORMAT", "NUM_HEADER_BLOCKS", "NUM_PARAMS")
    for i, ((key, _), want) in enumerate(zip(fixed, expected_keys, strict=True)):
        if key != want:
            raise FileFormatError(
                f"{path}: not an RPC III file: header record {i + 1} is '{key}', expected '{want}'"
            )
    header = dict(fixed)
    if header["FORMAT"] not in _ENDIAN:
        raise FileFormatError(
            f"{path}: RPC III FORMAT '{header['FORMAT']}' is not supported; roadload reads "
            f"{', '.join(_ENDIAN)}"
        )
    blocks = _integer(path, header, "NUM_HEADER_BLOCKS", minimum=1)
    num_params = _integer(path, header, "NUM_PARAMS", minimum=4)
    if num_params > 4 * blocks:
        raise FileFormatError(
            f"{path}: NUM_PARAMS = {num_params} records do not fit in {blocks} header blocks "
            f"(at most {4 * blocks})"
        )
    header_bytes = blocks * _BLOCK
    if size < header_bytes:
        raise FileFormatError(
            f"{path}: truncated RPC III file: the header promises {header_bytes} header bytes but "
            f"the file holds {size}"
        )
    rest = handle.read((num_params - 3) * _RECORD)
    for i in range(0, len(rest), _RECORD):
        key = _decode(rest[i : i + _KEY]).upper()
        if key:
            header[key] = _decode(rest[i + _KEY : i + _RECORD])
    return header, header_bytes


def _integer(path: Path, header: dict[str, str], key: str, minimum: int = 0) -> int:
    if key not in header:
        raise FileFormatError(f"{path}: the RPC III header has no {key} keyword, which is required")
    try:
        value = int(float(header[key]))
    except ValueError:
        raise FileFormatError(f"{path}: RPC III {key} = '{header[key]}' is not an integer") from None
    if value < minimum:
        raise FileFormatError(f"{path}: RPC III {key} = {value} must be >= {minimum}")
    return value


def _number(path: Path, header: dict[str, str], key: str, default: float | None = None) -> float:
    if key not in header:
        if default is None:
            raise FileFormatError(f"{path}: the RPC III header has no {key} keyword, which is required")
        return default
    try:
        value = float(header[key])
    except ValueError:
        raise FileFormatError(f"{path}: RPC III {key} = '{header[key]}' is not a number") from None
    if not np.isfinite(value):
        raise FileFormatError(f"{path}: RPC III {key} = '{header[key]}' is not finite")
    return value


def _layout(path: Path, header: dict[str, str]) -> dict:
    file_type = header.get("FILE_TYPE", "TIME_HISTORY").upper()
    if file_type != "TIME_HISTORY":
        raise FileFormatError(
            f"{path}: RPC III FILE_TYPE '{file_type}' is not a time history; roadload reads "
            "FILE_TYPE = TIME_HISTORY"
        )
    data_type = header.get("DATA_TYPE", "SHORT_INTEGER").upper()
    if data_type not in _DTYPES:
        raise FileFormatError(
            f"{path}: RPC III DATA_TYPE '{data_type}' is not supported; expected SHORT_INTEGER "
            "or FLOATING_POINT"
        )
    channels = _integer(path, header, "CHANNELS", minimum=1)
    pts_per_frame = _integer(path, header, "PTS_PER_FRAME", minimum=1)
    pts_per_group = _integer(path, header, "PTS_PER_GROUP", minimum=1)
    frames = _integer(path, header, "FRAMES", minimum=1)
    if pts_per_group % pts_per_frame:
        raise FileFormatError(
            f"{path}: RPC III PTS_PER_GROUP = {pts_per_group} is not a multiple of "
            f"PTS_PER_FRAME = {pts_per_frame}"
        )
    delta_t = _number(path, header, "DELTA_T")
    if delta_t <= 0:
        raise FileFormatError(f"{path}: RPC III DELTA_T = {delta_t} s must be > 0")
    total = frames * pts_per_frame
    samples = _integer(path, header, "SAMPLES", minimum=1) if "SAMPLES" in header else total
    if samples > total:
        raise FileFormatError(f"{path}: RPC III SAMPLES = {samples} exceeds FRAMES x PTS_PER_FRAME = {total}")
    frames_per_group = pts_per_group // pts_per_frame
    dtype = np.dtype(_ENDIAN[header["FORMAT"]] + _DTYPES[data_type])
    return {
        "data_type": data_type,
        "channels": channels,
        "pts_per_frame": pts_per_frame,
        "pts_per_group": pts_per_group,
        "frames": frames,
        "groups": -(-frames // frames_per_group),
        "delta_t": delta_t,
        "samples": samples,
        "dtype": dtype,
        "itemsize": dtype.itemsize,
    }


def _channel(path: Path, header: dict[str, str], n: int, data_type: str) -> tuple[str, str, float]:
    name = header.get(f"DESC.CHAN_{n}", "")
    unit = header.get(f"UNITS.CHAN_{n}", "") or "1"
    # float32 data are physical values already; SCALE applies to int16 counts only
    scale = _number(path, header, f"SCALE.CHAN_{n}") if data_type == "SHORT_INTEGER" else 1.0
    return name, unit, scale


def _chosen(path: Path, names: list[str], channels) -> list[int]:
    if channels is None:
        return list(range(len(names)))
    wanted = [channels] if isinstance(channels, str) else list(channels)
    if not wanted:
        raise InputError(
            f"{path}: an empty list of channels was given; name at least one of: {', '.join(names)}"
        )
    for name in wanted:
        if name not in names:
            raise InputError(f"{path}: no channel '{name}' in the file; its channels are: {', '.join(names)}")
    return [names.index(name) for name in wanted]


def _unique(names: list[str]) -> list[str]:
    seen: dict[str, int] = {}
    for name in names:
        seen[name] = seen.get(name, 0) + 1
    return [name if name and seen[name] == 1 else f"{name or 'chan'}_{i + 1}" for i, name in enumerate(names)]


class Rpc3Blocks:
    """An RPC III time history read block by block (constant memory; see the module docstring).

    The header is read and the file's length checked when it is opened, so a truncated file is
    refused before a run starts, with the channel and the sample where its data end.
    :meth:`blocks` reads whole groups at a time and yields ``(start, data)``: the sample index of the
    block's first row and its (n, k) values in SI units, the selected channels only.

    Parameters
    ----------
    path : str or Path
        The RPC III file.
    channels : names, optional
        Channels to read (default all).
    """

    def __init__(self, path, *, channels=None) -> None:
        path = Path(path)
        self.path = path
        try:
            size = path.stat().st_size
            with path.open("rb") as handle:
                header, self._offset = _read_header(path, handle, size)
        except OSError as exc:
            raise InputError(f"cannot read '{path}': {exc.strerror}") from None
        layout = _layout(path, header)
        k = layout["channels"]
        info = [_channel(path, header, c + 1, layout["data_type"]) for c in range(k)]
        all_names = _unique([name for name, _, _ in info])
        self._cols = _chosen(path, all_names, channels)
        gains, units = [], []
        for c in self._cols:
            _, unit, scale = info[c]
            where = f"{path}, channel {c + 1} '{all_names[c]}'"
            known = _UNIT_ALIASES.get(unit, unit)
            gains.append(scale * _units.factor(known, where))
            units.append(_units.si_unit(known, where))
        self._gains = np.asarray(gains)
        self._layout = layout
        self.header = header
        self.names = tuple(all_names[c] for c in self._cols)
        self.units = tuple(units)
        self.rate = 1.0 / layout["delta_t"]
        self.n_samples = layout["samples"]
        group_bytes = layout["pts_per_group"] * k * layout["itemsize"]
        found = size - self._offset
        self._group_bytes = group_bytes
        if found < layout["groups"] * group_bytes:
            # the first value missing: group g, channel c, point j of that group
            g, rest = divmod(found, group_bytes)
            c, j = divmod(rest // layout["itemsize"], layout["pts_per_group"])
            sample = g * layout["pts_per_group"] + j
            raise FileFormatError(
                f"{path}: truncated RPC III file: the data end at channel {c + 1} '{all_names[c]}', sample "
                f"{sample} (t = {sample * layout['delta_t']:.6g} s) of the {self.n_samples} the header promises "
                f"({found} data bytes of {layout['groups'] * group_bytes})")

    @property
    def duration(self) -> float:
        """(n - 1) / rate, s."""
        return (self.n_samples - 1) / self.rate

    def blocks(self, block_samples: int):
        """Yield ``(start, data (n, k))`` blocks of about ``block_samples`` rows (whole groups)."""
        lay = self._layout
        k, ppg = lay["channels"], lay["pts_per_group"]
        groups = max(1, int(block_samples) // ppg)
        n = self.n_samples
        try:
            with self.path.open("rb") as handle:
                handle.seek(self._offset)
                start = 0
                while start < n:
                    count = groups * ppg * k
                    raw = np.fromfile(handle, dtype=lay["dtype"], count=count)
                    got = raw.size // (ppg * k)
                    if got == 0:  # the file shrank after it was opened
                        raise FileFormatError(f"{self.path}: truncated RPC III file: no data from sample {start} "
                                              f"(t = {start / self.rate:.6g} s), channel 1")
                    raw = raw[: got * ppg * k]
                    by_sample = raw.reshape(got, k, ppg).transpose(0, 2, 1).reshape(-1, k)
                    rows = min(by_sample.shape[0], n - start)
                    yield start, np.multiply(by_sample[:rows, self._cols], self._gains)
                    start += rows
        except OSError as exc:
            raise InputError(f"cannot read '{self.path}': {exc.strerror}") from None


class Rpc3Writer:
    """An RPC III time history written block by block (constant memory).

    The data go out a group at a time as they come; the header, whose size depends only on the
    number of channels, is reserved at the start and written by :meth:`close` (frames, samples,
    limits). The file is written under a temporary name and renamed into place by :meth:`close`,
    so a run stopped half way leaves no truncated file.

    Parameters
    ----------
    path : str or Path
        The file to write (.rsp).
    names, units : sequences of str
        Channel names and units (SI).
    rate : float
        Sample rate, Hz.
    data_type : {'FLOATING_POINT', 'SHORT_INTEGER'} (also 'float32', 'int16')
        float32 physical values, or int16 counts with ``scales`` (physical per count, one a
        channel, required: a block writer cannot know the peak before the end; values beyond
        +-32752 counts are clipped and counted in :attr:`clipped`).
    scales : sequence of float, optional
        Per channel, physical units per count (int16 only).
    pts_per_frame : int
        Points per frame (= per group).
    """

    def __init__(self, path, names, units, rate: float, *, data_type: str = "FLOATING_POINT", scales=None,
                 pts_per_frame: int = 1024) -> None:
        kind = {"int16": "SHORT_INTEGER", "float32": "FLOATING_POINT"}.get(data_type, data_type)
        if kind not in _DTYPES:
            raise InputError(f"RPC III data_type must be 'SHORT_INTEGER' (int16) or 'FLOATING_POINT' (float32); "
                             f"got {data_type!r}")
        self.path = Path(path)
        self.names, self.units, self.rate = tuple(names), tuple(units), float(rate)
        k = len(self.names)
        self.kind, self.ppf = kind, int(pts_per_frame)
        if kind == "SHORT_INTEGER":
            if scales is None or len(scales) != k or not all(s > 0 for s in scales):
                raise InputError(f"{self.path}: int16 RPC III written in blocks needs {k} scales > 0 (units per count)")
            self.scales = np.asarray(scales, float)
        else:
            self.scales = np.ones(k)
        self.clipped = 0
        self.n = 0
        self.lo, self.hi = np.full(k, np.inf), np.full(k, -np.inf)
        self._pending = np.zeros((0, k))
        self._last = None
        self._tmp = self.path.with_name(f".{self.path.name}.tmp")
        self._header_bytes = len(self._header(0, 0))
        try:
            self._handle = self._tmp.open("wb")
            self._handle.write(b"\0" * self._header_bytes)
        except OSError as exc:
            raise InputError(f"cannot write '{self.path}': {exc.strerror}") from None

    def write(self, data: np.ndarray) -> None:
        """Append rows (n, channels) of physical values (SI)."""
        data = np.asarray(data, float)
        if data.shape[0] == 0:
            return
        self.n += data.shape[0]
        self.lo = np.minimum(self.lo, data.min(axis=0))
        self.hi = np.maximum(self.hi, data.max(axis=0))
        self._last = data[-1:].copy()
        pending = np.vstack([self._pending, data])
        full = pending.shape[0] // self.ppf * self.ppf
        self._groups(pending[:full])
        self._pending = pending[full:]

    def _groups(self, rows: np.ndarray) -> None:
        if rows.shape[0] == 0:
            return
        if self.kind == "SHORT_INTEGER":
            counts = np.rint(rows / self.scales)
            self.clipped += int(np.count_nonzero(np.abs(counts) > INT_FULL_SCALE))
            stored = np.clip(counts, -INT_FULL_SCALE, INT_FULL_SCALE).astype("<i2")
        else:
            stored = rows.astype("<f4")
        k = rows.shape[1]
        self._handle.write(stored.reshape(-1, self.ppf, k).transpose(0, 2, 1).tobytes())

    def _header(self, frames: int, samples: int) -> bytes:
        k = len(self.names)
        params = [("FILE_TYPE", "TIME_HISTORY"), ("TIME_TYPE", "RESPONSE"), ("DELTA_T", repr(1.0 / self.rate)),
                  ("CHANNELS", k), ("PTS_PER_FRAME", self.ppf), ("PTS_PER_GROUP", self.ppf),
                  ("FRAMES", f"{frames:<20d}"), ("SAMPLES", f"{samples:<20d}"), ("DATA_TYPE", self.kind),
                  ("INT_FULL_SCALE", INT_FULL_SCALE), ("BYPASS_FILTER", 0), ("HALF_FRAMES", 0), ("REPEATS", 1),
                  ("PARTITIONS", 1), ("PART.CHAN_1", 1), ("PART.NCHAN_1", k), ("OPERATION", "roadload")]
        for c in range(k):
            hi = float(self.hi[c]) if np.isfinite(self.hi[c]) else 0.0
            lo = float(self.lo[c]) if np.isfinite(self.lo[c]) else 0.0
            params += [(f"DESC.CHAN_{c + 1}", self.names[c]), (f"UNITS.CHAN_{c + 1}", self.units[c]),
                       (f"SCALE.CHAN_{c + 1}", repr(float(self.scales[c]))),
                       (f"UPPER_LIMIT.CHAN_{c + 1}", f"{hi:<25.17g}"), (f"LOWER_LIMIT.CHAN_{c + 1}", f"{lo:<25.17g}"),
                       (f"MAP.CHAN_{c + 1}", c + 1)]
        num_params = len(params) + 3
        blocks = -(-num_params // 4)
        records = [("FORMAT", "BINARY_IEEE_LITTLE_END"), ("NUM_HEADER_BLOCKS", blocks), ("NUM_PARAMS", num_params)]
        header = b"".join(_record(self.path, key, value) for key, value in records + params)
        return header.ljust(blocks * _BLOCK, b"\0")

    def close(self) -> None:
        """Fill the last frame (repeating the last sample), write the header, rename into place."""
        if self.n == 0:
            self.abort()
            raise InputError(f"{self.path}: cannot write an RPC III file without samples")
        if self._pending.shape[0]:
            fill = np.repeat(self._last, self.ppf - self._pending.shape[0], axis=0)
            self._groups(np.vstack([self._pending, fill]))
        frames = -(-self.n // self.ppf)
        try:
            self._handle.seek(0)
            self._handle.write(self._header(frames, self.n))
            self._handle.close()
            os.replace(self._tmp, self.path)
        except OSError as exc:
            self.abort()
            raise InputError(f"cannot write '{self.path}': {exc.strerror}") from None

    def abort(self) -> None:
        """Drop the partial file."""
        try:
            self._handle.close()
        finally:
            self._tmp.unlink(missing_ok=True)
