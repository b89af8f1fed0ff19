"""Stress from loads by unit-load superposition, equivalent stresses, damage and life per element.

A linear-elastic finite-element model is solved once per load channel with a unit load; the
stress at element e due to unit load i is the influence coefficient c_ei (a scalar, or the six
components of the stress tensor). For load histories F_i(t) (SuspensionFatigueOpt: dynamic loads on the
jounce bumper from the multibody model),

    sigma_e(t) = sum_i c_ei F_i(t).

For multiaxial states a signed equivalent stress turns the tensor history into one channel for
rainflow: the von Mises stress with the sign of the hydrostatic stress, or the principal stress
of largest magnitude. Per element: count (a repeated block), damage, life (SuspensionFatigueOpt, Table 1).
Tensor components are ordered ``(xx, yy, zz, xy, yz, zx)``, Pa per unit load.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from roadload.errors import InputError
from roadload.fatigue._counting import rainflow
from roadload.fatigue._damage import PalmgrenMiner, damage
from roadload.fatigue._sn import SNCurve

STRESS_COMPONENTS = ("xx", "yy", "zz", "xy", "yz", "zx")


@dataclass(frozen=True, eq=False)
class InfluenceTable:
    """Stress per unit load: ``coefficients[e, i]`` (scalar) or ``coefficients[e, :, i]``
    (six tensor components) for element ``elements[e]`` and load channel ``loads[i]``.

    Attributes
    ----------
    elements : tuple of str
        Element names (unique), ``m`` of them.
    loads : tuple of str
        Load-channel names (unique), ``k`` of them.
    coefficients : numpy.ndarray
        Stress per unit load, Pa per N (or per N m): shape ``(m, k)`` for a scalar stress or
        ``(m, 6, k)`` for the tensor components ``(xx, yy, zz, xy, yz, zx)``.
    """

    elements: tuple[str, ...]
    loads: tuple[str, ...]
    coefficients: np.ndarray

    def __post_init__(self) -> None:
        c = np.asarray(self.coefficients, dtype=np.float64)
        elements, loads = tuple(str(e) for e in self.elements), tuple(str(n) for n in self.loads)
        expected = ((len(elements), len(loads)), (len(elements), 6, len(loads)))
        if c.shape not in expected:
            raise InputError(f"influence coefficients have shape {c.shape}; expected {expected[0]} "
                             f"(scalar) or {expected[1]} (tensor) for {len(elements)} elements and "
                             f"{len(loads)} loads")
        if not np.all(np.isfinite(c)):
            raise InputError("influence coefficients must be finite")
        for kind, names in (("element", elements), ("load", loads)):
            if len(set(names)) != len(names):
                raise InputError(f"{kind} names must be unique")
        object.__setattr__(self, "coefficients", c)
        object.__setattr__(self, "elements", elements)
        object.__setattr__(self, "loads", loads)

    @property
    def tensor(self) -> bool:
        return self.coefficients.ndim == 3


def _load_matrix(table: InfluenceTable, loads, load_names) -> np.ndarray:
    f = np.asarray(loads, dtype=np.float64)
    if f.ndim == 1:
        f = f[:, None]
    if f.ndim != 2:
        raise InputError(f"loads must be (samples, channels), got shape {f.shape}")
    names = table.loads if load_names is None else tuple(load_names)
    if len(names) != f.shape[1]:
        raise InputError(f"{f.shape[1]} load columns but {len(names)} load names")
    missing = [n for n in table.loads if n not in names]
    if missing:
        raise InputError(f"load channel(s) {', '.join(missing)} of the unit-load table are not among "
                         f"the loads given ({', '.join(names)})")
    if not np.all(np.isfinite(f)):
        raise InputError(f"load sample {int(np.flatnonzero(~np.isfinite(f).all(axis=1))[0])} is not finite")
    return f[:, [names.index(n) for n in table.loads]]


def superpose(table: InfluenceTable, loads, load_names=None, elements=None) -> np.ndarray:
    """sigma_e(t) = sum_i c_ei F_i(t).

    Parameters
    ----------
    loads : array (n, k)
        Load histories (N, N m), one column per name in ``load_names`` (default: table order).
    elements : sequence of str, optional
        Subset of elements (default all).
    table : InfluenceTable
        The stresses per unit load (Pa per N or per N m).
    load_names : sequence of str, optional
        Names of the columns of ``loads``; every load of ``table`` must be among them. Default the
        table's load order.

    Returns
    -------
    (n, m) for a scalar table, (n, m, 6) for a tensor table, Pa.
    """
    f = _load_matrix(table, loads, load_names)
    c = table.coefficients if elements is None else table.coefficients[_element_index(table, elements)]
    if table.tensor:
        return np.einsum("ecl,nl->nec", c, f)
    return f @ c.T


def _element_index(table: InfluenceTable, elements) -> list[int]:
    try:
        return [table.elements.index(str(e)) for e in elements]
    except ValueError:
        bad = next(str(e) for e in elements if str(e) not in table.elements)
        raise InputError(f"element '{bad}' is not in the unit-load table") from None


def _tensor(stress) -> np.ndarray:
    s = np.asarray(stress, dtype=np.float64)
    if s.shape[-1:] != (6,):
        raise InputError(f"stress tensors need 6 components (xx, yy, zz, xy, yz, zx) on the last "
                         f"axis, got shape {s.shape}")
    return s


def von_mises(stress) -> np.ndarray:
    """sigma_v = sqrt(((sxx-syy)^2 + (syy-szz)^2 + (szz-sxx)^2) / 2 + 3 (sxy^2 + syz^2 + szx^2)).

    Parameters
    ----------
    stress : array_like of float
        Stress tensors, Pa, shape ``(..., 6)`` with components ``(xx, yy, zz, xy, yz, zx)``.
    """
    s = _tensor(stress)
    xx, yy, zz, xy, yz, zx = np.moveaxis(s, -1, 0)
    return np.sqrt(0.5 * ((xx - yy) ** 2 + (yy - zz) ** 2 + (zz - xx) ** 2) + 3.0 * (xy**2 + yz**2 + zx**2))


def principal_stresses(stress) -> np.ndarray:
    """Principal stresses (eigenvalues of the symmetric tensor), ascending, last axis of 3."""
    s = _tensor(stress)
    xx, yy, zz, xy, yz, zx = np.moveaxis(s, -1, 0)
    matrix = np.stack([np.stack([xx, xy, zx], -1), np.stack([xy, yy, yz], -1),
                       np.stack([zx, yz, zz], -1)], -2)
    return np.linalg.eigvalsh(matrix)


def max_abs_principal(stress) -> np.ndarray:
    """The principal stress of largest magnitude, with its sign.

    Parameters
    ----------
    stress : array_like of float
        Stress tensors, Pa, shape ``(..., 6)`` with components ``(xx, yy, zz, xy, yz, zx)``.
    """
    p = principal_stresses(stress)
    pick = np.where(np.abs(p[..., 0]) > np.abs(p[..., 2]), p[..., 0], p[..., 2])
    return pick


def signed_von_mises(stress) -> np.ndarray:
    """Von Mises stress with the sign of the hydrostatic stress (trace); where the trace is zero
    (pure shear) the sign of the largest-magnitude principal stress.

    Parameters
    ----------
    stress : array_like of float
        Stress tensors, Pa, shape ``(..., 6)`` with components ``(xx, yy, zz, xy, yz, zx)``.
    """
    s = _tensor(stress)
    trace = s[..., 0] + s[..., 1] + s[..., 2]
    sign = np.sign(trace)
    zero = sign == 0
    if np.any(zero):
        sign = np.where(zero, np.sign(max_abs_principal(s)), sign)
    return np.where(sign < 0, -1.0, 1.0) * von_mises(s)


EQUIVALENTS = {"signed_von_mises": signed_von_mises, "max_abs_principal": max_abs_principal}


def element_stress_history(table: InfluenceTable, loads, load_names=None, *, element: str,
                           equivalent: str = "signed_von_mises") -> np.ndarray:
    """One element's stress history for counting: scalar, or the signed equivalent of the tensor."""
    sigma = superpose(table, loads, load_names, elements=[element])[:, 0]
    if not table.tensor:
        return sigma
    try:
        return EQUIVALENTS[equivalent](sigma)
    except KeyError:
        raise InputError(f"equivalent stress '{equivalent}' is unknown; use one of "
                         f"{', '.join(EQUIVALENTS)}") from None


@dataclass(frozen=True, eq=False)
class LifeTable:
    """Life per element (SuspensionFatigueOpt, Table 1): damage per block, blocks, hours, km.

    Attributes
    ----------
    elements : tuple of str
        The elements evaluated, ``m`` of them.
    damage_per_block : numpy.ndarray
        Damage sum of one block per element, shape ``(m,)``.
    blocks : numpy.ndarray
        Blocks to failure per element, shape ``(m,)``.
    hours : numpy.ndarray
        Life per element, h, shape ``(m,)``.
    kilometres : numpy.ndarray or None
        Life per element as distance, km, shape ``(m,)``, when a speed was given.
    """

    elements: tuple[str, ...]
    damage_per_block: np.ndarray
    blocks: np.ndarray
    hours: np.ndarray
    kilometres: np.ndarray | None

    def to_pandas(self):
        import pandas as pd

        columns = {"element": list(self.elements), "damage_per_block": self.damage_per_block,
                   "blocks": self.blocks, "life_h": self.hours}
        if self.kilometres is not None:
            columns["life_km"] = self.kilometres
        return pd.DataFrame(columns)


def life_table(table: InfluenceTable, loads, sn_curve: SNCurve, *, block_duration: float,
               load_names=None, rule=None, equivalent: str = "signed_von_mises", mean_stress=None,
               speed: float | None = None, elements=None, gate: float = 0.0) -> LifeTable:
    """Per-element life for a load block repeated to failure (SuspensionFatigueOpt: 4 s block, a = 0.8).

    Each element's stress history is counted with ``residue="repeat"`` (the block repeats) and
    the ``rule`` (default Palmgren-Miner, critical sum 1) gives the blocks to failure.

    Parameters
    ----------
    table : InfluenceTable
        The stresses per unit load (Pa per N or per N m).
    loads : array_like of float
        Load histories of one block, N or N m, shape ``(n,)`` or ``(n, k)``.
    sn_curve : SNCurve
        The S-N curve in stress amplitudes (Pa).
    block_duration : float
        Duration of one block, s (> 0).
    load_names : sequence of str, optional
        Names of the columns of ``loads``; default the table's load order.
    rule : PalmgrenMiner or ConsistentMiner, optional
        Damage rule; default Palmgren-Miner with critical sum 1.
    equivalent : {'signed_von_mises', 'max_abs_principal'}
        Signed equivalent stress that turns a tensor history into one channel to count (a scalar
        table is counted as it is).
    mean_stress : optional
        Mean-stress correction (e.g. ``Goodman(ultimate=...)``); default none.
    speed : float, optional
        Vehicle speed, m/s, to give the life in km too.
    elements : sequence of str, optional
        Elements to evaluate; default all of the table.
    gate : float
        Hysteresis gate of the rainflow count, Pa (>= 0).
    """
    if not (np.isfinite(block_duration) and block_duration > 0):
        raise InputError(f"block duration must be a finite time > 0 s, got {block_duration!r}")
    rule = PalmgrenMiner() if rule is None else rule
    names = table.elements if elements is None else tuple(str(e) for e in elements)
    _element_index(table, names)
    d_block, blocks = np.empty(len(names)), np.empty(len(names))
    for j, name in enumerate(names):
        history = element_stress_history(table, loads, load_names, element=name, equivalent=equivalent)
        cycles = rainflow(history, residue="repeat", gate=gate)
        d_block[j] = damage(cycles, sn_curve, mean_stress=mean_stress)
        blocks[j] = rule.blocks_to_failure(cycles, sn_curve, mean_stress=mean_stress)
    seconds = blocks * block_duration
    return LifeTable(names, d_block, blocks, seconds / 3600.0,
                     None if speed is None else seconds * speed / 1000.0)
