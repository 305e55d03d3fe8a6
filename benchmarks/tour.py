"""Inspection tours on Moving AI maps: the leg strategies side by side, against OR-Tools
routing (guided local search) and LKH-3 (elkai) on the same exact legs.

1. Moving AI Simple and Complex with 10, 30, 100 and 300 random free waypoints, and DA1
   with 30 when present (closed tours, k = 1, strict corners): each tour in its own process
   (``plan_tour``, so peak memory is the tour's, map included) with ``--legs auto``, the
   multi-target Dijkstra rows (the leg matrix before issue 20) up to 30 waypoints, and A*
   for every pair up to 100 (the full exact matrix).  The peers order the full exact
   matrix when one was computed, else the candidate matrix, whose bound legs they fly are
   searched and the peer run again -- the lazy evaluation our ordering gets.
2. Candidate legs against the full matrix on ``--quality`` instances of 30 waypoints per
   map: how often the tour costs the same.
3. With ``--tsplib``: every TSPLIB instance in ../shared/benchmarks/tsplib/ (``.tsp`` and
   ``.atsp``; ``--atsp-dir`` adds a folder of ``.atsp`` files), gap to the proven optimum of
   antpath's ordering colony, OR-Tools and LKH-3 (issue 12's table), and with ``--tmat``
   random asymmetric instances (arc weights closed under shortest paths, Cirasella et al.
   2001's ``tmat`` class) against LKH-3.

``--before SRC`` runs every antpath tour and ordering twice, in turns: first with the
antpath package in ``SRC`` (another checkout's ``src``, e.g. main's), then with this one, each
in its own process, on the same waypoints and matrices.

Peers: ``pip install -r benchmarks/requirements-tour-peers.txt`` (into the main venv: they
are only imported here; or ``pip install --target DIR`` and DIR on ``PYTHONPATH``).
Run: ``python benchmarks/tour.py [--quick]``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from _machine import load, machine
from antpath.cost import CostModel
from antpath.errors import InvalidProblemError
from antpath.io.maps import load_scene
from antpath.io.tsplib import read_tsplib
from antpath.space import Space
from antpath.tour import TOUR_PRESETS, plan_tour
from antpath.tour.legs import LegMatrix
from antpath.tour.order import sequence_cost

SHARED = Path(__file__).resolve().parents[2] / "shared" / "benchmarks"
TSPLIB = SHARED / "tsplib"
MOVINGAI = SHARED / "movingai3d"
#: TSPLIB's proven optima of its asymmetric instances (Reinelt's list), for ``.atsp`` files
ATSP_OPTIMA = {"br17": 39, "ftv33": 1286, "ftv35": 1473, "ftv38": 1530, "p43": 5620,
               "ftv44": 1613, "ftv47": 1776, "ry48p": 14422, "ft53": 6905, "ftv55": 1608,
               "ftv64": 1839, "ft70": 38673, "ftv70": 1950, "kro124p": 36230,
               "ftv170": 2755, "rbg323": 1326, "rbg358": 1163, "rbg403": 2465,
               "rbg443": 2720}
#: the antpath checkout each tour runs with: ``None`` this one, else a ``src`` folder
SOURCES: list = [None]


def optima() -> dict[str, int]:
    out = dict(ATSP_OPTIMA)
    for line in (TSPLIB / "optima.txt").read_text().splitlines():
        if ":" in line:
            k, v = line.split(":")
            out[k.strip()] = int(v)
    return out


def time_to(history_t, history_cost, target) -> float:
    hit = np.nonzero(np.asarray(history_cost) <= target)[0]
    return float(np.asarray(history_t)[hit[0]]) if len(hit) else math.nan


# ------------------------------------------------------------------ the peers
def ortools_tour(matrix: np.ndarray, limit_s: float, scale: float = 1.0):
    """OR-Tools routing, one vehicle from node 0: (tour, wall s, [(t, objective), ...])."""
    from ortools.constraint_solver import pywrapcp, routing_enums_pb2
    n = len(matrix)
    m = np.rint(np.asarray(matrix) * scale).astype(np.int64).tolist()
    manager = pywrapcp.RoutingIndexManager(n, 1, 0)
    routing = pywrapcp.RoutingModel(manager)

    def cost(i, j):
        return m[manager.IndexToNode(i)][manager.IndexToNode(j)]

    routing.SetArcCostEvaluatorOfAllVehicles(routing.RegisterTransitCallback(cost))
    params = pywrapcp.DefaultRoutingSearchParameters()
    params.first_solution_strategy = routing_enums_pb2.FirstSolutionStrategy.PATH_CHEAPEST_ARC
    params.local_search_metaheuristic = \
        routing_enums_pb2.LocalSearchMetaheuristic.GUIDED_LOCAL_SEARCH
    params.time_limit.FromMilliseconds(int(limit_s * 1000))
    trace = []
    t0 = time.perf_counter()
    routing.AddAtSolutionCallback(
        lambda: trace.append((time.perf_counter() - t0, routing.CostVar().Max() / scale)))
    sol = routing.SolveWithParameters(params)
    wall = time.perf_counter() - t0
    i = routing.Start(0)
    tour = []
    while not routing.IsEnd(i):
        tour.append(manager.IndexToNode(i))
        i = sol.Value(routing.NextVar(i))
    return np.array(tour), wall, trace


def lkh_tour(matrix: np.ndarray, scale: float = 1.0):
    import elkai
    m = np.rint(np.asarray(matrix) * scale).astype(np.int64).tolist()
    t0 = time.perf_counter()
    tour = elkai.DistanceMatrix(m).solve_tsp(runs=1)
    return np.array(tour[:-1] if tour[0] == tour[-1] else tour), time.perf_counter() - t0


# ------------------------------------------------------------------ the runs
def source_name(src) -> str:
    return Path(__file__).resolve().parents[1].name if src is None else \
        Path(src).resolve().parent.name


def child_env(src) -> dict:
    """The environment of a child that imports antpath from ``src`` (``None``: as this
    process does), the rest of ``PYTHONPATH`` (the peers) kept."""
    env = dict(os.environ)
    if src is None:
        return env
    import antpath
    ours = Path(antpath.__file__).resolve().parents[1]
    rest = [q for q in env.get("PYTHONPATH", "").split(os.pathsep)
            if q and Path(q).resolve() != ours]
    env["PYTHONPATH"] = os.pathsep.join([str(Path(src).resolve()), *rest])
    return env


def read_instance(path: str):
    """A TSPLIB file or a saved ``matrix`` (.npz): (name, matrix, integer lengths?)."""
    if path.endswith(".npz"):
        return Path(path).stem, np.load(path)["matrix"]
    inst = read_tsplib(path)
    return inst.name, inst.matrix


def order_child(path: str, seeds: str, cap: float) -> None:
    """The ordering colony on one instance in this process (``--order-child``): prints a
    JSON list, one entry per seed."""
    _, matrix = read_instance(path)
    colony = TOUR_PRESETS["mmas"].with_stop(time_limit=cap)
    out = []
    for s in (int(v) for v in seeds.split(",")):
        r = colony.solve(matrix, seed=s)
        out.append({"length": sequence_cost(matrix, r.sequence, True), "s": r.elapsed_s,
                    "t": [float(v) for v in r.history["time_s"]],
                    "c": [float(v) for v in r.history["best_cost"]]})
    print(json.dumps(out))


def run_order_child(path, seeds, cap, src) -> list[dict]:
    p = subprocess.run([sys.executable, __file__, "--order-child", str(path),
                        ",".join(str(v) for v in seeds), str(cap)],
                       capture_output=True, text=True, env=child_env(src))
    if p.returncode != 0:
        raise RuntimeError(f"order child {path} ({source_name(src)}): {p.stderr.strip()}")
    return json.loads(p.stdout.strip().splitlines()[-1])


def tmat_instances(tmp, sizes, seed=2001) -> list[Path]:
    """Random asymmetric instances: integer arc weights 1..1000 closed under shortest
    paths (the ``tmat`` class of Cirasella, Johnson, McGeoch and Zhang 2001), saved."""
    out = []
    for n in sizes:
        d = np.random.default_rng(seed + n).integers(1, 1001, (n, n)).astype(np.int64)
        np.fill_diagonal(d, 0)
        for k in range(n):
            d = np.minimum(d, d[:, k:k + 1] + d[k:k + 1, :])
        path = Path(tmp) / f"tmat{n}.npz"
        np.savez(path, matrix=d)
        out.append(path)
    return out


def tsplib_table(paths, seeds, ortools_limit, cap):
    """Per instance and antpath checkout (in turns): the colony's gap to the proven
    optimum (or, without one, to LKH-3's tour), OR-Tools' and LKH-3's."""
    opt = optima()
    rows = []
    for f in sorted(paths, key=lambda p: len(read_instance(str(p))[1])):
        name, matrix = read_instance(str(f))
        lk, lk_wall = lkh_tour(matrix)
        lk_len = sequence_cost(matrix, lk, True)
        ref, kind = (opt[name], "optimum") if name in opt else (lk_len, "LKH-3")
        ot_gap = ot_wall = ot_t1 = math.nan
        if ortools_limit > 0:
            ot, ot_wall, trace = ortools_tour(matrix, ortools_limit)
            ot_gap = 100 * (sequence_cost(matrix, ot, True) - ref) / ref
            ot_t1 = next((t for t, c in trace if c <= 1.01 * ref), math.nan)
        for src in SOURCES:
            ours = [(100 * (r["length"] - ref) / ref, r["s"], time_to(r["t"], r["c"], 1.01 * ref))
                    for r in run_order_child(f, seeds, cap, src)]
            g = np.array(ours)
            rows.append((name, len(matrix), ref, kind, source_name(src), g[:, 0].mean(),
                         g[:, 0].max(), g[:, 1].mean(), np.nanmax(g[:, 2]), ot_gap, ot_wall,
                         ot_t1, 100 * (lk_len - ref) / ref, lk_wall))
            print(f"  {name} ({source_name(src)}): ours {g[:, 0].mean():.2f} % "
                  f"({g[:, 1].mean():.1f} s), OR-Tools {ot_gap:.2f} %, LKH "
                  f"{rows[-1][12]:.2f} %; load {load()}", file=sys.stderr, flush=True)
    return rows


def tsplib_report(paths, seeds, ortools_limit, cap) -> None:
    rows = tsplib_table(paths, range(seeds), ortools_limit, cap)
    print(f"\nTSPLIB and tmat ({seeds} seeds for antpath, each checkout in its own process, "
          f"in turns; OR-Tools GLS {ortools_limit:g} s; LKH-3 runs=1)\n")
    print("| instance | n | reference | antpath | gap mean | max | time | time-to-1 % "
          "(worst) | OR-Tools gap | time | time-to-1 % | LKH-3 gap | time |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    def secs(v):
        return f"{v:.2f} s" if math.isfinite(v) else "not reached"

    for r in rows:
        print(f"| {r[0]} | {r[1]} | {r[2]:g} ({r[3]}) | {r[4]} | {r[5]:.2f} % | {r[6]:.2f} % "
              f"| {r[7]:.1f} s | {secs(r[8])} | {r[9]:.2f} % | {r[10]:.1f} s | {secs(r[11])} "
              f"| {r[12]:.2f} % | {r[13]:.2f} s |")


# ------------------------------------------------------------------ tours on maps
def random_cells(grid, n, draw):
    """``n`` distinct free cells drawn with seed ``draw``: the cells
    ``np.argwhere(~occupancy)[rng.choice(free, n, replace=False)]`` picks, found plane by
    plane -- the list of every free cell is 1.5 GB on DA1 (62 M cells), which was that
    row's peak memory, not the tour's."""
    occ = grid.occupancy
    per_plane = occ.shape[1] * occ.shape[2] - occ.reshape(occ.shape[0], -1).sum(axis=1)
    ends = np.cumsum(per_plane)
    picks = np.random.default_rng(draw).choice(int(ends[-1]), n, replace=False)
    out = np.empty((n, 3), np.int64)
    for i, k in enumerate(picks):
        x = int(np.searchsorted(ends, k, side="right"))
        before = int(ends[x - 1]) if x else 0
        y, z = np.argwhere(~occ[x])[k - before]
        out[i] = x, y, z
    return out


def child(map_path, n, strategy, draw, out) -> None:
    """One tour in this process (``--child``): prints a JSON line, saves the matrix."""
    t0 = time.perf_counter()
    grid = load_scene(str(map_path)).grid
    load_s = time.perf_counter() - t0
    cells = random_cells(grid, n, draw)
    t0 = time.perf_counter()
    try:
        t = plan_tour(grid, cells, cost=CostModel(climb_weight=1.0), legs=strategy, seed=0)
    except InvalidProblemError as exc:  # a random cell walled in: the parent draws again
        print(exc, file=sys.stderr)
        sys.exit(3)
    total = time.perf_counter() - t0
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20
    np.savez(out, costs=t.leg_costs, exact=t.leg_exact, order=np.array(t.order),
             cells=cells)
    f = t.flight
    legs = f.stats["legs"]
    print(json.dumps({"legs_s": f.stats["legs_s"], "order_s": f.stats["order_s"],
                      "total_s": total, "load_s": load_s, "rss_gib": rss, "cost": f.cost,
                      "method": f.params["method"], "strategy": legs["strategy"],
                      "searches": legs["searches"], "lazy_rounds": legs["lazy_rounds"],
                      "bound_legs": legs["lower_bound_legs"], "expanded": f.stats["expanded"],
                      "workers": legs["workers"]}))


def run_child(map_path, n, strategy, draw, tmp, redraw=False, src=None) -> dict:
    """One tour in a fresh process (so its peak memory is its own) with the antpath of
    ``src`` (:func:`child_env`); with ``redraw``, the waypoints are drawn again until none
    is walled in."""
    out = Path(tmp) / f"{map_path.stem}-{n}-{strategy}-{source_name(src)}.npz"
    for d in range(draw, draw + (20 if redraw else 1)):
        p = subprocess.run([sys.executable, __file__, "--child", str(map_path), str(n),
                            strategy, str(d), str(out)], capture_output=True, text=True,
                           env=child_env(src))
        if p.returncode == 3 and redraw:
            print(f"  redraw ({p.stderr.strip()})", file=sys.stderr)
            continue
        if p.returncode != 0:
            raise RuntimeError(f"child {map_path.stem} {n} {strategy}: {p.stderr.strip()}")
        r = json.loads(p.stdout.strip().splitlines()[-1])
        r["npz"], r["draw"] = out, d
        return r
    raise RuntimeError("no draw without walled-in cells")


def lazy_peer(solve, legs: LegMatrix):
    """A peer's tour on ``legs`` with the lazy evaluation our candidate legs get: solve,
    search the bound legs it flies, solve again until it flies exact legs only.
    Returns (tour, cost, wall s, rounds)."""
    wall, rounds = 0.0, 0
    while True:
        t0 = time.perf_counter()
        tour = solve(legs.costs)
        wall += time.perf_counter() - t0
        rounds += 1
        seq = [int(v) for v in tour]
        if not legs.make_exact(list(zip(seq, seq[1:] + seq[:1], strict=True))):
            return tour, sequence_cost(legs.costs, tour, True), wall, rounds


def auto_label(src) -> str:
    return "auto" if len(SOURCES) == 1 else f"auto ({source_name(src)})"


def maps_table(maps, counts, seed, ortools_limit, tmp, dijkstra_max, astar_max):
    rows = []
    for map_path, ns, others in maps:
        grid = load_scene(str(map_path)).grid
        for n in ns:
            runs, draw = {}, None
            for src in SOURCES:  # every checkout in turn, on the first one's draw
                runs[auto_label(src)] = r = run_child(
                    map_path, n, "auto", seed + n if draw is None else draw, tmp,
                    redraw=draw is None, src=src)
                draw = r["draw"]
            auto = runs[auto_label(None)]
            cells = random_cells(grid, n, draw)
            if others and n <= dijkstra_max:
                runs["dijkstra"] = run_child(map_path, n, "dijkstra", draw, tmp)
            if others and n <= astar_max and auto["strategy"] != "astar":
                runs["astar"] = run_child(map_path, n, "astar", draw, tmp)
            full = next((np.load(r["npz"]) for r in runs.values() if r["bound_legs"] == 0),
                        None)
            start = full if full is not None else np.load(auto["npz"])
            legs = LegMatrix(Space(grid, cost=CostModel(climb_weight=1.0)), cells,
                             [f"waypoint {i}" for i in range(n)], workers=2,
                             strategy="candidates", requested="candidates")
            legs.costs, legs.exact = start["costs"].copy(), start["exact"].copy()
            ot, ot_cost, ot_wall, ot_rounds = lazy_peer(
                lambda d: ortools_tour(d, ortools_limit, scale=1000.0)[0], legs)
            lk, lk_cost, lk_wall, lk_rounds = lazy_peer(lambda d: lkh_tour(d, 1000.0)[0],
                                                        legs)
            best = min(ot_cost, lk_cost)
            for name, r in runs.items():
                rows.append((map_path.stem, n, name, r, ot_cost, ot_wall, ot_rounds, lk_cost,
                             lk_wall, lk_rounds, 100 * (r["cost"] - best) / best))
                print(f"  {map_path.stem} {n} {name}: legs {r['legs_s']:.1f} s, total "
                      f"{r['total_s']:.1f} s, {r['rss_gib']:.2f} GiB, cost {r['cost']:.2f} "
                      f"(OR-Tools {ot_cost:.2f}, LKH-3 {lk_cost:.2f}); load {load()}",
                      file=sys.stderr, flush=True)
    return rows


def quality_table(maps, n, instances, seed):
    """Candidate legs against the full matrix (A* for every pair) on the same instances:
    how often the tour costs the same, and the worst excess."""
    rows = []
    for map_path in maps:
        grid = load_scene(str(map_path)).grid
        diffs, speed = [], []
        draw = seed
        while len(diffs) < instances:
            draw += 1
            cells = random_cells(grid, n, draw)
            try:
                full = plan_tour(grid, cells, legs="astar", seed=0)
            except InvalidProblemError:  # a random cell walled in
                continue
            cand = plan_tour(grid, cells, legs="candidates", seed=0)
            diffs.append(100 * (cand.cost - full.cost) / full.cost)
            speed.append((full.stats["legs_s"], cand.stats["legs_s"]))
        d = np.array(diffs)
        equal = int(np.sum(np.abs(d) <= 1e-7))
        rows.append((map_path.stem, n, instances, equal, int(np.sum(d < -1e-7)),
                     float(d.max()), float(np.mean([a for a, _ in speed])),
                     float(np.mean([b for _, b in speed]))))
        print(f"  quality {map_path.stem}: {equal}/{instances} equal, worst {d.max():+.3f} %; "
              f"load {load()}", file=sys.stderr, flush=True)
    return rows


def order_tables(a) -> None:
    """The ordering on its own: TSPLIB (``--tsplib``), ``--atsp-dir`` and ``--tmat``."""
    with tempfile.TemporaryDirectory() as tmp:
        paths = []
        if a.tsplib:
            paths = sorted(TSPLIB.glob("*.tsp")) + sorted(TSPLIB.glob("*.atsp"))
        if a.atsp_dir:
            paths += sorted(a.atsp_dir.glob("*.atsp"))
        paths += tmat_instances(tmp, [int(v) for v in a.tmat.split(",") if v])
        if paths:
            tsplib_report(paths, a.seeds, a.ortools_limit, a.cap)


def parse_args():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--child", nargs=5, help=argparse.SUPPRESS)
    ap.add_argument("--order-child", nargs=3, help=argparse.SUPPRESS)
    ap.add_argument("--before", help="also run every tour and ordering with the antpath "
                    "package in this src folder, in turns with this one")
    ap.add_argument("--atsp-dir", type=Path, help="a folder of TSPLIB .atsp files to add")
    ap.add_argument("--tmat", default="", help="sizes of random tmat instances, e.g. 100,300")
    ap.add_argument("--auto-only", action="store_true",
                    help="on maps, only --legs auto (no Dijkstra or A* rows)")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--ortools-limit", type=float, default=10.0)
    ap.add_argument("--cap", type=float, default=30.0, help="our time cap per run (s)")
    ap.add_argument("--counts", default="10,30,100,300")
    ap.add_argument("--maps", default="Simple,Complex")
    ap.add_argument("--tsplib", action="store_true", help="also the TSPLIB table")
    ap.add_argument("--no-da1", action="store_true", help="leave DA1 out")
    ap.add_argument("--quality", type=int, default=20,
                    help="instances per map for candidates vs the full matrix (0: none)")
    ap.add_argument("--quick", action="store_true",
                    help="2 s peers, 10 and 30 waypoints, 4 quality instances")
    return ap.parse_args()


def main() -> None:
    a = parse_args()
    if a.child:
        m, n, strategy, draw, out = a.child
        child(Path(m), int(n), strategy, int(draw), out)
        return
    if a.order_child:
        order_child(a.order_child[0], a.order_child[1], float(a.order_child[2]))
        return
    if a.before:
        SOURCES.insert(0, a.before)
    if a.quick:
        a.seeds, a.ortools_limit, a.counts, a.quality = 1, 2.0, "10,30", 4
    info = machine(["numpy", "numba", "ortools", "elkai"])
    print(f"machine: {info['cpu']}, {info['cores']} cores, {info['memory']}, Python "
          f"{info['python']}; {', '.join(f'{k} {v}' for k, v in info['versions'].items())}; "
          f"antpath {info['antpath_commit']}; threads {os.cpu_count()}")
    print(f"load before: {load()}; antpath checkouts, in turns: "
          f"{', '.join(source_name(s) for s in SOURCES)}")
    order_tables(a)
    counts = [int(c) for c in a.counts.split(",") if c]
    maps = [(MOVINGAI / f"{m}.3dmap", counts, not a.auto_only)
            for m in a.maps.split(",") if m]
    if (MOVINGAI / "DA1.3dmap").is_file() and not a.no_da1:
        # 62 M cells: a Dijkstra row takes tens of seconds, so only the auto choice
        maps.append((MOVINGAI / "DA1.3dmap", [30], False))
    with tempfile.TemporaryDirectory() as tmp:
        rows = maps_table(maps, counts, 12, a.ortools_limit, tmp, dijkstra_max=30,
                          astar_max=100)
    print("\nMoving AI maps (closed tours, k = 1, strict corners, seeded random free "
          f"waypoints; each run in its own process; peers {a.ortools_limit:g} s OR-Tools "
          "GLS and LKH-3 runs=1 on the same exact legs, lazily made exact as ours when a "
          "full matrix was not computed)\n")
    print("| map | waypoints | legs | ran | legs time | order time | total | searches | "
          "lazy rounds | legs left as bounds | peak RSS | antpath cost | OR-Tools | LKH-3 | "
          "vs best peer |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for m, n, name, r, ot, _, otr, lk, _, lkr, gap in rows:
        print(f"| {m} | {n} | {name} | {r['strategy']} | {r['legs_s']:.2f} s | "
              f"{r['order_s']:.2f} s | {r['total_s']:.2f} s | {r['searches']:,} | "
              f"{r['lazy_rounds']} | {r['bound_legs']:,} | {r['rss_gib']:.2f} GiB | "
              f"{r['cost']:.2f} | {ot:.2f}{f' ({otr})' if otr > 1 else ''} | "
              f"{lk:.2f}{f' ({lkr})' if lkr > 1 else ''} | {gap:+.2f} % |")
    by = {(m, n, name): r for m, n, name, r, *_ in rows}
    for m in {r[0] for r in rows}:
        if (m, 10, "dijkstra") in by:
            old, new = by[(m, 10, "dijkstra")], by[(m, 10, auto_label(None))]
            print(f"\n{m}, 10 waypoints: legs by the multi-target Dijkstra rows "
                  f"{old['legs_s']:.2f} s, by auto ({new['strategy']}) {new['legs_s']:.2f} s: "
                  f"{old['legs_s'] / new['legs_s']:.1f}x")
    if a.quality:
        q = quality_table([MOVINGAI / f"{m}.3dmap" for m in a.maps.split(",")], 30,
                          a.quality, 7)
        print("\nCandidate legs against the full matrix (A* for every pair), same "
              "instances, same seed (30 waypoints)\n")
        print("| map | waypoints | instances | equal cost | candidates cheaper | worst excess "
              "| legs full (mean) | legs candidates (mean) |")
        print("|---|---|---|---|---|---|---|---|")
        for m, n, k, eq, cheaper, worst, lf, lc in q:
            print(f"| {m} | {n} | {k} | {eq} | {cheaper} | {worst:+.3f} % | {lf:.2f} s | "
                  f"{lc:.2f} s |")
    print(f"\nload after: {load()}")


if __name__ == "__main__":
    main()
