"""Running a schedule: its pieces on an executor, then one results folder with the totals and one report.

Each piece (one corner on one lap, :mod:`roadload.jobs._schedule`) is run by :func:`roadload.jobs.run`,
the single job's own door (in memory, or streamed when its record is long), into a work folder beside
the target, ``.<target>.pieces/<corner>/<lap>``, each piece's folder written atomically. The pieces run
in parallel on a study executor (serial, or Dask: local processes or a scheduler's workers). When all
have finished, the results folder is assembled in a staging folder (the pieces' folders linked in,
``summary.json`` with the totals, ``damage.csv``, ``report.html``) and renamed into place
(:func:`roadload._io.results_folder`): an interrupted schedule never leaves a half-written results folder.

A re-run resumes: a piece whose folder in the work folder (or in the finished results folder of an
earlier run) carries the same fingerprint (its job and its input files' sizes and times) is not run
again; only new or changed pieces are.
"""

from __future__ import annotations

import json
import os
import shutil
import time
from collections.abc import Callable
from pathlib import Path

from roadload.errors import InputError, RoadloadError
from roadload.jobs._schedule import Piece, Schedule

Progress = Callable[[str, float | None], None]


def work_folder(target: Path) -> Path:
    """The folder beside ``target`` where a schedule's pieces are written until the results are assembled."""
    resolved = Path(target).resolve()
    return resolved.parent / f".{resolved.name}.pieces"


def _mark(work: Path, piece: Piece) -> Path:
    folder = work / piece.folder
    return folder.parent / f".{folder.name}.fingerprint"


def _finished(work: Path, piece: Piece) -> bool:
    mark = _mark(work, piece)
    return ((work / piece.folder / "summary.json").is_file() and mark.is_file()
            and mark.read_text(encoding="utf-8").strip() == piece.fingerprint)


def run_pieces(work: str, chunk: list[Piece]) -> list[dict]:
    """Run the pieces of ``chunk`` into ``work`` (on a worker) and return one row each.

    Parameters
    ----------
    work : str
        The schedule's work folder.
    chunk : list of Piece
        The pieces to run.

    Returns
    -------
    list of dict
        ``folder``, ``status`` (``ok`` or ``failed``), ``reason`` and ``wall_time`` (s) per piece.
    """
    from roadload._io import atomic_write_text
    from roadload.jobs import run

    rows = []
    for piece in chunk:
        start = time.perf_counter()
        row = {"folder": piece.folder, "status": "ok", "reason": ""}
        try:
            run(piece.job, Path(work) / piece.folder)
            atomic_write_text(_mark(Path(work), piece), piece.fingerprint + "\n")
        except (RoadloadError, ValueError, ArithmeticError, OSError) as exc:
            row.update(status="failed", reason=f"{type(exc).__name__}: {' '.join(str(exc).split())}")
        row["wall_time"] = time.perf_counter() - start
        rows.append(row)
    return rows


def _link_tree(source: Path, target: Path) -> None:
    """``source``'s files in ``target`` as hard links (copies where the file system has none)."""

    def link(src, dst):
        try:
            os.link(src, dst)
        except OSError:
            shutil.copy2(src, dst)

    shutil.copytree(source, target, copy_function=link)


def _adopt(target: Path, work: Path, pieces: list[Piece]) -> int:
    """Bring the unchanged pieces of an earlier, finished results folder into the work folder; their number."""
    from roadload._io import atomic_write_text

    summary = target / "summary.json"
    if not summary.is_file():
        return 0
    try:
        earlier = json.loads(summary.read_text(encoding="utf-8")).get("schedule", {}).get("pieces", [])
    except (json.JSONDecodeError, AttributeError):
        return 0
    known = {p.get("folder"): p.get("fingerprint") for p in earlier if isinstance(p, dict)}
    adopted = 0
    for piece in pieces:
        source = target / piece.folder
        if (known.get(piece.folder) == piece.fingerprint and (source / "summary.json").is_file()
                and not _finished(work, piece)):
            shutil.rmtree(work / piece.folder, ignore_errors=True)
            (work / piece.folder).parent.mkdir(parents=True, exist_ok=True)
            _link_tree(source, work / piece.folder)
            atomic_write_text(_mark(work, piece), piece.fingerprint + "\n")
            adopted += 1
    return adopted


def run_schedule(schedule: Schedule, target: str | Path, executor=None, progress: Progress | None = None,
                 force: bool = False) -> Path:
    """Run every piece of ``schedule`` (the unfinished ones) and write its results folder with the totals.

    Parameters
    ----------
    schedule : Schedule
        A schedule from :func:`roadload.jobs.load_schedule` (its inputs already checked).
    target : str or Path
        The results folder: one subfolder per corner (and lap), ``summary.json``, ``damage.csv``,
        ``report.html``; replaced atomically when everything is done.
    executor : object, optional
        A study executor (``map_chunks``); default serial, in this process.
    progress : callable, optional
        ``progress(message, fraction)`` told as pieces finish.
    force : bool
        Replace a non-empty ``target`` roadload did not write.

    Returns
    -------
    Path
        ``target``.

    Raises
    ------
    RoadloadError
        When a piece failed, naming each failed piece and its reason; the finished pieces are kept
        in the work folder and a re-run does not run them again.
    """
    from roadload._io import check_results_target, prepare_folder, results_folder
    from roadload.study._execute import SerialExecutor

    step = progress or (lambda _message, _fraction=None: None)
    target = Path(target)
    check_results_target(target, schedule.inputs, force)
    work = work_folder(target)
    prepare_folder(work, schedule.inputs, force=True)  # hidden and roadload's own: kept only until assembled
    adopted = _adopt(target, work, schedule.pieces)
    pending = [p for p in schedule.pieces if not _finished(work, p)]
    total = len(schedule.pieces)
    done, failures, walls = total - len(pending), [], {}
    step(f"schedule: {done} of {total} pieces finished ({adopted} from the earlier results), {len(pending)} to run",
         done / total)
    executor = executor or SerialExecutor()
    for rows in executor.map_chunks(run_pieces, str(work), [[p] for p in pending], ()):
        for row in rows:
            done += 1
            walls[row["folder"]] = row["wall_time"]
            if row["status"] != "ok":
                failures.append(f"{row['folder']}: {row['reason']}")
        step(f"schedule: {done} of {total} pieces finished, {len(failures)} failed", done / total)
    if failures:
        raise RoadloadError(f"schedule '{schedule.name}': {len(failures)} of {total} piece(s) failed (the "
                            f"{total - len(failures)} finished are kept in {work} and a re-run does not run them "
                            f"again): " + "; ".join(failures))
    summary = schedule_summary(schedule, {p.folder: _read_summary(work / p.folder) for p in schedule.pieces}, walls)
    step("schedule: totals and report", None)
    with results_folder(target, schedule.inputs, force) as staging:
        write_schedule_folder(staging, summary, {p.folder: work / p.folder for p in schedule.pieces})
    shutil.rmtree(work, ignore_errors=True)
    return target


def _read_summary(folder: Path) -> dict:
    try:
        return json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise InputError(f"{folder / 'summary.json'}: cannot be read: {exc}") from None


def schedule_summary(schedule: Schedule, summaries: dict[str, dict], walls: dict[str, float] | None = None) -> dict:
    """The schedule's ``summary.json``: corners, laps, pieces, the scaling, damage and peaks per corner.

    Parameters
    ----------
    schedule : Schedule
        The schedule run.
    summaries : dict of str to dict
        Each piece's summary, by its folder.
    walls : dict of str to float, optional
        Each piece's run time (s) where it ran now.

    Returns
    -------
    dict
        ``schedule`` (what was run and how the damage is scaled), ``damage`` and ``peaks``
        (:func:`roadload.jobs._totals.totals`).
    """
    from roadload.jobs._totals import scale_factor, totals

    walls = walls or {}
    groups = list(schedule.corners)
    items = [lap["name"] or "" for lap in schedule.laps]
    factor, statement = scale_factor(schedule.scaling.model_dump(), len(items))
    keyed = {(p.corner, p.lap or ""): summaries[p.folder] for p in schedule.pieces}
    damage, peaks = totals(keyed, groups, items, factor)
    return {
        "schedule": {
            "kind": "schedule", "name": schedule.name, "item": "lap",
            "corners": schedule.corners, "laps": schedule.laps,
            "pieces": [{"corner": p.corner, "lap": p.lap or "", "folder": p.folder,
                        "fingerprint": p.fingerprint, "wall_time_s": walls.get(p.folder)} for p in schedule.pieces],
            "scaling": {**schedule.scaling.model_dump(exclude_none=True), "factor": factor, "statement": statement},
        },
        "damage": damage,
        "peaks": peaks,
    }


def write_schedule_folder(folder: Path, summary: dict, pieces: dict[str, Path]) -> None:
    """Into ``folder`` (a staging folder): the pieces' folders, ``summary.json``, ``damage.csv``, ``report.html``.

    Parameters
    ----------
    folder : Path
        The folder to fill.
    summary : dict
        The totals (:func:`schedule_summary`, or a batch's).
    pieces : dict of str to Path
        Each piece's folder inside ``folder`` -> where its results are now (linked in); empty when
        they are in place already.
    """
    from roadload._io import atomic_write_text, write_json
    from roadload.report import write_report

    for name, source in pieces.items():
        (folder / name).parent.mkdir(parents=True, exist_ok=True)
        _link_tree(source, folder / name)
    write_json(folder / "summary.json", summary)
    atomic_write_text(folder / "damage.csv", damage_table(summary).to_csv(index=False))
    write_report(folder)


def damage_table(summary: dict):
    """The damage of a schedule's summary as one long table: corner, channel, lap, kind, damage (and totals).

    Parameters
    ----------
    summary : dict
        A schedule's or batch's summary.

    Returns
    -------
    pandas.DataFrame
        One row per group, channel and item, then a ``total`` and a ``scaled`` row per group and channel.
    """
    import pandas as pd

    item = summary["schedule"].get("item", "lap")
    rows = []
    for group, channels in summary["damage"].items():
        for channel, row in channels.items():
            for lap, value in row["per_lap"].items():
                rows.append({"corner": group, "channel": channel, item: lap, "kind": row["kind"], "damage": value})
            rows.append({"corner": group, "channel": channel, item: "total", "kind": row["kind"],
                         "damage": row["total"]})
            rows.append({"corner": group, "channel": channel, item: "scaled", "kind": row["kind"],
                         "damage": row["scaled"]})
    return pd.DataFrame(rows, columns=["corner", "channel", item, "kind", "damage"])
