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
3. With ``--tsplib``: every TSPLIB instance in ../shared/benchmarks/tsplib/, gap to the
   proven optimum of antpath's ordering colony, OR-Tools and LKH-3 (issue 12's table).

Peers: ``pip install -r benchmarks/requirements-tour-peers.txt`` (into the main venv: they
are only imported here).  Run: ``python benchmarks/tour.py [--quick]``.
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
from antpath.io.tsplib import read_tsplib, tour_length
from antpath.space import Space
from antpath.tour import TOUR_PRESETS, plan_tour
from antpath.tour.legs import LegMatrix
from antpath.tour.order import sequence_cost

SHARED = Path(__file__).resolve().parents[2] / "shared" / "benchmarks"
TSPLIB = SHARED / "tsplib"
MOVINGAI = SHARED / "movingai3d"


def optima() -> dict[str, int]:
    out = {}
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
def tsplib_table(seeds, ortools_limit, cap):
    opt = optima()
    rows = []
    colony = TOUR_PRESETS["mmas"].with_stop(time_limit=cap)
    for f in sorted(TSPLIB.glob("*.tsp"), key=lambda p: read_tsplib(p).dimension):
        inst = read_tsplib(f)
        o = opt[inst.name]
        ours = []
        for s in seeds:
            r = colony.solve(inst.matrix, seed=s)
            length = tour_length(inst.matrix, r.tour)
            ours.append((100 * (length - o) / o, r.elapsed_s,
                         time_to(r.history["time_s"], r.history["best_cost"], 1.01 * o)))
        ot, ot_wall, trace = ortools_tour(inst.matrix, ortools_limit)
        ot_gap = 100 * (tour_length(inst.matrix, ot) - o) / o
        ot_t1 = next((t for t, c in trace if c <= 1.01 * o), math.nan)
        lk, lk_wall = lkh_tour(inst.matrix)
        lk_gap = 100 * (tour_length(inst.matrix, lk) - o) / o
        g = np.array(ours)
        rows.append((inst.name, inst.dimension, o, g[:, 0].mean(), g[:, 0].max(),
                     g[:, 1].mean(), np.nanmax(g[:, 2]), ot_gap, ot_wall, ot_t1, lk_gap,
                     lk_wall))
        print(f"  {inst.name}: ours {g[:, 0].mean():.2f} % ({g[:, 1].mean():.1f} s), "
              f"OR-Tools {ot_gap:.2f} %, LKH {lk_gap:.2f} %", file=sys.stderr, flush=True)
    return rows


def tsplib_report(seeds, ortools_limit, cap) -> None:
    rows = tsplib_table(range(seeds), ortools_limit, cap)
    print(f"\nTSPLIB ({seeds} seeds for antpath; OR-Tools GLS {ortools_limit:g} s; LKH-3 "
          f"runs=1)\n")
    print("| instance | n | optimum | antpath gap mean | max | time | time-to-1 % (worst) "
          "| OR-Tools gap | time | time-to-1 % | LKH-3 gap | time |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r[0]} | {r[1]} | {r[2]} | {r[3]:.2f} % | {r[4]:.2f} % | {r[5]:.1f} s | "
              f"{r[6]:.2f} s | {r[7]:.2f} % | {r[8]:.1f} s | {r[9]:.2f} s | {r[10]:.2f} % | "
              f"{r[11]:.2f} s |")
    small = [r for r in rows if r[1] <= 200]
    print(f"\nup to 200 cities: antpath worst gap {max(r[4] for r in small):.2f} %, mean "
          f"{np.mean([r[3] for r in small]):.3f} %, slowest run "
          f"{max(r[5] for r in small):.1f} s (mean)")


# ------------------------------------------------------------------ tours on maps
def random_cells(grid, n, draw):
    free = np.argwhere(~grid.occupancy)
    return free[np.random.default_rng(draw).choice(len(free), n, replace=False)]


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


def run_child(map_path, n, strategy, draw, tmp, redraw=False) -> dict:
    """One tour in a fresh process (so its peak memory is its own); with ``redraw``, the
    waypoints are drawn again until none is walled in."""
    out = Path(tmp) / f"{map_path.stem}-{n}-{strategy}.npz"
    for d in range(draw, draw + (20 if redraw else 1)):
        p = subprocess.run([sys.executable, __file__, "--child", str(map_path), str(n),
                            strategy, str(d), str(out)], capture_output=True, text=True)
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


def maps_table(maps, counts, seed, ortools_limit, tmp, dijkstra_max, astar_max):
    rows = []
    for map_path, ns, others in maps:
        grid = load_scene(str(map_path)).grid
        for n in ns:
            runs = {"auto": run_child(map_path, n, "auto", seed + n, tmp, redraw=True)}
            draw = runs["auto"]["draw"]
            cells = random_cells(grid, n, draw)
            if others and n <= dijkstra_max:
                runs["dijkstra"] = run_child(map_path, n, "dijkstra", draw, tmp)
            if others and n <= astar_max and runs["auto"]["strategy"] != "astar":
                runs["astar"] = run_child(map_path, n, "astar", draw, tmp)
            full = next((np.load(r["npz"]) for r in runs.values() if r["bound_legs"] == 0),
                        None)
            start = full if full is not None else np.load(runs["auto"]["npz"])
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--child", nargs=5, help=argparse.SUPPRESS)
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
    a = ap.parse_args()
    if a.child:
        m, n, strategy, draw, out = a.child
        child(Path(m), int(n), strategy, int(draw), out)
        return
    if a.quick:
        a.seeds, a.ortools_limit, a.counts, a.quality = 1, 2.0, "10,30", 4
    info = machine(["numpy", "numba", "ortools", "elkai"])
    print(f"machine: {info['cpu']}, {info['cores']} cores, {info['memory']}, Python "
          f"{info['python']}; {', '.join(f'{k} {v}' for k, v in info['versions'].items())}; "
          f"antpath {info['antpath_commit']}; threads {os.cpu_count()}")
    print(f"load before: {load()}")
    if a.tsplib:
        tsplib_report(a.seeds, a.ortools_limit, a.cap)
    counts = [int(c) for c in a.counts.split(",")]
    maps = [(MOVINGAI / f"{m}.3dmap", counts, True) for m in a.maps.split(",")]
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
            old, new = by[(m, 10, "dijkstra")], by[(m, 10, "auto")]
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
