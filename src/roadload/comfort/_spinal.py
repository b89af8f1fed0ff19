"""ISO 2631-5 spinal dose for repeated shocks (seated person): acceleration dose, daily dose,
equivalent static compressive stress S_ed and the R factor (the 2004 method), and the vertical
daily dose, compressive stress, R and injury probability of the 2018 revision.

ISO 2631-5:2004 (three axes; the route [Rehnberg2008] ch. 3 names):

- peaks A_ik of the spinal response (:mod:`roadload.comfort._spine_models`) between consecutive
  zero crossings: for x and y the largest magnitude of every half cycle, for z the positive
  (compressive) half cycles only;
- acceleration dose D_k = (sum_i A_ik^6)^(1/6) per axis, daily dose
  D_kd = D_k (t_d / t_m)^(1/6) for a daily exposure t_d and a measured duration t_m;
- S_ed = (sum_k (m_k D_kd)^6)^(1/6) with m_x = 0.015, m_y = 0.035, m_z = 0.032 MPa/(m/s^2);
- R = [sum_{i=1..n} (S_ed N^(1/6) / (S_ui - c))^6]^(1/6), S_ui = 6.75 - 0.066 (b + i) MPa the
  ultimate strength at age b + i, c = 0.25 MPa the static stress, N exposure days per year, n years.

Sources found (no copy of the standard): the m_k factors and the sixth-power combination in
projectchrono/chrono ``src/chrono/utils/ChFilters.cpp`` (``ChISO2631_Shock_SeatCushionLogger``,
whose header comment also gives the guidance S_ed < 0.5 MPa low and > 0.8 MPa high probability of
a severe health effect: :data:`SED_GUIDANCE`); the daily-dose scaling, S_ui, c and R in an
independent Python script of the code corpus (a seat-pad S_ed calculator, untitled, same m_k).
The R-factor guidance values of the 2004 standard were not found in a source and are not used.
Chrono's ``GetSe()`` takes the peaks of the resampled seat input rather than of the model outputs
(``CalcPeaks(m_inp_x, ...)``), so its S_ed values are not those of this method and are not used
as a reference; only its coefficients and factors are.

ISO 2631-5:2018 (vertical only; clause 4 neglects x and y): D_z = 1.07 (sum A_zi^6)^(1/6) over
the positive peaks of the Formula 2 response (Formula 3), D_zd = D_z (t_d / t_m)^(1/6)
(Formula 4), S_d = m_z D_zd with m_z = 0.029 (male) or 0.025 (female) MPa/(m/s^2) (C.1),
R = [sum_{i=0..n-1} (S_d N^(1/6) / (S_u,i - S_stat))^6]^(1/6), S_u,i = 6.75 - S_age (b + i),
S_age = 0.052 (male) / 0.039 (female) MPa/year, S_stat = 9.81 m_z (C.3, C.4), and
P = 1 - exp(-(R/alpha)^beta) with (alpha, beta) = (1.613, 2.799) male, (0.959, 3.709) female
(C.5, Table C.1). Constants as transcribed in jmrplens/phonometry
``src/phonometry/vibration/multiple_shock_vibration.py``; the index i = 0..n-1 is the one that
reproduces the standard's male worked example (R = 1.22, P = 0.37; tests).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numba import njit

from roadload.comfort import _spine_models as _models
from roadload.errors import InputError
from roadload.signals import Signal

#: ISO 2631-5:2004 factors m_k converting the daily dose D_kd (m/s^2) to stress (MPa).
M_FACTORS = {"x": 0.015, "y": 0.035, "z": 0.032}
#: S_ed guidance (MPa): below the first a low, above the second a high probability of an adverse
#: health effect (projectchrono/chrono ChFilters.h, ChISO2631_Shock_SeatCushionLogger::GetSe).
SED_GUIDANCE = (0.5, 0.8)
#: ISO 2631-5:2004 R factor: ultimate strength 6.75 - 0.066 (b + i) MPa, static stress 0.25 MPa.
STRENGTH_2004 = (6.75, 0.066)
STATIC_STRESS_2004 = 0.25

#: ISO 2631-5:2018 Formula 3 amplitude factor, Annex C (m_z MPa/(m/s^2), S_age MPa/year, alpha, beta).
DOSE_FACTOR_2018 = 1.07
ANNEX_C_2018 = {"male": (0.029, 0.052, 1.613, 2.799), "female": (0.025, 0.039, 0.959, 3.709)}
_GRAVITY_2018 = 9.81
_STRENGTH_2018 = 6.75


@njit(cache=True)
def _half_cycle_peaks(x, positive_only):
    out = np.empty(x.size)
    count = 0
    current = 0.0
    sign = 0
    for i in range(x.size):
        v = x[i]
        s = 1 if v > 0.0 else (-1 if v < 0.0 else 0)
        if s == 0:
            continue
        if s != sign:
            if sign != 0 and (sign > 0 or not positive_only):
                out[count] = current
                count += 1
            sign = s
            current = 0.0
        if abs(v) > current:
            current = abs(v)
    if sign != 0 and (sign > 0 or not positive_only):
        out[count] = current
        count += 1
    return out[:count]


def response_peaks(response, positive_only: bool) -> np.ndarray:
    """Peak magnitudes of a spinal response between consecutive zero crossings (m/s^2).

    ``positive_only`` keeps the compressive half cycles only (ISO 2631-5 z axis); otherwise every
    half cycle gives the magnitude of its extreme (2004 x and y axes). Exact zeros belong to no
    half cycle.
    """
    x = np.asarray(response, dtype=float)
    if x.ndim != 1 or not np.all(np.isfinite(x)):
        raise InputError("spinal response must be a finite 1-D array")
    return _half_cycle_peaks(np.ascontiguousarray(x), positive_only)


def acceleration_dose(peaks) -> float:
    """Acceleration dose D = (sum A_i^6)^(1/6) of response peaks A_i (m/s^2), ISO 2631-5:2004."""
    p = np.abs(np.asarray(peaks, dtype=float))
    if p.size == 0:
        return 0.0
    top = float(p.max())
    if top == 0.0:
        return 0.0
    return top * float(np.sum((p / top) ** 6)) ** (1.0 / 6.0)  # scaled: no overflow of A^6


def daily_dose(dose: float, measured: float, exposure: float) -> float:
    """Daily dose D_d = D (t_d / t_m)^(1/6): a dose measured over ``measured`` s, repeated over a
    daily exposure of ``exposure`` s (ISO 2631-5:2004; :2018 Formula 4)."""
    if not (measured > 0.0 and exposure > 0.0):
        raise InputError(f"measured duration and daily exposure must be > 0 s; got {measured}, {exposure}")
    return float(dose) * (exposure / measured) ** (1.0 / 6.0)


def equivalent_static_stress(daily_doses: Mapping[str, float]) -> float:
    """S_ed = (sum_k (m_k D_kd)^6)^(1/6) in MPa over the axes given (ISO 2631-5:2004).

    Parameters
    ----------
    daily_doses : mapping of str to float
        Daily dose D_kd per axis, m/s^2, keyed by ``'x'``, ``'y'`` and/or ``'z'``.
    """
    unknown = set(daily_doses) - set(M_FACTORS)
    if unknown or not daily_doses:
        raise InputError(f"daily doses need axes from x, y, z; got {sorted(daily_doses)}")
    return sum((M_FACTORS[k] * d) ** 6 for k, d in daily_doses.items()) ** (1.0 / 6.0)


def r_factor_2004(sed: float, days_per_year: float, years: int, start_age: float) -> float:
    """ISO 2631-5:2004 R = [sum_{i=1..n} (S_ed N^(1/6) / (S_ui - c))^6]^(1/6),
    S_ui = 6.75 - 0.066 (b + i) MPa, c = 0.25 MPa; ``start_age`` b in years."""
    strength = _strength(STRENGTH_2004[0], STRENGTH_2004[1], start_age + np.arange(1, _years(years) + 1),
                         STATIC_STRESS_2004)
    return float(np.sum((sed * _days(days_per_year) ** (1.0 / 6.0) / strength) ** 6) ** (1.0 / 6.0))


@dataclass(frozen=True)
class VerticalRisk2018:
    """ISO 2631-5:2018 Annex C assessment of a vertical daily dose."""

    daily_dose: float        # D_zd, m/s^2
    compressive_stress: float  # S_d, MPa
    r: float
    probability: float       # of a lumbar injury, 0-1


def vertical_risk_2018(daily_dose_z: float, days_per_year: float, years: int, start_age: float,
                       sex: str = "male") -> VerticalRisk2018:
    """ISO 2631-5:2018 Annex C: S_d = m_z D_zd (C.1), R (C.3, C.4) and P(R) (C.5)."""
    if sex not in ANNEX_C_2018:
        raise InputError(f"sex must be 'male' or 'female' (Annex C has those two tables); got {sex!r}")
    mz, s_age, alpha, beta = ANNEX_C_2018[sex]
    sd = mz * daily_dose_z
    strength = _strength(_STRENGTH_2018, s_age, start_age + np.arange(_years(years)), _GRAVITY_2018 * mz)
    r = float(np.sum((sd * _days(days_per_year) ** (1.0 / 6.0) / strength) ** 6) ** (1.0 / 6.0))
    return VerticalRisk2018(daily_dose_z, sd, r, 1.0 - math.exp(-((r / alpha) ** beta)))


def _years(years) -> int:
    if int(years) != years or years < 1:
        raise InputError(f"exposure years must be a whole number >= 1; got {years}")
    return int(years)


def _days(days) -> float:
    if not (math.isfinite(days) and days > 0.0):
        raise InputError(f"exposure days per year must be > 0; got {days}")
    return float(days)


def _strength(intercept, slope, ages, static) -> np.ndarray:
    margin = intercept - slope * ages - static
    if np.any(margin <= 0.0):
        raise InputError(f"the spine's ultimate strength falls below the static stress by age "
                         f"{float(ages[np.argmax(margin <= 0.0)])}: the model is not valid that far")
    return margin


@dataclass(frozen=True)
class SpinalDose:
    """ISO 2631-5 result of :func:`spinal_dose` (doses m/s^2, stresses MPa).

    Attributes
    ----------
    measured_duration : float
        Duration t_m of the record, s.
    exposure_time : float
        Daily exposure t_d, s.
    dose : dict of str to float
        Acceleration dose D_k per axis, m/s^2 (2004 models).
    daily_dose : dict of str to float
        Daily dose D_kd per axis, m/s^2.
    peaks : dict of str to int
        Number of response peaks per axis.
    sed : float
        Equivalent static compression stress S_ed over the axes measured, MPa.
    sed_axes : tuple of str
        The axes that entered ``sed``.
    sed_verdict : {'low', 'moderate', 'high'}
        Probability of an adverse health effect: below 0.5 MPa low, above 0.8 MPa high.
    daily_dose_z_2018 : float or None
        Vertical daily dose D_zd of ISO 2631-5:2018 (with its factor 1.07), m/s^2; None without z.
    compressive_stress_z_2018 : float or None
        Daily compressive stress S_d = 0.029 D_zd (male, Annex C of the 2018 revision), MPa.
    """

    measured_duration: float            # t_m, s
    exposure_time: float                # t_d, s
    dose: dict[str, float]              # D_k, 2004 models
    daily_dose: dict[str, float]        # D_kd
    peaks: dict[str, int]               # number of response peaks per axis
    sed: float                          # S_ed over the axes measured
    sed_axes: tuple[str, ...]
    sed_verdict: str                    # 'low' (< 0.5), 'moderate', 'high' (> 0.8 MPa)
    daily_dose_z_2018: float | None     # D_zd of ISO 2631-5:2018 (with its factor 1.07)
    compressive_stress_z_2018: float | None  # S_d = 0.029 D_zd (male, Annex C)


def spinal_dose(sig: Signal, axes: Mapping[str, str], exposure_time: float = 8.0 * 3600.0,
                remove_mean: bool = True) -> SpinalDose:
    """ISO 2631-5 spinal dose of seat accelerations (seated person, axes x, y, z).

    Parameters
    ----------
    sig : Signal
        Seat-surface accelerations in m/s^2 (ISO 8855 axes: z up, upward seat acceleration
        compresses the spine).
    axes : mapping axis -> channel
        A subset of ``{"x": ..., "y": ..., "z": ...}``.
    exposure_time : float
        Daily exposure t_d in s; the record is its measured duration t_m.
    remove_mean : bool
        Subtract each channel's mean (gravity and offsets are not shocks).
    """
    rules = {k: v for k, v in axes.items()}
    if not rules or set(rules) - set(M_FACTORS):
        raise InputError(f"spinal dose needs axes from x, y, z; got {sorted(axes)}")
    for axis, channel in rules.items():
        if channel not in sig:
            raise InputError(f"channel {channel!r} (axis {axis}) is not in the signal; channels: {list(sig.names)}")
        if sig.unit(channel) != "m/s^2":
            raise InputError(f"channel {channel!r} (axis {axis}) is in {sig.unit(channel)!r}; needs m/s^2")
    if not (math.isfinite(exposure_time) and exposure_time > 0.0):
        raise InputError(f"daily exposure time must be > 0 s; got {exposure_time}")
    measured = sig.n_samples / sig.rate
    dose, daily, counts = {}, {}, {}
    dzd_2018 = None
    for axis, channel in rules.items():
        a = np.array(sig[channel])
        if remove_mean:
            a = a - a.mean()
        if axis == "z":
            response, _ = _models.vertical_response_rnn(a, sig.rate)
            peaks = response_peaks(response, positive_only=True)
            peaks_2018 = response_peaks(_models.vertical_response_2018(a, sig.rate), positive_only=True)
            dzd_2018 = daily_dose(DOSE_FACTOR_2018 * acceleration_dose(peaks_2018), measured, exposure_time)
        else:
            response, _ = _models.horizontal_response(a, sig.rate)
            peaks = response_peaks(response, positive_only=False)
        dose[axis] = acceleration_dose(peaks)
        daily[axis] = daily_dose(dose[axis], measured, exposure_time)
        counts[axis] = int(peaks.size)
    sed = equivalent_static_stress(daily)
    lo, hi = SED_GUIDANCE
    return SpinalDose(
        measured_duration=measured, exposure_time=exposure_time, dose=dose, daily_dose=daily, peaks=counts,
        sed=sed, sed_axes=tuple(daily), sed_verdict="low" if sed < lo else ("high" if sed > hi else "moderate"),
        daily_dose_z_2018=dzd_2018,
        compressive_stress_z_2018=None if dzd_2018 is None else ANNEX_C_2018["male"][0] * dzd_2018,
    )
