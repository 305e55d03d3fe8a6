"""The colony that remembers: a run from a given pheromone store, the repair rules, and
colony flights that never enter a known obstacle."""

from __future__ import annotations

import numpy as np
import pytest

from antpath import (
    CostModel,
    InvalidParameterError,
    Problem,
    VoxelGrid,
    _kernels,
    validate_path,
)
from antpath.colony import preset
from antpath.fly import ColonyReplanner, Keep, KnownMap, Reset, Restart, fly, repair_rule
from antpath.io.maps import load_scene
from antpath.space import Space


def _rows(store) -> dict[int, np.ndarray]:
    n = store.nrows
    return {int(c): store.rows[i].copy() for i, c in enumerate(store.row_cells[:n])}


def _corridor() -> VoxelGrid:
    """A 9x5x1 room with a pillar in the middle: two ways round it, one through y = 1."""
    occ = np.zeros((9, 5, 1), bool)
    occ[3:6, 2:4, 0] = True
    return VoxelGrid(occ)


# ------------------------------------------------------------------ the engine's hook
@pytest.mark.parametrize("name", ["paper", "guided"])
def test_a_cold_start_through_the_hook_is_solve_bit_for_bit(name):
    problem = Problem(load_scene("lab").grid, (7, 1, 0), (2, 6, 1))
    colony = preset(name, iterations=8)
    a = colony.solve(problem, seed=3)
    b, store = colony.solve_with_pheromone(problem, None, seed=3)
    assert a.cost == b.cost and np.array_equal(a.path, b.path)
    for key in a.history:
        np.testing.assert_array_equal(a.history[key], b.history[key])
    assert store.nrows == b.stats["pheromone_rows"] > 0


def test_a_warm_run_is_seeded_and_leaves_the_given_store_alone():
    problem = Problem(load_scene("lab").grid, (7, 1, 0), (2, 6, 1))
    colony = preset("paper", iterations=5)
    _, store = colony.solve_with_pheromone(problem, None, seed=1)
    before = _rows(store), store.background
    r1, s1 = colony.solve_with_pheromone(problem, store, seed=2)
    r2, s2 = colony.solve_with_pheromone(problem, store, seed=2)
    assert r1.cost == r2.cost and np.array_equal(r1.path, r2.path)
    assert _rows(s1).keys() == _rows(s2).keys()
    assert all(np.array_equal(_rows(s1)[k], _rows(s2)[k]) for k in _rows(s1))
    after = _rows(store), store.background
    assert after[1] == before[1] and after[0].keys() == before[0].keys()
    assert all(np.array_equal(after[0][k], before[0][k]) for k in before[0])
    # from the store the run differs from a cold one: the pheromone it starts from counts
    cold = colony.solve(problem, seed=2)
    assert not np.array_equal(cold.history["mean_cost"], r1.history["mean_cost"])


def test_the_hook_refuses_what_is_no_store():
    problem = Problem(load_scene("lab").grid, (7, 1, 0), (2, 6, 1))
    with pytest.raises(InvalidParameterError, match="pheromone"):
        preset("paper").solve_with_pheromone(problem, {"rows": []}, seed=0)


@pytest.mark.parametrize("name", ["paper", "guided"])
def test_warm_pheromone_never_leads_an_ant_into_a_newly_occupied_cell(name):
    """The path through y = 1 is learnt with greedy ants (q0 = 1, alpha 5), then its
    middle cell is occupied: every ant of the warm run would follow the pheromone into it
    if the legal moves still said it was free."""
    space = Space(_corridor(), cost=CostModel(climb_weight=0.0), corner="strict")
    problem = Problem(space, (0, 1, 0), (8, 1, 0))
    colony = preset(name, iterations=10, q0=1.0, alpha=5.0, beta=1.0)
    first, store = colony.solve_with_pheromone(problem, None, seed=0)
    assert (first.path == [4, 1, 0]).all(axis=1).any()   # it learnt the way through (4, 1)
    assert space.move_mask[space.to_flat((3, 1, 0))] != 0  # the legal-move cache is filled
    space.update(occupied=[(4, 1, 0), (4, 0, 0)])            # the way by y = 0, 1 is shut
    for seed in range(5):
        result, _ = colony.solve_with_pheromone(Problem(space, (0, 1, 0), (8, 1, 0)),
                                                store, seed=seed)
        assert result.solved
        validate_path(Problem(space, (0, 1, 0), (8, 1, 0)), result.path, result.cost)
        assert not (result.path == [4, 1, 0]).all(axis=1).any()


def test_the_bounds_of_a_warm_run_follow_its_own_best_cost():
    """The old map's cheaper best would keep tau_max too high; a warm run's bounds are
    those of the best tour it finds on the new map."""
    space = Space(_corridor(), cost=CostModel(climb_weight=0.0), corner="strict")
    colony = preset("paper", iterations=6)
    _, store = colony.solve_with_pheromone(Problem(space, (0, 1, 0), (8, 1, 0)), None, seed=0)
    space.update(occupied=[(4, 0, 0), (4, 1, 0)])
    result, after = colony.solve_with_pheromone(Problem(space, (0, 1, 0), (8, 1, 0)), store,
                                                seed=0)
    tau_max = colony.bounds.tau_max(colony.global_update.q, colony.global_update.rho,
                                    result.cost)
    assert result.history["tau_max"][-1] == tau_max
    stored = after.rows[:after.nrows]
    assert stored.max() <= tau_max and stored.min() >= result.history["tau_min"][-1]


# ------------------------------------------------------------------ the repair rules
def test_reset_puts_the_rows_around_the_change_back_and_leaves_the_rest():
    grid = _corridor()
    known = KnownMap(grid, (0, 1, 0), (8, 1, 0), prior=grid.occupancy,
                     cost=CostModel(climb_weight=0.0))
    colony = preset("paper", iterations=5)
    _, store = colony.solve_with_pheromone(known.problem((0, 1, 0)), None, seed=0)
    before = _rows(store)
    changed = known.set_cells([(6, 1, 0)], True)
    repaired = Reset(1).repair(store, known, changed, 123.0)
    after = _rows(repaired)
    near = {int(known.to_flat((x, y, 0))) for x in (5, 6, 7) for y in (0, 1, 2)}
    for cell in near:
        assert (after[cell] == 123.0).all()
    for cell, row in before.items():
        if cell not in near:
            np.testing.assert_array_equal(after[cell], row)
    assert Keep().repair(store, known, changed, 1.0) is store
    assert Restart().repair(store, known, changed, 1.0) is None


def test_repair_rules_by_name():
    assert repair_rule("reset", radius=3) == Reset(3)
    assert repair_rule("keep") == Keep() and repair_rule("restart") == Restart()
    with pytest.raises(InvalidParameterError, match="one of restart, reset, keep"):
        repair_rule("remember")
    with pytest.raises(InvalidParameterError, match="reset strategy only"):
        repair_rule("keep", radius=2)
    with pytest.raises(InvalidParameterError, match="0..64"):
        Reset(-1)
    with pytest.raises(InvalidParameterError, match="repair must be"):
        ColonyReplanner(KnownMap(_corridor(), (0, 1, 0), (8, 1, 0)), "paper", repair="keep")


# ------------------------------------------------------------------ colony flights
@pytest.mark.parametrize("repair", [Restart(), Reset(2), Keep()])
@pytest.mark.parametrize("planner", ["paper", "guided"])
def test_colony_flights_remember_and_stay_valid(planner, repair):
    scene = load_scene("lab")
    start, goal = scene.pairs["case1"]
    kw = dict(planner=planner, repair=repair, seed=4, colony={"iterations": 10})
    a = fly(scene.grid, start, goal, **kw)
    b = fly(scene.grid, start, goal, **kw)
    assert a.status == "solved" and a.cost >= a.optimum - 1e-9
    assert np.array_equal(a.path, b.path) and [r["cost"] for r in a.replans] == \
        [r["cost"] for r in b.replans]
    assert a.params["colony"]["repair"] == repair.name
    truth = Problem(scene.grid, start, goal)
    validate_path(Problem(truth.space, tuple(a.path[0]), tuple(a.path[-1])), a.path)


@pytest.mark.parametrize("planner", ["dstar", "astar"])
@pytest.mark.parametrize("kw, given", [({"repair": Keep()}, "--repair keep"),
                                       ({"colony": {"ants": 5}}, "colony parameters")])
def test_an_exact_flight_refuses_a_repair_rule_and_colony_parameters(planner, kw, given):
    with pytest.raises(InvalidParameterError, match=f"{given}: the {planner} planner has "
                                                    f"no pheromone"):
        fly(_corridor(), (0, 1, 0), (8, 1, 0), planner=planner, **kw)


def test_every_replan_of_a_remembering_colony_is_valid_on_the_known_map():
    """Replayed by hand: after each change the warm plan is checked on the known map as it
    is then, and never enters a cell known occupied."""
    scene = load_scene("lab")
    start, goal = scene.pairs["case2"]
    known = KnownMap(scene.grid, start, goal)
    pilot = ColonyReplanner(known, "paper", seed=1, params={"iterations": 8}, repair=Keep())
    rng = np.random.default_rng(0)
    at = start
    for _ in range(6):
        free = np.argwhere(~scene.grid.occupancy & (known.state == 0))
        cells = free[rng.choice(len(free), 6, replace=False)]
        cells = np.array([c for c in cells if tuple(c) not in (tuple(at), tuple(goal))])
        changed = known.set_cells(cells, True)
        plan = pilot.plan(at, changed)
        if not plan.found:
            continue
        validate_path(known.problem(at), plan.path, plan.cost)
        assert not known.occupancy()[tuple(plan.path.T)].any()
        at = tuple(int(v) for v in plan.path[min(2, len(plan.path) - 1)])
        if at == tuple(goal):
            break
    assert _kernels.Pheromone is type(pilot._store)
