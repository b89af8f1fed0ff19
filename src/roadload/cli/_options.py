"""Options shared by the commands that write a results folder."""

from __future__ import annotations

from typing import Annotated

import typer

FORCE_HELP = ("Replace the --out folder even when roadload did not write it (no .roadload-results file); "
              "a folder holding an input, or the current folder, is refused all the same.")

Force = Annotated[bool, typer.Option("--force", help=FORCE_HELP)]
