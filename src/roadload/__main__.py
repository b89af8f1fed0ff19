"""``python -m roadload`` and the ``roadload`` console script.

SIGINT / SIGTERM are made to raise :class:`roadload.errors.Interrupted` before anything heavy is
imported, so that even an interrupt during start-up is one line and exit 130 / 143.
"""

from __future__ import annotations

import sys


def entry_point() -> None:  # pragma: no cover - exercised by the subprocess tests
    from roadload._io._interrupt import handle_signals

    handle_signals()
    try:
        from roadload.cli import main
    except BaseException as exc:  # an interrupt while the commands are imported
        from roadload.errors import Interrupted

        if isinstance(exc, Interrupted):
            print("roadload: interrupted", file=sys.stderr)
            sys.exit(exc.exit_code)
        raise
    sys.exit(main())


if __name__ == "__main__":
    entry_point()
