"""Exact planners side by side: antpath's A* against three peer A* implementations.

Peers (installed in a separate venv from ``benchmarks/requirements-peers.txt``):

* ``pathplanning`` -- A* in a C++ core over a CSR graph.
* ``pathfinding3d`` -- pure-Python A* over a 3D list of node objects.
* ``python-motion-planning`` (2.x) -- Python A* with numba-compiled neighbour checks.

Cases: a 64x64x32 map of random boxes (~20 % full, fixed seed) under the ``strict`` and
``loose`` corner rules, and 20 Moving AI ``Complex`` scenarios (both rules).  Every planner
gets the same 26-connected moves with costs 1, sqrt 2, sqrt 3 and the same start and goal.
Each repetition times the map build (everything a planner needs before it can take a
query on that map) and then every query of the case; the table shows medians over the
repetitions.  A peer that cannot express a corner rule is configured as closely as its API
allows and its path is checked against the rule, so a mismatch shows up as a different
cost and ``legal = no``.

Run from the repository root::

    .venv-bench/bin/python benchmarks/exact.py            # full run (about 20 minutes)
    .venv-bench/bin/python benchmarks/exact.py --quick    # smoke run (about 3 minutes)
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import multiprocessing
import os
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path

import numpy as np

from _machine import load, machine  # benchmarks/ is on sys.path when run as a script
from antpath import AStar, CostModel, PathInvalid, Problem, VoxelGrid, validate_path
from antpath.io import load_map, load_scenarios
from antpath.problem import MOVES

DEFAULT_SHARED = Path(__file__).resolve().parents[2] / "shared"
BOXES_SHAPE = (64, 64, 32)
BOXES_FILL = 0.20
BOXES_SEED = 20240
COST = CostModel(climb_weight=0.0)
SQRT_LEN = np.sqrt((MOVES * MOVES).sum(axis=1).astype(float))


# ============================================================ cases
@dataclass
class Case:
    """One benchmark case: a map, a corner rule and its queries."""

    name: str
    occupancy: np.ndarray
    corner: str
    queries: list[tuple[tuple[int, int, int], tuple[int, int, int]]]
    listed_optima: list[float] | None = None  # Moving AI's optima (strict rule only)


def random_boxes(shape=BOXES_SHAPE, fill=BOXES_FILL, seed=BOXES_SEED):
    """Axis-aligned random boxes until ``fill`` of the cells are full; corners kept free.

    Returns the occupancy and a corner-to-corner query.
    """
    rng = np.random.default_rng(seed)
    occ = np.zeros(shape, dtype=bool)
    dims = np.asarray(shape)
    while occ.mean() < fill:
        size = rng.integers(2, np.minimum(dims // 4, [11, 11, 9]) + 1)
        lo = rng.integers(0, dims - size + 1)
        occ[lo[0]:lo[0] + size[0], lo[1]:lo[1] + size[1], lo[2]:lo[2] + size[2]] = True
    occ[:3, :3, :3] = False
    occ[-3:, -3:, -3:] = False
    return occ, (0, 0, 0), tuple(int(s) - 1 for s in shape)


def build_cases(shared: Path, n_scenarios: int) -> list[Case]:
    occ, start, goal = random_boxes()
    cases = [Case("boxes64 strict", occ, "strict", [(start, goal)]),
             Case("boxes64 loose", occ, "loose", [(start, goal)])]
    mai = shared / "benchmarks" / "movingai3d"
    grid = load_map(mai / "Complex.3dmap")
    scen = load_scenarios(mai / "Complex.3dmap.3dscen")
    step = max(1, len(scen) // n_scenarios)
    picked = scen[::step][:n_scenarios]  # a fixed spread over the file, short to long
    queries = [(s.start, s.goal) for s in picked]
    for corner in ("strict", "loose"):
        cases.append(Case(f"Complex x{len(picked)} {corner}", grid.occupancy, corner, queries,
                          [s.optimal for s in picked] if corner == "strict" else None))
    return cases


# ============================================================ planners
@dataclass
class Answer:
    path: np.ndarray | None  # (n, 3) cells, None when no path was returned
    expanded: int | None = None
    search_s: float | None = None  # the peer's own search-only time, when it reports one


def path_length(path: np.ndarray) -> float:
    d = np.abs(np.diff(np.asarray(path, dtype=np.int64), axis=0))
    return float(np.sqrt((d * d).sum(axis=1)).sum())


class QueryTimeout(Exception):
    """A query ran past the per-query time cap and was stopped."""


class Planner:
    """A planner adapter: ``build`` once per map and rule, then ``query`` per start/goal."""

    name = ""
    package = ""
    #: per-query cap in seconds, set by ``main``
    time_limit = math.inf
    #: run each query in a forked child that is killed at ``time_limit`` (no built-in cap)
    fork_queries = False
    #: how the corner rules are expressed, per rule
    rules: dict[str, str] = {}

    def version(self) -> str:
        return metadata.version(self.package) if self.package else ""

    def available(self) -> str | None:
        """``None`` if usable, else why not."""
        try:
            self.import_()
        except Exception as exc:  # noqa: BLE001 - report any import failure
            return f"not importable: {type(exc).__name__}: {exc}"
        return None

    def import_(self):  # pragma: no cover - overridden
        pass

    def build(self, occ: np.ndarray, corner: str):
        raise NotImplementedError

    def query(self, built, start, goal) -> Answer:
        raise NotImplementedError

    def release(self, built) -> None:
        pass


class Ours(Planner):
    name = "antpath A*"
    package = "antpath"
    rules = {"strict": "corner='strict'", "loose": "corner='loose'"}

    def build(self, occ, corner):
        return VoxelGrid(occ), corner

    def query(self, built, start, goal):
        grid, corner = built
        # Problem() is part of every query: it pads and flattens the map (antpath's "map build").
        problem = Problem(grid, start, goal, cost=COST, corner=corner)
        r = AStar().solve(problem)
        return Answer(r.path if r.status == "solved" else None, r.stats["expanded"],
                      r.elapsed_s)


class PathPlanning(Planner):
    """``pathplanning``: C++ A* (Euclidean heuristic) over a native CSR graph.

    Loose: its own ``Grid3DSearchSpace`` (26 motions, any free neighbour), turned into a
    native graph once per map.  Strict: the space has no corner rule, so this script builds
    the CSR of strict-legal moves with numpy and hands it to ``NativeGraph.from_csr``, with
    the same Euclidean heuristic supplied per query through the package's
    ``native_heuristic_values`` hook.
    """

    name = "pathplanning"
    package = "pathplanning"
    rules = {"strict": "own CSR of strict-legal moves -> NativeGraph.from_csr (our numpy build)",
             "loose": "Grid3DSearchSpace, 26 motions (native from_grid build)"}

    def import_(self):
        from pathplanning import plan_discrete
        from pathplanning.core.contracts import DiscreteProblem
        from pathplanning.native import NativeGraph
        from pathplanning.spaces.grid3d import Grid3DSearchSpace
        return plan_discrete, DiscreteProblem, NativeGraph, Grid3DSearchSpace

    def build(self, occ, corner):
        _, _, native_graph, space_cls = self.import_()
        if corner == "loose":
            space = space_cls(*occ.shape, obstacles=map(tuple, np.argwhere(occ).tolist()))
            return space.to_native_graph(), None
        graph = native_graph.from_csr(*strict_csr(occ))
        return graph, _EuclidHook(graph, occ.shape)

    def query(self, built, start, goal):
        plan_discrete, problem_cls, _, _ = self.import_()
        graph, hook = built
        if hook is None:
            res = plan_discrete(problem_cls(graph=graph, start=tuple(start), goal=tuple(goal)),
                                planner="astar")
            path = None if res.path is None else res.path.astype(np.int64)
        else:
            nx, ny, _ = hook.shape
            sid = start[0] + nx * (start[1] + ny * start[2])
            gid = goal[0] + nx * (goal[1] + ny * goal[2])
            res = plan_discrete(problem_cls(graph=hook, start=sid, goal=gid,
                                            params={"max_materialized_nodes": hook.n}),
                                planner="astar")
            path = None
            if res.path is not None:
                ids = res.path.astype(np.int64).ravel()
                path = np.stack([ids % nx, (ids // nx) % ny, ids // (nx * ny)], axis=1)
        return Answer(path if res.success else None, int(res.stats["expanded"]),
                      res.stats.get("native_search_s"))

    def release(self, built):
        built[0].close()


class _EuclidHook:
    """Graph object for pathplanning: hands over a prebuilt native graph plus heuristics."""

    def __init__(self, graph, shape):
        self.graph = graph
        self.shape = shape
        self.x_range, self.y_range, self.z_range = shape
        self.n = int(np.prod(shape))

    def to_native_graph(self):
        return self.graph

    def native_heuristic_values(self, goal):
        nx, ny, nz = self.shape
        g = np.array([goal % nx, (goal // nx) % ny, goal // (nx * ny)], dtype=np.float64)
        x = (np.arange(nx) - g[0]) ** 2
        y = (np.arange(ny) - g[1]) ** 2
        z = (np.arange(nz) - g[2]) ** 2
        return np.sqrt(x[None, None, :] + y[None, :, None] + z[:, None, None]).ravel()


def strict_csr(occ: np.ndarray, chunk: int = 1 << 20):
    """CSR (indptr, indices, weights) of the strict-rule 26-connected graph.

    Node id ``x + X*(y + Y*z)`` (pathplanning's grid order); rows in id order, moves in
    ``antpath.problem.MOVES`` order.  Built in chunks of nodes to bound peak memory.
    """
    nx, ny, nz = occ.shape
    pad = np.pad(occ, 1, constant_values=True)
    pflat = pad.ravel(order="F")
    px, py = nx + 2, ny + 2
    pstride = np.array([1, px, px * py])
    n = nx * ny * nz
    # box cells (other than the source) of each move, as padded flat offsets
    boxes = []
    for d in MOVES:
        axes = [(0, int(v)) if v else (0,) for v in d]
        cells = [(a, b, c) for a in axes[0] for b in axes[1] for c in axes[2]
                 if (a, b, c) != (0, 0, 0)]
        boxes.append(np.asarray(cells) @ pstride)
    target_off = MOVES @ np.array([1, nx, nx * ny])
    counts = np.zeros(n, dtype=np.uint64)
    idx_parts, w_parts = [], []
    for lo in range(0, n, chunk):
        ids = np.arange(lo, min(n, lo + chunk), dtype=np.int64)
        x, y, z = ids % nx, (ids // nx) % ny, ids // (nx * ny)
        p = (x + 1) + px * ((y + 1) + py * (z + 1))
        src_free = ~pflat[p]
        legal = np.empty((ids.size, 26), dtype=bool)
        for d, box in enumerate(boxes):
            ok = src_free.copy()
            for off in box:
                ok &= ~pflat[p + off]
            legal[:, d] = ok
        counts[lo:lo + ids.size] = legal.sum(axis=1)
        tgt = ids[:, None] + target_off[None, :]
        idx_parts.append(tgt[legal].astype(np.uint64))
        w_parts.append(np.broadcast_to(SQRT_LEN, legal.shape)[legal])
    indptr = np.zeros(n + 1, dtype=np.uint64)
    np.cumsum(counts, out=indptr[1:])
    return indptr, np.concatenate(idx_parts), np.concatenate(w_parts)


class PathFinding3D(Planner):
    """``pathfinding3d``: pure-Python A* (octile heuristic) over a 3D list of GridNodes.

    strict = ``DiagonalMovement.only_when_no_obstacle`` (every box cell free: 2/4/8 cells),
    loose = ``DiagonalMovement.always``.  ``grid.cleanup()`` before each query is the
    package's documented way to reuse a grid and counts as query time.
    """

    name = "pathfinding3d"
    package = "pathfinding3d"
    rules = {"strict": "DiagonalMovement.only_when_no_obstacle",
             "loose": "DiagonalMovement.always"}

    def import_(self):
        from pathfinding3d.core.diagonal_movement import DiagonalMovement
        from pathfinding3d.core.grid import Grid
        from pathfinding3d.finder.a_star import AStarFinder
        return DiagonalMovement, Grid, AStarFinder

    def build(self, occ, corner):
        dm, grid_cls, _ = self.import_()
        movement = dm.only_when_no_obstacle if corner == "strict" else dm.always
        return grid_cls(matrix=(~occ).astype(np.int8)), movement, [False]

    def query(self, built, start, goal):
        _, _, finder_cls = self.import_()
        grid, movement, used = built
        if used[0]:
            grid.cleanup()
        used[0] = True
        finder = finder_cls(diagonal_movement=movement, time_limit=self.time_limit)
        try:
            path, runs = finder.find_path(grid.node(*start), grid.node(*goal), grid)
        except Exception as exc:  # its ExecutionTimeException
            if "took longer" in str(exc):
                raise QueryTimeout from exc
            raise
        cells = np.array([(nd.x, nd.y, nd.z) for nd in path], dtype=np.int64) if path else None
        return Answer(cells, int(runs))


class MotionPlanning(Planner):
    """``python-motion-planning`` 2.x: Python A* (Euclidean heuristic) on its ``Grid``.

    strict = ``Grid(strict_collision=True)`` (its check covers every cell of the box of a
    diagonal step), loose = ``strict_collision=False``.  Its planner constructor computes
    the map's distance field (``update_esdf``), so that runs in every query.
    """

    name = "python-motion-planning"
    package = "python-motion-planning"
    fork_queries = True
    rules = {"strict": "Grid(strict_collision=True)", "loose": "Grid(strict_collision=False)"}

    def import_(self):
        from python_motion_planning.common import TYPES, Grid
        from python_motion_planning.path_planner import AStar as PmpAStar
        return TYPES, Grid, PmpAStar

    def available(self):
        why = super().available()
        if why is None and not self.version().startswith("2."):
            return f"version {self.version()} has no 3D A* (2.x needed)"
        return why

    def build(self, occ, corner):
        types, grid_cls, _ = self.import_()
        type_map = np.where(occ, types.OBSTACLE, types.FREE).astype(np.int8)
        return grid_cls(bounds=[[0, s] for s in occ.shape], resolution=1.0, type_map=type_map,
                        strict_collision=(corner == "strict"))

    def query(self, built, start, goal):
        _, _, astar = self.import_()
        path, info = astar(map_=built, start=tuple(start), goal=tuple(goal)).plan()
        cells = np.asarray(path, dtype=np.int64) if info["success"] else None
        return Answer(cells, len(info["expand"]))


PLANNERS = {"ours": Ours, "pathplanning": PathPlanning, "pathfinding3d": PathFinding3D,
            "pmp": MotionPlanning}


# ============================================================ measuring
@dataclass
class Run:
    planner: str
    case: str
    note: str = ""
    build_s: list[float] = field(default_factory=list)
    query_s: list[list[float]] = field(default_factory=list)  # [query][rep]
    costs: list[float | None] = field(default_factory=list)
    legal: list[bool | None] = field(default_factory=list)
    expanded: list[int | None] = field(default_factory=list)
    search_s: list[float | None] = field(default_factory=list)
    timeouts: int = 0

    @property
    def n_done(self) -> int:
        return len(self.costs)

    @property
    def reps(self) -> int:
        return len(self.build_s)

    def build_med(self) -> float:
        return statistics.median(self.build_s)

    def query_med(self, upto: int | None = None) -> float:
        qs = self.query_s[:upto] if upto is not None else self.query_s
        return sum(statistics.median(q) for q in qs)

    def total(self, upto: int | None = None) -> float:
        return self.build_med() + self.query_med(upto)


def timed_query(planner: Planner, built, start, goal) -> tuple[Answer, float]:
    """Run one query; return the answer and its wall time (raises QueryTimeout)."""
    if not planner.fork_queries or not math.isfinite(planner.time_limit):
        t0 = time.perf_counter()
        ans = planner.query(built, start, goal)
        return ans, time.perf_counter() - t0
    ctx = multiprocessing.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)

    def work():
        t0 = time.perf_counter()
        a = planner.query(built, start, goal)
        child.send((a, time.perf_counter() - t0))

    proc = ctx.Process(target=work, daemon=True)
    proc.start()
    try:
        if not parent.poll(planner.time_limit + 5.0):  # the child's own timing decides
            raise QueryTimeout
        ans, dt = parent.recv()
        if dt > planner.time_limit:
            raise QueryTimeout
        return ans, dt
    finally:
        proc.kill()
        proc.join()
        parent.close()
        child.close()


def warm_up(planner: Planner) -> float:
    """One untimed query on a tiny map (imports, numba compile or cache load, ctypes)."""
    occ = np.zeros((4, 4, 3), dtype=bool)
    occ[1:3, 1:3, :2] = True
    t0 = time.perf_counter()
    for corner in ("strict", "loose"):
        built = planner.build(occ, corner)
        planner.query(built, (0, 0, 0), (3, 3, 2))
        planner.release(built)
    return time.perf_counter() - t0


def measure(planner: Planner, case: Case, reps: int, budget: float) -> Run:
    """Time ``reps`` repetitions of build + all queries; stop early past ``budget`` seconds.

    The first repetition always runs its build and first query; it skips the remaining
    queries once the budget is spent, and further repetitions run only within the budget.
    """
    run = Run(planner.name, case.name)
    t_start = time.perf_counter()
    for rep in range(reps):
        if rep and time.perf_counter() - t_start > budget:
            break
        gc.collect()
        t0 = time.perf_counter()
        built = planner.build(case.occupancy, case.corner)
        run.build_s.append(time.perf_counter() - t0)
        for i, (start, goal) in enumerate(case.queries):
            if rep == 0 and i and time.perf_counter() - t_start > budget:
                break
            if rep and i >= run.n_done:
                break
            try:
                ans, dt = timed_query(planner, built, start, goal)
            except QueryTimeout:
                if rep == 0:
                    run.query_s.append([planner.time_limit])
                    run.expanded.append(None)
                    run.search_s.append(None)
                    run.costs.append(None)
                    run.legal.append(None)
                    run.timeouts += 1
                else:
                    run.query_s[i].append(planner.time_limit)
                continue
            if rep == 0:
                run.query_s.append([dt])
                run.expanded.append(ans.expanded)
                run.search_s.append(ans.search_s)
                if ans.path is None:
                    run.costs.append(None)
                    run.legal.append(None)
                else:
                    run.costs.append(path_length(ans.path))
                    problem = Problem(VoxelGrid(case.occupancy), start, goal, cost=COST,
                                      corner=case.corner)
                    try:
                        validate_path(problem, ans.path)
                        run.legal.append(True)
                    except PathInvalid:
                        run.legal.append(False)
            else:
                run.query_s[i].append(dt)
        planner.release(built)
        del built
    notes = []
    if run.timeouts:
        cap = f"{planner.time_limit:.0f} s"
        notes.append(f"{run.timeouts} quer{'ies' if run.timeouts > 1 else 'y'} stopped at "
                     f"the {cap} query cap (counted as {cap})")
    if run.n_done < len(case.queries):
        notes.append(f"case cap: {run.n_done}/{len(case.queries)} queries run")
    if run.reps < reps:
        notes.append(f"case cap: {run.reps} rep{'s' if run.reps > 1 else ''}")
    run.note = "; ".join(notes)
    return run


# ============================================================ reporting
def first_call_times() -> dict:
    """antpath's first solve in a fresh process, with the on-disk numba cache and without."""
    code = textwrap.dedent("""
        import time; t0 = time.perf_counter()
        import numpy as np
        from antpath import AStar, Problem, VoxelGrid, CostModel
        t1 = time.perf_counter()
        AStar().solve(Problem(VoxelGrid(np.zeros((4, 4, 3), bool)), (0, 0, 0), (3, 3, 2),
                              cost=CostModel(climb_weight=0)))
        t2 = time.perf_counter()
        print(t1 - t0, t2 - t1)
    """)
    out = {}
    for label, cache in (("cached", None), ("cold", tempfile.mkdtemp(prefix="numba-bench-"))):
        env = dict(os.environ)
        if cache:
            env["NUMBA_CACHE_DIR"] = cache
        res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             env=env, check=True)
        imp, first = (float(v) for v in res.stdout.split())
        out[label] = {"import_s": imp, "first_solve_s": first}
    return out


def fmt_ms(s: float) -> str:
    ms = s * 1e3
    return f"{ms:.0f}" if ms >= 100 else f"{ms:.1f}" if ms >= 10 else f"{ms:.2f}"


def rows(runs: list[Run], cases: list[Case], skipped: dict[str, str]):
    """Table rows: one per (case, planner), ratios against ours on the same queries."""
    out = []
    for case in cases:
        mine = [r for r in runs if r.case == case.name]
        ref = next((r for r in mine if r.planner == Ours.name), None)
        for r in mine:
            k = r.n_done
            costs = [c for c in r.costs if c is not None]
            cost = sum(costs) if len(costs) == k else math.nan
            agree = "ref"
            if ref is not None and r is not ref:
                same = sum(1 for a, b in zip(r.costs, ref.costs, strict=False)
                           if a is not None and b is not None and abs(a - b) <= 1e-6 * max(1, b))
                agree = ("yes" if same == k else "no") if k == 1 else f"{same}/{k}"
            legal = sum(1 for v in r.legal if v)
            legal_s = ("yes" if legal == k else "no") if k == 1 else f"{legal}/{k}"
            if not costs:  # every query stopped at the cap: nothing to compare
                agree = legal_s = "-"
            ratio_t = r.total() / ref.total(k) if ref else math.nan
            ratio_q = r.query_med() / ref.query_med(k) if ref else math.nan
            exp = [e for e in r.expanded if e is not None]
            srch = [v for v in r.search_s if v is not None]
            lower = ">" if r.timeouts else ""
            out.append({
                "planner": r.planner, "case": case.name, "reps": r.reps,
                "queries": f"{k}/{len(case.queries)}", "build_ms": fmt_ms(r.build_med()),
                "query_ms": fmt_ms(r.query_med()), "total_ms": fmt_ms(r.total()),
                "cost": f"{cost:.6f}", "agrees": agree, "legal": legal_s,
                "expanded": str(sum(exp)) if len(exp) == k else "-",
                "search_ms": fmt_ms(sum(srch)) if len(srch) == k else "-",
                "ratio_total": f"{lower}{ratio_t:.2f}", "ratio_query": f"{lower}{ratio_q:.2f}",
                "note": r.note})
        for name, why in skipped.items():
            out.append({"planner": name, "case": case.name, "reps": 0, "queries": "-",
                        "build_ms": "-", "query_ms": "-", "total_ms": "-", "cost": "-",
                        "agrees": "-", "legal": "-", "expanded": "-", "search_ms": "-",
                        "ratio_total": "-",
                        "ratio_query": "-", "note": why})
    return out


COLUMNS = [("planner", "planner"), ("case", "case"), ("reps", "reps"), ("queries", "queries"),
           ("build_ms", "build ms"), ("query_ms", "queries ms"), ("total_ms", "total ms"),
           ("cost", "path cost"), ("agrees", "= ours"), ("legal", "legal"),
           ("expanded", "expanded"), ("search_ms", "search-only ms"),
           ("ratio_total", "total/ours"),
           ("ratio_query", "queries/ours"), ("note", "note")]


def print_table(table: list[dict], markdown: bool) -> None:
    heads = [h for _, h in COLUMNS]
    body = [[str(row[k]) for k, _ in COLUMNS] for row in table]
    if markdown:
        print("| " + " | ".join(heads) + " |")
        print("|" + "|".join("---" for _ in heads) + "|")
        for b in body:
            print("| " + " | ".join(b) + " |")
        return
    widths = [max(len(h), *(len(b[i]) for b in body)) for i, h in enumerate(heads)]
    print("  ".join(h.ljust(w) for h, w in zip(heads, widths, strict=True)))
    for b in body:
        print("  ".join(v.ljust(w) for v, w in zip(b, widths, strict=True)))


# ============================================================ main
def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--shared", type=Path, default=DEFAULT_SHARED,
                    help="the shared/ folder holding benchmarks/movingai3d (default: %(default)s)")
    ap.add_argument("--quick", action="store_true",
                    help="smoke run: 3 reps, 4 scenarios, 10 s cap per planner and case")
    ap.add_argument("--reps", type=int, default=None, help="repetitions (default 7; quick 3)")
    ap.add_argument("--scenarios", type=int, default=None,
                    help="Moving AI Complex scenarios (default 20; quick 4)")
    ap.add_argument("--budget", type=float, default=None,
                    help="seconds per planner and case before it is capped (default 150; quick 10)")
    ap.add_argument("--query-cap", type=float, default=None,
                    help="seconds after which one peer query is stopped (default 60; quick 10)")
    ap.add_argument("--planners", default=",".join(PLANNERS),
                    help="comma-separated subset of: %(default)s")
    ap.add_argument("--cases", default="", help="only cases whose name contains this text")
    ap.add_argument("--markdown", action="store_true", help="print the table as Markdown")
    ap.add_argument("--json", type=Path, help="also write raw timings to this file")
    ap.add_argument("--render", type=Path, metavar="JSON",
                    help="only print the table saved by an earlier --json run, then exit")
    args = ap.parse_args(argv)
    if args.render:
        print_table(json.loads(args.render.read_text())["table"], args.markdown)
        return 0
    reps = args.reps or (3 if args.quick else 7)
    n_scen = args.scenarios or (4 if args.quick else 20)
    budget = args.budget or (10.0 if args.quick else 150.0)
    query_cap = args.query_cap or (10.0 if args.quick else 60.0)
    if not (args.shared / "benchmarks" / "movingai3d" / "Complex.3dmap").is_file():
        print(f"error: no benchmarks/movingai3d/Complex.3dmap under {args.shared}; "
              "pass --shared DIR", file=sys.stderr)
        return 2

    info = machine(("numpy", "numba", "scipy", "pathplanning", "pathfinding3d",
                    "python-motion-planning"))
    print(f"# machine: {info['cpu']}, {info['cores']} cores, {info['memory']}, "
          f"Python {info['python']}; antpath at {info['antpath_commit']}")
    print("# versions: " + ", ".join(f"{k} {v}" for k, v in info["versions"].items()))
    print(f"# reps {reps}, scenarios {n_scen}, cap {budget:.0f} s per planner and case, "
          f"{query_cap:.0f} s per peer query; "
          f"load at start {load()}")
    first = first_call_times()
    print("# antpath first solve in a fresh process: "
          f"{first['cached']['first_solve_s'] * 1e3:.0f} ms with the numba disk cache, "
          f"{first['cold']['first_solve_s']:.1f} s compiling from scratch "
          f"(import {first['cached']['import_s'] * 1e3:.0f} ms)")

    cases = build_cases(args.shared, n_scen)
    if args.cases:
        cases = [c for c in cases if args.cases in c.name]
    planners, skipped = [], {}
    for key in args.planners.split(","):
        p = PLANNERS[key.strip()]()
        if not isinstance(p, Ours):
            p.time_limit = query_cap
        why = p.available()
        if why:
            skipped[p.name] = why
            print(f"# {p.name}: skipped, {why}")
            continue
        print(f"# {p.name} {p.version()}: warm-up {warm_up(p) * 1e3:.0f} ms; "
              + "; ".join(f"{k}: {v}" for k, v in p.rules.items()))
        planners.append(p)

    runs = []
    for case in cases:
        for p in planners:
            try:
                run = measure(p, case, reps, budget)
            except Exception as exc:  # noqa: BLE001 - a failing peer is a result
                run = Run(p.name, case.name, note=f"failed: {type(exc).__name__}: {exc}")
                print(f"# {p.name} on {case.name}: {run.note}", file=sys.stderr)
                continue
            runs.append(run)
            print(f"#   {case.name:22s} {p.name:24s} total {fmt_ms(run.total())} ms "
                  f"({run.reps} reps, {run.n_done} queries) load {load()}", flush=True)
        if case.listed_optima is not None:
            ours = next((r for r in runs if r.case == case.name and r.planner == Ours.name),
                        None)
            if ours is not None:
                ok = sum(1 for c, o in zip(ours.costs, case.listed_optima, strict=False)
                         if c is not None and abs(c - o) < 1e-6)
                print(f"#   {case.name}: antpath A* matches Moving AI's listed optimum on "
                      f"{ok}/{ours.n_done} scenarios")
    print(f"# load at end {load()}")
    table = rows(runs, cases, skipped)
    print_table(table, args.markdown)
    if args.json:
        args.json.write_text(json.dumps({"machine": info, "first_call": first, "reps": reps,
                                         "budget_s": budget, "table": table,
                                         "runs": [r.__dict__ for r in runs]}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
