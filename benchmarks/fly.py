"""Flights into unknown Moving AI maps: D* Lite against A* repeated from scratch, and our
D* Lite against python-motion-planning's on a 2D slice.

``--section flights`` (default, with ``peers``).  For each map (Simple, Complex, and DA1
when it is under ``--shared``), each setting and each sensor range (3 and 8 m),
``--scenarios N`` scenarios spread over the map's ``.3dscen`` file are flown with strict
corners and climb weight 0 (the benchmark's rules).  The settings:

``empty``      no prior (every cell unknown, counted free), replan when the plan crosses a
               newly known obstacle -- the issue's setting;
``every-step`` the same, replanning at every step;
``outdated``   a prior that is the true map less 10 % of its obstacle voxels (seeded): the
               UAV knows the map but finds the missing obstacles on the way;
``doors``      the whole map known (prior = true map) and three doors closing on the way
               (scripted events): at steps L/4, L/2 and 3L/4 of the take-off optimum (L
               cells) the free cells within 2 cells (Chebyshev) of the middle of the rest of
               that optimum become occupied -- a known, cluttered map that changes, where
               an A* from scratch searches the whole detour at every replan.

Each flight is flown by ``dstar`` and by ``astar`` in turns (the first planner alternates
from one scenario to the next, and one flight per map is flown first and not counted).
Per planner: the time per replan over all flights (p50, p95, max), the first replans (sum
of ms, cells expanded), the later replans' total, the median and sum of the planning time
per flight, the share of the time spent in replans that expanded more than 1,000 cells,
and the ratio of the totals (A* / D*: above 1, D* Lite is faster), with and without the
first replan.  Every flight's path is checked on the true map by ``fly`` itself.

``--section peers``.  A horizontal slice of a Moving AI map (one cell tall, so the 26
moves are the 8 of the plane; strict corners, equal costs 1 and √2), a start and a goal,
then ``--peer-replans`` replans each after blocking a 5 x 5 square on the current optimal
path.
python-motion-planning's ``DStarLite`` runs them in a child process in the peers' venv
(``--peer-python``, ``benchmarks/_pmp_dstar.py``), ours in this one, the same sequence;
the table gives each plan's cost for both and for A* from scratch, and the times.

Printed, not asserted: these are measurements of one machine at one load (given above the
tables).
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import time
from pathlib import Path

import numpy as np

from _machine import load, machine  # benchmarks/ is on sys.path when run as a script
from antpath import AStar, CostModel, VoxelGrid
from antpath.fly import DStarLite, KnownMap, Sensor, fly
from antpath.fly.replan import warm_up
from antpath.io import load_map, load_scenarios

DEFAULT_SHARED = Path(__file__).resolve().parents[2] / "shared"
REPO = Path(__file__).resolve().parents[1]
COST = CostModel(climb_weight=0.0)
PLANNERS = ("dstar", "astar")
SETTINGS = ("empty", "every-step", "outdated", "doors")
BIG = 1000   # a replan expanding more cells than this is a "band" repair


def outdated_prior(grid: VoxelGrid, fraction: float = 0.10, seed: int = 0) -> VoxelGrid:
    """The true map less ``fraction`` of its obstacle voxels, drawn with ``seed``."""
    occ = grid.occupancy.copy()
    cells = np.argwhere(occ)
    rng = np.random.default_rng(seed)
    drop = cells[rng.random(len(cells)) < fraction]
    occ[tuple(drop.T)] = False
    return grid.with_occupancy(occ)


def door_events(grid: VoxelGrid, start, goal, doors: int = 3, radius: int = 2) -> list:
    """The ``doors`` setting's events (module text): door ``i`` at step ``i L / (doors +
    1)`` of the take-off optimum of ``L`` cells, on the free cells within ``radius`` of the
    middle of the rest of it (never the start or the goal)."""
    from antpath import Problem
    from antpath.fly import Event
    path = AStar().solve(Problem(grid, start, goal, cost=COST, corner="strict")).path
    n, out = len(path), []
    axis = np.arange(-radius, radius + 1)
    cube = np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), -1).reshape(-1, 3)
    for i in range(1, doors + 1):
        step = i * n // (doors + 1)
        mid = path[step + (n - step) // 2]
        cells = mid + cube
        cells = cells[((cells >= 0) & (cells < grid.shape)).all(axis=1)]
        for c in cells[~grid.occupancy[tuple(cells.T)]]:
            if tuple(c) not in (tuple(start), tuple(goal)):
                out.append(Event(step, tuple(int(v) for v in c), True))
    return out


def flight(grid, scenario, sensor_range: float, planner: str, setting: str, prior):
    known = {"outdated": prior, "doors": grid}.get(setting)
    events = door_events(grid, scenario.start, scenario.goal) if setting == "doors" else ()
    return fly(grid, scenario.start, scenario.goal, sensor=Sensor(sensor_range),
               planner=planner, cost=COST, corner="strict", prior=known, events=events,
               replan="every-step" if setting == "every-step" else "on-block")


def flights(grid, scenarios, sensor_range: float, setting: str, prior) -> dict:
    """Each scenario flown by both planners, the first of the two alternating."""
    out = {p: [] for p in PLANNERS}
    for i, s in enumerate(scenarios):
        for p in PLANNERS[::1 if i % 2 == 0 else -1]:
            out[p].append(flight(grid, s, sensor_range, p, setting, prior))
    return out


def row(name, setting, r, planner, fl) -> dict:
    times = np.array([x["seconds"] for f in fl for x in f.replans]) * 1e3
    cells = np.array([x["expanded"] for f in fl for x in f.replans])
    totals = np.array([f.planning_s for f in fl]) * 1e3
    first = np.array([f.replans[0]["seconds"] for f in fl]) * 1e3
    ratios = [f.ratio for f in fl if f.ratio is not None]
    return {"map": name, "setting": setting, "R": r, "planner": planner,
            "flights": len(fl), "solved": sum(f.status == "solved" for f in fl),
            "replans": len(times), "p50": np.percentile(times, 50),
            "p95": np.percentile(times, 95), "max": times.max(),
            "first_sum": float(first.sum()),
            "first_expanded": int(sum(f.replans[0]["expanded"] for f in fl)),
            "later_sum": float(totals.sum() - first.sum()),
            "total_med": float(np.median(totals)), "total_sum": float(totals.sum()),
            "big_share": float(times[cells > BIG].sum() / max(times.sum(), 1e-12)),
            "ratio_med": float(np.median(ratios)) if ratios else math.nan,
            "expanded": int(cells.sum())}


def section_flights(args, mai: Path) -> None:
    names = args.maps.split(",")
    rows = []
    for name in names:
        if not (mai / f"{name}.3dmap").is_file():
            print(f"({name}: not under {mai}, skipped)")
            continue
        grid = load_map(mai / f"{name}.3dmap")
        scen = load_scenarios(mai / f"{name}.3dmap.3dscen")
        n = args.da1_scenarios if name == "DA1" else args.scenarios
        step = max(1, len(scen) // n)
        picked = scen[step // 2::step][:n]  # a fixed spread, short to long
        prior = outdated_prior(grid) if "outdated" in args.settings else None
        flight(grid, picked[0], 3.0, "astar", "empty", None)  # not counted: first pages
        for setting in args.settings.split(","):
            for r in (float(v) for v in args.ranges.split(",")):
                t0 = time.perf_counter()
                fl = flights(grid, picked, r, setting, prior)
                rows += [row(name, setting, r, p, fl[p]) for p in PLANNERS]
                print(f"  ({name} {setting} R={r:g}: {time.perf_counter() - t0:.0f} s, load "
                      f"{load()})", flush=True)
    print(f"load after: {load()}\n")
    print("| map | setting | R (m) | planner | flights (solved) | replans | per replan p50 / "
          "p95 / max (ms) | first replans (ms, cells) | later replans (ms) | planning per "
          "flight, median (ms) | all flights (ms) | in replans > 1,000 cells | A* / D* "
          "(all; later) | flown / optimum, median | cells expanded |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for i, x in enumerate(rows):
        speed = ""
        if x["planner"] == "astar" and i > 0 and rows[i - 1]["planner"] == "dstar":
            d = rows[i - 1]
            speed = (f"{x['total_sum'] / max(d['total_sum'], 1e-9):.2f}x; "
                     f"{x['later_sum'] / max(d['later_sum'], 1e-9):.2f}x")
        print(f"| {x['map']} | {x['setting']} | {x['R']:g} | {x['planner']} | "
              f"{x['flights']} ({x['solved']}) | {x['replans']} | {x['p50']:.2f} / "
              f"{x['p95']:.2f} / {x['max']:.2f} | {x['first_sum']:.1f}, "
              f"{x['first_expanded']:,} | {x['later_sum']:.1f} | {x['total_med']:.1f} | "
              f"{x['total_sum']:.1f} | {100 * x['big_share']:.0f} % | {speed} | "
              f"{x['ratio_med']:.3f} | {x['expanded']:,} |")


# ------------------------------------------------------------------------ the peer
def slice_job(grid: VoxelGrid, z: int, replans: int, seed: int):
    """The slice ``z`` of ``grid`` as a one-cell-tall map, a start and a goal far apart in
    its largest free region, and ``replans`` blocks: each the free cells of the 5 x 5 square
    around the cell a third of the way along the current optimal path (found by A*)."""
    occ = grid.occupancy[:, :, z:z + 1].copy()
    flat = VoxelGrid(occ, cell_size=grid.cell_size)
    rng = np.random.default_rng(seed)
    free = np.argwhere(~occ[:, :, 0])
    best = None
    for _ in range(40):   # the farthest-apart reachable pair among a few random draws
        a, b = free[rng.integers(len(free))], free[rng.integers(len(free))]
        s, g = (int(a[0]), int(a[1]), 0), (int(b[0]), int(b[1]), 0)
        if s == g:
            continue
        res = AStar().solve(_problem(flat, s, g))
        if res.solved and (best is None or res.cost > best[2]):
            best = (s, g, res.cost)
    start, goal, _ = best
    blocks, now = [], occ.copy()
    for _ in range(3 * replans):
        if len(blocks) == replans:
            break
        res = AStar().solve(_problem(VoxelGrid(now, cell_size=grid.cell_size), start, goal))
        if not res.solved or len(res.path) < 4:
            break
        cx, cy, _ = (int(v) for v in res.path[len(res.path) // 3])
        square = [(x, y) for x in range(cx - 2, cx + 3) for y in range(cy - 2, cy + 3)
                  if 0 <= x < occ.shape[0] and 0 <= y < occ.shape[1] and not now[x, y, 0]
                  and (x, y) not in (start[:2], goal[:2])]
        for x, y in square:
            now[x, y, 0] = True
        if _isolates(now[:, :, 0], cx, cy):
            # python-motion-planning's updateVertex takes min() over the free neighbours and
            # raises on a free cell that has none: such squares are left out
            for x, y in square:
                now[x, y, 0] = False
            continue
        blocks.append([[x, y] for x, y in square])
    return flat, start, goal, blocks


def _isolates(occ2d, cx, cy) -> bool:
    """Whether a free cell near (cx, cy) has no free one among its 8 neighbours."""
    pad = np.pad(occ2d, 1, constant_values=True)
    for x in range(max(cx - 4, 0), min(cx + 5, occ2d.shape[0])):
        for y in range(max(cy - 4, 0), min(cy + 5, occ2d.shape[1])):
            if not occ2d[x, y] and pad[x:x + 3, y:y + 3].sum() == 8:
                return True
    return False


def _problem(grid, s, g):
    from antpath import Problem
    return Problem(grid, s, g, cost=COST, corner="strict")


def ours_on_slice(flat: VoxelGrid, start, goal, blocks) -> list:
    """Our D* Lite on the slice (all cells known), start kept, the blocks applied in turn;
    each plan's cost and time, and A* from scratch's cost on the same map."""
    known = KnownMap(flat, start, goal, prior=flat.occupancy, cost=COST, corner="strict")
    d = DStarLite(known)
    out = []
    changed = np.empty((0, 3), np.int64)
    for i in range(len(blocks) + 1):
        if i > 0:
            changed = known.set_cells([(x, y, 0) for x, y in blocks[i - 1]], True)
        p = d.plan(start, changed)
        best = AStar().solve(known.problem(start))
        out.append({"seconds": p.seconds, "cost": p.cost if p.found else None,
                    "expanded": p.expanded, "astar": best.cost if best.solved else None})
    return out


def section_peers(args, mai: Path) -> None:
    grid = load_map(mai / f"{args.peer_map}.3dmap")
    flat, start, goal, blocks = slice_job(grid, args.peer_z, args.peer_replans, 0)
    occ = flat.occupancy[:, :, 0]
    print(f"slice: {args.peer_map} z = {args.peer_z}, {occ.shape[0]} x {occ.shape[1]} cells, "
          f"{int(occ.sum()):,} blocked; start {start[:2]}, goal {goal[:2]}; "
          f"{len(blocks)} replans, each blocking a 5 x 5 square on the current optimal path")
    job = json.dumps({"occupied": occ.astype(int).tolist(), "start": list(start[:2]),
                      "goal": list(goal[:2]), "blocks": blocks})
    peer_python = Path(args.peer_python)
    if not peer_python.is_file():
        print(f"(peer skipped: {peer_python} not found; see "
              f"benchmarks/requirements-fly-peers.txt)")
        return
    warm_up()
    rounds = []
    for turn in range(args.peer_rounds):   # in turns: ours, the peer, ours, the peer ...
        ours = ours_on_slice(flat, start, goal, blocks)
        t0 = time.perf_counter()
        res = subprocess.run([str(peer_python), str(REPO / "benchmarks" / "_pmp_dstar.py")],
                             input=job, capture_output=True, text=True)
        if res.returncode != 0:
            tail = " / ".join(res.stderr.strip().splitlines()[-6:])
            print(f"(the peer failed: {tail})")
            return
        wall = time.perf_counter() - t0
        peer = json.loads(res.stdout)
        rounds.append((ours, peer, wall))
        print(f"  (round {turn + 1}: peer process {wall:.1f} s, load {load()})", flush=True)
    ours, peer, _ = rounds[-1]
    print(f"load after: {load()}\n")
    print("| plan | A* cost | our D* Lite cost | peer D* Lite: extracted path's cost / g(start) "
          "| our time (ms), cells expanded | peer time (ms), nodes expanded | peer / ours |")
    print("|---|---|---|---|---|---|---|")
    for i, (o, p) in enumerate(zip(ours, peer["plans"], strict=True)):
        o_ms = np.median([r[0][i]["seconds"] for r in rounds]) * 1e3
        p_ms = np.median([r[1]["plans"][i]["seconds"] for r in rounds]) * 1e3
        pc = "none" if p["cost"] is None else f"{p['cost']:.6f}"
        print(f"| {'first' if i == 0 else f'replan {i}'} | {o['astar']:.6f} | {o['cost']:.6f} "
              f"| {pc} / {p['g_start']:.6f} | {o_ms:.3f}, {o['expanded']:,} | "
              f"{p_ms:.1f}, {p['expanded']:,} | {p_ms / max(o_ms, 1e-9):,.0f}x |")
    same = all(o["cost"] is not None and abs(o["cost"] - o["astar"]) < 1e-9 for o in ours)
    peer_same = all(p["cost"] is not None and abs(p["cost"] - o["astar"]) < 1e-9
                    for o, p in zip(ours, peer["plans"], strict=True))
    print(f"\nours = A* on every plan: {same}; the peer's extracted path = A*: {peer_same}; "
          f"medians of {len(rounds)} rounds; the peer's set-up (its node table for every "
          f"cell) {peer['built_s'] * 1e3:.0f} ms, not counted")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--section", choices=("all", "flights", "peers"), default="all")
    ap.add_argument("--shared", type=Path, default=DEFAULT_SHARED)
    ap.add_argument("--scenarios", type=int, default=5)
    ap.add_argument("--da1-scenarios", type=int, default=3)
    ap.add_argument("--maps", default="Simple,Complex,DA1")
    ap.add_argument("--settings", default=",".join(SETTINGS))
    ap.add_argument("--ranges", default="3,8")
    ap.add_argument("--peer-python", default=str(REPO / ".venv-fly-peers" / "bin" / "python"))
    ap.add_argument("--peer-map", default="Complex")
    ap.add_argument("--peer-z", type=int, default=100)
    ap.add_argument("--peer-replans", type=int, default=8)
    ap.add_argument("--peer-rounds", type=int, default=2)
    args = ap.parse_args()
    mai = args.shared / "benchmarks" / "movingai3d"
    info = machine(["numpy", "numba"])
    print(f"machine: {info['cpu']}, {info['cores']} cores, {info['memory']}; python "
          f"{info['python']}; antpath {info['antpath_commit']}")
    print(f"load before: {load()}")
    if args.section in ("all", "flights"):
        section_flights(args, mai)
    if args.section in ("all", "peers"):
        section_peers(args, mai)


if __name__ == "__main__":
    main()
