"""roadload.road: road profiles and what a wheel sees of them.

ISO 8608 random profiles and their classification, discrete events (bumps, humps, potholes,
cleats, steps), Belgian block, the International Roughness Index (ASTM E1926), tyre enveloping
and the profile as a time signal at a speed. Profile files (x-z text, ERD,
OpenCRG) are read by the command line (``roadload road``) and the job files.
"""

from roadload.road._belgian import belgian_block
from roadload.road._classify import (
    Classification,
    classify,
    displacement_psd,
    effective_frequencies,
    fit_line,
    smooth_bands,
)
from roadload.road._events import cleat, flat, half_sine, pothole, speed_hump, step, trapezoid
from roadload.road._excitation import envelope, to_time
from roadload.road._iri import IRIResult, iri
from roadload.road._iso8608 import (
    CLASSES,
    GD_N0,
    class_bounds,
    class_of,
    gd_n0,
    iso8608,
    isotropic_coherence,
    psd_line,
)
from roadload.road._profile import Profile
from roadload.road._profile import resample as resample_profile

__all__ = [
    "CLASSES", "GD_N0", "Classification", "IRIResult", "Profile", "belgian_block", "class_bounds", "class_of",
    "classify", "cleat", "displacement_psd", "effective_frequencies", "envelope", "fit_line", "flat", "gd_n0",
    "half_sine", "iri",
    "iso8608", "isotropic_coherence", "pothole", "psd_line", "resample_profile", "smooth_bands", "speed_hump",
    "step", "to_time",
    "trapezoid",
]


_RENAMED = {  # 0.2.0: no public name shared by two packages
    "resample": "resample_profile",
}


def __getattr__(name: str):
    if name in _RENAMED:
        import warnings

        new = _RENAMED[name]
        warnings.warn(f"roadload.road.{name} is now roadload.road.{new}", DeprecationWarning, stacklevel=2)
        return globals()[new]
    raise AttributeError(f"module 'roadload.road' has no attribute '{name}'")
