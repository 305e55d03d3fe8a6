"""TSPLIB instances (Reinelt 1991): ``.tsp`` / ``.atsp`` files as integer distance matrices.

Distances follow TSPLIB's own rules ("TSPLIB 95", sec. 2), ``nint(x) = int(x + 0.5)``:

==========  ===============================================================================
EUC_2D/3D   ``nint(sqrt(dx² + dy² [+ dz²]))``
CEIL_2D     ``ceil(sqrt(dx² + dy²))``
MAN_2D/3D   ``nint(|dx| + |dy| [+ |dz|])``
MAX_2D/3D   ``max(nint|dx|, nint|dy| [, nint|dz|])``
ATT         pseudo-Euclidean: ``r = sqrt((dx² + dy²) / 10)``, ``t = nint(r)``, ``t + 1`` if
            ``t < r``
GEO         great-circle on the idealised sphere of radius 6378.388 km, coordinates
            DDD.MM (degrees, minutes), degrees truncated as in the reference code
EXPLICIT    the weights given: FULL_MATRIX, UPPER_ROW, LOWER_ROW, UPPER_DIAG_ROW,
            LOWER_DIAG_ROW, UPPER_COL, LOWER_COL, UPPER_DIAG_COL, LOWER_DIAG_COL
==========  ===============================================================================

A malformed file raises :class:`~antpath.errors.MapFormatError` naming the file, the line
when known, and what is wrong, in one line.  Weights and distances must be finite,
non-negative and at most :data:`MAX_TOUR_TOTAL` / DIMENSION, so that no tour's integer total
can pass :data:`MAX_TOUR_TOTAL` (2^52: exact in int64 and in float64 alike); a node listed
twice, a coordinate missing, a file past :data:`MAX_FILE_BYTES` are refused.

Examples
--------
>>> text = '''NAME : tri
... TYPE : TSP
... DIMENSION : 3
... EDGE_WEIGHT_TYPE : EUC_2D
... NODE_COORD_SECTION
... 1 0 0
... 2 3 0
... 3 3 4.4
... EOF'''
>>> inst = parse_tsplib(text)
>>> inst.dimension, inst.matrix.tolist()
(3, [[0, 3, 5], [3, 0, 4], [5, 4, 0]])
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import MapFormatError
from .text import read_text_limited

__all__ = ["TsplibInstance", "read_tsplib", "parse_tsplib", "tour_length",
           "EDGE_WEIGHT_TYPES", "EDGE_WEIGHT_FORMATS", "MAX_TOUR_TOTAL", "MAX_FILE_BYTES",
           "max_weight"]

EDGE_WEIGHT_TYPES = ("EUC_2D", "EUC_3D", "CEIL_2D", "MAN_2D", "MAN_3D", "MAX_2D", "MAX_3D",
                     "ATT", "GEO", "EXPLICIT")
EDGE_WEIGHT_FORMATS = ("FULL_MATRIX", "UPPER_ROW", "LOWER_ROW", "UPPER_DIAG_ROW",
                       "LOWER_DIAG_ROW", "UPPER_COL", "LOWER_COL", "UPPER_DIAG_COL",
                       "LOWER_DIAG_COL")
_SECTIONS = ("NODE_COORD_SECTION", "EDGE_WEIGHT_SECTION", "DISPLAY_DATA_SECTION",
             "TOUR_SECTION", "FIXED_EDGES_SECTION", "DEPOT_SECTION", "DEMAND_SECTION")
_MAX_DIMENSION = 20_000  # a dense matrix of this size is 3.2 GB: far past any use here
#: no tour's total may pass this (2^52: exact as an int64 and as a float64)
MAX_TOUR_TOTAL = 2**52
#: the largest TSPLIB file read (a full matrix of 1,000 cities is about 5 MB)
MAX_FILE_BYTES = 64 << 20


def max_weight(n: int) -> int:
    """The largest weight or distance an instance of ``n`` cities may hold: a tour has ``n``
    legs, so its total stays within :data:`MAX_TOUR_TOTAL`."""
    return MAX_TOUR_TOTAL // max(int(n), 1)


@dataclass(frozen=True)
class TsplibInstance:
    """One TSPLIB instance: its name, type, the cities' coordinates (when given) and the
    integer distance matrix (``matrix[i, j]``: city ``i`` to city ``j``, 0-based: node id
    minus one)."""

    name: str
    kind: str                      #: "TSP" or "ATSP"
    dimension: int
    edge_weight_type: str
    matrix: np.ndarray             #: (n, n) int64
    coords: np.ndarray | None      #: (n, 2 or 3) float, or None
    comment: str = ""

    @property
    def symmetric(self) -> bool:
        return bool(np.array_equal(self.matrix, self.matrix.T))


def _geo_radians(v: np.ndarray) -> np.ndarray:
    deg = np.trunc(v)
    minutes = v - deg
    return 3.141592 * (deg + 5.0 * minutes / 3.0) / 180.0  # TSPLIB's PI


def _coord_matrix(kind: str, xy: np.ndarray, fail) -> np.ndarray:
    with np.errstate(over="ignore", invalid="ignore"):
        return _checked(_coord_distances(kind, xy), xy.shape[0], fail,
                        "NODE_COORD_SECTION: the distance")


def _checked(dist: np.ndarray, n: int, fail, what: str) -> np.ndarray:
    """``dist`` (float, already rounded by TSPLIB's rule) as int64, once every entry is
    finite, non-negative and within :func:`max_weight`."""
    bound = max_weight(n)
    bad = ~(np.isfinite(dist) & (dist >= 0) & (dist <= bound))
    if bad.any():
        i, j = (int(v) for v in np.argwhere(bad)[0])
        v = dist[i, j]
        why = ("not a number" if np.isnan(v) else "negative (not supported)" if v < 0
               else f"above {bound} (2^52 / DIMENSION {n}, so that a tour's total cannot "
                    f"overflow)")
        fail(f"{what} {float(v):g} from node {i + 1} to node {j + 1} is {why}")
    return dist.astype(np.int64)


def _nint_f(x):
    return np.floor(np.asarray(x, dtype=float) + 0.5)


def _coord_distances(kind: str, xy: np.ndarray) -> np.ndarray:
    d = xy[:, None, :] - xy[None, :, :]
    if kind in ("EUC_2D", "EUC_3D"):
        return _nint_f(np.sqrt((d * d).sum(axis=-1)))
    if kind == "CEIL_2D":
        return np.ceil(np.sqrt((d * d).sum(axis=-1)))
    if kind in ("MAN_2D", "MAN_3D"):
        return _nint_f(np.abs(d).sum(axis=-1))
    if kind in ("MAX_2D", "MAX_3D"):
        return _nint_f(np.abs(d)).max(axis=-1)
    if kind == "ATT":
        r = np.sqrt((d * d).sum(axis=-1) / 10.0)
        t = _nint_f(r)
        return np.where(t < r, t + 1, t)
    # GEO
    lat, lon = _geo_radians(xy[:, 0]), _geo_radians(xy[:, 1])
    q1 = np.cos(lon[:, None] - lon[None, :])
    q2 = np.cos(lat[:, None] - lat[None, :])
    q3 = np.cos(lat[:, None] + lat[None, :])
    arg = np.clip(0.5 * ((1.0 + q1) * q2 - (1.0 - q1) * q3), -1.0, 1.0)
    m = np.trunc(6378.388 * np.arccos(arg) + 1.0)
    np.fill_diagonal(m, 0)
    return m


def _explicit_matrix(fmt: str, values: np.ndarray, n: int, fail) -> np.ndarray:
    if fmt == "FULL_MATRIX":
        need = n * n
    elif "DIAG" in fmt:
        need = n * (n + 1) // 2
    else:
        need = n * (n - 1) // 2
    if len(values) < need:
        fail(f"EDGE_WEIGHT_SECTION holds {len(values)} numbers, {fmt} of dimension {n} "
             f"needs {need}")
    values = np.asarray(values[:need], dtype=float)
    what = "EDGE_WEIGHT_SECTION: the weight"
    if fmt == "FULL_MATRIX":
        return _checked(values.reshape(n, n), n, fail, what)
    m = np.zeros((n, n))
    diag = "DIAG" in fmt
    # a COL format of one triangle lists the same numbers as the ROW format of the other
    upper = fmt.startswith("UPPER") != fmt.endswith("COL")
    if upper:
        rows, cols = np.triu_indices(n, 0 if diag else 1)
    else:
        rows, cols = np.tril_indices(n, 0 if diag else -1)
    m[rows, cols] = values
    m[cols, rows] = values
    return _checked(m, n, fail, what)


def _read_entries(lines: list[str], fail):
    """The ``KEY : value`` entries, the node coordinates by id and the edge weights in file
    order, of a TSPLIB file's ``lines``."""
    spec: dict[str, str] = {}
    i = 0
    coords: dict[int, tuple[float, ...]] = {}
    weights: list[float] = []
    while i < len(lines):
        raw = lines[i].strip()
        i += 1
        if not raw:
            continue
        key = raw.split(":", 1)[0].strip().upper() if ":" in raw else raw.split()[0].upper()
        if key == "EOF":
            break
        if key in _SECTIONS:
            start = i
            while i < len(lines):
                tokens = lines[i].split()
                if tokens and (tokens[0].upper() in _SECTIONS or tokens[0].upper() == "EOF"
                               or ":" in lines[i]):
                    break
                i += 1
            if key == "NODE_COORD_SECTION":
                _read_coords(lines[start:i], start + 1, coords, fail)
            elif key == "EDGE_WEIGHT_SECTION":
                _read_weights(lines[start:i], start + 1, weights, fail)
            continue
        if ":" not in raw:
            fail(f"expected 'KEY : value' or a section name, got {raw!r}", i)
        spec[key] = raw.split(":", 1)[1].strip()
    return spec, coords, weights


def _read_coords(body: list[str], first_line: int, coords: dict, fail) -> None:
    """Add a ``NODE_COORD_SECTION``'s ``id x y [z]`` lines to ``coords``."""
    for j, line in enumerate(body, first_line):
        tok = line.split()
        if not tok:
            continue
        try:
            node = int(tok[0])
            xyz = tuple(float(t) for t in tok[1:])
        except ValueError:
            fail(f"NODE_COORD_SECTION: expected 'id x y', got {line.strip()!r}", j)
        if len(xyz) not in (2, 3) or not all(map(math.isfinite, xyz)):
            fail(f"NODE_COORD_SECTION: expected 'id x y', got {line.strip()!r}", j)
        if node in coords:
            fail(f"NODE_COORD_SECTION: node {node} is listed twice", j)
        if coords and len(xyz) != len(next(iter(coords.values()))):
            fail(f"NODE_COORD_SECTION: node {node} has {len(xyz)} coordinates, "
                 f"node {next(iter(coords))} {len(next(iter(coords.values())))}", j)
        coords[node] = xyz


def _read_weights(body: list[str], first_line: int, weights: list, fail) -> None:
    """Add an ``EDGE_WEIGHT_SECTION``'s numbers to ``weights``."""
    for j, line in enumerate(body, first_line):
        try:
            weights.extend(float(t) for t in line.split())
        except ValueError:
            fail(f"EDGE_WEIGHT_SECTION: expected numbers, got {line.strip()!r}", j)


def parse_tsplib(text: str, *, path: str | None = None,
                 max_dimension: int | None = None) -> TsplibInstance:
    """Parse the text of a TSPLIB ``.tsp``/``.atsp`` file (see the module docstring).

    ``max_dimension`` lowers the largest DIMENSION accepted (say, to what this machine's
    memory can order); the message then says so.
    """
    def fail(msg, line=None):
        raise MapFormatError(msg, path=path, line=line)

    spec, coords, weights = _read_entries(text.splitlines(), fail)
    kind = spec.get("TYPE", "TSP").split()[0].upper() if spec.get("TYPE") else "TSP"
    if kind not in ("TSP", "ATSP"):
        fail(f"TYPE {kind} is not a travelling-salesman instance (TSP or ATSP)")
    try:
        n = int(spec["DIMENSION"])
    except KeyError:
        fail("no DIMENSION")
    except ValueError:
        fail(f"DIMENSION must be a whole number, got {spec['DIMENSION']!r}")
    top = _MAX_DIMENSION if max_dimension is None else min(_MAX_DIMENSION, max_dimension)
    if not 1 <= n <= top:
        why = "" if top == _MAX_DIMENSION else " (a larger matrix does not fit in memory)"
        fail(f"DIMENSION must be in 1..{top}{why}, got {n}")
    ewt = spec.get("EDGE_WEIGHT_TYPE", "").upper()
    if ewt not in EDGE_WEIGHT_TYPES:
        fail(f"EDGE_WEIGHT_TYPE must be one of {', '.join(EDGE_WEIGHT_TYPES)}, got "
             f"{ewt or 'none'!r}")
    xy = None
    if coords:
        if sorted(coords) != list(range(1, n + 1)):
            fail(f"NODE_COORD_SECTION must list nodes 1..{n} once each, got {len(coords)} "
                 f"ids")
        xy = np.array([coords[k] for k in range(1, n + 1)], dtype=float)
    if ewt == "EXPLICIT":
        fmt = spec.get("EDGE_WEIGHT_FORMAT", "").upper()
        if fmt not in EDGE_WEIGHT_FORMATS:
            fail(f"EDGE_WEIGHT_FORMAT must be one of {', '.join(EDGE_WEIGHT_FORMATS)}, got "
                 f"{fmt or 'none'!r}")
        if not weights:
            fail("EXPLICIT weights but no EDGE_WEIGHT_SECTION")
        matrix = _explicit_matrix(fmt, np.asarray(weights), n, fail)
    else:
        if xy is None:
            fail(f"{ewt} needs a NODE_COORD_SECTION")
        if ewt.endswith("3D") != (xy.shape[1] == 3):
            fail(f"{ewt} needs {'3' if ewt.endswith('3D') else '2'} coordinates per node")
        matrix = _coord_matrix(ewt, xy, fail)
    matrix.setflags(write=False)
    return TsplibInstance(name=spec.get("NAME", Path(path).stem if path else ""), kind=kind,
                          dimension=n, edge_weight_type=ewt, matrix=matrix, coords=xy,
                          comment=spec.get("COMMENT", ""))


def read_tsplib(path, *, max_dimension: int | None = None) -> TsplibInstance:
    """Read a TSPLIB file of at most :data:`MAX_FILE_BYTES` (see :func:`parse_tsplib`)."""
    p = Path(path)
    text = read_text_limited(p, limit=MAX_FILE_BYTES, what="a TSPLIB file")
    return parse_tsplib(text, path=str(p), max_dimension=max_dimension)


def tour_length(matrix, order, *, closed: bool = True) -> int:
    """The integer TSPLIB length of visiting the 0-based cities ``order`` (back to the first
    when ``closed``)."""
    o = np.asarray(order, dtype=np.int64)
    m = np.asarray(matrix)
    total = int(m[o[:-1], o[1:]].sum())
    if closed and len(o) > 1:
        total += int(m[o[-1], o[0]])
    return total
