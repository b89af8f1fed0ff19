"""File edge of the fatigue package: the finite-element unit-load table (CSV).

This is the only module of ``roadload.fatigue`` that opens files; the numerical modules take the
:class:`~roadload.fatigue.InfluenceTable` it returns.

Format (long, one row per element and unit load), header row required::

    element,load,xx,yy,zz,xy,yz,zx        # tensor: stress per unit load
    1482,lca_outer_fz,1.2e3,...
    element,load,stress                   # or scalar stress per unit load

Stress columns may carry a unit in brackets (``xx [MPa]``); otherwise ``unit`` applies (Pa per
unit load by default). Loads are in SI (N, N m), so coefficients are Pa/N or Pa/(N m).
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np

from roadload.errors import FileFormatError
from roadload.fatigue._superposition import STRESS_COMPONENTS, InfluenceTable

_HEADER = re.compile(r"^\s*(?P<name>[^\[]+?)\s*(\[(?P<unit>[^\]]*)\])?\s*$")


def read_unit_load_table(path: str | os.PathLike, unit: str = "Pa") -> InfluenceTable:
    """Read a unit-load (influence coefficient) table; see the module docstring for the format."""
    import pandas as pd

    from roadload.signals import _units as units

    path = Path(path)
    try:
        frame = pd.read_csv(path, comment="#", dtype=str, skipinitialspace=True)
    except (OSError, UnicodeDecodeError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise FileFormatError(f"{path}: cannot read the unit-load table ({exc})") from None
    columns = {}
    for col in frame.columns:
        match = _HEADER.match(str(col))
        name, col_unit = (match["name"], match["unit"]) if match else (str(col), None)
        columns[name.lower()] = (col, col_unit)
    for required in ("element", "load"):
        if required not in columns:
            raise FileFormatError(f"{path}: no '{required}' column; the header must name element, "
                                  "load and either stress or xx, yy, zz, xy, yz, zx")
    if all(c in columns for c in STRESS_COMPONENTS):
        stress_cols = list(STRESS_COMPONENTS)
    elif "stress" in columns:
        stress_cols = ["stress"]
    else:
        raise FileFormatError(f"{path}: no stress columns; give 'stress' or all of "
                              f"{', '.join(STRESS_COMPONENTS)}")
    element = frame[columns["element"][0]].astype(str).str.strip().to_numpy()
    load = frame[columns["load"][0]].astype(str).str.strip().to_numpy()
    values = np.empty((len(frame), len(stress_cols)))
    for k, name in enumerate(stress_cols):
        col, col_unit = columns[name]
        numbers = pd.to_numeric(frame[col], errors="coerce").to_numpy(dtype=np.float64)
        bad = np.flatnonzero(~np.isfinite(numbers))
        if bad.size:
            raise FileFormatError(f"{path}: line {bad[0] + 2}, column '{col}': not a finite number")
        values[:, k] = units.to_si(numbers, col_unit or unit, where=f"{path}: column '{col}'")[0]
    elements = list(dict.fromkeys(element))
    loads = list(dict.fromkeys(load))
    e_index = {e: i for i, e in enumerate(elements)}
    l_index = {n: i for i, n in enumerate(loads)}
    coefficients = np.zeros((len(elements), len(stress_cols), len(loads)))
    seen = np.zeros((len(elements), len(loads)), dtype=bool)
    for row, (e, n) in enumerate(zip(element, load, strict=True)):
        i, j = e_index[e], l_index[n]
        if seen[i, j]:
            raise FileFormatError(f"{path}: line {row + 2}: element '{e}' and load '{n}' given twice")
        seen[i, j] = True
        coefficients[i, :, j] = values[row]
    if not seen.all():
        i, j = np.argwhere(~seen)[0]
        raise FileFormatError(f"{path}: no row for element '{elements[i]}' under load '{loads[j]}'; "
                              "every element needs every unit load")
    if stress_cols == ["stress"]:
        coefficients = coefficients[:, 0, :]
    return InfluenceTable(tuple(elements), tuple(loads), coefficients)
