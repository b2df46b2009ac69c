"""A results store for long sweeps: SQLite, one row per finished design, resumable.

Why SQLite: every finished chunk is written in one transaction, so a run that is
killed at any moment leaves the store with whole chunks only; the primary key
on the design key makes a second write of the same design impossible, so a
resumed run never counts a design twice.  The file is a single portable file
any tool can read (``pandas.read_sql``, ``sqlite3``).

Layout: table ``results(key TEXT PRIMARY KEY, seq INTEGER, payload TEXT)``
with ``payload`` the JSON of the design's result dict (floats kept bit-exact by
``repr``-based JSON), and table ``meta(name TEXT PRIMARY KEY, value TEXT)``
holding the study fingerprint so that a store is never resumed with a
different study.

Examples
--------
>>> import tempfile, os
>>> path = os.path.join(tempfile.mkdtemp(), "r.sqlite")
>>> with ResultStore(path, fingerprint="abc") as st:
...     st.write([("d1", 0, {"doc": 0.5}), ("d2", 1, {"doc": 0.25})])
...     sorted(st.done_keys())
2
['d1', 'd2']
"""

from __future__ import annotations

import json
import math
import sqlite3
from pathlib import Path
from typing import Iterable, Iterator

from ..io.errors import InputError

__all__ = ["ResultStore"]


def _encode(obj):
    """JSON with non-finite floats kept (as strings) so nothing is lost silently."""
    def fix(v):
        if isinstance(v, float) and not math.isfinite(v):
            return {"__float__": repr(v)}
        if isinstance(v, dict):
            return {k: fix(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [fix(x) for x in v]
        return v
    return json.dumps(fix(obj), separators=(",", ":"), allow_nan=False)


def _decode(text):
    def hook(d):
        if len(d) == 1 and "__float__" in d:
            return float(d["__float__"])
        return d
    return json.loads(text, object_hook=hook)


class ResultStore:
    """Append-only store of per-design results keyed by a stable design key.

    Parameters
    ----------
    path : str or Path
        SQLite file (created if missing).
    fingerprint : str
        Identifies the study (e.g. a hash of its definition).  Opening an
        existing store with another fingerprint raises :class:`InputError`
        unless ``overwrite=True`` (which empties it).
    """

    def __init__(self, path: str | Path, fingerprint: str, overwrite: bool = False):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._con = sqlite3.connect(str(self.path), timeout=60.0)
        self._con.execute("PRAGMA journal_mode=WAL")
        self._con.execute("PRAGMA synchronous=NORMAL")
        with self._con:
            self._con.execute("CREATE TABLE IF NOT EXISTS results(key TEXT PRIMARY KEY, seq INTEGER, "
                              "payload TEXT NOT NULL)")
            self._con.execute("CREATE TABLE IF NOT EXISTS meta(name TEXT PRIMARY KEY, value TEXT)")
        row = self._con.execute("SELECT value FROM meta WHERE name='fingerprint'").fetchone()
        if row is not None and row[0] != fingerprint:
            if not overwrite:
                raise InputError("this results store belongs to a different study definition; "
                                 "use another --store path or --overwrite", file=str(self.path),
                                 field="fingerprint", value=row[0])
            with self._con:
                self._con.execute("DELETE FROM results")
        elif row is not None and overwrite:
            with self._con:
                self._con.execute("DELETE FROM results")
        with self._con:
            self._con.execute("INSERT OR REPLACE INTO meta(name, value) VALUES('fingerprint', ?)",
                              (fingerprint,))
        self.fingerprint = fingerprint

    # context manager -------------------------------------------------------
    def __enter__(self) -> "ResultStore":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        if self._con is not None:
            self._con.close()
            self._con = None

    # writing ----------------------------------------------------------------
    def write(self, rows: Iterable[tuple[str, int, dict]]) -> int:
        """Write finished designs ``(key, seq, result)`` in one transaction.

        Returns the number of rows newly stored; a key already present is kept
        as it was (``INSERT OR IGNORE``), so nothing is counted twice.
        """
        rows = [(k, int(s), _encode(r)) for k, s, r in rows]
        with self._con:
            before = self._con.total_changes
            self._con.executemany("INSERT OR IGNORE INTO results(key, seq, payload) VALUES(?, ?, ?)", rows)
            return self._con.total_changes - before

    def set_meta(self, name: str, value) -> None:
        with self._con:
            self._con.execute("INSERT OR REPLACE INTO meta(name, value) VALUES(?, ?)", (name, _encode(value)))

    def get_meta(self, name: str, default=None):
        row = self._con.execute("SELECT value FROM meta WHERE name=?", (name,)).fetchone()
        return default if row is None else _decode(row[0])

    # reading ----------------------------------------------------------------
    def done_keys(self) -> set[str]:
        return {r[0] for r in self._con.execute("SELECT key FROM results")}

    def __len__(self) -> int:
        return int(self._con.execute("SELECT COUNT(*) FROM results").fetchone()[0])

    def rows(self) -> Iterator[tuple[str, int, dict]]:
        """All stored rows in task order (``seq``), whatever order they finished in."""
        for k, s, p in self._con.execute("SELECT key, seq, payload FROM results ORDER BY seq, key"):
            yield k, s, _decode(p)

    def to_frame(self):
        """The results as a pandas DataFrame (one row per design, in task order)."""
        import pandas as pd
        recs = []
        for k, s, r in self.rows():
            rec = {"key": k, "seq": s}
            rec.update(r)
            recs.append(rec)
        return pd.DataFrame.from_records(recs)
