"""The one pydantic base of every file schema (job, suspension model, study) and the one formatter of
its errors, so that the same bad key reads the same in every file kind."""

from __future__ import annotations

from collections.abc import Iterable

from pydantic import BaseModel, ConfigDict, ValidationError

from roadload.errors import FileFormatError


class StrictModel(BaseModel):
    """The pydantic base of every file schema: an unknown key is an error, never ignored."""

    model_config = ConfigDict(extra="forbid")


def format_validation_error(exc: ValidationError, tags: Iterable[tuple[str, str]] = ()) -> str:
    """One clause per problem: the dotted key, what is wrong, the value found.

    Parameters
    ----------
    exc : pydantic.ValidationError
        The error of a schema's validation.
    tags : iterable of (str, str)
        ``(key, tag)`` pairs of discriminated unions: pydantic puts the tag in the location, the
        file has no such key, so it is left out.

    Returns
    -------
    str
        ``"key 'a.b': message (found value); key ..."``.
    """
    tags = set(tags)
    parts = []
    for err in exc.errors():
        loc_parts = [str(p) for p in err["loc"] if not str(p).startswith("function-after")]
        if len(loc_parts) > 1 and (loc_parts[0], loc_parts[1]) in tags:
            del loc_parts[1]
        loc = ".".join(loc_parts)
        found = err.get("input")
        shown = "" if isinstance(found, dict) else f" (found {found!r})"
        parts.append(f"key '{loc}': {err['msg']}{shown}")
    return "; ".join(parts)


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
        raise FileFormatError(f"{what} '{where}': {format_validation_error(exc, tags)}") from None
