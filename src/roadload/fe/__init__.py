"""roadload.fe: damage and life maps on a finite-element mesh from load histories.

(SuspensionFatigueOpt)'s chain, dynamic load -> finite-element stress -> S-N -> Miner, for every
node of a part: unit-load stress fields (meshio VTU/VTK/XDMF, CalculiX .frd, Nastran OP2) are
scaled by the load histories and summed, turned into a signed equivalent or searched over
critical planes, rainflow-counted as a block repeated to failure and summed by Palmgren-Miner
with the S-N curves and mean-stress corrections of :mod:`roadload.fatigue`.

    model = fe.read_unit_loads("arm_unit_loads.toml")
    loads = fe.read_load_histories("results/belgian_block", model.channels)
    curve = fatigue.SNCurve(k=5, sd=120e6, nd=2e6, k2=5)
    result = fe.damage_map(model, loads, curve, critical=0.8)
    fe.write_damage_map("arm_damage", model, loads, result, curve, block_duration=loads.duration)

Screening is provably safe: a node is skipped only when an upper bound of its damage (every
cycle's amplitude and mean bounded by norms of the unit-load stresses times the load ranges; see
:func:`screening_bounds`) is at most the stated threshold, and the summary says how many.
"""

from roadload.fe._damage_map import EQUIVALENTS, DamageMap, damage_bound, damage_map
from roadload.fe._mesh import Mesh, StressField
from roadload.fe._output import hotspots, map_summary, write_damage_map
from roadload.fe._readers import read_stress_field
from roadload.fe._section import map_from_section
from roadload.fe._superposition import plane_normals, screening_bounds, superpose
from roadload.fe._unit_loads import (
    LoadHistories,
    UnitLoadModel,
    load_histories_from_signals,
    read_load_histories,
    read_unit_loads,
)

__all__ = [
    "EQUIVALENTS", "DamageMap", "LoadHistories", "Mesh", "StressField", "UnitLoadModel", "damage_bound",
    "damage_map", "hotspots", "load_histories_from_signals", "map_from_section", "map_summary", "plane_normals",
    "read_load_histories", "read_stress_field", "read_unit_loads", "screening_bounds", "superpose",
    "write_damage_map",
]
