"""Road-load ratios: dynamic load coefficient, tyre contact stress and its ratio to the pavement
strength (Kaka, eq. 10-12 and 18).

These take histories (arrays or a Signal channel) of the vertical tyre force, so they apply to any
vehicle model's output or to a measured wheel force; the quarter-car's static damping share
(Kaka, eq. 16-17) lives with the model in ``roadload.vehicle``.
"""

from __future__ import annotations

import numpy as np

from roadload._validation import positive
from roadload.errors import InputError
from roadload.signals import Signal
from roadload.tyre._load import load_coefficient


def _force(tyre_force, channel: str | None) -> np.ndarray:
    if isinstance(tyre_force, Signal):
        if channel is None:
            if tyre_force.n_channels == 1:
                channel = tyre_force.names[0]
            elif "tyre_force" in tyre_force.names:  # a vehicle model's response
                channel = "tyre_force"
            else:
                raise InputError(f"name the tyre-force channel; the signal has {list(tyre_force.names)}")
        if channel not in tyre_force:
            raise InputError(f"channel {channel!r} is not in the signal; channels: {list(tyre_force.names)}")
        if tyre_force.unit(channel) != "N":
            raise InputError(f"tyre force channel {channel!r} must be in N; got {tyre_force.unit(channel)!r}")
        values = np.asarray(tyre_force[channel])
    else:
        values = np.asarray(tyre_force, dtype=float)
    if values.size == 0 or not np.all(np.isfinite(values)):
        raise InputError("tyre force must be a non-empty array of finite values in N")
    return values


def dynamic_load_coefficient(tyre_force, static_load: float | None = None,
                             channel: str | None = None) -> float:
    """Dynamic load coefficient DLC = std(F) / F_static of a vertical tyre-force history.

    The road-engineering measure of how much a vehicle's wheel load fluctuates (Sweatman 1983;
    user story 5). ``static_load`` (N) defaults to the mean of the history; a vehicle model's
    response (a Signal with a ``tyre_force`` channel, the dynamic part) needs it given.

    Parameters
    ----------
    tyre_force : array_like of float or Signal
        Vertical tyre-force history, N, shape ``(n,)``; or a Signal holding it in N.
    static_load : float, optional
        Static wheel load, N; default the mean of the history.
    channel : str, optional
        The tyre-force channel of a Signal; default its only channel, or ``'tyre_force'``.
    """
    force = _force(tyre_force, channel)
    if static_load is None:
        static_load = float(np.mean(force))
        if not static_load > 0.0:
            raise InputError(f"the mean tyre force is {static_load:.6g} N, not a static wheel load: the history is "
                             "its dynamic part (as a vehicle model's tyre_force); pass static_load= in N")
    return load_coefficient(force, static_load)


def contact_stress(tyre_force, contact_length: float, tyre_width: float, channel: str | None = None):
    """Tyre contact stress sigma = F / (L s) in Pa, [Kaka] eq. (12) (contact patch length L,
    tyre width s, both m). Arrays in, arrays out (a float for a scalar force).

    [Kaka] writes eq. (12) as sigma = F_g / A with F_g = mu_s F_Dvk, then = F_Dvk / (L s); the
    friction factor cancels nowhere, so the right-hand form (vertical load over area) is used.

    Parameters
    ----------
    tyre_force : float, array_like of float or Signal
        Vertical tyre force, N (a value or a history, or a Signal holding it in N).
    contact_length : float
        Length L of the contact patch along the road, m (> 0).
    tyre_width : float
        Tyre width s, m (> 0).
    channel : str, optional
        The tyre-force channel of a Signal; default its only channel, or ``'tyre_force'``.
    """
    force = _force(tyre_force, channel)
    area = positive(contact_length, "contact length", "m") * positive(tyre_width, "tyre width", "m")
    out = force / area
    return float(out) if out.ndim == 0 else out


def road_load_ratio(tyre_force, contact_area: float, pavement_strength: float,
                    channel: str | None = None):
    """Dimensionless ratio k_dvt = (F_Dv / A_v) / (F_Ao / A_o), [Kaka] eq. (10), (11), (18).

    Parameters
    ----------
    tyre_force : array_like or Signal
        Vertical dynamic tyre load F_Dv in N (a history, or a single value).
    contact_area : float
        Tyre contact area A_v in m^2 (Kaka: 0.145 m x 0.215 m).
    pavement_strength : float
        sigma_o = F_Ao / A_o in Pa, the stress the surface course withstands (eq. 11; [Kaka]
        uses 10 MPa for an asphalt (Lataston) surface).
    channel : str, optional
        The tyre-force channel of a Signal; default its only channel, or ``'tyre_force'``.

    Returns
    -------
    float or numpy.ndarray
        k_dvt; 1 means the contact stress reaches the surface strength.
    """
    force = _force(tyre_force, channel)
    area = positive(contact_area, "contact area", "m^2")
    strength = positive(pavement_strength, "pavement strength", "Pa")
    out = (force / area) / strength
    return float(out) if out.ndim == 0 else out
