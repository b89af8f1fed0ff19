"""The one pydantic base of every file schema (job, suspension model, study) and the one formatter of
its errors, so that the same bad key reads the same in every file kind: an unknown key is named with
the closest valid one (``key 'spring.stifness' is unknown: did you mean 'stiffness'?``, by
:func:`difflib.get_close_matches`). Files read without a schema (the wheel-loader model) say the same
through :class:`TrackedTable` and :func:`unknown_keys`."""

from __future__ import annotations

import difflib
import typing
from collections.abc import Iterable

from pydantic import BaseModel, ConfigDict, ValidationError

from roadload.errors import FileFormatError


class StrictModel(BaseModel):
    """The pydantic base of every file schema: an unknown key is an error, never ignored."""

    model_config = ConfigDict(extra="forbid")


def did_you_mean(key: str, valid: Iterable[str], cutoff: float = 0.6) -> str:
    """``"did you mean 'x'?"`` for the closest of ``valid`` to ``key``, or the valid keys when none is close.

    Parameters
    ----------
    key : str
        The unknown key.
    valid : iterable of str
        The keys accepted where it stands.
    cutoff : float
        The least similarity (:class:`difflib.SequenceMatcher` ratio, 0..1) of a suggestion.

    Returns
    -------
    str
        The clause to put after the key.
    """
    valid = sorted({str(v) for v in valid})
    close = difflib.get_close_matches(key, valid, n=1, cutoff=cutoff)
    if close:
        return f"did you mean '{close[0]}'?"
    return f"accepted here: {', '.join(valid)}" if valid else "no keys are accepted here"


def _models_of(annotation) -> list[type[BaseModel]]:
    """The pydantic models an annotation can hold (through Optional, Union, Annotated, list, dict)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    found: list[type[BaseModel]] = []
    for arg in typing.get_args(annotation):
        found += _models_of(arg)
    return found


def _has_tag(model: type[BaseModel], tag: str) -> bool:
    for field in model.model_fields.values():
        if typing.get_origin(field.annotation) is typing.Literal and tag in typing.get_args(field.annotation):
            return True
    return False


def _valid_keys(schema: type[BaseModel] | None, loc: tuple) -> list[str]:
    """The field names of the model(s) at ``loc`` (the raw pydantic location, tags included)."""
    if schema is None:
        return []
    current = [schema]
    for part in loc:
        if not isinstance(part, str):
            continue  # a list index: the models inside the list stay
        following: list[type[BaseModel]] = []
        matched = False
        for model in current:
            field = model.model_fields.get(part)
            if field is not None:
                following += _models_of(field.annotation)
                matched = True
            elif _has_tag(model, part):
                following.append(model)  # a discriminated union's tag: the model it names
                matched = True
        # no field or tag of that name: a key of a table of models ([corners.<name>]), whose models stay
        current = following if matched else current
    return [name for model in current for name in model.model_fields if not name.startswith("_")]


def format_validation_error(exc: ValidationError, tags: Iterable[tuple[str, str]] = (),
                            schema: type[BaseModel] | None = None) -> str:
    """One clause per problem: the dotted key, what is wrong, the value found.

    Parameters
    ----------
    exc : pydantic.ValidationError
        The error of a schema's validation.
    tags : iterable of (str, str)
        ``(key, tag)`` pairs of discriminated unions: pydantic puts the tag in the location, the
        file has no such key, so it is left out.
    schema : type of pydantic.BaseModel, optional
        The schema validated: an unknown key is then named with the closest valid key, and the
        "required" complaint about that key (the same typo) is left out.

    Returns
    -------
    str
        ``"key 'a.b': message (found value); key ..."``, unknown keys first.
    """
    tags = set(tags)
    unknown, parts, suggested = [], [], set()
    errors = exc.errors()
    for err in errors:
        if err["type"] != "extra_forbidden":
            continue
        loc = _location(err["loc"], tags)
        hint = did_you_mean(str(err["loc"][-1]), _valid_keys(schema, tuple(err["loc"][:-1])))
        unknown.append(f"key '{loc}' is unknown: {hint}")
        if hint.startswith("did you mean"):
            suggested.add(".".join(loc.split(".")[:-1] + [hint.split("'")[1]]))
    for err in errors:
        if err["type"] == "extra_forbidden":
            continue
        loc = _location(err["loc"], tags)
        if err["type"] == "missing" and loc in suggested:
            continue  # the misspelt key above
        found = err.get("input")
        shown = "" if isinstance(found, dict) else f" (found {found!r})"
        parts.append(f"key '{loc}': {err['msg']}{shown}")
    return "; ".join(unknown + parts)


def _location(loc: tuple, tags: set) -> str:
    loc_parts = [str(p) for p in loc if not str(p).startswith("function-after")]
    if len(loc_parts) > 1 and (loc_parts[0], loc_parts[1]) in tags:
        del loc_parts[1]
    return ".".join(loc_parts)


class TrackedTable(dict):
    """A parsed TOML table that records which keys its reader looked at (files read without a schema).

    Every sub-table is tracked too; :func:`unknown_keys` then lists the keys nobody read. Iterating
    over a table counts as reading all its keys (a table of named items, e.g. ``[bodies]``).
    """

    def __init__(self, data: dict) -> None:
        super().__init__({k: TrackedTable(v) if isinstance(v, dict) else v for k, v in data.items()})
        self.read: set = set()

    def __getitem__(self, key):
        self.read.add(key)
        return super().__getitem__(key)

    def get(self, key, default=None):
        self.read.add(key)
        return super().get(key, default)

    def __contains__(self, key) -> bool:
        self.read.add(key)
        return super().__contains__(key)

    def __iter__(self):
        self.read.update(super().keys())
        return super().__iter__()

    def keys(self):
        self.read.update(super().keys())
        return super().keys()

    def items(self):
        self.read.update(super().keys())
        return super().items()


def unknown_keys(table: TrackedTable, prefix: str = "", typos_only: bool = False) -> list[str]:
    """The clauses ``key 'a.b' is unknown: did you mean 'c'?`` for every key of ``table`` never read.

    Parameters
    ----------
    table : TrackedTable
        The table after its reader has run.
    prefix : str
        The dotted location of ``table`` (``""`` at the top).
    typos_only : bool
        Only keys close to a key the reader asked for and did not find (after a reader stopped
        at a missing key, the keys it had not reached yet are not unknown).

    Returns
    -------
    list of str
        One clause per unknown key, in file order.
    """
    clauses = []
    for key in dict.keys(table):
        value = dict.__getitem__(table, key)
        name = f"{prefix}{key}"
        if key not in table.read:
            missing = [k for k in table.read if not dict.__contains__(table, k)]
            hint = (did_you_mean(str(key), missing, cutoff=0.8) if typos_only
                    else did_you_mean(str(key), table.read))
            if not typos_only or hint.startswith("did you mean"):
                clauses.append(f"key '{name}' is unknown: {hint}")
        elif isinstance(value, TrackedTable):
            clauses += unknown_keys(value, name + ".", typos_only)
    return clauses


def validate_file(schema: type[BaseModel], raw: dict, what: str, where: str,
                  tags: Iterable[tuple[str, str]] = ()):
    """``schema.model_validate(raw)``, a failure raised as one :class:`FileFormatError`.

    Parameters
    ----------
    schema : type of pydantic.BaseModel
        The file's schema.
    raw : dict
        The parsed file.
    what : str
        The file's role (``"job file"``).
    where : str
        The file's path (or ``"<memory>"``).
    tags : iterable of (str, str)
        Discriminator tags, see :func:`format_validation_error`.

    Returns
    -------
    pydantic.BaseModel
        The validated instance.
    """
    try:
        return schema.model_validate(raw)
    except ValidationError as exc:
        raise FileFormatError(f"{what} '{where}': {format_validation_error(exc, tags, schema)}") from None
