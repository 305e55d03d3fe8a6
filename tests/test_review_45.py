"""Independent review of issues 4 (figures, 3D view, experiment) and 5 (map formats, UAV size,
smoothing, export).  Many tests here pinned defects found in review (now fixed); the others add
coverage of behaviour that was checked and found right."""

import json
import math
from fractions import Fraction

import numpy as np
import pytest

from antpath import AStar, Problem, VoxelGrid
from antpath.cli import main
from antpath.errors import MapFormatError
from antpath.export import GeoReference, plan_document, qgc_wpl_text
from antpath.inflate import inflate
from antpath.io.binvox import read_binvox, write_binvox
from antpath.io.octomap import read_octomap, write_octomap
from antpath.io.pointcloud import read_pointcloud
from antpath.smooth import shortcut, spline
from antpath.study.claims import evaluate_claims
from antpath.study.report import report_markdown
from segment_oracle import polyline_is_free

PLAN = ["plan", "lab", "--pair", "case1", "--planner", "astar", "--quiet"]


# ------------------------------------------------------------------ helpers
def _write(path, data):
    if isinstance(data, str):
        data = data.encode("ascii")
    path.write_bytes(data)
    return path


def _pcd(points_line: str, *, count="1 1 1", mode="ascii") -> str:
    return ("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT " + count
            + "\nWIDTH 1\nHEIGHT 1\n" + points_line + "\nDATA " + mode + "\n")


# ------------------------------------------------------------------ map readers
def test_binvox_round_trip_keeps_a_cell_size_of_one_third(tmp_path):
    g = VoxelGrid(np.zeros((3, 2, 1), bool), cell_size=1 / 3, origin=(0.1, 0.2, 0.3))
    write_binvox(g, tmp_path / "a.binvox")
    assert read_binvox(tmp_path / "a.binvox").cell_size == g.cell_size


def test_pcd_negative_points_ascii_is_a_map_format_error(tmp_path):
    p = _write(tmp_path / "neg.pcd", _pcd("POINTS -1") + "1 2 3\n")
    with pytest.raises(MapFormatError):
        read_pointcloud(p)


def test_pcd_negative_points_binary_is_a_map_format_error(tmp_path):
    p = _write(tmp_path / "negb.pcd",
               _pcd("POINTS -2", mode="binary").encode() + np.zeros(3, "<f4").tobytes())
    with pytest.raises(MapFormatError):
        read_pointcloud(p)


def test_pcd_huge_field_count_is_a_map_format_error(tmp_path):
    p = _write(tmp_path / "big.pcd", _pcd("POINTS 1", count="1 1 1000000000000000000",
                                          mode="binary"))
    with pytest.raises(MapFormatError):
        read_pointcloud(p)


def test_pcd_binary_xyz_field_with_count_2_is_not_a_traceback(tmp_path):
    p = _write(tmp_path / "xc.pcd", _pcd("POINTS 1", count="2 1 1", mode="binary").encode()
               + np.array([0.5, 7.5, 0.5, 0.5], "<f4").tobytes())
    try:
        read_pointcloud(p, resolution=1.0)
    except MapFormatError:
        pass


def test_binary_ply_duplicate_property_is_a_map_format_error(tmp_path):
    head = ("ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n"
            "property float x\nproperty float y\nproperty float z\nend_header\n")
    p = _write(tmp_path / "dup.ply", head.encode() + np.zeros(4, "<f4").tobytes())
    with pytest.raises(MapFormatError):
        read_pointcloud(p)


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_point_beyond_the_lattice_is_refused_or_placed_right(tmp_path):
    p = _write(tmp_path / "far.xyz", "1e300 1e300 1e300\n")
    try:
        g = read_pointcloud(p, resolution=0.1)
    except MapFormatError:
        return
    lo = g.origin
    hi = g.origin + np.asarray(g.shape) * g.cell_size
    assert np.all(lo <= 1e300) and np.all(1e300 <= hi)


def test_truncated_ot_file_is_a_map_format_error(tmp_path):
    occ = np.zeros((4, 3, 2), bool)
    occ[1, 1, 0] = occ[3, 2, 1] = True
    g = VoxelGrid(occ, cell_size=0.2, origin=(0.4, -0.6, 0.2))
    write_octomap(g, tmp_path / "t.ot")
    data = (tmp_path / "t.ot").read_bytes()
    cut = _write(tmp_path / "cut.ot", data[:len(data) // 2])
    with pytest.raises(MapFormatError):
        read_octomap(cut)


def test_octomap_write_beyond_the_key_range_refuses_or_round_trips(tmp_path):
    occ = np.zeros((4, 3, 2), bool)
    occ[1, 1, 0] = True
    g = VoxelGrid(occ, cell_size=0.1, origin=(4000.0, 0.0, 0.0))
    try:
        write_octomap(g, tmp_path / "far.bt")
    except MapFormatError:
        return
    back = read_octomap(tmp_path / "far.bt")
    assert back.shape == g.shape and np.array_equal(back.occupancy, g.occupancy)


def test_octomap_round_trip_keeps_cell_size_and_origin(tmp_path):
    occ = np.zeros((4, 3, 2), bool)
    occ[1, 1, 0] = occ[3, 2, 1] = True
    g = VoxelGrid(occ, cell_size=0.2, origin=(0.4, -0.6, 0.2))
    for suffix in (".bt", ".ot"):
        back = read_octomap(write_octomap(g, tmp_path / f"t{suffix}"))
        assert back.cell_size == g.cell_size
        assert np.array_equal(back.origin, g.origin)
        assert np.array_equal(back.occupancy, g.occupancy)


# ------------------------------------------------------------------ inflation
def test_inflation_guarantee_holds_exactly_at_a_rounding_tie():
    occ = np.zeros((3, 3, 1), bool)
    occ[0, 0, 0] = True
    c = math.sqrt(0.5)
    assert Fraction(1, 2) < Fraction(c) ** 2  # the exact centre distance is below c
    assert inflate(VoxelGrid(occ), c).occupancy[1, 1, 0]


def test_inflation_guarantee_with_cell_size_and_origin_exact_oracle():
    rng = np.random.default_rng(45)
    for _ in range(10):
        occ = rng.random((6, 5, 4)) < 0.08
        cs = 0.25
        g = VoxelGrid(occ, cell_size=cs, origin=(-1.3, 2.0, 0.7))
        r = float(rng.choice([0.2, 0.3, 0.55, 0.8]))
        for measure in ("centre", "cell"):
            inf = inflate(g, r, measure=measure)
            assert inf.cell_size == g.cell_size and np.array_equal(inf.origin, g.origin)
            occ_cells = np.argwhere(occ)
            for cell in np.argwhere(~inf.occupancy):
                k = np.abs(occ_cells - cell)
                gap = np.where(k > 0, k - 0.5, 0.0) if measure == "centre" else \
                    np.maximum(k - 1.0, 0.0)
                d2 = min(sum(Fraction(float(v)) ** 2 for v in row) for row in gap) \
                    if len(gap) else math.inf
                assert d2 * Fraction(cs) ** 2 >= Fraction(r) ** 2


# ------------------------------------------------------------------ smoothing
def test_spline_never_lengthens_the_cell_path():
    occ = np.zeros((4, 4, 1), bool)
    occ[1, 2, 0] = True
    r = AStar().solve(Problem(VoxelGrid(occ), (1, 1, 0), (2, 2, 0)))
    assert r.length == pytest.approx(2.0)
    s = spline(r)
    assert s.length <= s.length_before + 1e-9


def test_smoothing_with_cell_size_and_origin_never_touches_an_obstacle():
    rng = np.random.default_rng(4505)
    cs, origin = 0.1, np.array([-0.35, 1.7, 0.05])
    checked = 0
    for _ in range(12):
        occ = rng.random((7, 6, 3)) < 0.22
        occ[0, 0, 0] = occ[6, 5, 2] = False
        g = VoxelGrid(occ, cell_size=cs, origin=origin)
        r = AStar().solve(Problem(g, (0, 0, 0), (6, 5, 2)))
        if not r.solved:
            continue
        checked += 1
        for s in (shortcut(r), spline(r)):
            pts = s.waypoints_m
            assert np.array_equal(pts[0], r.path_m[0])
            assert np.array_equal(pts[-1], r.path_m[-1])
            idx = [tuple(v) for v in ((pts - origin) / cs - 0.5).tolist()]
            assert polyline_is_free(occ, idx)
        assert shortcut(r).length <= r.length + 1e-12
    assert checked >= 3


def test_shortcut_refuses_a_diagonal_gap_under_the_strict_rule():
    # two cubes meeting at an edge: the straight line through their shared edge is blocked
    occ = np.zeros((3, 3, 1), bool)
    occ[1, 0, 0] = occ[0, 1, 0] = True
    occ[2, 1, 0] = True
    g = VoxelGrid(occ)
    r = AStar().solve(Problem(g, (1, 1, 0), (2, 2, 0)))
    s = shortcut(r)
    idx = [tuple(v) for v in (s.waypoints_m - 0.5).tolist()]
    assert polyline_is_free(occ, idx)


# ------------------------------------------------------------------ export
def test_heading_90_puts_x_east_and_y_north():
    geo = GeoReference(10.0, 20.0, 100.0, heading_deg=90.0)
    g = geo.to_geodetic([[100.0, 0.0, 3.0], [0.0, 100.0, 0.0]])
    assert g[0, 1] > 20.0 and g[0, 0] == pytest.approx(10.0, abs=1e-12)  # +x east
    assert g[1, 0] > 10.0 and g[1, 1] == pytest.approx(20.0, abs=1e-12)  # +y north
    assert g[0, 2] == 3.0


def test_plan_and_wpl_fields_against_the_documented_formats():
    pts = np.array([[0.5, 0.5, 0.5], [2.5, 1.5, 1.5], [4.5, 1.5, 1.5]])
    geo = GeoReference(47.0, 8.0, 500.0, heading_deg=30.0)
    doc = json.loads(json.dumps(plan_document(pts, geo)))
    assert doc["fileType"] == "Plan" and doc["version"] == 1
    assert doc["geoFence"]["version"] == 2 and doc["rallyPoints"]["version"] == 2
    m = doc["mission"]
    assert m["version"] == 2 and m["plannedHomePosition"] == [47.0, 8.0, 500.0]
    assert [it["command"] for it in m["items"]] == [22, 16, 16]
    assert [it["doJumpId"] for it in m["items"]] == [1, 2, 3]
    for it, want in zip(m["items"], geo.to_geodetic(pts), strict=True):
        assert it["type"] == "SimpleItem" and it["frame"] == 3 and it["autoContinue"] is True
        assert len(it["params"]) == 7 and it["params"][4:7] == list(want)
        assert it["Altitude"] == it["params"][6] and it["AltitudeMode"] == 1
    lines = qgc_wpl_text(pts, geo).splitlines()
    assert lines[0] == "QGC WPL 110"
    rows = [ln.split("\t") for ln in lines[1:]]
    assert all(len(r) == 12 for r in rows)
    assert [r[0] for r in rows] == ["0", "1", "2", "3"]
    assert [r[1] for r in rows] == ["1", "0", "0", "0"]  # only home is current
    assert rows[0][2:4] == ["0", "16"] and float(rows[0][10]) == 500.0
    assert all(r[11] == "1" for r in rows)


# ------------------------------------------------------------------ CLI
def test_cli_infinite_clearance_is_exit_2(capsys):
    rc = main([*PLAN, "--uav-radius", "1e308", "--margin", "1e308"])
    assert rc == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


@pytest.mark.parametrize("flag", ["--html", "--plot"])
def test_cli_unwritable_view_output_leaves_no_export_file(tmp_path, capsys, flag):
    blocker = tmp_path / "blocker"
    if flag == "--html":
        blocker.mkdir()       # a folder where the HTML file should go
    else:
        blocker.write_text("x")  # a file where the figure folder should go
    out = tmp_path / "mission.csv"
    rc = main([*PLAN, "--export", str(out), flag, str(blocker)])
    assert rc == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert not out.exists()


def test_cli_html_into_a_folder_names_the_given_path(tmp_path, capsys):
    folder = tmp_path / "view"
    folder.mkdir()
    rc = main([*PLAN, "--html", str(folder)])
    err = capsys.readouterr().err
    assert rc == 2
    assert ".tmp" not in err and str(folder) in err
    assert [p.name for p in tmp_path.iterdir()] == ["view"]


@pytest.mark.parametrize("extra", [["--heading", "nan"], ["--home", "91,0,0"],
                                   ["--home", "1,2"], ["--uav-radius", "-0.1"],
                                   ["--margin", "inf"], ["--smooth", "bezier"]])
def test_cli_bad_mission_values_exit_2_without_output(tmp_path, capsys, extra):
    out = tmp_path / "m.plan"
    rc = main([*PLAN, "--home", "47,8,500", "--export", str(out), *extra])
    assert rc == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert not out.exists()


# ------------------------------------------------------------------ experiment verdicts
def _runs(successes: int, n: int) -> list[dict]:
    return [{"success": i < successes, "best_iteration": 5, "iterations": 50,
             "elapsed_s": 0.01} for i in range(n)]


def _study(rates: dict[str, int], n: int = 30) -> dict:
    return {"variants": {v: {"summary": {"successes": s, "runs": n, "success_rate": s / n,
                                         "time_mean_s": 0.01},
                             "runs": _runs(s, n)} for v, s in rates.items()}}


def test_overall_verdict_is_not_partly_when_nothing_agrees():
    data = {"config": {"variants": ["paper", "ant_system", "ant_colony_system"]},
            "studies": {"case1": _study({"paper": 0, "ant_system": 30,
                                         "ant_colony_system": 0})}}
    claim = next(c for c in evaluate_claims(data) if c["key"] == "premature_convergence")
    assert {r["verdict"] for r in claim["rows"]} == {"disagrees", "not shown"}
    assert claim["verdict"] != "partly"


def test_verdict_agrees_when_every_row_agrees():
    data = {"config": {"variants": ["paper", "ant_system"]},
            "studies": {"case1": _study({"paper": 30, "ant_system": 0}),
                        "case2": _study({"paper": 29, "ant_system": 2})}}
    claim = next(c for c in evaluate_claims(data) if c["key"] == "premature_convergence")
    assert claim["verdict"] == "agrees"
    assert [r["verdict"] for r in claim["rows"]] == ["agrees", "agrees"]


def test_committed_report_matches_its_results_json():
    from pathlib import Path

    folder = Path(__file__).resolve().parent.parent / "docs" / "paper-experiment"
    if not (folder / "results.json").exists():
        pytest.skip("no committed experiment report")
    data = json.loads((folder / "results.json").read_text(encoding="utf-8"))
    assert report_markdown(data) == (folder / "report.md").read_text(encoding="utf-8")
    recomputed = evaluate_claims(data)
    assert [c["verdict"] for c in recomputed] == [c["verdict"] for c in data["claims"]]
