"""Load histories block by block: :func:`roadload.suspension.simulate` for records longer than memory.

The drive arrives as blocks of wheel-centre displacement (``(start, data)``, m, at the drive's
rate); each block is faded in (the same weight of absolute time as ``fade_in``), turned into
driver values, rates and accelerations by the quintic interpolating spline over the block plus
:data:`DRIVE_MARGIN` samples either side (the spline through the whole record differs there by
less than 1e-16 relative: the influence of a sample on a quintic interpolating spline falls by
0.43 a sample, 0.43**64 < 1e-23), and integrated by one :class:`roadload.mbs.TimeLoop` carried
from block to block. The result equals the one-block simulation to round-off. The integration
step is the drive's sample interval (a different ``rate`` needs the whole drive: use
:func:`roadload.suspension.simulate`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator

import numpy as np
from scipy.interpolate import make_interp_spline

from roadload.errors import InputError
from roadload.mbs import TimeLoop
from roadload.signals._stream import overlap_blocks
from roadload.suspension._drive import WHEEL_CHANNELS
from roadload.suspension._model_file import Suspension
from roadload.suspension._simulate import DRIVER_OF, REPORTED_AS, corner_system

#: samples of the drive each side of a block for its local quintic spline
DRIVE_MARGIN = 64
LOAD_NAMES = ("fx", "fy", "fz", "mx", "my", "mz", "magnitude")
LOAD_UNITS = ("N", "N", "N", "N m", "N m", "N m", "N")


def _drive_spline(rate: float, t0: float, fade: float) -> Callable:
    def func(seg_lo, segment, core_lo, core_hi):
        t = t0 + np.arange(seg_lo, seg_lo + segment.shape[0]) / rate
        if fade > 0:
            s = np.clip((t - t0) / fade, 0.0, 1.0)
            segment = segment * (s**3 * (10.0 - 15.0 * s + 6.0 * s**2))[:, None]
        spline = make_interp_spline(t, segment, k=5, axis=0)
        tc = t[core_lo - seg_lo:core_hi - seg_lo]
        return np.hstack([spline(tc), spline(tc, 1), spline(tc, 2)])

    return func


class StreamedCorner:
    """A corner to be driven by a displacement stream; what its load blocks will hold.

    Parameters
    ----------
    susp : Suspension
        The model.
    channels : sequence of str
        The drive's channels (``wheel_center_z`` [``wheel_center_x``, ``wheel_center_y``] [``rack``], m).
    side, frame, outputs, xy, rho_inf, tol, bushings
        As for :func:`roadload.suspension.simulate`.
    """

    def __init__(self, susp: Suspension, channels, *, side: str = "left", frame: str = "global",
                 outputs=None, xy: str = "auto", rho_inf: float = 0.8, tol: float = 1e-8, bushings=None) -> None:
        channels = list(channels)
        if "wheel_center_z" not in channels:
            raise InputError(f"a streamed drive needs 'wheel_center_z'; it has {', '.join(channels)}")
        if xy not in ("auto", "error", "ignore"):
            raise InputError(f"xy='{xy}': accepted 'auto', 'error', 'ignore'")
        given_xy = [c for c in WHEEL_CHANNELS[1:] if c in channels]
        has_bushings = bool(bushings) if bushings is not None else bool(getattr(susp, "bushings", None))
        use_xy = bool(given_xy) and xy == "auto" and has_bushings
        if given_xy and xy == "error" and not has_bushings:
            raise InputError(f"drive channel(s) {', '.join(given_xy)}: a corner with rigid arm pivots cannot "
                             f"take wheel-centre x/y motions (use xy='ignore' or bushings)")
        self.ignored = () if use_xy else tuple(given_xy)
        self.system, _ = corner_system(susp, side, travel="motion", xy=use_xy, bushings=bushings)
        self.channels = channels
        # driver k takes drive column columns[k] (-1: held at zero)
        self._columns = []
        for driver in self.system.model.drivers:
            channel = next(c for c, d in DRIVER_OF.items() if d == driver.name)
            self._columns.append(channels.index(channel) if channel in channels else -1)
        internal = None
        if outputs is not None:
            back = {v: k for k, v in REPORTED_AS.items()}
            internal = [back.get(name, name) for name in outputs]
        self._outputs = internal
        self.frame, self.rho_inf, self.tol = frame, rho_inf, tol
        cm = self.system.model
        links = {j.name for j in cm.joints if j.kind == "distance"}
        self._axial = links | {e.name for e in cm.elements} | {e.name for e in self.system.curve_elements}

    def _drivers(self, motion: np.ndarray) -> tuple[np.ndarray, ...]:
        k = len(self.channels)
        parts = []
        for p in range(3):
            cols = [motion[:, p * k + c] if c >= 0 else np.zeros(motion.shape[0]) for c in self._columns]
            parts.append(np.ascontiguousarray(np.column_stack(cols)) if cols else np.zeros((motion.shape[0], 1)))
        return tuple(parts)

    def run(self, blocks: Iterable, rate: float, t0: float = 0.0, fade_in: float = 0.0
            ) -> Iterator[tuple[int, list, dict[str, np.ndarray], np.ndarray]]:
        """Integrate the corner along the stream.

        Parameters
        ----------
        blocks : iterable of ``(start, arrays)``
            The stream; its last array is the drive (n, channels), m.
        rate : float
            The drive's sample rate (= the integration rate), Hz.
        t0 : float
            Time of sample 0, s.
        fade_in : float
            Fade the drive in over this time, s (:func:`roadload.suspension._drive.fade_in`).

        Yields
        ------
        start : int
            The block's first step (= sample index).
        arrays : list
            The stream's arrays over the block.
        loads : dict
            Element name -> (n, 7 or 8) ``fx fy fz mx my mz magnitude [axial]`` (N, N m).
        monitor : ndarray (n, 4)
            max |Phi|, max |Phi_q v - nu|, Newton iterations, local error estimate.
        """
        loop = None
        step = 1.0 / rate
        for start, arrays in overlap_blocks(blocks, DRIVE_MARGIN, _drive_spline(rate, t0, fade_in)):
            s, sd, sdd = self._drivers(arrays[-1])
            arrays = arrays[:-1]
            if loop is None:
                if s.shape[0] < 2:
                    raise InputError("a drive needs at least 6 samples (quintic spline)")
                loop, out0, mon0 = TimeLoop.start(self.system, step, (s, sd, sdd), t0=t0, frame=self.frame,
                                                  outputs=self._outputs, rho_inf=self.rho_inf, tol=self.tol)
                self.names = loop.names
                out, mon = loop.advance((s[1:], sd[1:]))
                out, mon = np.concatenate([out0, out]), np.concatenate([mon0, mon])
            else:
                out, mon = loop.advance((s, sd))
            yield start, arrays, self._loads(out), mon

    def _loads(self, out: np.ndarray) -> dict[str, np.ndarray]:
        loads = {}
        for i, name in enumerate(self.names):
            block = out[:, i]
            columns = [block[:, 0:6], np.linalg.norm(block[:, 0:3], axis=1)[:, None]]
            if name in self._axial:
                columns.append(block[:, 6:7])
            loads[REPORTED_AS.get(name, name)] = np.hstack(columns)
        return loads

    def element_channels(self) -> dict[str, tuple[tuple[str, ...], tuple[str, ...]]]:
        """Element name -> (channel names, units) of its load blocks (after the first block)."""
        out = {}
        for name in self.names:
            extra = name in self._axial
            out[REPORTED_AS.get(name, name)] = (LOAD_NAMES + (("axial",) if extra else ()),
                                                LOAD_UNITS + (("N",) if extra else ()))
        return out
