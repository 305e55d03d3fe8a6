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

import fcntl
import os
import time
from collections.abc import Iterable, Sequence
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from ..errors import InvalidParameterError
from ..io.atomic import atomic_write

__all__ = ["SCHEMA", "Store", "read_table"]

_list3 = pa.list_(pa.int64())
#: the columns of the results table (docs/study.md describes each)
SCHEMA = pa.schema([
    ("task_id", pa.string()), ("map", pa.string()), ("scenario", pa.string()),
    ("start", _list3), ("goal", _list3), ("planner", pa.string()),
    ("setting", pa.string()), ("params", pa.string()), ("seed", pa.int64()),
    ("corner", pa.string()), ("climb_weight", pa.float64()), ("climb_mode", pa.string()),
    ("status", pa.string()), ("error", pa.string()), ("cost", pa.float64()),
    ("length", pa.float64()), ("climb", pa.float64()), ("cells", pa.int64()),
    ("optimum", pa.float64()), ("gap", pa.float64()), ("success", pa.bool_()),
    ("listed_optimum", pa.float64()), ("elapsed_s", pa.float64()),
    ("iterations", pa.int64()), ("best_iteration", pa.int64()),
    ("stop_reason", pa.string()), ("valid", pa.bool_()),
])
#: merge the parts into one when a run starts with more than this many
_COMPACT_AT = 64


def _write_table(table: pa.Table, path: Path) -> Path:
    return atomic_write(path, lambda tmp: pq.write_table(table, tmp))


def read_table(path) -> pa.Table:
    """A results table (or part) as a ``pyarrow.Table``."""
    return pq.read_table(path)


class Store:
    """The part files and the results table of one study folder (see the module text)."""

    def __init__(self, out):
        self.out = Path(out)
        if self.out.exists() and not self.out.is_dir():
            raise InvalidParameterError(f"{self.out}: is a file, not a folder")
        self.parts = self.out / "parts"
        self.parts.mkdir(parents=True, exist_ok=True)
        self._lock = open(self.out / ".lock", "a")  # noqa: SIM115 -- held until close()
        try:
            fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self._lock.close()
            raise InvalidParameterError(f"{self.out}: another antpath study is running on "
                                        f"this folder") from None
        self._count = 0

    def close(self) -> None:
        self._lock.close()

    def __enter__(self) -> Store:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _part_files(self) -> list[Path]:
        return sorted(self.parts.glob("part-*.parquet"))

    def load(self) -> dict[str, dict]:
        """Every stored row by task id, merging the parts into one file first when there are
        many.  Of repeats the first is kept, unless it is an ``error`` row and a later one
        (a retry, ``run_study(retry_errors=True)``) is not."""
        files = self._part_files()
        tables = [pq.read_table(f) for f in files]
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
