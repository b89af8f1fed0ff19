"""Unit strings and their conversion to SI, done once at the edge (file readers, job files).

Inside roadload every quantity is SI (m, s, N, kg, rad). A reader meets a unit string per
channel, converts the values with :func:`to_si` and from then on carries the SI unit name.
An unknown unit is an error, never a silent factor of one.
"""

from __future__ import annotations

import numpy as np

from roadload.errors import UnitError

_G0 = 9.80665  # standard gravity, m/s^2 (ISO 80000-3)

# unit -> (factor to SI, SI unit, dimension)
_UNITS: dict[str, tuple[float, str, str]] = {}


def _add(names: tuple[str, ...], factor: float, si: str, dimension: str) -> None:
    for name in names:
        _UNITS[name] = (factor, si, dimension)


_add(("", "1", "-"), 1.0, "1", "dimensionless")
_add(("%",), 0.01, "1", "dimensionless")
_add(("m",), 1.0, "m", "length")
_add(("mm",), 1e-3, "m", "length")
_add(("cm",), 1e-2, "m", "length")
_add(("km",), 1e3, "m", "length")
_add(("um", "µm"), 1e-6, "m", "length")
_add(("in",), 0.0254, "m", "length")
_add(("s",), 1.0, "s", "time")
_add(("ms",), 1e-3, "s", "time")
_add(("m/s",), 1.0, "m/s", "velocity")
_add(("mm/s",), 1e-3, "m/s", "velocity")
_add(("km/h", "kph"), 1.0 / 3.6, "m/s", "velocity")
_add(("m/s^2", "m/s2", "m/s**2", "m s^-2"), 1.0, "m/s^2", "acceleration")
_add(("mm/s^2", "mm/s2"), 1e-3, "m/s^2", "acceleration")
_add(("g", "G"), _G0, "m/s^2", "acceleration")
_add(("N",), 1.0, "N", "force")
_add(("kN",), 1e3, "N", "force")
_add(("daN",), 10.0, "N", "force")
_add(("lbf",), 4.4482216152605, "N", "force")
_add(("N*m", "N.m", "Nm", "N m"), 1.0, "N*m", "moment")
_add(("kN*m", "kN.m", "kNm"), 1e3, "N*m", "moment")
_add(("N*mm", "N.mm", "Nmm"), 1e-3, "N*m", "moment")
_add(("rad",), 1.0, "rad", "angle")
_add(("mrad",), 1e-3, "rad", "angle")
_add(("deg", "°"), np.pi / 180.0, "rad", "angle")
_add(("arcmin",), np.pi / 10800.0, "rad", "angle")
_add(("rad/s",), 1.0, "rad/s", "angular velocity")
_add(("deg/s",), np.pi / 180.0, "rad/s", "angular velocity")
_add(("rad/s^2", "rad/s2"), 1.0, "rad/s^2", "angular acceleration")
_add(("deg/s^2", "deg/s2"), np.pi / 180.0, "rad/s^2", "angular acceleration")
_add(("Pa",), 1.0, "Pa", "stress")
_add(("kPa",), 1e3, "Pa", "stress")
_add(("MPa", "N/mm^2", "N/mm2"), 1e6, "Pa", "stress")
_add(("bar",), 1e5, "Pa", "stress")
_add(("kg",), 1.0, "kg", "mass")
_add(("t",), 1e3, "kg", "mass")
_add(("m/m", "strain"), 1.0, "m/m", "strain")
_add(("ue", "µe", "microstrain", "um/m"), 1e-6, "m/m", "strain")
_add(("V",), 1.0, "V", "voltage")
_add(("mV",), 1e-3, "V", "voltage")
_add(("Hz",), 1.0, "Hz", "frequency")
_add(("N/m",), 1.0, "N/m", "stiffness")
_add(("N/mm",), 1e3, "N/m", "stiffness")
_add(("N*s/m", "Ns/m", "N.s/m"), 1.0, "N*s/m", "damping")


def known_units() -> list[str]:
    """All unit strings roadload accepts, sorted."""
    return sorted(u for u in _UNITS if u)


def normalise(unit: str) -> str:
    """Strip blanks and brackets so that ``'[mm]'`` and ``' mm '`` read as ``'mm'``."""
    return unit.strip().strip("[]()").strip()


def si_unit(unit: str, where: str = "") -> str:
    """The SI unit that values in ``unit`` are converted to."""
    return _lookup(unit, where)[1]


def dimension(unit: str, where: str = "") -> str:
    """The physical dimension of ``unit`` (``'length'``, ``'acceleration'``, ...)."""
    return _lookup(unit, where)[2]


def factor(unit: str, where: str = "") -> float:
    """The factor that turns a value in ``unit`` into SI."""
    return _lookup(unit, where)[0]


def to_si(values, unit: str, where: str = ""):
    """Convert ``values`` given in ``unit`` to SI.

    Returns
    -------
    (values_si, si_unit)
    """
    scale, si, _ = _lookup(unit, where)
    return np.asarray(values, dtype=float) * scale, si


def _lookup(unit: str, where: str) -> tuple[float, str, str]:
    key = normalise(unit)
    try:
        return _UNITS[key]
    except KeyError:
        place = f"{where}: " if where else ""
        raise UnitError(
            f"{place}unknown unit '{unit}'; accepted units are: {', '.join(known_units())}"
        ) from None
