"""ISO 2631-1:1997 evaluation of a multi-axis acceleration measurement: weighting per axis,
metrics, vector sum, comfort reaction, health guidance caution zone, motion sickness dose.

Tables and their sources:

- :data:`POSTURES` frequency weighting and multiplying factor k per axis: health, seated (clause
  7.2.2, 7.2.3: x, y Wd with k = 1.4, z Wk with k = 1.0); comfort, seat surface (clause 8.2.2:
  x, y, z 1.0; rotations rx 0.63, ry 0.4, rz 0.2 m/rad with We), seat back (x Wc 0.8, y Wd 0.5,
  z Wd 0.4), feet (x, y Wk 0.25, z Wk 0.4), standing (x, y Wd, z Wk, 1.0; clause 8.2.3). Axes are
  the body's basicentric ones, which for a seated or standing occupant facing forward are the
  vehicle's ISO 8855 axes (x forward, y left, z up). [Rehnberg2008] ch. 3 uses the seated table.
- :data:`COMFORT_SCALE` the approximate reactions of Annex C, clause C.2.3 (overlapping ranges).
- :func:`health_guidance_zone` the caution zone of Annex B, Figure B.1 (eq. B.1, B.2), and the
  VDV zone of clause B.3.2.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field

import numpy as np

from roadload.comfort import _metrics as _m
from roadload.comfort._spinal import SpinalDose, spinal_dose
from roadload.comfort._weighting import apply_weighting, upsample_factor
from roadload.errors import InputError
from roadload.signals import Signal

AXES = ("x", "y", "z", "rx", "ry", "rz")


@dataclass(frozen=True)
class AxisRule:
    """Weighting and multiplying factors of one axis; a factor None means 'not assessed'."""

    weighting: str
    k_comfort: float | None
    k_health: float | None = None


POSTURES: dict[str, dict[str, AxisRule]] = {
    "seated": {
        "x": AxisRule("Wd", 1.0, 1.4), "y": AxisRule("Wd", 1.0, 1.4), "z": AxisRule("Wk", 1.0, 1.0),
        "rx": AxisRule("We", 0.63), "ry": AxisRule("We", 0.40), "rz": AxisRule("We", 0.20),
    },
    "seat_back": {"x": AxisRule("Wc", 0.8), "y": AxisRule("Wd", 0.5), "z": AxisRule("Wd", 0.4)},
    "feet": {"x": AxisRule("Wk", 0.25), "y": AxisRule("Wk", 0.25), "z": AxisRule("Wk", 0.4)},
    "standing": {"x": AxisRule("Wd", 1.0), "y": AxisRule("Wd", 1.0), "z": AxisRule("Wk", 1.0)},
}

#: ISO 2631-1:1997 Annex C, clause C.2.3: (lower, upper) of the overall vibration total value a_v
#: in m/s^2 and the likely reaction (public transport). The ranges overlap on purpose.
COMFORT_SCALE: tuple[tuple[float, float, str], ...] = (
    (0.0, 0.315, "not uncomfortable"),
    (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"),
    (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"),
    (2.0, math.inf, "extremely uncomfortable"),
)

#: Annex B, Figure B.1: caution-zone bounds (m/s^2) at the 8 h reference exposure, for the
#: time dependence of eq. (B.1) (a_w T^(1/2) = const, the energy-equivalent A(8)) and of eq. (B.2)
#: (a_w T^(1/4) = const). No text of Annex B was found in the stored sources. What was found:
#: 0.47-0.93 m/s^2 as the 8 h (A(8)) caution zone in two independent code modules of the code
#: corpus, a Python whole-body-vibration exposure module citing Orelaja et al. (2019), J.
#: Healthcare Eng., doi:10.1155/2019/5723830, and a TypeScript WBV calculator (gauge thresholds
#: 0.47 / 0.93 m/s^2 for A(8)); and "roughly 0.45-0.9 m/s^2" for 8 h a day in the jmrplens/phonometry
#: documentation (equation not named). B.1 therefore uses 0.47-0.93 (the previous reading of the
#: figure, 0.43-0.87, was not found in any source); the B.2 bounds 0.45-0.90 are the previous
#: reading of Figure B.1, matched only by that "roughly" statement, and stay unconfirmed.
#: Consistency: 1.4 x (0.47, 0.93) m/s^2 x (8 h = 28800 s)^(1/4) = (8.6, 17.0) m/s^1.75, the
#: VDV zone below, with the VDV ~ 1.4 a_w T^(1/4) of a steady signal.
HEALTH_ZONE_8H = {"B.1": (0.47, 0.93), "B.2": (0.45, 0.90)}
#: Clause B.3.2: the caution zone in VDV, m/s^1.75; 8.5-17 confirmed by the same two code
#: modules (Python, citing Orelaja et al. 2019: "VDV bounds 8.5-17 m/s^1.75"; TypeScript:
#: "HGCZ thresholds (8.5 / 17 m/s^1.75)").
HEALTH_ZONE_VDV = (8.5, 17.0)
_EIGHT_HOURS = 8.0 * 3600.0


def comfort_reaction(a_v: float) -> tuple[str, ...]:
    """The likely reactions (Annex C.2.3) to an overall vibration total value ``a_v`` (m/s^2).

    Ranges overlap, so a value may get two labels (0.55 m/s^2: 'a little uncomfortable' and
    'fairly uncomfortable'), in the standard's order.

    Parameters
    ----------
    a_v : float
        Vibration total value, m/s^2 (>= 0).
    """
    if not (math.isfinite(a_v) and a_v >= 0.0):
        raise InputError(f"vibration total value must be finite and >= 0 m/s^2; got {a_v}")
    return tuple(label for lo, hi, label in COMFORT_SCALE if lo <= a_v < hi)


@dataclass(frozen=True)
class HealthZone:
    """Caution-zone bounds (m/s^2 or m/s^1.75) for an exposure and where a value falls."""

    lower: float
    upper: float
    verdict: str  # 'below' (effects not clearly documented), 'caution', 'above' (risks likely)
    equation: str


def health_guidance_zone(value: float, exposure_time: float = _EIGHT_HOURS,
                         equation: str = "B.1") -> HealthZone:
    """Classify a health value against the ISO 2631-1 Annex B caution zone.

    Parameters
    ----------
    value : float
        The governing axis value k * a_w in m/s^2 (clause 7.2.3: the highest axis), or a VDV in
        m/s^1.75 with ``equation='VDV'``.
    exposure_time : float
        Daily exposure in s (Figure B.1 spans 10 min to 24 h); ignored for ``'VDV'``.
    equation : {'B.1', 'B.2', 'VDV'}
        Eq. (B.1): bounds scale as (8 h / T)^(1/2); eq. (B.2): as (8 h / T)^(1/4); VDV: the fixed
        8.5-17 m/s^1.75 of clause B.3.2.
    """
    if not (math.isfinite(value) and value >= 0.0):
        raise InputError(f"health value must be finite and >= 0; got {value}")
    if equation == "VDV":
        lower, upper = HEALTH_ZONE_VDV
    elif equation in HEALTH_ZONE_8H:
        if not (math.isfinite(exposure_time) and exposure_time > 0.0):
            raise InputError(f"exposure time must be > 0 s; got {exposure_time}")
        power = 0.5 if equation == "B.1" else 0.25
        scale = (_EIGHT_HOURS / exposure_time) ** power
        lower, upper = (b * scale for b in HEALTH_ZONE_8H[equation])
    else:
        raise InputError(f"health zone equation must be 'B.1', 'B.2' or 'VDV'; got {equation!r}")
    verdict = "below" if value < lower else ("above" if value > upper else "caution")
    return HealthZone(lower, upper, verdict, equation)


@dataclass(frozen=True)
class AxisResult:
    """Metrics of one weighted axis (m/s^2; VDV in m/s^1.75)."""

    channel: str
    weighting: str
    k_comfort: float | None
    k_health: float | None
    aw: float
    peak: float
    crest_factor: float
    mtvv: float
    mtvv_exponential: float
    vdv: float
    basic_method_sufficient: bool
    exceeded: tuple[str, ...]


@dataclass(frozen=True)
class ComfortResult:
    """The result of :func:`evaluate`; ``to_dict()`` gives plain JSON-able values.

    Attributes
    ----------
    posture : str
        The posture evaluated (a key of :data:`POSTURES`).
    duration : float
        Length of the record, s.
    axes : dict of str to AxisResult
        Per axis (``x``, ``y``, ``z``, ``rx``, ...): channel, weighting, a_w, peak, crest factor, MTVV,
        VDV and the basic-method check.
    vibration_total_value : float
        Comfort vector sum a_v = (sum (k a_w)^2)^(1/2), m/s^2 (clause 6.5).
    vdv_total : float
        (sum (k VDV)^4)^(1/4), m/s^1.75 (clause 6.5 / 8.2.3).
    comfort_reaction : tuple of str
        The Annex C labels of ``vibration_total_value``.
    health_value : float or None
        Largest k_health a_w over the axes, m/s^2 (clause 7.2.3); None when the posture has no
        health factors.
    health_axis : str or None
        The axis of ``health_value``.
    health_vector_sum : float or None
        (sum (k_health a_w)^2)^(1/2), m/s^2 (clause 7.2.3, note).
    health_zone : HealthZone or None
        Annex B caution zone of ``health_value`` for the exposure time, eq. (B.1).
    health_zone_b2 : HealthZone or None
        The same with the time dependence of eq. (B.2).
    health_zone_vdv : HealthZone or None
        Annex B caution zone of the largest k_health VDV, m/s^1.75.
    msdv_z : float or None
        Motion sickness dose value of the Wf-weighted z axis, m/s^1.5 (clause 9.2.2); None without z.
    running : dict of str to numpy.ndarray
        Per axis, the linear 1 s running r.m.s. of the weighted acceleration, m/s^2, shape ``(n,)``.
    rate : float
        Sample rate of the weighted histories, Hz.
    t0 : float
        Time of the first sample, s.
    spinal : SpinalDose or None
        ISO 2631-5 spinal dose, computed only where the basic method is not sufficient.
    """

    posture: str
    duration: float
    axes: dict[str, AxisResult]
    vibration_total_value: float          # a_v, comfort, clause 6.5 eq. (8) with k_comfort
    vdv_total: float                       # (sum (k VDV)^4)^(1/4), clause 6.5 / 8.2.3
    comfort_reaction: tuple[str, ...]
    health_value: float | None             # max over axes of k_health * a_w, clause 7.2.3
    health_axis: str | None
    health_vector_sum: float | None        # (sum (k_health a_w)^2)^(1/2), clause 7.2.3 note
    health_zone: HealthZone | None         # eq. (B.1) time dependence
    health_zone_b2: HealthZone | None      # eq. (B.2) time dependence
    health_zone_vdv: HealthZone | None
    msdv_z: float | None                   # Wf-weighted z, clause 9.2.2, m/s^1.5
    running: dict[str, np.ndarray] = field(repr=False, default_factory=dict)  # 1 s running r.m.s.
    rate: float = 0.0                      # sample rate of the weighted histories, Hz
    t0: float = 0.0
    # ISO 2631-5 S_ed (seated, x/y/z), computed only where the basic method is not sufficient
    spinal: SpinalDose | None = None

    @property
    def running_rms(self) -> Signal:
        """The linear running r.m.s. per axis (channels ``running_rms_<axis>``, m/s^2) as a Signal."""
        names = tuple(f"running_rms_{a}" for a in self.running)
        return Signal(np.column_stack(list(self.running.values())), self.rate, names,
                      ("m/s^2",) * len(names), self.t0)

    def to_dict(self) -> dict:
        out = asdict(self)
        out.pop("running")
        return out


def evaluate(sig: Signal, axes: Mapping[str, str], posture: str = "seated", tau: float = 1.0,
             exposure_time: float = _EIGHT_HOURS, remove_mean: bool = True) -> ComfortResult:
    """ISO 2631-1:1997 evaluation of measured accelerations at one location.

    Each axis channel is weighted with the posture table's weighting (:data:`POSTURES`), then
    a_w (6.1), peak and crest factor (6.2.1), MTVV with linear and exponential running r.m.s.
    (6.3.1, ``tau``), VDV (6.3.2) and the basic-method rules (6.3.3) are computed per axis. The
    comfort vector sum a_v = (sum (k a_w)^2)^(1/2) (6.5) is classified by the Annex C scale; for
    the seated posture the health value (highest k a_w, k = 1.4 horizontal, 7.2.3) and the health
    VDV are classified by the Annex B caution zone for ``exposure_time``; with a z axis, the
    Wf-weighted motion sickness dose value (9.2.2) is added. Where a seated translational axis
    fails the basic-method check (crest factor > 9, MTVV or VDV ratio; 6.2.1, 6.3.3), the ISO
    2631-5 spinal dose (:func:`roadload.comfort.spinal_dose`: S_ed over the x, y, z axes
    present, and the 2018 vertical daily dose) is reported in ``spinal`` next to the VDV; it is
    None otherwise.

    Parameters
    ----------
    sig : Signal
        Accelerations in m/s^2 (rotational axes in rad/s^2).
    axes : mapping axis -> channel
        e.g. ``{"x": "ax", "y": "ay", "z": "az"}``; axes from ``x y z rx ry rz``.
    posture : str
        A key of :data:`POSTURES`.
    tau : float
        Running r.m.s. integration time in s (1 s recommended by 6.3.1).
    exposure_time : float
        Daily exposure in s for the health zone (default 8 h).
    remove_mean : bool
        Subtract each channel's mean before weighting: gravity and sensor offset are not
        vibration, and the causal weighting would turn them into a start-up transient.
    """
    rules = _rules(sig, axes, posture)
    factor = upsample_factor(sig.rate, [rules[a].weighting for a in axes] + (["Wf"] if "z" in axes else []))
    columns = {}
    for channel in axes.values():
        x = np.array(sig[channel])  # contiguous copy
        columns[channel] = x - x.mean() if remove_mean else x
    results: dict[str, AxisResult] = {}
    running: dict[str, np.ndarray] = {}
    for axis, channel in axes.items():
        rule = rules[axis]
        aw_t, rate = apply_weighting(columns[channel], rule.weighting, sig.rate, factor)
        run = _m.running_rms(aw_t, rate, tau)
        running[axis] = run
        aw = _m.rms(aw_t)
        peak = float(np.max(np.abs(aw_t)))
        axis_vdv = _m.vdv(aw_t, rate)
        axis_mtvv = float(np.max(run))
        check = None
        if aw > 0.0:
            duration = aw_t.size / rate
            check = _m.BasicMethodCheck(peak / aw, axis_mtvv / aw, axis_vdv / (aw * duration**0.25))
        results[axis] = AxisResult(
            channel=channel, weighting=rule.weighting, k_comfort=rule.k_comfort, k_health=rule.k_health,
            aw=aw, peak=peak, crest_factor=check.crest_factor if check else 0.0,
            mtvv=axis_mtvv, mtvv_exponential=_m.mtvv(aw_t, rate, tau, "exponential"), vdv=axis_vdv,
            basic_method_sufficient=check.sufficient if check else True,
            exceeded=check.exceeded if check else (),
        )
    comfort = [(r.k_comfort, r) for r in results.values() if r.k_comfort is not None]
    a_v = math.sqrt(sum((k * r.aw) ** 2 for k, r in comfort))
    vdv_total = sum((k * r.vdv) ** 4 for k, r in comfort) ** 0.25
    health = {a: r.k_health * r.aw for a, r in results.items() if r.k_health is not None}
    health_axis = max(health, key=health.get) if health else None
    health_value = health[health_axis] if health else None
    health_vdv = max((r.k_health * r.vdv for r in results.values() if r.k_health is not None), default=None)
    msdv_z = None
    if "z" in axes:
        wf, wf_rate = apply_weighting(columns[axes["z"]], "Wf", sig.rate, factor)
        msdv_z = _m.msdv(wf, wf_rate)
    spinal = None
    translational = {a: axes[a] for a in ("x", "y", "z") if a in axes}
    if posture == "seated" and any(not results[a].basic_method_sufficient for a in translational):
        spinal = spinal_dose(sig, translational, exposure_time, remove_mean)
    return ComfortResult(
        posture=posture, duration=sig.duration, axes=results,
        vibration_total_value=a_v, vdv_total=vdv_total, comfort_reaction=comfort_reaction(a_v),
        health_value=health_value, health_axis=health_axis,
        health_vector_sum=math.sqrt(sum(v * v for v in health.values())) if health else None,
        health_zone=health_guidance_zone(health_value, exposure_time) if health else None,
        health_zone_b2=health_guidance_zone(health_value, exposure_time, "B.2") if health else None,
        health_zone_vdv=health_guidance_zone(health_vdv, equation="VDV") if health else None,
        msdv_z=msdv_z, running=running, rate=rate, t0=sig.t0, spinal=spinal,
    )


def _rules(sig: Signal, axes: Mapping[str, str], posture: str) -> dict[str, AxisRule]:
    if posture not in POSTURES:
        raise InputError(f"unknown posture {posture!r}; known: {', '.join(POSTURES)}")
    if not axes:
        raise InputError("evaluate() needs at least one axis -> channel pair, e.g. {'z': 'az'}")
    table = POSTURES[posture]
    rules = {}
    for axis, channel in axes.items():
        if axis not in table:
            raise InputError(f"axis {axis!r} is not assessed for posture {posture!r}; "
                             f"accepted: {', '.join(table)}")
        if channel not in sig:
            raise InputError(f"channel {channel!r} (axis {axis}) is not in the signal; "
                             f"channels: {list(sig.names)}")
        need = "rad/s^2" if axis.startswith("r") else "m/s^2"
        if sig.unit(channel) != need:
            raise InputError(f"channel {channel!r} (axis {axis}) is in {sig.unit(channel)!r}; "
                             f"axis {axis} needs {need}")
        rules[axis] = table[axis]
    if len(set(axes.values())) != len(axes):
        raise InputError(f"each axis needs its own channel; got {dict(axes)}")
    return rules
