"""Compiled hot loops (numba): the one private place they live.  Pure functions over flat
arrays, one module per idea: :mod:`.grid` (tables, legality), :mod:`.heap`, :mod:`.search`
(A*, Dijkstra, cost-to-go), :mod:`.rng` (splitmix64), :mod:`.pheromone` (the pheromone
store and the global update), :mod:`.colony` (the ants and their tours), :mod:`.rules` (the
MAX-MIN bounds and the stop rule both colonies share), :mod:`.run` (a whole colony run),
:mod:`.tour` (the tour colony's kernels), :mod:`.legs` (a tour's leg searches),
:mod:`.dstar` (D* Lite for a flight), :mod:`.rays` (the flight's range sensor) and the
smaller ones their docstrings name.

Every function here works on the padded flat layout built by :class:`antpath.space.Space`
(a query's start and goal set by :class:`antpath.problem.Problem`) and handed over as one
:class:`Tables`: ``blocked[p]`` is 1 for occupied or outside cells,
``move_offsets[d]`` the flat step of move ``d``, ``check_offsets[d, :check_counts[d]]`` the
flat offsets (from the source) of the cells that move ``d`` needs free under the corner rule,
``move_costs[d]`` its cost W, move ``d`` being ``MOVES[d]`` (below).

The arguments travel in a few named tuples (numba takes, builds and returns them): their
arrays change in place, and a kernel that replaces one (a store that grows) returns a new
tuple, which the caller keeps.  No function here draws random numbers from a library RNG or
touches Python objects; the colony's randomness arrives as 64-bit seeds and is expanded by
the small splitmix64 stream below, so each ant's stream is fixed by its seed alone.
"""

import importlib
import os

import numpy as np

# How numba's threads wait, chosen on measurement (docs/architecture.md, "Threads"): with
# OpenMP's default wait a thread that finished its ants spins on a core for up to 300,000
# turns, which on a busy machine is the core the thread it waits for needs (lab runs 150x
# slower with one other program running).  A thread that sleeps at once (a passive wait)
# must be woken at every iteration (benchmarks/threads.py could not tell the two apart on
# this project's shared machine; the busy-machine runs met their targets with the spin).
# So under GNU OpenMP (libgomp, numba's on Linux wheels) a thread spins
# 3,000 turns (libgomp counts about 100,000 a millisecond: a few tens of microseconds) and
# then sleeps.  LLVM's and Intel's runtimes ignore GOMP_SPINCOUNT and would spin their
# KMP_BLOCKTIME (200 ms): there a thread sleeps at once (KMP_BLOCKTIME=0), the passive wait.
# These must be in the environment before numba loads its OpenMP library, so they are set
# here, on the way to any kernel; a value the user set wins, and an OMP_WAIT_POLICY of the
# user's keeps each runtime's own wait for that policy.
if "OMP_WAIT_POLICY" not in os.environ:
    os.environ.setdefault("GOMP_SPINCOUNT", "3000")
    os.environ.setdefault("KMP_BLOCKTIME", "0")
os.environ.setdefault("NUMBA_THREADING_LAYER_PRIORITY", "omp tbb workqueue")

#: The 26 unit moves (dx, dy, dz), in the one order every planner and kernel shares (move
#: ``d`` of the tables is ``MOVES[d]``).  Defined here, not in a compiled submodule, so that
#: :mod:`antpath.problem` takes it without loading numba.
MOVES = np.array([(dx, dy, dz) for dx in (-1, 0, 1) for dy in (-1, 0, 1) for dz in (-1, 0, 1)
                  if (dx, dy, dz) != (0, 0, 0)], dtype=np.int64)

#: public name -> the submodule that defines it.  Loaded on first use, so importing the
#: package (as every planner module does) does not load numba until a kernel is needed.
_HOME = {
    "TourRule": "colony", "Tours": "colony", "Workspace": "colony",
    "candidate_weights": "colony", "choose": "colony", "construct": "colony",
    "local_update": "colony", "tabu_size": "colony", "walk_ant": "colony", "walk_one": "colony",
    "Pheromone": "pheromone", "clamp": "pheromone", "deposit": "pheromone",
    "ensure_row": "pheromone", "evaporate": "pheromone", "global_update": "pheromone",
    "new_pheromone": "pheromone", "reset_pheromone": "pheromone", "reset_rows": "pheromone",
    "row_of": "pheromone",
    "corridor_search": "corridor",
    "DStar": "dstar", "dstar_replan": "dstar", "new_dstar": "dstar", "EXACT_LIMIT": "dstar",
    "precision_bits": "dstar",
    "sense": "rays",
    "Tables": "grid",
    "bounded_cost_to_go": "guide", "seed_pheromone": "guide",
    "Crew": "run", "HISTORY": "run", "RunRule": "run", "RunState": "run",
    "launch_threads": "run", "new_run_state": "run", "on_threads": "run", "run_colony": "run",
    "worker_count": "run",
    **{slot: "run" for slot in ("BEST_LENGTH", "BEST_ITERATION", "SINCE_IMPROVED",
                                "SINCE_RESET", "NEXT_STAMP", "BOUNDS_SET", "STOP_CODE",
                                "ITERATIONS_DONE", "MOVES_MADE", "BEST_COST", "TAU_MIN",
                                "TAU_MAX")},
    "GO_ON": "rules", "STOP_PATIENCE": "rules", "STOP_REASONS": "rules",
    "STOP_TARGET_COST": "rules", "stop_code": "rules", "tau_max_of": "rules",
    "tau_min_of": "rules",
    "best_first_search": "search", "cost_to_go": "search", "dijkstra_to_targets": "search",
    "search_slice": "legs",
    "AntRule": "tour", "Graph": "tour", "Trails": "tour", "construct_tour": "tour",
    "deposit_tour": "tour", "held_karp": "tour", "local_search": "tour",
    "nearest_neighbour_tour": "tour", "run_ants": "tour", "tour_cost": "tour",
}


def __getattr__(name: str):
    if name in _HOME:
        value = getattr(importlib.import_module(f".{_HOME[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "Pheromone", "Tables", "TourRule", "Tours", "Workspace", "best_first_search",
    "candidate_weights", "choose", "clamp", "construct", "cost_to_go", "deposit", "ensure_row",
    "evaporate", "global_update", "local_update", "walk_ant", "walk_one",
]
__all__ += [
    "AntRule", "Graph", "Trails", "construct_tour", "deposit_tour", "dijkstra_to_targets",
    "held_karp", "local_search",
    "nearest_neighbour_tour", "run_ants", "tour_cost",
]
__all__ += [
    "Crew", "HISTORY", "MOVES", "RunRule", "RunState", "bounded_cost_to_go", "corridor_search",
    "launch_threads", "new_pheromone", "new_run_state", "on_threads", "reset_pheromone",
    "reset_rows",
    "row_of", "run_colony", "seed_pheromone", "tabu_size", "worker_count",
    "GO_ON", "STOP_PATIENCE", "STOP_REASONS", "STOP_TARGET_COST", "stop_code", "tau_max_of",
    "tau_min_of",
]
__all__ += [
    "DStar", "dstar_replan", "new_dstar", "sense", "EXACT_LIMIT", "precision_bits",
]
