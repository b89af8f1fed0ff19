"""Road profile files: plain x-z text/CSV, ERD (UMTRI / ProVAL) and OpenCRG (through pycrg).

The I/O edge of ``roadload.road``: readers check the file once, convert units to SI and return a
:class:`~roadload.road.Profile`; irregular spacing is an error unless ``resample=True``.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np

from roadload._io import atomic_write_text
from roadload.errors import FileFormatError, InputError, UnitError, require
from roadload.road._profile import Profile
from roadload.road._profile import resample as _resample
from roadload.signals import _units

# length units profile files use that roadload.signals._units does not list (US profilers)
_EXTRA_LENGTH = {"ft": 0.3048, "feet": 0.3048, "foot": 0.3048, "inch": 0.0254, "inches": 0.0254,
                 "mils": 2.54e-5}
_UNITS_IN_HEADER = re.compile(r"[\[\(]\s*([^\]\)]*?)\s*[\]\)]")


def length_factor(unit: str, where: str) -> float:
    """Factor from a length unit (m, mm, in, ft, ...) to m; any other unit is a :class:`UnitError`."""
    key = _units.normalise(unit)
    if key.lower() in _EXTRA_LENGTH:
        return _EXTRA_LENGTH[key.lower()]
    if _units.dimension(key, where) != "length":
        raise UnitError(f"{where}: unit '{unit}' is not a length; a profile needs m, mm, cm, um, in or ft")
    return _units.factor(key, where)


def read_profile(path: str | os.PathLike, **options) -> Profile:
    """Read a profile file, choosing the reader by extension (.erd, .crg, else x-z text)."""
    suffix = Path(path).suffix.lower()
    if suffix == ".erd":
        return read_erd(path, **options)
    if suffix == ".crg":
        return read_crg(path, **options)
    return read_xz(path, **options)


# ---------------------------------------------------------------------------------- x-z text
def read_xz(path: str | os.PathLike, x_unit: str | None = None, z_unit: str | None = None,
            resample_to: float | None = None, resample: bool = False) -> Profile:
    """Read a plain text/CSV profile: columns x, z (left) and optionally z (right).

    Columns are separated by whitespace, commas or semicolons. Lines starting with ``#`` are
    comments. An optional header line names the columns, with units in brackets
    (``x [m], z [mm]``); units given as arguments override the header; without either, m.

    Parameters
    ----------
    path : path
    x_unit, z_unit : str, optional
        Units of the x and z columns (m, mm, in, ft, ...).
    resample : bool
        Interpolate irregular spacing linearly onto a uniform grid (median spacing, or
        ``resample_to`` m) instead of refusing the file.
    """
    path = Path(path)
    lines = _read_lines(path)
    header_units: list[str] | None = None
    rows: list[list[float]] = []
    width = None
    for number, line in enumerate(lines, start=1):
        text = line.strip()
        if not text or text.startswith("#"):
            continue
        fields = [f for f in re.split(r"[,;\s]+", text) if f] if "," not in text and ";" not in text \
            else [f.strip() for f in re.split(r"[,;]", text)]
        try:
            values = [float(f) for f in fields]
        except ValueError:
            if rows:
                raise FileFormatError(f"{path}, line {number}: not a row of numbers: {text[:60]!r}") from None
            if header_units is not None:
                raise FileFormatError(f"{path}, line {number}: a second header line: {text[:60]!r}") from None
            header_units = _UNITS_IN_HEADER.findall(text)
            continue
        if width is None:
            width = len(values)
            if width not in (2, 3):
                raise FileFormatError(f"{path}, line {number}: expected 2 columns (x, z) or 3 "
                                      f"(x, z_left, z_right); got {width}")
        elif len(values) != width:
            raise FileFormatError(f"{path}, line {number}: {len(values)} columns where the file has {width}")
        rows.append(values)
    if len(rows) < 2:
        raise FileFormatError(f"{path}: fewer than two data rows")
    data = np.array(rows)
    header_units = header_units or []
    xu = x_unit or (header_units[0] if header_units else "m")
    zu = z_unit or (header_units[1] if len(header_units) > 1 else "m")
    x = data[:, 0] * length_factor(xu, f"{path}: x column")
    zf = length_factor(zu, f"{path}: z column")
    left = data[:, 1] * zf
    right = data[:, 2] * zf if data.shape[1] == 3 else None
    return _make_profile(x, left, right, str(path), resample, resample_to)


def write_xz(path: str | os.PathLike, profile: Profile) -> None:
    """Write a profile as CSV with a header naming columns and units (m); atomic."""
    names = ["x [m]", "z_left [m]"] + (["z_right [m]"] if profile.two_tracks else [])
    columns = [profile.x, profile.z_left] + ([profile.z_right] if profile.two_tracks else [])
    body = "\n".join(",".join(f"{v:.10g}" for v in row) for row in zip(*columns, strict=True))
    atomic_write_text(path, ",".join(names) + "\n" + body + "\n")


# ---------------------------------------------------------------------------------- ERD
def read_erd(path: str | os.PathLike, tracks: tuple[str | int, ...] | None = None,
             x0: float = 0.0) -> Profile:
    """Read an ERD file (UMTRI's Engineering Research Division format, used by ProVAL and RoadRuf).

    Format (UMTRI ERD specification): a text header, then the data. Header line 1 starts with
    ``ERDFILEV`` and a version; line 2 holds comma-separated fields of which roadload uses the
    1st (number of channels), the 2nd (number of samples per channel), the 6th (the spacing DT
    of the independent variable) and the 7th (data format: a Fortran format in brackets, whose
    field width then splits the numbers, or -1 for free-format text); further lines are keyword
    lines (keyword in the first 8 characters: ``TITLE``, ``SHORTNAM``, ``UNITSNAM``,
    ``XUNITS``, ...), and an ``END`` line closes the header. Channel fields of keyword lines
    are 8 characters wide. With DT > 0 the positions are x0 + i DT (DT in ``XUNITS``);
    otherwise the first channel is the position. Only text data are read (binary ERD keeps its
    data in a separate ``.bin`` file).

    Parameters
    ----------
    tracks : tuple, optional
        Channels to use as (left,) or (left, right), by short name or 0-based index. Default: the
        channels whose short names say left/right, else the only channel or the first two.
    x0 : float
        Position of the first sample in m when the file gives DT.
    """
    path = Path(path)
    lines = _read_lines(path)
    if not lines or not lines[0].strip().upper().startswith("ERDFILE"):
        raise FileFormatError(f"{path}, line 1: not an ERD file (it must start with 'ERDFILEV')")
    if len(lines) < 3:
        raise FileFormatError(f"{path}: truncated ERD header (fewer than three lines)")
    nchan, npts, dt, data_format = _erd_layout(lines[1], path)
    keywords: dict[str, str] = {}
    end = None
    for i, line in enumerate(lines[2:], start=2):
        if line.strip().upper() == "END":
            end = i
            break
        keywords.setdefault(line[:8].strip().upper(), line[8:].rstrip("\n"))
    if end is None:
        raise FileFormatError(f"{path}: ERD header has no END line")
    if str(data_format).upper().startswith(("REAL", "INTEGER", "SGL", "DBL")) or data_format in ("4", "8"):
        raise FileFormatError(f"{path}, line 2: binary ERD data (format {data_format}) are not supported; "
                              "export the profile as text ERD")
    values = _erd_values(lines[end + 1:], data_format, path, end + 2)
    if values.size % nchan:
        raise FileFormatError(f"{path}: {values.size} data values are not a whole number of scans "
                              f"of {nchan} channels")
    data = values.reshape(-1, nchan)
    if npts > 0 and data.shape[0] != npts:
        raise FileFormatError(f"{path}: header line 2 announces {npts} samples per channel; "
                              f"the data hold {data.shape[0]}")
    names = _erd_fields(keywords.get("SHORTNAM", ""), nchan) or [f"channel {i}" for i in range(nchan)]
    units = _erd_fields(keywords.get("UNITSNAM", ""), nchan) or ["m"] * nchan
    x_unit = keywords.get("XUNITS", "m").strip() or "m"
    if dt > 0:
        x = x0 + dt * length_factor(x_unit, f"{path}: XUNITS") * np.arange(data.shape[0])
        first = 0
    else:
        x = data[:, 0] * length_factor(units[0], f"{path}: channel '{names[0]}'")
        first = 1
    chosen = _erd_tracks(tracks, names, first, path)
    heights = [data[:, c] * length_factor(units[c], f"{path}: channel '{names[c]}'") for c in chosen]
    return _make_profile(x, heights[0], heights[1] if len(heights) > 1 else None, str(path), False, None)


def _erd_layout(line: str, path: Path):
    fields = [f.strip() for f in line.split(",")]
    try:
        nchan = int(fields[0])
        npts = int(fields[1])
        dt = float(fields[5])
    except (IndexError, ValueError):
        raise FileFormatError(f"{path}, line 2: expected 'NCHAN, NPTS, ..., DT, FORMAT' (comma-separated); "
                              f"got {line.strip()[:60]!r}") from None
    if nchan < 1:
        raise FileFormatError(f"{path}, line 2: number of channels must be >= 1; got {nchan}")
    data_format = fields[6] if len(fields) > 6 else "-1"
    return nchan, npts, dt, data_format


_FORTRAN_FIELDS = re.compile(r"^\(\s*(\d*)\s*[FEGD]\s*(\d+)(?:\.\d+)?\s*\)$", re.IGNORECASE)


def _erd_values(lines: list[str], data_format: str, path: Path, first_line: int) -> np.ndarray:
    """Numbers of the data part: fixed-width fields for a Fortran format like (2F12.5), else free format."""
    fixed = _FORTRAN_FIELDS.match(str(data_format).strip())
    values: list[float] = []
    for number, line in enumerate(lines, start=first_line):
        if not line.strip():
            continue
        if fixed:
            width = int(fixed.group(2))
            fields = [line[i:i + width] for i in range(0, len(line.rstrip()), width)]
        else:
            fields = line.replace(",", " ").split()
        try:
            values.extend(float(f) for f in fields if f.strip())
        except ValueError:
            raise FileFormatError(f"{path}, line {number}: ERD data are not numbers: "
                                  f"{line.strip()[:60]!r}") from None
    return np.array(values)


def _erd_fields(text: str, nchan: int) -> list[str]:
    if not text.strip():
        return []
    tokens = text.split()
    if len(tokens) == nchan:
        return tokens
    chunks = [text[i:i + 8].strip() for i in range(0, 8 * nchan, 8)]
    return chunks if len(chunks) == nchan and all(chunks) else []


def _erd_tracks(tracks, names: list[str], first: int, path: Path) -> list[int]:
    available = list(range(first, len(names)))
    if tracks is not None:
        chosen = []
        for t in tracks:
            if isinstance(t, (int, np.integer)) and t in available:
                chosen.append(int(t))
            elif isinstance(t, str) and t in names and names.index(t) in available:
                chosen.append(names.index(t))
            else:
                raise InputError(f"{path}: no profile channel {t!r}; channels are "
                                 + ", ".join(f"{i}: {names[i]}" for i in available))
        if not 1 <= len(chosen) <= 2:
            raise InputError(f"{path}: choose one or two channels (left, right); got {len(chosen)}")
        return chosen
    left = [i for i in available if re.search(r"(^|[^a-z])l(eft)?($|[^a-z])", names[i].lower())]
    right = [i for i in available if re.search(r"(^|[^a-z])r(ight)?($|[^a-z])", names[i].lower())]
    if len(left) == 1 and len(right) == 1:
        return [left[0], right[0]]
    if len(available) <= 2:
        return available
    raise InputError(f"{path}: {len(available)} profile channels and none named left/right; say which with "
                     "tracks=(left, right): " + ", ".join(f"{i}: {names[i]}" for i in available))


# ---------------------------------------------------------------------------------- OpenCRG
def read_crg(path: str | os.PathLike, v: float | tuple[float, float] = 0.0, du: float | None = None,
             path_xy=None, track_width: float | None = None) -> Profile:
    """Sample an OpenCRG road surface (needs the ``[crg]`` extra, pycrg, the ASAM OpenCRG C API).

    By default the surface is sampled along its reference line u at lateral offset(s) ``v``.
    With ``path_xy`` it is sampled along a driven path instead: the polyline is resampled
    uniformly by arc length (``du``) and the heights are looked up at its x-y points; the
    profile's x is then the distance along the path from its first point.

    Parameters
    ----------
    v : float or (float, float)
        Lateral offset(s) from the reference line in m (positive to the left): one value for a
        single track, (v_left, v_right) for two tracks.
    du : float, optional
        Spacing along the reference line (or the path) in m; default the file's u increment.
    path_xy : array_like, shape (m, 2), optional
        Driven path in the CRG's x-y frame, m.
    track_width : float, optional
        With ``path_xy``: two tracks, this far apart (m), either side of the path (left +y of
        its heading).
    """
    pycrg = require("pycrg", "crg", "reading OpenCRG files")
    path = Path(path)
    if not path.is_file():
        raise FileFormatError(f"{path}: no such OpenCRG file")
    offsets = (float(v),) if np.isscalar(v) else tuple(float(o) for o in v)
    if len(offsets) not in (1, 2):
        raise InputError(f"v must be one lateral offset or (left, right); got {v}")
    try:
        with pycrg.DataSet.open(str(path)) as dataset:
            step = float(du) if du is not None else float(dataset.increments()[0])
            if not np.isfinite(step) or step <= 0:
                raise InputError(f"du must be a positive number of m; got {du}")
            with dataset.create_contact_point() as contact:
                if path_xy is None:
                    x, heights = _crg_along_reference(dataset, contact, offsets, step, path)
                else:
                    x, heights = _crg_along_path(contact, path_xy, step, track_width, path)
    except pycrg.OpenCRGError as exc:
        raise FileFormatError(f"{path}: OpenCRG could not evaluate the file: {exc}") from None
    for k, z in enumerate(heights):
        bad = np.flatnonzero(~np.isfinite(z))
        if bad.size:
            raise InputError(f"{path}: no road surface at sample {bad[0]} (x = {x[bad[0]]:g} m) "
                             f"of track {k}; the sampled line leaves the road")
    return _make_profile(x, heights[0], heights[1] if len(heights) > 1 else None, str(path), False, None)


def _crg_along_reference(dataset, contact, offsets, step: float, path: Path):
    u_min, u_max = dataset.u_range()
    v_min, v_max = dataset.v_range()
    for o in offsets:
        if not v_min <= o <= v_max:
            raise InputError(f"{path}: lateral offset v={o} m is outside the road, "
                             f"which spans v {v_min:g}..{v_max:g} m")
    n = int(np.floor((u_max - u_min) / step * (1 + 1e-12))) + 1
    u = u_min + step * np.arange(n)
    return u, [np.asarray(contact.uv_to_z_many(u, np.full(n, o)), dtype=float) for o in offsets]


def _crg_along_path(contact, path_xy, step: float, track_width: float | None, path: Path):
    points = np.asarray(path_xy, dtype=float)
    if points.ndim != 2 or points.shape[1] != 2 or points.shape[0] < 2 or not np.isfinite(points).all():
        raise InputError(f"{path}: path_xy must be finite (x, y) points, shape (m >= 2, 2); "
                         f"got {points.shape}")
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])
    repeated = np.flatnonzero(np.diff(arc) <= 0)
    if repeated.size:
        raise InputError(f"{path}: path_xy repeats a point at index {repeated[0] + 1}")
    s = step * np.arange(int(np.floor(arc[-1] / step * (1 + 1e-12))) + 1)
    x, y = np.interp(s, arc, points[:, 0]), np.interp(s, arc, points[:, 1])
    if track_width is None:
        return s, [np.asarray(contact.xy_to_z_many(x, y), dtype=float)]
    if not np.isfinite(track_width) or track_width <= 0:
        raise InputError(f"track_width must be a positive number of m; got {track_width}")
    heading = np.arctan2(np.gradient(y), np.gradient(x))
    nx, ny = -np.sin(heading), np.cos(heading)  # unit normal to the left
    half = 0.5 * track_width
    return s, [np.asarray(contact.xy_to_z_many(x + side * half * nx, y + side * half * ny), dtype=float)
               for side in (1.0, -1.0)]


def read_crg_grid(path: str | os.PathLike, x_range: tuple[float, float] | None = None,
                  y_range: tuple[float, float] | None = None, dx: float | None = None,
                  dy: float | None = None) -> tuple[float, float, float, float, np.ndarray]:
    """Sample an OpenCRG road surface on a uniform x-y grid (the ``[crg]`` extra, pycrg).

    The heights are OpenCRG's own evaluation at the grid's nodes in the file's x-y frame; beyond the
    road's edges OpenCRG holds the edge heights (its default border mode).

    Parameters
    ----------
    path : str or os.PathLike
        The OpenCRG file.
    x_range : (float, float), optional
        x covered, m; default the box of the road's four corners (reference line start and end, at its
        lateral limits).
    y_range : (float, float), optional
        y covered, m; default as for ``x_range``.
    dx : float, optional
        Spacing along x, m; default the file's u increment.
    dy : float, optional
        Spacing along y, m; default the file's v increment.

    Returns
    -------
    tuple
        ``(x0, dx, y0, dy, z)``: z (m) of shape ``(nx, ny)`` at ``(x0 + i dx, y0 + j dy)``.
    """
    pycrg = require("pycrg", "crg", "reading OpenCRG files")
    path = Path(path)
    if not path.is_file():
        raise FileFormatError(f"{path}: no such OpenCRG file")
    try:
        with pycrg.DataSet.open(str(path)) as dataset:
            du, dv = (float(i) for i in dataset.increments())
            with dataset.create_contact_point() as contact:
                (u0, u1), (v0, v1) = dataset.u_range(), dataset.v_range()
                cx, cy = contact.uv_to_xy_many(np.array([u0, u0, u1, u1]), np.array([v0, v1, v0, v1]))
                ranges = []
                for given, corners, step, name in ((x_range, cx, dx if dx is not None else du, "x"),
                                                   (y_range, cy, dy if dy is not None else dv, "y")):
                    lo, hi = (float(np.min(corners)), float(np.max(corners))) if given is None else map(float, given)
                    if not (np.isfinite(step) and step > 0):
                        raise InputError(f"d{name} must be a positive number of m; got {step}")
                    if not (np.isfinite(lo) and np.isfinite(hi) and hi > lo):
                        raise InputError(f"{name}_range must be (low, high) m with low < high; got {given}")
                    ranges.append((lo, step, int(np.floor((hi - lo) / step * (1 + 1e-12))) + 1))
                (x0, sx, nx), (y0, sy, ny) = ranges
                if nx < 2 or ny < 2:
                    raise InputError(f"{path}: the grid needs at least two nodes each way; x_range/dx give {nx}, "
                                     f"y_range/dy give {ny}")
                gx, gy = np.meshgrid(x0 + sx * np.arange(nx), y0 + sy * np.arange(ny), indexing="ij")
                z = np.asarray(contact.xy_to_z_many(gx.ravel(), gy.ravel()), dtype=float).reshape(nx, ny)
    except pycrg.OpenCRGError as exc:
        raise FileFormatError(f"{path}: OpenCRG could not evaluate the file: {exc}") from None
    bad = np.argwhere(~np.isfinite(z))
    if bad.size:
        i, j = bad[0]
        raise InputError(f"{path}: no road surface at x = {x0 + i * sx:g} m, y = {y0 + j * sy:g} m")
    return x0, sx, y0, sy, z


# ---------------------------------------------------------------------------------- helpers
def _read_lines(path: Path) -> list[str]:
    try:
        return path.read_text(encoding="utf-8", errors="replace").splitlines()
    except OSError as exc:
        raise FileFormatError(f"{path}: cannot read the file ({exc.strerror})") from None


def _make_profile(x, left, right, where: str, do_resample: bool, dx: float | None) -> Profile:
    if do_resample:
        return _resample(x, left, dx, right, where=where)
    try:
        return Profile(x, left, right)
    except InputError as exc:
        raise FileFormatError(f"{where}: {exc}") from None
