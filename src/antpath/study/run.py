"""``run_study``: a spec in, ``results.parquet``, ``summary.md`` and figures out.

The steps, in order: read the spec (:mod:`.spec`); list its tasks (:mod:`.tasks`); read
what earlier runs finished (:mod:`.store`); compute each scenario's exact optimum once (an
A* task per scenario, under the study's rules, shared by every row of the scenario); run the
missing tasks on the executor (:mod:`.engine`), storing each batch as it comes back; write
the table and the summary (:mod:`.summary`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

from ..progress import Progress
from .engine import execute
from .spec import MAX_TASKS, StudySpec, load_spec
from .store import Store
from .tasks import build_tasks, grid_payload

__all__ = ["StudyOutcome", "run_study"]


@dataclass
class StudyOutcome:
    """What a run of a study did: tasks in the study, run now, taken from earlier runs,
    rows with status ``error`` (with the first messages), and the files written."""

    tasks: int
    ran: int
    reused: int
    errors: int
    first_errors: list[str] = field(default_factory=list)
    files: list[Path] = field(default_factory=list)
    references: int = 0   #: exact-optimum runs done now that are no task of the study


def _optimum(row: dict | None) -> float | None:
    """A reference row's optimum: its cost, ``nan`` when A* proved no path, else None."""
    if row is None:
        return None
    if row["status"] == "solved":
        return row["cost"]
    return math.nan if row["status"] == "no_path" else None


def run_study(spec, out, executor, *, quiet: bool = False, formats=("png",),
              progress: bool | None = None, retry_errors: bool = False,
              max_tasks: int = MAX_TASKS) -> StudyOutcome:
    """Run the study ``spec`` (a path or a :class:`StudySpec`) into the folder ``out``.

    Tasks already in ``out`` (from an interrupted or earlier run, also of another spec)
    are not run again -- with ``retry_errors``, but those whose row is an ``error`` (say,
    after the bug behind it was fixed; a retry that succeeds replaces the error row).
    ``executor`` is an unstarted executor of :mod:`.engine`; it is started only when
    something is left to run, and closed at the end.  A spec of more than ``max_tasks``
    tasks is refused before they are built; ``out`` is checked before anything runs (and
    a folder this run created is removed again when it fails before storing a task).
    ``ran`` counts the study's tasks run now; the exact optimum of a scenario without an
    ``astar`` planner is a reference run, not one of them.
    """
    from .summary import write_summary

    Store.check(out)
    spec = spec if isinstance(spec, StudySpec) else load_spec(spec, max_tasks=max_tasks)
    payloads = {m.name: grid_payload(m.grid) for m in spec.maps}
    tasks, refs = build_tasks(spec, {n: p.key for n, p in payloads.items()})
    # the maps and the flights' prior map files, each once: workers hold grids by key
    shipped = {p.key: p for p in [*payloads.values(),
                                  *(f.prior for f in spec.flights if f.prior is not None)]}
    with Store(out) as store:
        rows = store.load()
        if retry_errors:
            rows = {k: r for k, r in rows.items() if r["status"] != "error"}
        reused = sum(t.task_id in rows for t in tasks)
        todo_refs = [t for t in refs if t.task_id not in rows]
        todo = [t for t in tasks if t.task_id not in rows]
        task_ids = {t.task_id for t in tasks}
        ran = references = 0
        if todo_refs or todo:
            wanted = {k for t in todo_refs + todo for k in (t.map_key, t.prior_key) if k}
            executor.start([p for k, p in shipped.items() if k in wanted])
            try:
                with Progress(len(todo), "study", quiet=quiet, enabled=progress) as bar:
                    def keep(outcomes):  # one part file per batch, as soon as it is back
                        nonlocal ran, references
                        batch = [o.row for o in outcomes]
                        store.add(batch)
                        rows.update((r["task_id"], r) for r in batch)
                        mine = sum(r["task_id"] in task_ids for r in batch)
                        ran += mine
                        references += len(batch) - mine
                        bar.advance(mine)

                    execute(todo_refs, executor, on_batch=keep)
                    optimum = {(t.map, t.scenario): _optimum(rows.get(t.task_id))
                               for t in refs}
                    todo = [replace(t, optimum=optimum[(t.map, t.scenario)])
                            for t in todo if t.task_id not in rows]
                    execute(todo, executor, on_batch=keep)
            finally:
                executor.close()
        table = [rows[t.task_id] for t in tasks]
        files = [store.finish(table)]
    errors = [r for r in table if r["status"] == "error"]
    files += write_summary(table, spec, out, formats=formats)
    return StudyOutcome(len(tasks), ran, reused, len(errors),
                        [f"{r['map']} {r['scenario']} {r['planner']} seed {r['seed']}: "
                         f"{r['error']}" for r in errors[:3]], files, references)
