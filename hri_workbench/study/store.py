"""The results store: one SQLite file, one row per finished run, and the claims of live runners.

DESIGN §7–8: a study killed at any moment resumes without redoing a finished run and without
losing one. So:

- only the runner process writes (workers return their results to it);
- each result is written in one transaction, together with the release of its claim, in WAL mode
  (a killed writer leaves the last committed transaction, never half a row);
- before a runner submits a run it claims the run's key (``BEGIN IMMEDIATE``: one writer at a
  time), so two runners on one store never run the same key; a claim whose owner is dead is
  taken over (same host: its pid is gone or was reused, checked with psutil's process start time;
  another host: its lease, renewed by the live runner, has expired);
- each grid's content hash and keys are kept, and so is each run's name and version: a changed
  grid, or another version of a run under a stored configuration, is refused, not mixed.

Arrays (per-sample test errors, loss curves) are kept in the run's row as ``np.savez`` bytes (the
``.npy`` format of ``np.save``, one member per array) and read back with
``np.load(allow_pickle=False)``. sqlite3 and pandas do the work; the claim protocol is written
here because no library does it for SQLite.
"""

from __future__ import annotations

import io
import json
import os
import socket
import sqlite3
import time
import uuid
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import psutil

from .grid import Grid, RunSpec, canonical_json

__all__ = ["LEASE_SECONDS", "Owner", "Store", "StoreError"]

#: How long a claim of a runner on another host stays valid without being renewed.
LEASE_SECONDS = 15 * 60.0

_SCHEMA = """
CREATE TABLE IF NOT EXISTS runs (
    key TEXT PRIMARY KEY, config_key TEXT NOT NULL, run TEXT NOT NULL, version TEXT NOT NULL,
    seed INTEGER NOT NULL, status TEXT NOT NULL, config TEXT NOT NULL, metrics TEXT NOT NULL,
    info TEXT NOT NULL, error TEXT, seconds REAL, profile TEXT, versions TEXT, host TEXT,
    started REAL, finished REAL, arrays BLOB
);
CREATE INDEX IF NOT EXISTS runs_config_key ON runs (config_key);
CREATE TABLE IF NOT EXISTS claims (
    key TEXT PRIMARY KEY, owner TEXT NOT NULL, host TEXT NOT NULL, pid INTEGER NOT NULL,
    pid_start REAL NOT NULL, lease_until REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS grids (
    name TEXT PRIMARY KEY, hash TEXT NOT NULL, run TEXT NOT NULL, version TEXT NOT NULL,
    source TEXT, updated REAL
);
CREATE TABLE IF NOT EXISTS grid_runs (
    grid TEXT NOT NULL, key TEXT NOT NULL, config TEXT NOT NULL, seed INTEGER NOT NULL,
    position INTEGER NOT NULL, PRIMARY KEY (grid, key)
);
"""
_COLUMNS = (
    "key, config_key, run, version, seed, status, config, metrics, info, error, seconds, "
    "profile, versions, host, started, finished"
)


class StoreError(RuntimeError):
    """The store refuses an operation that would mix results (changed grid, other version)."""


@dataclass(frozen=True)
class Owner:
    """Who holds a claim: a runner process (host, pid, the process's start time, a nonce)."""

    id: str
    host: str
    pid: int
    pid_start: float

    @classmethod
    def this_process(cls) -> Owner:
        """A new owner id for a runner in this process."""
        pid = os.getpid()
        host = socket.gethostname()
        start = psutil.Process(pid).create_time()
        return cls(f"{host}:{pid}:{uuid.uuid4().hex[:12]}", host, pid, start)


def _alive(host: str, pid: int, pid_start: float, lease_until: float, me: Owner) -> bool:
    """Whether a claim's owner may still be running its run."""
    if host != me.host:
        return lease_until > time.time()
    if pid == me.pid:
        return False  # an earlier runner of this very process has ended (runners do not nest)
    try:
        return abs(psutil.Process(pid).create_time() - pid_start) < 1e-2
    except (psutil.NoSuchProcess, psutil.AccessDenied, psutil.ZombieProcess):
        return False


def pack_arrays(arrays: Mapping[str, np.ndarray]) -> bytes:
    """Arrays as ``np.savez`` bytes (numeric arrays only: object arrays would need pickle)."""
    buf = io.BytesIO()
    checked = {}
    for name, value in arrays.items():
        arr = np.asarray(value)
        if arr.dtype.hasobject:
            raise TypeError(f"array {name!r} has dtype object; store numeric arrays only")
        checked[name] = arr
    np.savez(buf, **checked)
    return buf.getvalue()


def unpack_arrays(blob: bytes | None) -> dict[str, np.ndarray]:
    """The arrays of :func:`pack_arrays`, read without pickle."""
    if not blob:
        return {}
    with np.load(io.BytesIO(blob), allow_pickle=False) as npz:
        return {name: npz[name] for name in npz.files}


class Store:
    """A study's SQLite store (created on first use).

    Parameters
    ----------
    path : str or Path
        The database file, e.g. ``reports/study.sqlite``.
    """

    def __init__(self, path: str | os.PathLike) -> None:
        self.path = Path(path)
        self._conn: sqlite3.Connection | None = None

    def __repr__(self) -> str:
        return f"Store({str(self.path)!r})"

    # -- the connection ----------------------------------------------------------------------

    @property
    def conn(self) -> sqlite3.Connection:
        """The connection (opened on first use, in this process)."""
        if self._conn is None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            conn = sqlite3.connect(self.path, timeout=60.0, isolation_level=None)
            conn.execute("PRAGMA journal_mode=WAL")
            conn.execute("PRAGMA synchronous=NORMAL")  # WAL + NORMAL: a commit survives a kill
            conn.execute("PRAGMA busy_timeout=60000")
            conn.executescript(_SCHEMA)
            self._conn = conn
        return self._conn

    def close(self) -> None:
        """Close the connection (it reopens on next use)."""
        if self._conn is not None:
            self._conn.close()
            self._conn = None

    def _transaction(self):
        return _Immediate(self.conn)

    # -- grids -------------------------------------------------------------------------------

    def register_grid(self, grid: Grid, *, allow_changed: bool = False) -> None:
        """Record ``grid`` (its hash and keys); refuse another version or a changed grid.

        Raises
        ------
        StoreError
            When runs of another version of ``grid.run`` are stored under one of its
            configurations, or when a grid of that name with other runs is stored and
            ``allow_changed`` is false (the message says which configurations changed).
        """
        specs = grid.runs
        with self._transaction() as conn:
            self._check_versions(conn, grid, specs)
            row = conn.execute("SELECT hash FROM grids WHERE name = ?", (grid.name,)).fetchone()
            if row is not None and row[0] != grid.content_hash and not allow_changed:
                raise StoreError(self._changed_message(conn, grid, specs))
            conn.execute(
                "INSERT OR REPLACE INTO grids VALUES (?, ?, ?, ?, ?, ?)",
                (grid.name, grid.content_hash, grid.run, grid.version, grid.source, time.time()),
            )
            conn.execute("DELETE FROM grid_runs WHERE grid = ?", (grid.name,))
            conn.executemany(
                "INSERT INTO grid_runs VALUES (?, ?, ?, ?, ?)",
                [
                    (grid.name, s.key, canonical_json(s.config), s.seed, i)
                    for i, s in enumerate(specs)
                ],
            )

    @staticmethod
    def _check_versions(conn, grid: Grid, specs: Sequence[RunSpec]) -> None:
        wanted = {s.config_key: s for s in specs}
        rows = conn.execute(
            "SELECT DISTINCT config_key, version FROM runs WHERE run = ? AND version != ?",
            (grid.run, grid.version),
        ).fetchall()
        clash = [(wanted[ck], v) for ck, v in rows if ck in wanted]
        if clash:
            spec, version = clash[0]
            raise StoreError(
                f"grid {grid.name!r}: the store holds {len(clash)} run(s) of {grid.run!r} "
                f"version {version!r} under configurations of this grid, which runs version "
                f"{grid.version!r} (e.g. config {canonical_json(spec.config)}, seed "
                f"{spec.seed}); results of two versions are not mixed: use another --store, "
                "or delete those runs"
            )

    @staticmethod
    def _changed_message(conn, grid: Grid, specs: Sequence[RunSpec]) -> str:
        old = dict(conn.execute("SELECT key, config FROM grid_runs WHERE grid = ?", (grid.name,)))
        new = {s.key: canonical_json(s.config) for s in specs}
        added = sorted({new[k] for k in new.keys() - old.keys()})
        removed = sorted({old[k] for k in old.keys() - new.keys()})
        lines = [
            f"grid {grid.name!r} differs from the grid of that name already in the store "
            f"({len(added)} configuration(s) added, {len(removed)} removed); "
            "pass --allow-changed (allow_changed=True) to replace it, or rename the grid"
        ]
        lines += [f"  + {c}" for c in added[:10]] + [f"  - {c}" for c in removed[:10]]
        return "\n".join(lines)

    def grid_keys(self, name: str) -> list[str]:
        """The keys of the stored grid ``name``, in its order."""
        rows = self.conn.execute(
            "SELECT key FROM grid_runs WHERE grid = ? ORDER BY position", (name,)
        )
        return [r[0] for r in rows]

    # -- claims ------------------------------------------------------------------------------

    def statuses(self, keys: Iterable[str]) -> dict[str, str]:
        """The stored status (``done``/``failed``) of each of ``keys`` that has a row."""
        keys = list(keys)
        out = {}
        for i in range(0, len(keys), 900):  # SQLite's limit on bound parameters
            part = keys[i : i + 900]
            marks = ",".join("?" * len(part))
            query = f"SELECT key, status FROM runs WHERE key IN ({marks})"
            out.update(dict(self.conn.execute(query, part)))
        return out

    def live_claims(self, me: Owner | None = None) -> dict[str, str]:
        """Claims whose owner may still be running: key → owner id."""
        me = me or Owner.this_process()
        rows = self.conn.execute("SELECT key, owner, host, pid, pid_start, lease_until FROM claims")
        return {k: o for k, o, *rest in rows if o == me.id or _alive(*rest, me)}

    def claim(
        self, specs: Sequence[RunSpec], owner: Owner, limit: int, *, retry_failed: bool = False
    ) -> tuple[list[RunSpec], set[str]]:
        """Claim up to ``limit`` of ``specs`` for ``owner``, in one ``BEGIN IMMEDIATE``.

        A spec is skipped when it is stored (done, or failed unless ``retry_failed``) or claimed
        by a live owner; a dead owner's claim is taken over.

        Returns
        -------
        (list of RunSpec, set of str)
            The specs claimed, and the keys that were skipped (not to be offered again).
        """
        claimed: list[RunSpec] = []
        skipped: set[str] = set()
        with self._transaction() as conn:
            stored = self.statuses(s.key for s in specs)
            rows = conn.execute("SELECT key, owner, host, pid, pid_start, lease_until FROM claims")
            held = {k: _alive(*rest, owner) for k, o, *rest in rows if o != owner.id}
            lease = time.time() + LEASE_SECONDS
            for spec in specs:
                if len(claimed) >= limit:
                    break
                status = stored.get(spec.key)
                if status == "done" or (status == "failed" and not retry_failed):
                    skipped.add(spec.key)
                    continue
                if held.get(spec.key):
                    skipped.add(spec.key)
                    continue
                conn.execute(
                    "INSERT OR REPLACE INTO claims VALUES (?, ?, ?, ?, ?, ?)",
                    (spec.key, owner.id, owner.host, owner.pid, owner.pid_start, lease),
                )
                claimed.append(spec)
        return claimed, skipped

    def renew(self, owner: Owner) -> None:
        """Extend the lease of every claim of ``owner``."""
        with self._transaction() as conn:
            conn.execute(
                "UPDATE claims SET lease_until = ? WHERE owner = ?",
                (time.time() + LEASE_SECONDS, owner.id),
            )

    def release(self, owner: Owner, keys: Iterable[str] | None = None) -> None:
        """Drop ``owner``'s claims (all of them, or those of ``keys``)."""
        with self._transaction() as conn:
            if keys is None:
                conn.execute("DELETE FROM claims WHERE owner = ?", (owner.id,))
            else:
                conn.executemany(
                    "DELETE FROM claims WHERE owner = ? AND key = ?",
                    [(owner.id, k) for k in keys],
                )

    # -- results -----------------------------------------------------------------------------

    def record(self, spec: RunSpec, outcome: Mapping, owner: Owner | None = None) -> None:
        """Write one run's outcome and release its claim, in one transaction.

        ``outcome`` is what :func:`hri_workbench.study.runner.execute` returns: ``status``,
        ``metrics``, ``arrays``, ``info``, ``error``, ``seconds``, ``profile``, ``versions``,
        ``host``, ``started``, ``finished``.
        """
        row = (
            spec.key, spec.config_key, spec.run, spec.version, spec.seed, outcome["status"],
            canonical_json(spec.config), json.dumps(outcome.get("metrics", {})),
            json.dumps(outcome.get("info", {})), outcome.get("error"), outcome.get("seconds"),
            outcome.get("profile"), json.dumps(outcome.get("versions", {})),
            outcome.get("host"), outcome.get("started"), outcome.get("finished"),
            pack_arrays(outcome.get("arrays", {})),
        )  # fmt: skip
        with self._transaction() as conn:
            conn.execute(f"INSERT OR REPLACE INTO runs VALUES ({','.join('?' * 17)})", row)
            if owner is not None:
                conn.execute("DELETE FROM claims WHERE key = ? AND owner = ?", (spec.key, owner.id))

    def _rows(self, grid: str | None, run: str | None, status: str | None) -> pd.DataFrame:
        query = f"SELECT {_COLUMNS} FROM runs"
        clauses, params = [], []
        if grid is not None:
            clauses.append("key IN (SELECT key FROM grid_runs WHERE grid = ?)")
            params.append(grid)
        if run is not None:
            clauses.append("run = ?")
            params.append(run)
        if status is not None:
            clauses.append("status = ?")
            params.append(status)
        if clauses:
            query += " WHERE " + " AND ".join(clauses)
        return pd.read_sql_query(query + " ORDER BY finished", self.conn, params=params)

    def results(
        self,
        grid: str | None = None,
        run: str | None = None,
        where: Mapping | None = None,
        *,
        status: str | None = "done",
    ) -> pd.DataFrame:
        """One row per finished run, with its configuration and metrics as columns.

        The columns: key, run, version, seed, status, seconds, profile, every configuration
        field (nested ones flattened to ``"a.b"``; one that clashes with a metric or a fixed
        column is named ``"config.<field>"``), every metric.

        Parameters
        ----------
        grid : str, optional
            Only the runs of the stored grid of that name.
        run : str, optional
            Only the runs of that registered run.
        where : dict, optional
            Configuration fields (flattened names) and the values they must have.
        status : str or None, default "done"
            ``"failed"`` for the failed runs, None for both (an extension of the issue's API).
        """
        rows = self._rows(grid, run, status)
        fixed = rows[["key", "run", "version", "seed", "status", "seconds", "profile"]]
        configs = pd.json_normalize([json.loads(c) for c in rows["config"]])
        metrics = pd.DataFrame([json.loads(m) for m in rows["metrics"]])
        overlap = set(configs.columns) & (set(metrics.columns) | set(fixed.columns))
        configs = configs.rename(columns={c: f"config.{c}" for c in overlap})
        out = pd.concat([fixed, configs, metrics], axis=1)
        for name, value in (where or {}).items():
            if name not in out.columns:
                return out.iloc[0:0]
            out = out[out[name] == value]
        return out.reset_index(drop=True)

    def arrays(self, key: str) -> dict[str, np.ndarray]:
        """The arrays of the run ``key`` (a ``KeyError`` if it is not stored)."""
        row = self.conn.execute("SELECT arrays FROM runs WHERE key = ?", (key,)).fetchone()
        if row is None:
            raise KeyError(f"no run with key {key!r} in {self.path}")
        return unpack_arrays(row[0])

    def finished(self, keys: Iterable[str]) -> dict[str, dict]:
        """The finished runs among ``keys``: key → ``metrics``, ``info``, ``seconds``, ``profile``.

        What a notebook reads back of a grid's runs (with :meth:`arrays`), e.g.
        :func:`hri_workbench.gaze.experiments.stored_runs`.
        """
        keys = list(keys)
        out = {}
        for i in range(0, len(keys), 900):
            part = keys[i : i + 900]
            marks = ",".join("?" * len(part))
            query = (
                "SELECT key, metrics, info, seconds, profile FROM runs "
                f"WHERE status = 'done' AND key IN ({marks})"
            )
            for key, metrics, info, seconds, prof in self.conn.execute(query, part):
                out[key] = {
                    "metrics": json.loads(metrics),
                    "info": json.loads(info) if info else {},
                    "seconds": seconds,
                    "profile": prof,
                }
        return out

    def failed(self, grid: str | None = None) -> pd.DataFrame:
        """The failed runs: key, run, config (a dict), seed, error (the traceback)."""
        rows = self._rows(grid, None, "failed")
        out = rows[["key", "run", "config", "seed", "error"]].copy()
        out["config"] = [json.loads(c) for c in out["config"]]
        return out.reset_index(drop=True)

    def seconds(self, keys: Iterable[str]) -> list[float]:
        """The run times of the finished runs among ``keys``."""
        keys = list(keys)
        out = []
        for i in range(0, len(keys), 900):
            part = keys[i : i + 900]
            marks = ",".join("?" * len(part))
            query = f"SELECT seconds FROM runs WHERE status = 'done' AND key IN ({marks})"
            out += [r[0] for r in self.conn.execute(query, part) if r[0] is not None]
        return out

    def profiles(self, keys: Iterable[str]) -> dict[str, str]:
        """The profile each stored run of ``keys`` ran under."""
        keys = list(keys)
        out = {}
        for i in range(0, len(keys), 900):
            part = keys[i : i + 900]
            query = f"SELECT key, profile FROM runs WHERE key IN ({','.join('?' * len(part))})"
            out.update(dict(self.conn.execute(query, part)))
        return out


class _Immediate:
    """``with``: a ``BEGIN IMMEDIATE`` transaction, committed on success, rolled back on error."""

    def __init__(self, conn: sqlite3.Connection) -> None:
        self.conn = conn

    def __enter__(self) -> sqlite3.Connection:
        self.conn.execute("BEGIN IMMEDIATE")
        return self.conn

    def __exit__(self, kind, value, tb) -> None:
        self.conn.execute("COMMIT" if kind is None else "ROLLBACK")
