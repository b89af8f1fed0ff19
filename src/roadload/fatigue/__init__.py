"""roadload.fatigue: rainflow counting, S-N curves, damage rules, mean-stress correction, life.

Small steps a user can swap (as in pyLife and fatpack): :func:`rainflow` counts, an
:class:`SNCurve` says how many cycles an amplitude lasts, a mean-stress correction turns
(amplitude, mean) into a fully reversed amplitude, and a damage rule turns damage into life.
"""

from roadload.fatigue._counting import CycleTable, RainflowCounter, combine, rainflow, turning_points
from roadload.fatigue._damage import (
    ConsistentMiner,
    Life,
    PalmgrenMiner,
    damage,
    equivalent_amplitudes,
    equivalent_load,
    life,
    pseudo_damage,
    pseudo_damage_per_channel,
    relative_miner,
)
from roadload.fatigue._matrices import CycleMatrix, from_to_matrix, range_mean_matrix
from roadload.fatigue._mean_stress import FKMMeanStress, Gerber, Goodman, Morrow, SmithWatsonTopper, Walker
from roadload.fatigue._sn import PRESETS as SN_PRESETS
from roadload.fatigue._sn import SNCurve, eurocode3_detail, eurocode9_detail, preset
from roadload.fatigue._spectral import dirlik_damage, narrowband_damage, spectral_moments
from roadload.fatigue._superposition import (
    InfluenceTable,
    LifeTable,
    life_table,
    max_abs_principal,
    signed_von_mises,
    superpose,
    von_mises,
)

__all__ = [
    "CycleTable", "RainflowCounter", "combine", "rainflow", "turning_points",
    "ConsistentMiner", "Life", "PalmgrenMiner", "damage", "equivalent_amplitudes", "equivalent_load",
    "life", "pseudo_damage", "pseudo_damage_per_channel", "relative_miner",
    "CycleMatrix", "from_to_matrix", "range_mean_matrix",
    "FKMMeanStress", "Gerber", "Goodman", "Morrow", "SmithWatsonTopper", "Walker",
    "SN_PRESETS", "SNCurve", "eurocode3_detail", "eurocode9_detail", "preset",
    "dirlik_damage", "narrowband_damage", "spectral_moments",
    "InfluenceTable", "LifeTable", "life_table", "max_abs_principal", "signed_von_mises", "superpose",
    "von_mises",
]


_RENAMED = {  # 0.2.0: no public name shared by two packages
    "PRESETS": "SN_PRESETS",
}


def __getattr__(name: str):
    if name in _RENAMED:
        import warnings

        new = _RENAMED[name]
        warnings.warn(f"roadload.fatigue.{name} is now roadload.fatigue.{new}", DeprecationWarning, stacklevel=2)
        return globals()[new]
    raise AttributeError(f"module 'roadload.fatigue' has no attribute '{name}'")
