"""The TSPLIB reader: instance sizes, TSPLIB's rounding rules, explicit formats, errors."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from antpath import MapFormatError
from antpath.errors import AntpathError
from antpath.io.tsplib import MAX_TOUR_TOTAL, max_weight, parse_tsplib, read_tsplib, tour_length
from helpers import tsplib_explicit

TSPLIB = Path("/work/shared/benchmarks/tsplib")
needs_tsplib = pytest.mark.skipif(not TSPLIB.is_dir(), reason="needs the shared TSPLIB files")

SIZES = {"a280": 280, "berlin52": 52, "ch130": 130, "ch150": 150, "eil51": 51, "eil76": 76,
         "kroA100": 100, "kroA200": 200, "lin318": 318, "st70": 70}


def head(n, ewt, extra=""):
    return f"NAME : t\nTYPE : TSP\nDIMENSION : {n}\nEDGE_WEIGHT_TYPE : {ewt}\n{extra}"


@needs_tsplib
@pytest.mark.parametrize("name", sorted(SIZES))
def test_shared_instances_have_their_known_sizes(name):
    inst = read_tsplib(TSPLIB / f"{name}.tsp")
    assert inst.name == name and inst.dimension == SIZES[name]
    assert inst.matrix.shape == (SIZES[name],) * 2 and inst.symmetric
    assert inst.edge_weight_type == "EUC_2D" and np.all(np.diag(inst.matrix) == 0)


@needs_tsplib
def test_berlin52_optimal_tour_has_the_known_length():
    # TSPLIB's berlin52.opt.tour (1-based ids), length 7542
    opt = [1, 49, 32, 45, 19, 41, 8, 9, 10, 43, 33, 51, 11, 52, 14, 13, 47, 26, 27, 28, 12,
           25, 4, 6, 15, 5, 24, 48, 38, 37, 40, 39, 36, 35, 34, 44, 46, 16, 29, 50, 20, 23,
           30, 2, 7, 42, 21, 17, 3, 18, 31, 22]
    inst = read_tsplib(TSPLIB / "berlin52.tsp")
    assert tour_length(inst.matrix, np.array(opt) - 1) == 7542


def test_euc_2d_rounds_to_the_nearest_integer():
    m = parse_tsplib(head(3, "EUC_2D", "NODE_COORD_SECTION\n1 0 0\n2 1.5 0\n3 0 2.49\nEOF\n"))
    assert m.matrix[0, 1] == 2 and m.matrix[0, 2] == 2   # nint(1.5) = 2, nint(2.49) = 2


def test_ceil_2d_and_att_and_man_and_max():
    body = "NODE_COORD_SECTION\n1 0 0\n2 3 4.1\nEOF\n"
    assert parse_tsplib(head(2, "CEIL_2D", body)).matrix[0, 1] == 6
    assert parse_tsplib(head(2, "MAN_2D", body)).matrix[0, 1] == 7
    assert parse_tsplib(head(2, "MAX_2D", body)).matrix[0, 1] == 4
    r = math.sqrt((9 + 4.1 ** 2) / 10)                   # 1.6248 -> nint 2 >= r -> 2
    att = parse_tsplib(head(2, "ATT", body)).matrix[0, 1]
    assert att == (round(r) + 1 if round(r) < r else round(r)) == 2
    r2 = math.sqrt((10 * 1.2 ** 2) / 10)                 # 1.2 -> nint 1 < r -> 2
    m = parse_tsplib(head(2, "ATT", f"NODE_COORD_SECTION\n1 0 0\n2 {math.sqrt(10) * 1.2} 0\n"))
    assert r2 == pytest.approx(1.2) and m.matrix[0, 1] == 2


def test_geo_matches_tsplib_reference_distance():
    # two points of TSPLIB's ulysses16 (nodes 1 and 2): d = 509 in the reference code
    m = parse_tsplib(head(2, "GEO", "NODE_COORD_SECTION\n1 38.24 20.42\n2 39.57 26.15\n"))
    assert m.matrix[0, 1] == m.matrix[1, 0] == 509


@pytest.mark.parametrize("fmt, values", [
    ("FULL_MATRIX", "0 1 2\n1 0 3\n2 3 0"),
    ("UPPER_ROW", "1 2\n3"),
    ("LOWER_ROW", "1\n2 3"),
    ("UPPER_DIAG_ROW", "0 1 2\n0 3\n0"),
    ("LOWER_DIAG_ROW", "0\n1 0\n2 3 0"),
    ("UPPER_COL", "1\n2 3"),
    ("LOWER_COL", "1 2\n3"),
])
def test_explicit_formats(fmt, values):
    text = head(3, "EXPLICIT", f"EDGE_WEIGHT_FORMAT : {fmt}\nEDGE_WEIGHT_SECTION\n{values}\n"
                               f"EOF\n")
    assert parse_tsplib(text).matrix.tolist() == [[0, 1, 2], [1, 0, 3], [2, 3, 0]]


def test_an_asymmetric_full_matrix_is_kept():
    text = ("NAME : a\nTYPE : ATSP\nDIMENSION : 2\nEDGE_WEIGHT_TYPE : EXPLICIT\n"
            "EDGE_WEIGHT_FORMAT : FULL_MATRIX\nEDGE_WEIGHT_SECTION\n0 5\n7 0\nEOF\n")
    inst = parse_tsplib(text)
    assert inst.kind == "ATSP" and not inst.symmetric and inst.matrix[1, 0] == 7


@pytest.mark.parametrize("text, words", [
    ("NAME : x\nTYPE : TSP\nEDGE_WEIGHT_TYPE : EUC_2D\n", "no DIMENSION"),
    (head(2, "EUC_9D"), "EDGE_WEIGHT_TYPE"),
    (head(2, "EUC_2D", "NODE_COORD_SECTION\n1 0 0\n"), "nodes 1..2"),
    (head(2, "EUC_2D", "NODE_COORD_SECTION\n1 0 zero\n2 1 1\n"), "line 6"),
    (head(2, "EUC_2D"), "needs a NODE_COORD_SECTION"),
    (head(3, "EXPLICIT", "EDGE_WEIGHT_FORMAT : FULL_MATRIX\nEDGE_WEIGHT_SECTION\n0 1\n"),
     "needs 9"),
    ("NAME : x\nTYPE : CVRP\nDIMENSION : 2\n", "TYPE CVRP"),
    ("NAME : x\nTYPE : TSP\nDIMENSION : two\n", "whole number"),
    ("garbage\n", "KEY : value"),
])
def test_malformed_files_raise_one_line(tmp_path, text, words):
    f = tmp_path / "bad.tsp"
    f.write_text(text)
    with pytest.raises(MapFormatError) as e:
        read_tsplib(f)
    msg = str(e.value)
    assert words in msg and "\n" not in msg and str(f) in msg


def test_a_missing_file_is_a_map_format_error(tmp_path):
    with pytest.raises(MapFormatError, match="cannot read"):
        read_tsplib(tmp_path / "nope.tsp")


def test_the_bound_is_just_large_enough_and_the_length_exact():
    n = 4
    top = max_weight(n)
    inst = parse_tsplib(tsplib_explicit(n, f"0 {top} 0 0\n{top} 0 0 0\n0 0 0 {top}\n0 0 {top} 0"))
    assert inst.matrix.max() == top
    with pytest.raises(AntpathError, match="above"):
        parse_tsplib(tsplib_explicit(n, f"0 {top + 1} 0 0\n1 0 0 0\n0 0 0 1\n0 0 1 0"))
    # a tour of n legs at the bound sums to at most MAX_TOUR_TOTAL: exact in float64 too
    assert n * top <= MAX_TOUR_TOTAL and float(n * top) == n * top
