"""``antpath.study.compare``: planners run on one problem, warmed up before they are timed,
and the table of their rows."""

from __future__ import annotations

from antpath import AStar
from antpath.study.compare import compare, compare_rows, compare_table
from helpers import lab


def test_compare_library_and_table():
    problem = lab("case1")
    results = compare(problem, ["astar", "paper"], params={"ants": 5, "iterations": 3})
    assert [r.planner for r in results] == ["astar", "paper"]
    rows = compare_rows(results, results[0].cost)
    table = compare_table(rows)
    assert table.splitlines()[0].startswith("| planner | status | W")
    assert len(table.splitlines()) == 4


def test_compare_warms_each_planner_up_before_timing_it():
    problem = lab("case1")
    seen = []

    class Spy:
        def solve(self, p, *, seed=None, callback=None):
            seen.append(p.grid.shape)
            return AStar().solve(p)

    import antpath.planners as planners
    planners.PLANNERS["spy"] = Spy
    try:
        results = compare(problem, ["spy"])
    finally:
        del planners.PLANNERS["spy"]
    assert seen == [(3, 1, 1), problem.grid.shape]  # the warm-up first, then the timed run
    assert results[0].solved
