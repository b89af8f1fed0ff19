"""Belgian block (pave) profiles for proving-ground durability work (SuspensionLoadsMethod: Belgian road).

A pave track is a sequence of setts (blocks) laid in courses across the road, separated by
joints. Along a wheel track this is, per block:

* a joint (gap) of width ``gap`` whose bottom lies ``gap_depth`` below the nominal block top;
* a block of length ``block_length`` (optionally scattered by ``length_std``) whose top sits at
  a random height, normally distributed with standard deviation ``height_std`` about zero
  (setts settle individually), optionally crowned by a parabola of rise ``crown``.

Joints of the left and right tracks are at the same x (courses run across the road); the block
heights of the two tracks are independent. The seed is explicit: same inputs, same profile.
"""

from __future__ import annotations

import numpy as np

from roadload.errors import InputError
from roadload.road._profile import Profile


def belgian_block(
    length: float,
    dx: float,
    seed: int,
    block_length: float = 0.15,
    gap: float = 0.02,
    height_std: float = 0.008,
    gap_depth: float = 0.015,
    length_std: float = 0.0,
    crown: float = 0.0,
    two_tracks: bool = False,
) -> Profile:
    """A Belgian block profile.

    Parameters
    ----------
    length, dx : float
        Profile length and spacing in m (``round(length/dx) + 1`` samples from x = 0).
    seed : int
        Seed of numpy's ``default_rng``.
    block_length : float
        Mean block length along the track, m (default 0.15 m, a common sett size).
    gap : float
        Joint width between blocks, m.
    height_std : float
        Standard deviation of the block-top heights, m.
    gap_depth : float
        Depth of the joint bottom below the nominal block top, m (>= 0).
    length_std : float
        Standard deviation of the block lengths, m (lengths are kept >= 2 dx).
    crown : float
        Rise of a parabolic crown on each block top, m (0: flat tops).
    two_tracks : bool
        Also generate a right track (same joints, independent block heights).
    """
    for value, name in ((length, "length"), (dx, "dx"), (block_length, "block_length")):
        if not np.isfinite(value) or value <= 0:
            raise InputError(f"{name} must be a positive number of m; got {value}")
    for value, name in ((gap, "gap"), (height_std, "height_std"), (gap_depth, "gap_depth"),
                        (length_std, "length_std"), (crown, "crown")):
        if not np.isfinite(value) or value < 0:
            raise InputError(f"{name} must be a number >= 0 m; got {value}")
    if block_length < 2 * dx:
        raise InputError(f"block_length {block_length} m must span at least two samples of dx {dx} m")
    rng = np.random.default_rng(seed)
    x = dx * np.arange(int(round(length / dx)) + 1)
    starts, lengths = _block_layout(rng, x[-1], block_length, gap, length_std, dx)
    left = _track_heights(x, starts, lengths, rng.normal(0.0, height_std, starts.size), gap_depth, crown)
    right = None
    if two_tracks:
        right = _track_heights(x, starts, lengths, rng.normal(0.0, height_std, starts.size), gap_depth, crown)
    return Profile(x, left, right)


def _block_layout(rng, end: float, block_length: float, gap: float, length_std: float, dx: float):
    """Start positions and lengths of the blocks; every block is preceded by a joint."""
    count = int(np.ceil(end / (block_length + gap))) + 2
    lengths = np.full(count, block_length)
    if length_std > 0:
        lengths = np.maximum(lengths + length_std * rng.standard_normal(count), 2 * dx)
    starts = gap + np.concatenate([[0.0], np.cumsum(lengths[:-1] + gap)])
    return starts, lengths


def _track_heights(x, starts, lengths, tops, gap_depth: float, crown: float) -> np.ndarray:
    block = np.searchsorted(starts, x, side="right") - 1
    on_block = block >= 0
    block = np.clip(block, 0, None)
    u = (x - starts[block]) / lengths[block]
    on_block &= u < 1.0
    dome = crown * (1.0 - (2.0 * u - 1.0) ** 2)
    return np.where(on_block, tops[block] + dome, -gap_depth)
