"""Hardpoints from an Adams/Car subsystem file (``.sub``, TeimOrbit format): how users bring cars in.

Reads the ``[UNITS]`` block (``LENGTH = 'mm'``) and the ``[HARDPOINT]`` table, whose rows are
``'name'  'left/right' | 'single'  x  y  z``. Adams/Car's vehicle frame has x rearward, y to the
right and z up; roadload uses ISO 8855 (x forward, y left, z up), so ``x -> -x, y -> -y``.
A ``left/right`` pair is stored once; roadload keeps it as the left corner (y > 0 after the
conversion; a row given for the right side is mirrored). Names are kept as they are: those that
match roadload's hardpoint names (:data:`roadload.suspension.HARDPOINT_NAMES`) can go straight into
a model file's ``[hardpoints]`` table (:func:`hardpoints_table`).
"""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import numpy as np

from roadload.errors import FileFormatError, InputError

ADAMS_LENGTH = {"mm": 1e-3, "millimeter": 1e-3, "cm": 1e-2, "centimeter": 1e-2, "meter": 1.0, "m": 1.0,
                "km": 1e3, "kilometer": 1e3, "inch": 0.0254, "in": 0.0254, "foot": 0.3048, "ft": 0.3048}
_BLOCK = re.compile(r"^\s*\[(\w+)\]\s*$")


def read_adams_hardpoints(path: str | Path) -> dict[str, np.ndarray]:
    """Hardpoints (m, ISO 8855, left corner) of an Adams/Car subsystem file.

    Parameters
    ----------
    path : str or pathlib.Path
        The Adams/Car subsystem file (``.sub``, TeimOrbit format).
    """
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    except FileNotFoundError:
        raise InputError(f"Adams subsystem file '{path}' does not exist") from None
    blocks = _blocks(lines)
    if "HARDPOINT" not in blocks:
        raise FileFormatError(f"'{path}': no [HARDPOINT] block")
    scale = _length_factor(path, blocks.get("UNITS", []))
    out = {}
    for number, text in blocks["HARDPOINT"]:
        stripped = text.strip()
        if not stripped or stripped.startswith(("$", "{", "!")):
            continue
        try:
            fields = shlex.split(stripped)
            name, symmetry = fields[0].strip(), fields[1].strip().lower()
            x, y, z = (float(v) for v in fields[2:5])
        except (ValueError, IndexError):
            raise FileFormatError(f"'{path}' line {number}: expected 'name' 'symmetry' x y z in "
                                  f"[HARDPOINT], got: {stripped}") from None
        if symmetry not in ("left/right", "single", "left", "right"):
            raise FileFormatError(f"'{path}' line {number}: symmetry '{symmetry}' is not "
                                  f"'left/right' or 'single'")
        point = scale * np.array([-x, -y, z])
        if symmetry != "single" and point[1] < 0:
            point[1] = -point[1]
        out[name] = point
    if not out:
        raise FileFormatError(f"'{path}': the [HARDPOINT] block has no rows")
    return out


def _blocks(lines: list[str]) -> dict[str, list[tuple[int, str]]]:
    blocks: dict[str, list[tuple[int, str]]] = {}
    current = None
    for number, text in enumerate(lines, start=1):
        match = _BLOCK.match(text)
        if match:
            current = match.group(1).upper()
            blocks[current] = []
        elif current is not None:
            blocks[current].append((number, text))
    return blocks


def _length_factor(path: Path, units: list[tuple[int, str]]) -> float:
    for number, text in units:
        key, _, value = text.partition("=")
        if key.strip().upper() == "LENGTH":
            unit = value.strip().strip("'\"").strip().lower()
            if unit not in ADAMS_LENGTH:
                raise FileFormatError(f"'{path}' line {number}: length unit '{unit}' unknown; "
                                      f"accepted: {', '.join(ADAMS_LENGTH)}")
            return ADAMS_LENGTH[unit]
    return 1e-3  # Adams/Car's default length unit


def hardpoints_table(hardpoints: dict[str, np.ndarray], names=None) -> str:
    """A TOML ``[hardpoints]`` table in mm (for a model file with ``length_unit = 'mm'``).

    Parameters
    ----------
    hardpoints : dict of str to numpy.ndarray
        Hardpoint name -> position, m, shape ``(3,)`` (as :func:`read_adams_hardpoints` returns).
    names : collection of str, optional
        The hardpoints to write; default all.
    """
    keep = [n for n in hardpoints if names is None or n in names]
    rows = ["[hardpoints]"]
    for name in keep:
        x, y, z = (1e3 * hardpoints[name]).tolist()
        rows.append(f"{name} = [{x:.3f}, {y:.3f}, {z:.3f}]")
    return "\n".join(rows) + "\n"
