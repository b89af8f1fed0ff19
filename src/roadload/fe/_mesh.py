"""The finite-element mesh and one stress field on it (a unit-load case), with the checks that
several fields share one mesh.

Stress tensors are stored as (n, 6) arrays, components ``xx yy zz xy yz zx`` (engineering order of
VTK/meshio users and CalculiX), in Pa; coordinates in m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from roadload.errors import InputError

STRESS_COMPONENTS = ("xx", "yy", "zz", "xy", "yz", "zx")
LOCATIONS = ("point", "cell")

#: Stress units accepted in unit-load tables and their factor to Pa.
STRESS_UNITS = {"Pa": 1.0, "N/m^2": 1.0, "kPa": 1e3, "MPa": 1e6, "N/mm^2": 1e6, "GPa": 1e9,
                "psi": 6894.757293168361, "ksi": 6894757.293168361}
#: Length units of mesh coordinates and their factor to m.
LENGTH_UNITS = {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "in": 0.0254}
#: Load units of the unit load and their factor to N (moments: N m, from kN m and N mm).
LOAD_UNITS = {"N": 1.0, "kN": 1e3, "lbf": 4.4482216152605, "N m": 1.0, "N*m": 1.0, "kN m": 1e3,
              "N mm": 1e-3, "N*mm": 1e-3}

#: Relative tolerance on coordinates between unit-load files (of the model size).
COORDINATE_TOLERANCE = 1e-9


def unit_factor(unit: str, table: dict[str, float], what: str, where: str) -> float:
    """Factor of ``unit`` to SI from ``table``; an unknown unit is one line naming ``where``."""
    try:
        return table[str(unit).strip()]
    except KeyError:
        raise InputError(f"{where}: unknown {what} unit '{unit}'; use one of {', '.join(table)}") from None


@dataclass(frozen=True, eq=False)
class Mesh:
    """Nodes and cells of a finite-element model.

    Parameters
    ----------
    points : array (n, 3)
        Node coordinates, m.
    cells : tuple of (str, array)
        Cell blocks as meshio names them (``"tetra"``, ``"tetra10"``, ``"hexahedron"``, ...) with
        their connectivity (0-based indices into ``points``).
    ids : array (n,)
        Node numbers as the source file gives them (0-based positions when it has none).
    """

    points: np.ndarray
    cells: tuple
    ids: np.ndarray

    @property
    def n_points(self) -> int:
        return int(self.points.shape[0])

    @property
    def n_cells(self) -> int:
        return int(sum(len(block) for _, block in self.cells))

    @property
    def size(self) -> float:
        """Diagonal of the bounding box, m (the scale of the coordinate check)."""
        if self.n_points == 0:
            return 0.0
        return float(np.linalg.norm(self.points.max(axis=0) - self.points.min(axis=0)))

    def cell_centres(self) -> np.ndarray:
        """Mean of each cell's nodes, in cell-block order, m."""
        return np.concatenate([self.points[block].mean(axis=1) for _, block in self.cells]) \
            if self.cells else np.empty((0, 3))


@dataclass(frozen=True, eq=False)
class StressField:
    """One unit-load case: the stress tensor at every point (or cell) of a mesh.

    Parameters
    ----------
    mesh : Mesh
    stress : array (m, 6)
        ``xx yy zz xy yz zx``, Pa, m = points or cells of ``mesh``.
    location : {"point", "cell"}
    source : str
        The file it was read from (for messages).
    """

    mesh: Mesh
    stress: np.ndarray
    location: str
    source: str


def check_stress(stress, source: str, key: str, expected: int) -> np.ndarray:
    """The stress array as (expected, 6) float64, or one line saying what is wrong with it."""
    arr = np.asarray(stress, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != 6 or arr.shape[0] != expected:
        raise InputError(f"{source}: array '{key}' has shape {arr.shape}; expected ({expected}, 6) "
                         f"with components {' '.join(STRESS_COMPONENTS)}")
    bad = ~np.isfinite(arr)
    if bad.any():
        row = int(np.flatnonzero(bad.any(axis=1))[0])
        raise InputError(f"{source}: array '{key}' has a non-finite value (NaN or inf) at entry {row}; "
                         "the unit-load results must be finite")
    return arr


def check_same_mesh(reference: StressField, other: StressField) -> None:
    """All unit-load files must hold one mesh: same location, node (and cell) count, and
    coordinates within :data:`COORDINATE_TOLERANCE` of the model size."""
    a, b = reference.mesh, other.mesh
    where = f"{other.source}: mesh differs from {reference.source}"
    if other.location != reference.location:
        raise InputError(f"{where}: stress given per {other.location}, not per {reference.location}")
    if a.n_points != b.n_points:
        raise InputError(f"{where}: {b.n_points} nodes instead of {a.n_points}")
    if reference.location == "cell" and a.n_cells != b.n_cells:
        raise InputError(f"{where}: {b.n_cells} cells instead of {a.n_cells}")
    tolerance = COORDINATE_TOLERANCE * max(a.size, np.finfo(float).tiny)
    deviation = np.abs(a.points - b.points).max(initial=0.0)
    if not deviation <= tolerance:
        node = int(np.argmax(np.abs(a.points - b.points).max(axis=1)))
        raise InputError(f"{where}: node {a.ids[node]} is {deviation:.3g} m away (tolerance "
                         f"{tolerance:.3g} m, {COORDINATE_TOLERANCE:g} of the model size)")
