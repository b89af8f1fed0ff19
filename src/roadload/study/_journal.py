"""The study journal: every finished evaluation in an SQLite file, written as it finishes.

WAL mode, one transaction per result, so a study killed at any moment (SIGKILL, a reboot) keeps
every result that was committed; a restarted study regenerates the same designs from its seed,
looks each one up by its hash (:func:`roadload.study.design_hash`) and evaluates only the
missing ones. The journal also keeps the study's fingerprint, so a journal is never resumed by a
different study.
"""

from __future__ import annotations

import json
import sqlite3
import time
from pathlib import Path

from roadload.errors import InputError
from roadload.study._problem import Record

_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS evaluations (
    hash TEXT PRIMARY KEY,
    seq INTEGER NOT NULL,
    stage TEXT NOT NULL,
    design TEXT NOT NULL,
    status TEXT NOT NULL,
    outputs TEXT NOT NULL,
    reason TEXT NOT NULL,
    wall_time REAL NOT NULL,
    finished REAL NOT NULL
);
"""


class Journal:
    """An open journal file (use as a context manager).

    Parameters
    ----------
    path : str or pathlib.Path
        The SQLite journal file (created with its folder when missing).
    fingerprint : str
        Identity of the study (variables, bounds, model and evaluators); a journal written by a
        different study is refused.
    """

    def __init__(self, path: str | Path, fingerprint: str) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        # a reader (a user's sqlite3 shell, a dashboard) may hold a lock for a moment: wait for it
        self._db = sqlite3.connect(self.path, isolation_level=None, timeout=60.0)
        self._db.execute("PRAGMA journal_mode=WAL")
        self._db.execute("PRAGMA synchronous=NORMAL")
        self._db.executescript(_SCHEMA)
        row = self._db.execute("SELECT value FROM meta WHERE key='fingerprint'").fetchone()
        if row is None:
            self._db.execute("INSERT INTO meta VALUES ('fingerprint', ?)", (fingerprint,))
        elif row[0] != fingerprint:
            raise InputError(f"journal '{self.path}' belongs to a different study (its variables, bounds, "
                             "model or evaluators differ); write to a new --out folder or delete it")
        self._cache = {r.hash: r for r in self.records()}

    def __enter__(self) -> Journal:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        self._db.close()

    def __contains__(self, key: str) -> bool:
        return key in self._cache

    def __len__(self) -> int:
        return len(self._cache)

    def get(self, key: str) -> Record | None:
        """The record of the design with hash ``key``; None when the journal does not hold it.

        Parameters
        ----------
        key : str
            A design hash (:func:`design_hash`).
        """
        return self._cache.get(key)

    def add(self, record: Record) -> None:
        """Commit one result (its own transaction); a hash already present is kept as it is.

        Parameters
        ----------
        record : Record
            The finished evaluation.
        """
        if record.hash in self._cache:
            return
        self._write(
                "INSERT OR IGNORE INTO evaluations VALUES (?, (SELECT COUNT(*) FROM evaluations), ?, ?, ?, ?, ?, ?, ?)",
                (record.hash, record.stage, json.dumps(record.design), record.status, json.dumps(record.outputs),
                 record.reason, record.wall_time, time.time()))
        self._cache[record.hash] = record

    def records(self) -> list[Record]:
        """Every stored evaluation in the order it finished."""
        rows = self._db.execute("SELECT hash, design, status, outputs, reason, wall_time, stage "
                                "FROM evaluations ORDER BY seq").fetchall()
        return [Record(h, json.loads(d), s, json.loads(o), r, w, st) for h, d, s, o, r, w, st in rows]

    def set_meta(self, key: str, value) -> None:
        """Store a JSON-able value under ``key`` in the journal's meta table (replacing any before).

        Parameters
        ----------
        key : str
            Name of the entry.
        value : object
            A JSON-able value.
        """
        self._write("INSERT OR REPLACE INTO meta VALUES (?, ?)", (key, json.dumps(value)))

    def _write(self, sql: str, values: tuple) -> None:
        """One statement in its own transaction: committed (durable in the WAL) or not at all."""
        self._db.execute("BEGIN IMMEDIATE")
        try:
            self._db.execute(sql, values)
        except BaseException:
            self._db.execute("ROLLBACK")
            raise
        self._db.execute("COMMIT")

    def meta(self, key: str, default=None):
        """The value stored under ``key`` by :meth:`Journal.set_meta`, or ``default``.

        Parameters
        ----------
        key : str
            Name of the entry.
        default : object, optional
            Returned when there is no such entry.
        """
        row = self._db.execute("SELECT value FROM meta WHERE key=?", (key,)).fetchone()
        return default if row is None else json.loads(row[0])
