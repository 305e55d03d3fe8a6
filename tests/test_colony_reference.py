"""The ant colony against the paper's sec. 3, checked from outside: a plain-Python reference
of the pheromone bookkeeping (eqs. 7-9), hand computations of eqs. 6-9 and the MAX-MIN
bounds, reproducibility, edge cases and the rules' own validation (the presets' parameter
bounds and stop rules are tested in test_colony.py, the colony's flags of ``plan`` in
cli/test_plan_options.py).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

import antpath as ap
from antpath import _kernels
from antpath.colony import AntColony, eta_pow_table
from antpath.colony.presets import preset
from antpath.colony.rules import LocalUpdate, MaxMinBounds, StopRule, Transition
from antpath.errors import InvalidParameterError
from helpers import lab


def corridor(n=5, cell_size=1.0):
    """A 1-cell-wide straight corridor: every ant has exactly one move at every step."""
    return ap.Problem(ap.VoxelGrid(np.zeros((n, 1, 1), bool), cell_size=cell_size),
                      (0, 0, 0), (n - 1, 0, 0))


# ================================================================== reference of eqs. 7-9
def traced(colony, problem, seed):
    """Run ``colony`` one iteration per call of the fused kernel (a callback makes the
    engine call it an iteration at a time), recording each iteration: the pheromone before
    and after as ``({cell: row}, background)``, every ant's cost and arrival and the tours
    that arrived (all of them when ants walk one by one, else the cheapest)."""
    calls = []
    compiled = _kernels.run_colony

    def recording(tables, pheromone, rule, run, crew, tours, *rest):
        before = snapshot(pheromone)
        pheromone, tours, state = compiled(tables, pheromone, rule, run, crew, tours, *rest)
        threads = rest[5] or 1  # run_colony(..., state, seeds, history, first, budget, threads
        calls.append(iteration_record(before, pheromone, tours, crew, run.parallel, threads))
        return pheromone, tours, state

    _kernels.run_colony = recording
    try:
        r = colony.solve(problem, seed=seed, callback=lambda info: False)
    finally:
        _kernels.run_colony = compiled
    return r, calls


def snapshot(pheromone) -> tuple[dict, float]:
    """The pheromone store as ``({cell: row of 26}, background)``."""
    n = pheromone.nrows
    return ({int(u): pheromone.rows[r].copy() for r, u in enumerate(pheromone.row_cells[:n])},
            float(pheromone.background))


def iteration_record(before, pheromone, tours, crew, parallel: bool, threads: int) -> dict:
    """One iteration's record: the pheromone before and after, every ant's cost and
    arrival, and the tours that arrived (the cheapest only when ants walked in shares)."""
    reached, costs = tours.reached.copy(), tours.costs.copy()
    arrived = []
    if parallel:
        ks = [(int(k), w) for w, k in enumerate(crew.best_ant[:threads]) if k >= 0]
        if ks:
            k, w = min(ks, key=lambda kw: (costs[kw[0]], kw[0]))
            n = int(crew.lengths[k])
            arrived.append((crew.best_cells[w, :n].copy(), crew.best_dirs[w, :n - 1].copy(),
                            float(costs[k])))
    else:
        for k in np.flatnonzero(reached):
            a, b = tours.offsets[k], tours.offsets[k + 1]
            arrived.append((tours.cells[a:b].copy(), tours.dirs[a:b - 1].copy(),
                            float(costs[k])))
    return {"pre": before, "post": snapshot(pheromone), "reached": reached, "costs": costs,
            "tours": arrived}


def as_dense(state) -> tuple[dict, float]:
    return state


def value(dense, bg, u, d):
    return dense[u][d] if u in dense else bg


def reference_step(post, call, colony, problem, best):
    """Expected pheromone after the global update of one iteration, written from the paper.

    ``best`` is the mutable best-so-far record ``[cost, cells, dirs, since_improvement]``.
    """
    gu, bounds = colony.global_update, colony.bounds
    rho, q = gu.rho, gu.q
    dense, bg = as_dense(post)
    tours = call["tours"]
    it_best = min(tours, key=lambda t: t[2]) if tours else None  # first of equal costs
    ok = call["reached"]
    assert (it_best is None) == (not ok.any())
    if it_best is not None:   # the cheapest of every ant's cost
        assert it_best[2] == call["costs"][ok].min()
    if it_best is not None and it_best[2] < best[0]:
        best[:] = [it_best[2], it_best[0], it_best[1], 0]
    else:
        best[3] += 1
    if gu.depositors == "all":
        depositors = tours
    elif gu.depositors == "iteration_best":
        depositors = [it_best] if it_best is not None else []
    else:
        depositors = [(best[1], best[2], best[0])] if best[1] is not None else []
    # eq. 7: tau <- rho * tau on every edge (stored or not) ...
    new = {u: rho * row for u, row in dense.items()}
    new_bg = rho * bg
    # ... + the sum of the deposits of eq. 8, each ant's by its model (eq. 9 and Dorigo's)
    for cells, dirs, w in depositors:
        for u, d in zip(cells[:-1], dirs, strict=True):
            u, d = int(u), int(d)
            if u not in new:
                new[u] = np.full(26, new_bg)
            if gu.model == "ant_cycle":
                new[u][d] += q / w
            elif gu.model == "ant_quantity":
                new[u][d] += q / problem.move_costs[d]
            else:
                new[u][d] += q
    lo = hi = None
    if bounds is not None and best[1] is not None:
        hi = q / ((1 - rho) * best[0])                       # tau_max = Q / ((1 - rho) W_best)
        n = len(best[1]) - 1
        root = bounds.p_best ** (1 / n)
        lo = min(hi, hi * (1 - root) / ((bounds.branching - 1) * root))
        new = {u: np.clip(row, lo, hi) for u, row in new.items()}
        new_bg = min(max(new_bg, lo), hi)
        if bounds.reinit_after is not None and best[3] >= bounds.reinit_after:
            new, new_bg = {}, hi
            best[3] = 0
    return new, new_bg, lo, hi


CONFIGS = {
    "paper": ("paper", {}, None),
    "ant_system": ("ant_system", {}, None),
    "ant_density_all": ("ant_system", {"deposit": "ant_density", "q": 1.0}, None),
    # k = 0: edge cost = edge length, so Q/w_ij and Q/d_ij agree
    "ant_quantity_k0": ("ant_system", {"deposit": "ant_quantity"}, ap.CostModel(0.0)),
    "best_so_far_bounds": ("paper", {"depositors": "best_so_far"}, None),
    "mmas_reinit_1": ("max_min_ant_system", {"reinit_after": 1}, None),
    "paper_abs_k2": ("paper", {"q0": 0.0}, ap.CostModel(2.0, climb="abs")),
}


@pytest.mark.parametrize("config", list(CONFIGS))
def test_pheromone_table_matches_a_dense_reference_of_eqs_7_to_9(config):
    name, kw, cost = CONFIGS[config]
    problem = lab("case2", cost=cost)
    colony = preset(name, ants=6, iterations=8, **kw)
    r, calls = traced(colony, problem, 11)
    assert len(calls) == 8 == len(r.history["best_cost"])
    plain = colony.solve(problem, seed=11)   # a traced run is the same run
    assert np.array_equal(r.path, plain.path) and r.cost == plain.cost
    for key, values in plain.history.items():
        np.testing.assert_array_equal(r.history[key], values)
    # initial pheromone: tau_max of the lower bound with bounds, Q / W_lb without
    w_lb = problem.cost.lower_bound(problem.start, problem.goal, problem.grid.cell_size)
    dense0, bg0 = as_dense(calls[0]["pre"])
    assert dense0 == {}
    if colony.bounds is not None:
        assert bg0 == pytest.approx(colony.global_update.q / ((1 - colony.global_update.rho)
                                                              * w_lb))
    else:
        assert bg0 == pytest.approx(colony.global_update.q / w_lb)
    best = [math.inf, None, None, 0]
    for t, call in enumerate(calls):
        # without a local update the ants only read the pheromone, so the global update
        # starts from the state before the iteration
        exp, exp_bg, lo, hi = reference_step(call["pre"], call, colony, problem, best)
        assert r.history["best_cost"][t] == pytest.approx(best[0]) or \
            (math.isnan(r.history["best_cost"][t]) and best[0] == math.inf)
        if lo is not None:
            assert r.history["tau_min"][t] == pytest.approx(lo, rel=1e-12)
            assert r.history["tau_max"][t] == pytest.approx(hi, rel=1e-12)
        else:
            vals = [exp_bg] + [float(v) for row in exp.values() for v in row]
            assert r.history["tau_min"][t] == pytest.approx(min(vals), rel=1e-12)
            assert r.history["tau_max"][t] == pytest.approx(max(vals), rel=1e-12)
        got, got_bg = call["post"]
        assert got_bg == pytest.approx(exp_bg, rel=1e-12), f"background after iteration {t+1}"
        for u in set(got) | set(exp):
            want = exp.get(u, np.full(26, exp_bg))
            have = got.get(u, np.full(26, got_bg))
            np.testing.assert_allclose(have, want, rtol=1e-12, err_msg=f"cell {u}, it {t+1}")
        if t + 1 < len(calls):   # the next call starts where this one ended
            nxt, nxt_bg = calls[t + 1]["pre"]
            assert nxt_bg == got_bg and nxt.keys() == got.keys()


# ================================================================== hand computations
def test_local_update_eq_6_then_global_update_on_a_forced_corridor():
    # 5 cells in a row: the only tour is the straight one, W = 4, every edge crossed once
    problem = corridor(5)
    tau0, local_tau0, xi, rho, q = 10.0, 30.0, 0.1, 0.5, 100.0
    colony = preset("ant_system", ants=1, iterations=1, tau0=tau0, rho=rho, q=q,
                    xi=xi, local_tau0=local_tau0)
    r = colony.solve(problem, seed=0)
    assert r.cost == 4.0
    on_path = rho * ((1 - xi) * tau0 + xi * local_tau0) + q / 4.0   # eq. 6, then eqs. 7 + 9
    off_path = rho * tau0                                             # eq. 7 only
    assert r.history["tau_max"][0] == pytest.approx(on_path)
    assert r.history["tau_min"][0] == pytest.approx(off_path)


def test_max_min_bounds_by_hand_on_a_forced_corridor():
    problem = corridor(5)                       # best W = 4 with n = 4 moves
    r = preset("paper", ants=2, iterations=2).solve(problem, seed=0)
    tau_max = 100.0 / ((1 - 0.3) * 4.0)
    p = 0.05 ** (1 / 4)
    tau_min = tau_max * (1 - p) / ((5.0 - 1) * p)
    np.testing.assert_allclose(r.history["tau_max"], [tau_max, tau_max])
    np.testing.assert_allclose(r.history["tau_min"], [tau_min, tau_min])
    assert MaxMinBounds().tau_max(100.0, 0.3, 4.0) == pytest.approx(tau_max)
    assert MaxMinBounds().tau_min(tau_max, 4) == pytest.approx(tau_min)


def test_deposit_scales_with_the_unit_of_length():
    # same map in cells of 0.5 m: eta, W and Q/W all change by exact powers of two, so the
    # same seed must give the same tour in cells (eq. 4 is unit-free)
    occ = np.zeros((6, 6, 3), bool)
    occ[2:4, 1:5, :2] = True
    paths = []
    for cs in (1.0, 0.5):
        problem = ap.Problem(ap.VoxelGrid(occ, cell_size=cs), (0, 0, 0), (5, 5, 1))
        r = preset("ant_system", ants=5, iterations=4).solve(problem, seed=3)
        paths.append((r.path.tolist(), r.cost / cs))
    assert paths[0][0] == paths[1][0]
    assert paths[0][1] == pytest.approx(paths[1][1])


# ================================================================== local search
def test_local_search_never_worsens_the_iteration_best():
    r, calls = traced(preset("paper_ls", ants=6, iterations=6), lab("case2"), 5)
    for t, call in enumerate(calls):
        ok = call["reached"]
        if ok.any():
            assert r.history["iteration_best_cost"][t] <= call["costs"][ok].min() + 1e-12
    ap.validate_path(r.problem, r.path, r.cost)
    assert r.cost >= ap.AStar().solve(r.problem).cost - 1e-9


# ================================================================== reproducibility
_CHILD = """
import json, sys, numpy as np, antpath as ap
from antpath.colony.presets import preset
scene = ap.io.load_scene("lab")
problem = ap.Problem(scene.grid, *scene.pairs["case2"])
r = preset(sys.argv[1], ants=7, iterations=9).solve(problem, seed=2024)
print(json.dumps({"path": r.path.tolist(), "cost": r.cost.hex(), "params": r.params,
                  "history": {k: [float(x).hex() for x in v] for k, v in r.history.items()}}))
"""


@pytest.mark.parametrize("name", ["paper", "ant_colony_system"])
def test_same_seed_same_bits_in_a_fresh_process(name):
    r = preset(name, ants=7, iterations=9).solve(lab("case2"), seed=2024)
    here = {"path": r.path.tolist(), "cost": r.cost.hex(), "params": r.params,
            "history": {k: [float(x).hex() for x in v] for k, v in r.history.items()}}
    out = subprocess.run([sys.executable, "-c", _CHILD, name], capture_output=True, text=True,
                         check=True, timeout=120).stdout
    assert json.loads(out) == json.loads(json.dumps(here))


def test_history_and_params_are_the_same_for_the_same_seed_with_every_rule_on():
    colony = preset("max_min_ant_system", ants=5, iterations=7, xi=0.2, q0=0.3,
                    local_search_radius=1, dead_end="discard")
    a, b = colony.solve(lab(), seed=9), colony.solve(lab(), seed=9)
    assert a.params == b.params and a.path.tolist() == b.path.tolist() and a.cost == b.cost
    for k in a.history:
        np.testing.assert_array_equal(a.history[k], b.history[k])


# ================================================================== edge cases
@pytest.mark.parametrize("name", ["paper", "ant_system", "ant_colony_system", "paper_ls"])
@pytest.mark.parametrize("corner", ["strict", "loose"])
def test_a_column_grid_and_a_goal_next_door(name, corner):
    # (1, 1, N): only vertical moves exist
    problem = ap.Problem(ap.VoxelGrid(np.zeros((1, 1, 6), bool), cell_size=0.5), (0, 0, 5),
                         (0, 0, 0), cost=ap.CostModel(3.0, climb="abs"), corner=corner)
    r = preset(name, ants=3, iterations=2).solve(problem, seed=1)
    assert r.solved and r.cost == pytest.approx(5 * 0.5 * (1 + 3.0))
    ap.validate_path(problem, r.path, r.cost)
    # a diagonal goal next door: one move, whatever the other ants see
    problem = ap.Problem(ap.VoxelGrid(np.zeros((3, 3, 3), bool)), (1, 1, 1), (2, 2, 2),
                         corner=corner)
    r = preset(name, ants=4, iterations=3, q0=0.0).solve(problem, seed=2)
    assert r.path.tolist() == [[1, 1, 1], [2, 2, 2]]
    assert np.all(r.history["n_reached"] == 4)


def test_backtracking_reaches_every_reachable_goal_within_the_default_cap():
    # a depth-first walk with backtracking needs at most 2 * (free cells) steps; that cap
    # holds until a tour has arrived (then Construction.cap_factor bounds the walks)
    rng = np.random.default_rng(4)
    for _ in range(15):
        occ = rng.random((5, 5, 3)) < 0.35
        free = np.argwhere(~occ)
        i, j = rng.choice(len(free), 2, replace=False)
        problem = ap.Problem(ap.VoxelGrid(occ), tuple(free[i]), tuple(free[j]))
        exact = ap.AStar().solve(problem)
        r = preset("ant_system", ants=4, iterations=2).solve(problem, seed=0)
        if exact.solved:
            assert r.history["n_reached"][0] == 4
            assert np.all(preset("ant_system", ants=4, iterations=2, cap_factor=None)
                          .solve(problem, seed=0).history["n_reached"] == 4)
            assert r.cost >= exact.cost - 1e-9
        else:
            assert r.status == "not_found" and np.all(r.history["n_reached"] == 0)


def test_reinitialisation_drops_every_pheromone_row():
    # reinit after every stagnant iteration: a last iteration without improvement leaves none
    r = preset("max_min_ant_system", ants=3, iterations=30, reinit_after=1) \
        .solve(corridor(6), seed=0)
    assert r.stats["best_iteration"] == 1 and r.stats["pheromone_rows"] == 0


# ================================================================== parameter validation
def test_non_numeric_tau0_is_an_invalid_parameter():
    with pytest.raises(InvalidParameterError):
        AntColony(tau0="x")


def test_numpy_integers_are_whole_numbers():
    assert StopRule(iterations=np.int64(5), patience=np.int32(2)).iterations == 5
    assert preset("paper", iterations=np.int64(5), max_steps=np.int64(40)) \
        .get_params()["iterations"] == 5


def test_turning_a_rule_off_is_not_overridden_by_its_parameter():
    try:
        colony = preset("paper", bounds=False, p_best=0.1)
    except InvalidParameterError:
        return  # a contradiction reported is fine too
    assert colony.bounds is None


@pytest.mark.parametrize("switch", [{"bounds": "no"}, {"local_update": "off"},
                                    {"local_search": 1.5}])
def test_rule_switches_must_be_booleans(switch):
    with pytest.raises(InvalidParameterError):
        preset("paper", **switch)


@pytest.mark.parametrize("bad", [{"problem": "lab"}, {"callback": 5}])
def test_solve_rejects_bad_arguments_clearly(bad):
    args = {"problem": corridor(4), "callback": None, **bad}
    with pytest.raises(InvalidParameterError):
        preset("paper", ants=2, iterations=2).solve(args["problem"], seed=0,
                                                    callback=args["callback"])


def test_transition_and_rules_validate_on_their_own():
    for build in (lambda: Transition(q0=2), lambda: LocalUpdate(xi=0),
                  lambda: MaxMinBounds(p_best=0), lambda: StopRule(iterations=0)):
        with pytest.raises(InvalidParameterError):
            build()


# ================================================================== numerics of eq. 4
@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_large_beta_still_prefers_the_cell_nearest_the_goal():
    problem = ap.Problem(ap.VoxelGrid(np.zeros((12, 3, 1), bool), cell_size=0.1), (0, 1, 0),
                         (11, 1, 0))
    r = preset("paper", ants=1, iterations=1, q0=1.0, beta=1000.0).solve(problem, seed=0)
    assert r.cost == pytest.approx(1.1)   # greedy on uniform pheromone: straight to the goal


# ================================================================== tabu bookkeeping
def test_tabu_holds_for_every_stamp_a_long_run_reaches():
    problem = ap.Problem(ap.VoxelGrid(np.zeros((6, 6, 1), bool)), (0, 0, 0), (5, 5, 0))
    n = problem.blocked.shape[0]
    rule = _kernels.TourRule(alpha=1.0, eta_pow_by_d2=eta_pow_table(problem.grid.shape, 1.0, 0.0),
                             log_weights=False, q0=0.0, max_steps=199, backtrack=True,
                             local_xi=0.0, local_tau0=0.0)
    size = _kernels.tabu_size(200)
    stamps = np.zeros(size, np.int64)
    for stamp in (1, 2**31 + 3, 2**40):   # stamps of one run never repeat, nor wrap
        cells, dirs = np.empty(200, np.int64), np.empty(200, np.int64)
        workspace = _kernels.Workspace(np.empty(size, np.int64), stamps,
                                       np.zeros(n, np.uint32), cells, dirs,
                                       np.empty(26, np.int64), np.empty(26))
        top, ok, _, _, _ = _kernels.walk_ant(problem.tables, _kernels.new_pheromone(1.0), rule,
                                             workspace, 199, stamp, np.uint64(7), None)
        assert ok
        assert len(set(cells[:top].tolist())) == top, f"revisits with stamp {stamp}"


# ================================================================== step cap
def test_default_step_cap_lets_an_ant_through_a_long_corridor():
    occ = np.zeros((700, 3, 1), bool)
    occ[:699, 1, 0] = True       # a wall between two rows, open only at the far end
    problem = ap.Problem(ap.VoxelGrid(occ), (0, 0, 0), (0, 2, 0))
    assert ap.AStar().solve(problem).cost == 1400.0
    r = preset("paper", ants=2, iterations=2).solve(problem, seed=0)
    assert r.solved and r.cost == 1400.0
