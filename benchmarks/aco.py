"""The ant colony side by side: the paper's cases, two peer colonies, Moving AI scenarios.

Three sections, each printing Markdown tables:

``lab``
    The paper's two cases on the ``lab`` scene (10x10x5, Table 1: m = 31, M = 50, k = 1)
    under both corner rules, for the presets ``paper`` (the modified algorithm) and, for
    contrast, ``ant_system`` and ``ant_colony_system``: time per run once compiled, success
    rate (exact optimum reached, 1e-9 relative, optimum from A*) over many seeds and the
    mean gap to the optimum.  The first solve in a fresh process (numba's on-disk cache
    loaded, nothing compiled) is reported apart.
``peers``
    The same ants x iterations (31 x 50) against two peer colonies, each on the map it can
    take:

    * ``python-motion-planning`` 1.1.1 ``ACO`` (2D grids only): 8-connected, a diagonal
      step is refused when either side cell is an obstacle -- that is our ``strict`` rule on
      a grid with nz = 1.  The map is the lab's ground floor (z = 0, 10x10) inside the
      obstacle border that its ``Grid`` always adds, with the xy projections of the two
      paper cases.  Same α, β, Q; its ρ is an evaporation rate (τ <- (1 - ρ) τ), so ρ_peer =
      1 - 0.3.  It is a plain Ant System (every ant that arrives deposits Q / nodes on the
      path, τ0 = 1, a dead-end ant is dropped, at most 84 steps on this map), so beside
      ``paper`` we also run ``ant_system`` configured the same way (``matched``).
    * ``aco-routing`` 1.2.1 (graph ACO over a networkx DiGraph): the graph is built from the
      lab scene's legal moves under the ``strict`` rule, each edge carrying our move cost
      W = L + k·h, so its path costs are ours.  Ants start at the start (no random spawn),
      α = 1, β = 5 (its η is 1 / edge cost: it has no notion of the goal's direction),
      ``evaporation_rate`` = 1 - 0.3, the step cap is our colony's.  Also run with the
      package's own defaults (α = 0.7, β = 0.3, evaporation 0.1).

    Every peer path is mapped back to our cells and checked with ``validate_path`` (moves,
    obstacles, corner rule, reported cost = our recomputed cost).  Speed ratio = the peer's
    median time / ours.  Peers are slow, so they run fewer repetitions (printed).
``movingai``
    50 scenarios each of Moving AI 3D ``Simple`` and ``Complex``, spread evenly over the
    scenario file (short to long), strict corners, k = 0 (the benchmark's listed optima)
    and k = 1 (optima from A*), presets ``paper``, ``paper_ls`` and ``guided``, one seed per
    scenario: runs with a valid path, median / 95th-percentile gap to the optimum, time per
    problem, what limits the colony (how late the best path was found, how many ants
    arrive), the slowest ``paper`` runs at k = 0 and the set-up of a run.

Run from the repository root; the peers live in their own venv::

    python3 -m venv .venv-aco
    .venv-aco/bin/pip install -r benchmarks/requirements-aco-peers.txt -e .
    .venv-aco/bin/python benchmarks/aco.py                # full run (a few minutes)
    .venv-aco/bin/python benchmarks/aco.py --quick        # smoke run (under a minute)
    .venv-aco/bin/python benchmarks/aco.py --section lab  # one section

Without the peers installed the ``peers`` section says so and the others still run.
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import random
import statistics
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np

import antpath as ap
from _aco_floor import weighing_floor
from _machine import load, machine
from antpath.colony import preset

DEFAULT_SHARED = Path(__file__).resolve().parents[2] / "shared"
SECTIONS = ("lab", "peers", "movingai")
LAB_PRESETS = ("paper", "ant_system", "ant_colony_system")
MAI_PRESETS = ("paper", "paper_ls", "guided")
ANTS, ITERATIONS = 31, 50          # Table 1: m, M
ALPHA, BETA, PERSISTENCE, Q = 1.0, 5.0, 0.3, 100.0  # Table 1: α, β, ρ, Q
SUCCESS_RTOL = 1e-9                # "exact optimum reached" on lab (A* optimum)
MAI_RTOL = 1e-7                    # Moving AI optima are listed to 8 decimals
WARMUP_SEED = 10**6                # a seed never used in a timed run


# ============================================================ small helpers
def pct(values, q: float) -> float:
    return float(np.percentile(np.asarray(values, float), q)) if len(values) else math.nan


def med(values) -> float:
    return float(statistics.median(values)) if len(values) else math.nan


def fmt_t(s: float) -> str:
    """Seconds as a short human string in µs, ms or s."""
    if not math.isfinite(s):
        return "-"
    if s >= 1.0:
        return f"{s:.2f} s"
    if s < 1e-3:
        return f"{s * 1e6:.1f} µs"
    ms = s * 1e3
    return f"{ms:.0f} ms" if ms >= 100 else f"{ms:.1f} ms" if ms >= 10 else f"{ms:.2f} ms"


def fmt_pct(x: float, digits: int = 2) -> str:
    if not math.isfinite(x):
        return "-"
    text = f"{100 * x:.{digits}f}"
    return f"{text.lstrip('-') if float(text) == 0 else text} %"  # no "-0.00 %"


def fmt_num(x: float, digits: int = 3) -> str:
    return "-" if x is None or not math.isfinite(x) else f"{x:.{digits}f}"


def table(header: list[str], rows: list[list[str]]) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(out)


def timed(fn, *args):
    """``(fn(*args), seconds)``, timed as :mod:`timeit` does: Python's garbage collector is
    off during the call (so no collection of earlier runs' garbage lands in it) and on
    between calls.  Earlier versions ran a full ``gc.collect()`` before every call, which
    also evicted the CPU caches and so timed every run from cold caches -- a cost no loop
    of runs pays."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        t = time.perf_counter()
        out = fn(*args)
        return out, time.perf_counter() - t
    finally:
        if enabled:
            gc.enable()


def timed_solve(planner, problem, seed):
    """One colony run, timed from outside (Result building included; see :func:`timed`)."""
    return timed(lambda: planner.solve(problem, seed=seed))


def check(problem, path, cost) -> tuple[bool, float, str]:
    """(valid, recomputed cost, reason) of a path under our rules."""
    try:
        w = ap.validate_path(problem, np.asarray(path, np.int64).reshape(-1, 3), cost)
        return True, float(w), ""
    except ap.PathInvalid as e:
        try:
            w = ap.validate_path(problem, np.asarray(path, np.int64).reshape(-1, 3))
        except ap.PathInvalid:
            w = math.nan
        return False, w, str(e)


def first_call() -> dict:
    """Import and the first two ``paper`` solves on lab in a fresh process (numba's on-disk
    cache loaded as a CLI call would; nothing is compiled when the cache is warm)."""
    code = textwrap.dedent("""
        import time; t0 = time.perf_counter()
        import numpy as np
        import antpath as ap
        from antpath import _kernels
        from antpath.colony import preset
        t1 = time.perf_counter()
        _kernels.evaporate(np.zeros((1, 26)), 0, 0.5)  # the smallest cached kernel
        t2 = time.perf_counter()
        s = ap.io.load_scene("lab")
        p = ap.Problem(s.grid, *s.pairs["case1"], cost=ap.CostModel(climb_weight=1.0))
        t3 = time.perf_counter(); preset("paper").solve(p, seed=0)
        t4 = time.perf_counter(); preset("paper").solve(p, seed=1)
        t5 = time.perf_counter()
        print(t1 - t0, t2 - t1, t4 - t3, t5 - t4)
    """)
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    imp, runtime, first, second = (float(v) for v in res.stdout.split())
    return {"import_s": imp, "numba_first_kernel_s": runtime, "first_solve_s": first,
            "second_solve_s": second}


def time_split(colony, problem, seeds: int, with_setup: bool = False) -> tuple:
    """Median time per run, the part of it inside the compiled run (``run_colony``) and the
    ant steps of a run (moves forward and back, counted by the kernel in its run state); with
    ``with_setup`` also the set-up, the time from calling ``solve`` to the first compiled
    iteration (rules, pheromone store, the ants' scratch space).

    Wraps the private ``antpath._kernels.run_colony`` and ``new_run_state`` for the
    measurement only.
    """
    from antpath import _kernels

    original, original_state = _kernels.run_colony, _kernels.new_run_state
    spent, made, first = [0.0], [], [None]

    def timed(*args):
        t = time.perf_counter()
        if first[0] is None:
            first[0] = t
        out = original(*args)
        spent[0] += time.perf_counter() - t
        return out

    def state():
        made.append(original_state())
        return made[-1]

    _kernels.run_colony, _kernels.new_run_state = timed, state
    try:
        totals, kernel, steps, setup = [], [], [], []
        for seed in range(seeds):
            spent[0], first[0] = 0.0, None
            start = time.perf_counter()
            _, dt = timed_solve(colony, problem, seed)
            totals.append(dt)
            kernel.append(spent[0])
            steps.append(int(made[-1].ints[_kernels.MOVES_MADE]))
            setup.append(first[0] - start)
    finally:
        _kernels.run_colony, _kernels.new_run_state = original, original_state
    if with_setup:
        return med(totals), med(kernel), med(steps), med(setup)
    return med(totals), med(kernel), med(steps)


# ============================================================ section 1: lab
def lab_problem(case: str, corner: str) -> ap.Problem:
    scene = ap.io.load_scene("lab")
    return ap.Problem(scene.grid, *scene.pairs[case], cost=ap.CostModel(climb_weight=1.0),
                      corner=corner)


def section_lab(seeds: int) -> dict:
    print(f"\n## Ant colony on lab (Table 1: m = {ANTS}, M = {ITERATIONS}), {seeds} seeds "
          f"per row\n\nload before: {load()}")
    fc = first_call()
    rows, raw = [], []
    for case in ("case1", "case2"):
        for corner in ("strict", "loose"):
            problem = lab_problem(case, corner)
            opt = ap.AStar().solve(problem).cost
            for name in LAB_PRESETS:
                colony = preset(name, ants=ANTS, iterations=ITERATIONS)
                colony.solve(problem, seed=WARMUP_SEED)
                times, costs, invalid, below = [], [], 0, 0
                for seed in range(seeds):
                    r, dt = timed_solve(colony, problem, seed)
                    times.append(dt)
                    ok, w, _ = check(problem, r.path, r.cost) if r.status == "solved" \
                        else (False, math.nan, r.status)
                    invalid += not ok
                    costs.append(w if ok else math.inf)
                    below += ok and w < opt * (1 - SUCCESS_RTOL)
                c = np.asarray(costs)
                success = float(np.mean(np.abs(c - opt) <= SUCCESS_RTOL * opt))
                gaps = c[np.isfinite(c)] / opt - 1
                rows.append([case, corner, name, fmt_num(opt), fmt_pct(success, 0),
                             fmt_pct(float(gaps.mean()) if gaps.size else math.nan),
                             fmt_pct(float(gaps.max()) if gaps.size else math.nan),
                             f"{invalid}", fmt_t(med(times)), fmt_t(pct(times, 95))])
                raw.append({"case": case, "corner": corner, "preset": name, "optimum": opt,
                            "costs": costs, "times_s": times, "invalid": invalid,
                            "below_optimum": int(below)})
                if below:
                    print(f"BUG: {name} {case} {corner}: {below} runs below the A* optimum")
    print()
    print(table(["case", "corner", "preset", "optimum W", "success", "mean gap", "max gap",
                 "invalid", "time/run (median)", "time/run (p95)"], rows))
    split = []
    floor = weighing_floor(lab_problem("case1", "strict"))
    for case in ("case1", "case2"):
        problem = lab_problem(case, "strict")
        colony = preset("paper", ants=ANTS, iterations=ITERATIONS)
        total, kernel, steps = time_split(colony, problem, min(seeds, 30))
        per_step = kernel / max(steps, 1)
        split.append([case, "strict", "paper", fmt_t(total), fmt_t(kernel),
                      fmt_pct(kernel / total, 0), f"{steps:.0f}", f"{per_step * 1e9:.0f} ns",
                      f"{floor * 1e9:.0f} ns", f"{per_step / floor:.1f}x",
                      fmt_t(total - kernel)])
    print("\nWhere a `paper` run's time goes (medians; an ant step is one move forward or "
          "back, counted by the kernel; the floor is weighing the 26 candidates of an open "
          "cell and drawing one, eqs. 4-5, in a compiled loop):\n")
    print(table(["case", "corner", "preset", "run", "compiled run", "share", "ant steps",
                 "per ant step", "floor (26 weighed)", "step / floor", "Python per run"],
                split))
    print(f"\nfirst call in a fresh process (numba cache on disk, nothing compiled): import "
          f"antpath {fmt_t(fc['import_s'])}; first cached kernel call (numba runtime start) "
          f"{fmt_t(fc['numba_first_kernel_s'])}; then first paper solve "
          f"{fmt_t(fc['first_solve_s'])} (loads the colony kernels), second "
          f"{fmt_t(fc['second_solve_s'])}\nload after: {load()}")
    return {"first_call": fc, "runs": raw}


# ============================================================ section 2: peers
def lab_floor_problem(case: str) -> ap.Problem:
    """The lab's ground floor as a 2D map (nz = 1), the xy projection of a paper case."""
    scene = ap.io.load_scene("lab")
    occ = scene.grid.occupancy[:, :, :1].copy()
    (sx, sy, _), (gx, gy, _) = scene.pairs[case]
    return ap.Problem(ap.VoxelGrid(occ, name="lab z=0"), (sx, sy, 0), (gx, gy, 0),
                      cost=ap.CostModel(climb_weight=0.0), corner="strict")


def pmp_run(problem: ap.Problem, seed: int):
    """python-motion-planning 1.1.1 ACO on a 2D problem; returns (path cells, its cost)."""
    import python_motion_planning as pmp

    occ = problem.grid.occupancy[:, :, 0]
    nx, ny = occ.shape
    env = pmp.Grid(nx + 2, ny + 2)  # it always walls in its border: shift our map by one
    walls = {(int(x) + 1, int(y) + 1) for x, y in np.argwhere(occ)}
    env.update(set(env.obstacles) | walls)
    s, g = problem.start, problem.goal
    planner = pmp.ACO((s[0] + 1, s[1] + 1), (g[0] + 1, g[1] + 1), env, n_ants=ANTS,
                      alpha=ALPHA, beta=BETA, rho=1 - PERSISTENCE, Q=Q, max_iter=ITERATIONS)
    random.seed(seed)  # it draws from the global random module
    cost, path, _ = planner.plan()
    if not path:  # it returns [], [], [] when no ant arrived
        return None, math.nan
    return np.asarray([(x - 1, y - 1, 0) for x, y in path], np.int64), float(cost)


def pmp_steps_cap(problem: ap.Problem) -> int:
    nx, ny = (s + 2 for s in problem.grid.shape[:2])
    return int(nx * ny / 2 + max(nx, ny))  # its own "heuristically set max steps"


def lab_graph(problem: ap.Problem):
    """networkx DiGraph of the problem's legal moves, nodes = flat cells, cost = our W."""
    import networkx as nx

    g = nx.DiGraph()
    blocked = problem.blocked
    for u in np.flatnonzero(blocked == 0):
        for d in range(26):
            v = u + problem.move_offsets[d]
            if blocked[v] or any(blocked[u + problem.check_offsets[d, i]]
                                 for i in range(problem.check_counts[d])):
                continue
            g.add_edge(int(u), int(v), cost=float(problem.move_costs[d]))
    return g


def aco_routing_run(problem: ap.Problem, graph, seed: int, max_steps: int, defaults: bool):
    from aco_routing import ACO

    kw = {} if defaults else {"alpha": ALPHA, "beta": BETA,
                              "evaporation_rate": 1 - PERSISTENCE}
    random.seed(seed)
    aco = ACO(graph, ant_max_steps=max_steps, num_iterations=ITERATIONS,
              ant_random_spawn=False, **kw)  # resets every edge's pheromone to 1
    try:
        path, cost = aco.find_shortest_path(problem.start_flat, problem.goal_flat,
                                            num_ants=ANTS)
    except Exception:  # its greedy solution ant raises when it gets stuck
        return None, math.nan
    return problem.from_flat(np.asarray(path, np.int64)), float(cost)


def peer_row(label, config, problem, opt, runs, times, reps, ref_time=None):
    """A table row from runs = [(valid, recomputed cost, reason)] and their times."""
    valid = [w for ok, w, _ in runs if ok]
    reached = float(np.mean([ok and abs(w - opt) <= SUCCESS_RTOL * opt for ok, w, _ in runs]))
    t = med(times)
    ratio = f"{ref_time / t:.0f}x" if ref_time else "1x"
    reasons = sorted({why.split(":")[0] for ok, _, why in runs if not ok and why})
    return [label, config, f"{reps}", f"{len(valid)}/{len(runs)}" +
            (f" ({'; '.join(reasons)[:60]})" if reasons else ""),
            fmt_num(float(np.mean(valid)) if valid else math.nan),
            fmt_num(float(np.max(valid)) if valid else math.nan),
            fmt_pct(reached, 0), fmt_t(t), fmt_t(t / (ANTS * ITERATIONS)), ratio]


def ours_runs(colony, problem, reps):
    colony.solve(problem, seed=WARMUP_SEED)
    runs, times = [], []
    for seed in range(reps):
        r, dt = timed_solve(colony, problem, seed)
        runs.append(check(problem, r.path, r.cost) if r.status == "solved"
                    else (False, math.nan, r.status))
        times.append(dt)
    return runs, times


def in_turns(problem, peers, ours, ours_reps):
    """Time the peers' runs and ours in turns, so that both see the same machine: turn
    ``t`` runs every peer configuration's seed ``t`` (``peers``: label -> (reps, run(seed)
    -> (path, cost))), then the next share of each of our colonies' ``ours_reps`` seeds.  A
    load that comes and goes during the section then falls on both sides alike, and the
    ratio of medians stays put between runs minutes apart (all of ours after all of a
    peer's made it swing with the load).  Returns label -> (runs, times)."""
    turns = max(reps for reps, _ in peers.values())
    out = {label: ([], []) for label in [*peers, *ours]}
    for colony in ours.values():
        colony.solve(problem, seed=WARMUP_SEED)
    seed = 0
    for t in range(turns):
        for label, (reps, run) in peers.items():
            if t < reps:
                (path, cost), dt = timed(run, t)
                out[label][1].append(dt)
                out[label][0].append(check(problem, path, cost) if path is not None
                                     else (False, math.nan, "no path"))
        share = ours_reps * (t + 1) // turns - seed
        for label, colony in ours.items():
            for s in range(seed, seed + share):
                r, dt = timed_solve(colony, problem, s)
                out[label][1].append(dt)
                out[label][0].append(check(problem, r.path, r.cost) if r.status == "solved"
                                     else (False, math.nan, r.status))
        seed += share
    return out


def section_peers(ours_reps: int, pmp_reps: int, routing_reps: int) -> dict:
    print(f"\n## Ant colony against peer colonies ({ANTS} ants x {ITERATIONS} iterations)"
          f"\n\nload before: {load()}")
    header = ["planner", "configuration", "runs", "valid", "mean W", "worst W",
              "optimum reached", "time/run (median)", "time/ant", "peer time / ours"]
    out = {}
    missing = []
    for mod, pkg in (("python_motion_planning", "python-motion-planning"),
                     ("aco_routing", "aco-routing"), ("networkx", "networkx")):
        try:
            __import__(mod)
        except ImportError:
            missing.append(pkg)
    if missing:
        print(f"\nskipped: {', '.join(missing)} not installed in {sys.executable}; see "
              "benchmarks/requirements-aco-peers.txt")
        return {"skipped": missing}

    # ---- 2D: python-motion-planning
    for case in ("case1", "case2"):
        problem = lab_floor_problem(case)
        opt = ap.AStar().solve(problem).cost
        pmp_run(problem, WARMUP_SEED)
        paper_col = preset("paper", ants=ANTS, iterations=ITERATIONS)
        matched = preset("ant_system", ants=ANTS, iterations=ITERATIONS, alpha=ALPHA,
                         beta=BETA, rho=PERSISTENCE, q=Q, tau0=1.0, dead_end="discard",
                         max_steps=pmp_steps_cap(problem))
        timed_runs = in_turns(problem, {"pmp": (pmp_reps, lambda seed, p=problem:
                                                pmp_run(p, seed))},
                              {"antpath paper": paper_col, "antpath ant_system": matched},
                              ours_reps)
        p_runs, p_times = timed_runs["pmp"]
        ref = med(p_times)
        rows = [peer_row("python-motion-planning ACO", "α 1, β 5, ρ_evap 0.7, Q 100",
                         problem, opt, p_runs, p_times, pmp_reps)]
        res = {"optimum": opt, "pmp": {"runs": p_runs, "times_s": p_times}}
        for label, config in (
                ("antpath paper", "Table 1, strict"),
                ("antpath ant_system", "matched: all deposit, τ0 1, discard, "
                                       f"{pmp_steps_cap(problem)} steps")):
            runs, times = timed_runs[label]
            rows.append(peer_row(label, config, problem, opt, runs, times, ours_reps, ref))
            res[label] = {"runs": runs, "times_s": times}
        s, g = problem.start, problem.goal
        print(f"\n2D: lab ground floor 10x10x1, {case} projected: ({s[0]},{s[1]}) -> "
              f"({g[0]},{g[1]}), strict corners, 8-connected, optimum W {opt:.3f}\n")
        print(table(header, rows))
        out[f"2d {case}"] = res

    # ---- 3D: aco-routing on lab
    for case in ("case1", "case2"):
        problem = lab_problem(case, "strict")
        opt = ap.AStar().solve(problem).cost
        t = time.perf_counter()
        graph = lab_graph(problem)
        build_s = time.perf_counter() - t
        paper_col = preset("paper", ants=ANTS, iterations=ITERATIONS)
        max_steps = paper_col.solve(problem, seed=WARMUP_SEED).stats["max_steps"]
        rows, res = [], {"optimum": opt, "graph_build_s": build_s}
        ant_system = preset("ant_system", ants=ANTS, iterations=ITERATIONS)
        timed_runs = in_turns(
            problem,
            {defaults: (routing_reps, lambda seed, d=defaults, p=problem, g=graph,
                        m=max_steps: aco_routing_run(p, g, seed, m, d))
             for defaults in (False, True)},
            {"antpath paper": paper_col, "antpath ant_system": ant_system}, ours_reps)
        ref = None
        for defaults in (False, True):
            runs, times = timed_runs[defaults]
            config = ("its defaults: α 0.7, β 0.3, evap 0.1" if defaults
                      else "α 1, β 5, evap 0.7")
            rows.append(peer_row("aco-routing", config + f", {max_steps} steps", problem, opt,
                                 runs, times, routing_reps))
            res["aco-routing defaults" if defaults else "aco-routing"] = \
                {"runs": runs, "times_s": times}
            ref = med(times) if ref is None else min(ref, med(times))
        for label, config in (("antpath paper", "Table 1, strict"),
                              ("antpath ant_system", "all deposit, strict")):
            runs, times = timed_runs[label]
            rows.append(peer_row(label, config, problem, opt, runs, times, ours_reps, ref))
            res[label] = {"runs": runs, "times_s": times}
        print(f"\n3D: lab 10x10x5, {case}, strict corners, k = 1, optimum W {opt:.3f}; "
              f"aco-routing graph {graph.number_of_nodes()} nodes, "
              f"{graph.number_of_edges()} edges, built in {fmt_t(build_s)} (not timed "
              "below); ratio against the faster aco-routing configuration\n")
        print(table(header, rows))
        out[f"3d {case}"] = res
    print(f"\nload after: {load()}")
    return out


# ============================================================ section 3: Moving AI
def section_movingai(shared: Path, n_scen: int, climb_weights=(0.0, 1.0)) -> dict:
    mai = shared / "benchmarks" / "movingai3d"
    print(f"\n## Ant colony on Moving AI 3D ({n_scen} scenarios per map, strict, k = "
          f"{', '.join(f'{k:g}' for k in climb_weights)}, one seed each)\n\n"
          f"load before: {load()}")
    rows, diag, slow, setups, out = [], [], [], [], {}
    maps = {}
    for map_name, k in [(m, k) for m in ("Simple", "Complex") for k in climb_weights]:
        if map_name not in maps:
            maps[map_name] = (ap.io.load_map(mai / f"{map_name}.3dmap"),
                              ap.io.load_scenarios(mai / f"{map_name}.3dmap.3dscen"))
        grid, scen = maps[map_name]
        idx = np.unique(np.linspace(0, len(scen) - 1, n_scen).round().astype(int))
        problems, build = [], []
        for i in idx:
            t = time.perf_counter()
            problems.append(ap.Problem(grid, scen[i].start, scen[i].goal,
                                       cost=ap.CostModel(climb_weight=k)))
            build.append(time.perf_counter() - t)
        # the listed optima are for k = 0; for other climb weights A* gives them (untimed)
        optimum = {int(i): (scen[i].optimal if k == 0 else ap.AStar().solve(problem).cost)
                   for i, problem in zip(idx, problems, strict=True)}
        label = f"{map_name}, k = {k:g}"
        runs = [(name, preset(name)) for name in MAI_PRESETS]
        for name, colony in runs:
            t = time.perf_counter()
            colony.solve(problems[0], seed=WARMUP_SEED)
            first_s = time.perf_counter() - t
            gaps, first_gaps, times, valid, late, reach, hit, below = [], [], [], 0, 0, [], 0, 0
            detail = []  # (time, scenario, problem, result) of each run
            for i, problem in zip(idx, problems, strict=True):
                r, dt = timed_solve(colony, problem, int(i))
                times.append(dt)
                detail.append((dt, int(i), problem, r))
                ok, w, _ = check(problem, r.path, r.cost) if r.status == "solved" \
                    else (False, math.nan, r.status)
                valid += ok
                if ok:
                    gap = w / optimum[int(i)] - 1
                    below += gap < -MAI_RTOL
                    hit += abs(gap) <= MAI_RTOL
                    gaps.append(0.0 if abs(gap) <= MAI_RTOL else gap)
                    first_gaps.append(r.history["iteration_best_cost"][0] / optimum[int(i)]
                                      - 1)
                late += r.stats.get("best_iteration", 0) > 0.8 * r.stats.get("iterations", 1)
                reach.append(float(np.mean(r.history["n_reached"])) / colony.ants)
            n = len(idx)
            rows.append([map_name, f"{k:g}", name, f"{valid}/{n}", fmt_pct(hit / n, 0),
                         fmt_pct(med(gaps)), fmt_pct(pct(gaps, 95)),
                         fmt_pct(max(gaps) if gaps else math.nan), fmt_t(med(times)),
                         fmt_t(pct(times, 95)), fmt_t(first_s)])
            diag.append([map_name, f"{k:g}", name, fmt_pct(med(first_gaps)), f"{late}/{n}",
                         fmt_pct(float(np.mean(reach)), 0),
                         f"{fmt_num(min(optimum.values()), 1)}-"
                         f"{fmt_num(max(optimum.values()), 1)}",
                         fmt_t(med(build))])
            if below:
                print(f"BUG: {name} on {label}: {below} paths below the optimum")
            if name == "paper" and k == 0:
                slow.extend(slowest_runs(map_name, colony, scen, detail))
            if name == "paper":
                setup = [time_split(colony, problem, 1, with_setup=True)[3]
                         for problem in problems[:10]]
                setups.append([map_name, f"{k:g}", name, fmt_t(med(setup)),
                               fmt_t(max(setup))])
            out[f"{label} {name}"] = {"scenarios": idx.tolist(), "gaps": gaps,
                                      "first_iteration_gaps": first_gaps,
                                      "times_s": times, "valid": valid, "first_s": first_s}
    print()
    print(table(["map", "k", "preset", "valid path", "optimum reached", "median gap",
                 "p95 gap", "max gap", "time/problem (median)", "time/problem (p95)",
                 "first run (warm-up, untimed)"], rows))
    print("\nWhat limits it:\n")
    print(table(["map", "k", "preset", "median gap of iteration 1's best",
                 "best found in the last 20 % of iterations",
                 "ants reaching the goal (mean)", "optima W", "Problem build (median)"],
                diag))
    print("\nSet-up of a run (from `solve` to its first compiled iteration: rules, "
          "pheromone store, the ants' scratch space), `paper`, first 10 scenarios:\n")
    print(table(["map", "k", "preset", "set-up (median)", "set-up (max)"], setups))
    print("\nThe three slowest `paper` runs per map; their time split is measured again over "
          "3 seeds.\n")
    print(table(["map", "scenario", "time", "gap", "listed optimum W",
                 "ants arriving in iteration 1", "iteration 1's best W", "step cap",
                 "ant steps (3 seeds, median)", "per ant step", "Python per run"], slow))
    print(f"\nload after: {load()}")
    return out


def slowest_runs(map_name, colony, scen, detail, k: int = 3) -> list[list[str]]:
    """Rows describing the ``k`` slowest runs: what the first iteration looked like and
    where the time goes (compiled run against the rest, re-measured over 3 seeds)."""
    rows = []
    for dt, i, problem, r in sorted(detail, key=lambda d: -d[0])[:k]:
        total, kernel, steps = time_split(colony, problem, 3)
        gap = r.cost / scen[i].optimal - 1 if r.status == "solved" else math.nan
        rows.append([map_name, f"{i}", fmt_t(dt), fmt_pct(max(gap, 0.0)),
                     fmt_num(scen[i].optimal), f"{int(r.history['n_reached'][0])}/{colony.ants}",
                     fmt_num(float(r.history["iteration_best_cost"][0]), 1),
                     f"{r.stats['max_steps']}", f"{steps:.0f}",
                     f"{kernel / max(steps, 1) * 1e9:.0f} ns", fmt_t(total - kernel)])
    return rows


# ============================================================ main
def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--shared", type=Path, default=DEFAULT_SHARED,
                        help="the shared folder holding benchmarks/movingai3d")
    parser.add_argument("--quick", action="store_true", help="few seeds and scenarios")
    parser.add_argument("--section", choices=SECTIONS, help="run one section only")
    parser.add_argument("--seeds", type=int, default=None,
                        help="seeds per lab row and per antpath peer row (100; quick 10)")
    parser.add_argument("--scenarios", type=int, default=None,
                        help="Moving AI scenarios per map (50; quick 5)")
    parser.add_argument("--json", type=Path, help="also write the raw numbers to this file")
    args = parser.parse_args(argv)
    seeds = args.seeds or (10 if args.quick else 100)
    n_scen = args.scenarios or (5 if args.quick else 50)
    pmp_reps, routing_reps = (2, 1) if args.quick else (10, 5)

    m = machine(("numpy", "numba", "python-motion-planning", "aco-routing", "networkx"))
    print(f"# antpath colony benchmark{' (quick)' if args.quick else ''}\n\n"
          f"{m['cpu']}, {m['cores']} cores, {m['memory']}; Python {m['python']}, "
          + ", ".join(f"{k} {v}" for k, v in m["versions"].items())
          + f"\n{m['os']}; antpath at {m['antpath_commit']}; uptime load: {load()}")
    raw = {"machine": m}
    t0 = time.perf_counter()
    for sec in ([args.section] if args.section else SECTIONS):
        if sec == "lab":
            raw["lab"] = section_lab(seeds)
        elif sec == "peers":
            raw["peers"] = section_peers(seeds, pmp_reps, routing_reps)
        else:
            raw["movingai"] = section_movingai(args.shared, n_scen)
    print(f"\nwall time {time.perf_counter() - t0:.0f} s")
    if args.json:
        args.json.write_text(json.dumps(raw, indent=1, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
