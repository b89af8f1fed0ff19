"""Discrete road events: bumps, speed humps, potholes, cleats and steps (Kaka: obstacles).

Each function returns the height (m) the event adds at the positions ``x`` (m), zero outside
it, so events compose by addition on any profile grid::

    prof = road.flat(60.0, dx=0.01)
    prof = prof.add(road.half_sine(prof.x, start=20.0, length=0.5, height=0.05))

Cleats, steps and rectangular potholes are discontinuous: a point follower sees the jump as it
is; pass the profile through :func:`roadload.road.envelope` to let a tyre ride over it.
"""

from __future__ import annotations

import numpy as np

from roadload._validation import positive
from roadload.errors import InputError
from roadload.road._profile import Profile


def flat(length: float, dx: float, x0: float = 0.0, two_tracks: bool = False) -> Profile:
    """A level profile of ``length`` m at spacing ``dx`` m (``round(length/dx) + 1`` samples).

    Parameters
    ----------
    length : float
        Length of the profile, m (> 0).
    dx : float
        Sample spacing, m (> 0).
    x0 : float
        Position of the first sample, m.
    two_tracks : bool
        Give the profile a right track too (also level); default one track.
    """
    positive(length, "length", "m")
    positive(dx, "dx", "m")
    n = int(round(length / dx)) + 1
    zeros = np.zeros(n)
    return Profile.from_heights(zeros, dx, x0, zeros if two_tracks else None)


def half_sine(x, start: float, length: float, height: float) -> np.ndarray:
    """Half-sine bump: h sin(pi (x - start) / length) on [start, start + length].

    Parameters
    ----------
    x : array_like of float
        Positions at which to evaluate, m, shape ``(n,)``.
    start : float
        Position where the bump begins, m.
    length : float
        Length of the bump along the road, m (> 0).
    height : float
        Crest height ``h``, m (negative: a dip).
    """
    x = _positions(x)
    positive(length, "length", "m")
    u = (x - start) / length
    return np.where((u >= 0) & (u <= 1), height * np.sin(np.pi * np.clip(u, 0, 1)), 0.0)


def trapezoid(x, start: float, ramp_up: float, top: float, ramp_down: float, height: float) -> np.ndarray:
    """Trapezoidal bump: linear ramp up over ``ramp_up`` m, plateau ``top`` m, ramp down ``ramp_down`` m.

    Parameters
    ----------
    x : array_like of float
        Positions at which to evaluate, m, shape ``(n,)``.
    start : float
        Position where the ramp up begins, m.
    ramp_up : float
        Length of the rising ramp, m (> 0).
    top : float
        Length of the plateau, m (>= 0).
    ramp_down : float
        Length of the falling ramp, m (> 0).
    height : float
        Height of the plateau, m.
    """
    x = _positions(x)
    for value, name in ((ramp_up, "ramp_up"), (ramp_down, "ramp_down")):
        positive(value, name, "m")
    if top < 0:
        raise InputError(f"top (plateau length) must be >= 0 m; got {top}")
    knots_x = [start, start + ramp_up, start + ramp_up + top, start + ramp_up + top + ramp_down]
    return np.interp(x, knots_x, [0.0, height, height, 0.0], left=0.0, right=0.0)


def speed_hump(x, start: float, length: float, height: float, shape: str = "circular",
               plateau: float = 0.0) -> np.ndarray:
    """Road hump of chord ``length`` m and rise ``height`` m.

    ``shape='circular'``: a circular arc through the ends and the crest, radius
    R = (length^2 / 4 + height^2) / (2 height) (the round-top hump of UK practice).
    ``shape='flat_top'``: ramps of (length - plateau) / 2 each either side of a plateau.
    ``shape='sinusoidal'``: h (1 - cos(2 pi (x - start) / length)) / 2.

    Parameters
    ----------
    x : array_like of float
        Positions at which to evaluate, m, shape ``(n,)``.
    start : float
        Position where the hump begins, m.
    length : float
        Chord (length along the road), m (> 0).
    height : float
        Rise at the crest, m (> 0).
    shape : {'circular', 'flat_top', 'sinusoidal'}
        Profile of the hump (above).
    plateau : float
        Length of the plateau for ``shape='flat_top'``, m, ``0 <= plateau < length``; ignored otherwise.
    """
    x = _positions(x)
    positive(length, "length", "m")
    positive(height, "height", "m")
    if shape == "circular":
        radius = (length**2 / 4.0 + height**2) / (2.0 * height)
        centre = start + length / 2.0
        inside = np.abs(x - centre) <= length / 2.0
        arc = np.sqrt(np.maximum(radius**2 - (x - centre) ** 2, 0.0)) - (radius - height)
        return np.where(inside, np.maximum(arc, 0.0), 0.0)
    if shape == "flat_top":
        if not 0 <= plateau < length:
            raise InputError(f"plateau must be in [0, length={length}) m; got {plateau}")
        ramp = (length - plateau) / 2.0
        return trapezoid(x, start, ramp, plateau, ramp, height)
    if shape == "sinusoidal":
        u = (x - start) / length
        return np.where((u >= 0) & (u <= 1), height * 0.5 * (1.0 - np.cos(2.0 * np.pi * u)), 0.0)
    raise InputError(f"unknown hump shape {shape!r}; use 'circular', 'flat_top' or 'sinusoidal'")


def pothole(x, start: float, length: float, depth: float, shape: str = "rectangular") -> np.ndarray:
    """Pothole of ``length`` m and ``depth`` m (> 0, heights go down).

    ``shape='rectangular'``: vertical walls; ``'rounded'``: -depth sin(pi (x - start) / length).

    Parameters
    ----------
    x : array_like of float
        Positions at which to evaluate, m, shape ``(n,)``.
    start : float
        Position where the pothole begins, m.
    length : float
        Length along the road, m (> 0).
    depth : float
        Depth, m (> 0); the returned heights are ``-depth`` at the bottom.
    shape : {'rectangular', 'rounded'}
        Vertical walls or a half-sine bowl.
    """
    x = _positions(x)
    positive(length, "length", "m")
    positive(depth, "depth", "m")
    if shape == "rectangular":
        return np.where((x >= start) & (x < start + length), -depth, 0.0)
    if shape == "rounded":
        return -half_sine(x, start, length, depth)
    raise InputError(f"unknown pothole shape {shape!r}; use 'rectangular' or 'rounded'")


def cleat(x, start: float, width: float, height: float, shape: str = "rectangular") -> np.ndarray:
    """Cleat (the bar of a tyre-test drum or a proving-ground cleat track) of ``width`` m.

    ``shape='rectangular'`` (vertical faces), ``'triangular'`` (apex at mid-width) or
    ``'half_round'`` (a round bar of radius ``width/2`` protruding ``height``).

    Parameters
    ----------
    x : array_like of float
        Positions at which to evaluate, m, shape ``(n,)``.
    start : float
        Position of the cleat's leading edge, m.
    width : float
        Length of the cleat along the road, m (> 0).
    height : float
        Height of the cleat, m (> 0).
    shape : {'rectangular', 'triangular', 'half_round'}
        Cross-section of the cleat (above).
    """
    x = _positions(x)
    positive(width, "width", "m")
    positive(height, "height", "m")
    if shape == "rectangular":
        return np.where((x >= start) & (x < start + width), height, 0.0)
    if shape == "triangular":
        return trapezoid(x, start, width / 2.0, 0.0, width / 2.0, height)
    if shape == "half_round":
        return speed_hump(x, start, width, height, "circular")
    raise InputError(f"unknown cleat shape {shape!r}; use 'rectangular', 'triangular' or 'half_round'")


def step(x, position: float, height: float, ramp: float = 0.0) -> np.ndarray:
    """Step of ``height`` m (negative: step down) at ``position`` m, optionally ramped over ``ramp`` m.

    Parameters
    ----------
    x : array_like of float
        Positions at which to evaluate, m, shape ``(n,)``.
    position : float
        Position where the step (or its ramp) begins, m.
    height : float
        Height of the step, m (negative: step down).
    ramp : float
        Length over which the height rises linearly, m (>= 0); 0 is a vertical step.
    """
    x = _positions(x)
    if ramp < 0:
        raise InputError(f"ramp must be >= 0 m; got {ramp}")
    if ramp == 0:
        return np.where(x >= position, height, 0.0)
    return height * np.clip((x - position) / ramp, 0.0, 1.0)


def _positions(x) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    if x.ndim != 1:
        raise InputError(f"positions x must be one-dimensional; got shape {x.shape}")
    return x
