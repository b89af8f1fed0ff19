"""Readers of unit-load stress results: meshio (VTU, VTK, XDMF, ...), CalculiX .frd, Nastran OP2.

- meshio files hold the mesh and a point or cell array ``stress`` of shape (n, 6),
  ``xx yy zz xy yz zx``;
- CalculiX .frd (ASCII; cgx manual section 11 "Result Format"): the node block (``2C``), the
  element block (``3C``) and the nodal result block ``-4  STRESS`` with components
  SXX SYY SZZ SXY SYZ SZX; the numbers are fixed-width Fortran fields that may touch (a minus
  sign starts the next one), so they are split by pattern, not by blanks;
- Nastran OP2 through pyNastran (optional): solid-element corner stresses averaged at the grid
  points, geometry from the OP2 itself (``PARAM,POST,-1``).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from roadload.errors import FileFormatError, InputError, MissingDependencyError, require
from roadload.fe._mesh import Mesh, StressField, check_stress

_NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[EeDd][-+]?\d+)?")
# .frd element types (cgx manual 11.4) -> meshio cell type; node orders as VTK's
_FRD_CELLS = {1: ("hexahedron", 8), 2: ("wedge", 6), 3: ("tetra", 4), 6: ("tetra10", 10),
              7: ("triangle", 3), 9: ("quad", 4), 11: ("line", 2)}


def read_stress_field(path: str | Path, *, key: str = "stress", length_factor: float = 1.0,
                      stress_factor: float = 1.0, location: str | None = None) -> StressField:
    """Read one unit-load result file (by its extension: .frd, .op2, else meshio).

    Parameters
    ----------
    path : path
        The result file.
    key : str
        Name of the stress array in a meshio file.
    length_factor, stress_factor : float
        Factors of the file's length and stress units to m and Pa.
    location : {"point", "cell"}, optional
        Where a meshio file's array lives when it has both (default: point data first).

    Returns
    -------
    StressField
        Coordinates in m, stress in Pa.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(f"unit-load result file '{path}' does not exist")
    suffix = path.suffix.lower()
    if suffix == ".frd":
        field = _read_frd(path)
    elif suffix == ".op2":
        field = _read_op2(path)
    else:
        field = _read_meshio(path, key, location)
    mesh = Mesh(field.mesh.points * length_factor, field.mesh.cells, field.mesh.ids)
    return StressField(mesh, field.stress * stress_factor, field.location, field.source)


def _read_meshio(path: Path, key: str, location: str | None) -> StressField:
    meshio = require("meshio", "fe", "reading VTU/VTK/XDMF unit-load results")
    try:
        data = meshio.read(path)
    except Exception as exc:  # meshio raises many types (ReadError, KeyError, ValueError, XML errors)
        raise FileFormatError(f"{path}: cannot be read by meshio ({type(exc).__name__}: {exc})") from None
    points = np.asarray(data.points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] not in (2, 3):
        raise FileFormatError(f"{path}: points have shape {points.shape}; expected (n, 3)")
    if points.shape[1] == 2:
        points = np.column_stack([points, np.zeros(len(points))])
    cells = tuple((block.type, np.asarray(block.data, dtype=np.int64)) for block in data.cells)
    ids = np.asarray(data.point_data.get("node_id", np.arange(len(points))), dtype=np.int64)
    mesh = Mesh(points, cells, ids)
    where = (location,) if location else ("point", "cell")
    if "point" in where and key in data.point_data:
        return StressField(mesh, check_stress(data.point_data[key], str(path), key, mesh.n_points),
                           "point", str(path))
    if "cell" in where and key in data.cell_data:
        blocks = data.cell_data[key]
        stress = np.concatenate([np.asarray(b, dtype=np.float64).reshape(len(b), -1) for b in blocks])
        return StressField(mesh, check_stress(stress, str(path), key, mesh.n_cells), "cell", str(path))
    found = sorted(set(data.point_data) | set(data.cell_data))
    raise InputError(f"{path}: no {' or '.join(where)} array '{key}'; arrays in the file: "
                     f"{', '.join(found) or 'none'} (expected '{key}' of shape (n, 6), "
                     "xx yy zz xy yz zx)")


def _frd_values(line: str, start: int) -> list[float]:
    return [float(s.replace("D", "E").replace("d", "E")) for s in _NUMBER.findall(line[start:])]


def _read_frd(path: Path) -> StressField:
    """CalculiX .frd, ASCII: nodes (2C), elements (3C), the first STRESS block (-4  STRESS)."""
    try:
        lines = path.read_text(encoding="ascii", errors="strict").splitlines()
    except (UnicodeDecodeError, OSError) as exc:
        raise FileFormatError(f"{path}: not an ASCII .frd file ({exc}); write it with *NODE FILE "
                              "in ASCII (binary .frd is not read)") from None
    ids, coords, cells, stress = [], [], {}, None
    id_width = 10
    i = 0
    while i < len(lines):
        line = lines[i]
        head = line[:6].strip()
        if head == "2C":
            fields = line.split()
            id_width = 5 if fields[-1] == "0" else 10
            if fields[-1] == "2":
                raise FileFormatError(f"{path}: line {i + 1}: binary node block; write the .frd in ASCII")
            i += 1
            while i < len(lines) and lines[i][:3] == " -1":
                ids.append(int(lines[i][3:3 + id_width]))
                coords.append(_frd_values(lines[i], 3 + id_width)[:3])
                i += 1
            continue
        if head == "3C":
            i = _frd_elements(path, lines, i + 1, cells)
            continue
        if line.startswith(" -4") and [w.upper() for w in line[3:].split()[:1]] == ["STRESS"] and stress is None:
            i, stress = _frd_stress(path, lines, i + 1, id_width)
            continue
        i += 1
    if not ids:
        raise FileFormatError(f"{path}: no node block (2C) found; is this a CalculiX .frd file?")
    if stress is None:
        raise InputError(f"{path}: no STRESS result block (' -4  STRESS'); request it with "
                         "*NODE FILE / *EL FILE, S in the CalculiX input")
    index = {node: k for k, node in enumerate(ids)}
    values = np.full((len(ids), 6), np.nan)
    for node, row in stress.items():
        if node not in index:
            raise FileFormatError(f"{path}: STRESS given for node {node}, which is not in the node block")
        values[index[node]] = row
    missing = np.flatnonzero(np.isnan(values).any(axis=1))
    if missing.size:
        raise InputError(f"{path}: no STRESS for node {ids[missing[0]]} (and {missing.size - 1} more); "
                         "every node needs the six components")
    blocks = tuple((kind, np.array([[index[n] for n in conn] for conn in rows], dtype=np.int64))
                   for kind, rows in cells.items())
    mesh = Mesh(np.asarray(coords, dtype=np.float64), blocks, np.asarray(ids, dtype=np.int64))
    return StressField(mesh, check_stress(values, str(path), "STRESS", len(ids)), "point", str(path))


def _frd_elements(path: Path, lines: list[str], i: int, cells: dict) -> int:
    while i < len(lines) and lines[i][:3] == " -1":
        fields = lines[i].split()
        kind = int(fields[2])
        if kind not in _FRD_CELLS:
            raise FileFormatError(f"{path}: line {i + 1}: element type {kind} is not read (known: "
                                  f"{', '.join(f'{k} {n}' for k, (n, _) in _FRD_CELLS.items())}); "
                                  "convert the results to VTU")
        name, count = _FRD_CELLS[kind]
        i += 1
        conn = []
        while i < len(lines) and lines[i][:3] == " -2":
            conn.extend(int(v) for v in lines[i][3:].split())
            i += 1
        if len(conn) != count:
            raise FileFormatError(f"{path}: line {i}: element of type {kind} has {len(conn)} nodes, "
                                  f"expected {count}")
        cells.setdefault(name, []).append(conn)
    return i


def _frd_stress(path: Path, lines: list[str], i: int, id_width: int) -> tuple[int, dict]:
    names = []
    while i < len(lines) and lines[i][:3] == " -5":
        names.append(lines[i][3:].split()[0].upper())
        i += 1
    expected = ["SXX", "SYY", "SZZ", "SXY", "SYZ", "SZX"]
    if names and names[:6] != expected:
        raise FileFormatError(f"{path}: STRESS components are {' '.join(names)}; expected "
                              f"{' '.join(expected)}")
    values = {}
    while i < len(lines) and lines[i][:3] in (" -1", " -2"):
        if lines[i][:3] == " -2":  # continuation of the previous node's values
            node = next(reversed(values))
            values[node].extend(_frd_values(lines[i], 3))
        else:
            node = int(lines[i][3:3 + id_width])
            values[node] = _frd_values(lines[i], 3 + id_width)
        i += 1
    for node, row in values.items():
        if len(row) < 6:
            raise FileFormatError(f"{path}: STRESS of node {node} has {len(row)} values, expected 6")
        values[node] = row[:6]
    return i, values


def _read_op2(path: Path) -> StressField:
    """Nastran OP2 (pyNastran): CTETRA/CHEXA/CPENTA corner stresses averaged at the grids."""
    try:
        op2_module = require("pyNastran.op2.op2_geom", "fe-op2", "reading Nastran OP2 results")
    except MissingDependencyError:
        raise MissingDependencyError(f"{path}: reading Nastran OP2 needs pyNastran: install it with "
                                     "pip install 'roadload[fe-op2]' (or write the results as VTU)") from None
    try:
        model = op2_module.read_op2_geom(str(path), debug=None)
    except Exception as exc:  # pyNastran raises many types on a bad file
        raise FileFormatError(f"{path}: pyNastran cannot read it ({type(exc).__name__}: {exc})") from None
    grids = sorted(model.nodes)
    if not grids:
        raise InputError(f"{path}: no grid points in the OP2 (write the geometry with PARAM,POST,-1)")
    index = {g: k for k, g in enumerate(grids)}
    points = np.array([model.nodes[g].get_position() for g in grids], dtype=np.float64)
    total, count = np.zeros((len(grids), 6)), np.zeros(len(grids))
    stress = model.op2_results.stress
    found = False
    for name in ("ctetra_stress", "chexa_stress", "cpenta_stress"):
        results = getattr(stress, name, {})
        if not results:
            continue
        table = results[sorted(results)[0]]  # first subcase: one unit load per file
        found = True
        element_node = np.asarray(table.element_node)
        data = np.asarray(table.data)[0]
        corner = element_node[:, 1] > 0  # row 0 of each element is its centroid
        # pyNastran columns: oxx oyy ozz txy tyz txz ...
        for grid, row in zip(element_node[corner, 1], data[corner, :6], strict=True):
            total[index[int(grid)]] += row
            count[index[int(grid)]] += 1
    if not found:
        raise InputError(f"{path}: no solid-element stress (CTETRA/CHEXA/CPENTA) in the OP2; request "
                         "STRESS(CORNER) = ALL")
    if np.any(count == 0):
        raise InputError(f"{path}: grid {grids[int(np.flatnonzero(count == 0)[0])]} has no solid-element "
                         "corner stress (request STRESS(CORNER))")
    mesh = Mesh(points, (), np.asarray(grids, dtype=np.int64))
    return StressField(mesh, check_stress(total / count[:, None], str(path), "stress", len(grids)),
                       "point", str(path))
