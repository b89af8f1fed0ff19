"""Dynamic evaluator: [SuspensionFatigueOpt]'s dynamic jounce-bumper load under a wheel-centre displacement drive.

``dynamic_load`` (:class:`DynamicLoad`) prepares one drive for the whole study and runs
:func:`roadload.suspension.simulate` on every design (the chassis fixed, the wheel centre moved
by the drive: [SuspensionFatigueOpt] sec. 3.1-3.2, [SuspensionLoadsMethod] fig. 9-11). The drive is either

* ``source = "measurement"``: a measured wheel-centre channel (displacement, or acceleration
  band-passed and integrated twice exactly as the job pipeline does,
  :mod:`roadload.jobs._pipeline`: :func:`roadload.signals.bandpass` then
  :func:`roadload.signals.integrate` from the band's lower edge), conditioned whole and then
  optionally clipped to ``duration`` s from ``start`` s (a window away from the record's ends,
  whose edge zones the conditioning cannot be trusted with: :func:`roadload.signals.edge_zone`)
  and multiplied by ``scale``; the study file reads the file (``drive_file``,
  ``drive_channel``), this module only conditions the samples; or
* ``source = "bumps"``: a sequence of ``bump_count`` half-sine bumps z = h sin(pi t / L) of
  height ``bump_height`` (m) and length ``bump_length`` (s), one every ``bump_period`` s.

It returns the peak (max ``|x|``) or RMS of one channel of one element (``bump_stop`` ``axial`` by
default: the jounce-bumper force, compression positive), and with ``damage = true`` the
rainflow damage per drive block and the life (SuspensionFatigueOpt, eq. 2-3, Palmgren-Miner with critical
damage a) on a force-based S-N line N = n_ref (F_ref / F_a)^k. A design whose integration fails
(SolverError: lock-up, Newton failure, step error above ``max_error``) raises, and the study
records it as failed with the solver's reason.

:func:`chassis_force` and :func:`isolation` give [SuspensionFatigueOpt] fig. 7/14's vibration isolation
ratio from the same run (see :func:`isolation` for the measure and why).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from roadload import fatigue
from roadload.comfort._isolation import Transmissibility, isolation_ratio, transmissibility
from roadload.errors import InputError
from roadload.signals import Signal
from roadload.study._evaluators import register
from roadload.suspension import Suspension
from roadload.suspension._drive import channel_motion
from roadload.suspension._drive import fade_in as fade_drive
from roadload.suspension._simulate import LoadHistories, simulate
from roadload.suspension._templates import TRAVEL

G = 9.80665
COMPONENTS = ("fx", "fy", "fz", "mx", "my", "mz", "magnitude", "axial")


def half_sine_bumps(rate: float, duration: float, height: float, length: float, period: float, count: int,
                    start: float = 0.1) -> np.ndarray:
    """Wheel-centre height (m) of ``count`` half-sine bumps z = h sin(pi (t - t_i) / L) for
    t_i <= t <= t_i + L, t_i = start + i period, zero elsewhere; sampled at ``rate`` over ``duration``."""
    t = np.arange(int(round(duration * rate)) + 1) / rate
    z = np.zeros_like(t)
    for i in range(count):
        s = (t - start - i * period) / length
        inside = (s >= 0.0) & (s <= 1.0)
        z[inside] = height * np.sin(np.pi * s[inside])
    return z


@register("dynamic_load")
@dataclass(frozen=True)
class DynamicLoad:
    """Peak or RMS of ``element``'s ``component`` under a wheel-centre drive (module docstring).

    Options (study file, SI): ``element``, ``component`` (fx fy fz mx my mz magnitude axial),
    ``statistic`` (peak | rms); drive: ``source`` (measurement | bumps), for a measurement
    ``drive_file`` / ``drive_channel`` (read by the study file into ``samples``, ``sample_rate``,
    ``quantity``), ``bandpass`` [low, high] Hz, ``order``, ``integrate``, for bumps
    ``bump_height`` m, ``bump_length`` s, ``bump_period`` s, ``bump_count``, ``duration`` s (and for a
    measurement ``start`` s); both:
    ``scale``, ``fade_in`` s; solver: ``rate`` Hz (integration rate), ``bushings`` (false: rigid
    arm pivots, as the job's ``bushings = false``), ``max_error`` m (0: no error control);
    ``damage`` with ``sn_slope``, ``sn_load`` N, ``sn_cycles``, ``critical_damage``.

    Outputs ``<name>`` (N or N m) and with ``damage``: ``<name>_damage`` (per drive block),
    ``<name>_hours``.

    Parameters
    ----------
    name : str
        Name of the evaluator and of its output.
    element : str
        The element whose load is evaluated (an output of :func:`roadload.suspension.simulate`).
    component : {'fx', 'fy', 'fz', 'mx', 'my', 'mz', 'magnitude', 'axial'}
        The channel of the element: force (N), moment (N m), force magnitude (N) or axial force (N).
    statistic : {'peak', 'rms'}
        Peak ``max |x|`` or r.m.s. of the channel.
    source : {'bumps', 'measurement'}
        Where the drive comes from.
    samples : tuple of float
        Measured wheel-centre samples (m or m/s^2, see ``quantity``); filled by the study file from
        ``drive_file`` / ``drive_channel``.
    sample_rate : float
        Sample rate of ``samples``, Hz.
    quantity : {'displacement', 'acceleration'}
        What ``samples`` are: displacement (m) or acceleration (m/s^2, integrated twice).
    bandpass : (float, float), optional
        ``(low, high)`` zero-phase band-pass of the measured channel, Hz; default none.
    order : int
        Order of the band-pass design.
    integrate : bool
        Integrate an acceleration drive twice (it must be true for ``quantity='acceleration'``).
    bump_height : float
        Height h of each half-sine bump, m (non-zero).
    bump_length : float
        Duration L of each bump, s (> 0).
    bump_period : float
        Time from one bump to the next, s (>= ``bump_length``).
    bump_count : int
        Number of bumps (>= 1).
    duration : float, optional
        Length of the drive, s: a measurement is clipped to it (from ``start``); bumps default to
        ``0.1 + bump_count * bump_period + 0.3`` s.
    start : float
        Where a measurement's drive begins in the conditioned record, s from its first sample (>= 0).
    scale : float
        Factor on the drive (> 0).
    fade_in : float
        Time over which the drive is faded in from the design position, s (>= 0).
    rate : float
        Integration rate of the simulation, Hz (> 0).
    bushings : bool
        Keep the model file's bushings (true) or make the arm pivots rigid (false).
    max_error : float
        Local error estimate above which a step fails, m; 0 turns the error control off.
    damage : bool
        Also give the rainflow damage per drive block and the life in hours.
    sn_slope : float
        Slope k of the force-based S-N line N = n_ref (F_ref / F_a)^k.
    sn_load : float
        Reference force amplitude F_ref of the S-N line, N.
    sn_cycles : float
        Cycles n_ref to failure at ``sn_load``.
    critical_damage : float
        Damage sum at failure a, in (0, 1] ([SuspensionFatigueOpt]: 0.8).
    drive_z : tuple of float
        The conditioned drive, m (filled by ``prepare``; empty before).
    drive_rate : float
        Sample rate of ``drive_z``, Hz (filled by ``prepare``).
    """

    name: str
    element: str = "bump_stop"
    component: str = "axial"
    statistic: str = "peak"
    source: str = "bumps"
    samples: tuple[float, ...] = ()
    sample_rate: float = 0.0
    quantity: str = "displacement"
    bandpass: tuple[float, float] | None = None
    order: int = 4
    integrate: bool = True
    bump_height: float = 0.08
    bump_length: float = 0.12
    bump_period: float = 0.5
    bump_count: int = 3
    duration: float | None = None
    start: float = 0.0
    scale: float = 1.0
    fade_in: float = 0.0
    rate: float = 1000.0
    bushings: bool = False
    max_error: float = 0.0
    damage: bool = False
    sn_slope: float = 5.0
    sn_load: float = 1000.0
    sn_cycles: float = 1e6
    critical_damage: float = 0.8
    drive_z: tuple[float, ...] = ()
    drive_rate: float = 0.0

    def output_names(self) -> tuple[str, ...]:
        if self.damage:
            return (self.name, f"{self.name}_damage", f"{self.name}_hours")
        return (self.name,)

    # -- set-up -----------------------------------------------------------------------------
    def prepare(self, baseline: Suspension) -> DynamicLoad:
        """The evaluator ready for the study: checked, its drive conditioned once into ``drive_z``.

        Parameters
        ----------
        baseline : Suspension
            The baseline model of the study; it must have ``element``.
        """
        where = f"evaluator '{self.name}'"
        if self.component not in COMPONENTS:
            raise InputError(f"{where}: component '{self.component}': accepted {', '.join(COMPONENTS)}")
        if self.statistic not in ("peak", "rms"):
            raise InputError(f"{where}: statistic '{self.statistic}': accepted peak, rms")
        if not (self.rate > 0 and self.scale > 0 and self.fade_in >= 0 and self.max_error >= 0):
            raise InputError(f"{where}: rate and scale must be > 0, fade_in and max_error >= 0")
        if self.damage and not (self.sn_slope > 0 and self.sn_load > 0 and self.sn_cycles > 0
                                and 0 < self.critical_damage <= 1):
            raise InputError(f"{where}: sn_slope, sn_load, sn_cycles must be > 0 and critical_damage in (0, 1]")
        if self.drive_z:
            return self
        z, rate = self._drive_samples(where)
        if z.size < 8 or not np.all(np.isfinite(z)):
            raise InputError(f"{where}: the drive needs >= 8 finite samples, got {z.size}")
        ready = replace(self, drive_z=tuple((self.scale * z).tolist()), drive_rate=float(rate),
                        samples=(), bandpass=None if self.bandpass is None else tuple(self.bandpass))
        names = [e for e in ready.histories(baseline)]
        if self.element not in names:
            raise InputError(f"{where}: no element '{self.element}' in model '{baseline.name}'; "
                             f"elements: {', '.join(names)}")
        return ready

    def _drive_samples(self, where: str) -> tuple[np.ndarray, float]:
        if self.source == "bumps":
            if not (self.bump_height != 0 and self.bump_length > 0 and self.bump_period >= self.bump_length
                    and self.bump_count >= 1):
                raise InputError(f"{where}: bumps need bump_height != 0, bump_length > 0, "
                                 "bump_period >= bump_length, bump_count >= 1")
            duration = self.duration or (0.1 + self.bump_count * self.bump_period + 0.3)
            return half_sine_bumps(self.rate, duration, self.bump_height, self.bump_length, self.bump_period,
                                   self.bump_count), self.rate
        if self.source != "measurement":
            raise InputError(f"{where}: source '{self.source}': accepted measurement, bumps")
        if not self.samples or not self.sample_rate > 0:
            raise InputError(f"{where}: a measurement drive needs drive_file and drive_channel")
        if self.quantity not in ("displacement", "acceleration"):
            raise InputError(f"{where}: quantity '{self.quantity}': accepted displacement, acceleration")
        return condition(np.asarray(self.samples, float), self.sample_rate, self.quantity, self.bandpass,
                         self.order, self.integrate, self.duration, where, start=self.start), self.sample_rate

    # -- one design -------------------------------------------------------------------------
    def drive(self) -> Signal:
        """The wheel-centre displacement drive as simulated (m from the design position), faded in
        over ``fade_in`` s (a smooth ramp from the design position)."""
        if not self.drive_z:
            raise InputError(f"evaluator '{self.name}': not prepared (call prepare(baseline) first)")
        drive = Signal.from_channels({"wheel_center_z": np.asarray(self.drive_z)}, self.drive_rate,
                                     units={"wheel_center_z": "m"})
        return fade_drive(drive, self.fade_in)

    def histories(self, susp: Suspension, outputs=None, keep_states: bool = False) -> LoadHistories:
        """Every element's load history (global frame) of ``susp`` under the drive.

        Parameters
        ----------
        susp : Suspension
            The corner model of a design.
        outputs : iterable of str, optional
            Elements to report; default all.
        keep_states : bool
            Keep every step's states in the result (for :func:`isolation`).
        """
        model = susp if self.bushings else replace(susp, bushings={})
        return simulate(model, self.drive(), rate=self.rate, outputs=outputs,
                        max_error=self.max_error, keep_states=keep_states)

    def channel(self, histories: LoadHistories) -> np.ndarray:
        """The ``component`` channel of ``element`` from the load histories, N or N m.

        Parameters
        ----------
        histories : LoadHistories
            Load histories of a run (:meth:`DynamicLoad.histories`).
        """
        sig = histories[self.element]
        if self.component not in sig.names:
            raise InputError(f"evaluator '{self.name}': element '{self.element}' has no '{self.component}' "
                             f"(channels: {', '.join(sig.names)})")
        return np.asarray(sig[self.component])

    def __call__(self, susp: Suspension) -> dict[str, float]:
        x = self.channel(self.histories(susp, outputs=[self.element]))
        value = float(np.max(np.abs(x))) if self.statistic == "peak" else float(np.sqrt(np.mean(x ** 2)))
        out = {self.name: value}
        if self.damage:
            curve = fatigue.SNCurve(k=self.sn_slope, sd=self.sn_load, nd=self.sn_cycles, k2=self.sn_slope,
                                    name=f"{self.name} S-N (force)")
            cycles = fatigue.rainflow(x, residue="repeat")
            result = fatigue.life(cycles, curve, block_duration=x.size / self.rate,
                                  rule=fatigue.PalmgrenMiner(critical=self.critical_damage))
            out[f"{self.name}_damage"] = result.damage_per_block
            out[f"{self.name}_hours"] = result.hours
        return out


def condition(samples: np.ndarray, rate: float, quantity: str, bandpass, order: int, integrate: bool,
              duration: float | None, where: str = "drive", start: float = 0.0) -> np.ndarray:
    """The job pipeline's conditioning of a wheel-centre channel (:mod:`roadload.jobs._pipeline`):
    zero-phase Butterworth band-pass, then for an acceleration double integration from the band's
    lower edge (1 Hz without a band); then clipped to ``duration`` s from ``start`` s (default the
    first sample: the whole record, or its first ``duration`` s)."""
    from roadload import signals

    sig = Signal.from_channels({"z": samples}, rate, units={"z": "m" if quantity == "displacement" else "m/s^2"})
    if bandpass is not None:
        if len(bandpass) != 2 or not 0 < bandpass[0] < bandpass[1] < rate / 2:
            raise InputError(f"{where}: bandpass must be [low, high] Hz with 0 < low < high < {rate / 2:g}")
        sig = signals.bandpass(sig, bandpass[0], bandpass[1], order=order)
    if quantity == "acceleration":
        if not integrate:
            raise InputError(f"{where}: an acceleration drive must be integrated (integrate = true)")
        sig = signals.integrate(sig, times=2, f_low=bandpass[0] if bandpass is not None else 1.0)
    if not (np.isfinite(start) and 0.0 <= start < sig.duration):
        raise InputError(f"{where}: start = {start:g} s must be >= 0 and before the record's end ({sig.duration:g} s)")
    if duration is not None:
        if not duration > 0:
            raise InputError(f"{where}: duration must be > 0 s")
        sig = sig.slice_time(sig.t0 + start, sig.t0 + start + duration)
    elif start > 0.0:
        sig = sig.slice_time(sig.t0 + start, None)
    return np.asarray(sig["z"], float)


# -- isolation ratio (SuspensionFatigueOpt, fig. 7 and 14) --------------------------------------------------
def chassis_mounts(histories: LoadHistories) -> tuple[str, ...]:
    """Names of the outputs that connect the suspension to the (fixed) chassis: joints, drivers,
    bushings and force elements whose other body is the ground, except the wheel-centre drive."""
    system = histories.result.system
    cm = system.model
    names = [j.name for j in cm.joints if j.parent == "ground"]
    names += [d.name for d in cm.drivers if d.parent == "ground" and d.name != TRAVEL]
    names += [e.name for e in cm.elements if e.body_a == "ground"]
    names += [b.name for b in system.bushings if b.body_a == "ground"]
    names += [c.name for c in system.curve_elements if c.body_a == "ground"]
    return tuple(n for n in dict.fromkeys(names) if n in histories)


def chassis_force(histories: LoadHistories) -> np.ndarray:
    """(n, 3) force the suspension puts on the chassis, N, global: minus the sum of the forces
    ON the suspension FROM the ground at every chassis mount (the sign convention of docs/architecture.md).

    Parameters
    ----------
    histories : LoadHistories
        Load histories of a fixed-chassis run (:func:`roadload.suspension.simulate`) in the global frame.
    """
    if histories.frame != "global":
        raise InputError("chassis_force needs load histories in the global frame")
    total = np.zeros((histories["wheel_center"].data.shape[0], 3))
    for name in chassis_mounts(histories):
        sig = histories[name]
        total -= np.column_stack([sig["fx"], sig["fy"], sig["fz"]])
    return total


def sprung_mass(susp: Suspension, histories: LoadHistories) -> float:
    """The corner's sprung mass (kg): the static wheel load over g minus the suspension's moving
    bodies (arms, upright with wheel, rack)."""
    if not susp.corner_load:
        raise InputError(f"model '{susp.name}': [vehicle] corner_load is needed for the sprung mass")
    moving = float(np.sum(histories.result.system.model.masses))
    return susp.corner_load / G - moving


@dataclass(frozen=True)
class Isolation:
    """Transmissibility and isolation ratio of one design (see :func:`isolation`).

    Attributes
    ----------
    transmissibility : Transmissibility
        H1 estimate from the wheel-centre acceleration to ``F_cz / M_s``.
    ratio_db : numpy.ndarray
        Vibration isolation ratio -20 lg ``|T(f)|``, dB, at ``transmissibility.frequency``.
    input_acceleration : numpy.ndarray
        Wheel-centre vertical acceleration of the drive, m/s^2, shape ``(n,)``.
    chassis_force_z : numpy.ndarray
        Vertical force on the chassis, N, shape ``(n,)``.
    sprung_mass : float
        The corner's sprung mass M_s, kg.
    rate : float
        Sample rate of the histories, Hz.
    """

    transmissibility: Transmissibility
    ratio_db: np.ndarray
    input_acceleration: np.ndarray
    chassis_force_z: np.ndarray
    sprung_mass: float
    rate: float

    @property
    def frequency(self) -> np.ndarray:
        return self.transmissibility.frequency


def isolation(susp: Suspension, histories: LoadHistories, drive: Signal, rate: float,
              nperseg: int | None = None) -> Isolation:
    """Vibration isolation ratio ``VIR(f) = -20 lg |T(f)|`` (SuspensionFatigueOpt, fig. 7/14) of a fixed-chassis run.

    Input: the wheel-centre vertical acceleration a_wc (the drive's second derivative, from the
    same quintic spline the simulation follows). Output: the vertical chassis force F_cz
    (:func:`chassis_force`) over the corner's sprung mass M_s, a_b = F_cz / M_s: the body
    acceleration that force would give the quarter vehicle. Why this measure: [SuspensionFatigueOpt]'s ratio is
    of accelerations (pavement in, body out), but the chassis here is fixed, so the body does not
    move; the blocked chassis force is what the suspension transmits, and above the body mode
    (about 1-1.5 Hz) the body's own motion barely changes it, so F_cz / M_s approximates the free
    body's acceleration (quarter car: T -> (k + j w c) / (M_s w^2) above the body mode).
    T is the H1 estimate :func:`roadload.comfort.transmissibility` (Welch, ``nperseg`` default
    n / 4 rounded to a power of two); positive VIR where the suspension isolates.

    Parameters
    ----------
    susp : Suspension
        The corner model; its ``[vehicle] corner_load`` (N) gives the sprung mass.
    histories : LoadHistories
        Load histories of the run (:func:`roadload.suspension.simulate`, global frame).
    drive : Signal
        The drive of the run, with its ``wheel_center_z`` channel (m).
    rate : float
        Sample rate of ``histories``, Hz.
    nperseg : int, optional
        Welch segment length, samples.
    """
    times = np.asarray(histories["wheel_center"].time)
    _, _, acc = channel_motion(drive, "wheel_center_z", times)
    force = chassis_force(histories)[:, 2]
    mass = sprung_mass(susp, histories)
    n = times.size
    if nperseg is None:
        nperseg = int(2 ** np.floor(np.log2(max(n // 4, 8))))
    t = transmissibility(acc, force / mass, rate, nperseg=nperseg)
    return Isolation(t, isolation_ratio(t), acc, force, mass, rate)


def dynamic_evaluators(evaluators) -> list[DynamicLoad]:
    return [e for e in evaluators if isinstance(e, DynamicLoad)]


__all__ = ["DynamicLoad", "Isolation", "chassis_force", "chassis_mounts", "condition", "dynamic_evaluators",
           "half_sine_bumps", "isolation", "sprung_mass"]
