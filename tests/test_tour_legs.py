"""The tour's leg strategies: A* per pair, candidate legs with lazy exact
evaluation and the automatic choice give the exact costs of the multi-target Dijkstra
matrix; the sliced searches are the same searches; a time limit and a stop end them."""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
import pytest

from antpath import (
    CostModel,
    InvalidProblemError,
    Space,
    VoxelGrid,
    _kernels,
    validate_path,
)
from antpath.space import KeptArrays
from antpath.tour import leg_matrix, leg_search, plan_tour
from antpath.tour.leg_search import (
    Job,
    LegTimeLimit,
    _Workspace,
    abandon,
    begin_search,
    octile_bounds,
    run_jobs,
)
from antpath.tour.legs import STRATEGIES, LegMatrix
from antpath.tour.order import sequence_cost
from helpers import interrupt_after, run

SHARED = Path(__file__).resolve().parents[2] / "shared" / "benchmarks" / "movingai3d"
needs_complex = pytest.mark.skipif(not (SHARED / "Complex.3dmap").is_file(),
                                   reason="needs ../shared/benchmarks/movingai3d")


def random_instance(seed, n, shape=(11, 9, 4), density=0.3):
    """A random map and ``n`` distinct free cells of its largest reachable part."""
    rng = np.random.default_rng(seed)
    occ = rng.random(shape) < density
    free = np.argwhere(~occ)
    pick = free[rng.choice(len(free), min(n, len(free)), replace=False)]
    return VoxelGrid(occ, name=f"random{seed}"), pick


def reachable(grid, cells, cost, corner):
    """The cells that the first can reach (an oracle run of the old Dijkstra row)."""
    p = Space(grid, cost=cost, corner=corner)
    flat = p.to_flat(cells).reshape(-1)
    targets, where = np.unique(flat, return_inverse=True)
    n = p.blocked.shape[0]
    dist, _ = _kernels.dijkstra_to_targets(p.tables(int(flat[0]), int(flat[0])), targets,
                                           np.zeros(n, np.uint8), np.empty(n))
    return cells[np.isfinite(dist[where.reshape(-1)])]


COSTS = [CostModel(climb_weight=0.0), CostModel(climb_weight=1.5),
         CostModel(climb_weight=2.0, climb="abs")]


@pytest.mark.parametrize("corner", ["strict", "loose"])
@pytest.mark.parametrize("cost", COSTS, ids=["k0", "k1.5-ascent", "k2-abs"])
def test_every_strategy_gives_the_dijkstra_matrix_on_random_maps(corner, cost):
    checked = 0
    for seed in range(12):
        g, cells = random_instance(seed, 14)
        cells = reachable(g, cells, cost, corner)
        if len(cells) < 3:
            continue
        names = [f"w{i}" for i in range(len(cells))]
        base = Space(g, cost=cost, corner=corner)
        ref = leg_matrix(base, cells, names, strategy="dijkstra", workers=2)
        assert ref.complete and ref.strategy == "dijkstra"
        for strategy in ("astar", "candidates", "auto"):
            m = leg_matrix(base, cells, names, strategy=strategy, workers=2,
                           candidates=3)
            assert m.requested == strategy and m.strategy in STRATEGIES[1:]
            e = m.exact
            np.testing.assert_allclose(m.costs[e], ref.costs[e], rtol=1e-12, atol=1e-12)
            # a leg not searched is a lower bound of the exact one
            assert np.all(m.costs[~e] <= ref.costs[~e] + 1e-12)
            if strategy == "astar":
                assert m.complete
        checked += 1
        if cost.climb_weight > 0 and cost.climb == "ascent" and len(set(cells[:, 2])) > 1:
            assert not ref.symmetric   # the asymmetric case is among these
    assert checked >= 8


def test_a_star_legs_need_one_search_per_pair_and_candidates_fewer():
    g, cells = random_instance(3, 16, shape=(14, 12, 4), density=0.15)
    cells = reachable(g, cells, COSTS[1], "strict")
    n = len(cells)
    base = Space(g, cost=COSTS[1])
    names = [str(i) for i in range(n)]
    assert leg_matrix(base, cells, names, strategy="astar").searches == n * (n - 1) // 2
    assert leg_matrix(base, cells, names, strategy="dijkstra").searches == n - 1
    m = leg_matrix(base, cells, names, strategy="candidates", candidates=3)
    assert m.searches <= 3 * n < n * (n - 1) // 2     # each node's 3 nearest, once a pair
    assert not m.complete and m.stats()["lower_bound_legs"] > 0


@pytest.mark.parametrize("budget", [1, 7, 1000])
def test_a_search_in_slices_is_the_same_search(budget):
    g, cells = random_instance(5, 10, shape=(12, 10, 5))
    cost = CostModel(climb_weight=1.0)
    p = Space(g, cost=cost)
    flat = p.to_flat(cells).reshape(-1)
    n = p.blocked.shape[0]
    state, gw = np.zeros(n, np.uint8), np.empty(n)
    targets = np.unique(flat[1:])
    tables = p.tables(int(flat[0]), int(targets[0]))
    want, want_exp = _kernels.dijkstra_to_targets(tables, targets, state, gw)
    ws = _Workspace(n)
    args = (g.cell_size, 1.0, False, False, targets, ws.state, ws.g)
    out, hf, hg, hn, touched, counters = begin_search(p, Job(int(flat[0]), targets, False), ws)
    calls = 0
    while not counters[5]:
        hf, hg, hn, touched = _kernels.search_slice(tables, *args, out, hf, hg, hn, touched,
                                                    counters, budget)
        calls += 1
    assert np.array_equal(out, want) and counters[3] == want_exp
    assert not ws.state.any()                    # left clean for the next search
    assert budget > 100 or calls > 10
    # an A* in slices, stopped half-way, leaves the workspace clean too
    tables = p.tables(int(flat[0]), int(flat[1]))
    one = np.array([flat[1]], np.int64)
    a = (g.cell_size, 1.0, False, True, one, ws.state, ws.g)
    out, hf, hg, hn, touched, counters = begin_search(p, Job(int(flat[0]), one, True), ws)
    hf, hg, hn, touched = _kernels.search_slice(tables, *a, out, hf, hg, hn, touched,
                                                counters, 2)
    assert ws.state.any() and not counters[5]
    abandon(ws.state, touched, counters)
    assert not ws.state.any()


def test_the_octile_bounds_are_those_the_kernels_steer_by():
    from antpath._kernels.grid import _lower_bound
    g, cells = random_instance(8, 12, shape=(13, 11, 6))
    for cost in COSTS:
        p = Space(g, cost=cost)
        flat = p.to_flat(cells).reshape(-1)
        b = octile_bounds(p, flat[:, None], flat[None, :])
        for i, (ax, ay, az) in enumerate(cells):
            for j, (bx, by, bz) in enumerate(cells):
                want = _lower_bound.py_func(ax - bx, ay - by, az - bz, bz - az, g.cell_size,
                                            cost.climb_weight, cost.climb == "abs")
                assert b[i, j] == want


def maze(n_walls=4, size=(21, 9, 1)):
    """Walls across x with one gap each, alternating ends: a serpentine."""
    occ = np.zeros(size, bool)
    for k in range(n_walls):
        x = 2 + 4 * k
        occ[x, :, :] = True
        occ[x, (size[1] - 1) if k % 2 == 0 else 0, :] = False
    return VoxelGrid(occ, name="maze")


def test_auto_chooses_from_the_map_and_the_waypoint_count():
    cost = CostModel(climb_weight=1.0)
    # an open map with few waypoints: A* for every pair
    open_map = VoxelGrid(np.zeros((30, 30, 6), bool), name="open")
    rng = np.random.default_rng(0)
    few = np.argwhere(~open_map.occupancy)[rng.choice(30 * 30 * 6, 6, replace=False)]
    base = Space(open_map, cost=cost)
    m = leg_matrix(base, few, [str(i) for i in range(6)])
    assert m.strategy == "astar" and m.requested == "auto" and m.complete
    # many waypoints on an open map: candidate legs (the bounds are the legs there)
    many = np.argwhere(~open_map.occupancy)[rng.choice(30 * 30 * 6, 40, replace=False)]
    m = leg_matrix(base, many, [str(i) for i in range(40)])
    assert m.strategy == "candidates" and not m.complete
    assert m.probe["bound_tightness"] == pytest.approx(1.0)
    # a maze with waypoints along it: far from the bounds, A* sweeps the map: Dijkstra
    g = maze(n_walls=10, size=(41, 9, 1))
    cells = np.array([(4 * k, 4 * (k % 3), 0) for k in range(11)])   # one per corridor
    base = Space(g, cost=cost)
    m = leg_matrix(base, cells, [str(i) for i in range(len(cells))])
    assert m.strategy == "dijkstra" and m.complete
    assert m.probe["bound_tightness"] > 1.25


def test_candidate_tours_fly_exact_legs_and_match_the_full_matrix_under_held_karp():
    """Held-Karp on a matrix no larger than the exact one, whose tour flies exact legs
    only, is optimal for the exact matrix: the same cost as the full-matrix tour."""
    checked, relaxed = 0, 0
    for seed in range(6):
        g, cells = random_instance(40 + seed, 14, shape=(16, 12, 3), density=0.35)
        for cost in (CostModel(climb_weight=0.0), CostModel(climb_weight=1.0)):
            cells_ok = reachable(g, cells, cost, "strict")
            if len(cells_ok) < 13:
                continue
            full = plan_tour(g, cells_ok, cost=cost, legs="dijkstra")
            cand = plan_tour(g, cells_ok, cost=cost, legs="candidates")
            assert cand.flight.params["method"] == "held_karp"
            assert cand.flight.cost == pytest.approx(full.flight.cost, rel=1e-9)
            legs = cand.flight.stats["legs"]
            assert legs["strategy"] == "candidates" and legs["lower_bound_legs"] > 0
            seq = list(cand.order)                 # closed: from waypoint 0
            flown = list(zip(seq, seq[1:] + seq[:1], strict=True))
            assert all(cand.leg_exact[a, b] for a, b in flown)
            ref = full.leg_costs
            for (a, b), w in zip(flown, cand.legs, strict=True):
                assert w == pytest.approx(ref[a, b], rel=1e-9)
            assert cand.flight.cost == pytest.approx(sequence_cost(ref, seq, True), rel=1e-9)
            rec = cand.to_dict()
            assert np.array_equal(np.array(rec["leg_exact"]), cand.leg_exact)
            checked += 1
            relaxed += legs["lazy_rounds"] > 1
    assert checked >= 6 and relaxed >= 2   # some orders first flew a bound, searched again


def test_a_colony_tour_on_candidate_legs_is_valid_and_close_to_the_full_matrix():
    g = VoxelGrid(np.zeros((24, 20, 4), bool), name="open")
    occ = g.occupancy.copy()
    occ[8:16, 5:15, :3] = True
    g = VoxelGrid(occ, name="block")
    rng = np.random.default_rng(7)
    free = np.argwhere(~occ)
    cells = free[rng.choice(len(free), 30, replace=False)]
    full = plan_tour(g, cells, legs="astar", seed=1)
    cand = plan_tour(g, cells, legs="candidates", seed=1)
    c = cand.flight
    assert c.params["method"] == "colony" and c.stats["legs"]["lower_bound_legs"] > 0
    assert c.cost <= full.flight.cost * 1.005
    assert validate_path(c.problem, c.path, c.cost) == pytest.approx(c.cost)


@pytest.mark.parametrize("strategy", STRATEGIES)
def test_walled_in_waypoints_are_named_by_every_strategy(strategy):
    occ = np.zeros((8, 8, 2), bool)
    occ[4:7, 4:7, :] = True
    occ[5, 5, 0] = False   # a free cell sealed inside a block
    g = VoxelGrid(occ)
    cells = [(0, 0, 0), (7, 7, 1), (5, 5, 0), (0, 7, 0)] + [(1, k, 1) for k in range(7)]
    base = Space(g)
    with pytest.raises(InvalidProblemError, match=r"waypoint 2 \(5,5,0\) cannot be reached"):
        leg_matrix(base, cells, [f"waypoint {i}" for i in range(len(cells))],
                   strategy=strategy, candidates=2)


def big_open(shape=(60, 60, 40)):
    return VoxelGrid(np.zeros(shape, bool), name="big")


def test_a_deadline_stops_the_searches_between_slices():
    g = big_open()
    cells = [(0, 0, 0), (59, 59, 39), (0, 59, 0), (59, 0, 39), (30, 30, 20)]
    base = Space(g)
    flat = base.to_flat(np.array(cells)).reshape(-1)
    jobs = [Job(int(flat[i]), np.unique(flat[i + 1:]), False) for i in range(4)]
    t0 = time.perf_counter()
    with pytest.raises(LegTimeLimit, match="did not finish within the time limit"):
        run_jobs(base, jobs, workers=2, deadline=t0)
    done = []
    results, expanded = run_jobs(base, jobs, workers=2, progress=done.append)
    assert all(r is not None for r in results) and len(done) == 4 and expanded > 0


def test_the_threads_arrays_are_kept_clean_between_calls(monkeypatch):
    """The process keeps the leg threads' arrays for the next call (here on a small map,
    the size floor lowered): all zero again after a finished call and after a search
    stopped between two slices, giving the costs of fresh arrays; a failed search's arrays
    are not kept."""
    pool = KeptArrays()
    monkeypatch.setattr(leg_search, "KEPT_ARRAYS", pool)
    monkeypatch.setattr(pool, "MIN_CELLS", 0)
    monkeypatch.setattr(leg_search, "SLICE", 50)   # every search takes several slices
    g = big_open((30, 30, 20))
    cells = [(0, 0, 0), (29, 29, 19), (0, 29, 0), (29, 0, 19), (15, 15, 10)]
    kept = Space(g)
    flat = kept.to_flat(np.array(cells)).reshape(-1)
    jobs = [Job(int(flat[i]), np.unique(flat[i + 1:]), False) for i in range(4)]
    slices = []

    def stop_after_two():
        slices.append(1)
        return len(slices) > 2
    ws = _Workspace(arrays=pool.borrow(kept.blocked.shape[0]))
    with pytest.raises(leg_search._Stopped):
        leg_search._search(kept, jobs[0], ws, stop_after_two)
    assert len(slices) == 3 and not ws.state.any()   # abandoned mid-search, left clean
    pool.give_back(ws.arrays)
    first, _ = run_jobs(kept, jobs, workers=2)
    assert 1 <= len(pool.free) <= 2 and all(not w[0].any() for w in pool.free)
    again, _ = run_jobs(kept, jobs, workers=1)
    monkeypatch.setattr(pool, "MIN_CELLS", 1 << 40)   # nothing kept: fresh arrays
    fresh, _ = run_jobs(Space(g), jobs, workers=1)
    for a, b, c in zip(first, again, fresh, strict=True):
        assert np.array_equal(a, c) and np.array_equal(b, c)
    monkeypatch.setattr(pool, "MIN_CELLS", 0)
    before = len(pool.free)

    def fails(space, job, ws, should_stop):
        ws.state[job.source] = 1   # a search that stops half done, its arrays dirty
        raise RuntimeError("boom")
    monkeypatch.setattr(leg_search, "_search", fails)
    with pytest.raises(RuntimeError, match="boom"):
        run_jobs(kept, jobs[:1], workers=1)
    assert len(pool.free) == before - 1


def test_the_farthest_searches_are_claimed_first():
    g = big_open((30, 30, 20))
    sp = Space(g)
    flat = sp.to_flat(np.array([(0, 0, 0), (1, 0, 0), (29, 29, 19), (5, 0, 0)])).reshape(-1)
    near = Job(int(flat[0]), np.array([flat[1]], np.int64), True)
    far = Job(int(flat[0]), np.array([flat[2]], np.int64), True)
    row = Job(int(flat[1]), np.sort(flat[[0, 2, 3]]), False)  # its farthest target counts
    assert leg_search.longest_first(sp, [near, far, row]) in ([1, 2, 0], [2, 1, 0])
    assert leg_search.longest_first(sp, [near, row]) == [1, 0]


def test_plan_tour_time_limit_bounds_the_legs_and_progress_counts_them():
    g = big_open()
    rng = np.random.default_rng(2)
    cells = np.argwhere(~g.occupancy)[rng.choice(60 * 60 * 40, 12, replace=False)]
    with pytest.raises(LegTimeLimit):
        plan_tour(g, cells, legs="dijkstra", time_limit=1e-3)
    seen = []
    t = plan_tour(g, cells, legs="astar", progress=lambda d, n: seen.append((d, n)))
    assert seen[-1] == (66, 66) == (t.flight.stats["legs"]["searches"],) * 2
    assert [d for d, _ in seen] == sorted(d for d, _ in seen)


def test_cli_tour_legs_option_and_record(tmp_path, capsys):
    out = tmp_path / "t.json"
    wps = ["0,0,0", "7,1,0", "2,6,1", "1,9,0", "9,2,2", "4,4,3"]
    args = [a for w in wps for a in ("--waypoint", w)]
    costs = {}
    for legs in STRATEGIES:
        code, stdout, err = run(capsys, "tour", "lab", *args, "--legs", legs, "--out", out)
        assert code == 0 and err == "", err      # no progress bar off a terminal
        rec = json.loads(out.read_text())
        assert rec["stats"]["legs"]["requested"] == legs
        assert rec["stats"]["legs"]["strategy"] in STRATEGIES[1:]
        assert f"legs: {rec['stats']['legs']['strategy']}" in stdout
        assert np.array(rec["leg_exact"]).all()     # 6 waypoints: every leg is a candidate
        costs[legs] = rec["cost"]
    assert max(costs.values()) == pytest.approx(min(costs.values()), rel=1e-12)
    code, _, err = run(capsys, "tour", "lab", *args, "--legs", "bfs")
    assert code == 2 and err.count("\n") == 1 and "--legs" in err


def test_cli_tour_time_limit_too_short_for_the_legs_is_one_line(tmp_path, capsys):
    m = tmp_path / "big.npy"
    np.save(m, np.zeros((60, 60, 40), bool))
    rng = np.random.default_rng(3)
    wps = np.argwhere(np.ones((60, 60, 40), bool))[rng.choice(144000, 12, replace=False)]
    args = [a for w in wps for a in ("--waypoint", ",".join(map(str, w)))]
    out = tmp_path / "t.json"
    code, _, err = run(capsys, "tour", m, *args, "--legs", "dijkstra", "--time-limit",
                       "0.001", "--out", out)
    assert code == 2 and err.count("\n") == 1, err
    assert "time limit" in err and not out.exists()


def test_leg_matrix_refuses_an_unknown_strategy():
    g = big_open((4, 4, 2))
    with pytest.raises(ValueError, match="leg strategy"):
        leg_matrix(Space(g), [(0, 0, 0), (3, 3, 1)], ["a", "b"],
                   strategy="bfs")
    assert LegMatrix  # the class is public in the module


@needs_complex
def test_sigint_during_the_leg_searches_exits_130_within_a_second(tmp_path):
    rng = np.random.default_rng(4)
    csv = tmp_path / "w.csv"
    # free cells of Complex drawn as the benchmark does are not needed: any 30 cells the
    # Dijkstra rows must sweep the map for; inside obstacles they are refused at once, so
    # use the map's own free cells
    from antpath.io.maps import load_scene
    g = load_scene(str(SHARED / "Complex.3dmap")).grid
    free = np.argwhere(~g.occupancy)
    csv.write_text("\n".join(",".join(map(str, c))
                             for c in free[rng.choice(len(free), 30, replace=False)]) + "\n")
    out = tmp_path / "t.json"
    # the contract's second, with slack for a shared machine (at load 7 on 2 cores the
    # exit once took 1.55 s, the searches' own threads competing for the cores); the
    # all-pairs legs of old held the exit for 27 s and more, so this still tells them apart
    interrupt_after(["tour", SHARED / "Complex.3dmap", "--waypoints", csv, "--legs",
                     "dijkstra", "--out", out, "--quiet"], out)


def test_a_tour_figure_on_a_big_grid_with_few_obstacles_draws_their_faces():
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    from antpath.viz.tour_plots import VOXELS_MAX_CELLS, plot_tour
    occ = np.zeros((80, 60, 50), bool)
    assert occ.size > VOXELS_MAX_CELLS
    occ[30:34, 20:40, 0:10] = True     # one block: 4 x 20 x 10 cells
    g = VoxelGrid(occ, name="sparse")
    t = plan_tour(g, [(0, 0, 0), (79, 59, 5), (10, 50, 20)], seed=0)
    fig = plot_tour(t.flight, t.stops, ["a", "b", "c", ""])
    ax3 = fig.axes[0]
    polys = [c for c in ax3.collections
             if isinstance(c, Poly3DCollection) and c.get_gid() == "obstacles"]
    assert len(polys) == 1
    # the block's surface: 2 (4*20 + 4*10 + 20*10) faces, none of the inner ones
    assert len(polys[0].get_facecolor()) == 2 * (4 * 20 + 4 * 10 + 20 * 10)


def test_the_progress_bar_follows_a_growing_total():
    from antpath.progress import Progress
    with Progress(0, "legs", enabled=True, unit="search") as bar:   # drawn after 1 s only
        bar.update_to(0, 45)
        bar.update_to(3, 45)
        bar.update_to(5, 60)   # lazy legs added searches
        assert bar.done == 5 and bar._bar.total == 60 and bar._bar.n == 5
