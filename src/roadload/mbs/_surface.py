"""A road surface for the rolling tyres: heights on a regular grid, read inside the force kernel.

``RoadSurface(x0, dx, y0, dy, z)`` holds the heights ``z[i, j]`` (m) at ``x = x0 + i dx``,
``y = y0 + j dy`` (global ISO 8855 axes: x forward, y left, z up); between the nodes the height is
bilinear, and its slope (dz/dx, dz/dy, for the contact normal) is that of the bilinear patch. The
compiled force kernel (:func:`surface_height`) reads both at each rolling tyre's contact point at
every Newton iteration, so a vehicle whose position is a state rolls over it (no per-step
height table).

For the contact normal the kernel takes the slope as the central difference over one node
spacing either side (:func:`contact_surface`), ``(h(x + dx) - h(x - dx)) / 2 dx`` (one-sided at
the grid's edges): the bilinear patch's own slope jumps at every node line, and a point follower
whose normal jumped there would move its contact point by R0 times the jump (12 mm for a slope
change of 0.03), a jump of the force that stalls Newton on a rough road; the central difference
is continuous and equals the slope on a plane.

Off the grid: a contact point outside ``[x0, x0 + (nx - 1) dx] x [y0, y0 + (ny - 1) dy]`` has no
height. The kernel then returns NaN (the force becomes non-finite and the step stops) and writes
the tyre and the point into the surface's flag array, from which the run's error names the tyre,
the time and the contact x, y against the grid's extent: a vehicle driving off the end of a road
stops with that message, never on a silently held edge height.

Flat tables: ``info = [x0, dx, y0, dy, nx, ny, flat, off, tyre, x, y]`` (``flat`` = 1 for the
level road z = 0 of a system built without a surface; the last four are the off-grid flag, written
by the kernel) and ``z`` (nx, ny).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from roadload.errors import InputError

#: positions in the surface's info array
X0, DX, Y0, DY, NX, NY, FLAT, OFF, OFF_TYRE, OFF_X, OFF_Y = range(11)


@dataclass(frozen=True)
class RoadSurface:
    """Road heights on a regular grid, bilinear between the nodes, for :class:`RollingTyre` contact.

    Parameters
    ----------
    x0 : float
        x of the first row of nodes, m (global).
    dx : float
        Node spacing along x, m (> 0).
    y0 : float
        y of the first column of nodes, m (global).
    dy : float
        Node spacing along y, m (> 0).
    z : numpy.ndarray
        Heights ``z[i, j]`` at ``(x0 + i dx, y0 + j dy)``, m, shape ``(nx, ny)`` with nx, ny >= 2,
        all finite.

    Raises
    ------
    InputError
        A spacing not finite and positive, a grid with fewer than 2 nodes in a direction, or a
        non-finite height (its node is named).
    """

    x0: float
    dx: float
    y0: float
    dy: float
    z: np.ndarray

    def __post_init__(self) -> None:
        for key in ("x0", "dx", "y0", "dy"):
            value = getattr(self, key)
            try:
                value = float(value)
            except (TypeError, ValueError):
                raise InputError(f"RoadSurface: {key} must be a number, got {value!r}") from None
            if not np.isfinite(value):
                raise InputError(f"RoadSurface: {key} must be finite, got {value}")
            object.__setattr__(self, key, value)
        for key in ("dx", "dy"):
            if getattr(self, key) <= 0.0:
                raise InputError(f"RoadSurface: {key} must be > 0 m, got {getattr(self, key)}")
        z = np.array(self.z, dtype=float)
        if z.ndim != 2 or z.shape[0] < 2 or z.shape[1] < 2:
            raise InputError(f"RoadSurface: z must be a grid (nx, ny) with at least 2 nodes in x and in y, "
                             f"got shape {z.shape}")
        bad = np.argwhere(~np.isfinite(z))
        if bad.size:
            i, j = bad[0]
            raise InputError(f"RoadSurface: z[{i}, {j}] (x = {self.x0 + i * self.dx:.6g} m, "
                             f"y = {self.y0 + j * self.dy:.6g} m) is {z[i, j]}; heights must be finite")
        z.flags.writeable = False
        object.__setattr__(self, "z", z)

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) of the grid, m."""
        nx, ny = self.z.shape
        return self.x0, self.x0 + (nx - 1) * self.dx, self.y0, self.y0 + (ny - 1) * self.dy

    def height(self, x, y) -> np.ndarray:
        """Bilinear height at global ``(x, y)`` (m), as the force kernel reads it.

        Parameters
        ----------
        x : float or array_like of float
            Global x, m.
        y : float or array_like of float
            Global y, m.

        Returns
        -------
        numpy.ndarray
            Heights, m, the broadcast shape of ``x`` and ``y``.

        Raises
        ------
        InputError
            A point outside the grid (the first one is named, with the grid's extent).
        """
        xb, yb = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        info, grid = self.tables()
        out = np.empty(xb.shape)
        for k, (xi, yi) in enumerate(zip(xb.ravel(), yb.ravel(), strict=True)):
            h = surface_height(info, grid, xi, yi)[0]
            if not np.isfinite(h):
                lo_x, hi_x, lo_y, hi_y = self.extent
                raise InputError(f"RoadSurface: point (x = {xi:.6g} m, y = {yi:.6g} m) is off the grid "
                                 f"x {lo_x:.6g}..{hi_x:.6g} m, y {lo_y:.6g}..{hi_y:.6g} m")
            out.reshape(-1)[k] = h
        return out

    def tables(self) -> tuple[np.ndarray, np.ndarray]:
        """The flat tables of the force kernel: ``info`` (11,) and the heights (nx, ny).

        Returns
        -------
        info : numpy.ndarray
            ``[x0, dx, y0, dy, nx, ny, flat = 0, off-grid flag = 0, tyre, x, y]``.
        z : numpy.ndarray
            The heights, m, a contiguous copy.
        """
        nx, ny = self.z.shape
        info = np.array([self.x0, self.dx, self.y0, self.dy, nx, ny, 0.0, 0.0, -1.0, 0.0, 0.0])
        return info, np.ascontiguousarray(self.z, dtype=float).copy()


def flat_tables() -> tuple[np.ndarray, np.ndarray]:
    """The tables of the level road z = 0 everywhere (a system built without a surface)."""
    info = np.array([0.0, 1.0, 0.0, 1.0, 2.0, 2.0, 1.0, 0.0, -1.0, 0.0, 0.0])
    return info, np.zeros((2, 2))


@njit(cache=True)
def surface_height(info, z, x, y):
    """(height, dz/dx, dz/dy) at global (x, y); NaN height off the grid (the flag is not written here).

    Bilinear on the cell holding the point; a point on the last node line belongs to the last cell."""
    if info[FLAT] != 0.0:
        return 0.0, 0.0, 0.0
    nx, ny = int(info[NX]), int(info[NY])
    u = (x - info[X0]) / info[DX]
    w = (y - info[Y0]) / info[DY]
    if not (u >= 0.0 and u <= nx - 1 and w >= 0.0 and w <= ny - 1):  # also false for NaN
        return np.nan, 0.0, 0.0
    i = min(int(u), nx - 2)
    j = min(int(w), ny - 2)
    fu, fw = u - i, w - j
    z00, z10, z01, z11 = z[i, j], z[i + 1, j], z[i, j + 1], z[i + 1, j + 1]
    h = (z00 * (1.0 - fu) + z10 * fu) * (1.0 - fw) + (z01 * (1.0 - fu) + z11 * fu) * fw
    sx = ((z10 - z00) * (1.0 - fw) + (z11 - z01) * fw) / info[DX]
    sy = ((z01 - z00) * (1.0 - fu) + (z11 - z10) * fu) / info[DY]
    return h, sx, sy


@njit(cache=True)
def contact_surface(info, z, x, y):
    """(height, s_x, s_y) at global (x, y) for a tyre contact: the bilinear height and the slope as
    central differences over one node spacing (sample points clamped to the grid); NaN height off
    the grid."""
    h, sx, sy = surface_height(info, z, x, y)
    if info[FLAT] != 0.0 or not np.isfinite(h):
        return h, sx, sy
    lo_x, hi_x = info[X0], info[X0] + (info[NX] - 1.0) * info[DX]
    lo_y, hi_y = info[Y0], info[Y0] + (info[NY] - 1.0) * info[DY]
    xa, xb = max(lo_x, x - info[DX]), min(hi_x, x + info[DX])
    ya, yb = max(lo_y, y - info[DY]), min(hi_y, y + info[DY])
    sx = (surface_height(info, z, xb, y)[0] - surface_height(info, z, xa, y)[0]) / (xb - xa)
    sy = (surface_height(info, z, x, yb)[0] - surface_height(info, z, x, ya)[0]) / (yb - ya)
    return h, sx, sy
