"""Where a study keeps its rows: part files as tasks finish, then one results table.

``DIR/parts/*.parquet`` -- each batch's rows, written whole or not at all (a temporary
file, then a rename) as soon as the batch is back, so a driver killed with SIGKILL loses at
most the tasks in flight.  A rerun reads the parts and skips every task id they hold.

``DIR/results.parquet`` -- every task of the current spec exactly once, in the spec's order,
written whole or not at all when the study is complete.

``DIR/.lock`` -- held while a driver works on the folder, so two drivers never share one
(the kernel releases it when the driver dies, however it dies).
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import time
from collections.abc import Iterable, Sequence
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from ..errors import InvalidParameterError
from ..io.atomic import atomic_write
from .tasks import FLIGHT_COLUMNS, ROW_COLUMNS

__all__ = ["SCHEMA", "Store", "read_table"]

#: the Parquet type of each kind of column of :data:`~antpath.study.tasks.ROW_COLUMNS`
_ARROW_TYPES = {"text": pa.string(), "cells": pa.list_(pa.int64()), "int": pa.int64(),
                "float": pa.float64(), "bool": pa.bool_()}
#: the columns of the results table (docs/study.md describes each)
SCHEMA = pa.schema([(name, _ARROW_TYPES[kind]) for name, kind in ROW_COLUMNS])
#: merge the parts into one when a run starts with more than this many
_COMPACT_AT = 64


def _write_table(table: pa.Table, path: Path) -> Path:
    return atomic_write(path, lambda tmp: pq.write_table(table, tmp))


def read_table(path) -> pa.Table:
    """A results table (or part) as a ``pyarrow.Table``."""
    return pq.read_table(path)


def _read_part(path: Path) -> pa.Table | None:
    """A part file's rows, or None (with a warning naming it) when it is corrupt or no part
    of a study: its tasks then run again, and the file is left as it is."""
    import warnings

    try:
        t = pq.read_table(path)
        for name in FLIGHT_COLUMNS:   # a part written before flights came
            if name not in t.column_names:
                value = "plan" if name == "kind" else None
                t = t.append_column(name, pa.array([value] * t.num_rows,
                                                   SCHEMA.field(name).type))
        missing = [n for n in SCHEMA.names if n not in t.column_names]
        if missing:
            raise ValueError(f"no column {missing[0]!r}")
        return t.select(SCHEMA.names).cast(SCHEMA)
    except Exception as exc:  # noqa: BLE001 - pyarrow raises many kinds; all mean "unreadable"
        why = " ".join(str(exc).split())[:80] or type(exc).__name__
        warnings.warn(f"{path}: not a readable part file of a study ({why}); its tasks run "
                      f"again", stacklevel=3)
        return None


class Store:
    """The part files and the results table of one study folder (see the module text)."""

    #: the files of a study folder that must be files (checked before any work)
    FILES = ("results.parquet", "summary.md", ".lock")

    def __init__(self, out):
        self.out = Path(out)
        self.check(self.out)
        self.parts = self.out / "parts"
        # the folders this store makes: removed again if the run fails before storing a row
        self._created = [d for d in (*reversed(self.parts.parents), self.parts)
                         if not d.exists()]
        self.parts.mkdir(parents=True, exist_ok=True)
        self._lock_new = not (self.out / ".lock").exists()
        self._lock = open(self.out / ".lock", "a")  # noqa: SIM115 -- held until close()
        try:
            fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self._lock.close()
            raise InvalidParameterError(f"{self.out}: another antpath study is running on "
                                        f"this folder") from None
        self._count = 0

    @classmethod
    def check(cls, out) -> None:
        """Refuse, before any work, a study folder that cannot hold a study: a file where
        it or its ``parts`` folder should be, or a folder where one of its files goes."""
        out = Path(out)
        if out.exists() and not out.is_dir():
            raise InvalidParameterError(f"{out}: is a file, not a folder")
        for name in cls.FILES:
            if (out / name).is_dir():
                raise InvalidParameterError(f"{out / name}: is a folder, not a file")
        if (out / "parts").exists() and not (out / "parts").is_dir():
            raise InvalidParameterError(f"{out / 'parts'}: is a file, not a folder")

    def close(self, failed: bool = False) -> None:
        self._lock.close()
        if failed and self._count == 0:
            # nothing was stored: leave no trace of this run (its .lock and empty folders)
            if self._lock_new:
                with contextlib.suppress(OSError):
                    (self.out / ".lock").unlink()
            for d in reversed(self._created):
                with contextlib.suppress(OSError):
                    d.rmdir()

    def __enter__(self) -> Store:
        return self

    def __exit__(self, exc_type, *exc) -> None:
        self.close(failed=exc_type is not None)

    def _part_files(self) -> list[Path]:
        return sorted(self.parts.glob("part-*.parquet"))

    def load(self) -> dict[str, dict]:
        """Every stored row by task id, merging the parts into one file first when there are
        many.  Of repeats the first is kept, unless it is an ``error`` row and a later one
        (a retry, ``run_study(retry_errors=True)``) is not."""
        files, tables = [], []
        for f in self._part_files():
            t = _read_part(f)
            if t is not None:
                files.append(f)
                tables.append(t)
        rows: dict[str, dict] = {}
        for t in tables:
            for r in t.to_pylist():
                kept = rows.get(r["task_id"])
                if kept is None or (kept["status"] == "error" and r["status"] != "error"):
                    rows[r["task_id"]] = r
        if len(files) > _COMPACT_AT:
            self._compact(list(rows.values()), files)
        return rows

    def _compact(self, rows: list[dict], files: Sequence[Path]) -> None:
        # written before the old parts go: a crash in between leaves repeats, never a loss
        self.add(rows)
        for f in files:
            f.unlink(missing_ok=True)

    def add(self, rows: Iterable[dict]) -> Path | None:
        """Write ``rows`` as one new part file (whole or not at all)."""
        rows = list(rows)
        if not rows:
            return None
        self._count += 1
        name = f"part-{time.time_ns():020d}-{os.getpid()}-{self._count:06d}.parquet"
        return _write_table(pa.Table.from_pylist(rows, schema=SCHEMA), self.parts / name)

    def finish(self, rows: Sequence[dict]) -> Path:
        """Write ``DIR/results.parquet`` from ``rows`` (one per task, in order)."""
        ids = [r["task_id"] for r in rows]
        assert len(set(ids)) == len(ids), "a task twice in the results"
        return _write_table(pa.Table.from_pylist(list(rows), schema=SCHEMA),
                            self.out / "results.parquet")
