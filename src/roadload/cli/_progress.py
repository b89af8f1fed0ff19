"""Rich progress bars for the long steps of a command: one line per stage, with a bar that fills
where the stage reports its fraction done and pulses where it does not."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from rich.console import Console

# messages with one of these prefixes belong to one stage whose fraction they report
_STAGES = (("writing ", "writing results"), ("report: ", "building report"),
           ("multibody simulation: ", "multibody simulation"), ("ride: ", "ride runs"), ("schedule: ", "schedule"))


class StageProgress:
    """A ``progress(message, fraction=None)`` callback drawing each stage as a rich task."""

    def __init__(self, console: Console) -> None:
        from rich.progress import BarColumn, Progress, SpinnerColumn, TaskProgressColumn, TextColumn, TimeElapsedColumn

        self.progress = Progress(SpinnerColumn(), TextColumn("{task.description:<40}"), BarColumn(),
                                 TaskProgressColumn(), TimeElapsedColumn(), console=console, transient=False)
        self._stage: str | None = None
        self._task = None

    def __enter__(self) -> StageProgress:
        self.progress.__enter__()
        return self

    def __exit__(self, *exc) -> None:
        self._finish()
        self.progress.__exit__(*exc)

    def __call__(self, message: str, fraction: float | None = None) -> None:
        stage, detail = message, message
        for prefix, name in _STAGES:
            if message.startswith(prefix):
                stage, detail = name, f"{name}: {message[len(prefix):]}"
        if stage != self._stage:
            self._finish()
            self._stage = stage
            self._task = self.progress.add_task(detail, total=1.0 if fraction is not None else None)
        if fraction is not None:
            self.progress.update(self._task, description=detail, total=1.0, completed=fraction)
        else:
            self.progress.update(self._task, description=detail)

    def _finish(self) -> None:
        if self._task is not None:
            self.progress.update(self._task, description=self._stage, total=1.0, completed=1.0)
            self._task = None


#: the compiled kernels each kind of work needs first (source files under src/roadload); numba caches them
KERNELS = {
    "mbs": ("mbs/_kernels.py", "mbs/_integrator.py"),
    "kinematics": ("mbs/_kernels.py",),
    "quarter_car": ("vehicle/quarter_car/_discrete.py",),
}


def _cache_folder(source: str):
    """Where numba caches the kernels of ``source`` (its own locator rules: NUMBA_CACHE_DIR, the source's
    ``__pycache__``, the user-wide cache), or None when that cannot be told."""
    import os
    from pathlib import Path

    try:
        from numba.core import caching
    except ImportError:  # pragma: no cover - numba is a dependency
        return None

    def probe() -> None:  # a stand-in function: the locators read only its first line number
        return None

    for name in ("UserProvidedCacheLocator", "InTreeCacheLocator", "UserWideCacheLocator"):
        locator_class = getattr(caching, name, None) or getattr(caching, f"_{name}", None)
        if locator_class is None:
            return None
        try:
            locator = locator_class.from_function(probe, os.fspath(source))
        except Exception:  # noqa: BLE001 - a numba internals change: say nothing rather than fail
            return None
        if locator is not None:
            return Path(locator.get_cache_path())
    return None


def cold_kernels(kind: str) -> bool:
    """True when numba has cached none of the kernels ``kind`` needs (a first run: it compiles them).

    Parameters
    ----------
    kind : str
        A key of :data:`KERNELS` (``mbs``, ``kinematics``, ``quarter_car``).

    Returns
    -------
    bool
        Whether some kernel file has no cache index (``<file>.*.nbi``) newer than its source.
    """
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    for relative in KERNELS[kind]:
        source = root / relative
        folder = _cache_folder(source)
        if folder is None:
            return False
        indexes = list(folder.glob(f"{source.stem}.*.nbi")) if folder.is_dir() else []
        if not indexes or max(p.stat().st_mtime for p in indexes) < source.stat().st_mtime:
            return True
    return False


def compile_notice(kind: str, quiet: bool = False) -> None:
    """Say on stderr, before a first run compiles, why it is slow (tens of seconds to minutes).

    Only to a person watching (stderr a terminal): a log or a test reading stderr keeps the rule that
    bad input gives exactly one line.

    Parameters
    ----------
    kind : str
        A key of :data:`KERNELS`.
    quiet : bool
        Say nothing (``--quiet``, ``--json``).
    """
    import sys

    if not quiet and sys.stderr.isatty() and cold_kernels(kind):
        print("compiling (first run only): numba builds the compiled kernels once and caches them; this takes "
              "from tens of seconds to a few minutes", file=sys.stderr, flush=True)
