"""Flights in a study: ``[[flights]]`` tables run ``fly`` tasks into the same table,
through ``antpath study`` in-process."""

from __future__ import annotations

import json
import logging

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from antpath import CostModel, Problem
from antpath.cli import main
from antpath.exact import AStar
from antpath.fly import Sensor, fly, load_prior
from antpath.io.maps import load_scene
from antpath.study.run import run_study
from antpath.study.store import SCHEMA
from antpath.study.tasks import FLIGHT_COLUMNS, ROW_COLUMNS

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")

SPEC = """
[study]
seeds = 2
climb_weight = 1.0

[[maps]]
path = "lab"
named = ["case1", "case2"]

[[planners]]
name = "astar"

[[flights]]
planner = "dstar"
sensor_range = [3, 8]

[[flights]]
planner = "paper"
sensor_range = 3
repair = ["restart", "keep"]
params = { iterations = 6 }
"""
TIMES = ("elapsed_s", "planning_s", "replan_p50_s", "replan_p95_s", "replan_max_s")


def _spec(tmp_path, text=SPEC):
    f = tmp_path / "study.toml"
    f.write_text(text)
    return f


def _rows(out):
    return pq.read_table(out / "results.parquet").to_pylist()


def _study(capsys, *argv):
    code = main(["study", *map(str, argv)])
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def test_a_study_flies_its_flights_into_the_results_table(tmp_path, capsys):
    out = tmp_path / "out"
    code, text, err = _study(capsys, _spec(tmp_path), "--out", out, "--workers", "1")
    # per scenario: astar, dstar x 2 ranges (no seed), paper x 2 repairs x 2 seeds
    assert code == 0 and "study: 14 tasks (14 run now" in text, err
    rows = _rows(out)
    scene = load_scene("lab")
    cost = CostModel(climb_weight=1.0)
    for case in ("case1", "case2"):
        mine = [r for r in rows if r["scenario"] == case]
        plan = [r for r in mine if r["kind"] == "plan"]
        flights = [r for r in mine if r["kind"] == "fly"]
        assert len(plan) == 1 and all(plan[0][c] is None for c in FLIGHT_COLUMNS[1:])
        assert len(flights) == 6
        start, goal = scene.pairs[case]
        optimum = AStar().solve(Problem(scene.grid, start, goal, cost=cost)).cost
        for r in flights:
            assert r["status"] == "solved" and r["valid"] is True and r["error"] is None
            assert r["optimum"] == optimum == plan[0]["optimum"]
            assert r["cost"] >= optimum - 1e-9
            assert r["ratio"] == pytest.approx(r["cost"] / optimum)
            assert r["gap"] == pytest.approx(r["ratio"] - 1)
            assert r["replans"] >= 1 and r["steps"] == r["cells"] - 1
            assert r["replan_p50_s"] <= r["replan_p95_s"] <= r["replan_max_s"] \
                <= r["planning_s"]
            s = json.loads(r["params"])
            assert r["seed"] is None if r["planner"] == "dstar" else r["seed"] in (0, 1)
            if r["planner"] == "paper":
                assert s["repair"] in ("restart", "keep") and s["colony"]["iterations"] == 6
        # the row is the flight that `fly` flies by hand
        d = next(r for r in flights if r["planner"] == "dstar"
                 and json.loads(r["setting"])["sensor_range"] == 3)
        by_hand = fly(scene.grid, start, goal, sensor=Sensor(3.0), cost=cost)
        assert d["cost"] == by_hand.cost and d["replans"] == len(by_hand.replans)
    summary = (out / "summary.md").read_text()
    assert "## Flights" in summary and "| lab | dstar | sensor_range = 3 | 2 | 0 | 2 |" in summary
    # a rerun finds every task done
    code, text, _ = _study(capsys, _spec(tmp_path), "--out", out, "--workers", "1")
    assert code == 0 and "(0 run now, 14 from earlier runs)" in text


def _same(rows):
    return [{k: v for k, v in r.items() if k not in TIMES} for r in rows]


def test_flights_reproduce_bit_for_bit_in_this_process_the_pool_and_dask(tmp_path):
    from antpath.study.engine import Inline, ProcessPool, make_executor

    occ = load_scene("lab").grid.occupancy.copy()
    occ[tuple(np.argwhere(occ)[::2].T)] = False
    np.save(tmp_path / "old.npy", occ)      # a prior map file travels to the workers too
    spec = _spec(tmp_path, SPEC.replace('named = ["case1", "case2"]', 'named = ["case1"]')
                 + '\n[[flights]]\nplanner = "astar"\nsensor_range = 3\nprior = "old.npy"\n')
    runs = {}
    executors = [("inline", Inline()), ("pool", ProcessPool(2))]
    try:
        import distributed  # noqa: F401
        executors.append(("dask", make_executor(2, "local")))
    except ImportError:
        pass
    for name, executor in executors:
        logging.getLogger("distributed").setLevel(logging.ERROR)
        run_study(spec, tmp_path / name, executor, quiet=True)
        runs[name] = _same(_rows(tmp_path / name))
    first = runs.pop("inline")
    assert all(r["status"] == "solved" for r in first)
    for rows in runs.values():
        assert rows == first


@pytest.mark.parametrize("table, key, message", [
    ('planner = "paper"\nrepair = "forget"', "flights[0]", "repair strategy must be one of"),
    ('planner = "dstar"\nrepair = "keep"', "flights[0]", "is exact"),
    ('planner = "dijkstra"', "flights[0]", "planner must be one of"),
    ("sensor_range = 0", "flights[0]", "sensor range"),
    ('prior = "maybe"', "flights[0]", "prior must be one of none, true or a map file, "
                                      "got 'maybe': no file"),
    ('prior = "flat.npy"', "flights[0]", "flat.npy is 10x10x4 cells of 1 m, but map 'lab' "
                                         "is 10x10x5 cells of 1 m"),
    ('prior = "walled.npy"', "flights[0]", "the goal 2,6,1 of scenario 'case1' of map 'lab' "
                                           "is inside an obstacle of the prior"),
    ("prior = 3", "flights[0]", "prior must be one of none, true or a map file, got 3"),
    ("altitude = 3", "flights[0]", "unknown key 'altitude'"),
    ("sensor_range = []", "flights[0].sensor_range", "an axis needs at least one value"),
    ('events = "doors.csv"', "flights[0]", "outside the 10x10x5 grid"),
])
def test_flight_spec_errors_name_the_file_and_key(tmp_path, capsys, table, key, message):
    (tmp_path / "doors.csv").write_text("step,x,y,z,state\n2,40,1,0,occupied\n")
    lab = load_scene("lab").grid
    np.save(tmp_path / "flat.npy", np.zeros((10, 10, 4), bool))
    walled = lab.occupancy.copy()
    walled[load_scene("lab").pairs["case1"][1]] = True
    np.save(tmp_path / "walled.npy", walled)
    text = SPEC.split("[[flights]]")[0].replace('[[planners]]\nname = "astar"\n', "")
    spec = _spec(tmp_path, text + "[[flights]]\n" + table + "\n")
    code, _, err = _study(capsys, spec, "--out", tmp_path / "o")
    assert code == 2 and f"study.toml: {key}: " in err and message in err, err
    assert err.count("\n") == 1 and not (tmp_path / "o").exists()


def test_a_study_of_flights_only_with_events_and_a_true_prior(tmp_path, capsys):
    """A door closes on a fully known map: the flight learns of it by sensing and flies
    round; with the prior the flight costs the optimum when nothing changes."""
    scene = load_scene("lab")
    start, goal = scene.pairs["case1"]
    path = AStar().solve(Problem(scene.grid, start, goal)).path
    door = path[len(path) // 2]
    (tmp_path / "doors.csv").write_text(
        f"step,x,y,z,state\n1,{door[0]},{door[1]},{door[2]},occupied\n")
    text = SPEC.split("[[planners]]")[0] + \
        '[[flights]]\nplanner = "astar"\nprior = "true"\nevents = ["doors.csv"]\n' \
        '[[flights]]\nplanner = "astar"\nprior = "true"\n'
    text = text.replace('named = ["case1", "case2"]', 'named = ["case1"]')
    code, out, err = _study(capsys, _spec(tmp_path, text), "--out", tmp_path / "o",
                            "--workers", "1")
    assert code == 0, err
    rows = {json.loads(r["setting"]).get("events") is not None: r
            for r in _rows(tmp_path / "o")}
    assert rows[False]["ratio"] == 1.0 and rows[False]["replans"] == 1
    assert rows[True]["status"] == "solved" and rows[True]["replans"] >= 2
    assert rows[True]["cost"] >= rows[False]["cost"]
    assert json.loads(rows[True]["params"])["events"] == [[1, *map(int, door), "occupied"]]


def test_a_part_file_from_before_flights_is_read_with_the_flight_columns_null(tmp_path,
                                                                            capsys):
    out = tmp_path / "out"
    spec = _spec(tmp_path, SPEC.split("[[flights]]")[0])
    assert _study(capsys, spec, "--out", out, "--workers", "1")[0] == 0
    part = next((out / "parts").glob("part-*.parquet"))
    old = pq.read_table(part).drop_columns(list(FLIGHT_COLUMNS))
    assert old.schema.names == [n for n, _ in ROW_COLUMNS if n not in FLIGHT_COLUMNS]
    pq.write_table(old, part)
    (out / "results.parquet").unlink()
    code, text, _ = _study(capsys, spec, "--out", out, "--workers", "1")
    assert code == 0 and "0 run now" in text
    table = pq.read_table(out / "results.parquet")
    assert table.schema == SCHEMA and table.column("kind").to_pylist() == ["plan", "plan"]
    assert pa.compute.all(pa.compute.is_null(table.column("ratio"))).as_py()
    assert np.all(np.isfinite(table.column("cost").to_numpy()))


def test_a_prior_map_file_is_flown_as_fly_known_flies_it_and_names_its_tasks(tmp_path,
                                                                            capsys):
    """``prior = "FILE"``: the map known at take-off read as ``antpath fly --known`` reads
    it (relative to the spec); the rows are the flights flown by hand with that prior; the
    file's content is in the task ids, so a changed file is flown again."""
    scene = load_scene("lab")
    occ = scene.grid.occupancy.copy()
    occ[tuple(np.argwhere(occ)[::2].T)] = False     # an outdated map: half the obstacles
    (tmp_path / "maps").mkdir()
    np.save(tmp_path / "maps" / "old.npy", occ)
    text = SPEC.split("[[planners]]")[0] + \
        '[[flights]]\nplanner = "dstar"\nsensor_range = 3\nprior = ["maps/old.npy", "lab"]\n'
    out = tmp_path / "o"
    code, _, err = _study(capsys, _spec(tmp_path, text), "--out", out, "--workers", "1")
    assert code == 0, err
    rows = _rows(out)
    assert len(rows) == 4 and all(r["status"] == "solved" for r in rows)
    for r in rows:
        given = json.loads(r["setting"])["prior"]
        prior = load_prior(tmp_path / "maps" / "old.npy" if given != "lab" else "lab",
                           scene.grid)
        start, goal = scene.pairs[r["scenario"]]
        by_hand = fly(scene.grid, start, goal, prior=prior, sensor=Sensor(3.0),
                      cost=CostModel(climb_weight=1.0))
        assert r["cost"] == by_hand.cost and r["replans"] == len(by_hand.replans)
        assert json.loads(r["params"])["prior"] == given
    truth = [r for r in rows if json.loads(r["setting"])["prior"] == "lab"]
    assert all(r["ratio"] == 1.0 and r["replans"] == 1 for r in truth)
    # the same file: nothing to run; its content changed: its two tasks run again
    code, text_out, _ = _study(capsys, _spec(tmp_path, text), "--out", out, "--workers", "1")
    assert code == 0 and "(0 run now, 4 from earlier runs)" in text_out
    occ[:] = False
    np.save(tmp_path / "maps" / "old.npy", occ)
    code, text_out, _ = _study(capsys, _spec(tmp_path, text), "--out", out, "--workers", "1")
    assert code == 0 and "(2 run now, 2 from earlier runs)" in text_out
