"""Sampled signals: the container, units, file readers/writers, conditioning and spectra."""


from roadload._lazy import lazy_exports
from roadload.signals._core import Signal, rate_from_time

#: where each public name lives, imported on first use: checking a job file (which needs units and the
#: Signal container, not scipy.signal's filters) stays quick (as roadload._io does)
_HOME = {
    "Calibration": "_calibration", "calibrate": "_calibration",
    "edge_zone": "_edges", "settling_time": "_edges",
    **dict.fromkeys(("bandpass", "design_sos", "detrend", "highpass", "lowpass", "resample", "zero_phase_response"),
                    "_filters"),
    "integrate": "_integrate",
    "read": "_readers", "write": "_readers",
    "welch": "_spectra",
    "detect_spikes": "_spikes",
}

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


__getattr__, __dir__ = lazy_exports(__name__, _HOME, __all__, globals())
