"""The sampled-signal container every stage of roadload passes on.

A :class:`Signal` is a block of uniformly sampled channels: ``data`` of shape (n, k), the sample
``rate`` in Hz, one name and one SI unit per channel, and the time ``t0`` of the first sample.
It is immutable: every operation returns a new Signal, so a stage can never change the input
of another one.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from roadload.errors import InputError
from roadload.signals import _units


@dataclass(frozen=True, eq=False)
class Signal:
    """Uniformly sampled channels in SI units.

    Parameters
    ----------
    data : array_like, shape (n,) or (n, k)
        Samples; one column per channel. Converted to float64 and made read-only.
    rate : float
        Sample rate in Hz, > 0.
    names : sequence of str
        One unique name per channel (e.g. ``wheel_center_z``).
    units : sequence of str, optional
        One unit per channel, a unit roadload knows (normally SI: ``m``, ``m/s^2``, ``N``).
        Default ``'1'`` (dimensionless) for every channel.
    t0 : float
        Time of the first sample in s.
    """

    data: np.ndarray
    rate: float
    names: tuple[str, ...]
    units: tuple[str, ...] = field(default=())
    t0: float = 0.0

    def __post_init__(self) -> None:
        data = np.array(self.data, dtype=float, copy=True)
        if data.ndim == 1:
            data = data[:, None]
        if data.ndim != 2:
            raise InputError(f"signal data must be (samples, channels); got an array of shape {data.shape}")
        names = (self.names,) if isinstance(self.names, str) else tuple(self.names)
        units = (self.units,) if isinstance(self.units, str) else tuple(self.units)
        if not units:
            units = ("1",) * data.shape[1]
        _check_rate(self.rate)
        _check_names(names, units, data.shape[1])
        for unit, name in zip(units, names):
            _units.si_unit(unit, where=f"channel '{name}'")
        _check_finite(data, names)
        if not np.isfinite(self.t0):
            raise InputError(f"signal start time t0 must be finite; got {self.t0}")
        data.setflags(write=False)
        object.__setattr__(self, "data", data)
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "units", units)
        object.__setattr__(self, "rate", float(self.rate))
        object.__setattr__(self, "t0", float(self.t0))

    # ------------------------------------------------------------------ construction
    @classmethod
    def _trusted(cls, data: np.ndarray, rate: float, names: tuple[str, ...], units: tuple[str, ...],
                 t0: float = 0.0, owned: bool = False) -> Signal:
        """The Signal the constructor makes of ``data``, without its checks: for histories roadload made
        itself (a time loop's outputs, which it stops at a non-finite value), with their rate, unique names
        and known units. ``data`` (n, k) is copied into a read-only float64 array as the constructor does
        (the caller may reuse it); with ``owned`` the caller hands over ``data`` itself, a float64 C-ordered
        array that owns its memory and that no one else writes: it is made read-only, not copied (the car's
        64 load histories: 41 MB a 10 s run). ``names`` and ``units`` are tuples of k strings, ``rate`` > 0
        (Hz). A drive of the full car builds ~70 histories this way, where the checks took ~4 ms a run."""
        sig = object.__new__(cls)
        if owned:
            if not (data.dtype == np.float64 and data.flags.c_contiguous and data.flags.owndata):
                raise ValueError("Signal._trusted(owned=True) takes a float64, C-ordered array owning its memory")
        else:
            data = np.array(data, dtype=float, copy=True)
        data.setflags(write=False)
        object.__setattr__(sig, "data", data)
        object.__setattr__(sig, "rate", float(rate))
        object.__setattr__(sig, "names", names)
        object.__setattr__(sig, "units", units)
        object.__setattr__(sig, "t0", float(t0))
        return sig

    @classmethod
    def from_channels(
        cls,
        channels: Mapping[str, Sequence[float] | np.ndarray],
        rate: float,
        units: Mapping[str, str] | None = None,
        t0: float = 0.0,
    ) -> Signal:
        """Build a Signal from a mapping of channel name to samples (all of one length).

        Parameters
        ----------
        channels : mapping of str to array_like of float
            Channel name -> samples, all of one length n; the order gives the column order.
        rate : float
            Sample rate, Hz.
        units : mapping of str to str, optional
            Channel name -> unit (e.g. ``'m/s^2'``); a channel not listed is dimensionless (``'1'``).
        t0 : float
            Time of the first sample, s.
        """
        if not channels:
            raise InputError("a signal needs at least one channel; got none")
        lengths = {name: len(values) for name, values in channels.items()}
        if len(set(lengths.values())) != 1:
            listed = ", ".join(f"{k}: {v}" for k, v in lengths.items())
            raise InputError(f"all channels of a signal must have the same length; got {listed}")
        names = tuple(channels)
        unit_map = dict(units or {})
        unknown = set(unit_map) - set(names)
        if unknown:
            raise InputError(f"units given for channels that do not exist: {sorted(unknown)}")
        data = np.column_stack([np.asarray(channels[n], dtype=float) for n in names])
        return cls(data, rate, names, tuple(unit_map.get(n, "1") for n in names), t0)

    @classmethod
    def from_pandas(cls, frame, rate: float | None = None, units: Mapping[str, str] | None = None) -> Signal:
        """Build a Signal from a DataFrame whose index is time in s (or with ``rate`` given).

        Units are taken from ``units``, else from ``frame.attrs['units']``, else dimensionless.

        Parameters
        ----------
        frame : pandas.DataFrame
            One column per channel; its index is time in s unless ``rate`` is given.
        rate : float, optional
            Sample rate, Hz; default from the (uniform) time index.
        units : mapping of str to str, optional
            Column name -> unit; default ``frame.attrs['units']``.
        """
        index = np.asarray(frame.index, dtype=float)
        if rate is None:
            rate = rate_from_time(index, where="DataFrame index")
            t0 = float(index[0])
        else:
            t0 = float(index[0]) if len(index) and np.issubdtype(frame.index.dtype, np.floating) else 0.0
        unit_map = dict(units or frame.attrs.get("units", {}))
        names = tuple(str(c) for c in frame.columns)
        return cls(frame.to_numpy(dtype=float), rate, names, tuple(unit_map.get(n, "1") for n in names), t0)

    # ------------------------------------------------------------------ shape and time
    @property
    def n_samples(self) -> int:
        return self.data.shape[0]

    @property
    def n_channels(self) -> int:
        return self.data.shape[1]

    @property
    def dt(self) -> float:
        """Sample interval in s."""
        return 1.0 / self.rate

    @property
    def duration(self) -> float:
        """Time covered, n / rate, in s."""
        return self.n_samples / self.rate

    @property
    def time(self) -> np.ndarray:
        """Time of every sample in s."""
        return self.t0 + np.arange(self.n_samples) / self.rate

    def __len__(self) -> int:
        return self.n_samples

    def __repr__(self) -> str:
        chans = ", ".join(f"{n} [{u}]" for n, u in zip(self.names, self.units))
        return f"Signal({self.n_samples} samples at {self.rate:g} Hz from t0={self.t0:g} s; {chans})"

    # ------------------------------------------------------------------ channel access
    def index(self, name: str) -> int:
        """Column of channel ``name``; an unknown name is an error listing the names there are.

        Parameters
        ----------
        name : str
            A channel name.
        """
        try:
            return self.names.index(name)
        except ValueError:
            raise InputError(
                f"no channel '{name}' in the signal; its channels are: {', '.join(self.names)}"
            ) from None

    def __getitem__(self, name: str) -> np.ndarray:
        return self.data[:, self.index(name)]

    def __contains__(self, name: object) -> bool:
        return name in self.names

    def unit(self, name: str) -> str:
        """The unit of channel ``name``.

        Parameters
        ----------
        name : str
            A channel name.
        """
        return self.units[self.index(name)]

    def select(self, names: Iterable[str]) -> Signal:
        """A Signal with only the named channels, in the order given.

        Parameters
        ----------
        names : str or iterable of str
            The channels to keep, in the order wanted.
        """
        names = [names] if isinstance(names, str) else list(names)
        cols = [self.index(n) for n in names]
        return Signal(self.data[:, cols], self.rate, tuple(names), tuple(self.units[c] for c in cols), self.t0)

    def rename(self, mapping: Mapping[str, str]) -> Signal:
        """A Signal with channels renamed (``{old: new}``); the others keep their names.

        Parameters
        ----------
        mapping : mapping of str to str
            Old name -> new name; every old name must be a channel.
        """
        for old in mapping:
            self.index(old)
        names = tuple(mapping.get(n, n) for n in self.names)
        return Signal(self.data, self.rate, names, self.units, self.t0)

    def with_data(self, data, names: Sequence[str] | None = None, units: Sequence[str] | None = None,
                  rate: float | None = None, t0: float | None = None) -> Signal:
        """A new Signal with other samples and, where given, other names, units, rate or t0.

        Parameters
        ----------
        data : array_like of float
            The new samples, shape ``(n, k)`` (or ``(n,)`` for one channel).
        names : sequence of str, optional
            The channel names; default the current ones.
        units : sequence of str, optional
            The units; default the current ones.
        rate : float, optional
            The sample rate, Hz; default the current one.
        t0 : float, optional
            Time of the first sample, s; default the current one.
        """
        return Signal(
            data,
            self.rate if rate is None else rate,
            self.names if names is None else tuple(names),
            self.units if units is None else tuple(units),
            self.t0 if t0 is None else t0,
        )

    def merge(self, other: Signal) -> Signal:
        """The channels of both signals side by side (same rate, length and start time).

        Parameters
        ----------
        other : Signal
            A signal of the same rate, length and start time.
        """
        if other.rate != self.rate or other.n_samples != self.n_samples or not np.isclose(other.t0, self.t0):
            raise InputError(
                f"cannot merge signals of different sampling: {self!r} and {other!r}"
            )
        return Signal(np.hstack([self.data, other.data]), self.rate, self.names + other.names,
                      self.units + other.units, self.t0)

    def slice_time(self, start: float | None = None, stop: float | None = None) -> Signal:
        """Samples with ``start <= t < stop`` (s).

        Parameters
        ----------
        start : float, optional
            First time kept, s; default the start of the signal.
        stop : float, optional
            Time before which the slice ends, s; default the end of the signal.
        """
        t = self.time
        lo = 0 if start is None else int(np.searchsorted(t, start - 1e-9 * self.dt, side="left"))
        hi = self.n_samples if stop is None else int(np.searchsorted(t, stop - 1e-9 * self.dt, side="left"))
        if hi <= lo:
            raise InputError(
                f"time window [{start}, {stop}) s holds no sample of the signal, "
                f"which covers [{self.t0:g}, {self.t0 + self.duration:g}) s"
            )
        return Signal(self.data[lo:hi], self.rate, self.names, self.units, float(t[lo]))

    def to_pandas(self):
        """A DataFrame indexed by time in s, one column per channel; units in ``attrs['units']``."""
        import pandas as pd

        frame = pd.DataFrame(np.array(self.data), index=pd.Index(self.time, name="time"), columns=list(self.names))
        frame.attrs["units"] = dict(zip(self.names, self.units))
        return frame


def rate_from_time(time: np.ndarray, where: str = "time column", rtol: float = 1e-6) -> float:
    """The sample rate of a time column, which must be strictly increasing and uniform.

    ``rtol`` is the accepted jitter of each interval relative to the largest time (1e-6 covers
    times written with 6 significant digits at a few thousand samples).
    Raises :class:`~roadload.errors.InputError` naming the first sample that breaks monotonic or uniform time.

    Parameters
    ----------
    time : array_like of float
        Sample times, s, shape ``(n,)`` with ``n >= 2``; strictly increasing.
    where : str
        What the times are (file and column), used to begin the error message.
    rtol : float
        Accepted deviation of each interval from the median interval, relative to the largest ``|time|``
        (at least 1e-3 of the median interval is always accepted).

    Returns
    -------
    float
        Sample rate, Hz: one over the median interval.
    """
    time = np.asarray(time, dtype=float)
    if time.size < 2:
        raise InputError(f"{where}: at least two samples are needed to know the sample rate; got {time.size}")
    bad = np.flatnonzero(~np.isfinite(time))
    if bad.size:
        raise InputError(f"{where}: time is not a finite number at sample {bad[0]}")
    steps = np.diff(time)
    back = np.flatnonzero(steps <= 0)
    if back.size:
        i = back[0] + 1
        kind = "duplicated" if steps[back[0]] == 0 else "going backwards"
        raise InputError(
            f"{where}: time is {kind} at sample {i} (t={time[i]:.9g} s after {time[i - 1]:.9g} s); "
            "time must increase strictly"
        )
    dt = float(np.median(steps))
    tol = max(rtol * abs(time).max(), 1e-3 * dt)
    off = np.flatnonzero(np.abs(steps - dt) > tol)
    if off.size:
        i = off[0] + 1
        raise InputError(
            f"{where}: irregular sampling at sample {i} (interval {steps[off[0]]:.9g} s, expected {dt:.9g} s); "
            "roadload needs uniform sampling: resample the file first"
        )
    return 1.0 / dt


def _check_rate(rate: float) -> None:
    if not np.isfinite(rate) or rate <= 0:
        raise InputError(f"sample rate must be a positive number of Hz; got {rate}")


def _check_names(names: tuple[str, ...], units: tuple[str, ...], k: int) -> None:
    if len(names) != k:
        raise InputError(f"signal has {k} channels but {len(names)} names: {names}")
    if len(units) != k:
        raise InputError(f"signal has {k} channels but {len(units)} units: {units}")
    seen: set[str] = set()
    for name in names:
        if not isinstance(name, str) or not name:
            raise InputError(f"channel names must be non-empty strings; got {name!r}")
        if name in seen:
            raise InputError(f"channel name '{name}' appears twice; names must be unique")
        seen.add(name)


def _check_finite(data: np.ndarray, names: tuple[str, ...]) -> None:
    finite = np.isfinite(data)
    if finite.all():
        return
    row, col = np.argwhere(~finite)[0]
    raise InputError(
        f"channel '{names[col]}' has a non-finite value ({data[row, col]}) at sample {row}; "
        "roadload needs finite samples (repair or cut the record first)"
    )
