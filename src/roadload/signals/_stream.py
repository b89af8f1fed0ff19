"""Conditioning in blocks: band-pass and drift-free integration of a record longer than memory.

A stream is an iterator of blocks ``(start, arrays)``: the sample index of the block's first row
and a list of (n, k) arrays over the same rows (the measured values, then what each stage adds).
Each stage appends its output; stages with memory of the past carry it (a running integral), and
zero-phase (forward-backward) filters, which also look into the future, work on overlapping
segments.

The overlap rule
----------------
The zero-phase filter ``sosfiltfilt`` on a segment differs from the filter on the whole record
only by the start-up transients of its two passes at the segment's ends (the whole record has
its own at the record's ends, which a segment starting at sample 0 or ending at the last sample
reproduces exactly: the same odd extension, the same initial state). A transient decays as the
one-pass impulse response ``h`` does. So a segment reaches ``L`` samples beyond the block it
computes on either side, with ``L`` the last sample at which ``|h| >= 1e-11 max |h|``
(:func:`decay_length`, computed from the filter's second-order sections): the issue's bound
of 1e-9 with a factor 100 to spare, since a transient sums the whole tail of ``h``. Inside the
block the result then equals the whole-record filter within 1e-10 of the signal's peak (the
tests check 1e-9 for any block length). For the 4-50 Hz order-4 band-pass at 1 kHz ``L`` is
2997 samples (3.0 s), for the 4 Hz order-4 high-pass 2501.

Integration (``method='highpass'`` of :func:`roadload.signals.integrate`) streams exactly: the
cubic-spline antiderivative is local (its coefficients depend on a sample 30 samples away by
less than 1e-16: the not-a-knot spline's influence falls by 0.27 a sample) and carries the
integral's value from block to block; the least-squares line it removes before each high-pass is
the whole record's, gathered by a first pass over the record (:class:`LineFit`, a pairwise
merge of centred sums); the high-pass is a zero-phase filter with the overlap above. A second
integration needs a second line, so displacement from acceleration reads the record three times
(each pass costs a few seconds an hour of data; the multibody simulation, a minute).

The frequency-domain integration (``method='frequency'``) transforms the whole record at once and
cannot stream: it is refused beyond :data:`FREQUENCY_LIMIT_S` (:func:`check_frequency_method`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator

import numpy as np
from scipy import signal as _sps
from scipy.interpolate import CubicSpline

from roadload.errors import InputError
from roadload.signals._filters import design_sos, pad_length

Block = tuple[int, list]
Blocks = Iterable[Block]

#: relative size below which a filter's impulse response counts as decayed (the overlap rule)
DECAY = 1e-11
#: samples on each side of a block for the local cubic spline (its influence: 0.27**30 < 1e-16)
SPLINE_MARGIN = 30
#: longest record the frequency-domain integration takes (s): it transforms the whole record at once
FREQUENCY_LIMIT_S = 1200.0


def decay_length(sos: np.ndarray, threshold: float = DECAY) -> int:
    """Samples until the one-pass impulse response of ``sos`` stays below ``threshold`` of its peak.

    Parameters
    ----------
    sos : ndarray (sections, 6)
        Second-order sections.
    threshold : float
        Relative size of the tail (default 1e-9).

    Returns
    -------
    int
        ``1 +`` the last index at which ``|h| >= threshold * max |h|``.
    """
    n = 1024
    while True:
        impulse = np.zeros(n)
        impulse[0] = 1.0
        h = np.abs(_sps.sosfilt(sos, impulse))
        above = np.flatnonzero(h >= threshold * h.max())
        last = int(above[-1]) + 1
        if last < n // 2 or n >= 1 << 26:
            return last
        n *= 4


def overlap_blocks(blocks: Blocks, overlap: int, func: Callable) -> Iterator[Block]:
    """Apply a non-causal operation block by block on segments reaching ``overlap`` samples
    beyond each block (clipped at the record's ends), appending its output to each block.

    ``func(seg_lo, segment, core_lo, core_hi)`` gets the last array of the stream over rows
    ``seg_lo .. seg_lo + len(segment)`` and returns its output over ``core_lo .. core_hi``.
    The output blocks lag the input by ``overlap`` samples; the last one is made when the
    input ends.
    """
    buf: list | None = None
    buf_lo = 0  # sample index of the buffer's first row
    out_pos = 0
    for (start, arrays), last in _with_last(blocks):
        if buf is None:
            buf, buf_lo, out_pos = [np.asarray(a) for a in arrays], start, start
        else:
            if start != buf_lo + buf[0].shape[0]:
                raise ValueError("blocks must follow each other")  # pragma: no cover - internal
            buf = [np.concatenate([b, a]) for b, a in zip(buf, arrays, strict=True)]
        end = buf_lo + buf[0].shape[0]
        core_hi = end if last else end - overlap
        if core_hi <= out_pos:
            continue
        yield _emit(buf, buf_lo, out_pos, core_hi, overlap, func)
        out_pos = core_hi
        keep = max(out_pos - overlap, buf_lo) - buf_lo
        buf, buf_lo = [b[keep:] for b in buf], buf_lo + keep


def _with_last(blocks: Blocks):
    """(block, is_last) pairs: one block of look-ahead, so the last segment reaches as far back as
    the others (and a record in one block is filtered in one piece, as in memory)."""
    it = iter(blocks)
    try:
        prev = next(it)
    except StopIteration:
        return
    for block in it:
        yield prev, False
        prev = block
    yield prev, True


def _emit(buf, buf_lo, core_lo, core_hi, overlap, func) -> Block:
    seg_lo = max(core_lo - overlap, buf_lo)
    segment = buf[-1][seg_lo - buf_lo:]
    out = func(seg_lo, segment, core_lo, core_hi)
    rows = slice(core_lo - buf_lo, core_hi - buf_lo)
    return core_lo, [b[rows] for b in buf] + [out]


def zero_phase(blocks: Blocks, sos: np.ndarray) -> Iterator[Block]:
    """``sosfiltfilt`` (default odd padding, as :func:`roadload.signals.bandpass`) in blocks."""
    padlen = pad_length(sos)
    overlap = max(decay_length(sos), padlen + 1)

    def func(seg_lo, segment, core_lo, core_hi):
        if segment.shape[0] <= padlen:
            raise InputError(f"the filter needs more than {padlen} samples for the edge padding of its "
                             f"forward-backward pass; the record has {segment.shape[0]}")
        y = _sps.sosfiltfilt(sos, segment, axis=0, padlen=padlen)
        return y[core_lo - seg_lo:core_hi - seg_lo]

    return overlap_blocks(blocks, overlap, func)


def antiderivative(blocks: Blocks, rate: float) -> Iterator[Block]:
    """The running integral from the record's first sample: the antiderivative of the not-a-knot
    cubic spline through the samples (as :func:`roadload.signals.integrate` with
    ``method='highpass'``), its value carried from block to block."""
    carry = [None]

    def func(seg_lo, segment, core_lo, core_hi):
        t = np.arange(seg_lo, seg_lo + segment.shape[0]) / rate
        # one sample past the core (when there is one) gives the value the next block starts from
        upto = min(core_hi + 1, seg_lo + segment.shape[0])
        values = CubicSpline(t, segment, axis=0).antiderivative()(t[core_lo - seg_lo:upto - seg_lo])
        base = np.zeros(segment.shape[1]) if carry[0] is None else carry[0]
        values = values - values[0] + base
        carry[0] = values[core_hi - core_lo] if upto > core_hi else None
        return values[:core_hi - core_lo]

    return overlap_blocks(blocks, SPLINE_MARGIN, func)


class LineFit:
    """The least-squares line ``y = c0 + c1 i`` of every column over a record fed in blocks.

    Sums are centred per block and merged pairwise (Chan, Golub & LeVeque's update), so a long
    record with a large offset loses no digits.
    """

    def __init__(self) -> None:
        self.n = 0
        self.mean_i = 0.0
        self.mean_y = None
        self.m_ii = 0.0
        self.m_iy = None

    def feed(self, start: int, y: np.ndarray) -> None:
        """Add rows ``start ..`` of ``y`` (n, k)."""
        nb = y.shape[0]
        if nb == 0:
            return
        i = np.arange(start, start + nb, dtype=float)
        mi, my = i.mean(), y.mean(axis=0)
        di = i - mi
        m_ii, m_iy = float(di @ di), di @ (y - my)
        if self.n == 0:
            self.n, self.mean_i, self.mean_y, self.m_ii, self.m_iy = nb, mi, my, m_ii, m_iy
            return
        n = self.n + nb
        d_i, d_y = mi - self.mean_i, my - self.mean_y
        self.m_ii += m_ii + d_i * d_i * self.n * nb / n
        self.m_iy = self.m_iy + m_iy + d_i * d_y * self.n * nb / n
        self.mean_i += d_i * nb / n
        self.mean_y = self.mean_y + d_y * nb / n
        self.n = n

    def line(self, start: int, rows: int) -> np.ndarray:
        """The fitted line over rows ``start .. start + rows`` (rows, k)."""
        slope = self.m_iy / self.m_ii if self.m_ii > 0 else np.zeros_like(self.mean_y)
        i = np.arange(start, start + rows, dtype=float) - self.mean_i
        return self.mean_y + i[:, None] * slope


def subtract_line(blocks: Blocks, fit: LineFit) -> Iterator[Block]:
    """Replace the last array of each block by itself minus the line of ``fit``."""
    for start, arrays in blocks:
        y = arrays[-1]
        yield start, [*arrays[:-1], y - fit.line(start, y.shape[0])]


def fit_line(blocks: Blocks) -> LineFit:
    """Run a stream to its end and fit the line of its last array (a pass over the record)."""
    fit = LineFit()
    for start, arrays in blocks:
        fit.feed(start, arrays[-1])
    return fit


def integrate_highpass(open_blocks: Callable[[], Iterator[Block]], rate: float, times: int,
                       f_low: float) -> Iterator[Block]:
    """``signals.integrate(..., method='highpass')`` of the last array of a stream, in blocks.

    Parameters
    ----------
    open_blocks : callable
        Opens the stream afresh (the record is read once per integration for the line fit and
        once more for the result; see the module docstring).
    rate : float
        Sample rate, Hz.
    times : int
        1 or 2 integrations.
    f_low : float
        The high-pass cut-off after each integration, Hz (order 4, -3 dB as applied).

    Returns
    -------
    iterator of blocks
        Each block with the integral appended (the intermediate integrals are dropped).
    """
    sos = design_sos("highpass", f_low, rate, 4)
    fits: list[LineFit] = []

    def chain(n_lines: int):
        stream = open_blocks()
        for level in range(times):
            stream = antiderivative(stream, rate)
            if level == n_lines:
                return stream
            # (integral - line) is replaced by its high-pass
            stream = _drop_second_last(zero_phase(subtract_line(stream, fits[level]), sos))
            if level > 0:  # the previous level's integral is not wanted any more
                stream = _drop_second_last(stream)
        return stream

    for level in range(times):
        fits.append(fit_line(chain(level)))
    return chain(times)


def _drop_second_last(blocks: Blocks) -> Iterator[Block]:
    for start, arrays in blocks:
        yield start, [*arrays[:-2], arrays[-1]]


def check_frequency_method(duration: float, where: str) -> None:
    """Refuse the frequency-domain integration of a record longer than :data:`FREQUENCY_LIMIT_S`."""
    if duration > FREQUENCY_LIMIT_S:
        raise InputError(
            f"{where}: the record lasts {duration:.0f} s; the frequency-domain integration transforms the whole "
            f"record at once and takes at most {FREQUENCY_LIMIT_S:.0f} s. Use the time-domain integration, which "
            f"streams in constant memory (job file: [conditioning] integration_method = \"highpass\")")
