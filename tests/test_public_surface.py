"""The public surface keeps the rules of docs/architecture.md ("The public surface"): each package's
``__all__`` is its public list and every name in it exists; implementation modules are private, so no
public function shares its name with a module (``import roadload.suspension.kinematics`` used to return
the function); no public name is exported by two packages. The layers themselves are checked by
``lint-imports`` (pyproject.toml), run by .ci/run."""

from __future__ import annotations

import importlib
import pkgutil
from collections import defaultdict

import pytest

PACKAGES = ("signals", "road", "tyre", "vehicle", "vehicle.quarter_car", "mbs", "suspension", "fatigue",
            "comfort", "car", "models", "models.wheel_loader", "study", "report", "jobs")
#: sub-packages whose names their parent re-exports on purpose
REEXPORTS = {"vehicle.quarter_car": "vehicle"}


@pytest.mark.parametrize("name", PACKAGES)
def test_every_exported_name_exists_and_modules_are_private(name):
    package = importlib.import_module(f"roadload.{name}")
    exported = getattr(package, "__all__", [])
    assert all(hasattr(package, n) for n in exported), [n for n in exported if not hasattr(package, n)]
    for info in pkgutil.iter_modules(package.__path__):
        if info.ispkg:
            continue  # a sub-package is a public namespace of its own (vehicle.quarter_car)
        assert info.name.startswith("_"), f"roadload.{name}.{info.name} is a public implementation module"


@pytest.mark.parametrize("module", ["roadload.suspension.kinematics", "roadload.suspension.compliance",
                                    "roadload.suspension.simulate", "roadload.signals.integrate",
                                    "roadload.road.classify", "roadload.road.iri", "roadload.road.iso8608",
                                    "roadload.tyre.magic_formula", "roadload.fatigue.damage"])
def test_a_public_function_is_not_also_a_module(module):
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module(module)
    package, function = module.rsplit(".", 1)
    assert callable(getattr(importlib.import_module(package), function))


def test_no_public_name_is_exported_by_two_packages():
    owners = defaultdict(set)
    for name in PACKAGES:
        for exported in getattr(importlib.import_module(f"roadload.{name}"), "__all__", []):
            owners[exported].add(REEXPORTS.get(name, name))
    assert {n: sorted(p) for n, p in owners.items() if len(p) > 1} == {}
