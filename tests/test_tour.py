"""Inspection tours: Held-Karp against brute force, the colony against Held-Karp, the flown
path checked leg by leg, asymmetric legs under the climb weight, the limits checked before
any leg is searched, the tour as a record (the command is tested in cli/test_tour.py)."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from antpath import (
    CostModel,
    InvalidParameterError,
    InvalidProblemError,
    PathInvalid,
    Problem,
    Space,
    validate_path,
)
from antpath.io import load_scene
from antpath.tour import (
    TOUR_PRESETS,
    TourColony,
    brute_force,
    held_karp,
    plan_tour,
    solve_order,
    validate_tour,
)
from antpath.tour.order import sequence_cost
from helpers import grid

TSPLIB = Path("/work/shared/benchmarks/tsplib")


def random_matrix(n, seed, symmetric=True):
    rng = np.random.default_rng(seed)
    d = rng.integers(1, 100, size=(n, n)).astype(float)
    if symmetric:
        d = np.triu(d, 1)
        d = d + d.T
    np.fill_diagonal(d, 0.0)
    return d


def brute_open(d, start=None):
    import itertools
    n = len(d)
    best = math.inf
    for p in itertools.permutations(range(n)):
        if start is not None and p[0] != start:
            continue
        best = min(best, sum(d[a, b] for a, b in zip(p[:-1], p[1:], strict=True)))
    return best


# ------------------------------------------------------------------ exact ordering
@pytest.mark.parametrize("seed", range(8))
@pytest.mark.parametrize("symmetric", [True, False])
def test_held_karp_equals_brute_force(seed, symmetric):
    d = random_matrix(3 + seed % 6, seed, symmetric)
    tour, cost = held_karp(d)
    assert sorted(tour.tolist()) == list(range(len(d))) and tour[0] == 0
    assert cost == pytest.approx(brute_force(d)[1])
    assert sequence_cost(d, tour, True) == pytest.approx(cost)


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("symmetric", [True, False])
def test_open_and_fixed_start_orders_equal_brute_force(seed, symmetric):
    d = random_matrix(7, 100 + seed, symmetric)
    free = solve_order(d, closed=False)
    assert free.cost == pytest.approx(brute_open(d))
    fixed = solve_order(d, closed=False, start=3)
    assert fixed.sequence[0] == 3 and fixed.cost == pytest.approx(brute_open(d, start=3))
    closed = solve_order(d, start=2)
    assert closed.sequence[0] == 2 and closed.cost == pytest.approx(brute_force(d)[1])


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("symmetric", [True, False])
def test_the_colony_never_beats_held_karp_and_mostly_meets_it(seed, symmetric):
    d = random_matrix(12, 200 + seed, symmetric)
    exact = solve_order(d, method="exact")
    col = solve_order(d, method="colony", seed=seed,
                      colony=TOUR_PRESETS["mmas"].with_stop(iterations=150, patience=60))
    assert col.method == "colony" and sorted(col.sequence.tolist()) == list(range(12))
    assert col.cost >= exact.cost - 1e-9
    assert col.cost <= exact.cost * 1.05


@pytest.mark.parametrize("name", ["mmas", "acs"])
def test_each_preset_solves_a_small_instance_reproducibly(name):
    d = random_matrix(30, 7)
    col = TOUR_PRESETS[name].with_stop(iterations=60, patience=None)
    a, b = col.solve(d, seed=3), col.solve(d, seed=3)
    assert np.array_equal(a.sequence, b.sequence) and a.cost == b.cost
    assert sorted(a.sequence.tolist()) == list(range(30))
    one = TourColony(workers=1).with_stop(iterations=60, patience=None).solve(d, seed=3)
    two = TourColony(workers=2).with_stop(iterations=60, patience=None).solve(d, seed=3)
    assert np.array_equal(one.sequence, two.sequence)   # the threads do not change the run


def test_colony_rejects_bad_parameters():
    with pytest.raises(Exception, match="ants"):
        TourColony(ants=0).solve(random_matrix(6, 1))


@pytest.mark.skipif(not TSPLIB.is_dir(), reason="needs the shared TSPLIB files")
def test_the_colony_solves_eil51_to_within_one_percent():
    from antpath.io.tsplib import read_tsplib, tour_length
    inst = read_tsplib(TSPLIB / "eil51.tsp")
    r = TOUR_PRESETS["mmas"].with_stop(time_limit=10).solve(inst.matrix, seed=0)
    assert tour_length(inst.matrix, r.sequence) <= 426 * 1.01


# ------------------------------------------------------------------ tours on maps
def room():
    """A 7x7x3 room: a wall at x = 3 with a door at y = 5, z = 0..1."""
    occ = np.zeros((7, 7, 3), bool)
    occ[3, :, :] = True
    occ[3, 5, :2] = False
    from antpath import VoxelGrid
    return VoxelGrid(occ, name="room")


WAYPOINTS = [(0, 0, 0), (6, 0, 2), (1, 6, 1), (5, 6, 0), (6, 3, 1), (0, 3, 2)]


def check_flight(t, grid_, waypoints, cost):
    """The flown path is valid, visits the waypoints in order, and its cost is the sum of
    its legs and the recomputed cost."""
    problem = Problem(grid_, tuple(t.flight.path[0]), tuple(t.flight.path[-1]), cost=cost)
    w = validate_path(problem, t.flight.path, t.flight.cost)
    assert w == pytest.approx(sum(t.legs), rel=1e-12)
    assert validate_tour(t) == pytest.approx(t.flight.cost)
    assert sorted(t.order) == list(range(len(waypoints)))
    stops = [tuple(c) for c in t.stops]
    want = [tuple(waypoints[i]) for i in t.order]
    if t.start is not None:
        want = [t.start, *want]
    if t.closed:
        want.append(want[0])
    assert stops == want
    # each leg is an exact path: its cost is the A* optimum between its ends
    from antpath import AStar
    ends = [0, *t.leg_ends]
    for i, (a, b) in enumerate(zip(ends[:-1], ends[1:], strict=True)):
        leg = t.flight.path[a:b + 1]
        opt = AStar().solve(Problem(grid_, tuple(leg[0]), tuple(leg[-1]), cost=cost))
        assert t.legs[i] == pytest.approx(opt.cost, rel=1e-12)


@pytest.mark.parametrize("k", [0.0, 1.0, 3.0])
@pytest.mark.parametrize("closed", [True, False])
def test_a_tour_on_a_map_is_valid_and_optimal(k, closed):
    g = room()
    cost = CostModel(climb_weight=k)
    t = plan_tour(g, WAYPOINTS, cost=cost, closed=closed)
    check_flight(t, g, WAYPOINTS, cost)
    assert t.flight.params["method"] == "held_karp"
    assert t.leg_costs.shape == (6, 6)
    assert (k > 0) == (not np.allclose(t.leg_costs, t.leg_costs.T))  # climbing: asymmetric
    d = t.leg_costs
    best = brute_force(d)[1] if closed else brute_open(d)
    assert t.flight.cost == pytest.approx(best)


def test_asymmetric_tour_by_brute_force_with_a_start_and_the_colony():
    g = room()
    cost = CostModel(climb_weight=2.0)
    start = (2, 2, 0)
    t = plan_tour(g, WAYPOINTS, start=start, cost=cost, closed=False, method="colony", seed=1)
    check_flight(t, g, WAYPOINTS, cost)
    assert t.flight.params["method"] == "colony" and tuple(t.flight.path[0]) == start
    exact = plan_tour(g, WAYPOINTS, start=start, cost=cost, closed=False)
    d = exact.leg_costs
    assert exact.flight.cost == pytest.approx(brute_open(d, start=0))
    assert t.flight.cost >= exact.flight.cost - 1e-9
    assert t.flight.cost == pytest.approx(exact.flight.cost)


def test_a_colony_tour_on_lab_is_valid():
    scene = load_scene("lab")
    free = np.argwhere(~scene.grid.occupancy)
    rng = np.random.default_rng(5)
    wps = [tuple(int(v) for v in free[i]) for i in rng.choice(len(free), 20, replace=False)]
    t = plan_tour(scene.grid, wps, seed=2, time_limit=5)
    assert t.flight.params["method"] == "colony"
    check_flight(t, scene.grid, wps, CostModel())


def test_one_waypoint_and_duplicates():
    g = room()
    t = plan_tour(g, [(0, 0, 0)])
    assert t.order == [0] and t.flight.cost == 0 and len(t.flight.path) == 1
    t = plan_tour(g, [(0, 0, 0), (0, 0, 0), (6, 6, 0)])
    check_flight(t, g, [(0, 0, 0), (0, 0, 0), (6, 6, 0)], CostModel())


def test_walled_in_and_inside_obstacle_waypoints_are_named():
    g = grid((6, 6, 1), blocked=[(4, 3, 0), (4, 5, 0), (3, 4, 0), (5, 4, 0),
                                 (3, 3, 0), (5, 5, 0), (3, 5, 0), (5, 3, 0)])
    with pytest.raises(InvalidProblemError, match=r"waypoint 2 \(4,4,0\)") as e:
        plan_tour(g, [(0, 0, 0), (1, 0, 0), (4, 4, 0), (0, 5, 0)])
    assert "unreachable" in str(e.value) and "waypoint 1 " not in str(e.value)
    with pytest.raises(InvalidProblemError, match=r"waypoint 2 \(4,4,0\)"):
        plan_tour(g, [(0, 0, 0), (1, 1, 0), (4, 4, 0)])
    with pytest.raises(InvalidProblemError,
                       match=r"waypoint 1 3,3,0 \(cell number \d+\) is inside an obstacle"):
        plan_tour(g, [(0, 0, 0), (3, 3, 0)])
    with pytest.raises(InvalidProblemError, match="outside"):
        plan_tour(g, [(0, 0, 0), (9, 0, 0)])


def test_a_walled_in_first_waypoint_names_itself():
    g = grid((6, 6, 1), blocked=[(x, y, 0) for x in range(3) for y in range(3)
                                 if (x, y) != (0, 0)])
    with pytest.raises(InvalidProblemError, match=r"waypoint 0 \(0,0,0\)") as e:
        plan_tour(g, [(0, 0, 0), (5, 5, 0), (4, 5, 0)])
    assert "waypoint 1" not in str(e.value)


def test_a_tampered_tour_fails_validation():
    g = room()
    t = plan_tour(g, WAYPOINTS)
    t = dataclasses.replace(t, order=t.order[::-1])
    with pytest.raises(PathInvalid):
        validate_tour(t)


# ------------------------------------------------------------------ the leg matrix


@pytest.mark.parametrize("climb", ["ascent", "abs"])
def test_the_leg_matrix_equals_a_star_both_ways(climb):
    from antpath import AStar
    from antpath.tour import leg_matrix
    g = room()
    cost = CostModel(climb_weight=2.5, climb=climb)
    base = Space(g, cost=cost)
    m = leg_matrix(base, WAYPOINTS, [f"w{i}" for i in range(6)], workers=2).costs
    for i, a in enumerate(WAYPOINTS):
        for j, b in enumerate(WAYPOINTS):
            want = 0.0 if i == j else AStar().solve(Problem(g, a, b, cost=cost)).cost
            assert m[i, j] == pytest.approx(want, rel=1e-12, abs=1e-12)


# ------------------------------------------------------------------ the flight as a record
@pytest.mark.parametrize("method", ["none", "shortcut", "spline"])
def test_smoothing_a_tour_keeps_every_waypoint(method):
    from antpath import smooth, smooth_tour

    g = room()
    t = plan_tour(g, WAYPOINTS)
    assert len(t.flight.leg_ends) == len(WAYPOINTS) and t.leg_ends == list(t.flight.leg_ends)
    stops_m = g.cell_to_world(t.stops).reshape(-1, 3)
    for sp in (smooth(t, method), smooth(t.flight, method), smooth_tour(t, method)):
        pts = np.asarray(sp.waypoints_m)
        # every stop, in flying order, is a point of the smoothed flight
        assert np.array_equal(pts[sp.stats["stop_index"]], stops_m)
        at = 0
        for stop in stops_m:  # found again by a plain search, in order
            at = next(i for i in range(at, len(pts)) if np.array_equal(pts[i], stop))
        assert sp.length <= t.flight.length + 1e-9
        assert sp.length_before == t.flight.length and sp.cost_before == t.flight.cost
    # a leg smoothed alone is what the tour's smoothing holds between two stops
    if method == "shortcut":
        a, b = 0, t.leg_ends[0]
        leg = Problem(g, tuple(t.flight.path[a]), tuple(t.flight.path[b]))
        one = smooth(dataclasses.replace(t.flight, problem=leg, path=t.flight.path[a:b + 1],
                                         leg_ends=()), method)
        sp = smooth(t, method)
        i = sp.stats["stop_index"][1]
        assert np.array_equal(sp.waypoints_m[:i + 1], one.waypoints_m)


def test_a_tour_and_its_flight_are_frozen_records():
    t = plan_tour(room(), WAYPOINTS[:3])
    with pytest.raises(dataclasses.FrozenInstanceError):
        t.legs = []
    with pytest.raises(dataclasses.FrozenInstanceError):
        t.flight.cost = 0.0
    assert t.flight.planner == "tour" and t.flight.cost == pytest.approx(sum(t.legs))
    assert t.to_dict()["leg_ends"] == t.leg_ends


# ------------------------------------------------------------------ limits

def test_negative_costs_are_refused_by_the_library_too():
    d = np.array([[0, -1, 1], [1, 0, 1], [1, 1, 0]], float)
    for solve in (held_karp, solve_order):
        with pytest.raises(InvalidParameterError, match="non-negative"):
            solve(d)


def test_the_colony_stops_at_a_zero_cost_tour():
    o = solve_order(np.zeros((30, 30)), method="colony", seed=1)
    assert o.cost == 0 and sorted(o.sequence.tolist()) == list(range(30))
    assert o.stats["stop_reason"] == "zero_cost"


def test_exact_beyond_held_karp_is_refused_before_any_leg(capsys, tmp_path, monkeypatch):
    import antpath.tour.api as api

    def no_legs(*a, **k):
        raise AssertionError("legs searched before the method was checked")
    monkeypatch.setattr(api, "leg_matrix", no_legs)
    g = grid((6, 6, 1))
    cells = [(x, y, 0) for x in range(6) for y in range(3)][:17]
    with pytest.raises(InvalidParameterError, match="Held-Karp takes up to 16"):
        plan_tour(g, cells, method="exact")
    with pytest.raises(InvalidParameterError, match="dummy"):  # open: 16 + a dummy node
        plan_tour(g, cells[:16], method="exact", closed=False)


def test_more_stops_than_memory_holds_are_refused_before_any_leg(monkeypatch):
    import antpath.tour.api as api
    import antpath.tour.order as order

    monkeypatch.setattr(order, "max_order_nodes", lambda: 5)
    monkeypatch.setattr(api, "leg_matrix", lambda *a, **k: pytest.fail("legs searched"))
    g = grid((6, 6, 1))
    with pytest.raises(InvalidParameterError, match="more than this machine can order"):
        plan_tour(g, [(x, 0, 0) for x in range(6)])


def test_the_record_leaves_out_a_leg_matrix_past_the_bound(monkeypatch):
    import antpath.tour.api as api

    g = grid((5, 5, 1))
    t = plan_tour(g, [(4, 4, 0), (0, 0, 0), (4, 0, 0)])
    assert len(t.to_dict()["leg_costs"]) == 3
    monkeypatch.setattr(api, "RECORD_LEG_COSTS_MAX", 2)
    assert t.to_dict()["leg_costs"] is None
