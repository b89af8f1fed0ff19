"""roadload.comfort: ISO 2631-1 weightings and metrics, running RMS, VDV, ride diagram, jerk,
transmissibility / isolation ratio and road-load ratios."""

from roadload.comfort._evaluation import (
    POSTURES,
    ComfortResult,
    comfort_reaction,
    evaluate,
    health_guidance_zone,
)
from roadload.comfort._isolation import (
    SpectrumComparison,
    Transmissibility,
    compare_response,
    compare_spectra,
    isolation_ratio,
    transmissibility,
)
from roadload.comfort._metrics import basic_method_check, crest_factor, msdv, mtvv, rms, running_rms, vdv
from roadload.comfort._road_load import contact_stress, dynamic_load_coefficient, road_load_ratio
from roadload.comfort._spinal import SpinalDose, equivalent_static_stress, spinal_dose
from roadload.comfort._transients import RideDiagram, jerk, ride_diagram
from roadload.comfort._weighting import (
    WEIGHTINGS,
    WeightingFilter,
    apply_weighting,
    digital_error,
    required_rate,
    weight,
    weighting_factor,
    weighting_response,
)
from roadload.comfort._weighting import design_sos as weighting_sos

__all__ = [
    "POSTURES",
    "ComfortResult",
    "RideDiagram",
    "SpinalDose",
    "equivalent_static_stress",
    "spinal_dose",
    "contact_stress",
    "dynamic_load_coefficient",
    "jerk",
    "ride_diagram",
    "road_load_ratio",
    "SpectrumComparison",
    "Transmissibility",
    "compare_response",
    "compare_spectra",
    "isolation_ratio",
    "transmissibility",
    "basic_method_check",
    "comfort_reaction",
    "crest_factor",
    "evaluate",
    "health_guidance_zone",
    "msdv",
    "mtvv",
    "rms",
    "running_rms",
    "vdv",
    "WEIGHTINGS",
    "WeightingFilter",
    "apply_weighting",
    "digital_error",
    "required_rate",
    "weight",
    "weighting_factor",
    "weighting_response",
    "weighting_sos",
]


_RENAMED = {  # 0.2.0: no public name shared by two packages
    "design_sos": "weighting_sos",
}


def __getattr__(name: str):
    if name in _RENAMED:
        import warnings

        new = _RENAMED[name]
        warnings.warn(f"roadload.comfort.{name} is now roadload.comfort.{new}", DeprecationWarning, stacklevel=2)
        return globals()[new]
    raise AttributeError(f"module 'roadload.comfort' has no attribute '{name}'")
