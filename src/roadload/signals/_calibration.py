"""Calibration of a sensor channel against a reference channel by least squares.

[Kluziewicz2015] (section 5) calibrates a piezoelectric 3-axis force
sensor in a strut top mount against a factory-calibrated HBM U9C load cell squeezed with it in a
press: the sensor's output voltage plotted against the reference force is a straight line whose
slope is the sensitivity. roadload fits that line,

    measured = sensitivity * reference + offset,

by ordinary least squares and reports how straight it is:

- ``linearity_error``: the largest deviation of a measured point from the fitted line, as a
  fraction of the fitted output span (the "best-fit straight line" non-linearity of a transducer
  data sheet; multiply by 100 for % FS);
- ``r_squared``: the coefficient of determination of the fit;
- ``n``: the number of points.

:meth:`Calibration.apply` inverts the line: reference-equivalent = (measured - offset) / sensitivity.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from roadload.errors import InputError
from roadload.signals._core import Signal


@dataclass(frozen=True)
class Calibration:
    """A straight-line calibration ``measured = sensitivity * reference + offset``.

    Attributes
    ----------
    sensitivity : float
        Measured unit per reference unit (e.g. V/N).
    offset : float
        Measured value at zero reference (measured unit).
    linearity_error : float
        ``max |measured - fit|`` / fitted output span (fraction).
    r_squared : float
    n : int
    measured_unit, reference_unit : str
        Units of the two channels when Signals were given, else ``''``.
    """

    sensitivity: float
    offset: float
    linearity_error: float
    r_squared: float
    n: int
    measured_unit: str = ""
    reference_unit: str = ""

    def apply(self, values, channels=None):
        """Turn measured values into reference units: ``(values - offset) / sensitivity``.

        ``values`` is an array, or a Signal whose ``channels`` (default all) are converted and
        given the reference unit (when known).

        Parameters
        ----------
        values : array_like of float or Signal
            Measured values (in the sensor's unit), or a Signal.
        channels : str or iterable of str, optional
            For a Signal: the channels to convert; default all.
        """
        if isinstance(values, Signal):
            names = (
                values.names if channels is None else ([channels] if isinstance(channels, str) else channels)
            )
            cols = [values.index(n) for n in names]
            data = np.array(values.data)
            data[:, cols] = (data[:, cols] - self.offset) / self.sensitivity
            units = list(values.units)
            if self.reference_unit:
                for c in cols:
                    units[c] = self.reference_unit
            return values.with_data(data, units=units)
        array = np.asarray(values, dtype=float)
        return (array - self.offset) / self.sensitivity


def calibrate(measured, reference) -> Calibration:
    """Least-squares sensitivity and offset of ``measured`` against ``reference`` (Kluziewicz2015).

    Parameters
    ----------
    measured, reference : array_like (n,) or single-channel Signal
        Simultaneous samples of the sensor output and of the reference quantity (n >= 3, the
        reference not constant, all finite).

    Returns
    -------
    Calibration
    """
    y, y_unit = _column(measured, "measured")
    x, x_unit = _column(reference, "reference")
    if x.size != y.size:
        raise InputError(f"calibration needs as many measured as reference points; got {y.size} and {x.size}")
    if x.size < 3:
        raise InputError(f"calibration needs at least 3 points to judge linearity; got {x.size}")
    spread = np.ptp(x)
    if not spread > 0:
        raise InputError("the reference is constant: a calibration needs points over a range of load")
    x_mean, y_mean = x.mean(), y.mean()
    dx, dy = x - x_mean, y - y_mean
    sensitivity = float(np.dot(dx, dy) / np.dot(dx, dx))
    offset = float(y_mean - sensitivity * x_mean)
    fit = sensitivity * x + offset
    residual = y - fit
    ss_tot = float(np.dot(dy, dy))
    r_squared = 1.0 - float(np.dot(residual, residual)) / ss_tot if ss_tot > 0 else 1.0
    span = abs(sensitivity) * spread
    if span == 0:
        raise InputError("the measured channel does not change with the reference (sensitivity 0)")
    linearity = float(np.abs(residual).max() / span)
    return Calibration(sensitivity, offset, linearity, r_squared, int(x.size), y_unit, x_unit)


def _column(values, what: str) -> tuple[np.ndarray, str]:
    if isinstance(values, Signal):
        if values.n_channels != 1:
            raise InputError(
                f"calibration {what} must be a single channel; got {values.n_channels} "
                f"({', '.join(values.names)}): "
                "use sig.select('name')"
            )
        return np.asarray(values.data[:, 0]), values.units[0]
    array = np.asarray(values, dtype=float)
    if array.ndim != 1:
        raise InputError(f"calibration {what} must be a 1-D array; got shape {array.shape}")
    bad = np.flatnonzero(~np.isfinite(array))
    if bad.size:
        raise InputError(f"calibration {what} has a non-finite value at point {bad[0]}")
    return array, ""
