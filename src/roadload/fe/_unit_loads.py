"""The unit-load table (TOML) and the load histories it is combined with.

Table format::

    stress_unit = "Pa"          # optional, for every file (default Pa)
    length_unit = "m"           # optional, mesh coordinates (default m)
    [unit_loads]
    "lca_outer.fx" = { file = "arm_fx.vtu", load = 1000.0 }             # stress per N = file / load
    "lca_outer.fy" = { file = "arm_fy.vtu", load = 1000.0, load_unit = "N", stress_unit = "MPa" }

A key is ``element.channel`` of a roadload results folder (``loads_<element>.parquet``) or a
channel name of any signal file :func:`roadload.signals.read` opens (CSV, RPC III, Parquet).
Files are relative to the table's folder.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from roadload import signals
from roadload.errors import FileFormatError, InputError
from roadload.fe._mesh import (
    LENGTH_UNITS,
    LOAD_UNITS,
    STRESS_UNITS,
    Mesh,
    check_same_mesh,
    unit_factor,
)
from roadload.fe._readers import read_stress_field

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

_ENTRY_KEYS = {"file", "load", "load_unit", "stress_unit", "array", "location"}
_TOP_KEYS = {"unit_loads", "stress_unit", "length_unit"}


@dataclass(frozen=True, eq=False)
class UnitLoadModel:
    """Stress per unit load at every point (or cell) of one mesh.

    Parameters
    ----------
    mesh : Mesh
    location : {"point", "cell"}
        Where the stress lives.
    channels : tuple of str
        The load channel of each unit load (``element.channel`` or a signal's channel name).
    coefficients : array (m, 6, k)
        Stress per unit load, Pa per N (or per N m), ``xx yy zz xy yz zx`` for channel ``j`` in
        ``coefficients[:, :, j]``.
    files : tuple of str
        The result file of each channel.
    source : str
        The table file.
    """

    mesh: Mesh
    location: str
    channels: tuple[str, ...]
    coefficients: np.ndarray
    files: tuple[str, ...]
    source: str

    @property
    def n_locations(self) -> int:
        return int(self.coefficients.shape[0])

    def coordinates(self) -> np.ndarray:
        """Where each damage value lives: node coordinates or cell centres, m."""
        return self.mesh.points if self.location == "point" else self.mesh.cell_centres()

    def location_ids(self) -> np.ndarray:
        return self.mesh.ids if self.location == "point" else np.arange(self.mesh.n_cells)


def read_unit_loads(path: str | Path) -> UnitLoadModel:
    """Read a unit-load table and its result files; check they share one mesh.

    Parameters
    ----------
    path : path
        The TOML table (format in the module docstring).

    Returns
    -------
    UnitLoadModel
        Coefficients in Pa per unit load (N or N m), coordinates in m.
    """
    path = Path(path)
    table = _read_toml(path)
    unknown = set(table) - _TOP_KEYS
    if unknown:
        raise InputError(f"{path}: unknown key(s) {', '.join(sorted(unknown))}; the table has "
                         f"{', '.join(sorted(_TOP_KEYS))}")
    entries = table.get("unit_loads")
    if not isinstance(entries, dict) or not entries:
        raise InputError(f"{path}: no [unit_loads] table; e.g. \"lca_outer.fx\" = "
                         "{ file = \"arm_fx.vtu\", load = 1000.0 }")
    length = unit_factor(table.get("length_unit", "m"), LENGTH_UNITS, "length", f"{path}: key 'length_unit'")
    default_stress = table.get("stress_unit", "Pa")
    unit_factor(default_stress, STRESS_UNITS, "stress", f"{path}: key 'stress_unit'")
    fields, files = [], []
    for channel, entry in entries.items():
        where = f"{path}: key 'unit_loads.\"{channel}\"'"
        if not isinstance(entry, dict):
            raise InputError(f"{where}: expected {{ file = ..., load = ... }}, got {entry!r}")
        extra = set(entry) - _ENTRY_KEYS
        if extra or "file" not in entry or "load" not in entry:
            raise InputError(f"{where}: needs 'file' and 'load' (optional: load_unit, stress_unit, array, "
                             f"location){'; unknown: ' + ', '.join(sorted(extra)) if extra else ''}")
        load = entry["load"]
        if isinstance(load, bool) or not isinstance(load, (int, float)) or not np.isfinite(load) or load == 0:
            raise InputError(f"{where}.load: the unit load must be a finite non-zero number, got {load!r}")
        load_si = float(load) * unit_factor(entry.get("load_unit", "N"), LOAD_UNITS, "load", f"{where}.load_unit")
        stress = unit_factor(entry.get("stress_unit", default_stress), STRESS_UNITS, "stress",
                             f"{where}.stress_unit")
        location = entry.get("location")
        if location not in (None, "point", "cell"):
            raise InputError(f"{where}.location: '{location}' is neither 'point' nor 'cell'")
        file = Path(entry["file"])
        file = file if file.is_absolute() else path.parent / file
        field = read_stress_field(file, key=entry.get("array", "stress"), length_factor=length,
                                  stress_factor=stress / load_si, location=location)
        if fields:
            check_same_mesh(fields[0], field)
        fields.append(field)
        files.append(str(file))
    coefficients = np.stack([f.stress for f in fields], axis=-1)
    return UnitLoadModel(fields[0].mesh, fields[0].location, tuple(entries), coefficients, tuple(files), str(path))


def _read_toml(path: Path) -> dict:
    if not path.is_file():
        raise InputError(f"unit-load table '{path}' does not exist")
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise FileFormatError(f"unit-load table '{path}': not a text file (TOML expected)") from None
    except tomllib.TOMLDecodeError as exc:
        raise FileFormatError(f"unit-load table '{path}': not valid TOML: {exc}") from None


@dataclass(frozen=True, eq=False)
class LoadHistories:
    """The load channels of a unit-load table as one array: ``data[:, j]`` for ``channels[j]``
    (N or N m), uniformly sampled at ``rate`` Hz.

    Attributes
    ----------
    channels : tuple of str
        The unit-load table's channel keys (``element.channel`` or a signal channel name), in its order.
    data : numpy.ndarray
        Load histories, shape (samples, channels), N or N m.
    rate : float
        Sample rate, Hz.
    source : str
        Where the histories were read from (named in messages and the summary).
    """

    channels: tuple[str, ...]
    data: np.ndarray
    rate: float
    source: str

    @property
    def duration(self) -> float:
        """n / rate, s."""
        return self.data.shape[0] / self.rate


def read_load_histories(path: str | Path, channels, table: str = "the unit-load table") -> LoadHistories:
    """The histories of ``channels`` from a results folder or a signal file.

    A results folder whose summary.json excludes the edge zones of its conditioning (its ``edges``
    block, ``figures = "exclude"``) gives its loads over the trusted interval only, as the run's own
    damage figures took them.

    Parameters
    ----------
    path : path
        A roadload results folder (``loads_<element>.parquet``; channels ``element.channel``) or
        a signal file (CSV, RPC III, Parquet; channels by name).
    channels : sequence of str
        The table's keys, in its order.
    table : str
        The table's file name, for messages.

    Returns
    -------
    LoadHistories
        SI values (the readers convert units).
    """
    path = Path(path)
    if not path.exists():
        raise InputError(f"loads '{path}' do not exist (give a results folder or a signal file)")
    if path.is_dir():
        elements = {p.stem[len("loads_"):]: p for p in sorted(path.glob("loads_*.parquet"))}
        for key in channels:
            if key.partition(".")[0] not in elements or not key.partition(".")[1]:
                raise InputError(f"{table}: key '{key}' is no channel of the loads in {path}; keys are "
                                 f"element.channel with element one of {', '.join(elements) or 'none found'}")
        wanted = {key.partition(".")[0] for key in channels}
        opened = {element: _trusted(signals.read(elements[element]), path) for element in wanted}
        return load_histories_from_signals(opened, channels, table, source=str(path))
    sig = signals.read(path)
    columns, rates = [], []
    for key in channels:
        if key not in sig.names:
            raise InputError(f"{table}: key '{key}' is no channel of the loads {path}; channels are "
                             f"{', '.join(sig.names)}")
        columns.append(np.asarray(sig[key], dtype=np.float64))
        rates.append(sig.rate)
    return _stack(columns, rates, channels, table, str(path))


def _trusted(sig, folder: Path):
    """``sig`` cut to the trusted interval its results folder's summary.json states, when the run
    excluded its edge zones; else whole."""
    import json

    try:
        edges = json.loads((folder / "summary.json").read_text(encoding="utf-8")).get("edges") or {}
    except (OSError, ValueError, AttributeError):
        return sig
    if edges.get("figures") != "exclude" or not edges.get("zone_start_s"):
        return sig
    first, last = (float(t) for t in edges["trusted_s"])
    keep = (sig.time >= first - 1e-9) & (sig.time <= last + 1e-9)
    if not keep.any():
        return sig
    return signals.Signal(sig.data[keep], sig.rate, sig.names, sig.units, t0=float(sig.time[keep][0]))


def load_histories_from_signals(by_element: dict, channels, table: str = "the unit-load table", *,
                                source: str = "the run's loads") -> LoadHistories:
    """The histories of ``channels`` (``element.channel``) from load Signals by element name.

    Parameters
    ----------
    by_element : mapping of str to roadload.signals.Signal
        E.g. ``{"lca_outer": signal with fx fy fz ...}`` (N, N m).
    channels : sequence of str
        The table's keys.
    table, source : str
        Names for messages.

    Returns
    -------
    LoadHistories
    """
    columns, rates = [], []
    for key in channels:
        element, dot, name = key.partition(".")
        if not dot or element not in by_element:
            raise InputError(f"{table}: key '{key}' is no channel of the loads in {source}; keys are "
                             f"element.channel with element one of {', '.join(sorted(by_element)) or 'none found'}")
        sig = by_element[element]
        if name not in sig.names:
            raise InputError(f"{table}: key '{key}' is no channel of the loads: element {element} has "
                             f"{', '.join(sig.names)}")
        columns.append(np.asarray(sig[name], dtype=np.float64))
        rates.append(sig.rate)
    return _stack(columns, rates, channels, table, source)


def _stack(columns, rates, channels, table: str, source: str) -> LoadHistories:
    path = source
    if len({len(c) for c in columns}) > 1 or len(set(rates)) > 1:
        raise InputError(f"{path}: the load channels of {table} differ in length or sample rate")
    data = np.ascontiguousarray(np.column_stack(columns))
    if not np.all(np.isfinite(data)):
        row, col = np.argwhere(~np.isfinite(data))[0]
        raise InputError(f"{path}: channel '{channels[col]}' sample {row} is not finite")
    return LoadHistories(tuple(channels), data, float(rates[0]), str(path))
