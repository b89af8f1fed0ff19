"""From a road profile to what a wheel sees: tyre enveloping and profile -> time at a speed."""

from __future__ import annotations

import numpy as np
from scipy.ndimage import uniform_filter1d

from roadload.errors import InputError
from roadload.road._profile import Profile
from roadload.signals import Signal


def envelope(profile: Profile, contact_length: float) -> Profile:
    """Tyre enveloping as a centred moving average over the contact length.

    A tyre bridges features shorter than its contact patch; the simplest enveloping model
    replaces the height under the wheel by the mean over the contact length (the 250 mm moving
    average of ASTM E1926 is this filter with a 250 mm patch). The window has
    k = 2 round(contact_length / (2 dx)) + 1 samples (odd, so it stays centred); at the ends the
    first and last heights are held. A sinusoid of wavelength L is attenuated by
    sin(pi k dx / L) / (k sin(pi dx / L)).

    Parameters
    ----------
    profile : Profile
    contact_length : float
        Contact-patch length in m (typically 0.1-0.25 m for a car tyre).
    """
    if not np.isfinite(contact_length) or contact_length <= 0:
        raise InputError(f"contact_length must be a positive number of m; got {contact_length}")
    k = 2 * int(round(contact_length / (2.0 * profile.dx))) + 1
    if k == 1:
        return profile

    def smooth(z):
        return uniform_filter1d(z, size=k, mode="nearest")

    right = None if profile.z_right is None else smooth(profile.z_right)
    return profile.with_heights(smooth(profile.z_left), right)


def to_time(profile: Profile, speed: float, rate: float, wheelbase: float | None = None,
            track: str = "left") -> Signal:
    """The profile as a vertical road input over time, at constant speed.

    The front wheel is at the profile start x0 at t = 0 and moves at ``speed``; its height is the
    profile linearly interpolated at x0 + speed t. No anti-alias filtering is done: sample
    finely enough (speed / rate <= dx) or envelope the profile first.

    Parameters
    ----------
    profile : Profile
    speed : float
        Vehicle speed in m/s.
    rate : float
        Sample rate of the output in Hz.
    wheelbase : float, optional
        Distance front to rear axle in m. When given, rear channels follow the front ones
        delayed by wheelbase / speed; the rear wheel holds the first profile height before it
        reaches x0, and the signal runs on until the rear wheel reaches the end (the front holds
        the last height meanwhile).
    track : str
        ``'left'``, ``'right'`` or ``'both'`` (a two-track profile).

    Returns
    -------
    Signal
        One track: channel ``road_z`` [m] (and ``road_z_rear``). ``track='both'``:
        ``road_z_left``, ``road_z_right`` (and ``road_z_rear_left``, ``road_z_rear_right``).
    """
    for value, name in ((speed, "speed (m/s)"), (rate, "rate (Hz)")):
        if not np.isfinite(value) or value <= 0:
            raise InputError(f"{name} must be a positive number; got {value}")
    if wheelbase is not None and (not np.isfinite(wheelbase) or wheelbase <= 0):
        raise InputError(f"wheelbase must be a positive number of m; got {wheelbase}")
    if track not in ("left", "right", "both"):
        raise InputError(f"track must be 'left', 'right' or 'both'; got {track!r}")
    tracks = list(profile.track_names) if track == "both" else [track]
    if track == "both" and not profile.two_tracks:
        raise InputError("track='both' needs a two-track profile; this one has the left track only")
    travel = profile.length + (wheelbase or 0.0)
    n = int(np.floor(travel / speed * rate * (1 + 1e-12))) + 1
    front_x = profile.x[0] + speed * np.arange(n) / rate
    channels: dict[str, np.ndarray] = {}
    for name in tracks:
        z = profile.track(name)
        suffix = "" if track != "both" else f"_{name}"
        channels[f"road_z{suffix}"] = np.interp(front_x, profile.x, z)
        if wheelbase is not None:
            channels[f"road_z_rear{suffix}"] = np.interp(front_x - wheelbase, profile.x, z)
    return Signal.from_channels(channels, rate, units={key: "m" for key in channels})
