"""The mission pipeline as a library: a path and a tour planned, checked, smoothed and
written without the command line, with the options and checks both share."""

from __future__ import annotations

import dataclasses
import json
import math
import os

import numpy as np
import pytest

from antpath import InvalidParameterError, PathInvalid, Result
from antpath.export import GeoReference
from antpath.mission import (
    Endpoints,
    MissionOptions,
    compare_on_map,
    export_mission,
    fly_tour,
    plan_mission,
    read_waypoints,
    write_record,
)
from antpath.planners import PLANNERS

LAB_W = 10.7067  # lab case 1 under strict corners, k = 1 (the paper's optimum)


def test_a_library_user_plans_a_mission_without_the_command_line(tmp_path):
    options = MissionOptions(smooth="shortcut", export=tmp_path / "m.csv",
                             out=tmp_path / "r.json")
    m = plan_mission("lab", Endpoints(pair="case1"), options, planner="astar")
    assert m.solved and round(m.flight.cost, 4) == LAB_W
    assert m.flyable.method == "shortcut" and len(m.flyable.waypoints_m) < len(m.flight.path)
    assert not (tmp_path / "m.csv").exists()        # planning writes nothing
    export_mission(m)
    rows = (tmp_path / "m.csv").read_text().splitlines()
    assert rows[0] == "x_m,y_m,z_m" and len(rows) == len(m.flyable.waypoints_m) + 1
    write_record(m.record(), options.out)
    record = json.loads((tmp_path / "r.json").read_text())
    assert record["stats"]["map_source"] == "lab"
    assert record["stats"]["smoothing"]["method"] == "shortcut"
    assert "inflation" not in record["stats"] and record["cost"] == m.flight.cost


def test_a_colony_mission_is_seeded_and_its_options_reach_the_planner():
    a = plan_mission("lab", Endpoints(pair="case2"), colony={"ants": 5, "iterations": 4},
                     seed=3)
    b = plan_mission("lab", Endpoints(pair="case2"), colony={"ants": 5, "iterations": 4},
                     seed=3)
    assert a.flight.params["ants"] == 5 and a.flight.seed == 3
    assert np.array_equal(a.flight.path, b.flight.path) and a.flight.cost == b.flight.cost
    with pytest.raises(InvalidParameterError, match="--ants: colony options need"):
        plan_mission("lab", Endpoints(pair="case2"), planner="astar", colony={"ants": 5})


def test_the_clearance_inflates_and_is_recorded_and_a_useless_one_warns():
    told = []
    m = plan_mission("lab", Endpoints(pair="case1"), MissionOptions(uav_radius=0.1),
                     planner="astar", on_warning=told.append)
    assert m.inflation == {"uav_radius": 0.1, "margin": 0.0, "clearance": 0.1,
                           "measure": "centre", "cells_blocked": 0}
    assert len(told) == 1 and told[0].startswith("clearance 0.1 m blocks no extra cell")
    with pytest.warns(UserWarning, match="blocks no extra cell"):  # by default, a warning
        plan_mission("lab", Endpoints(pair="case1"), MissionOptions(margin=0.1),
                     planner="astar")


@pytest.mark.parametrize("kw, match", [
    ({"home": GeoReference(47.0, 8.0, 400.0)}, "--home needs --export"),
    ({"heading_deg": 0.0}, "--heading needs --export"),
    ({"firmware": "px4"}, "--firmware needs --export"),
    ({"plot_formats": ("png",)}, "--plot-formats needs --plot"),
    ({"clearance_measure": "cell"}, "--clearance-measure needs --uav-radius"),
    ({"uav_radius": -1.0}, "uav_radius must be a finite number >= 0"),
    ({"margin": math.nan}, "margin must be a finite number"),
    ({"smooth": "bezier"}, "smooth must be one of none, shortcut, spline"),
    ({"corner": "round"}, "corner must be one of strict, loose"),
    ({"plot": "f", "plot_formats": ("gif",)}, "plot_formats must be one of"),
])
def test_mission_options_are_checked_when_made(kw, match):
    with pytest.raises(InvalidParameterError, match=match):
        MissionOptions(**kw)


def test_a_modifier_with_its_base_is_taken_and_options_are_frozen():
    o = MissionOptions(export="m.plan", home=GeoReference(47.0, 8.0, 400.0), heading_deg=30)
    assert o.geo.heading_deg == 30 and o.firmware_type == "px4"
    with pytest.raises(dataclasses.FrozenInstanceError):
        o.smooth = "spline"


def test_moving_ai_rules_apply_to_a_copy_and_other_given_rules_are_refused(tmp_path):
    scen = tmp_path / "lab.3dscen"
    scen.write_text("version 1\nlab\n7 1 0 2 6 1 8.7067 1.0\n")
    options = MissionOptions()
    m = plan_mission("lab", Endpoints(scen=scen, line=0), options, planner="astar")
    assert m.options.climb_weight == 0.0 and m.options.corner == "strict"
    assert options.climb_weight is None            # the caller's options are not changed
    assert m.scenario.optimal == 8.7067 and m.flight.problem.cost.climb_weight == 0.0
    with pytest.raises(InvalidParameterError, match="--climb-weight 1.0 differs from"):
        plan_mission("lab", Endpoints(scen=scen, line=0), MissionOptions(climb_weight=1.0))
    with pytest.raises(InvalidParameterError, match="--pair cannot be combined with --scen"):
        plan_mission("lab", Endpoints(scen=scen, line=0, pair="case1"), options)
    with pytest.raises(InvalidParameterError, match="--line 3: .* has scenarios 0..0"):
        plan_mission("lab", Endpoints(scen=scen, line=3), options)


def test_a_missing_end_and_an_unknown_pair_are_named():
    with pytest.raises(InvalidParameterError, match="antpath plan: a goal is needed"):
        plan_mission("lab", Endpoints(start=(7, 1, 0)))
    with pytest.raises(InvalidParameterError, match="no pair 'case9' in map 'lab'"):
        plan_mission("lab", Endpoints(pair="case9"))


def test_output_targets_are_checked_before_the_map_is_read(tmp_path):
    (tmp_path / "d").mkdir()
    with pytest.raises(InvalidParameterError, match="is a folder, not a file"):
        plan_mission("no-such-map.toml", Endpoints(pair="x"), MissionOptions(out=tmp_path / "d"))


def test_a_tour_mission_flies_the_same_steps_leg_by_leg(tmp_path):
    told = []
    wps = [(7, 1, 0), (2, 6, 1), (1, 9, 0), (9, 2, 2)]
    m = fly_tour("lab", MissionOptions(uav_radius=0.1, smooth="shortcut",
                                       export=tmp_path / "t.csv"),
                 waypoints=wps, on_warning=told.append)
    assert told and told[0].startswith("clearance 0.1 m blocks no extra cell")
    assert m.flight is m.tour.flight and m.flight.planner == "tour"
    assert m.inflation["cells_blocked"] == 0
    # the flyable waypoints keep every stop of the tour
    stops = m.flight.problem.grid.cell_to_world(m.tour.stops).reshape(-1, 3)
    assert np.array_equal(m.flyable.waypoints_m[m.flyable.stats["stop_index"]], stops)
    record = m.record()
    assert record["stats"]["smoothing"]["waypoints"] == len(m.flyable.waypoints_m)
    assert record["order"] == m.tour.order and record["stats"]["map_source"] == "lab"
    export_mission(m)
    assert len((tmp_path / "t.csv").read_text().splitlines()) == len(m.flyable.waypoints_m) + 1


def test_a_tour_mission_without_waypoints_is_refused():
    with pytest.raises(InvalidParameterError, match="antpath tour: no waypoints"):
        fly_tour("lab")


class _Cheat:
    """A planner that jumps from start to goal in one move, called solved."""

    def solve(self, problem, *, seed=None, callback=None):
        path = np.array([problem.start, problem.goal])
        c = problem.cost.path_cost(path)
        return Result(status="solved", planner="cheat", problem=problem, path=path,
                      cost=c.cost, length=c.length, climb=c.climb, seed=seed, params={},
                      elapsed_s=0.0)


def test_compare_measures_against_a_reference_and_never_hands_out_a_broken_path(monkeypatch):
    c = compare_on_map("lab", Endpoints(pair="case1"), ["paper"], params={"iterations": 5})
    assert round(c.optimum, 4) == LAB_W and [r.planner for r in c.results] == ["paper"]
    assert c.rows[0]["gap_pct"] == pytest.approx((c.results[0].cost / c.optimum - 1) * 100)
    monkeypatch.setitem(PLANNERS, "cheat", _Cheat)
    with pytest.raises(PathInvalid):
        compare_on_map("lab", Endpoints(pair="case1"), ["cheat"])
    with pytest.raises(PathInvalid):
        plan_mission("lab", Endpoints(pair="case1"), planner="cheat")


# ------------------------------------------------------------------ the commands share them
def _run(capsys, *argv):
    from antpath.cli import main

    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_the_study_row_has_the_columns_of_the_table_in_order():
    from antpath.study.spec import Rules
    from antpath.study.store import SCHEMA
    from antpath.study.tasks import ROW_COLUMNS, query_task, task_row

    task = query_task("lab", "k", "q", (0, 0, 0), (1, 0, 0), "astar", {}, None,
                      Rules("strict", 1.0, "ascent"))
    row = task_row(task)
    assert list(row) == [n for n, _ in ROW_COLUMNS] == SCHEMA.names
    assert row["status"] == "error" and row["success"] is False and row["gap"] is None


# ------------------------------------------------------------------ waypoint files

@pytest.mark.parametrize("first", ["1.5,0,0", "nan,0,0", "inf,1,0", "1e3,0,0", "--1,0,0",
                                   "\u00b2,0,0", "0x1,0,0", "1,2", "1,2,3,4"])
def test_a_first_row_that_is_no_header_by_name_is_never_dropped(tmp_path, first):
    f = tmp_path / "w.csv"
    f.write_text(f"{first}\n7,1,0\n6,0,0\n")
    with pytest.raises(InvalidParameterError, match="line 1") as exc:
        read_waypoints(f)
    assert "\n" not in str(exc.value)


@pytest.mark.parametrize("header", ["x,y,z", "X;Y;Z", "x_cell, y_cell, z_cell", "# c\nx,y,z"])
def test_a_header_by_name_is_skipped_and_signs_are_read(tmp_path, header):
    f = tmp_path / "w.csv"
    f.write_text(f"{header}\n+7,1,0\n\n6,0,0  # a comment\n")
    assert read_waypoints(f) == [(7, 1, 0), (6, 0, 0)]


def test_waypoints_from_a_fifo_are_read_like_a_file(capsys, tmp_path):
    import threading

    fifo = tmp_path / "w.fifo"
    os.mkfifo(fifo)

    def writer():
        with open(fifo, "w") as fh:
            fh.write("x,y,z\n7,1,0\n6,0,0\n")
    t = threading.Thread(target=writer)
    t.start()
    assert read_waypoints(fifo) == [(7, 1, 0), (6, 0, 0)]
    t.join()
