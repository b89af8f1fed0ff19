"""Sampled signals: the container, units, file readers/writers, conditioning and spectra."""

from roadload.signals._calibration import Calibration, calibrate
from roadload.signals._core import Signal, rate_from_time
from roadload.signals._edges import edge_zone, settling_time
from roadload.signals._filters import (
    bandpass,
    design_sos,
    detrend,
    highpass,
    lowpass,
    resample,
    zero_phase_response,
)
from roadload.signals._integrate import integrate
from roadload.signals._readers import read, write
from roadload.signals._spectra import welch
from roadload.signals._spikes import detect_spikes

__all__ = [
    "Calibration",
    "Signal",
    "bandpass",
    "calibrate",
    "design_sos",
    "detect_spikes",
    "detrend",
    "edge_zone",
    "highpass",
    "integrate",
    "lowpass",
    "rate_from_time",
    "read",
    "resample",
    "settling_time",
    "welch",
    "write",
    "zero_phase_response",
]
