"""Reading the TOML files roadload is driven by (jobs, model files, studies), once, at the edge.

Every failure is a roadload error naming the file: missing, not a file, not text, not TOML.
"""

from __future__ import annotations

import sys
from pathlib import Path

from roadload.errors import FileFormatError, InputError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


def read_toml(path: str | Path, what: str) -> dict:
    """The table of the TOML file ``path``.

    Parameters
    ----------
    path : str or Path
        The TOML file.
    what : str
        The file's role, named in messages (``"job file"``, ``"model file"``).

    Returns
    -------
    dict
        The parsed table.
    """
    path = Path(path)
    if not path.exists():
        raise InputError(f"{what} '{path}' does not exist")
    if not path.is_file():
        raise InputError(f"{what} '{path}' is not a file")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise FileFormatError(f"{what} '{path}': not a text file (TOML expected)") from None
    except OSError as exc:
        raise InputError(f"{what} '{path}' cannot be read: {exc.strerror}") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise FileFormatError(f"{what} '{path}': not valid TOML: {exc}") from None
