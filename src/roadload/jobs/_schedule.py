"""Schedules: one job file over four corners and many laps, expanded into single-corner single-file jobs.

A job file becomes a schedule when it names corners (``[corners.<name>]``), several measurement
files (``[source] file = ["lap1.rsp", ...]`` or ``files = "laps/*.rsp"``) or a ``[schedule]``
section. Every (corner, lap) pair is then a *piece*: an ordinary :class:`~roadload.jobs.Job` of one
corner and one file, built from the job file's sections with the corner's keys put in, and run as
any job is (in memory, or streamed when its record is long). This module only reads, checks and
expands the file; :mod:`roadload.jobs._schedule_run` runs the pieces and
:mod:`roadload.jobs._totals` adds them up.

Everything a schedule can get wrong is found here, before any simulation: the keys of every
section (the pieces are validated as job files), an empty glob (named with its pattern), a lap
file that is missing, a channel a corner names that its file does not hold, a model file that
does not load.
"""

from __future__ import annotations

import glob
import hashlib
import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Literal

from pydantic import ConfigDict, Field, model_validator

from roadload._io import StrictModel, did_you_mean, read_toml, validate_file
from roadload.errors import InputError
from roadload.jobs._schema import _TAGS, Job

Positive = Annotated[float, Field(gt=0.0, allow_inf_nan=False)]
Axis = Literal["x", "y", "z"]
#: what a corner may be called: its name is a folder of the results
CORNER_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_-]*$")
#: the one corner of a job without [corners] (its laps are folders of the results themselves)
IMPLICIT = "corner"


class CornerSpec(StrictModel):
    """One ``[corners.<name>]`` section: the corner's side, channels, model file and (optionally) its own files."""

    side: Literal["left", "right"] = Field(
        description="the corner's side: a right corner's model is the left one mirrored (y -> -y); its drive "
                    "stays in vehicle axes (ISO 8855, y left)")
    channels: dict[Axis, str] | None = Field(
        None, description="the corner's wheel-centre channels in the measurement files (default: [source] channels)")
    model: str | None = Field(None, description="the corner's suspension model file (default: [model] file)")
    file: str | list[str] | None = Field(None, description="the corner's own measurement file(s), one per lap")
    files: str | None = Field(None, description="the corner's own measurement files as a glob, one per lap")
    flip: list[Axis] | None = Field(
        None, description="axes whose sign the corner's sensor reverses (e.g. ['y'] for a right-hand sensor "
                          "mounted as the left one mirrored, y outboard); default: [source] flip")
    rainflow: list[str] | None = Field(
        None, description="the corner's counted channels (default: [outputs] rainflow): a corner of another "
                          "model has other elements")


class Scaling(StrictModel):
    """``[schedule]``: what the laps run stand for; at most one of ``repeats``, ``laps``, ``distance_km``."""

    repeats: Positive | None = Field(None, description="the laps, all of them, driven this many times")
    laps: Positive | None = Field(None, description="this many laps in all (the laps run stand for them evenly)")
    distance_km: Positive | None = Field(None, description="this distance in all, km (needs lap_length_km)")
    lap_length_km: Positive | None = Field(None, description="the length of one lap, km")

    @model_validator(mode="after")
    def _one_target(self):
        given = [k for k in ("repeats", "laps", "distance_km") if getattr(self, k) is not None]
        if len(given) > 1:
            raise ValueError(f"give one of repeats, laps, distance_km, not {' and '.join(given)}")
        if self.distance_km is not None and self.lap_length_km is None:
            raise ValueError("distance_km needs lap_length_km, the length of one lap in km")
        return self


class ScheduleFile(StrictModel):
    """The job-file keys of a schedule; the job sections stay raw here and are validated per piece as a job
    (any other top-level section, e.g. named S-N curves, goes to every piece as it is, and the job's schema
    judges it)."""

    model_config = ConfigDict(extra="allow")

    name: str = "job"
    source: dict
    conditioning: dict = Field(default_factory=dict)
    model: dict | None = None
    outputs: dict = Field(default_factory=dict)
    fe: dict | None = None
    corners: dict[str, CornerSpec] = Field(default_factory=dict)
    schedule: Scaling = Scaling()


@dataclass(frozen=True)
class Piece:
    """One corner on one lap: an ordinary job, where its results go, and what it was made from.

    Attributes
    ----------
    corner : str
        The corner's name (``corner`` for a job without ``[corners]``).
    lap : str or None
        The lap's name (``lap_01``, ...; None for a job of one file).
    folder : str
        Its results folder inside the schedule's (``<corner>/<lap>``, ``<corner>`` or ``<lap>``).
    job : Job
        The single-corner single-file job.
    fingerprint : str
        A hash of the job and of its input files' sizes and times: a finished piece with the same
        fingerprint is not run again.
    """

    corner: str
    lap: str | None
    folder: str
    job: Job
    fingerprint: str


@dataclass(frozen=True)
class Schedule:
    """A schedule read from its job file: the pieces and what their sum is scaled to.

    Attributes
    ----------
    name : str
        The job's name.
    path : Path
        The job file.
    corners : dict of str to dict
        Per corner (one, ``corner``, for a job without ``[corners]``): side, model file, channels, flip.
    laps : list of dict
        Per lap: its name and the file of each corner.
    pieces : list of Piece
        Corner by corner, lap by lap.
    scaling : Scaling
        The ``[schedule]`` section.
    inputs : list of Path
        Every file the schedule reads (the job file, lap files, model files): a results folder never holds one.
    """

    name: str
    path: Path
    corners: dict[str, dict]
    laps: list[dict]
    pieces: list[Piece]
    scaling: Scaling
    inputs: list[Path] = field(default_factory=list)


def is_schedule(raw: dict) -> bool:
    """True when a parsed job file is a schedule: it names corners, a ``[schedule]``, or several files.

    Parameters
    ----------
    raw : dict
        The job file's table as read.
    """
    source = raw.get("source") if isinstance(raw.get("source"), dict) else {}
    return "corners" in raw or "schedule" in raw or "files" in source or isinstance(source.get("file"), list)


def natural_key(text: str) -> list:
    """Sort key reading digit runs as numbers (``lap2`` before ``lap10``)."""
    return [int(part) if part.isdigit() else part for part in re.split(r"(\d+)", text)]


def lap_files(file, files, base_dir: Path, where: str) -> list[str]:
    """The measurement files of the laps, in lap order, as paths relative to the job file where they can be.

    Parameters
    ----------
    file : str or list of str or None
        One file or a list of files (kept in the order given).
    files : str or None
        A glob pattern relative to the job file (sorted by name, digit runs as numbers).
    base_dir : Path
        The job file's folder.
    where : str
        The section named in messages (``"[source]"``, ``"[corners.front_left]"``).

    Returns
    -------
    list of str
        At least one file.
    """
    if file is not None and files is not None:
        raise InputError(f"{where}: give file (one file or a list) or files (a glob), not both")
    if files is not None:
        pattern = files if Path(files).is_absolute() else str(base_dir / files)
        found = sorted((Path(p) for p in glob.glob(pattern, recursive=True) if Path(p).is_file()),
                       key=lambda p: natural_key(p.as_posix()))
        if not found:
            raise InputError(f"{where}: files = '{files}' matches no file (the pattern is relative to the job "
                             f"file's folder {base_dir})")
        return [_relative(p, base_dir) for p in found]
    if file is None:
        raise InputError(f"{where}: no measurement file: give file = \"...\", file = [\"lap1.rsp\", ...] or "
                         "files = \"laps/*.rsp\"")
    names = [file] if isinstance(file, str) else list(file)
    if not names:
        raise InputError(f"{where}: file = [] names no file; give at least one")
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise InputError(f"{where}: file lists {', '.join(twice)} more than once (to count a lap twice, use "
                         "[schedule] repeats or laps)")
    return names


def _relative(path: Path, base_dir: Path) -> str:
    try:
        return path.resolve().relative_to(base_dir.resolve()).as_posix()
    except ValueError:
        return str(path.resolve())


def load_schedule(path: str | Path) -> Schedule:
    """Read a schedule job file, expand it into pieces and check every input before anything is simulated.

    Parameters
    ----------
    path : str or Path
        The job file (TOML).

    Returns
    -------
    Schedule
        The pieces, corner by corner and lap by lap.

    Raises
    ------
    InputError
        One line naming the file, section, key, file or channel at fault and what would be accepted.
    """
    path = Path(path)
    spec = validate_file(ScheduleFile, read_toml(path, "job file"), "job file", str(path))
    _check_sections(spec, path)
    base_dir = path.resolve().parent
    source = dict(spec.source)
    shared = source.pop("file", None), source.pop("files", None)
    corners = spec.corners or {IMPLICIT: None}
    corner_info = {name: _corner(spec, source, corner, path) for name, corner in corners.items()}
    lap_lists = {name: _laps_of(c, shared, base_dir, corner_info[name]["where"], path) for name, c in corners.items()}
    counts = {n: len(v) for n, v in lap_lists.items()}
    if len(set(counts.values())) > 1:
        raise InputError(f"job file '{path}': the corners have different numbers of laps "
                         f"({', '.join(f'{n}: {c}' for n, c in counts.items())}); each corner needs one file a lap")
    n_laps = next(iter(counts.values()))
    several = n_laps > 1 or any(isinstance(f, list) or g is not None for f, g in
                                [shared, *((c.file, c.files) for c in corners.values() if c is not None)])
    # a job without corners always has lap folders: its one corner is the results folder itself
    lap_names = [f"lap_{i + 1:02d}" for i in range(n_laps)] if several or not spec.corners else [None]
    laps = [{"name": lap, "files": {c: lap_lists[c][i] for c in corners}} for i, lap in enumerate(lap_names)]
    pieces = [_piece(spec, source, name if spec.corners else None, name, info, lap, lap_lists[name][i], path)
              for name, info in corner_info.items() for i, lap in enumerate(lap_names)]
    schedule = Schedule(spec.name, path, {n: {k: i[k] for k in ("side", "model", "channels", "flip")}
                                          for n, i in corner_info.items()},
                        laps, pieces, spec.schedule, _inputs(path, pieces))
    preflight(schedule, {n: i["where"] for n, i in corner_info.items()})
    return schedule


def _check_sections(spec: ScheduleFile, path: Path) -> None:
    """The top-level keys, the source kind, the corner names and the model a schedule needs."""
    valid = (set(Job.model_fields) - {"base_dir", "job_file"}) | set(ScheduleFile.model_fields)
    unknown = sorted(set(spec.model_extra or {}) - valid)
    if unknown:
        raise InputError(f"job file '{path}': key '{unknown[0]}' is unknown: {did_you_mean(unknown[0], valid)}")
    if spec.source.get("kind") != "measurement":
        raise InputError(f"job file '{path}': corners, laps and [schedule] need a measurement source "
                         f"([source] kind = \"measurement\"), not kind = '{spec.source.get('kind')}'")
    bad = [n for n in spec.corners if not CORNER_NAME.match(n)]
    if bad:
        raise InputError(f"job file '{path}': corner name '{bad[0]}' is not a folder name: letters, digits, "
                         "'_' and '-', e.g. front_left")
    if spec.corners and (spec.model or {}).get("kind") != "suspension":
        raise InputError(f"job file '{path}': [corners] need a suspension model ([model] kind = \"suspension\")")


def _corner(spec: ScheduleFile, source: dict, corner: CornerSpec | None, path: Path) -> dict:
    """One corner's side, model section, channels, flip and outputs: its own keys over the job's."""
    model = dict(spec.model) if spec.model else None
    outputs = dict(spec.outputs)
    if corner is None:
        return {"side": (model or {}).get("side", "left"), "model": (model or {}).get("file"),
                "channels": source.get("channels"), "flip": list(source.get("flip") or []),
                "where": f"job file '{path}', [source]", "model_section": model, "outputs": outputs}
    model.update(side=corner.side, **({"file": corner.model} if corner.model else {}))
    if corner.rainflow is not None:
        outputs["rainflow"] = corner.rainflow
    flip = corner.flip if corner.flip is not None else source.get("flip") or []
    name = next(n for n, c in spec.corners.items() if c is corner)
    return {"side": corner.side, "model": model.get("file"), "channels": corner.channels or source.get("channels"),
            "flip": list(flip), "where": f"job file '{path}', [corners.{name}]", "model_section": model,
            "outputs": outputs}


def _laps_of(corner: CornerSpec | None, shared: tuple, base_dir: Path, where: str, path: Path) -> list[str]:
    """A corner's lap files: its own where it names them, else the [source]'s."""
    if corner is not None and (corner.file is not None or corner.files is not None):
        return lap_files(corner.file, corner.files, base_dir, where)
    return lap_files(*shared, base_dir, f"job file '{path}', [source]")


def _piece(spec: ScheduleFile, source: dict, own: str | None, corner: str, info: dict, lap: str | None, file: str,
           path: Path) -> Piece:
    """One corner on one lap as a job, validated as a job file (its errors name the job file and the key)."""
    job_raw = {"name": "/".join(p for p in (spec.name, own, lap) if p),
               "source": {**source, "file": file, "channels": info["channels"],
                          **({"flip": info["flip"]} if info["flip"] else {})},
               "conditioning": spec.conditioning, "outputs": info["outputs"], **(spec.model_extra or {}),
               **({"model": info["model_section"]} if info["model_section"] is not None else {}),
               **({"fe": spec.fe} if spec.fe is not None else {}),
               "base_dir": path.resolve().parent, "job_file": path.resolve()}
    job = validate_file(Job, job_raw, "job file", str(path), tags=_TAGS)
    return Piece(corner, lap, "/".join(p for p in (own, lap) if p), job, fingerprint(job))


def _inputs(path: Path, pieces: list[Piece]) -> list[Path]:
    seen: dict[Path, None] = {path.resolve(): None}
    for piece in pieces:
        seen.update(dict.fromkeys(p.resolve() for p in _piece_inputs(piece.job)))
    return list(seen)


def _piece_inputs(job: Job) -> list[Path]:
    files = [p for p in job.input_files() if p != job.job_file]
    if job.fe is not None:
        files.append(job.resolve(job.fe.unit_loads))
    return files


def fingerprint(job: Job) -> str:
    """A hash of what a piece computes from: its job (every key) and the size and time of each input file.

    Parameters
    ----------
    job : Job
        The piece's job.

    Returns
    -------
    str
        A hex digest; equal digests mean the piece's results still stand.
    """
    import roadload

    digest = hashlib.sha256(job.model_dump_json().encode())
    digest.update(roadload.__version__.encode())
    for p in _piece_inputs(job):
        stat = p.stat() if p.is_file() else None
        digest.update(json.dumps([str(p.resolve()), stat and stat.st_size, stat and stat.st_mtime_ns]).encode())
    return digest.hexdigest()


def preflight(schedule: Schedule, where: dict[str, str]) -> None:
    """Every lap file exists and holds the corner's channels, every model file loads: before any simulation.

    Parameters
    ----------
    schedule : Schedule
        The expanded schedule.
    where : dict of str to str
        The section of each corner, for messages.
    """
    from roadload import suspension

    names_of: dict[Path, tuple[str, ...]] = {}
    models: set[Path] = set()
    for piece in schedule.pieces:
        job, corner = piece.job, piece.corner
        path = job.resolve(job.source.file)
        if not path.is_file():
            raise InputError(f"{where[corner]}: measurement file '{job.source.file}' does not exist ({path})")
        if path not in names_of:
            names_of[path] = _channel_names(path)
        missing = [c for c in job.source.channels.values() if c not in names_of[path]]
        if missing:
            raise InputError(f"{where[corner]}: channel '{missing[0]}' is not in '{job.source.file}' "
                             f"({did_you_mean(missing[0], names_of[path])}; its channels are: "
                             f"{', '.join(names_of[path])})")
        if job.model is not None and job.model.kind == "suspension":
            models.add(job.resolve(job.model.file))
    for model in sorted(models):
        suspension.load(model)  # a bad model file is named by its own error
    check = _name_check()
    if check is not None:  # every counted channel and curve name against each corner's model, in a second
        for corner in dict.fromkeys(p.corner for p in schedule.pieces):
            check(next(p.job for p in schedule.pieces if p.corner == corner))


def _name_check():
    """The job's check of its channel and curve names without simulating (``roadload.jobs._fatigue.check_job``)
    where this roadload has it; without it the names are checked as each piece runs."""
    try:
        from roadload.jobs._fatigue import check_job
    except ImportError:
        return None
    return check_job


def _channel_names(path: Path) -> tuple[str, ...]:
    """The channels of a measurement file, from its header where the format has one."""
    suffix = path.suffix.lower()
    if suffix in (".rsp", ".drv", ".tim", ".rpc"):
        from roadload.signals._io_rpc3 import Rpc3Blocks

        return tuple(Rpc3Blocks(path).names)
    if suffix == ".parquet":
        from roadload.signals._readers import ParquetBlocks

        return tuple(ParquetBlocks(path).names)
    from roadload import signals

    return tuple(signals.read(path).names)
