"""The road profile container: heights along a longitudinal coordinate at uniform spacing.

A :class:`Profile` holds one track (``z_left``) or two (``z_left`` and ``z_right``; left is +y
per ISO 8855) sampled at the same positions ``x``. Everything is SI: x and z in m. The
container is immutable; every operation returns a new profile.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from roadload._validation import positive
from roadload.errors import InputError

_SPACING_RTOL = 1e-3  # accepted jitter of each interval relative to the median spacing


@dataclass(frozen=True, eq=False)
class Profile:
    """A longitudinal road profile at uniform spacing.

    Parameters
    ----------
    x : array_like, shape (n,)
        Longitudinal position in m, strictly increasing and uniformly spaced (each interval
        within 1e-3 of the median interval).
    z_left : array_like, shape (n,)
        Height of the left (or only) track in m, positive up.
    z_right : array_like, shape (n,), optional
        Height of the right track in m; ``None`` for a single-track profile.
    """

    x: np.ndarray
    z_left: np.ndarray
    z_right: np.ndarray | None = None

    def __post_init__(self) -> None:
        x = _as_vector(self.x, "x")
        if x.size < 2:
            raise InputError(f"a profile needs at least two samples; got {x.size}")
        _check_finite(x, "x")
        _check_uniform(x)
        z_left = _as_vector(self.z_left, "z_left")
        tracks = {"z_left": z_left}
        if self.z_right is not None:
            tracks["z_right"] = _as_vector(self.z_right, "z_right")
        for name, z in tracks.items():
            if z.size != x.size:
                raise InputError(f"profile track '{name}' has {z.size} samples but x has {x.size}")
            _check_finite(z, name)
        for array in (x, *tracks.values()):
            array.setflags(write=False)
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "z_left", z_left)
        object.__setattr__(self, "z_right", tracks.get("z_right"))

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_heights(cls, z_left, dx: float, x0: float = 0.0, z_right=None) -> Profile:
        """A profile from heights (m) at spacing ``dx`` (m) starting at ``x0`` (m).

        Parameters
        ----------
        z_left : array_like of float
            Heights of the left (or only) track, m, shape ``(n,)``.
        dx : float
            Sample spacing, m (> 0).
        x0 : float
            Position of the first sample, m.
        z_right : array_like of float, optional
            Heights of the right track, m, shape ``(n,)``; default one track.
        """
        positive(dx, "dx", "m")
        n = np.asarray(z_left).shape[0]
        return cls(x0 + dx * np.arange(n), z_left, z_right)

    # ------------------------------------------------------------------ shape
    @property
    def n_samples(self) -> int:
        return self.x.size

    @property
    def dx(self) -> float:
        """Sample spacing in m (from the end points, exact for a uniform grid)."""
        return float((self.x[-1] - self.x[0]) / (self.x.size - 1))

    @property
    def length(self) -> float:
        """Distance covered from the first to the last sample, in m."""
        return float(self.x[-1] - self.x[0])

    @property
    def z(self) -> np.ndarray:
        """Heights of the left (or only) track in m: ``road.Profile(x, z)`` reads as one track."""
        return self.z_left

    @property
    def two_tracks(self) -> bool:
        return self.z_right is not None

    @property
    def track_names(self) -> tuple[str, ...]:
        return ("left", "right") if self.two_tracks else ("left",)

    def track(self, name: str) -> np.ndarray:
        """Heights of track ``'left'`` or ``'right'`` in m.

        Parameters
        ----------
        name : {'left', 'right'}
            The track.
        """
        if name == "left":
            return self.z_left
        if name == "right":
            if self.z_right is None:
                raise InputError("the profile has one track only ('left'); no 'right' track")
            return self.z_right
        raise InputError(f"unknown track '{name}'; a profile has tracks 'left' and (if two) 'right'")

    def __len__(self) -> int:
        return self.n_samples

    def __repr__(self) -> str:
        tracks = "two tracks" if self.two_tracks else "one track"
        return (f"Profile({self.n_samples} samples, dx={self.dx:g} m, "
                f"x {self.x[0]:g}..{self.x[-1]:g} m, {tracks})")

    # ------------------------------------------------------------------ operations
    def with_heights(self, z_left, z_right=None) -> Profile:
        """The same positions with other heights (m).

        Parameters
        ----------
        z_left : array_like of float
            Heights of the left (or only) track, m, shape ``(n,)``.
        z_right : array_like of float, optional
            Heights of the right track, m, shape ``(n,)``; default one track.
        """
        return Profile(self.x, z_left, z_right)

    def add(self, dz, track: str = "both") -> Profile:
        """Heights ``dz`` (m, shape (n,)) added to one track (``'left'``/``'right'``) or to all.

        Parameters
        ----------
        dz : array_like of float
            Heights to add, m, shape ``(n,)`` (one per sample of the profile).
        track : {'both', 'left', 'right'}
            The track to add them to; ``'both'`` adds to every track there is.
        """
        dz = _as_vector(dz, "dz")
        if dz.size != self.n_samples:
            raise InputError(f"added heights have {dz.size} samples but the profile has {self.n_samples}")
        if track not in ("both", "left", "right"):
            raise InputError(f"track must be 'both', 'left' or 'right'; got {track!r}")
        if track == "right":
            self.track("right")
        left = self.z_left + dz if track in ("both", "left") else self.z_left
        right = self.z_right
        if right is not None and track in ("both", "right"):
            right = right + dz
        return Profile(self.x, left, right)

    def slice(self, start: float | None = None, stop: float | None = None) -> Profile:
        """Samples with ``start <= x <= stop`` (m).

        Parameters
        ----------
        start : float, optional
            First position kept, m; default the start of the profile.
        stop : float, optional
            Last position kept, m; default the end of the profile.
        """
        tol = 1e-9 * self.dx
        lo = 0 if start is None else int(np.searchsorted(self.x, start - tol, side="left"))
        hi = self.n_samples if stop is None else int(np.searchsorted(self.x, stop + tol, side="right"))
        if hi - lo < 2:
            raise InputError(f"window [{start}, {stop}] m holds fewer than two samples of the profile, "
                             f"which covers [{self.x[0]:g}, {self.x[-1]:g}] m")
        right = None if self.z_right is None else self.z_right[lo:hi]
        return Profile(self.x[lo:hi], self.z_left[lo:hi], right)


def resample(x, z_left, dx: float | None = None, z_right=None, where: str = "profile") -> Profile:
    """Linear interpolation of irregularly spaced heights onto a uniform grid.

    Only done when asked (readers call it with ``resample=True``). ``dx`` defaults to the median
    spacing. ``x`` must increase strictly.

    Parameters
    ----------
    x : array_like of float
        Positions along the road, m, shape ``(n,)``, strictly increasing.
    z_left : array_like of float
        Heights of the left (or only) track at ``x``, m, shape ``(n,)``.
    dx : float, optional
        Spacing of the uniform grid, m; default the median spacing of ``x``. The grid starts at ``x[0]``.
    z_right : array_like of float, optional
        Heights of the right track at ``x``, m, shape ``(n,)``; default one track.
    where : str
        What the heights are (file name), used to begin an error message.
    """
    x = _as_vector(x, "x")
    _check_finite(x, "x", where)
    steps = np.diff(x)
    back = np.flatnonzero(steps <= 0)
    if back.size:
        i = back[0] + 1
        raise InputError(f"{where}: x does not increase at sample {i} "
                         f"(x={x[i]:.9g} m after {x[i - 1]:.9g} m)")
    dx = float(np.median(steps)) if dx is None else float(dx)
    positive(dx, "dx", "m")
    n = int(np.floor((x[-1] - x[0]) / dx * (1 + 1e-12))) + 1
    grid = x[0] + dx * np.arange(n)
    left = np.interp(grid, x, _as_vector(z_left, "z_left"))
    right = None if z_right is None else np.interp(grid, x, _as_vector(z_right, "z_right"))
    return Profile(grid, left, right)


def _as_vector(values, name: str) -> np.ndarray:
    array = np.array(values, dtype=float, copy=True)
    if array.ndim != 1:
        raise InputError(f"profile '{name}' must be one-dimensional; got shape {array.shape}")
    return array


def _check_finite(values: np.ndarray, name: str, where: str = "profile") -> None:
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        raise InputError(f"{where}: '{name}' is not a finite number at sample {bad[0]} ({values[bad[0]]}); "
                         "repair or cut the record first")


def _check_uniform(x: np.ndarray, where: str = "profile") -> None:
    steps = np.diff(x)
    back = np.flatnonzero(steps <= 0)
    if back.size:
        i = back[0] + 1
        raise InputError(f"{where}: x does not increase strictly at sample {i} "
                         f"(x={x[i]:.9g} m after {x[i - 1]:.9g} m)")
    dx = float(np.median(steps))
    off = np.flatnonzero(np.abs(steps - dx) > _SPACING_RTOL * dx)
    if off.size:
        i = off[0] + 1
        raise InputError(f"{where}: irregular spacing at sample {i} (interval {steps[off[0]]:.9g} m, "
                         f"expected {dx:.9g} m); resample it (resample=True)")
