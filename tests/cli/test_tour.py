"""``antpath tour``'s inputs: TSPLIB weights and coordinates, waypoint files,
degenerate instances -- an answer or one line at exit 2, never a wrong answer at exit 0."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from antpath.errors import AntpathError, InvalidParameterError
from antpath.io.tsplib import MAX_TOUR_TOTAL, max_weight, parse_tsplib
from antpath.mission import read_waypoints
from antpath.tour import plan_tour, solve_order
from antpath.tour.heldkarp import held_karp
from helpers import grid, run

#: two free cells of the lab scene
FREE = ("7,1,0", "6,0,0")


def refused(code, out, err, *must):
    assert code == 2, err
    assert err.count("\n") == 1 and err.startswith("antpath: error: "), err
    for m in must:
        assert m in err, err


def explicit(n, body, fmt="FULL_MATRIX"):
    return (f"NAME : t\nTYPE : TSP\nDIMENSION : {n}\nEDGE_WEIGHT_TYPE : EXPLICIT\n"
            f"EDGE_WEIGHT_FORMAT : {fmt}\nEDGE_WEIGHT_SECTION\n{body}\nEOF\n")


def coords(kind, rows):
    body = "\n".join(f"{i} {' '.join(map(str, r))}" for i, r in enumerate(rows, 1))
    return (f"NAME : c\nTYPE : TSP\nDIMENSION : {len(rows)}\nEDGE_WEIGHT_TYPE : {kind}\n"
            f"NODE_COORD_SECTION\n{body}\nEOF\n")


# ------------------------------------------------------------------ TSPLIB weights
@pytest.mark.parametrize("bad", ["nan", "inf", "-inf", "1e300", "-1", "-0.5"])
@pytest.mark.parametrize("fmt", ["FULL_MATRIX", "UPPER_ROW", "LOWER_DIAG_ROW"])
def test_a_weight_that_is_not_finite_non_negative_and_bounded_is_refused(capsys, tmp_path,
                                                                         bad, fmt):
    body = {"FULL_MATRIX": f"0 {bad} 1\n1 0 1\n1 1 0", "UPPER_ROW": f"{bad} 1\n1",
            "LOWER_DIAG_ROW": f"0\n{bad} 0\n1 1 0"}[fmt]
    f = tmp_path / "w.tsp"
    f.write_text(explicit(3, body, fmt))
    code, out, err = run(capsys, "tour", f, "--out", tmp_path / "r.json")
    refused(code, out, err, str(f), "node 1", "node 2")
    assert not (tmp_path / "r.json").exists()


@pytest.mark.parametrize("kind, far", [("EUC_2D", 4e18), ("EUC_2D", 1e300), ("ATT", 1e200),
                                       ("MAN_2D", 1e300), ("CEIL_2D", 3e15),
                                       ("MAX_2D", 1e19)])
def test_coordinates_whose_distances_could_overflow_a_tour_are_refused(capsys, tmp_path,
                                                                       kind, far):
    f = tmp_path / "far.tsp"
    f.write_text(coords(kind, [(0, 0), (far, 0), (far, far), (0, far)]))
    code, out, err = run(capsys, "tour", f)
    refused(code, out, err, str(f), str(max_weight(4)))
    assert "warning" not in err


def test_the_bound_is_just_large_enough_and_the_length_exact():
    n = 4
    top = max_weight(n)
    inst = parse_tsplib(explicit(n, f"0 {top} 0 0\n{top} 0 0 0\n0 0 0 {top}\n0 0 {top} 0"))
    assert inst.matrix.max() == top
    with pytest.raises(AntpathError, match="above"):
        parse_tsplib(explicit(n, f"0 {top + 1} 0 0\n1 0 0 0\n0 0 0 1\n0 0 1 0"))
    # a tour of n legs at the bound sums to at most MAX_TOUR_TOTAL: exact in float64 too
    assert n * top <= MAX_TOUR_TOTAL and float(n * top) == n * top


def test_a_tour_at_the_largest_weights_reports_its_exact_positive_length(capsys, tmp_path):
    top = max_weight(4)
    f = tmp_path / "top.tsp"
    f.write_text(explicit(4, "\n".join(" ".join("0" if i == j else str(top) for j in range(4))
                                       for i in range(4))))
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
    f.write_text(coords("EUC_2D", [(1, 1)] * n))
    code, out, err = run(capsys, "tour", f, "--out", "-")
    assert code == 0, err
    rec = json.loads(out)
    assert rec["length"] == 0 and sorted(rec["order"]) == list(range(n))
    z = tmp_path / "zero.tsp"
    z.write_text(explicit(n, "\n".join(" ".join(["0"] * n) for _ in range(n))))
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


def test_a_dimension_beyond_memory_is_refused_by_the_reader(capsys, tmp_path, monkeypatch):
    import antpath.mission.tour as mission_tour

    monkeypatch.setattr(mission_tour, "max_order_nodes", lambda: 3)
    f = tmp_path / "four.tsp"
    f.write_text(coords("EUC_2D", [(0, 0), (1, 0), (1, 1), (0, 1)]))
    code, out, err = run(capsys, "tour", f)
    refused(code, out, err, "does not fit in memory", "got 4")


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


def test_twenty_identical_waypoints_are_a_tour_of_cost_0(capsys, tmp_path):
    f = tmp_path / "same.csv"
    f.write_text("7,1,0\n" * 20)
    code, out, err = run(capsys, "tour", "lab", "--waypoints", f, "--out", "-")
    assert code == 0, err
    rec = json.loads(out)
    assert rec["cost"] == 0 and sorted(rec["order"]) == list(range(20))


# ------------------------------------------------------------------ options and targets
WPS = ["--waypoint", FREE[0], "--waypoint", FREE[1]]


@pytest.mark.parametrize("opts", [["--climb-weight", "0"], ["--smooth", "spline"],
                                  ["--unknown", "occupied"], ["--uav-radius", "0.2"],
                                  ["--corner", "loose"], ["--resolution", "0.5"]])
def test_map_options_on_a_tsplib_file_are_refused_not_ignored(capsys, tmp_path, opts):
    f = tmp_path / "t.tsp"
    f.write_text(coords("EUC_2D", [(0, 0), (1, 0), (1, 1)]))
    code, out, err = run(capsys, "tour", f, *opts)
    refused(code, out, err, opts[0], "TSPLIB")


def test_the_record_leaves_out_a_leg_matrix_past_the_bound(monkeypatch):
    import antpath.tour.api as api

    g = grid((5, 5, 1))
    t = plan_tour(g, [(4, 4, 0), (0, 0, 0), (4, 0, 0)])
    assert len(t.to_dict()["leg_costs"]) == 3
    monkeypatch.setattr(api, "RECORD_LEG_COSTS_MAX", 2)
    assert t.to_dict()["leg_costs"] is None
