"""Inspection tours: Held-Karp against brute force, the colony against Held-Karp, the flown
path checked leg by leg, asymmetric legs under the climb weight, and the CLI."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from antpath import CostModel, InvalidProblemError, PathInvalid, Problem, Space, validate_path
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
from helpers import grid, run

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


# ------------------------------------------------------------------ the command line
RECORD_KEYS = {"status", "order", "path", "cost", "length", "climb", "legs", "seed", "params",
               "elapsed_s"}
LAB_WPS = ["0,0,0", "7,1,0", "2,6,1", "1,9,0", "9,2,2", "4,4,3"]


def test_cli_tour_on_lab_writes_the_record(tmp_path, capsys):
    csv = tmp_path / "w.csv"
    csv.write_text("x,y,z\n" + "\n".join(LAB_WPS[:4]) + "\n")
    out = tmp_path / "tour.json"
    code, stdout, err = run(capsys, "tour", "lab", "--waypoints", csv, "--waypoint",
                            LAB_WPS[4], "--waypoint", LAB_WPS[5], "--out", out)
    assert code == 0, err
    rec = json.loads(out.read_text())
    assert RECORD_KEYS <= set(rec) and rec["status"] == "solved"
    assert sorted(rec["order"]) == list(range(6)) and "order" in stdout
    assert rec["cost"] == pytest.approx(sum(rec["legs"])) and len(rec["legs"]) == 6
    path = np.array(rec["path"])
    assert tuple(path[0]) == tuple(path[-1]) == (0, 0, 0)     # closed, from waypoint 0
    scene = load_scene("lab")
    assert validate_path(Problem(scene.grid, (0, 0, 0), (0, 0, 0)), path,
                         rec["cost"]) == pytest.approx(rec["cost"])


def test_cli_tour_out_dash_writes_the_record_to_stdout(tmp_path, capsys):
    args = [a for w in LAB_WPS[:4] for a in ("--waypoint", w)]
    code, stdout, err = run(capsys, "tour", "lab", *args, "--out", "-")
    assert code == 0, err
    rec = json.loads(stdout)                    # stdout is the record and nothing else
    assert RECORD_KEYS <= set(rec) and sorted(rec["order"]) == list(range(4))
    assert "order" in err                       # the summary went to stderr
    f = tmp_path / "t.tsp"
    f.write_text("NAME : t\nTYPE : TSP\nDIMENSION : 4\nEDGE_WEIGHT_TYPE : EUC_2D\n"
                 "NODE_COORD_SECTION\n1 0 0\n2 0 1\n3 1 1\n4 1 0\nEOF\n")
    code, stdout, err = run(capsys, "tour", f, "--out", "-")
    assert code == 0 and json.loads(stdout)["length"] == 4 and "length" in err


def test_cli_tour_open_with_a_start(tmp_path, capsys):
    out = tmp_path / "tour.json"
    args = [a for w in LAB_WPS for a in ("--waypoint", w)]
    code, _, err = run(capsys, "tour", "lab", *args, "--start", "6,0,0", "--open",
                       "--climb-weight", "2", "--out", out)
    assert code == 0, err
    rec = json.loads(out.read_text())
    assert rec["path"][0] == [6, 0, 0] and rec["path"][-1] != [6, 0, 0]
    assert len(rec["legs"]) == 6 and rec["closed"] is False
    assert rec["path"][-1] == [int(v) for v in LAB_WPS[rec["order"][-1]].split(",")]


def test_cli_tour_exit_2_names_the_unreachable_waypoints(tmp_path, capsys):
    from antpath.io import save_map
    g = grid((6, 6, 1), blocked=[(x, y, 0) for x in (3, 4, 5) for y in (3, 4, 5)
                                 if (x, y) != (4, 4)])
    f = save_map(g, tmp_path / "walled.npy")
    out = tmp_path / "t.json"
    code, _, err = run(capsys, "tour", f, "--waypoint", "0,0,0", "--waypoint", "1,5,0",
                       "--waypoint", "4,4,0", "--waypoint", "5,0,0", "--out", out)
    assert code == 2 and "waypoint 2 (4,4,0)" in err and err.count("\n") == 1
    assert "waypoint 1 " not in err and not out.exists()


def test_cli_tour_bad_waypoint_file_is_exit_2(tmp_path, capsys):
    csv = tmp_path / "w.csv"
    csv.write_text("x,y,z\n0,0,0\n1,2\n")
    code, _, err = run(capsys, "tour", "lab", "--waypoints", csv)
    assert code == 2 and "line 3" in err
    code, _, err = run(capsys, "tour", "lab")
    assert code == 2 and "no waypoints" in err


def test_cli_tour_figures_html_and_export(tmp_path, capsys):
    args = [a for w in LAB_WPS for a in ("--waypoint", w)]
    code, _, err = run(capsys, "tour", "lab", *args, "--plot", tmp_path / "fig",
                       "--plot-formats", "png", "--html", tmp_path / "t.html", "--export",
                       tmp_path / "t.plan", "--home", "47.4,8.5,400", "--smooth", "shortcut",
                       "--out", tmp_path / "t.json")
    assert code == 0, err
    assert (tmp_path / "fig" / "tour.png").exists()
    assert "stops (visiting order)" in (tmp_path / "t.html").read_text()
    plan = json.loads((tmp_path / "t.plan").read_text())
    assert plan["fileType"] == "Plan" and len(plan["mission"]["items"]) >= 7
    rec = json.loads((tmp_path / "t.json").read_text())
    assert rec["stats"]["smoothing"]["method"] == "shortcut"


@pytest.mark.skipif(not TSPLIB.is_dir(), reason="needs the shared TSPLIB files")
def test_cli_tour_on_a_tsplib_file(tmp_path, capsys):
    from antpath.io.tsplib import read_tsplib, tour_length
    out = tmp_path / "e.json"
    code, stdout, err = run(capsys, "tour", TSPLIB / "eil51.tsp", "--seed", "1",
                            "--time-limit", "10", "--out", out)
    assert code == 0, err
    rec = json.loads(out.read_text())
    inst = read_tsplib(TSPLIB / "eil51.tsp")
    assert sorted(rec["order"]) == list(range(51))
    assert rec["length"] == tour_length(inst.matrix, rec["order"]) <= 426 * 1.01
    assert isinstance(rec["length"], int) and "length" in stdout


def test_cli_tour_tsplib_refuses_map_options(tmp_path, capsys):
    f = tmp_path / "t.tsp"
    f.write_text("NAME : t\nTYPE : TSP\nDIMENSION : 4\nEDGE_WEIGHT_TYPE : EUC_2D\n"
                 "NODE_COORD_SECTION\n1 0 0\n2 0 1\n3 1 1\n4 1 0\nEOF\n")
    code, _, err = run(capsys, "tour", f, "--waypoint", "0,0,0")
    assert code == 2 and "--waypoint" in err
    out = tmp_path / "t.json"
    code, _, _ = run(capsys, "tour", f, "--out", out)
    rec = json.loads(out.read_text())
    assert code == 0 and rec["length"] == 4 and rec["params"]["method"] == "held_karp"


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


def test_cli_tour_refuses_two_outputs_on_one_file_and_an_output_onto_its_input(tmp_path,
                                                                                capsys):
    wp = tmp_path / "w.csv"
    wp.write_text("x,y,z\n7,1,0\n2,6,1\n5,2,0\n")
    same = tmp_path / "r.json"
    code, _, err = run(capsys, "tour", "lab", "--waypoints", wp, "--out", same, "--html", same)
    assert code == 2 and err.count("\n") == 1 and "same file" in err
    assert not same.exists()
    code, _, err = run(capsys, "tour", "lab", "--waypoints", wp, "--out", wp)
    assert code == 2 and "input" in err
    assert wp.read_text() == "x,y,z\n7,1,0\n2,6,1\n5,2,0\n"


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
