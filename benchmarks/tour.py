"""Inspection tours against OR-Tools routing (guided local search) and LKH-3 (elkai).

1. Every TSPLIB instance in ../shared/benchmarks/tsplib/: gap to the proven optimum, wall
   time and time-to-1 % of antpath's ordering colony (``mmas`` preset, default stop, 30 s
   cap; several seeds), OR-Tools' routing solver (PATH_CHEAPEST_ARC then guided local
   search, ``--ortools-limit`` seconds) and LKH-3 through elkai (``runs=1``).
2. Moving AI Complex with 10, 30 and 100 random free waypoints (closed tours, k = 1, strict
   corners): the leg matrix once (antpath), then antpath's order against OR-Tools' on that
   same matrix, and the time split between legs and ordering.

Peers: ``pip install -r benchmarks/requirements-tour-peers.txt`` (into the main venv: they
are only imported here).  Run: ``python benchmarks/tour.py [--quick]``.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

from _machine import load, machine
from antpath.cost import CostModel
from antpath.io.maps import load_scene
from antpath.io.tsplib import read_tsplib, tour_length
from antpath.problem import Problem
from antpath.tour import TOUR_PRESETS, leg_matrix, solve_order
from antpath.tour.order import sequence_cost

SHARED = Path(__file__).resolve().parents[2] / "shared" / "benchmarks"
TSPLIB = SHARED / "tsplib"
COMPLEX = SHARED / "movingai3d" / "Complex.3dmap"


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


def complex_table(counts, seed, ortools_limit):
    scene = load_scene(str(COMPLEX))
    g = scene.grid
    free = np.argwhere(~g.occupancy)
    rng = np.random.default_rng(seed)
    rows = []
    for n in counts:
        wps = free[rng.choice(len(free), n, replace=False)]
        base = Problem(g, tuple(wps[0]), tuple(wps[0]), cost=CostModel(climb_weight=1.0))
        try:
            legs = leg_matrix(base, wps, [f"waypoint {i}" for i in range(n)])
        except Exception as exc:  # a random cell walled in: draw again
            print(f"  redraw ({exc})", file=sys.stderr)
            continue
        d = legs.costs
        o = solve_order(d, seed=seed, time_limit=30)
        ot, ot_wall, _ = ortools_tour(d, ortools_limit, scale=1000.0)
        ot_cost = sequence_cost(d, ot, True)
        rows.append((n, legs.elapsed_s, legs.expanded, o.method, o.cost, o.elapsed_s,
                     ot_cost, ot_wall, 100 * (o.cost - ot_cost) / ot_cost, legs.symmetric))
        print(f"  Complex {n}: legs {legs.elapsed_s:.1f} s, ours {o.cost:.2f} in "
              f"{o.elapsed_s:.2f} s, OR-Tools {ot_cost:.2f}", file=sys.stderr, flush=True)
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--ortools-limit", type=float, default=10.0)
    ap.add_argument("--cap", type=float, default=30.0, help="our time cap per run (s)")
    ap.add_argument("--counts", default="10,30,100")
    ap.add_argument("--quick", action="store_true", help="one seed, 2 s peers, 10 and 30")
    a = ap.parse_args()
    if a.quick:
        a.seeds, a.ortools_limit, a.counts = 1, 2.0, "10,30"
    info = machine(["numpy", "numba", "ortools", "elkai"])
    print(f"machine: {info['cpu']}, {info['cores']} cores, {info['memory']}, Python "
          f"{info['python']}; {', '.join(f'{k} {v}' for k, v in info['versions'].items())}; "
          f"antpath {info['antpath_commit']}; threads {os.cpu_count()}")
    print(f"load before: {load()}")
    rows = tsplib_table(range(a.seeds), a.ortools_limit, a.cap)
    print(f"\nTSPLIB ({a.seeds} seeds for antpath; OR-Tools GLS {a.ortools_limit:g} s; LKH-3 "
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
    crow = complex_table([int(c) for c in a.counts.split(",")], 12, a.ortools_limit)
    print("\nMoving AI Complex (closed tours, k = 1, strict corners; same leg matrix for "
          "both orderings)\n")
    print("| waypoints | legs (antpath) | expanded | order method | antpath cost | order "
          "time | OR-Tools cost | OR-Tools time | antpath vs OR-Tools |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in crow:
        print(f"| {r[0]} | {r[1]:.1f} s | {r[2]:,} | {r[3]} | {r[4]:.2f} | {r[5]:.2f} s | "
              f"{r[6]:.2f} | {r[7]:.1f} s | {r[8]:+.2f} % |")
    print(f"\nload after: {load()}")


if __name__ == "__main__":
    main()
