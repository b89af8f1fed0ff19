"""Metrics of a frequency-weighted acceleration history a_w(t) (ISO 2631-1:1997 clause 6).

All functions take a 1-D array of weighted acceleration (m/s^2) and its sample rate (Hz);
integrals over time are rectangle sums (sum * dt), exact for the sampled signal.

- :func:`rms` weighted r.m.s. a_w, clause 6.1 eq. (1),
- :func:`running_rms` linear (clause 6.3.1 eq. (2)) or exponential (note to 6.3.1 eq. (3)),
- :func:`mtvv` maximum transient vibration value, clause 6.3.1 eq. (4),
- :func:`vdv` fourth-power vibration dose value, clause 6.3.2 eq. (5),
- :func:`msdv` motion sickness dose value (Wf-weighted), clause 9.2.2,
- :func:`crest_factor` peak / a_w, clause 6.2.1, and :func:`basic_method_check`, the rules of
  6.2.1 and 6.3.3 that say when a_w alone is not enough.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from roadload._validation import sampled
from roadload.errors import InputError

#: Clause 6.2.1: the basic (r.m.s.) method is normally enough up to this crest factor.
CREST_FACTOR_LIMIT = 9.0
#: Clause 6.3.3: additional methods are recommended when MTVV / a_w exceeds this.
MTVV_RATIO_LIMIT = 1.5
#: Clause 6.3.3: ... or when VDV / (a_w T^(1/4)) exceeds this.
VDV_RATIO_LIMIT = 1.75


def rms(x) -> float:
    """Weighted r.m.s. a_w = (1/T int a_w^2 dt)^(1/2), ISO 2631-1 clause 6.1 eq. (1). m/s^2.

    Parameters
    ----------
    x : array_like of float
        Weighted acceleration history a_w(t), m/s^2, shape ``(n,)``.
    """
    x = np.asarray(x, dtype=float)
    scale = float(np.max(np.abs(x))) if x.size else 0.0
    if scale == 0.0 or not np.isfinite(scale):
        return float(np.sqrt(np.dot(x, x) / x.size))
    # scaled by the peak, as vdv: the square of a tiny value (1e-160) is subnormal and loses its digits
    y = x / scale
    return float(scale * np.sqrt(np.dot(y, y) / x.size))


@njit(cache=True)
def _running_rms_linear(x, n):
    out = np.empty(x.size)
    acc = 0.0
    for i in range(x.size):
        acc += x[i] * x[i]
        if i >= n:
            acc -= x[i - n] * x[i - n]
        if (i & 0xFFFF) == 0 and i >= n:  # re-sum now and then: no drift of the running sum
            acc = 0.0
            for j in range(i - n + 1, i + 1):
                acc += x[j] * x[j]
        out[i] = math.sqrt(max(acc, 0.0) / n)
    return out


@njit(cache=True)
def _running_rms_exponential(x, alpha):
    out = np.empty(x.size)
    acc = 0.0
    for i in range(x.size):
        acc = alpha * acc + (1.0 - alpha) * x[i] * x[i]
        out[i] = math.sqrt(acc)
    return out


@njit(cache=True)
def _fourth_power_sum(x, scale):
    acc = 0.0
    for i in range(x.size):
        v = x[i] / scale
        v *= v
        acc += v * v
    return acc


def running_rms(x, rate: float, tau: float = 1.0, method: str = "linear") -> np.ndarray:
    """Running r.m.s. of a_w(t) with integration time ``tau`` (s), ISO 2631-1 clause 6.3.1.

    ``linear``: a_w(t0) = (1/tau int_{t0-tau}^{t0} a_w^2 dt)^(1/2), eq. (2): a moving window of
    round(tau * rate) samples; before the first full window the missing samples count as zero.
    ``exponential``: a_w(t0) = (1/tau int_{-inf}^{t0} a_w^2 exp((t - t0)/tau) dt)^(1/2), eq. (3),
    as the first-order recursion m[n] = alpha m[n-1] + (1 - alpha) a_w[n]^2 with
    alpha = exp(-1/(tau rate)), whose step response 1 - exp(-t/tau) is exact at the samples.
    tau = 1 s is the standard's recommendation (and [Rehnberg2008] ch. 3: the 1 s running r.m.s. matches
    the felt severity of isolated shocks).

    Parameters
    ----------
    x : array_like of float
        Weighted acceleration history a_w(t), m/s^2, shape ``(n,)``.
    rate : float
        Sample rate, Hz.
    tau : float
        Integration time, s (> 0).
    method : {'linear', 'exponential'}
        Moving window, eq. (2), or exponential averaging, eq. (3).

    Returns
    -------
    numpy.ndarray
        The running r.m.s. in m/s^2, one value per sample.
    """
    x = sampled(x, rate, "weighted acceleration")
    if not (math.isfinite(tau) and tau > 0.0):
        raise InputError(f"integration time tau must be > 0 s; got {tau}")
    x = np.ascontiguousarray(x)
    if method == "linear":
        return _running_rms_linear(x, max(1, int(round(tau * rate))))
    if method == "exponential":
        return _running_rms_exponential(x, math.exp(-1.0 / (tau * rate)))
    raise InputError(f"running r.m.s. method must be 'linear' or 'exponential'; got {method!r}")


def mtvv(x, rate: float, tau: float = 1.0, method: str = "linear") -> float:
    """Maximum transient vibration value max_t0 a_w(t0), ISO 2631-1 clause 6.3.1 eq. (4). m/s^2.

    Parameters
    ----------
    x : array_like of float
        Weighted acceleration history a_w(t), m/s^2, shape ``(n,)``.
    rate : float
        Sample rate, Hz.
    tau : float
        Integration time of the running r.m.s., s (> 0; the standard recommends 1 s).
    method : {'linear', 'exponential'}
        The running r.m.s. of :func:`running_rms`.
    """
    return float(np.max(running_rms(x, rate, tau, method)))


def vdv(x, rate: float) -> float:
    """Fourth-power vibration dose value (int a_w^4 dt)^(1/4), clause 6.3.2 eq. (5). m/s^1.75.

    Parameters
    ----------
    x : array_like of float
        Weighted acceleration history a_w(t), m/s^2, shape ``(n,)``.
    rate : float
        Sample rate, Hz.
    """
    x = sampled(x, rate, "weighted acceleration")
    scale = float(np.max(np.abs(x)))
    if scale == 0.0:
        return 0.0
    # scaled by the peak so that the fourth power neither under- nor overflows
    return float(scale * (_fourth_power_sum(np.ascontiguousarray(x), scale) / rate) ** 0.25)


def msdv(x, rate: float) -> float:
    """Motion sickness dose value (int a_w^2 dt)^(1/2) of the Wf-weighted vertical acceleration,
    ISO 2631-1 clause 9.2.2. m/s^1.5.

    Parameters
    ----------
    x : array_like of float
        Wf-weighted vertical acceleration history, m/s^2, shape ``(n,)``.
    rate : float
        Sample rate, Hz.
    """
    x = sampled(x, rate, "weighted acceleration")
    return float(np.sqrt(np.dot(x, x) / rate))


def crest_factor(x) -> float:
    """Crest factor ``max |a_w(t)| / a_w``, ISO 2631-1 clause 6.2.1 (dimensionless).

    Parameters
    ----------
    x : array_like of float
        Weighted acceleration history a_w(t), m/s^2, shape ``(n,)``; not all zero.
    """
    x = np.asarray(x, dtype=float)
    value = rms(x)
    if value == 0.0:
        raise InputError("crest factor of an all-zero signal is undefined")
    return float(np.max(np.abs(x)) / value)


@dataclass(frozen=True)
class BasicMethodCheck:
    """The ISO 2631-1 indicators of whether a_w alone describes the vibration.

    ``crest_factor`` > 9 (clause 6.2.1), ``mtvv_ratio`` = MTVV / a_w > 1.5 or ``vdv_ratio`` =
    VDV / (a_w T^(1/4)) > 1.75 (clause 6.3.3, eq. (6) and (7)) each say the running r.m.s. / VDV
    must be reported too. ``sufficient`` is True when none of them is exceeded.
    """

    crest_factor: float
    mtvv_ratio: float
    vdv_ratio: float

    @property
    def exceeded(self) -> tuple[str, ...]:
        out = []
        if self.crest_factor > CREST_FACTOR_LIMIT:
            out.append("crest_factor")
        if self.mtvv_ratio > MTVV_RATIO_LIMIT:
            out.append("mtvv_ratio")
        if self.vdv_ratio > VDV_RATIO_LIMIT:
            out.append("vdv_ratio")
        return tuple(out)

    @property
    def sufficient(self) -> bool:
        return not self.exceeded


def basic_method_check(x, rate: float, tau: float = 1.0) -> BasicMethodCheck:
    """Crest factor, MTVV / a_w and VDV / (a_w T^(1/4)) of a_w(t) (ISO 2631-1 6.2.1, 6.3.3).

    Parameters
    ----------
    x : array_like of float
        Weighted acceleration history a_w(t), m/s^2, shape ``(n,)``; not all zero.
    rate : float
        Sample rate, Hz.
    tau : float
        Integration time of the running r.m.s. behind MTVV, s.
    """
    x = sampled(x, rate, "weighted acceleration")
    aw = rms(x)
    if aw == 0.0:
        raise InputError("the weighted acceleration is zero throughout; no ratio is defined")
    duration = x.size / rate
    return BasicMethodCheck(
        crest_factor=crest_factor(x),
        mtvv_ratio=mtvv(x, rate, tau) / aw,
        vdv_ratio=vdv(x, rate) / (aw * duration**0.25),
    )
