"""Every parameter of every exported callable is named in its numpy-style docstring.

"Exported" means listed in a package's ``__all__`` (the packages of test_public_surface.py): functions, classes
(the constructor's parameters, documented in the class docstring's Parameters section or, for a result or
record type whose fields are its parameters, its Attributes section) and the public methods a class defines
itself. A parameter counts as documented when the docstring's Parameters section has an entry naming it
(``name : type``, ``a, b : type`` or ``*args``/``**kwargs``), as numpydoc parses it.

The parameters not yet documented are listed, one ``package.Name[.method]:parameter`` a line, in
``tests/data/undocumented_parameters.txt``. That list only shrinks: the test fails when a parameter is missing
from a docstring and not in the list (new code documents its parameters), and when a listed parameter is
documented or no longer exists (take it off the list). ``python tests/test_docstrings.py`` prints the counts and,
with ``--write``, rewrites the list from the code.
"""

from __future__ import annotations

import importlib
import inspect
import re
import sys
from pathlib import Path

PACKAGES = ("signals", "road", "tyre", "vehicle", "vehicle.quarter_car", "mbs", "suspension", "fatigue",
            "comfort", "fe", "car", "models", "models.wheel_loader", "study", "report", "jobs")
ALLOW_LIST = Path(__file__).parent / "data" / "undocumented_parameters.txt"

_SECTION = re.compile(r"^(\s*)(Parameters|Attributes|Other Parameters)\s*\n\1-{3,}\s*$", re.MULTILINE)
_HEADING = re.compile(r"^\s*[A-Z][A-Za-z ]+\s*\n\s*-{3,}\s*$", re.MULTILINE)


def documented_names(doc: str | None, sections: tuple[str, ...] = ("Parameters", "Other Parameters")) -> set[str]:
    """The names the given numpydoc sections of ``doc`` document.

    Parameters
    ----------
    doc : str or None
        A docstring (its indentation as written or as cleaned by :func:`inspect.getdoc`).
    sections : tuple of str
        The section headings to read.

    Returns
    -------
    set of str
        The parameter names, without leading ``*``.
    """
    if not doc:
        return set()
    doc = inspect.cleandoc(doc)
    names: set[str] = set()
    for match in _SECTION.finditer(doc):
        if match.group(2) not in sections:
            continue
        body = doc[match.end():]
        following = _HEADING.search(body)
        if following:
            body = body[:following.start()]
        indent = None
        for line in body.splitlines():
            if not line.strip():
                continue
            width = len(line) - len(line.lstrip())
            if indent is None:
                indent = width
            if width != indent:
                continue  # a description line
            head = line.strip().split(" : ")[0].rstrip(":")
            for name in head.split(","):
                names.add(name.strip().lstrip("*"))
    return names


def _parameters(func) -> list[str]:
    try:
        signature = inspect.signature(func)
    except (TypeError, ValueError):
        return []
    return [p.name for p in signature.parameters.values() if p.name not in ("self", "cls")]


def _own_methods(cls) -> list[tuple[str, object]]:
    methods = []
    for name, value in vars(cls).items():
        if name.startswith("_"):
            continue
        if isinstance(value, (staticmethod, classmethod)):
            value = value.__func__
        if inspect.isfunction(value):
            methods.append((name, value))
    return methods


def _is_record(cls) -> bool:
    """A dataclass, NamedTuple or pydantic model: its constructor's parameters are its fields."""
    return (hasattr(cls, "__dataclass_fields__") or hasattr(cls, "_fields") or hasattr(cls, "model_fields"))


def audit() -> tuple[int, list[str]]:
    """Every exported parameter: the count of those documented and the names of those that are not.

    Returns
    -------
    documented : int
        How many exported parameters their docstrings document.
    missing : list of str
        ``package.Name[.method]:parameter`` for each one that is not documented, sorted.
    """
    documented, missing, seen = 0, [], set()

    def check(where: str, func, doc: str | None, sections=("Parameters", "Other Parameters")):
        nonlocal documented
        names = documented_names(doc, sections)
        for parameter in _parameters(func):
            if parameter in names:
                documented += 1
            else:
                missing.append(f"{where}:{parameter}")

    for package_name in PACKAGES:
        package = importlib.import_module(f"roadload.{package_name}")
        for name in getattr(package, "__all__", []):
            obj = getattr(package, name)
            if id(obj) in seen or inspect.ismodule(obj):
                continue  # vehicle re-exports vehicle.quarter_car
            seen.add(id(obj))
            where = f"{package_name}.{name}"
            if inspect.isclass(obj):
                if issubclass(obj, BaseException):
                    continue
                sections = ("Parameters", "Other Parameters", "Attributes") if _is_record(obj) else (
                    "Parameters", "Other Parameters")
                doc = (obj.__doc__ or "") + "\n" + (obj.__init__.__doc__ or "" if "__init__" in vars(obj) else "")
                if not (hasattr(obj, "model_fields") or obj.__init__ is object.__init__):
                    check(where, obj, doc, sections)
                elif hasattr(obj, "model_fields"):
                    names = documented_names(doc, sections)
                    for field in obj.model_fields:
                        if field in names:
                            documented += 1
                        else:
                            missing.append(f"{where}:{field}")
                for method_name, method in _own_methods(obj):
                    check(f"{where}.{method_name}", method, method.__doc__)
            elif callable(obj):
                check(where, obj, obj.__doc__)
    return documented, sorted(missing)


def _allowed() -> list[str]:
    if not ALLOW_LIST.exists():
        return []
    return [line.strip() for line in ALLOW_LIST.read_text().splitlines()
            if line.strip() and not line.startswith("#")]


def test_the_section_parser_reads_numpydoc():
    doc = """Summary.

    Parameters
    ----------
    x, y : float
        Coordinates, m. A line that looks like ``z : int`` inside a description is not a parameter.
    *args
        More.
    rate : float, optional

    Returns
    -------
    out : float
        Not a parameter.
    """
    assert documented_names(doc) == {"x", "y", "args", "rate"}
    assert documented_names("No sections at all.") == set()


def test_every_exported_parameter_is_documented_or_on_the_shrinking_list():
    _, missing = audit()
    allowed = set(_allowed())
    new = sorted(set(missing) - allowed)
    assert not new, f"document these parameters in their docstrings (Parameters section, with units): {new}"
    stale = sorted(allowed - set(missing))
    assert not stale, f"documented or gone now: remove them from {ALLOW_LIST.name}: {stale}"


if __name__ == "__main__":
    n_documented, n_missing = audit()
    print(f"documented {n_documented}, undocumented {len(n_missing)}")
    if "--write" in sys.argv:
        ALLOW_LIST.write_text(
            "# Exported parameters not yet named in their docstring's Parameters section (tests/test_docstrings.py).\n"
            "# This list only shrinks: document a parameter, then delete its line. Never add to it.\n"
            + "".join(f"{line}\n" for line in n_missing))
    elif "--list" in sys.argv:
        print("\n".join(n_missing))
