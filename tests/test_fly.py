"""antpath.fly: the sensor model, the events file and whole flights on small maps."""

from __future__ import annotations

import math

import numpy as np
import pytest

from antpath import AStar, CostModel, InvalidParameterError, Problem, VoxelGrid, validate_path
from antpath.fly import DStarLite, Event, KnownMap, Sensor, fly, read_events

EMPTY = np.empty((0, 3), np.int64)


def _seen(occ, where, sensor, heading=(1.0, 0.0)):
    grid = VoxelGrid(occ)
    blocked = grid.padded_blocked()
    px = occ.shape[0] + 2
    pxy = px * (occ.shape[1] + 2)
    f = where[0] + 1 + (where[1] + 1) * px + (where[2] + 1) * pxy
    flat, flags = sensor.sense(blocked, px, pxy, f, heading, 1.0)
    p = Problem(grid, where, where)
    return {tuple(int(v) for v in c): bool(o) for c, o in zip(p.from_flat(flat), flags,
                                                               strict=True)}


# ------------------------------------------------------------------------------ sensor
def test_a_wall_hides_what_is_behind_it_and_is_itself_seen():
    occ = np.zeros((9, 3, 1), bool)
    occ[4, 1, 0] = True
    seen = _seen(occ, (0, 1, 0), Sensor(8.0))
    assert seen[(4, 1, 0)] is True                  # the cell that stops the ray
    assert (5, 1, 0) not in seen and (8, 1, 0) not in seen   # its shadow
    assert seen[(3, 1, 0)] is False and seen[(3, 0, 0)] is False
    assert (8, 0, 0) not in seen       # its ray from (0, 1) crosses (4, 1) at x = 3.5..4.5


def test_range_is_measured_between_cell_centres():
    occ = np.zeros((9, 9, 1), bool)
    seen = _seen(occ, (0, 0, 0), Sensor(5.0))
    assert (3, 4, 0) in seen and (5, 0, 0) in seen   # exactly 5 m
    assert (4, 4, 0) not in seen and (6, 0, 0) not in seen


def test_a_ray_through_a_corner_is_stopped_by_a_grazed_cell():
    occ = np.zeros((4, 4, 1), bool)
    occ[1, 0, 0] = True                              # touches the corner the diagonal passes
    seen = _seen(occ, (0, 0, 0), Sensor(5.0))
    assert (2, 2, 0) not in seen and (3, 3, 0) not in seen
    assert (1, 1, 0) in seen                         # a neighbour: the proximity ring
    occ[1, 0, 0] = False
    assert (3, 3, 0) in _seen(occ, (0, 0, 0), Sensor(5.0))


def test_the_proximity_ring_is_seen_whatever_the_range_and_view():
    occ = np.zeros((3, 3, 3), bool)
    seen = _seen(occ, (1, 1, 1), Sensor(0.5, fov_deg=10))
    assert len(seen) == 26


def test_the_field_of_view_is_horizontal_around_the_heading():
    occ = np.zeros((11, 11, 3), bool)
    seen = _seen(occ, (5, 5, 1), Sensor(4.0, fov_deg=90), heading=(1.0, 0.0))
    assert (9, 5, 1) in seen and (8, 7, 1) in seen   # 0 and 33.7 degrees off the heading
    assert (1, 5, 1) not in seen and (7, 8, 1) not in seen   # 180 and 56 degrees
    assert (5, 5, 0) in seen                          # straight below: always in view


@pytest.mark.parametrize("bad", [0, -1.0, math.nan, math.inf, "3", True])
def test_a_sensor_range_must_be_a_positive_number(bad):
    with pytest.raises(InvalidParameterError, match="sensor range"):
        Sensor(bad)


# ------------------------------------------------------------------------------ events
def test_events_are_read_and_checked(tmp_path):
    f = tmp_path / "events.csv"
    f.write_text("step,x,y,z,state\n3,1,2,0,occupied\n\n5,1,2,0,free\n")
    assert read_events(f, (4, 4, 1)) == [Event(3, (1, 2, 0), True), Event(5, (1, 2, 0), False)]


@pytest.mark.parametrize("text, match", [
    ("x,y,z,step,state\n", "line 1: the header"),
    ("step,x,y,z,state\n1,2,3\n", "line 2: expected"),
    ("step,x,y,z,state\n1,a,0,0,free\n", "line 2: step and cell must be whole"),
    ("step,x,y,z,state\n1,0,0,0,open\n", "line 2: state must be"),
    ("step,x,y,z,state\n1,0,0,0,free\n2,4,0,0,free\n", "line 3: cell 4,0,0 is outside"),
    ("step,x,y,z,state\n-1,0,0,0,free\n", "step -1 is negative"),
    ("step,x,y,z,state\n1,3,3,0,occupied\n", "is the goal"),
])
def test_bad_events_name_the_file_line_and_value(tmp_path, text, match):
    f = tmp_path / "e.csv"
    f.write_text(text)
    with pytest.raises(InvalidParameterError, match=match):
        read_events(f, (4, 4, 1), goal=(3, 3, 0))


# ------------------------------------------------------------------------------ flights
def _maze(seed, shape=(12, 10, 3), density=0.25):
    rng = np.random.default_rng(seed)
    occ = rng.random(shape) < density
    free = np.argwhere(~occ)
    a, b = free[rng.choice(len(free), 2, replace=False)]
    return VoxelGrid(occ), tuple(int(v) for v in a), tuple(int(v) for v in b)


class _Checked(DStarLite):
    """D* Lite that checks every replan against A* from scratch on the same known map."""

    count = 0

    def plan(self, start, changed):
        p = super().plan(start, changed)
        best = AStar().solve(self.known.problem(start))
        assert p.found == best.solved
        if p.found:
            assert p.cost == pytest.approx(best.cost, abs=1e-9)
            validate_path(self.known.problem(start), p.path, p.cost)
        type(self).count += 1
        return p


@pytest.mark.parametrize("seed", range(40))
def test_flights_are_valid_reach_the_goal_where_one_exists_and_replan_exactly(
        seed, monkeypatch):
    monkeypatch.setattr("antpath.fly.flight.DStarLite", _Checked)
    grid, start, goal = _maze(seed)
    before = _Checked.count
    corner = ("strict", "loose")[seed % 2]
    cost = CostModel(climb_weight=(0.0, 1.0)[seed // 2 % 2])
    f = fly(grid, start, goal, sensor=Sensor((1.5, 3.0, 6.0)[seed % 3]), corner=corner,
            cost=cost, replan=("on-block", "every-step")[seed // 4 % 2])
    truth = Problem(grid, start, goal, cost=cost, corner=corner)
    best = AStar().solve(truth)
    assert f.status == ("solved" if best.solved else "unreachable")
    assert tuple(f.path[0]) == start
    assert _Checked.count > before                 # the replans were checked
    if f.status == "solved":
        assert validate_path(truth, f.path) == pytest.approx(f.cost, abs=1e-9)
        assert f.cost >= best.cost - 1e-9 and f.optimum == pytest.approx(best.cost)
        assert f.ratio >= 1 - 1e-12
    else:
        assert f.optimum is None and f.to_dict()["ratio"] is None


def test_astar_and_dstar_fly_the_same_cost_on_every_replan():
    grid, start, goal = _maze(7, shape=(16, 16, 2), density=0.2)
    a = fly(grid, start, goal, planner="astar", sensor=Sensor(3.0), replan="every-step")
    d = fly(grid, start, goal, planner="dstar", sensor=Sensor(3.0), replan="every-step")
    assert a.status == d.status == "solved"
    if [tuple(c) for c in a.path] == [tuple(c) for c in d.path]:
        assert [r["cost"] for r in a.replans] == pytest.approx([r["cost"] for r in d.replans])
    assert sum(r["expanded"] for r in d.replans) < sum(r["expanded"] for r in a.replans)


def test_a_door_that_closes_makes_the_uav_go_round():
    occ = np.zeros((9, 7, 1), bool)
    occ[4, :, 0] = True
    occ[4, 1, 0] = False          # door near y = 1
    occ[4, 5, 0] = False          # door near y = 5
    grid = VoxelGrid(occ)
    start, goal = (0, 1, 0), (8, 1, 0)
    open_ = fly(grid, start, goal, sensor=Sensor(2.0))
    shut = fly(grid, start, goal, sensor=Sensor(2.0),
               events=[Event(2, (4, 1, 0), True)])
    assert open_.status == shut.status == "solved"
    assert shut.cost > open_.cost
    assert all(tuple(c) != (4, 1, 0) for c in shut.path)
    both = fly(grid, start, goal, sensor=Sensor(2.0),
               events=[Event(0, (4, 1, 0), True), Event(0, (4, 5, 0), True)])
    assert both.status == "unreachable" and both.optimum is None
    assert tuple(both.path[0]) == start and len(both.path) >= 1


def test_a_door_that_opens_never_makes_the_flight_cheaper_than_the_optimum():
    """A wall with a door that opens after take-off: the UAV that waits nowhere but flies
    through it once it is open costs less than the take-off map's optimum, so the record's
    optimum is that of the map at its most open, which no flight can undercut."""
    occ = np.zeros((9, 7, 1), bool)
    occ[4, :, 0] = True
    occ[4, 6, 0] = False          # the long way round, open at take-off
    grid = VoxelGrid(occ)
    start, goal = (0, 1, 0), (8, 1, 0)
    opens = [Event(1, (4, 1, 0), False)]
    f = fly(grid, start, goal, sensor=Sensor(2.0), events=opens)
    closed = AStar().solve(Problem(grid, start, goal)).cost
    opened = occ.copy()
    opened[4, 1, 0] = False
    most_open = AStar().solve(Problem(grid.with_occupancy(opened), start, goal)).cost
    assert f.status == "solved" and f.cost < closed - 1e-9   # it took the opened door
    assert f.optimum == pytest.approx(most_open) and f.cost >= f.optimum - 1e-9
    assert f.ratio >= 1 - 1e-12


def test_an_event_on_the_uav_cell_is_ignored_and_recorded():
    grid = VoxelGrid(np.zeros((5, 1, 1), bool))
    f = fly(grid, (0, 0, 0), (4, 0, 0), events=[Event(0, (0, 0, 0), True)])
    assert f.status == "solved" and f.ignored_events == [
        {"step": 0, "cell": [0, 0, 0], "state": "occupied"}]


def test_unknown_occupied_gets_stuck_where_only_exploring_would_help():
    grid = VoxelGrid(np.zeros((12, 1, 1), bool))
    f = fly(grid, (0, 0, 0), (11, 0, 0), sensor=Sensor(3.0), unknown="occupied")
    assert f.status == "stuck" and len(f.path) == 1
    g = fly(grid, (0, 0, 0), (3, 0, 0), sensor=Sensor(3.0), unknown="occupied")
    assert g.status == "solved" and g.cost == pytest.approx(3.0)


def test_a_prior_map_is_used_and_must_match_the_true_map():
    occ = np.zeros((8, 8, 1), bool)
    occ[3:5, 0:6, 0] = True
    grid = VoxelGrid(occ)
    f = fly(grid, (0, 0, 0), (7, 0, 0), prior=grid, sensor=Sensor(1.0))
    assert f.status == "solved" and len(f.replans) == 1
    assert f.cost == pytest.approx(f.optimum, abs=1e-9)
    with pytest.raises(InvalidParameterError, match="--known"):
        fly(grid, (0, 0, 0), (7, 0, 0), prior=VoxelGrid(np.zeros((8, 8, 2), bool)))


def test_flights_repeat_bit_for_bit():
    grid, start, goal = _maze(3)
    a = fly(grid, start, goal, sensor=Sensor(3.0)).to_dict()
    b = fly(grid, start, goal, sensor=Sensor(3.0)).to_dict()
    for d in (a, b):
        d.pop("planning_s"), d.pop("replan_s")
        for r in d["replans"]:
            r.pop("seconds")
    assert a == b


def test_known_map_reports_only_real_changes():
    grid = VoxelGrid(np.zeros((4, 4, 1), bool))
    known = KnownMap(grid, (0, 0, 0), (3, 3, 0))
    ch = known.observe(np.array([[1, 1, 0], [2, 2, 0]]), np.array([True, False]))
    assert ch.tolist() == [[1, 1, 0]]           # unknown = free: seeing free changes nothing
    assert known.observe(np.array([[1, 1, 0]]), np.array([True])).shape == (0, 3)
    d = DStarLite(known)
    assert d.plan((0, 0, 0), EMPTY).found
