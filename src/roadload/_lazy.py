"""Lazy public names of a package: each imported from its private module on first use.

A package whose ``__init__`` lists ``_HOME = {name: "_module"}`` gets its ``__getattr__`` and ``__dir__``
here, so ``import roadload.jobs`` (checking a job file) does not pay for pandas, scipy.signal or the report.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable


def lazy_exports(package: str, home: dict[str, str], public: list[str],
                 namespace: dict) -> tuple[Callable[[str], object], Callable[[], list[str]]]:
    """The module-level ``__getattr__`` and ``__dir__`` of a package with lazily imported names.

    Parameters
    ----------
    package : str
        The package's dotted name (its ``__name__``).
    home : dict of str to str
        Public name -> the private module of the package that defines it.
    public : list of str
        The package's ``__all__``.
    namespace : dict
        The package's ``globals()``: a name, once imported, is kept there.

    Returns
    -------
    (callable, callable)
        ``__getattr__(name)`` and ``__dir__()``.
    """

    def __getattr__(name: str):
        module = home.get(name)
        if module is None:
            raise AttributeError(f"module '{package}' has no attribute '{name}'")
        value = getattr(importlib.import_module(f"{package}.{module}"), name)
        namespace[name] = value
        return value

    def __dir__() -> list[str]:
        return sorted(set(namespace) | set(public))

    return __getattr__, __dir__
