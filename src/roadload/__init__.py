"""roadload: suspension road loads, durability and ride comfort from road excitation.

Layers (one direction of data flow, checked by import-linter): ``signals`` -> ``road`` / ``tyre`` /
``mbs`` -> ``vehicle`` / ``suspension`` / ``fatigue`` / ``comfort`` -> ``models`` -> ``study`` /
``report`` -> ``jobs`` -> ``cli``; below them all the private ``_io`` and ``_validation``. Sub-packages are imported
on first use so that ``import roadload`` stays fast.
"""

from __future__ import annotations

import importlib

__version__ = "0.2.0.dev0"

_STAGES = ("signals", "road", "tyre", "vehicle", "mbs", "suspension", "fatigue", "comfort", "models", "study",
           "report", "jobs")

__all__ = [*_STAGES, "__version__"]


def __getattr__(name: str):
    if name in _STAGES:
        module = importlib.import_module(f"roadload.{name}")
        globals()[name] = module
        return module
    raise AttributeError(f"module 'roadload' has no attribute '{name}'")
