"""Checks of Signals shared by the conditioning functions (the general ones are
:mod:`roadload._validation`): done once at the door, with messages that say
what was wrong and what would be accepted."""

from __future__ import annotations

from collections.abc import Iterable

from roadload.errors import InputError
from roadload.signals._core import Signal


def check_signal(sig, what: str) -> Signal:
    if not isinstance(sig, Signal):
        raise InputError(f"{what} needs a roadload.signals.Signal; got {type(sig).__name__}")
    return sig


def channel_columns(sig: Signal, channels: Iterable[str] | str | None) -> list[int]:
    """Column indices of ``channels`` (all channels when None); unknown names are an error."""
    if channels is None:
        return list(range(sig.n_channels))
    names = [channels] if isinstance(channels, str) else list(channels)
    if not names:
        raise InputError(
            "an empty list of channels was given; name at least one channel or pass None for all"
        )
    return [sig.index(name) for name in names]
