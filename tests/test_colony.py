"""The colony's rules on tiny arrays, its presets, stop criteria and statistics."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import antpath as ap
from antpath import _kernels
from antpath._kernels.colony import _make_tabu
from antpath.colony import AntColony, eta_pow_table
from antpath.colony.presets import preset
from antpath.errors import InvalidParameterError
from antpath.problem import MOVES

SHARED = Path(__file__).resolve().parents[2] / "shared" / "benchmarks" / "movingai3d"


def open_problem(shape=(6, 6, 1), start=(1, 1, 0), goal=(5, 4, 0), **kw):
    return ap.Problem(ap.VoxelGrid(np.zeros(shape, bool)), start, goal, **kw)


def weights_at(problem, cell, *, rows=None, alpha=1.0, beta=5.0, tabu_cells=()):
    """Run the kernel's candidate rule at ``cell``; return {neighbour: weight}."""
    n = problem.blocked.shape[0]
    u = problem.to_flat(cell)
    pheromone = _kernels.new_pheromone(1.0)
    if rows is not None:
        pheromone, r = _kernels.ensure_row(pheromone, u)
        pheromone.rows[r] = np.asarray(rows, float).reshape(26)
    dirs = np.empty(26, np.int64)
    w = np.empty(26)
    rule = _kernels.TourRule(
        alpha=alpha, eta_pow_by_d2=eta_pow_table(problem.grid.shape, problem.grid.cell_size,
                                                 beta),
        log_weights=False, q0=0.0, max_steps=1, backtrack=True, local_xi=0.0, local_tau0=0.0)
    size = _kernels.tabu_size(64)
    workspace = _kernels.Workspace(
        tabu_cells=np.empty(size, np.int64), tabu_stamps=np.zeros(size, np.int64),
        move_mask=np.zeros(n, np.uint32), cells=np.empty(1, np.int64),
        dirs=np.empty(1, np.int64), moves=np.empty(26, np.int64), weights=np.empty(26))
    for c in tabu_cells:
        _make_tabu(workspace, problem.to_flat(c), 1)
    t = problem.tables
    at = (u % t.px, (u // t.px) % (t.pxy // t.px), u // t.pxy)
    goal_at = (t.goal % t.px, (t.goal // t.px) % (t.pxy // t.px), t.goal // t.pxy)
    count = _kernels.candidate_weights(t, pheromone, rule, workspace, u, at, goal_at, 1, dirs,
                                       w, None)
    return count, {tuple(int(v) for v in np.add(cell, MOVES[d])): w[i]
                   for i, d in enumerate(dirs[:max(count, 0)])}


# ------------------------------------------------------------------ formula 4
def test_formula_4_probabilities_match_a_hand_computation():
    problem = open_problem()
    cell, goal = (1, 1, 0), np.array([5, 4, 0])
    rows = np.linspace(0.5, 3.0, 26)           # a different pheromone on every move
    tabu = [(2, 2, 0)]
    count, weights = weights_at(problem, cell, rows=rows, alpha=2.0, beta=3.0,
                                tabu_cells=tabu)
    # by hand: the 8 planar neighbours of (1,1,0) minus the tabu one; z moves leave the grid
    expected = {}
    for d, move in enumerate(MOVES):
        j = tuple(int(v) for v in np.add(cell, move))
        if move[2] != 0 or j in tabu:
            continue
        dist = math.dist(j, goal)
        expected[j] = rows[d] ** 2.0 * (1.0 / dist) ** 3.0
    assert count == len(expected) == 7
    assert weights.keys() == expected.keys()
    total_k, total_e = sum(weights.values()), sum(expected.values())
    probs = {j: w / total_k for j, w in weights.items()}
    assert math.isclose(sum(probs.values()), 1.0, rel_tol=1e-12)
    for j, w in expected.items():
        assert math.isclose(probs[j], w / total_e, rel_tol=1e-12), j


def test_roulette_draws_follow_formula_4():
    w = np.array([1.0, 2.0, 3.0, 4.0])
    counts = np.zeros(4)
    for s in range(20000):
        i, _ = _kernels.choose(w, 4, 0.0, np.uint64(s * 7919 + 1))
        counts[i] += 1
    expected = 20000 * w / w.sum()
    # each count within 5 standard deviations of its binomial mean
    sd = np.sqrt(expected * (1 - w / w.sum()))
    assert np.all(np.abs(counts - expected) < 5 * sd), counts


def test_q0_one_is_greedy_and_zero_weights_fall_back_to_uniform():
    w = np.array([0.3, 5.0, 0.2, 4.9])
    for s in range(200):
        assert _kernels.choose(w, 4, 1.0, np.uint64(s))[0] == 1
    zeros = np.zeros(3)
    picks = {_kernels.choose(zeros, 3, 0.0, np.uint64(s))[0] for s in range(100)}
    assert picks == {0, 1, 2}


def test_goal_next_door_is_taken():
    problem = open_problem(start=(1, 1, 0), goal=(2, 2, 0))
    count, _ = weights_at(problem, (1, 1, 0))
    d = int(np.flatnonzero((MOVES == (1, 1, 0)).all(axis=1))[0])
    assert count == -1 - d


def test_greedy_colony_walks_straight_to_the_goal():
    problem = open_problem(shape=(7, 7, 7), start=(0, 0, 0), goal=(6, 4, 2))
    colony = preset("paper", ants=3, iterations=2, q0=1.0)
    result = colony.solve(problem, seed=5)
    # with uniform pheromone the greedy move is always the neighbour nearest the goal
    cell = np.array([0, 0, 0])
    expected = [tuple(cell)]
    while tuple(cell) != (6, 4, 2):
        nxt = min((cell + m for m in MOVES), key=lambda c: math.dist(c, (6, 4, 2)))
        cell = nxt
        expected.append(tuple(int(v) for v in cell))
    assert [tuple(c) for c in result.path.tolist()] == expected


# ------------------------------------------------------------------ formulas 7-9, MMAS
def test_evaporation_deposit_and_clamp_kernels():
    pheromone, r = _kernels.ensure_row(_kernels.new_pheromone(2.0), 4)
    rows, nrows = pheromone.rows, pheromone.nrows
    assert nrows == 1 and _kernels.row_of(pheromone, 4) == 0 and np.all(rows[0] == 2.0)
    rows[0, 3] = 6.0
    _kernels.evaporate(rows, nrows, 0.3)
    assert rows[0, 3] == pytest.approx(1.8) and rows[0, 0] == pytest.approx(0.6)
    # deposit on a 3-cell path 4 -> 7 -> 9 through moves 3 and 5; cell 7 gets a new row
    # ant-quantity (model 1) adds Q / w_ij: w = 2 on move 3 and 1 on move 5 give 10 and 20
    move_costs = np.ones(26)
    move_costs[3] = 2.0
    pheromone = _kernels.deposit(pheromone._replace(background=0.5),
                                 np.array([4, 7, 9]), np.array([3, 5]), 0, 3, 1, 20.0, 0.0,
                                 move_costs)
    rows, nrows = pheromone.rows, pheromone.nrows
    assert nrows == 2 and _kernels.row_of(pheromone, 7) == 1
    assert _kernels.row_of(pheromone, 9) == -1
    assert rows[0, 3] == pytest.approx(11.8)
    assert rows[1, 5] == pytest.approx(20.5) and rows[1, 0] == 0.5
    _kernels.clamp(rows, nrows, 1.0, 12.0)
    assert rows[0, 3] == pytest.approx(11.8) and rows[1, 5] == 12.0 and rows[1, 0] == 1.0


def _general_update(pheromone, tour, move_costs, rho, model, q, lo, hi):
    """The global update the long way, in Python over the kernels: evaporate every stored
    edge and the background, deposit the tour's edges, clamp everything."""
    index, row_cells, rows, nrows, background = pheromone
    _kernels.evaporate(rows, nrows, rho)
    pheromone = _kernels.Pheromone(index, row_cells, rows, nrows, background * rho)
    cells, dirs, offsets, _, costs = tour
    pheromone = _kernels.deposit(pheromone, cells, dirs, 0, offsets[1], model, q, costs[0],
                                 move_costs)
    index, row_cells, rows, nrows, background = pheromone
    _kernels.clamp(rows, nrows, lo, hi)
    background = lo if background < lo else hi if background > hi else background
    return _kernels.Pheromone(index, row_cells, rows, nrows, background)


def test_the_one_pass_update_is_the_general_one_bit_for_bit():
    """A bounded run's one-tour global update (one pass over the store) leaves every bit
    of the store as evaporate, deposit and clamp do: rows old and new, a tour that crosses
    an edge twice (the general way taken), bounds the wrong way round, every model."""
    rng = np.random.default_rng(7)

    def copy(ph):
        return _kernels.Pheromone(ph.index.copy(), ph.row_cells.copy(), ph.rows.copy(),
                                  ph.nrows, ph.background)
    for trial in range(200):
        ph = _kernels.reset_rows(_kernels.new_pheromone(rng.uniform(0.01, 5)),
                                 rng.integers(0, 3000, rng.integers(0, 1500)), 1.0)
        ph.rows[:ph.nrows] = rng.uniform(0, 5, (ph.nrows, 26))
        n = int(rng.integers(0, 40))
        cells = rng.choice(4000, n, replace=False).astype(np.int64)
        dirs = rng.integers(0, 26, n).astype(np.int64)
        if trial % 5 == 0 and n > 4:
            cells[n // 2], dirs[n // 2] = cells[1], dirs[1]   # an edge crossed twice
        tour = _kernels.Tours(cells, dirs, np.array([0, n], np.int64), np.ones(1, bool),
                              np.array([rng.uniform(1, 100)]))
        move_costs = rng.uniform(0.5, 2, 26)
        rho, q, model = rng.uniform(0.5, 1.0), rng.uniform(0.1, 10), int(rng.integers(0, 3))
        lo, hi = sorted(rng.uniform(0, 5, 2))
        if trial % 7 == 0:
            lo, hi = hi, lo
        a = _kernels.global_update(copy(ph), tour, move_costs, rho, model, q, True, lo, hi)
        b = _general_update(copy(ph), tour, move_costs, rho, model, q, lo, hi)
        assert a.nrows == b.nrows and a.background == b.background
        assert np.array_equal(a.row_cells[:a.nrows], b.row_cells[:b.nrows])
        assert np.array_equal(a.rows[:a.nrows].view(np.int64), b.rows[:b.nrows].view(np.int64))


def test_the_best_so_far_never_worsens_and_bounds_the_iteration_best():
    # (the MAX-MIN bounds these costs set are checked against a reference and by hand in
    # test_colony_reference.py)
    scene = ap.io.load_scene("lab")
    problem = ap.Problem(scene.grid, *scene.pairs["case1"])
    r = preset("paper").solve(problem, seed=3)
    h = r.history
    assert np.all(np.diff(h["best_cost"]) <= 0)
    assert np.all(h["best_cost"] <= h["iteration_best_cost"] + 1e-12)
    assert np.all(h["mean_cost"] >= h["iteration_best_cost"] - 1e-12)


# ------------------------------------------------------------------ presets and options
def test_paper_preset_holds_table_1():
    p = preset("paper").get_params()
    assert (p["ants"], p["iterations"], p["alpha"], p["beta"], p["rho"], p["q"], p["q0"]) == \
        (31, 50, 1.0, 5.0, 0.3, 100.0, 0.5)
    assert p["local_update"] is False and p["bounds"] is True
    assert p["depositors"] == "iteration_best" and p["deposit"] == "ant_cycle"
    s = preset("ant_system").get_params()
    assert s["depositors"] == "all" and s["bounds"] is False and s["q0"] == 0.0
    c = preset("ant_colony_system").get_params()
    assert c["local_update"] is True and c["xi"] == 0.1 and c["q0"] > 0


def test_params_round_trip_and_overrides():
    colony = preset("ant_colony_system", ants=9, xi=0.2, deposit="ant_quantity")
    again = AntColony().with_params(**{k: v for k, v in colony.get_params().items()})
    assert again.get_params() == colony.get_params()
    assert preset("paper", xi=0.3).get_params()["local_update"] is True
    assert preset("ant_colony_system", local_update=False).get_params()["xi"] is None


@pytest.mark.parametrize("bad", [
    {"rho": 1.0}, {"rho": 0.0}, {"rho": -0.1}, {"q0": 1.5}, {"q0": -0.1}, {"alpha": float("nan")},
    {"ants": 0}, {"iterations": 0}, {"q": 0}, {"q": math.nan}, {"xi": 1.0},
    {"deposit": "everything"}, {"depositors": "queen"}, {"dead_end": "teleport"},
    {"no_such": 1}, {"p_best": 1.0}, {"tau0": -1.0}, {"tau0": math.inf}, {"local_tau0": 0.0},
    {"beta": -1.0}, {"target_cost": -1.0}, {"time_limit": 0.0}, {"patience": 0},
    {"max_steps": 0}, {"branching": 1.0}, {"reinit_after": 0}, {"local_search_radius": -1},
    # whole numbers are whole: not fractions, floats, infinities or bools
    {"iterations": 2.5}, {"iterations": math.inf}, {"iterations": math.nan}, {"ants": 2.0},
    {"ants": True},
    # and bools are not numbers
    {"alpha": True}, {"q": True}, {"tau0": True}])
def test_nonsense_parameters_are_rejected(bad):
    with pytest.raises(InvalidParameterError):
        preset("paper", **bad)


@pytest.mark.parametrize("model", ["ant_cycle", "ant_quantity", "ant_density"])
@pytest.mark.parametrize("who", ["all", "iteration_best", "best_so_far"])
def test_every_deposit_model_and_depositor_runs(model, who):
    scene = ap.io.load_scene("lab")
    problem = ap.Problem(scene.grid, *scene.pairs["case2"])
    r = preset("ant_system", ants=6, iterations=5, deposit=model, depositors=who) \
        .solve(problem, seed=2)
    assert r.solved
    ap.validate_path(problem, r.path, r.cost)
    assert r.params["deposit"] == model and r.params["depositors"] == who


def test_stop_criteria():
    scene = ap.io.load_scene("lab")
    problem = ap.Problem(scene.grid, *scene.pairs["case2"])
    opt = ap.AStar().solve(problem).cost
    r = preset("paper", iterations=200, target_cost=opt).solve(problem, seed=0)
    assert r.stats["stop_reason"] == "target_cost" and r.cost == pytest.approx(opt)
    assert r.stats["iterations"] < 200
    r = preset("paper", iterations=200, patience=3).solve(problem, seed=0)
    assert r.stats["stop_reason"] == "patience"
    assert r.stats["iterations"] == r.stats["best_iteration"] + 3
    r = preset("paper", iterations=10**6, time_limit=1e-9).solve(problem, seed=0)
    assert r.stats["stop_reason"] == "time_limit" and r.stats["iterations"] == 1
    seen = []
    r = preset("paper").solve(problem, seed=0,
                              callback=lambda info: seen.append(info) or len(seen) == 4)
    assert r.stats["stop_reason"] == "callback" and r.stats["iterations"] == 4
    assert [i["iteration"] for i in seen] == [1, 2, 3, 4]
    assert len(r.history["best_cost"]) == 4


@pytest.mark.parametrize("stop, reason, length", [
    ({"patience": 1, "iterations": 40}, "patience", None),
    ({"target_cost": 1e9, "iterations": 40}, "target_cost", 1),
    ({"iterations": 3}, "iterations", 3),
])
def test_the_history_has_an_entry_per_iteration_whatever_stops_the_run(stop, reason, length):
    scene = ap.io.load_scene("lab")
    r = preset("paper", ants=4, **stop).solve(ap.Problem(scene.grid, *scene.pairs["case2"]),
                                              seed=3)
    assert r.stats["stop_reason"] == reason
    n = r.stats["iterations"]
    assert all(len(v) == n for v in r.history.values())
    if length is not None:
        assert n == length


def trap_problem():
    """A one-cell corridor whose end nearest the goal is closed; the way out is behind."""
    occ = np.zeros((9, 4, 1), bool)
    occ[:, 0, 0] = True        # south wall
    occ[1:, 2, 0] = True       # corridor wall, open only at x = 0
    return ap.Problem(ap.VoxelGrid(occ), (4, 1, 0), (8, 3, 0))


def test_dead_ends_backtrack_or_discard():
    problem = trap_problem()
    assert ap.AStar().solve(problem).solved
    greedy = {"ants": 4, "iterations": 3, "q0": 1.0}
    r = preset("paper", dead_end="discard", **greedy).solve(problem, seed=0)
    assert r.status == "not_found" and r.params["dead_end"] == "discard"
    r = preset("paper", dead_end="backtrack", **greedy).solve(problem, seed=0)
    assert r.solved and r.params["dead_end"] == "backtrack"
    ap.validate_path(problem, r.path, r.cost)


def test_discarded_ants_are_counted_and_never_deposit():
    problem = trap_problem()
    r = preset("ant_system", ants=5, iterations=3, q0=1.0, dead_end="discard") \
        .solve(problem, seed=0)
    assert r.status == "not_found"
    np.testing.assert_array_equal(r.history["n_reached"], [0, 0, 0])
    assert np.all(np.isnan(r.history["mean_cost"])) and r.stats["pheromone_rows"] == 0


def test_step_cap_ends_every_ant():
    problem = open_problem(start=(0, 0, 0), goal=(5, 5, 0))
    r = preset("paper", max_steps=2, iterations=3).solve(problem, seed=0)
    assert r.status == "not_found" and r.stats["max_steps"] == 2


def test_start_equal_goal():
    problem = open_problem(start=(2, 2, 0), goal=(2, 2, 0))
    r = preset("paper").solve(problem, seed=0)
    assert r.solved and r.cost == 0 and len(r.path) == 1


def test_seed_none_is_recorded_and_reproduces():
    scene = ap.io.load_scene("lab")
    problem = ap.Problem(scene.grid, *scene.pairs["case1"])
    a = preset("paper").solve(problem)
    b = preset("paper").solve(problem, seed=a.seed)
    assert isinstance(a.seed, int) and np.array_equal(a.path, b.path)
    np.testing.assert_array_equal(a.history["mean_cost"], b.history["mean_cost"])


@pytest.mark.skipif(not (SHARED / "Complex.3dmap").exists(), reason="Moving AI data absent")
def test_colony_memory_stays_small_on_complex():
    grid = ap.io.load_map(SHARED / "Complex.3dmap")
    sc = ap.io.load_scenarios(SHARED / "Complex.3dmap.3dscen")[1999]
    problem = ap.Problem(grid, sc.start, sc.goal, cost=ap.CostModel(0))
    r = preset("paper", ants=10, iterations=10).solve(problem, seed=0)
    assert r.solved and r.cost >= sc.optimal - 1e-6
    ap.validate_path(problem, r.path, r.cost)
    # pheromone rows exist only for cells on deposited paths, not for 7.8 M cells
    assert r.stats["pheromone_rows"] < 10 * 10 * len(r.path)


# ------------------------------------------------------------------ statistics (slow)
@pytest.mark.slow
@pytest.mark.parametrize("case", ["case1", "case2"])
def test_paper_reaches_the_optimum_in_95_percent_of_100_seeds(case):
    scene = ap.io.load_scene("lab")
    problem = ap.Problem(scene.grid, *scene.pairs[case])
    opt = ap.AStar().solve(problem).cost
    hits = 0
    for seed in range(100):
        r = preset("paper").solve(problem, seed=seed)
        ap.validate_path(problem, r.path, r.cost)
        assert r.cost >= opt - 1e-9
        hits += math.isclose(r.cost, opt, rel_tol=1e-9)
    assert hits >= 95, f"{hits}/100 seeds reached the optimum"


def _run_record(r):
    return (r.path.tolist(), r.cost, {k: v.tolist() for k, v in r.history.items()}, r.stats)


@pytest.mark.parametrize("name", ["paper", "paper_ls", "guided", "ant_colony_system"])
def test_the_result_is_the_same_for_any_number_of_threads(name):
    """Forced thread counts (1, 2, 3 -- more threads than cores included) and the automatic
    choice give the same run bit for bit: each tour depends on its ant's seed alone."""
    scene = ap.io.load_scene("lab")
    problem = ap.Problem(scene.grid, *scene.pairs["case2"])
    colony = preset(name, iterations=12)
    runs = [_run_record(colony.solve(problem, seed=3, threads=t)) for t in (None, 1, 2, 3)]
    assert runs[0] == runs[1] == runs[2] == runs[3]


def test_threads_change_nothing_on_a_large_map_with_long_iterations():
    """On a 40 x 40 x 10 map of random pillars the iterations are long enough to be shared
    out automatically when cores are free; forced counts give the same run."""
    rng = np.random.default_rng(7)
    occ = np.zeros((40, 40, 10), bool)
    for x, y in rng.integers(0, 40, size=(120, 2)):
        occ[x, y, : rng.integers(3, 10)] = True
    occ[0, 0, :] = occ[39, 39, :] = False
    problem = ap.Problem(ap.VoxelGrid(occ), (0, 0, 0), (39, 39, 0))
    colony = preset("paper", iterations=6)
    runs = [_run_record(colony.solve(problem, seed=11, threads=t)) for t in (None, 1, 2, 4)]
    assert runs[0] == runs[1] == runs[2] == runs[3]


@pytest.mark.parametrize("bad", [0, -1, 1.5, True, "2"])
def test_a_thread_count_that_is_not_a_positive_whole_number_is_refused(bad):
    scene = ap.io.load_scene("lab")
    problem = ap.Problem(scene.grid, *scene.pairs["case1"])
    with pytest.raises(ap.InvalidParameterError, match="threads"):
        preset("paper", iterations=2).solve(problem, seed=0, threads=bad)


def test_lab_walks_on_one_thread_and_a_long_iteration_on_the_free_cores(monkeypatch):
    """The automatic choice: lab's iterations are too short to share; a long one goes to the
    cores that are free, and to one thread when other programs hold them."""
    from antpath import _kernels, cores
    from antpath.colony import threads as colony_threads

    monkeypatch.setattr(_kernels, "worker_count", lambda ants: min(ants, 8))
    monkeypatch.setattr(cores, "usable_cores", lambda: 4)
    monkeypatch.setattr(cores, "SAMPLE_EVERY_S", 0.0)   # a fresh sample at every choice
    scene = ap.io.load_scene("lab")
    lab = ap.Problem(scene.grid, *scene.pairs["case1"])
    short = colony_threads.walkers(True, 31, colony_threads.prior_iteration_s(lab, 31), None)
    assert short.next() == 1
    long = colony_threads.walkers(True, 31, 0.0, None)
    long.measured(seconds=0.02, rounds=10, threads=1)   # 2 ms an iteration
    for others, threads in [(0, 4), (1, 3), (2.5, 2), (3, 1), (7, 1)]:
        monkeypatch.setattr(cores, "others_running", lambda o=others: o)
        long.next()                       # a load counts once seen twice in a row
        assert long.next() == threads
    monkeypatch.setattr(cores, "others_running", lambda: 0)
    long.next()
    monkeypatch.setattr(cores, "others_running", lambda: 3)   # a blip, seen once
    assert long.next() == 4
    monkeypatch.setattr(cores, "others_running", lambda: 0)
    assert colony_threads.walkers(False, 31, 1e9, None).next() == 1    # eq. 6: one by one
    assert colony_threads.walkers(True, 31, 0.0, 3).next() == 3        # forced
    assert colony_threads.walkers(True, 2, 0.0, 3).next() == 2         # at most one per ant


def test_the_load_is_sampled_at_most_every_sample_interval(monkeypatch):
    """A run with a callback makes a compiled call per iteration; the machine's load is not
    read at each of them."""
    from antpath import cores

    reads = []
    monkeypatch.setattr(cores, "others_running", lambda: reads.append(1) or 0.0)
    monkeypatch.setattr(cores, "usable_cores", lambda: 2)
    pace = cores.Pace(1e-4, lambda: 2, round_s=1.0)
    assert [pace.next() for _ in range(50)] == [2] * 50
    assert len(reads) < 50


# ------------------------------------------------------------------ eq. 6 after the walk
def test_local_update_after_the_walk_covers_every_crossed_edge_once_in_order():
    """The walk records the edges it crosses, backtracked ones included, and the local update
    (eq. 6) is applied to them after the walk: each edge once, so it gives the numbers of
    updating on the way (an ant never weighs an edge whose target it has visited)."""
    occ = np.zeros((7, 5, 1), bool)
    occ[1:6, 1, 0] = True          # a wall with a dead-end pocket below it
    occ[5, 2:5, 0] = True
    problem = ap.Problem(ap.VoxelGrid(occ), (0, 2, 0), (6, 2, 0), corner="strict")
    t = problem.tables
    rule = _kernels.TourRule(
        alpha=1.0, eta_pow_by_d2=eta_pow_table(problem.grid.shape, 1.0, 5.0),
        log_weights=False, q0=0.0, max_steps=500, backtrack=True, local_xi=0.2,
        local_tau0=7.0)
    size = _kernels.tabu_size(64, problem.blocked.shape[0])
    backtracked = 0
    for seed in range(200):
        ws = _kernels.Workspace(
            tabu_cells=np.empty(size, np.int64), tabu_stamps=np.zeros(size, np.int64),
            move_mask=np.zeros(problem.blocked.shape[0], np.uint32),
            cells=np.empty(64, np.int64), dirs=np.empty(64, np.int64),
            moves=np.empty(26, np.int64), weights=np.empty(26),
            crossed=np.empty(500, np.int64))
        n, ok, _, steps, n_crossed = _kernels.walk_one(
            t, _kernels.new_pheromone(3.0), rule, ws, 500, 1, np.uint64(seed + 1), None)
        assert ok
        crossed = ws.crossed[:n_crossed]
        edges = [(int(c) >> 5, int(c) & 31) for c in crossed]
        assert len(set(edges)) == len(edges)              # each edge at most once
        assert 2 * n_crossed - steps == n - 1             # forward moves minus pops
        path = list(zip(ws.cells[:n - 1].tolist(), ws.dirs[:n - 1].tolist(), strict=True))
        it = iter(edges)
        assert all(e in it for e in path)                 # the path, in order, among them
        backtracked += n_crossed > n - 1
        store = _kernels.local_update(_kernels.new_pheromone(3.0), rule, crossed, n_crossed)
        for u, d in edges:
            r = _kernels.row_of(store, u)
            assert store.rows[r, d] == (1 - 0.2) * 3.0 + 0.2 * 7.0
        assert store.nrows == len({u for u, _ in edges})
    assert backtracked > 0  # the pocket made some ants step back


def test_a_tabu_set_with_a_slot_per_cell_gives_the_hash_sets_runs(monkeypatch):
    """Small maps get a tabu set with a slot per cell; it is the same set as the hashed one,
    so the runs are the same bit for bit."""
    from antpath._kernels import colony as kernels
    scene = ap.io.load_scene("lab")
    problem = ap.Problem(scene.grid, *scene.pairs["case2"], cost=ap.CostModel(climb_weight=1.0))
    assert kernels.tabu_size(64, problem.blocked.shape[0]) >= problem.blocked.shape[0]
    colonies = [preset("paper", iterations=8), preset("ant_colony_system", iterations=8)]
    direct = [c.solve(problem, seed=s) for c in colonies for s in range(4)]
    monkeypatch.setattr(kernels, "DIRECT_TABU_CELLS", 0)
    assert kernels.tabu_size(64, problem.blocked.shape[0]) < problem.blocked.shape[0]
    hashed = [c.solve(problem, seed=s) for c in colonies for s in range(4)]
    for a, b in zip(direct, hashed, strict=True):
        assert a.cost == b.cost and np.array_equal(a.path, b.path)
        for key in a.history:
            np.testing.assert_array_equal(a.history[key], b.history[key])
