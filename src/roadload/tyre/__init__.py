"""roadload.tyre: vertical contact, Fiala and Magic Formula (MF 5.2 / 6.1) tyre models.

:class:`MagicFormula` evaluates the forces in numpy over arrays; :func:`mf_coefficients` turns a
.tir file into the flat coefficient vector of the compiled :func:`mf_forces` (the same equations,
agreeing to round-off), which the multibody engine's rolling tyre calls inside its force kernel.

Sign convention of every model here: ISO-W (TYDEX W-axis): x along the wheel heading, y left,
z up, Fz > 0 a load, kappa > 0 driving, alpha > 0 gives a negative side force.
"""

from roadload.tyre._fiala import FialaForces, FialaTyre
from roadload.tyre._magic_formula import MagicFormula, MFForces, magic_formula
from roadload.tyre._mf_kernel import mf_coefficients, mf_effective_radius, mf_forces
from roadload.tyre._tir import MF_VERSIONS, TirFile, parse_tir, read_tir
from roadload.tyre._vertical import VerticalTyre, contact_height, vertical_force

__all__ = [
    "FialaForces",
    "FialaTyre",
    "MF_VERSIONS",
    "MFForces",
    "MagicFormula",
    "TirFile",
    "VerticalTyre",
    "contact_height",
    "magic_formula",
    "mf_coefficients",
    "mf_effective_radius",
    "mf_forces",
    "parse_tir",
    "read_tir",
    "vertical_force",
]
