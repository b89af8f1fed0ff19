"""The one set of input checks, done once at the door (as scikit-learn does): every stage may use
them, they use no stage. Each raises :class:`~roadload.errors.InputError` saying what was wrong,
where (the argument's name, the sample index) and what would be accepted, and returns the checked
value in the type the caller computes with.
"""

from __future__ import annotations

import math

import numpy as np

from roadload.errors import InputError


def _prefix(owner: str | None) -> str:
    return f"{owner}: " if owner else ""


def positive(value, name: str, unit: str | None = None, owner: str | None = None) -> float:
    """``value`` as a float that is finite and > 0.

    Parameters
    ----------
    value : float
        The value to check.
    name : str
        The argument's name, in the message.
    unit : str, optional
        The unit the value is in (e.g. ``"m"``), in the message.
    owner : str, optional
        The class or function the value is given to, in the message.

    Returns
    -------
    float
        The value.
    """
    unit_text = f" of {unit}" if unit else ""
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = math.nan
    if not (math.isfinite(number) and number > 0.0):
        raise InputError(f"{_prefix(owner)}{name} must be a positive finite number{unit_text}; got {value!r}")
    return number


def non_negative(value, name: str, unit: str | None = None, owner: str | None = None) -> float:
    """``value`` as a float that is finite and >= 0.

    Parameters
    ----------
    value : float
        The value to check.
    name : str
        The argument's name, in the message.
    unit : str, optional
        The unit the value is in, in the message.
    owner : str, optional
        The class or function the value is given to, in the message.

    Returns
    -------
    float
        The value.
    """
    unit_text = f" (in {unit})" if unit else ""
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = math.nan
    if not (math.isfinite(number) and number >= 0.0):
        raise InputError(f"{_prefix(owner)}{name} must be a finite number >= 0{unit_text}; got {value!r}")
    return number


def check_positive(owner: str, **values: float) -> None:
    """:func:`positive` for each keyword (``check_positive("HalfCar", mass=m, speed=v)``).

    Parameters
    ----------
    owner : str
        The class or function the values are given to, in the message.
    **values : float
        The values by argument name.
    """
    for name, value in values.items():
        positive(value, name, owner=owner)


def check_non_negative(owner: str, **values: float) -> None:
    """:func:`non_negative` for each keyword.

    Parameters
    ----------
    owner : str
        The class or function the values are given to, in the message.
    **values : float
        The values by argument name.
    """
    for name, value in values.items():
        non_negative(value, name, owner=owner)


def positive_int(value, name: str, minimum: int = 1) -> int:
    """``value`` as an int >= ``minimum`` (a bool is not an integer here).

    Parameters
    ----------
    value : int
        The value to check.
    name : str
        The argument's name, in the message.
    minimum : int
        The smallest accepted value.

    Returns
    -------
    int
        The value.
    """
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise InputError(f"{name} must be an integer >= {minimum}; got {value!r}")
    return int(value)


def sample_rate(rate) -> float:
    """A sample rate in Hz that is finite and > 0.

    Parameters
    ----------
    rate : float
        The sample rate, Hz.

    Returns
    -------
    float
        The rate, Hz.
    """
    try:
        number = float(rate)
    except (TypeError, ValueError):
        number = math.nan
    if not (math.isfinite(number) and number > 0.0):
        raise InputError(f"sample rate must be a positive number of Hz; got {rate}")
    return number


def sampled(x, rate, name: str = "signal", min_samples: int = 1) -> np.ndarray:
    """A 1-D array of finite samples and its positive sample rate, checked together.

    Parameters
    ----------
    x : array_like (n,)
        The samples.
    rate : float
        The sample rate, Hz.
    name : str
        What the samples are (``"weighted acceleration"``), in the message.
    min_samples : int
        The fewest samples the caller can work with.

    Returns
    -------
    ndarray (n,)
        The samples as floats.
    """
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or x.size < min_samples:
        at_least = "non-empty" if min_samples <= 1 else f"at least {min_samples}-sample"
        raise InputError(f"{name} must be a {at_least} 1-D array; got shape {x.shape}")
    finite = np.isfinite(x)
    if not finite.all():
        raise InputError(f"{name} has a non-finite value at sample {int(np.flatnonzero(~finite)[0])}")
    sample_rate(rate)
    return x


def positive_frequency(value, name: str, rate: float) -> float:
    """A cut-off in Hz that is finite, > 0 and below the Nyquist frequency ``rate / 2``.

    Parameters
    ----------
    value : float
        The frequency, Hz.
    name : str
        The argument's name, in the message.
    rate : float
        The sample rate of the signal it applies to, Hz.

    Returns
    -------
    float
        The frequency, Hz.
    """
    try:
        f = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a frequency in Hz; got {value!r}") from None
    nyquist = 0.5 * rate
    if not np.isfinite(f) or f <= 0.0:
        raise InputError(f"{name} must be a positive frequency in Hz; got {value!r}")
    if f >= nyquist:
        raise InputError(
            f"{name} = {f:g} Hz is at or above the Nyquist frequency {nyquist:g} Hz of a signal sampled at "
            f"{rate:g} Hz; choose a cut-off below {nyquist:g} Hz"
        )
    return f
