"""Rich progress bars for the long steps of a command: one line per stage, with a bar that fills
where the stage reports its fraction done and pulses where it does not."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from rich.console import Console

# messages with one of these prefixes belong to one stage whose fraction they report
_STAGES = (("writing ", "writing results"), ("report: ", "building report"))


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
