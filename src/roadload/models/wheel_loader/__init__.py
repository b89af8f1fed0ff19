"""roadload.models.wheel_loader: the wheel loader with suspended axles, its modes and its ride.

* the machine from a model file: :func:`load_wheel_loader` (TOML) or :func:`parse_wheel_loader`
  -> :class:`WheelLoaderSpec`; :func:`build_wheel_loader` -> :class:`WheelLoader` (the ``mbs``
  system with gas-spring struts and tyres); :func:`vehicle_properties`;
* its modes: :func:`static_state`, :func:`linearise`, :func:`ride_modes`, and the lumped
  equivalents :func:`equivalent_half_car` and :func:`single_track`;
* its ride: :func:`ride_run` over a road profile at a speed, :func:`comparison` of
  :func:`standard_variants` over speeds, :func:`modes_table`;
* the whole ride comparison as one chain, :func:`ride_study` -> :class:`RideStudy` (what a job
  with ``[model] kind = "wheel_loader"`` and ``roadload wheel-loader ride`` run), with
  :func:`select_variants`, :func:`variant_key` and :func:`variant_modes`.
"""

from roadload.models.wheel_loader._chain import (
    VARIANT_KEYS,
    RideStudy,
    ride_study,
    select_variants,
    variant_key,
    variant_modes,
)
from roadload.models.wheel_loader._model import (
    BODY_NAMES,
    GAS_MODES,
    TYRE_NAMES,
    BodyData,
    StrutData,
    WheelLoader,
    WheelLoaderSpec,
    build_wheel_loader,
    load_wheel_loader,
    parse_wheel_loader,
    static_strut_loads,
    vehicle_properties,
)
from roadload.models.wheel_loader._modes import (
    Linearised,
    RideModes,
    equivalent_half_car,
    linearise,
    ride_modes,
    single_track,
    static_state,
)
from roadload.models.wheel_loader._ride import RideRun, comparison, modes_table, ride_run, standard_variants

__all__ = [
    "BODY_NAMES", "GAS_MODES", "TYRE_NAMES", "BodyData", "StrutData", "WheelLoader", "WheelLoaderSpec",
    "build_wheel_loader", "load_wheel_loader", "parse_wheel_loader", "static_strut_loads", "vehicle_properties",
    "Linearised", "RideModes", "equivalent_half_car", "linearise", "ride_modes", "single_track", "static_state",
    "RideRun", "comparison", "modes_table", "ride_run", "standard_variants",
    "VARIANT_KEYS", "RideStudy", "ride_study", "select_variants", "variant_key", "variant_modes",
]
