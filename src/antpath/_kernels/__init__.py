"""Compiled hot loops (numba): the one private place they live.  Pure functions over flat
arrays, one module per idea: :mod:`.grid` (tables, moves, legality), :mod:`.heap`,
:mod:`.search` (A*, Dijkstra, cost-to-go), :mod:`.rng` (splitmix64) and :mod:`.colony`
(pheromone store, tours, global update).

Every function here works on the padded flat layout built by :class:`antpath.problem.Problem`
and handed over as one :class:`Tables`: ``blocked[p]`` is 1 for occupied or outside cells,
``move_offsets[d]`` the flat step of move ``d``, ``check_offsets[d, :check_counts[d]]`` the
flat offsets (from the source) of the cells that move ``d`` needs free under the corner rule,
``move_costs[d]`` its cost W.

The arguments travel in a few named tuples (numba takes, builds and returns them): their
arrays change in place, and a kernel that replaces one (a store that grows) returns a new
tuple, which the caller keeps.  No function here draws random numbers from a library RNG or
touches Python objects; the colony's randomness arrives as 64-bit seeds and is expanded by
the small splitmix64 stream below, so each ant's stream is fixed by its seed alone.
"""

from .colony import (
    Pheromone,
    TourRule,
    Tours,
    Workspace,
    candidate_weights,
    choose,
    clamp,
    construct,
    deposit,
    ensure_row,
    evaporate,
    global_update,
    new_pheromone,
    reset_pheromone,
    row_of,
    tabu_size,
    walk_ant,
)
from .corridor import corridor_search
from .grid import Tables
from .guide import bounded_cost_to_go, seed_pheromone
from .run import (
    HISTORY,
    Crew,
    Progress,
    RunRule,
    launch_threads,
    new_progress,
    run_colony,
    worker_count,
)
from .search import best_first_search, cost_to_go, dijkstra_to_targets
from .tour import (
    construct_tour,
    deposit_tour,
    held_karp,
    local_search,
    nearest_neighbour_tour,
    run_ants,
    tour_cost,
)

__all__ = [
    "Pheromone", "Tables", "TourRule", "Tours", "Workspace", "best_first_search",
    "candidate_weights", "choose", "clamp", "construct", "cost_to_go", "deposit", "ensure_row",
    "evaporate", "global_update", "walk_ant",
]
__all__ += [
    "construct_tour", "deposit_tour", "dijkstra_to_targets", "held_karp", "local_search",
    "nearest_neighbour_tour", "run_ants", "tour_cost",
]
__all__ += [
    "Crew", "HISTORY", "Progress", "RunRule", "bounded_cost_to_go", "corridor_search",
    "launch_threads", "new_pheromone", "new_progress", "reset_pheromone", "row_of",
    "run_colony", "seed_pheromone", "tabu_size", "worker_count",
]
