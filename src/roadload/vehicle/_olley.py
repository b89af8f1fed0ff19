"""Olley's ride-frequency rules as a check (Rehnberg2008, section 4.1).

The rules as the thesis states them (after Gillespie):

1. ``max_frequency``: no body frequency (bounce, pitch, and roll when given) above 1.3 Hz;
2. ``min_frequency``: none below 0.3 Hz (motion sickness, [Rehnberg2008] figure 4);
3. ``pitch_bounce_ratio``: bounce and pitch frequencies close, relative difference
   |f_p - f_b| / min(f_p, f_b) no greater than 20 %;
4. ``roll_close``: the roll frequency close to bounce and pitch (within 20 % of each), when given;
5. ``flat_ride``: the front end frequency lower than the rear end (stiffer rear suspension,
   figure 9), when the end frequencies are given.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from roadload.errors import InputError

__all__ = ["OlleyRule", "olley_check", "MAX_FREQUENCY", "MIN_FREQUENCY", "MAX_RELATIVE_DIFFERENCE"]

MAX_FREQUENCY = 1.3  # Hz
MIN_FREQUENCY = 0.3  # Hz
MAX_RELATIVE_DIFFERENCE = 0.20


@dataclass(frozen=True)
class OlleyRule:
    """Outcome of one rule: ``value`` compared with ``limit``; ``passed`` True when it holds.

    Attributes
    ----------
    name : str
        The rule (``max_frequency``, ``min_frequency``, ``pitch_bounce_ratio``, ``roll_close``, ``flat_ride``).
    passed : bool
        Whether the rule holds.
    value : float
        The value checked: a frequency (Hz), a relative difference or the front/rear frequency ratio.
    limit : float
        The limit it is checked against, in the unit of ``value``.
    description : str
        The rule in words.
    """

    name: str
    passed: bool
    value: float
    limit: float
    description: str


def _relative_difference(f1: float, f2: float) -> float:
    return abs(f1 - f2) / min(f1, f2)


def olley_check(
    bounce_frequency: float,
    pitch_frequency: float,
    *,
    front_frequency: float | None = None,
    rear_frequency: float | None = None,
    roll_frequency: float | None = None,
) -> list[OlleyRule]:
    """Check body frequencies (Hz) against Olley's rules; one :class:`OlleyRule` per rule.

    Rules that need a frequency not given (roll, front/rear) are left out of the list.

    Parameters
    ----------
    bounce_frequency : float
        Body bounce frequency, Hz (> 0).
    pitch_frequency : float
        Body pitch frequency, Hz (> 0).
    front_frequency : float, optional
        Front-end ride frequency, Hz; give it with ``rear_frequency`` to check the flat-ride rule.
    rear_frequency : float, optional
        Rear-end ride frequency, Hz; give it with ``front_frequency``.
    roll_frequency : float, optional
        Body roll frequency, Hz; given, it enters the limits and the roll rule.
    """
    given = {"bounce_frequency": bounce_frequency, "pitch_frequency": pitch_frequency}
    for name, value in (
        ("front_frequency", front_frequency),
        ("rear_frequency", rear_frequency),
        ("roll_frequency", roll_frequency),
    ):
        if value is not None:
            given[name] = value
    for name, value in given.items():
        if not (np.isfinite(value) and value > 0.0):
            raise InputError(f"olley_check: {name} must be a positive frequency in Hz, got {value!r}")
    if (front_frequency is None) != (rear_frequency is None):
        raise InputError("olley_check: give both front_frequency and rear_frequency, or neither")

    body = [bounce_frequency, pitch_frequency] + ([roll_frequency] if roll_frequency is not None else [])
    highest, lowest = max(body), min(body)
    rules = [
        OlleyRule(
            "max_frequency",
            highest <= MAX_FREQUENCY,
            highest,
            MAX_FREQUENCY,
            "no body frequency above 1.3 Hz (vibration isolation)",
        ),
        OlleyRule(
            "min_frequency",
            lowest >= MIN_FREQUENCY,
            lowest,
            MIN_FREQUENCY,
            "no body frequency below 0.3 Hz (motion sickness)",
        ),
    ]
    diff = _relative_difference(bounce_frequency, pitch_frequency)
    rules.append(
        OlleyRule(
            "pitch_bounce_ratio",
            diff <= MAX_RELATIVE_DIFFERENCE,
            diff,
            MAX_RELATIVE_DIFFERENCE,
            "bounce and pitch frequencies within 20 % of each other",
        )
    )
    if roll_frequency is not None:
        diff_roll = max(
            _relative_difference(roll_frequency, bounce_frequency),
            _relative_difference(roll_frequency, pitch_frequency),
        )
        rules.append(
            OlleyRule(
                "roll_close",
                diff_roll <= MAX_RELATIVE_DIFFERENCE,
                diff_roll,
                MAX_RELATIVE_DIFFERENCE,
                "roll frequency within 20 % of bounce and pitch",
            )
        )
    if front_frequency is not None:
        ratio = front_frequency / rear_frequency
        rules.append(
            OlleyRule(
                "flat_ride",
                ratio < 1.0,
                ratio,
                1.0,
                "front end frequency below the rear (flat ride: stiffer rear suspension)",
            )
        )
    return rules
