"""Reader of MF-Tyre / Adams tyre property files (.tir).

A .tir file is a sequence of sections ``[NAME]`` holding ``KEYWORD = value`` lines; ``$`` starts
a comment (to the end of the line), string values are quoted with single quotes, ``!`` lines and
the ``{...}`` header of a table are comments too. Table sections (``[SHAPE]``,
``[DEFLECTION_LOAD_CURVE]``, ...) hold rows of numbers and are kept as arrays.

``FITTYP`` in ``[MODEL]`` selects the Magic Formula version: 6 and 21 are MF 5.2 (52, written
by some tools for the same equations, too); 61 is MF 6.1; 62 is MF 6.2, evaluated here with the
MF 6.1 force and moment equations (its additional keywords change the vertical stiffness and the
enveloping only). An Adams/Tire Fiala file (``PROPERTY_FILE_FORMAT = 'FIALA'``, a ``[PARAMETER]``
section with CSLIP, CALPHA, UMIN, UMAX, VERTICAL_STIFFNESS...) is read as well.

This module is the I/O edge of :mod:`roadload.tyre`; the models themselves take the parsed
:class:`TirFile` and never open files.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from roadload.errors import FileFormatError

__all__ = ["TirFile", "read_tir", "parse_tir", "MF_VERSIONS"]

#: FITTYP value -> Magic Formula equation set used by :func:`roadload.tyre.magic_formula`.
MF_VERSIONS: dict[int, str] = {6: "5.2", 21: "5.2", 52: "5.2", 61: "6.1", 62: "6.1"}

_SECTION = re.compile(r"^\[([A-Za-z0-9_]+)\]$")
_ASSIGN = re.compile(r"^([A-Za-z][A-Za-z0-9_]*)\s*=\s*(.*)$")

# Keywords without which no Magic Formula evaluation is possible, per section.
_REQUIRED_MF = {
    "MODEL": ("FITTYP",),
    "DIMENSION": ("UNLOADED_RADIUS",),
    "VERTICAL": ("FNOMIN",),
    "LONGITUDINAL_COEFFICIENTS": ("PCX1", "PDX1", "PKX1"),
    "LATERAL_COEFFICIENTS": ("PCY1", "PDY1", "PKY1", "PKY2"),
    "ALIGNING_COEFFICIENTS": ("QBZ1", "QCZ1", "QDZ1"),
}

# ... and a Fiala evaluation (Adams/Tire Fiala property file, [PARAMETER] block)
_REQUIRED_FIALA = {
    "DIMENSION": ("UNLOADED_RADIUS",),
    "PARAMETER": ("CSLIP", "CALPHA", "UMIN", "UMAX", "VERTICAL_STIFFNESS"),
}

# Unit words of [UNITS] that the reader accepts, with the factor to SI.
_UNIT_FACTORS = {
    "LENGTH": {"meter": 1.0, "m": 1.0, "mm": 1e-3, "millimeter": 1e-3},
    "FORCE": {"newton": 1.0, "n": 1.0, "kn": 1e3},
    "ANGLE": {
        "radians": 1.0,
        "radian": 1.0,
        "rad": 1.0,
        "degree": np.pi / 180.0,
        "degrees": np.pi / 180.0,
        "deg": np.pi / 180.0,
    },
    "MASS": {"kg": 1.0, "kilogram": 1.0},
    "TIME": {"second": 1.0, "sec": 1.0, "s": 1.0},
}


@dataclass(frozen=True)
class TirFile:
    """A parsed .tir property file.

    Attributes
    ----------
    source : str
        File name (or ``"<string>"``) used in error messages.
    sections : dict
        ``{section: {KEYWORD: value}}`` with numbers as float and quoted values as str.
    tables : dict
        ``{section: ndarray (n, k)}`` for sections that hold rows of numbers.
    fittyp : int
        The ``FITTYP`` of ``[MODEL]`` (0 for a Fiala file).
    model : str
        ``"MF"`` (a Magic Formula file) or ``"FIALA"`` (PROPERTY_FILE_FORMAT = 'FIALA').
    units : dict
        Factor to SI of each [UNITS] quantity (``LENGTH``, ``FORCE``, ``ANGLE``, ``MASS``,
        ``TIME``); 1 when not stated. Magic Formula files must be in SI; Fiala values are
        converted by :meth:`roadload.tyre.FialaTyre.from_tir`.
    """

    source: str
    sections: dict[str, dict[str, float | str]]
    tables: dict[str, np.ndarray] = field(default_factory=dict)
    fittyp: int = 0
    model: str = "MF"
    units: dict[str, float] = field(default_factory=dict)

    @property
    def version(self) -> str:
        """Magic Formula equation set: ``"5.2"`` or ``"6.1"`` (FITTYP 62 maps to 6.1)."""
        if self.model != "MF":
            raise FileFormatError(f"{self.source}: a {self.model} property file has no Magic Formula version")
        return MF_VERSIONS[self.fittyp]

    def parameters(self) -> dict[str, float]:
        """All numeric keywords of all sections in one flat ``{KEYWORD: value}`` mapping.

        Keywords that appear in more than one section (``MASS`` in [UNITS] and [INERTIA]) keep
        the numeric one.
        """
        flat: dict[str, float] = {}
        for values in self.sections.values():
            for key, value in values.items():
                if isinstance(value, float):
                    flat[key] = value
        return flat

    def get(self, section: str, key: str, default: float | str | None = None) -> float | str | None:
        """The value of ``key`` in ``[section]`` as written in the file (a number or a string); ``default`` when absent.

        Parameters
        ----------
        section : str
            Section name without brackets, upper case (e.g. ``'MODEL'``).
        key : str
            Key, upper case (e.g. ``'TYRESIDE'``).
        default : float or str, optional
            The value returned when the section or key is absent.
        """
        return self.sections.get(section, {}).get(key, default)


def _parse_value(text: str, where: str) -> float | str:
    text = text.strip()
    if text.startswith("'") or text.startswith('"'):
        quote = text[0]
        end = text.find(quote, 1)
        if end < 0:
            raise FileFormatError(f"{where}: unterminated quoted value {text!r}")
        return text[1:end]
    try:
        return float(text.replace("D", "E").replace("d", "e"))
    except ValueError:
        raise FileFormatError(f"{where}: value {text!r} is neither a number nor a quoted string") from None


def parse_tir(text: str, source: str = "<string>") -> TirFile:
    """Parse the text of a .tir file; see :func:`read_tir`.

    Parameters
    ----------
    text : str
        The contents of a Pacejka ``.tir`` tyre property file.
    source : str
        Where the text came from (a file name), used to begin an error message with the line.
    """
    sections: dict[str, dict[str, float | str]] = {}
    table_rows: dict[str, list[list[float]]] = {}
    current: str | None = None
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("$", 1)[0].strip()
        if not line or line.startswith("!") or line.startswith("{"):
            continue
        where = f"{source}, line {lineno}"
        match = _SECTION.match(line)
        if match:
            current = match.group(1).upper()
            sections.setdefault(current, {})
            continue
        if current is None:
            raise FileFormatError(f"{where}: {line!r} before the first [SECTION] header")
        match = _ASSIGN.match(line)
        if match:
            sections[current][match.group(1).upper()] = _parse_value(match.group(2), where)
            continue
        try:
            row = [float(tok) for tok in line.split()]
        except ValueError:
            raise FileFormatError(
                f"{where}: cannot read {line!r}; expected 'KEYWORD = value', a [SECTION] header "
                "or a row of numbers in a table section"
            ) from None
        rows = table_rows.setdefault(current, [])
        if rows and len(rows[0]) != len(row):
            raise FileFormatError(
                f"{where}: table row of {len(row)} numbers in [{current}], earlier rows have {len(rows[0])}"
            )
        rows.append(row)

    units = _unit_factors(sections, source)
    tables = {name: np.asarray(rows, dtype=np.float64) for name, rows in table_rows.items()}
    file_format = str(sections.get("MODEL", {}).get("PROPERTY_FILE_FORMAT", "")).strip().upper()
    if file_format == "FIALA":
        _check_required(sections, source, _REQUIRED_FIALA)
        return TirFile(source=source, sections=sections, tables=tables, model="FIALA", units=units)
    _check_required(sections, source, _REQUIRED_MF)
    not_si = {name: f for name, f in units.items() if f != 1.0}
    if not_si:
        quantity = next(iter(not_si))
        raise FileFormatError(
            f"{source}: [UNITS] {quantity} = '{sections['UNITS'][quantity]}' is not supported for a Magic "
            "Formula file; its coefficients are read in SI units only (meter, newton, radian, kg, second)"
        )
    fittyp_value = sections["MODEL"]["FITTYP"]
    if not isinstance(fittyp_value, float) or int(fittyp_value) not in MF_VERSIONS:
        raise FileFormatError(
            f"{source}: FITTYP = {fittyp_value!r} is not supported; accepted are 6, 21 or 52 (MF 5.2), "
            "61 (MF 6.1), 62 (MF 6.2, evaluated with the MF 6.1 equations)"
        )
    return TirFile(source=source, sections=sections, tables=tables, fittyp=int(fittyp_value), units=units)


def _check_required(sections: dict[str, dict[str, float | str]], source: str, required) -> None:
    for section, keys in required.items():
        if section not in sections:
            raise FileFormatError(f"{source}: section [{section}] is missing (needed: {', '.join(keys)})")
        for key in keys:
            value = sections[section].get(key)
            if value is None:
                raise FileFormatError(f"{source}: keyword {key} is missing in [{section}]")
            if not isinstance(value, float):
                raise FileFormatError(f"{source}: {key} in [{section}] must be a number, got {value!r}")


def _unit_factors(sections: dict[str, dict[str, float | str]], source: str) -> dict[str, float]:
    """Factor to SI per [UNITS] quantity; an unknown unit word is an error, not a guess."""
    factors = dict.fromkeys(_UNIT_FACTORS, 1.0)
    for quantity, value in sections.get("UNITS", {}).items():
        accepted = _UNIT_FACTORS.get(quantity)
        if accepted is None or not isinstance(value, str):
            continue
        factor = accepted.get(value.strip().lower())
        if factor is None:
            raise FileFormatError(
                f"{source}: [UNITS] {quantity} = '{value}' is unknown; accepted: {', '.join(accepted)}"
            )
        factors[quantity] = factor
    return factors


def read_tir(path: str | Path) -> TirFile:
    """Read a .tir tyre property file.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    TirFile

    Raises
    ------
    FileFormatError
        A malformed line (with file and line number), a missing required section or keyword,
        an unknown unit word (or, for a Magic Formula file, any unit other than SI), or an
        unsupported FITTYP.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise FileFormatError(f"{path}: cannot be read ({exc.strerror})") from exc
    return parse_tir(text, source=str(path))
