"""Road surfaces for the full car: the road package's profiles laid out as a height grid.

The multibody engine reads a road as heights ``z[i, j]`` (m) on a uniform global grid, ``x = x0 + i dx``,
``y = y0 + j dy``, bilinear between the nodes (:class:`roadload.mbs.RoadSurface`), so a car whose position
is a state can roll over it. This module turns what :mod:`roadload.road` generates into that grid:

* a two-track profile (ISO 8608 with the isotropic coherence between the tracks at the car's track
  width, Belgian block with its courses across the road, discrete events per track) becomes a grid
  whose lateral nodes lie **on** the two wheel paths ``y = +-B/2`` (left +y, ISO 8855), with one more
  node outside each path holding that path's heights: at a wheel path the grid gives the profile exactly,
  between the paths it is the straight line from one to the other (the cross-slope a tyre of a wider
  or narrower track, or a rolling car's contact point, sees);
* an OpenCRG file is sampled on the grid by OpenCRG itself (:func:`roadload.road._io.read_crg_grid`).

Before the profile's first sample lies a level lead-in at z = 0 (where the car stands at the start, its
rear axle a wheelbase behind the front; the car's statics are those of the level road), blended into
each track's first height over its last metre by a half cosine, so the road is continuous in height and
slope.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from roadload.errors import InputError
from roadload.road import Profile

#: length of the lead-in's blend from the level z = 0 into the profile's first heights, m
BLEND = 1.0
#: road event kinds :func:`event_surface` lays on a track, with the road function that makes each
EVENT_KINDS = ("bump", "hump", "pothole", "kerb", "cleat")


@dataclass(frozen=True, eq=False)
class RoadGrid:
    """Road heights on a uniform global grid, bilinear between the nodes.

    Attributes
    ----------
    x0 : float
        Global x of the first row of nodes, m.
    dx : float
        Node spacing along x, m (> 0).
    y0 : float
        Global y of the first column of nodes, m.
    dy : float
        Node spacing along y, m (> 0).
    z : numpy.ndarray
        Heights at the nodes, m, shape ``(nx, ny)``: ``z[i, j]`` at ``(x0 + i dx, y0 + j dy)``.
    """

    x0: float
    dx: float
    y0: float
    dy: float
    z: np.ndarray

    def __post_init__(self) -> None:
        z = np.array(self.z, dtype=float, copy=True)
        if z.ndim != 2 or z.shape[0] < 2 or z.shape[1] < 2:
            raise InputError(f"a road grid needs heights z of shape (nx >= 2, ny >= 2); got {z.shape}")
        for value, name in ((self.dx, "dx"), (self.dy, "dy")):
            if not (np.isfinite(value) and value > 0):
                raise InputError(f"road grid spacing {name} must be a positive number of m; got {value}")
        for value, name in ((self.x0, "x0"), (self.y0, "y0")):
            if not np.isfinite(value):
                raise InputError(f"road grid origin {name} must be a finite number of m; got {value}")
        bad = np.argwhere(~np.isfinite(z))
        if bad.size:
            i, j = bad[0]
            raise InputError(f"road grid height at node ({i}, {j}) is not finite ({z[i, j]})")
        z.setflags(write=False)
        object.__setattr__(self, "z", z)
        object.__setattr__(self, "x0", float(self.x0))
        object.__setattr__(self, "y0", float(self.y0))
        object.__setattr__(self, "dx", float(self.dx))
        object.__setattr__(self, "dy", float(self.dy))

    @property
    def x_end(self) -> float:
        """Global x of the last row of nodes, m."""
        return self.x0 + (self.z.shape[0] - 1) * self.dx

    @property
    def y_end(self) -> float:
        """Global y of the last column of nodes, m."""
        return self.y0 + (self.z.shape[1] - 1) * self.dy

    def arrays(self) -> tuple[float, float, float, float, np.ndarray]:
        """``(x0, dx, y0, dy, z)``: the arguments of :class:`roadload.mbs.RoadSurface`."""
        return self.x0, self.dx, self.y0, self.dy, self.z

    def height(self, x, y) -> np.ndarray:
        """Bilinear height (m) at global points, the grid's edge values held beyond it.

        Parameters
        ----------
        x : float or array_like of float
            Global x, m.
        y : float or array_like of float
            Global y, m (broadcast against ``x``).

        Returns
        -------
        numpy.ndarray
            Heights, m, of the broadcast shape of ``x`` and ``y``.
        """
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        nx, ny = self.z.shape
        u = np.clip((x - self.x0) / self.dx, 0.0, nx - 1.0)
        w = np.clip((y - self.y0) / self.dy, 0.0, ny - 1.0)
        i = np.minimum(u.astype(np.int64), nx - 2)
        j = np.minimum(w.astype(np.int64), ny - 2)
        fu, fw = u - i, w - j
        z = self.z
        return ((1 - fu) * (1 - fw) * z[i, j] + fu * (1 - fw) * z[i + 1, j]
                + (1 - fu) * fw * z[i, j + 1] + fu * fw * z[i + 1, j + 1])

    def along(self, y: float) -> Profile:
        """The heights along the line of constant ``y`` (m), at the grid's x nodes, as a profile.

        Parameters
        ----------
        y : float
            Global y of the line, m (a wheel path: ``+B/2`` left, ``-B/2`` right).

        Returns
        -------
        Profile
            One track, x the global x of the nodes, m.
        """
        ny = self.z.shape[1]
        w = min(max((float(y) - self.y0) / self.dy, 0.0), ny - 1.0)
        j = min(int(np.floor(w + 1e-9)), ny - 2)
        fw = w - j
        fw = 0.0 if abs(fw) < 1e-9 else 1.0 if abs(fw - 1.0) < 1e-9 else fw  # on a node: its heights exactly
        if fw in (0.0, 1.0):
            z = self.z[:, j + int(fw)]
        else:
            z = (1 - fw) * self.z[:, j] + fw * self.z[:, j + 1]
        return Profile(self.x0 + self.dx * np.arange(self.z.shape[0]), z)

    def surface(self):
        """The engine's road: :class:`roadload.mbs.RoadSurface` of these arrays."""
        from roadload import mbs

        return mbs.RoadSurface(*self.arrays())


def profile_surface(profile: Profile, track_width: float, *, x0: float = 0.0, lead_in: float = 0.0,
                    envelope: float | None = None) -> RoadGrid:
    """A two-track profile as a road grid whose nodes lie on the wheel paths ``y = +-track_width / 2``.

    Parameters
    ----------
    profile : Profile
        The road; a one-track profile is the same on both paths.
    track_width : float
        Lateral distance between the wheel paths, m (> 0); left track at ``+B/2``.
    x0 : float
        Global x of the profile's first sample, m.
    lead_in : float
        Length of level road (z = 0) before ``x0``, m (>= 0), its last metre blended into the profile's
        first heights: where the car stands at the start (its rear axle a wheelbase behind the front).
    envelope : float, optional
        Contact-patch length, m: the profile is first enveloped by :func:`roadload.road.envelope` (the mean
        height over the patch), so that a point follower rides over a joint or a vertical face as a tyre
        bridges it instead of meeting a step; None: the profile as it is.

    Returns
    -------
    RoadGrid
        Four lateral nodes at ``y = -1.5 B, -0.5 B, 0.5 B, 1.5 B``; rows at the profile's spacing.
    """
    if envelope is not None:
        from roadload import road

        profile = road.envelope(profile, envelope)
    if not (np.isfinite(track_width) and track_width > 0):
        raise InputError(f"track_width must be a positive number of m; got {track_width}")
    if not (np.isfinite(lead_in) and lead_in >= 0):
        raise InputError(f"lead_in must be a number >= 0 m; got {lead_in}")
    dx = profile.dx
    left = np.asarray(profile.z_left, dtype=float)
    right = left if profile.z_right is None else np.asarray(profile.z_right, dtype=float)
    before = int(np.ceil(lead_in / dx - 1e-9))
    # level at z = 0 (where the car's statics stand it), blended into each track's first height by a
    # half cosine over the lead-in's last metre: continuous in height and slope at both ends
    u = np.clip((np.arange(before) - (before - BLEND / dx)) / (BLEND / dx), 0.0, 1.0)
    blend = 0.5 * (1.0 - np.cos(np.pi * u))
    left = np.concatenate([blend * left[0], left])
    right = np.concatenate([blend * right[0], right])
    z = np.column_stack([right, right, left, left])
    return RoadGrid(x0 - before * dx, dx, -1.5 * track_width, track_width, z)


def iso8608_surface(road_class: str, length: float, dx: float, seed: int, track_width: float, *,
                    waviness: float = 2.0, x0: float = 0.0, lead_in: float = 0.0,
                    envelope: float | None = None) -> RoadGrid:
    """An ISO 8608 random road on two tracks, coherent as an isotropic surface at the car's track width.

    The right track is ``Z_R = gamma Z_L + sqrt(1 - gamma^2) Z_I`` with gamma the isotropic coherence of
    :func:`roadload.road.isotropic_coherence` (Dodds and Robson 1973) at ``track_width``
    (:func:`roadload.road.iso8608`, Rehnberg2008 sec. 4.5).

    Parameters
    ----------
    road_class : str
        ISO 8608 class, ``'A'`` to ``'H'``.
    length : float
        Profile length, m.
    dx : float
        Sample spacing, m.
    seed : int
        Seed of the random phases.
    track_width : float
        Lateral distance between the wheel paths, m.
    waviness : float
        Exponent w of the PSD line (ISO 8608: 2).
    x0 : float
        Global x of the profile's first sample, m.
    lead_in : float
        Level length before ``x0``, m.
    envelope : float, optional
        Contact-patch length of the enveloping (:func:`profile_surface`), m; None: none.

    Returns
    -------
    RoadGrid
        The road (see :func:`profile_surface`).
    """
    from roadload import road

    profile = road.iso8608(road_class, length=length, dx=dx, seed=seed, waviness=waviness,
                           track_width=track_width)
    return profile_surface(profile, track_width, x0=x0, lead_in=lead_in, envelope=envelope)


def belgian_block_surface(length: float, dx: float, seed: int, track_width: float, *, x0: float = 0.0,
                          lead_in: float = 0.0, envelope: float | None = None, **blocks) -> RoadGrid:
    """A Belgian block (pave) track on both wheel paths: the courses across the road (joints at the same x
    on both paths), each path's setts at their own random heights (:func:`roadload.road.belgian_block`).

    Parameters
    ----------
    length : float
        Length of the pave, m.
    dx : float
        Sample spacing, m.
    seed : int
        Seed of the block heights.
    track_width : float
        Lateral distance between the wheel paths, m.
    x0 : float
        Global x of the pave's first sample, m.
    lead_in : float
        Level length before ``x0``, m.
    envelope : float, optional
        Contact-patch length of the enveloping (:func:`profile_surface`), m; None: none.
    **blocks
        ``block_length``, ``gap``, ``height_std``, ``gap_depth``, ``length_std``, ``crown`` (m) as
        :func:`roadload.road.belgian_block` takes them.

    Returns
    -------
    RoadGrid
        The road (see :func:`profile_surface`).
    """
    from roadload import road

    profile = road.belgian_block(length, dx, seed, two_tracks=True, **blocks)
    return profile_surface(profile, track_width, x0=x0, lead_in=lead_in, envelope=envelope)


@dataclass(frozen=True)
class RoadEvent:
    """One discrete event on a track of a level road.

    Attributes
    ----------
    kind : str
        ``'bump'`` (half sine), ``'hump'`` (circular speed hump), ``'pothole'`` (rectangular, or
        ``shape='rounded'``), ``'kerb'`` (a step up, ramped over ``length``; a kerb strike) or ``'cleat'``.
    start : float
        Distance from the road's start where the event begins, m.
    length : float
        Its length along the road, m (a kerb: the ramp; 0 a vertical face).
    height : float
        Its height, m (a pothole: its depth, > 0).
    track : str
        ``'left'``, ``'right'`` or ``'both'``.
    shape : str or None
        The road function's shape, where it takes one (pothole, hump, cleat).
    """

    kind: str
    start: float
    length: float
    height: float
    track: str = "both"
    shape: str | None = None

    def __post_init__(self) -> None:
        if self.kind not in EVENT_KINDS:
            raise InputError(f"unknown road event '{self.kind}'; accepted: {', '.join(EVENT_KINDS)}")
        if self.track not in ("left", "right", "both"):
            raise InputError(f"road event track must be 'left', 'right' or 'both'; got {self.track!r}")

    def heights(self, x: np.ndarray) -> np.ndarray:
        """The heights (m) the event adds at the positions ``x`` (m) of its track.

        Parameters
        ----------
        x : numpy.ndarray
            Distances along the road, m.
        """
        from roadload import road

        shaped = {} if self.shape is None else {"shape": self.shape}
        if self.kind == "bump":
            return road.half_sine(x, self.start, self.length, self.height)
        if self.kind == "hump":
            return road.speed_hump(x, self.start, self.length, self.height, **shaped)
        if self.kind == "pothole":
            return road.pothole(x, self.start, self.length, self.height, **shaped)
        if self.kind == "cleat":
            return road.cleat(x, self.start, self.length, self.height, **shaped)
        return road.step(x, self.start, self.height, ramp=self.length)


def event_surface(length: float, dx: float, events, track_width: float, *, x0: float = 0.0,
                  lead_in: float = 0.0, envelope: float | None = None) -> RoadGrid:
    """A level road with discrete events (:mod:`roadload.road` bumps, humps, potholes, kerbs, cleats) laid
    on its tracks.

    Parameters
    ----------
    length : float
        Road length, m.
    dx : float
        Sample spacing, m.
    events : iterable of RoadEvent
        The events; heights of events on the same track add.
    track_width : float
        Lateral distance between the wheel paths, m.
    x0 : float
        Global x of the road's first sample, m.
    lead_in : float
        Level length before ``x0``, m.
    envelope : float, optional
        Contact-patch length of the enveloping (:func:`profile_surface`), m; None: none.

    Returns
    -------
    RoadGrid
        The road (see :func:`profile_surface`).
    """
    from roadload import road

    profile = road.flat(length, dx, two_tracks=True)
    for event in events:
        dz = event.heights(profile.x)
        profile = profile.add(dz, track=event.track)
    return profile_surface(profile, track_width, x0=x0, lead_in=lead_in, envelope=envelope)


def crg_surface(path, *, x_range: tuple[float, float] | None = None, y_range: tuple[float, float] | None = None,
                dx: float | None = None, dy: float | None = None) -> RoadGrid:
    """An OpenCRG road sampled by OpenCRG on a uniform x-y grid (the ``[crg]`` extra, pycrg).

    Parameters
    ----------
    path : str or Path
        The OpenCRG file.
    x_range : (float, float), optional
        Global x covered, m; default the box of the file's road.
    y_range : (float, float), optional
        Global y covered, m; default the box of the file's road.
    dx : float, optional
        Spacing along x, m; default the file's u increment.
    dy : float, optional
        Spacing along y, m; default the file's v increment.

    Returns
    -------
    RoadGrid
        The sampled heights (the file's x-y frame is the global one).
    """
    from roadload.road._io import read_crg_grid

    return RoadGrid(*read_crg_grid(path, x_range=x_range, y_range=y_range, dx=dx, dy=dy))
