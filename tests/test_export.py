"""Export: CSV/NPY in metres, QGroundControl .plan and QGC WPL 110 missions that parse back
to the same waypoints and the geodetic conversion
(the command line's --export, --home and --heading: cli/test_plan_outputs.py)."""

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from antpath import AStar, InvalidParameterError
from antpath.export import (
    GeoReference,
    export_waypoints,
    plan_document,
    qgc_wpl_text,
    read_plan,
    read_qgc_wpl,
    read_waypoints_file,
)
from antpath.smoothing import shortcut
from helpers import lab

WPTS = np.array([[0.5, 0.5, 0.5], [3.5, 1.5, 1.5], [7.25, -2.0, 2.0], [10.0, 10.0, 0.5]])
HOME = GeoReference(47.3977419, 8.545594, 487.989, heading_deg=30.0)


def lab_result():
    return AStar().solve(lab("case1"))


# ------------------------------------------------------------------ geodesy
def test_heading_conventions():
    north = GeoReference(0.0, 0.0, 0.0, heading_deg=0.0)
    g = north.to_geodetic([[1000.0, 0.0, 5.0], [0.0, 1000.0, 0.0]])
    # x along north: latitude grows; y is then west: longitude falls
    assert g[0, 0] > 0 and g[0, 1] == 0 and g[0, 2] == 5.0
    assert g[1, 0] == 0 and g[1, 1] < 0
    # ~1000 m of latitude at the equator is ~0.00904 degrees (meridian radius 6335 km)
    assert g[0, 0] == pytest.approx(math.degrees(1000 / 6335439.327), rel=1e-9)
    east = GeoReference(0.0, 0.0, 0.0, heading_deg=90.0)
    g = east.to_geodetic([[1000.0, 0.0, 0.0], [0.0, 1000.0, 0.0]])
    assert g[0, 1] > 0 and abs(g[0, 0]) < 1e-12  # x east
    assert g[1, 0] > 0 and abs(g[1, 1]) < 1e-12  # y north


def test_heading_90_puts_x_east_and_y_north():
    geo = GeoReference(10.0, 20.0, 100.0, heading_deg=90.0)
    g = geo.to_geodetic([[100.0, 0.0, 3.0], [0.0, 100.0, 0.0]])
    assert g[0, 1] > 20.0 and g[0, 0] == pytest.approx(10.0, abs=1e-12)  # +x east
    assert g[1, 0] > 10.0 and g[1, 1] == pytest.approx(20.0, abs=1e-12)  # +y north
    assert g[0, 2] == 3.0


@settings(max_examples=50, deadline=None)
@given(lat=st.floats(-80, 80), lon=st.floats(-179, 179), heading=st.floats(-360, 360),
       x=st.floats(-500, 500), y=st.floats(-500, 500))
def test_geodetic_round_trip(lat, lon, heading, x, y):
    geo = GeoReference(lat, lon, 100.0, heading_deg=heading)
    p = np.array([[x, y, 3.0]])
    back = geo.to_local(geo.to_geodetic(p))
    assert np.allclose(back, p, atol=1e-7)
    # distances are kept (a local tangent plane is an isometry up to rounding)
    q = geo.to_geodetic(np.array([[0.0, 0.0, 0.0], [x, y, 0.0]]))
    assert geo.to_local(q)[1, :2] == pytest.approx([x, y], abs=1e-7)


@pytest.mark.parametrize("text", ["47,8", "a,b,c", "95,0,0", "0,200,0", "nan,0,0"])
def test_bad_home(text):
    with pytest.raises(InvalidParameterError):
        GeoReference.parse(text)


# ------------------------------------------------------------------ files
def test_plan_follows_the_qgroundcontrol_file_format(tmp_path):
    path = export_waypoints(WPTS, tmp_path / "m.plan", geo=HOME)
    doc = json.loads(path.read_text())
    # top level: https://docs.qgroundcontrol.com (Plan File Format)
    assert doc["fileType"] == "Plan" and doc["version"] == 1
    assert isinstance(doc["groundStation"], str)
    assert doc["geoFence"] == {"circles": [], "polygons": [], "version": 2}
    assert doc["rallyPoints"] == {"points": [], "version": 2}
    m = doc["mission"]
    for key in ("version", "firmwareType", "globalPlanAltitudeMode", "vehicleType",
                "cruiseSpeed", "hoverSpeed", "items", "plannedHomePosition"):
        assert key in m
    assert m["version"] == 2 and m["firmwareType"] == 12 and m["vehicleType"] == 2
    assert m["plannedHomePosition"] == [HOME.lat, HOME.lon, HOME.alt]
    assert m["globalPlanAltitudeMode"] == 1  # relative to home
    items = m["items"]
    assert len(items) == len(WPTS)
    assert [it["command"] for it in items] == [22] + [16] * (len(WPTS) - 1)
    assert [it["doJumpId"] for it in items] == list(range(1, len(WPTS) + 1))
    for it, wp in zip(items, WPTS, strict=True):
        assert it["type"] == "SimpleItem" and it["autoContinue"] is True
        assert it["frame"] == 3  # MAV_FRAME_GLOBAL_RELATIVE_ALT
        assert it["AltitudeMode"] == 1 and it["AMSLAltAboveTerrain"] is None
        assert len(it["params"]) == 7 and it["params"][3] is None  # yaw unchanged
        assert it["Altitude"] == it["params"][6] == wp[2]
        assert -90 <= it["params"][4] <= 90 and -180 <= it["params"][5] <= 180
    home, rows = read_plan(path)
    assert home == (HOME.lat, HOME.lon, HOME.alt)
    assert np.allclose(read_waypoints_file(path, heading_deg=HOME.heading_deg), WPTS,
                       atol=1e-6)


def test_qgc_wpl_110(tmp_path):
    path = export_waypoints(WPTS, tmp_path / "m.waypoints", geo=HOME)
    lines = path.read_text().splitlines()
    assert lines[0] == "QGC WPL 110"
    fields = [ln.split("\t") for ln in lines[1:]]
    assert all(len(f) == 12 for f in fields)
    assert [int(f[0]) for f in fields] == list(range(len(WPTS) + 1))
    assert fields[0][1] == "1" and all(f[1] == "0" for f in fields[1:])  # current = home
    assert fields[0][2] == "0" and float(fields[0][10]) == HOME.alt      # home AMSL
    assert [int(f[3]) for f in fields[1:]] == [22] + [16] * (len(WPTS) - 1)
    assert all(f[2] == "3" and f[11] == "1" for f in fields[1:])
    assert all(f[7] == "0.0" for f in fields)  # yaw 0: readers refuse "nan" in this format
    assert "nan" not in path.read_text().lower()
    home, rows = read_qgc_wpl(path)
    assert home == (HOME.lat, HOME.lon, HOME.alt)
    assert np.allclose(read_waypoints_file(path, heading_deg=30.0), WPTS, atol=1e-6)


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


def test_plan_and_waypoints_parse_back_to_the_same_waypoints(tmp_path):
    s = shortcut(lab_result())
    plan = export_waypoints(s, tmp_path / "a.plan", geo=HOME)
    wpl = export_waypoints(s, tmp_path / "a.waypoints", geo=HOME)
    _, g1 = read_plan(plan)
    _, g2 = read_qgc_wpl(wpl)
    assert np.array_equal(g1, g2)  # same lat/lon/alt, digit for digit
    assert np.allclose(read_waypoints_file(plan, heading_deg=30), s.waypoints_m, atol=1e-6)


def test_csv_and_npy_are_exact(tmp_path):
    r = lab_result()
    export_waypoints(r, tmp_path / "w.csv")
    export_waypoints(r, tmp_path / "w.npy")
    assert (tmp_path / "w.csv").read_text().splitlines()[0] == "x_m,y_m,z_m"
    assert np.array_equal(read_waypoints_file(tmp_path / "w.csv"), r.path_m)
    assert np.array_equal(np.load(tmp_path / "w.npy"), r.path_m)


def test_export_errors_leave_no_file(tmp_path):
    with pytest.raises(InvalidParameterError, match="--home"):
        export_waypoints(WPTS, tmp_path / "m.plan")
    with pytest.raises(InvalidParameterError, match="known"):
        export_waypoints(WPTS, tmp_path / "m.kml")
    with pytest.raises(InvalidParameterError):
        export_waypoints(np.zeros((0, 3)), tmp_path / "m.csv")
    assert list(tmp_path.iterdir()) == []
