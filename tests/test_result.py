"""Result: derived views of the path and the JSON record of a run."""

import json
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from antpath import AStar, CostModel, Problem, Result, VoxelGrid
from antpath.result import STATUSES, to_json


@pytest.fixture
def solved():
    g = VoxelGrid(np.zeros((4, 3, 2), bool), cell_size=0.5, origin=(1, 2, 3), name="box")
    return AStar().solve(Problem(g, (0, 0, 0), (3, 2, 1), cost=CostModel(2.0)), seed=7)


def test_statuses():
    assert STATUSES == ("solved", "no_path", "not_found")


def test_path_views(solved):
    r = solved
    g = r.problem.grid
    assert r.solved
    assert r.path_cells == [g.cell_to_number(c) for c in r.path]
    assert r.path_cells[0] == 1 and r.path_cells[-1] == 24
    np.testing.assert_allclose(r.path_m, (r.path + 0.5) * 0.5 + [1, 2, 3])
    assert r.path_m.shape == r.path.shape


def test_to_dict_is_plain_json_that_audits_the_run(solved):
    d = solved.to_dict()
    back = json.loads(json.dumps(d, allow_nan=False))
    assert back == d
    assert d["status"] == "solved" and d["planner"] == "astar" and d["seed"] == 7
    assert d["path"] == solved.path.tolist()
    assert d["path_cells"] == solved.path_cells
    assert d["path_m"] == solved.path_m.tolist()
    assert d["cost"] == solved.cost and d["length"] == solved.length
    assert d["problem"] == solved.problem.to_dict()
    assert d["params"] == {} and d["history"] == {}
    assert d["stats"]["expanded"] == solved.stats["expanded"]
    assert isinstance(d["stats"]["expanded"], int)


def test_no_path_record_has_nulls_not_nans():
    g = VoxelGrid(np.array([[[False]], [[True]], [[False]]]))
    r = AStar().solve(Problem(g, (0, 0, 0), (2, 0, 0)))
    assert r.status == "no_path"
    d = r.to_dict()
    assert d["cost"] is None and d["length"] is None and d["climb"] is None
    assert d["path"] == [] and d["path_cells"] == [] and d["path_m"] == []
    assert json.loads(to_json(d)) == d


def test_history_arrays_become_lists():
    g = VoxelGrid(np.zeros((2, 1, 1), bool))
    p = Problem(g, (0, 0, 0), (1, 0, 0))
    r = Result(status="not_found", planner="fake", problem=p,
               path=np.empty((0, 3), np.int64), cost=math.nan, length=math.nan,
               climb=math.nan, seed=None, params={"ants": np.int64(3), "rho": np.float32(0.5)},
               elapsed_s=0.1, history={"best_cost": np.array([np.inf, 2.0, 1.5]),
                        "n_reached": np.array([0, 1, 3])},
               stats={"stop_reason": "iterations"})
    d = r.to_dict()
    assert d["history"] == {"best_cost": [None, 2.0, 1.5], "n_reached": [0, 1, 3]}
    assert d["params"] == {"ants": 3, "rho": 0.5}
    assert type(d["params"]["ants"]) is int
    assert not r.solved and d["seed"] is None
    assert json.loads(to_json(d)) == d


def test_to_json_layout():
    text = to_json({"a": [1, 2, 3], "b": {"c": [[1, 2], [3, 4]]}, "d": "x"})
    assert text.endswith("\n")
    assert '"a": [1, 2, 3]' in text          # short lists on one line
    assert "[1, 2]" in text and "[3, 4]" in text
    assert json.loads(text) == {"a": [1, 2, 3], "b": {"c": [[1, 2], [3, 4]]}, "d": "x"}


@given(st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False,
                                                          allow_infinity=False)
    | st.text(max_size=6) | st.sampled_from(["see [ note ]", " ] b", "{ x }", "[\n"]),
    lambda inner: st.lists(inner, max_size=4)
    | st.dictionaries(st.text(max_size=3), inner, max_size=3),
    max_leaves=12))
def test_to_json_round_trips_plain_data(data):
    assert json.loads(to_json(data)) == data


@pytest.mark.parametrize("text", ["see [ note ]", " ] b", "[ x"])
def test_to_json_keeps_strings_with_brackets(text):
    data = {"map": text, "pair": ["x", text], "n": [1, 2]}
    assert json.loads(to_json(data)) == data


def test_a_result_is_frozen_and_built_by_keyword(solved):
    import dataclasses

    with pytest.raises(dataclasses.FrozenInstanceError):
        solved.cost = 0.0
    with pytest.raises(TypeError):
        Result("solved", "astar", solved.problem, solved.path, 1.0, 1.0, 0.0, 0, {}, 0.0)
    other = dataclasses.replace(solved, stats={"note": 1})
    assert other.stats == {"note": 1} and solved.stats != {"note": 1}
    assert other.cost == solved.cost and other.leg_ends == ()


@pytest.mark.parametrize("cost, optimum, gap", [
    (11.0, 10.0, 0.1), (10.0, 10.0, 0.0), (0.0, 0.0, 0.0), (1.0, 0.0, math.inf),
    (math.nan, 10.0, math.nan), (10.0, math.nan, math.nan)])
def test_the_gap_to_the_optimum_and_its_edge_cases(cost, optimum, gap):
    from antpath.result import gap_to_optimum

    got = gap_to_optimum(cost, optimum)
    assert (math.isnan(got) and math.isnan(gap)) or got == pytest.approx(gap)
    if optimum > 0 and math.isfinite(cost):  # the formula the reports always used
        assert got == (cost - optimum) / optimum
