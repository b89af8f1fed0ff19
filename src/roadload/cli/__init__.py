"""The ``roadload`` command line.

Each command lives in its own private module of this package (``roadload.cli._<name>``) with a
function ``register(app)`` that adds its command(s) to the Typer app; modules are found at start-up, so
adding a command never means editing this file. Bad input (any :class:`RoadloadError`) prints one
line on stderr and exits 2; success exits 0. SIGINT (Ctrl-C) and SIGTERM stop the run within a
fraction of a second, remove what was being written, print ``roadload: interrupted`` and exit 130 / 143
(128 + the signal's number, the shell's convention).

Start-up is kept short (``roadload --help`` imports typer and nothing heavy): a command module imports
numpy, scipy and the models inside its command functions, never at registration, and the help is
click's plain text (every sub-app says ``rich_markup_mode=None``), not rich's.
"""

from __future__ import annotations

import importlib
import pkgutil
import signal
import sys

import typer

try:  # typer >= 0.20 vendors click
    from typer._click import exceptions as _click_exc
except ImportError:  # pragma: no cover
    from click import exceptions as _click_exc

from roadload.errors import Interrupted, RoadloadError

app = typer.Typer(
    name="roadload",
    help="Suspension road loads, durability and ride comfort from road excitation.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,  # plain help: rich costs start-up time and labels every flag <bool> (typer 0.29)
)


@app.callback()
def _root() -> None:
    """roadload: from road excitation to suspension loads, fatigue life and ride comfort."""


def _register_commands() -> None:
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if info.name.startswith("__"):
            continue
        module = importlib.import_module(f"{__name__}.{info.name}")
        register = getattr(module, "register", None)
        if register is not None:
            register(app)


_register_commands()


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit code (0 success, 1 a batch with failed jobs, 2 bad input,
    130 / 143 interrupted by SIGINT / SIGTERM)."""
    from roadload._io import handle_signals

    previous = handle_signals()
    try:
        return _main(argv)
    except Interrupted as exc:
        print("roadload: interrupted", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:  # a SIGINT before the handler was set, or raised by a library
        print("roadload: interrupted", file=sys.stderr)
        return 130
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)


def _main(argv: list[str] | None) -> int:
    command = typer.main.get_command(app)
    try:
        code = command.main(args=argv if argv is not None else sys.argv[1:], prog_name="roadload",
                            standalone_mode=False)
    except typer.Exit as exc:
        return exc.exit_code
    except _click_exc.ClickException as exc:
        exc.show()
        return 2
    except typer.Abort as exc:
        if isinstance(exc.__context__, KeyboardInterrupt):  # click's form of Ctrl-C
            print("roadload: interrupted", file=sys.stderr)
            return 130
        print("roadload: aborted", file=sys.stderr)
        return 1
    except RoadloadError as exc:
        message = " ".join(str(exc).split())
        print(f"roadload: error: {message}", file=sys.stderr)
        return 2
    return code if isinstance(code, int) and not isinstance(code, bool) else 0


def entry_point() -> None:  # pragma: no cover - thin wrapper for the console script
    from roadload.__main__ import entry_point as start

    start()
