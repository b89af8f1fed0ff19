"""The exception types of roadload.

Every error a user can cause derives from :class:`RoadloadError`. The command line catches
exactly this type, prints its message on one line and exits with code 2; anything else is a
bug in roadload and is allowed to show a traceback.

Messages say what was wrong, where (file, line, channel, sample, key) and what would be
accepted.
"""

from __future__ import annotations


class RoadloadError(Exception):
    """Base class of every error caused by input, a model or a solution that cannot be had."""


class InputError(RoadloadError, ValueError):
    """An argument or a value in a file is out of what is accepted (shape, range, unit, NaN)."""


class FileFormatError(InputError):
    """A file cannot be read: wrong format, truncated, inconsistent header.

    The message names the file and, where known, the line, record or byte offset.
    """


class UnitError(InputError):
    """A unit string is unknown or of the wrong dimension for the quantity."""


class MissingDependencyError(RoadloadError, ImportError):
    """An optional dependency is needed for this feature and is not installed."""


class ModelError(RoadloadError):
    """A model description is inconsistent (missing hardpoint, redundant or missing constraint)."""


class AssemblyError(ModelError):
    """A mechanism cannot be assembled at the asked position (lock-up, singular position)."""


class SolverError(RoadloadError):
    """A numerical solution failed: no convergence, divergence, step too large."""


class Interrupted(BaseException):
    """The run was stopped by a signal (SIGINT: Ctrl-C, SIGTERM); nothing half-written is left.

    A ``BaseException``, like ``KeyboardInterrupt``: no ``except Exception`` of a batch or study
    swallows it. The command line prints one line and exits ``128 + signum`` (130, 143).

    Parameters
    ----------
    signum : int
        The signal's number.
    """

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum

    @property
    def exit_code(self) -> int:
        """The shell's convention for a process ended by the signal: 128 + its number."""
        return 128 + self.signum


def require(module: str, extra: str, feature: str):
    """Import an optional dependency or raise :class:`MissingDependencyError` saying how to get it."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise MissingDependencyError(
            f"{feature} needs the optional package '{module}': install it with "
            f"pip install 'roadload[{extra}]'"
        ) from exc
