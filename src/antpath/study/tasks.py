"""The tasks of a study and what a worker does with them.

A task is one (map, scenario, planner, parameter setting, seed) under the study's rules.
Its id is a digest of that content (the map by a digest of its occupancy), so a rerun
recognises what is already done and a changed spec runs only the tasks it adds.

:func:`run_task` turns a task into one row of the results table: it solves, validates every
returned path with :func:`antpath.validate.validate_path`, and measures the gap to the
scenario's exact optimum.  A task that raises becomes a row with status ``error`` and the
message; so does a path that fails validation and a cost below the exact optimum (a bug
that must show, never a silently negative gap).

The worker side keeps the maps it was given (:func:`install_maps`) and the planners it
built, so a batch of tasks carries only their small descriptions.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import sys
import threading
from dataclasses import dataclass

from .. import cores
from ..grid import VoxelGrid
from ..planners import EXACT_PLANNERS, make_planner, warm_up
from ..problem import Problem
from ..result import Result, gap_to_optimum
from ..space import Space
from ..validate import PathInvalid, validate_path
from .flights import EXACT_FLIGHTS, run_flight
from .payload import MapPayload, grid_payload
from .spec import Query, Rules, StudySpec, setting_json
from .stats import SUCCESS_RTOL, is_optimal

__all__ = ["FLIGHT_COLUMNS", "ROW_COLUMNS", "MapPayload", "Task", "TaskOutcome", "build_tasks",
           "grid_payload", "install_maps", "query_task", "reference_task", "run_batch",
           "run_task", "task_id"]

#: bump when the meaning of a row changes, so old part files are not taken for new tasks
ROW_VERSION = 1


@dataclass(frozen=True)
class Task:
    """One run: ``planner`` with ``params`` (JSON text) on one scenario, with ``seed``.

    ``map_key`` names the grid (:class:`MapPayload`), ``given`` is the setting as the spec
    wrote it and ``optimum`` the scenario's exact optimum under ``rules`` (``nan`` when no
    path exists, ``None`` until it is known or when it could not be computed).
    """

    task_id: str
    map: str
    map_key: str
    scenario: str
    start: tuple[int, int, int]
    goal: tuple[int, int, int]
    listed_optimum: float | None
    planner: str
    given: str
    params: str
    seed: int | None
    rules: Rules
    optimum: float | None = None
    #: ``"plan"`` (one solve) or ``"fly"`` (a flight, :mod:`.flights`; ``params`` its setting)
    kind: str = "plan"
    #: a flight's prior map file by its :attr:`MapPayload.key` (shipped beside the maps)
    prior_key: str | None = None


def task_id(map_name: str, map_key: str, scenario: str, start, goal, listed_optimum,
            planner: str, params: str, seed, rules: Rules, kind: str = "plan") -> str:
    """A stable id from the content of a task (the same task in any later run)."""
    content = [ROW_VERSION, map_name, map_key, scenario, list(start), list(goal),
               listed_optimum, planner, params, seed, dataclasses.astuple(rules)]
    if kind != "plan":   # a plan task's id is what it was before flights came
        content.insert(0, kind)
    return hashlib.sha256(json.dumps(content).encode()).hexdigest()[:20]


def _task(map_name, map_key, q, planner, given, params, seed, rules, kind="plan",
          prior_key=None) -> Task:
    tid = task_id(map_name, map_key, q.label, q.start, q.goal, q.listed_optimum, planner,
                  params, seed, rules, kind)
    return Task(tid, map_name, map_key, q.label, q.start, q.goal, q.listed_optimum, planner,
                given, params, seed, rules, kind=kind, prior_key=prior_key)


def query_task(map_name: str, map_key: str, label: str, start, goal, planner: str,
               given: dict, seed: int | None, rules: Rules) -> Task:
    """A task outside a spec (the paper experiment, ``compare``): ``planner`` built with
    ``given`` here first, so a bad parameter fails in the driver, before any work."""
    built = make_planner(planner, **given)
    params = setting_json(built.get_params() if hasattr(built, "get_params") else {})
    return _task(map_name, map_key, Query(label, tuple(start), tuple(goal)), planner,
                 setting_json(given), params, seed, rules)


def reference_task(map_name: str, map_key: str, query, rules: Rules) -> Task:
    """The A* run that gives a scenario its exact optimum (the ``astar`` task itself)."""
    return _task(map_name, map_key, query, "astar", "{}", "{}", None, rules)


def build_tasks(spec: StudySpec, keys: dict[str, str]) -> tuple[list[Task], list[Task]]:
    """``(tasks, references)`` of a study: every planner task in the table's order (map,
    scenario, setting, seed; exact planners once per scenario), then the scenario's
    flights (setting, seed; ``dstar`` and ``astar`` once), and one A* reference task per
    scenario.  ``keys[map name]`` is its grid's :attr:`MapPayload.key`."""
    tasks, refs = [], []
    for m in spec.maps:
        key = keys[m.name]
        for q in m.queries:
            refs.append(reference_task(m.name, key, q, spec.rules))
            for s in spec.settings:
                seeds = [None] if s.planner in EXACT_PLANNERS else spec.seeds
                for seed in seeds:
                    tasks.append(_task(m.name, key, q, s.planner, s.given, s.params, seed,
                                       spec.rules))
            for f in spec.flights:
                seeds = [None] if f.planner in EXACT_FLIGHTS else spec.seeds
                prior = f.prior.key if f.prior is not None else None
                tasks += [_task(m.name, key, q, f.planner, f.given, f.params, seed,
                                spec.rules, "fly", prior) for seed in seeds]
    return tasks, refs


# ------------------------------------------------------------------ the worker side
_GRIDS: dict[str, VoxelGrid] = {}
_PLANNERS: dict[tuple[str, str], object] = {}
_WARM: set[tuple] = set()
#: each map's space under each rule set, built once per worker and shared by every scenario
_SPACES: dict[tuple, Space] = {}
_QUERY: list = [None, None]   # (key, Problem) of the last scenario: its seeds share one
_LOCK = threading.Lock()


def install_maps(payloads) -> None:
    """Unpack maps into this process (once per worker; a grid already held is kept)."""
    for p in payloads:
        if p.key not in _GRIDS:
            _GRIDS[p.key] = p.grid()


def clear_worker() -> None:
    """Forget the maps and planners this process holds."""
    _GRIDS.clear()
    _PLANNERS.clear()
    _WARM.clear()
    _SPACES.clear()
    _QUERY[:] = [None, None]


def _space(map_key: str, rules: Rules) -> Space:
    key = (map_key, rules)
    if key not in _SPACES:
        _SPACES[key] = Space(_GRIDS[map_key], cost=rules.cost(), corner=rules.corner)
    return _SPACES[key]


def _problem(task: Task) -> Problem:
    key = (task.map_key, task.start, task.goal, task.rules)
    if _QUERY[0] != key:
        _QUERY[:] = [key, Problem(_space(task.map_key, task.rules), task.start, task.goal)]
    return _QUERY[1]


def _planner(task: Task):
    key = (task.planner, task.given)
    if key not in _PLANNERS:
        _PLANNERS[key] = make_planner(task.planner, **json.loads(task.given))
    return _PLANNERS[key]


@dataclass
class TaskOutcome:
    """What a worker sends back for one task: its row, and the Result when asked for
    (without its problem, which the driver holds: the map is not shipped back)."""

    row: dict
    result: Result | None = None


def _finite(x) -> float | None:
    return float(x) if x is not None and math.isfinite(x) else None


#: the columns of a study's row, in order, each with its kind -- ``text``, ``cells`` (x,
#: y, z), ``int``, ``float`` or ``bool``; ``docs/study.md`` describes each, and
#: :data:`antpath.study.store.SCHEMA` is made from this list
ROW_COLUMNS = (
    ("task_id", "text"), ("map", "text"), ("scenario", "text"), ("start", "cells"),
    ("goal", "cells"), ("planner", "text"), ("setting", "text"), ("params", "text"),
    ("seed", "int"), ("corner", "text"), ("climb_weight", "float"), ("climb_mode", "text"),
    ("status", "text"), ("error", "text"), ("cost", "float"), ("length", "float"),
    ("climb", "float"), ("cells", "int"), ("optimum", "float"), ("gap", "float"),
    ("success", "bool"), ("listed_optimum", "float"), ("elapsed_s", "float"),
    ("iterations", "int"), ("best_iteration", "int"), ("stop_reason", "text"),
    ("valid", "bool"), ("kind", "text"), ("ratio", "float"), ("replans", "int"),
    ("steps", "int"), ("planning_s", "float"), ("replan_p50_s", "float"),
    ("replan_p95_s", "float"), ("replan_max_s", "float"),
)
#: the columns only ``fly`` rows fill (null in a plan row); a part file written before
#: they existed is read with them null and ``kind`` "plan"
FLIGHT_COLUMNS = ("kind", "ratio", "replans", "steps", "planning_s", "replan_p50_s",
                  "replan_p95_s", "replan_max_s")


def task_row(task: Task) -> dict:
    """The row of ``task`` before it runs: what the task says, status ``error`` (until the
    run says otherwise) and no measurement."""
    row = dict.fromkeys(name for name, _ in ROW_COLUMNS)
    row.update(
        task_id=task.task_id, map=task.map, scenario=task.scenario, start=list(task.start),
        goal=list(task.goal), planner=task.planner, setting=task.given, params=task.params,
        seed=task.seed, corner=task.rules.corner, climb_weight=task.rules.climb_weight,
        climb_mode=task.rules.climb, status="error", success=False, kind=task.kind,
        optimum=_finite(task.optimum) if task.optimum is not None else None,
        listed_optimum=task.listed_optimum)
    return row


def run_task(task: Task, *, keep_result: bool = False) -> TaskOutcome:
    """Run one task in this worker; never raises (a failure is a row with status
    ``error``)."""
    row = task_row(task)
    if task.kind == "fly":
        return _fly(task, row)
    try:
        problem = _problem(task)
        planner = _planner(task)
        warm = (task.planner, task.given, task.rules)
        if warm not in _WARM:  # compiling or loading the kernels is not timed as the run
            warm_up(planner, problem)
            _WARM.add(warm)
        result = planner.solve(problem, seed=task.seed)
    except Exception as exc:  # noqa: BLE001 -- any failure of one task is its row
        row["error"] = f"{type(exc).__name__}: {exc}"
        return TaskOutcome(row)
    stats = result.stats
    row.update(status=result.status, elapsed_s=float(result.elapsed_s),
               iterations=stats.get("iterations"), best_iteration=stats.get("best_iteration"),
               stop_reason=stats.get("stop_reason"))
    _measure(task, result, problem, row)
    out = dataclasses.replace(result, problem=None) if keep_result else None
    return TaskOutcome(row, out)


def _fly(task: Task, row: dict) -> TaskOutcome:
    """A ``fly`` task's row (:func:`.flights.run_flight`); a colony flight's kernels are
    loaded on a 3-cell problem first, so that the planning times hold no compilation."""
    try:
        if task.planner not in EXACT_FLIGHTS and (task.planner, task.given) not in _WARM:
            colony = json.loads(task.params)["params"]
            warm_up(make_planner(task.planner, **colony), _problem(task))
            _WARM.add((task.planner, task.given))
        run_flight(task, _GRIDS[task.map_key], row,
                   prior=_GRIDS[task.prior_key] if task.prior_key else None)
    except Exception as exc:  # noqa: BLE001 -- any failure of one task is its row
        row.update(status="error", error=f"{type(exc).__name__}: {exc}")
    return TaskOutcome(row)


def _measure(task: Task, result: Result, problem: Problem, row: dict) -> None:
    """Validate the path and measure it against the optimum; a broken rule makes the row
    an ``error`` (the measured numbers stay in it)."""
    optimum = task.optimum
    if optimum is None and task.planner == "astar":  # the reference: the study's yardstick
        optimum = float(result.cost) if result.solved else math.nan
        row["optimum"] = _finite(optimum)
    if not result.solved:
        if result.status == "no_path" and optimum is not None and math.isfinite(optimum):
            row.update(status="error", error=f"{task.planner} proved no path, but the exact "
                                             f"reference found one of W = {optimum!r}")
        return
    row.update(cost=float(result.cost), length=float(result.length),
               climb=float(result.climb), cells=len(result.path))
    try:
        validate_path(problem, result.path, result.cost)
        row["valid"] = True
    except PathInvalid as exc:
        row.update(valid=False, status="error", error=f"invalid path: {exc}")
        return
    if optimum is None:
        return
    if not math.isfinite(optimum):
        row.update(status="error", error="a path was found where the exact reference proved "
                                         "that none exists")
        return
    cost = float(result.cost)
    gap = gap_to_optimum(cost, optimum)
    if gap < -SUCCESS_RTOL:
        row.update(gap=gap, status="error",
                   error=f"cost W = {cost!r} is below the exact optimum W* = {optimum!r} "
                         f"(a planner or kernel bug)")
        return
    # within the success tolerance below zero is rounding (e.g. dijkstra's sum order)
    row.update(gap=max(gap, 0.0) if gap < 0 else gap, success=is_optimal(cost, optimum))


def run_batch(payloads, tasks, keep_results: bool = False,
              threads: int | None = None) -> list[TaskOutcome]:
    """Run ``tasks`` in this worker, in order (``payloads``: maps it may not hold yet), the
    colony's ants on ``threads`` threads (see :func:`share_threads`; None: as they are)."""
    with _LOCK:  # a Dask worker may run several threads; the caches are per process
        if _threaded_dask_worker():
            threads = 1  # its other threads are other tasks' cores
        if threads is not None:
            share_threads(threads)
        if payloads:
            install_maps(payloads)
        return [run_task(t, keep_result=keep_results) for t in tasks]


def _threaded_dask_worker() -> bool:
    """Whether this call runs in a Dask worker started with more than one thread
    (``dask worker --nthreads 4``): each of its threads is taken to own a core, so a
    colony there walks its ants on one thread."""
    if "distributed" not in sys.modules:  # not on a Dask worker: don't import Dask
        return False
    try:
        from distributed import get_worker

        w = get_worker()
    except (ImportError, ValueError):  # no worker here
        return False
    state = getattr(w, "state", w)
    return int(getattr(state, "nthreads", getattr(w, "nthreads", 1)) or 1) > 1


def share_threads(threads: int) -> None:
    """Let this worker's colonies walk their ants on ``threads`` numba threads (at most
    what numba was started with).

    A worker shares the machine with the other workers: a colony's parallel loop meets its
    threads at every iteration, and with more threads than cores it waits for a descheduled
    one (Complex ``paper_ls`` tasks took 3x as long with 2 workers of 2 threads each on 2
    cores).  Results do not depend on the thread count."""
    import numba

    numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))


def threads_per_worker(workers: int) -> int:
    """The numba threads of each of ``workers`` worker processes on this machine: its cores
    shared out, at least one."""
    return max(1, cores.usable_cores() // max(1, int(workers)))
