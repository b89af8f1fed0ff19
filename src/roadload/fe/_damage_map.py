"""The damage map: per node (or cell) damage of a load block repeated to failure.

(SuspensionFatigueOpt): dynamic loads -> finite-element stress -> S-N -> Palmgren-Miner, failure
at the critical damage sum a (eq. 3; a = 0.8 there) or D_f for relative Miner (eq. 4), the load
block (4 s there) repeated for life. Here for every node of the part: stress by unit-load
superposition, a signed equivalent or the critical plane, rainflow of the repeated block, damage
per block, life in blocks = a / D.

Work is split in chunks of nodes, so memory is bounded whatever the mesh; the chunks run on the
compiled kernel's threads, or as Dask tasks (the same chunks) when a scheduler is named.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from roadload import fatigue
from roadload.errors import InputError
from roadload.fe import _kernel
from roadload.fe._superposition import plane_normals, plane_weights, screening_bounds
from roadload.fe._unit_loads import LoadHistories, UnitLoadModel

EQUIVALENTS = ("signed_von_mises", "max_abs_principal", "critical_plane")
SCHEDULERS = ("threads", "processes", "synchronous")
_MODES = {"signed_von_mises": _kernel.SIGNED_VON_MISES, "max_abs_principal": _kernel.MAX_ABS_PRINCIPAL}


@dataclass(frozen=True, eq=False)
class DamageMap:
    """Damage per block at every node (or cell) and what it rests on.

    Attributes
    ----------
    damage : array (m,)
        Palmgren-Miner damage per block; for a screened node its proven upper bound.
    life_blocks : array (m,)
        critical / damage (``inf`` for no damage).
    largest_range : array (m,)
        Largest rainflow range of the equivalent (of the worst plane), Pa; NaN where screened.
    critical_normal : array (m, 3) or None
        Unit normal of the worst plane (critical plane only).
    screened : array (m,) of bool
        Skipped because the damage bound is at most ``screen_damage``.
    damage_bound : array (m,)
        The screening bound on the damage per block.
    info : dict
        Method, curve, counts and the bound used (for summary.json).
    """

    damage: np.ndarray
    life_blocks: np.ndarray
    largest_range: np.ndarray
    critical_normal: np.ndarray | None
    screened: np.ndarray
    damage_bound: np.ndarray
    info: dict = field(default_factory=dict)


def _mean_stress_code(correction) -> tuple[int, np.ndarray]:
    """Kernel code and parameter of a roadload.fatigue mean-stress correction."""
    if correction is None:
        return _kernel.MS_NONE, np.zeros(1)
    table = ((fatigue.Goodman, _kernel.MS_GOODMAN, "ultimate"), (fatigue.Gerber, _kernel.MS_GERBER, "ultimate"),
             (fatigue.Morrow, _kernel.MS_MORROW, "fatigue_strength_coefficient"),
             (fatigue.SmithWatsonTopper, _kernel.MS_SWT, None), (fatigue.Walker, _kernel.MS_WALKER, "gamma"),
             (fatigue.FKMMeanStress, _kernel.MS_FKM, "m"))
    for cls, code, attribute in table:
        if type(correction) is cls:
            return code, np.array([float(getattr(correction, attribute)) if attribute else 0.0])
    raise InputError(f"mean-stress correction {type(correction).__name__} is not one the damage map "
                     "knows; use Goodman, Gerber, Morrow, SmithWatsonTopper, Walker or FKMMeanStress")


def _sn_vector(curve: fatigue.SNCurve) -> np.ndarray:
    return np.array([curve.k, curve.sd, curve.nd, curve.k2, curve.n_cutoff])


def damage_bound(model: UnitLoadModel, loads: LoadHistories, sn_curve: fatigue.SNCurve, *,
                 equivalent: str, mean_stress=None) -> np.ndarray:
    """Upper bound of the damage per block at every node: n_samples / N(S_ar(A, M)) with A, M
    the bounds of every cycle's amplitude and mean (:func:`roadload.fe.screening_bounds`).

    Parameters
    ----------
    model : UnitLoadModel
        Stress per unit load, Pa per N.
    loads : LoadHistories
        One block, N.
    sn_curve : roadload.fatigue.SNCurve
    equivalent : str
        One of :data:`EQUIVALENTS`.
    mean_stress : roadload.fatigue mean-stress correction, optional

    Returns
    -------
    array (m,)
        ``inf`` where the mean-stress correction has no value at the bound (static limit).
    """
    amplitude, mean = screening_bounds(model.coefficients, loads.data.min(axis=0), loads.data.max(axis=0),
                                       equivalent)
    if mean_stress is not None:
        try:
            amplitude = mean_stress.equivalent_amplitude(amplitude, mean)
        except InputError:  # the bound reaches the static limit somewhere: no screening there
            limit = np.array([_safe_amplitude(mean_stress, a, m) for a, m in zip(amplitude, mean, strict=True)])
            amplitude = limit
    with np.errstate(divide="ignore"):
        return loads.data.shape[0] / sn_curve.cycles(amplitude)


def _safe_amplitude(correction, amplitude: float, mean: float) -> float:
    try:
        return float(correction.equivalent_amplitude(np.array([amplitude]), np.array([mean]))[0])
    except InputError:
        return math.inf


def damage_map(model: UnitLoadModel, loads: LoadHistories, sn_curve: fatigue.SNCurve, *,
               equivalent: str = "signed_von_mises", mean_stress=None, critical: float = 1.0,
               gate: float = 0.0, screen_damage: float | None = 0.0, chunk_size: int = 512,
               scheduler: str | None = None) -> DamageMap:
    """Damage per block and life at every node of ``model`` under ``loads``.

    Parameters
    ----------
    model : UnitLoadModel
        Stress per unit load (Pa per N), from :func:`read_unit_loads`.
    loads : LoadHistories
        One block of the load histories (N), in the model's channel order.
    sn_curve : roadload.fatigue.SNCurve
        Amplitudes in Pa; its slope below the knee is the Miner variant.
    equivalent : {"signed_von_mises", "max_abs_principal", "critical_plane"}
        How the tensor history becomes a rainflow history; the critical plane counts the normal
        stress on 138 planes and reports the worst.
    mean_stress : roadload.fatigue mean-stress correction, optional
    critical : float
        Critical damage sum a ((SuspensionFatigueOpt) eq. 3; D_f for relative Miner, eq. 4).
    gate : float
        Hysteresis gate of the rainflow count, Pa.
    screen_damage : float or None
        Nodes whose damage bound is at most this are not counted (0: only nodes proven to take
        no damage at all; None: count every node).
    chunk_size : int
        Nodes per chunk (bounds memory: chunk x planes x channels coefficients).
    scheduler : {"threads", "processes", "synchronous"} or a ``tcp://`` address, optional
        Run the chunks as Dask tasks; default: the kernel's own threads in this process.

    Returns
    -------
    DamageMap
    """
    if equivalent not in EQUIVALENTS:
        raise InputError(f"equivalent '{equivalent}' is unknown; use one of {', '.join(EQUIVALENTS)}")
    if tuple(loads.channels) != tuple(model.channels):
        raise InputError(f"loads hold channels {', '.join(loads.channels)}; the unit-load table needs "
                         f"{', '.join(model.channels)} in that order")
    if not (math.isfinite(critical) and critical > 0):
        raise InputError(f"critical damage sum must be a finite value > 0, got {critical!r}")
    if not (math.isfinite(gate) and gate >= 0):
        raise InputError(f"hysteresis gate must be a finite value >= 0 Pa, got {gate!r}")
    if screen_damage is not None and not (math.isfinite(screen_damage) and screen_damage >= 0):
        raise InputError(f"screening threshold must be a finite damage >= 0 or None, got {screen_damage!r}")
    if int(chunk_size) < 1:
        raise InputError(f"chunk_size must be >= 1, got {chunk_size}")
    ms_code, ms = _mean_stress_code(mean_stress)
    bound = damage_bound(model, loads, sn_curve, equivalent=equivalent, mean_stress=mean_stress)
    screened = bound <= screen_damage if screen_damage is not None else np.zeros(bound.shape, dtype=bool)
    live = np.flatnonzero(~screened)
    m = model.n_locations
    damage = bound.copy()
    largest = np.full(m, np.nan)
    normals = plane_normals() if equivalent == "critical_plane" else None
    normal_out = np.full((m, 3), np.nan) if normals is not None else None
    chunks = [live[i:i + int(chunk_size)] for i in range(0, live.size, int(chunk_size))]
    loads_t = np.ascontiguousarray(loads.data.T)  # channel-major: the kernel sweeps each channel
    task_args = (loads_t, equivalent, float(gate), _sn_vector(sn_curve), ms_code, ms, normals)
    if scheduler is None:
        results = [_chunk_damage(model.coefficients[c], *task_args) for c in chunks]
    else:
        results = _dask_run(model, chunks, task_args, scheduler)
    for nodes, (d, r, plane, failed) in zip(chunks, results, strict=True):
        if failed.any():
            node = model.location_ids()[nodes[int(np.argmax(failed))]]
            raise InputError(f"node {node}: a cycle's mean stress reaches the static limit of the "
                             f"mean-stress correction {type(mean_stress).__name__}; no life exists")
        damage[nodes], largest[nodes] = d, r
        if normal_out is not None:
            normal_out[nodes] = normals[plane]
    with np.errstate(divide="ignore"):
        life = np.where(damage > 0, critical / damage, np.inf)
    info = {"equivalent": equivalent, "locations": m, "location": model.location,
            "samples_per_block": int(loads.data.shape[0]), "critical_damage": critical, "gate": gate,
            "planes": 0 if normals is None else int(len(normals)),
            "screening": {"screened": int(screened.sum()), "counted": int(live.size),
                          "threshold_damage_per_block": screen_damage,
                          "bound": "D <= n_samples / N(S_ar(A, M)); A, M bound every cycle's amplitude and "
                                   "mean: B = phi(sigma(F_mid)) + sum_i phi(c_i) (max F_i - min F_i) / 2, "
                                   "phi = von Mises (signed von Mises) or spectral norm (principal, plane)"},
            "chunks": len(chunks), "chunk_size": int(chunk_size), "scheduler": scheduler or "numba threads"}
    return DamageMap(damage, life, largest, normal_out, screened, bound, info)


def _chunk_damage(coefficients, loads_t, equivalent, gate, sn, ms_code, ms, normals):
    """One chunk on the compiled kernel: (damage, largest range, plane index, failed)."""
    n = coefficients.shape[0]
    damage, largest = np.empty(n), np.empty(n)
    plane = np.zeros(n, dtype=np.int64)
    failed = np.zeros(n, dtype=np.bool_)
    if equivalent == "critical_plane":
        plane_coef = np.ascontiguousarray(np.einsum("pc,mck->mpk", plane_weights(normals), coefficients))
        _kernel.plane_damage(plane_coef, loads_t, gate, sn, ms_code, ms, damage, largest, plane, failed)
    else:
        _kernel.tensor_damage(np.ascontiguousarray(coefficients), loads_t, _MODES[equivalent], gate, sn,
                              ms_code, ms, damage, largest, failed)
    return damage, largest, plane, failed


def _dask_run(model: UnitLoadModel, chunks, task_args, scheduler: str):
    from roadload.errors import require

    dask = require("dask", "study", "running the damage map on Dask (--scheduler)")
    loads, *rest = task_args
    if scheduler.startswith("tcp://"):
        distributed = require("distributed", "study", "a Dask cluster scheduler address")
        client = distributed.Client(scheduler)
        try:
            futures = [client.submit(_chunk_damage, model.coefficients[c], loads, *rest, pure=False)
                       for c in chunks]
            return client.gather(futures)
        finally:
            client.close()
    if scheduler not in SCHEDULERS:
        raise InputError(f"scheduler '{scheduler}' is unknown; use one of {', '.join(SCHEDULERS)} or a "
                         "tcp:// scheduler address")
    shared = dask.delayed(loads)
    tasks = [dask.delayed(_chunk_damage)(model.coefficients[c], shared, *rest) for c in chunks]
    return list(dask.compute(*tasks, scheduler=scheduler))
