"""``antpath tour``: a tour on a map (its record, figures, view and export, an open tour from
a start, unreachable waypoints named) and on a TSPLIB file; its inputs -- TSPLIB weights and
coordinates, waypoint files, degenerate instances -- an answer or one line at exit 2, never a
wrong answer at exit 0; its options (map options refused on a TSPLIB file, workers capped).
The tour library is tested in test_tour.py, the leg searches (--legs) in test_tour_legs.py."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from antpath import Problem, validate_path
from antpath.io import load_scene
from antpath.io.tsplib import max_weight
from helpers import TSPLIB, grid, refused, run, tsplib_coords, tsplib_explicit

#: a tour of two free cells of the lab scene
WPS = ["--waypoint", "7,1,0", "--waypoint", "6,0,0"]


# ------------------------------------------------------------------ TSPLIB weights
@pytest.mark.parametrize("bad", ["nan", "inf", "-inf", "1e300", "-1", "-0.5"])
@pytest.mark.parametrize("fmt", ["FULL_MATRIX", "UPPER_ROW", "LOWER_DIAG_ROW"])
def test_a_weight_that_is_not_finite_non_negative_and_bounded_is_refused(capsys, tmp_path,
                                                                         bad, fmt):
    body = {"FULL_MATRIX": f"0 {bad} 1\n1 0 1\n1 1 0", "UPPER_ROW": f"{bad} 1\n1",
            "LOWER_DIAG_ROW": f"0\n{bad} 0\n1 1 0"}[fmt]
    f = tmp_path / "w.tsp"
    f.write_text(tsplib_explicit(3, body, fmt))
    code, out, err = run(capsys, "tour", f, "--out", tmp_path / "r.json")
    refused(code, out, err, str(f), "node 1", "node 2")
    assert not (tmp_path / "r.json").exists()


@pytest.mark.parametrize("kind, far", [("EUC_2D", 4e18), ("EUC_2D", 1e300), ("ATT", 1e200),
                                       ("MAN_2D", 1e300), ("CEIL_2D", 3e15),
                                       ("MAX_2D", 1e19)])
def test_coordinates_whose_distances_could_overflow_a_tour_are_refused(capsys, tmp_path,
                                                                       kind, far):
    f = tmp_path / "far.tsp"
    f.write_text(tsplib_coords([(0, 0), (far, 0), (far, far), (0, far)], kind))
    code, out, err = run(capsys, "tour", f)
    refused(code, out, err, str(f), str(max_weight(4)))
    assert "warning" not in err


def test_a_tour_at_the_largest_weights_reports_its_exact_positive_length(capsys, tmp_path):
    top = max_weight(4)
    f = tmp_path / "top.tsp"
    f.write_text(tsplib_explicit(4, "\n".join(" ".join("0" if i == j else str(top)
                                                        for j in range(4)) for i in range(4))))
    code, out, err = run(capsys, "tour", f, "--out", "-")
    assert code == 0, err
    assert json.loads(out)["length"] == 4 * top


@pytest.mark.parametrize("body, what", [
    ("1 0 0\n2 1\n3 2 2", "expected 'id x y'"),           # a coordinate missing
    ("1 0 0\n2 1 1 1\n3 2 2", "coordinates"),             # 2 and 3 coordinates mixed
    ("1 0 0\n2 1 1\n2 2 2", "listed twice"),              # a node id twice (not: last wins)
])
def test_malformed_node_coordinates_are_one_line(capsys, tmp_path, body, what):
    f = tmp_path / "m.tsp"
    f.write_text("NAME : m\nTYPE : TSP\nDIMENSION : 3\nEDGE_WEIGHT_TYPE : EUC_2D\n"
                 f"NODE_COORD_SECTION\n{body}\nEOF\n")
    code, out, err = run(capsys, "tour", f)
    refused(code, out, err, str(f), what)


@pytest.mark.parametrize("n", [3, 5, 20])
def test_all_cities_at_one_point_or_a_zero_matrix_is_a_tour_of_length_0(capsys, tmp_path, n):
    f = tmp_path / "same.tsp"
    f.write_text(tsplib_coords([(1, 1)] * n))
    code, out, err = run(capsys, "tour", f, "--out", "-")
    assert code == 0, err
    rec = json.loads(out)
    assert rec["length"] == 0 and sorted(rec["order"]) == list(range(n))
    z = tmp_path / "zero.tsp"
    z.write_text(tsplib_explicit(n, "\n".join(" ".join(["0"] * n) for _ in range(n))))
    code, out, err = run(capsys, "tour", z, "--out", "-")
    assert code == 0, err
    assert json.loads(out)["length"] == 0


def test_a_device_that_never_ends_is_cut_by_the_size_limit(capsys, tmp_path):
    f = tmp_path / "zero.tsp"
    os.symlink("/dev/zero", f)
    code, out, err = run(capsys, "tour", f)
    refused(code, out, err, str(f), "MiB")


def test_binary_bytes_in_a_tsplib_file_are_one_line(capsys, tmp_path):
    f = tmp_path / "bin.tsp"
    f.write_bytes(b"NAME : \xff\xfe\x00\n")
    code, out, err = run(capsys, "tour", f)
    refused(code, out, err, str(f), "UTF-8")


def test_a_dimension_beyond_memory_is_refused_by_the_reader(capsys, tmp_path, monkeypatch):
    import antpath.mission.tour as mission_tour

    monkeypatch.setattr(mission_tour, "max_order_nodes", lambda: 3)
    f = tmp_path / "four.tsp"
    f.write_text(tsplib_coords([(0, 0), (1, 0), (1, 1), (0, 1)]))
    code, out, err = run(capsys, "tour", f)
    refused(code, out, err, "does not fit in memory", "got 4")


# ------------------------------------------------------------------ waypoint files


@pytest.mark.parametrize("content", [b"\xff\xfe,0,0\n", b"99999999999999999999999,0,0\n",
                                     b"7,1,0\n-99999999999999999999999,0,0\n"])
def test_binary_or_huge_waypoints_are_one_line(capsys, tmp_path, content):
    f = tmp_path / "w.csv"
    f.write_bytes(content)
    code, out, err = run(capsys, "tour", "lab", "--waypoints", f)
    refused(code, out, err)


def test_a_huge_waypoint_option_is_one_line(capsys):
    code, out, err = run(capsys, "tour", "lab", "--waypoint", "99999999999999999999999,0,0")
    refused(code, out, err, "outside any grid")


def test_waypoints_from_dev_zero_are_cut(capsys):
    code, out, err = run(capsys, "tour", "lab", "--waypoints", "/dev/zero")
    refused(code, out, err, "/dev/zero", "MiB")


def test_twenty_identical_waypoints_are_a_tour_of_cost_0(capsys, tmp_path):
    f = tmp_path / "same.csv"
    f.write_text("7,1,0\n" * 20)
    code, out, err = run(capsys, "tour", "lab", "--waypoints", f, "--out", "-")
    assert code == 0, err
    rec = json.loads(out)
    assert rec["cost"] == 0 and sorted(rec["order"]) == list(range(20))


# ------------------------------------------------------------------ options


@pytest.mark.parametrize("opts", [["--climb-weight", "0"], ["--smooth", "spline"],
                                  ["--unknown", "occupied"], ["--uav-radius", "0.2"],
                                  ["--corner", "loose"], ["--resolution", "0.5"]])
def test_map_options_on_a_tsplib_file_are_refused_not_ignored(capsys, tmp_path, opts):
    f = tmp_path / "t.tsp"
    f.write_text(tsplib_coords([(0, 0), (1, 0), (1, 1)]))
    code, out, err = run(capsys, "tour", f, *opts)
    refused(code, out, err, opts[0], "TSPLIB")


# ------------------------------------------------------------------ a tour on a map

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
    f.write_text(tsplib_coords([(0, 0), (0, 1), (1, 1), (1, 0)], name="t"))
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
    f.write_text(tsplib_coords([(0, 0), (0, 1), (1, 1), (1, 0)], name="t"))
    code, _, err = run(capsys, "tour", f, "--waypoint", "0,0,0")
    assert code == 2 and "--waypoint" in err
    out = tmp_path / "t.json"
    code, _, _ = run(capsys, "tour", f, "--out", out)
    rec = json.loads(out.read_text())
    assert code == 0 and rec["length"] == 4 and rec["params"]["method"] == "held_karp"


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


def test_tour_workers_beyond_the_cores_are_capped(capsys, tmp_path):
    f = tmp_path / "t.tsp"
    f.write_text(tsplib_coords([(0, 0), (3, 0), (0, 4)], name="t"))
    code, out, err = run(capsys, "tour", f, "--workers", "1000000")
    assert code == 0 and "length 12" in out
    assert "--workers 1000000 is more than this machine's" in err


def test_tour_warns_like_plan_when_the_clearance_blocks_no_cell(capsys):
    code, _, err = run(capsys, "tour", "lab", "--waypoint", "7,1,0", "--waypoint", "2,6,1",
                        "--uav-radius", "0.1", "--quiet")
    assert code == 0
    assert err == ("antpath: warning: clearance 0.1 m blocks no extra cell at 1 m cells with "
                   "--clearance-measure centre; use --clearance-measure cell for a guarantee "
                   "at every point\n")
