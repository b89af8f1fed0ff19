"""The dynamic load coefficient of a vertical tyre-force history: the one implementation behind
:func:`roadload.comfort.dynamic_load_coefficient` and the lumped vehicles' methods of that name."""

from __future__ import annotations

import numpy as np

from roadload._validation import positive
from roadload.errors import InputError


def load_coefficient(force, static_load: float) -> float:
    """DLC = std(F) / F_static (Sweatman 1983; Cole & Cebon).

    Parameters
    ----------
    force : array_like (n,)
        The vertical tyre force, N: the total wheel load or only its dynamic part (the standard
        deviation is the same).
    static_load : float
        The static wheel load F_static, N (> 0).

    Returns
    -------
    float
        The dynamic load coefficient (dimensionless).
    """
    values = np.asarray(force, dtype=float).reshape(-1)
    if values.size < 2 or not np.all(np.isfinite(values)):
        raise InputError("the dynamic load coefficient needs at least 2 finite tyre-force samples (N); "
                         f"got {values.size} sample(s)" + ("" if np.all(np.isfinite(values)) else ", not all finite"))
    return float(np.std(values) / positive(static_load, "static wheel load", "N"))
