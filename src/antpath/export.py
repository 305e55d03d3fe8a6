"""Flight-stack export of a path's waypoints, by file suffix.

=============  ==============================================================================
suffix         content
=============  ==============================================================================
``.csv``       ``x_m,y_m,z_m`` header, one waypoint a row, world metres
``.npy``       float64 array (n, 3) of waypoints in world metres
``.plan``      QGroundControl plan (JSON): a takeoff item at the first waypoint, then one
               ``MAV_CMD_NAV_WAYPOINT`` per waypoint, ``MAV_FRAME_GLOBAL_RELATIVE_ALT``
``.waypoints`` MAVLink plain-text mission ``QGC WPL 110``: line 0 the home position, then the
               same items as the ``.plan`` (yaw 0 where the ``.plan`` has ``null``)
=============  ==============================================================================

Local metres become latitude/longitude/altitude through a :class:`GeoReference`: the map's
world origin (0, 0, 0) sits at the home position ``(lat, lon, alt)`` (degrees, degrees,
metres above mean sea level) and the map's +x axis points at ``heading_deg`` degrees
clockwise from true north (+y is 90° counter-clockwise from +x, +z is up).  The conversion
is a local tangent plane on the WGS-84 ellipsoid (meridian and normal radii of curvature at
the home latitude): exact enough for indoor and building-scale maps, and exactly invertible,
so an exported mission parses back to the same waypoints.  Mission altitudes are relative to
home, i.e. the waypoint's world z.

Every file is written whole or not at all.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import InvalidParameterError, MapFormatError
from .io.atomic import atomic_write, write_text_atomic
from .io.text import read_text_file

__all__ = ["EXPORT_SUFFIXES", "GeoReference", "check_export_target", "export_waypoints",
           "waypoints_of",
           "read_plan", "read_qgc_wpl", "read_waypoints_file", "FIRMWARE_TYPES"]

EXPORT_SUFFIXES = (".csv", ".npy", ".plan", ".waypoints")

# MAVLink enum values used below
MAV_CMD_NAV_WAYPOINT = 16
MAV_CMD_NAV_TAKEOFF = 22
MAV_FRAME_GLOBAL = 0
MAV_FRAME_GLOBAL_RELATIVE_ALT = 3
MAV_TYPE_QUADROTOR = 2
#: ``firmwareType`` of a ``.plan``: MAV_AUTOPILOT values
FIRMWARE_TYPES = {"generic": 0, "ardupilot": 3, "px4": 12}
QGC_ALTITUDE_MODE_RELATIVE = 1  # QGroundControl's AltMode enum: Mixed 0, Relative 1, ...

_WGS84_A = 6378137.0
_WGS84_F = 1 / 298.257223563
_WGS84_E2 = _WGS84_F * (2 - _WGS84_F)


@dataclass(frozen=True)
class GeoReference:
    """Where the map sits on Earth: home of its world origin and the bearing of its x axis.

    Parameters
    ----------
    lat, lon : float
        Geodetic latitude and longitude of the world origin in degrees (WGS-84).
    alt : float
        Altitude of the world origin in metres above mean sea level.
    heading_deg : float, default 0
        Bearing of the map's +x axis, degrees clockwise from true north.
    """

    lat: float
    lon: float
    alt: float
    heading_deg: float = 0.0

    def __post_init__(self):
        vals = (self.lat, self.lon, self.alt, self.heading_deg)
        if not all(isinstance(v, int | float) and math.isfinite(v) for v in vals):
            raise InvalidParameterError(f"home and heading must be finite numbers, got "
                                        f"{vals!r}")
        if not -89.0 <= self.lat <= 89.0:
            raise InvalidParameterError(f"home latitude must be within ±89°, got {self.lat}")
        if not -180.0 <= self.lon <= 180.0:
            raise InvalidParameterError(f"home longitude must be within ±180°, got "
                                        f"{self.lon}")

    @classmethod
    def parse(cls, text: str, heading_deg: float = 0.0) -> GeoReference:
        """From ``"LAT,LON,ALT"``."""
        parts = [p.strip() for p in str(text).split(",")]
        try:
            lat, lon, alt = (float(p) for p in parts)
        except ValueError:
            raise InvalidParameterError(f"home must be LAT,LON,ALT (degrees, degrees, metres), "
                                        f"got {text!r}") from None
        return cls(lat, lon, alt, float(heading_deg))

    def _radii(self) -> tuple[float, float]:
        s = math.sin(math.radians(self.lat))
        w = 1 - _WGS84_E2 * s * s
        meridian = _WGS84_A * (1 - _WGS84_E2) / w ** 1.5
        normal = _WGS84_A / math.sqrt(w)
        return meridian, normal * math.cos(math.radians(self.lat))

    def to_geodetic(self, points_m) -> np.ndarray:
        """World metres (n, 3) -> (lat°, lon°, altitude relative to home in m)."""
        p = np.asarray(points_m, dtype=float).reshape(-1, 3)
        h = math.radians(self.heading_deg)
        north = p[:, 0] * math.cos(h) + p[:, 1] * math.sin(h)
        east = p[:, 0] * math.sin(h) - p[:, 1] * math.cos(h)
        rm, rp = self._radii()
        lat = self.lat + np.degrees(north / rm)
        lon = self.lon + np.degrees(east / rp)
        return np.stack([lat, lon, p[:, 2]], axis=1)

    def to_local(self, geodetic) -> np.ndarray:
        """Inverse of :meth:`to_geodetic`."""
        g = np.asarray(geodetic, dtype=float).reshape(-1, 3)
        rm, rp = self._radii()
        north = np.radians(g[:, 0] - self.lat) * rm
        east = np.radians(g[:, 1] - self.lon) * rp
        h = math.radians(self.heading_deg)
        x = north * math.cos(h) + east * math.sin(h)
        y = north * math.sin(h) - east * math.cos(h)
        return np.stack([x, y, g[:, 2]], axis=1)


def waypoints_of(obj) -> np.ndarray:
    """Waypoints (n, 3) in metres of a SmoothPath, a solved Result or an array."""
    if hasattr(obj, "waypoints_m"):
        pts = obj.waypoints_m
    elif hasattr(obj, "path_m"):
        if not getattr(obj, "solved", True):
            raise InvalidParameterError("an unsolved result has no waypoints to export")
        pts = obj.path_m
    else:
        pts = obj
    pts = np.asarray(pts, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) == 0 or not np.all(np.isfinite(pts)):
        raise InvalidParameterError(f"waypoints must be a non-empty finite (n, 3) array, got "
                                    f"shape {pts.shape}")
    return pts


# ------------------------------------------------------------------ mission items
def _items(geo: GeoReference, pts: np.ndarray) -> list[tuple[int, list[float]]]:
    """(command, [p1..p4, lat, lon, rel_alt]) per waypoint: takeoff first, then waypoints."""
    g = geo.to_geodetic(pts)
    out = []
    for k, (lat, lon, alt) in enumerate(g.tolist()):
        cmd = MAV_CMD_NAV_TAKEOFF if k == 0 else MAV_CMD_NAV_WAYPOINT
        # yaw NaN: "use the current system yaw heading mode" (MAV_CMD_NAV_WAYPOINT param 4)
        out.append((cmd, [0.0, 0.0, 0.0, math.nan, lat, lon, alt]))
    return out


def plan_document(pts, geo: GeoReference, *, firmware: str = "px4",
                  hover_speed: float = 1.0, cruise_speed: float = 15.0) -> dict:
    """The QGroundControl ``.plan`` JSON document for waypoints ``pts`` (metres)."""
    if firmware not in FIRMWARE_TYPES:
        raise InvalidParameterError(f"firmware must be one of {', '.join(FIRMWARE_TYPES)}, "
                                    f"got {firmware!r}")
    items = []
    for k, (cmd, params) in enumerate(_items(geo, waypoints_of(pts)), start=1):
        items.append({
            "AMSLAltAboveTerrain": None,
            "Altitude": params[6],
            "AltitudeMode": QGC_ALTITUDE_MODE_RELATIVE,
            "autoContinue": True,
            "command": cmd,
            "doJumpId": k,
            "frame": MAV_FRAME_GLOBAL_RELATIVE_ALT,
            "params": [None if math.isnan(v) else v for v in params],
            "type": "SimpleItem",
        })
    return {
        "fileType": "Plan",
        "geoFence": {"circles": [], "polygons": [], "version": 2},
        "groundStation": "antpath",
        "mission": {
            "cruiseSpeed": cruise_speed,
            "firmwareType": FIRMWARE_TYPES[firmware],
            "globalPlanAltitudeMode": QGC_ALTITUDE_MODE_RELATIVE,
            "hoverSpeed": hover_speed,
            "items": items,
            "plannedHomePosition": [geo.lat, geo.lon, geo.alt],
            "vehicleType": MAV_TYPE_QUADROTOR,
            "version": 2,
        },
        "rallyPoints": {"points": [], "version": 2},
        "version": 1,
    }


def qgc_wpl_text(pts, geo: GeoReference) -> str:
    """MAVLink plain-text mission ``QGC WPL 110`` (tab-separated) for waypoints ``pts``.

    The yaw (param 4) is written as 0, not NaN: MAVLink documents NaN as "use the system's
    yaw heading mode", but Mission Planner refuses a ``.waypoints`` line holding ``nan`` and
    ArduPilot (the main user of this format, which does not use a waypoint's yaw, per
    mavlink/mavlink#695) rejects NaN in places; its maintainers advise 0 (pymavlink issue
    #1096).  The ``.plan`` keeps QGroundControl's own encoding of NaN, ``null``.
    """
    def fmt(v: float) -> str:
        return repr(float(0.0 if math.isnan(v) else v))

    rows = ["QGC WPL 110"]
    home = [0.0, 0.0, 0.0, 0.0, geo.lat, geo.lon, geo.alt]
    rows.append("\t".join(["0", "1", str(MAV_FRAME_GLOBAL), str(MAV_CMD_NAV_WAYPOINT)]
                          + [fmt(v) for v in home] + ["1"]))
    for k, (cmd, params) in enumerate(_items(geo, waypoints_of(pts)), start=1):
        rows.append("\t".join([str(k), "0", str(MAV_FRAME_GLOBAL_RELATIVE_ALT), str(cmd)]
                              + [fmt(v) for v in params] + ["1"]))
    return "\n".join(rows) + "\n"


# ------------------------------------------------------------------ writer
def check_export_target(path, geo: GeoReference | None) -> str:
    """The export format (lower-case suffix) of ``path``; refuses an unknown suffix and a
    mission format without ``geo``."""
    suffix = Path(path).suffix.lower()
    if suffix not in EXPORT_SUFFIXES:
        raise InvalidParameterError(f"cannot export to {str(path)!r}: the suffix must be one "
                                    f"of the known formats {', '.join(EXPORT_SUFFIXES)}")
    if suffix in (".plan", ".waypoints") and geo is None:
        raise InvalidParameterError(f"exporting {str(path)!r} as a {suffix} mission needs the "
                                    f"home position (--home LAT,LON,ALT)")
    return suffix


def export_waypoints(obj, path, *, geo: GeoReference | None = None,
                     firmware: str = "px4", hover_speed: float = 1.0) -> Path:
    """Write the waypoints of ``obj`` (SmoothPath, Result or array) to ``path`` by suffix.

    ``.plan`` and ``.waypoints`` need ``geo``; ``.csv`` and ``.npy`` stay in world metres.
    """
    path = Path(path)
    suffix = check_export_target(path, geo)
    pts = waypoints_of(obj)
    if suffix == ".csv":
        body = "".join(f"{x!r},{y!r},{z!r}\n" for x, y, z in pts.tolist())
        return write_text_atomic(path, "x_m,y_m,z_m\n" + body)
    if suffix == ".npy":
        def _w(tmp):
            with open(tmp, "wb") as fh:
                np.save(fh, pts.astype(np.float64))
        return atomic_write(path, _w)
    if suffix == ".plan":
        doc = plan_document(pts, geo, firmware=firmware, hover_speed=hover_speed)
        return write_text_atomic(path, json.dumps(doc, indent=4, allow_nan=False) + "\n")
    return write_text_atomic(path, qgc_wpl_text(pts, geo))


# ------------------------------------------------------------------ readers (round trip)
def read_plan(path) -> tuple[tuple[float, float, float], np.ndarray]:
    """Home ``(lat, lon, alt)`` and the (lat, lon, rel_alt) of every takeoff/waypoint item."""
    path = Path(path)
    text = read_text_file(path)
    try:
        doc = json.loads(text)
        if doc.get("fileType") != "Plan":
            raise ValueError("fileType is not 'Plan'")
        mission = doc["mission"]
        home = tuple(float(v) for v in mission["plannedHomePosition"])
        rows = [item["params"][4:7] for item in mission["items"]
                if item.get("type") == "SimpleItem"
                and item.get("command") in (MAV_CMD_NAV_TAKEOFF, MAV_CMD_NAV_WAYPOINT)]
    except (ValueError, KeyError, TypeError, IndexError, AttributeError) as exc:
        raise MapFormatError(f"not a readable QGroundControl plan: {exc}",
                             path=str(path)) from None
    return home, np.asarray(rows, dtype=float).reshape(-1, 3)  # type: ignore[return-value]


def read_qgc_wpl(path) -> tuple[tuple[float, float, float], np.ndarray]:
    """Home and the (lat, lon, rel_alt) of every takeoff/waypoint item of a ``QGC WPL`` file."""
    path = Path(path)
    lines = read_text_file(path).splitlines()
    if not lines or not lines[0].startswith("QGC WPL 110"):
        raise MapFormatError("not a QGC WPL 110 file", path=str(path), line=1)
    home = None
    rows = []
    for no, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        f = line.split("\t")
        if len(f) != 12:
            raise MapFormatError(f"expected 12 tab-separated fields, got {len(f)}",
                                 path=str(path), line=no)
        try:
            seq, cmd = int(f[0]), int(f[3])
            lat, lon, alt = float(f[8]), float(f[9]), float(f[10])
        except ValueError:
            raise MapFormatError("malformed mission item", path=str(path), line=no) from None
        if seq == 0:
            home = (lat, lon, alt)
        elif cmd in (MAV_CMD_NAV_TAKEOFF, MAV_CMD_NAV_WAYPOINT):
            rows.append((lat, lon, alt))
    if home is None:
        raise MapFormatError("no home position (item 0)", path=str(path))
    return home, np.asarray(rows, dtype=float).reshape(-1, 3)


def read_waypoints_file(path, *, heading_deg: float = 0.0) -> np.ndarray:
    """Waypoints in world metres read back from any export format.

    For ``.plan`` and ``.waypoints`` the home stored in the file is used, with
    ``heading_deg`` (which the mission formats do not store).
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".csv":
        return np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if suffix == ".npy":
        return np.load(path, allow_pickle=False)
    if suffix in (".plan", ".waypoints"):
        home, geo_rows = (read_plan if suffix == ".plan" else read_qgc_wpl)(path)
        geo = GeoReference(*home, heading_deg=heading_deg)
        return geo.to_local(geo_rows)
    raise InvalidParameterError(f"unknown export suffix {path.suffix!r}")
