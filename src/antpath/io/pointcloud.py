"""Point clouds (``.ply``, ``.pcd``, ``.xyz``, ``.las``, ``.laz``) voxelised into occupancy
grids.

Every point marks the cell that contains it as occupied.  Cells are cubes of edge
``resolution`` metres on a lattice anchored at the world origin (so two clouds voxelised at
the same resolution line up); the grid spans the cells from the lowest to the highest point.
Non-finite points (the NaNs of organised PCD clouds) are dropped.

Readers: PLY ``ascii``, ``binary_little_endian`` and ``binary_big_endian`` (the ``vertex``
element's ``x y z`` properties; other elements are skipped); PCD v0.7 ``DATA ascii`` and
``binary`` (our parsers, measured faster and stricter than plyfile and pypcd4 -- see
docs/benchmarks.md) and ``binary_compressed`` (LZF, decoded by ``pypcd4`` once our header
checks pass); XYZ text, one point a line (``x y z`` and optional further columns, separated
by spaces, tabs or commas; ``#`` starts a comment); LAS and LAZ through ``laspy``
(:mod:`antpath.io.las`).

Writers put one point at the centre of every occupied cell and a comment
``antpath grid NX NY NZ CELL_SIZE OX OY OZ`` holding the grid's shape and placement; a reader
that finds it (and is given no other resolution) rebuilds exactly the grid that was written.
"""

from __future__ import annotations

import io
import math
import re
import struct
import warnings
from pathlib import Path

import numpy as np

from ..errors import MapFormatError, plain_message
from ..grid import VoxelGrid
from .atomic import write_text_atomic
from .las import LAS_SUFFIXES, read_las_points, write_las
from .scene import DeferredScene

__all__ = ["DEFAULT_RESOLUTION", "MAX_CELLS", "read_pointcloud", "voxelize_points",
           "write_pointcloud", "read_points", "POINTCLOUD_SUFFIXES", "load_pointcloud_scene"]

#: Cell size in metres used for clouds that carry no grid comment and get no resolution.
DEFAULT_RESOLUTION = 0.1
#: Largest grid a reader will build (cells); beyond it choose a coarser resolution.
MAX_CELLS = 2**27
POINTCLOUD_SUFFIXES = (".ply", ".pcd", ".xyz") + LAS_SUFFIXES

_META = re.compile(r"antpath grid\s+(\d+)\s+(\d+)\s+(\d+)\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)")


def check_resolution(resolution, path) -> float:
    """``resolution`` as a positive finite float (metres), or a one-line MapFormatError
    naming ``path``."""
    try:
        r = float(resolution)
    except (TypeError, ValueError):
        r = math.nan
    if not math.isfinite(r) or r <= 0:
        raise MapFormatError(f"resolution must be a positive number of metres, got "
                             f"{resolution!r}", path=str(path) if path else None)
    return r


def voxelize_points(points, resolution: float, *, name: str = "", path=None) -> VoxelGrid:
    """Occupancy grid of cells of edge ``resolution`` (metres) containing ``points`` (n, 3).

    The lattice is anchored at the world origin: cell ``i`` along an axis covers
    ``[(k0 + i)·res, (k0 + i + 1)·res)`` with ``k0 = floor(min / res)``.
    """
    res = check_resolution(resolution, path)
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    p = p[np.all(np.isfinite(p), axis=1)]
    if len(p) == 0:
        raise MapFormatError("the cloud has no finite points to voxelise",
                             path=str(path) if path else None)
    k = _lattice_index(p, res, path)
    k0 = k.min(axis=0)
    shape = k.max(axis=0) - k0 + 1
    check_size(shape, res, path)
    occ = np.zeros(tuple(int(s) for s in shape), dtype=bool)
    idx = k - k0
    occ[idx[:, 0], idx[:, 1], idx[:, 2]] = True
    return VoxelGrid(occ, cell_size=res, origin=np.round(k0 * res, 12), name=name)


#: Largest cell index (in magnitude) a reader accepts: every integer up to it is exact in a
#: float, so the index of a point and the placement of its cell stay exact.
_MAX_INDEX = 2**52


def _lattice_index(p, res, path) -> np.ndarray:
    """``floor(p / res)`` as int64 cell indices, refusing points beyond the lattice (a cast
    would silently wrap them to INT64_MIN and misplace the whole grid)."""
    with np.errstate(over="ignore"):
        k = np.floor(p / res)
    far = ~np.all(np.abs(k) <= _MAX_INDEX, axis=1)
    if far.any():
        x, y, z = (float(v) for v in p[far][0])
        raise MapFormatError(f"{int(far.sum())} point(s) lie too far from the origin for a "
                             f"{res:g} m lattice (more than 2**52 cells), e.g. ({x:g}, {y:g}, "
                             f"{z:g}); remove them or choose a coarser resolution",
                             path=str(path) if path else None)
    return k.astype(np.int64)


def check_size(shape, res, path) -> None:
    """Refuse a grid of ``shape`` (voxelised at ``res`` m) past :data:`MAX_CELLS` cells."""
    n = int(np.prod(np.asarray(shape, dtype=object)))
    if n > MAX_CELLS:
        dims = "x".join(str(int(s)) for s in shape)
        raise MapFormatError(f"voxelising at {res:g} m gives a {dims} grid ({n} cells, more "
                             f"than {MAX_CELLS}); choose a coarser resolution",
                             path=str(path) if path else None)


def _from_meta(points, meta, name, path) -> VoxelGrid:
    nx, ny, nz, cs, ox, oy, oz = meta
    try:
        shape = (int(nx), int(ny), int(nz))
        cell, origin = float(cs), (float(ox), float(oy), float(oz))
    except ValueError:
        raise MapFormatError("malformed 'antpath grid' comment", path=str(path)) from None
    if min(shape) < 1 or not (math.isfinite(cell) and cell > 0) or \
            not all(math.isfinite(v) for v in origin):
        raise MapFormatError("malformed 'antpath grid' comment", path=str(path))
    check_size(shape, cell, path)
    occ = np.zeros(shape, dtype=bool)
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    p = p[np.all(np.isfinite(p), axis=1)]
    with np.errstate(over="ignore"):
        k = np.floor((p - np.asarray(origin)) / cell)
    inside = np.all((k >= 0) & (k < np.asarray(shape)), axis=1)
    if not inside.all():
        raise MapFormatError(f"{int((~inside).sum())} points lie outside the grid named in "
                             f"the 'antpath grid' comment", path=str(path))
    k = k.astype(np.int64)  # 0 <= k < shape: the cast is exact
    occ[k[:, 0], k[:, 1], k[:, 2]] = True
    return VoxelGrid(occ, cell_size=cell, origin=origin, name=name)


def load_pointcloud_scene(path) -> DeferredScene:
    """Read a point cloud now and voxelise it on first use (see :class:`DeferredScene`)."""
    path = Path(path)
    points, meta = read_points(path)

    def voxeliser(resolution: float | None = None) -> VoxelGrid:
        return _grid_of(points, meta, path, resolution)
    return DeferredScene(voxeliser=voxeliser, options=("resolution",))


# ------------------------------------------------------------------ readers
def read_points(path) -> tuple[np.ndarray, tuple | None]:
    """The points (n, 3) of a ``.ply``/``.pcd``/``.xyz``/``.las``/``.laz`` file and its grid
    comment, if any."""
    path = Path(path)
    if not path.is_file():
        raise MapFormatError("no such file", path=str(path))
    data = path.read_bytes()
    suffix = path.suffix.lower()
    if suffix == ".ply":
        return _read_ply(data, path)
    if suffix == ".pcd":
        return _read_pcd(data, path)
    if suffix == ".xyz":
        return _read_xyz(data, path)
    if suffix in LAS_SUFFIXES:
        return read_las_points(data, path)
    raise MapFormatError(f"not a point cloud suffix: {path.suffix!r}", path=str(path))


def read_pointcloud(path, *, resolution: float | None = None) -> VoxelGrid:
    """Read a point cloud and voxelise it.

    Parameters
    ----------
    path : path-like
        A ``.ply``, ``.pcd``, ``.xyz``, ``.las`` or ``.laz`` file.
    resolution : float, optional
        Cell size in metres.  Default: the grid named by the file's ``antpath grid`` comment
        if it has one, else :data:`DEFAULT_RESOLUTION`.

    Raises
    ------
    MapFormatError
        If the file is missing or malformed, holds no finite point, or the grid would be
        larger than :data:`MAX_CELLS`.
    """
    path = Path(path)
    points, meta = read_points(path)
    return _grid_of(points, meta, path, resolution)


def _grid_of(points, meta, path: Path, resolution) -> VoxelGrid:
    if resolution is None and meta is not None:
        return _from_meta(points, meta, path.stem, path)
    res = DEFAULT_RESOLUTION if resolution is None else resolution
    return voxelize_points(points, res, name=path.stem, path=path)


def _header_lines(data: bytes, end: bytes, path, *, what: str):
    """Split off a text header ending with the line ``end`` (inclusive); returns
    (lines, byte offset of the body)."""
    lines = []
    pos = 0
    while True:
        nl = data.find(b"\n", pos)
        if nl < 0:
            raise MapFormatError(f"{what} header has no '{end.decode()}' line", path=str(path))
        raw = data[pos:nl].rstrip(b"\r")
        try:
            text = raw.decode("ascii")
        except UnicodeDecodeError:
            raise MapFormatError(f"{what} header is not ASCII text", path=str(path),
                                 line=len(lines) + 1) from None
        lines.append(text)
        pos = nl + 1
        if text.strip().startswith(end.decode()):
            return lines, pos
        if len(lines) > 10000:
            raise MapFormatError(f"{what} header has no '{end.decode()}' line", path=str(path))


_PLY_TYPES = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2",
              "int16": "i2", "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4",
              "uint": "u4", "uint32": "u4", "float": "f4", "float32": "f4", "double": "f8",
              "float64": "f8"}


def _meta_in(lines) -> tuple | None:
    for line in lines:
        m = _META.search(line)
        if m:
            return m.groups()
    return None


def _read_ply(data: bytes, path):
    if not data.startswith(b"ply"):
        raise MapFormatError("not a PLY file: the first line must be 'ply'", path=str(path),
                             line=1)
    lines, body = _header_lines(data, b"end_header", path, what="PLY")
    fmt = None
    elements: list[list] = []  # [name, count, [(prop name, dtype or ('list', ct, it))], line]
    for no, line in enumerate(lines[1:-1], start=2):
        parts = line.split()
        if not parts or parts[0] in ("comment", "obj_info"):
            continue
        if parts[0] == "format":
            if len(parts) != 3 or parts[1] not in ("ascii", "binary_little_endian",
                                                   "binary_big_endian"):
                raise MapFormatError(f"unknown PLY format line {line!r}", path=str(path),
                                     line=no)
            fmt = parts[1]
        elif parts[0] == "element":
            if len(parts) != 3 or not parts[2].isdigit():
                raise MapFormatError(f"malformed element line {line!r}", path=str(path),
                                     line=no)
            elements.append([parts[1], int(parts[2]), [], no])
        elif parts[0] == "property":
            if not elements:
                raise MapFormatError("property before any element", path=str(path), line=no)
            if len(parts) == 5 and parts[1] == "list" and parts[2] in _PLY_TYPES \
                    and parts[3] in _PLY_TYPES:
                elements[-1][2].append((parts[4], ("list", _PLY_TYPES[parts[2]],
                                                   _PLY_TYPES[parts[3]])))
            elif len(parts) == 3 and parts[1] in _PLY_TYPES:
                elements[-1][2].append((parts[2], _PLY_TYPES[parts[1]]))
            else:
                raise MapFormatError(f"malformed property line {line!r}", path=str(path),
                                     line=no)
            if [p for p, _ in elements[-1][2]].count(elements[-1][2][-1][0]) > 1:
                raise MapFormatError(f"element {elements[-1][0]!r} names property "
                                     f"{elements[-1][2][-1][0]!r} twice", path=str(path),
                                     line=no)
        else:
            raise MapFormatError(f"unknown PLY header line {line!r}", path=str(path), line=no)
    if fmt is None:
        raise MapFormatError("PLY header has no format line", path=str(path))
    meta = _meta_in(lines)
    names = [e[0] for e in elements]
    if "vertex" not in names:
        raise MapFormatError("PLY file has no vertex element", path=str(path))
    _, _, vertex_props, vertex_line = elements[names.index("vertex")]
    if any(isinstance(t, tuple) for _, t in vertex_props):
        raise MapFormatError("PLY vertex element with list properties is not supported",
                             path=str(path), line=vertex_line)
    missing = [a for a in "xyz" if a not in [p for p, _ in vertex_props]]
    if missing:
        raise MapFormatError(f"vertices have no {', '.join(missing)} property", path=str(path))
    if fmt == "ascii":
        return _ply_ascii(data[body:], elements, path, first_line=len(lines) + 1), meta
    order = "<" if fmt == "binary_little_endian" else ">"
    offset = body
    for name, count, props, no in elements:
        if any(isinstance(t, tuple) for _, t in props):
            raise MapFormatError(f"binary PLY element {name!r} with list properties before "
                                 f"the vertices is not supported", path=str(path), line=no)
        try:
            dtype = np.dtype([(p, order + t) for p, t in props])
        except (ValueError, TypeError):
            raise MapFormatError(f"PLY element {name!r} has properties numpy cannot lay out",
                                 path=str(path), line=no) from None
        size = dtype.itemsize * count
        if len(data) < offset + size:
            raise MapFormatError(f"binary PLY data ends early: element {name!r} needs {size} "
                                 f"bytes, {max(len(data) - offset, 0)} left", path=str(path))
        if name == "vertex":
            arr = np.frombuffer(data, dtype=dtype, count=count, offset=offset)
            return _xyz_columns(arr), meta
        offset += size
    raise AssertionError("unreachable")  # pragma: no cover


def _ascii_table(lines: list[str], width: int, cols: list[int]) -> np.ndarray | None:
    """Columns ``cols`` of ``lines`` of exactly ``width`` numbers each, parsed by numpy at
    once rather than line by line in Python; None when any line differs, and the caller's
    line loop then reads the file with its own rules and names the bad line."""
    if not lines:
        return np.empty((0, 3))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            table = np.loadtxt(lines, dtype=float, comments=None, ndmin=2)
    except (ValueError, TypeError, OverflowError):
        return None
    if table.shape != (len(lines), width):
        return None
    return np.ascontiguousarray(table[:, cols])


def _xyz_columns(arr) -> np.ndarray:
    """The ``x``, ``y``, ``z`` fields of a structured array as an (n, 3) float array."""
    return np.stack([arr[a].astype(float) for a in "xyz"], axis=1)


def _ply_ascii(body: bytes, elements, path, *, first_line: int):
    text = body.decode("ascii", errors="replace").splitlines()
    row = 0
    for name, count, props, _ in elements:
        if name != "vertex":
            row += count
            continue
        pnames = [p for p, _ in props]
        cols = [pnames.index(a) for a in "xyz"]
        if len(text) < row + count:
            raise MapFormatError(f"PLY data ends early: {count} vertices announced, "
                                 f"{max(len(text) - row, 0)} lines found", path=str(path))
        pts = _ascii_table(text[row:row + count], len(pnames), cols)
        if pts is not None:
            return pts
        pts = np.empty((count, 3))
        for i in range(count):
            parts = text[row + i].split()
            try:
                if len(parts) < len(pnames):
                    raise ValueError
                pts[i] = [float(parts[c]) for c in cols]
            except ValueError:
                raise MapFormatError(f"expected {len(pnames)} numbers on a vertex line, got "
                                     f"{text[row + i]!r}", path=str(path),
                                     line=first_line + row + i) from None
        return pts
    raise AssertionError("unreachable")  # pragma: no cover


#: Largest COUNT (values in one field) a PCD reader accepts; real clouds use at most a few
#: hundred (feature histograms), and numpy cannot build a record beyond a C int anyway.
_MAX_FIELD_COUNT = 2**20

_PCD_TYPES = {("F", 4): "f4", ("F", 8): "f8", ("I", 1): "i1", ("I", 2): "i2", ("I", 4): "i4",
              ("I", 8): "i8", ("U", 1): "u1", ("U", 2): "u2", ("U", 4): "u4", ("U", 8): "u8"}


def _read_pcd(data: bytes, path):
    lines, body = _header_lines(data, b"DATA", path, what="PCD")
    head = _pcd_header(lines, path)
    meta = _meta_in(lines)
    fields, counts, n_points, dtype = _pcd_layout(head, path)
    mode = head["DATA"][0].lower() if head["DATA"] else ""
    if mode == "binary":
        need = dtype.itemsize * n_points
        if len(data) - body < need:
            raise MapFormatError(f"binary PCD data ends early: {n_points} points need {need} "
                                 f"bytes, {len(data) - body} found", path=str(path))
        arr = np.frombuffer(data, dtype=dtype, count=n_points, offset=body)
        return _xyz_columns(arr), meta
    if mode == "ascii":
        rows = data[body:].decode("ascii", errors="replace").splitlines()
        return _pcd_ascii(rows, fields, counts, n_points, len(lines), path), meta
    if mode == "binary_compressed":
        return _pcd_compressed(data, body, dtype, n_points, path), meta
    raise MapFormatError(f"unknown PCD DATA mode {' '.join(head['DATA'])!r}", path=str(path))


def _pcd_header(lines: list[str], path) -> dict[str, list[str]]:
    """The PCD header's lines by keyword (upper case), its values split."""
    head: dict[str, list[str]] = {}
    for no, line in enumerate(lines, start=1):
        parts = line.split()
        if not parts or parts[0].startswith("#"):
            continue
        head[parts[0].upper()] = parts[1:]
        if parts[0].upper() not in ("VERSION", "FIELDS", "SIZE", "TYPE", "COUNT", "WIDTH",
                                    "HEIGHT", "VIEWPOINT", "POINTS", "DATA"):
            raise MapFormatError(f"unknown PCD header line {line!r}", path=str(path), line=no)
    return head


def _pcd_layout(head: dict[str, list[str]], path):
    """The point record a PCD header describes: (fields, counts, points, numpy dtype)."""
    for key in ("FIELDS", "SIZE", "TYPE", "DATA"):
        if key not in head:
            raise MapFormatError(f"PCD header has no {key} line", path=str(path))
    fields, sizes, types = head["FIELDS"], head["SIZE"], head["TYPE"]
    counts = head.get("COUNT", ["1"] * len(fields))
    if not (len(fields) == len(sizes) == len(types) == len(counts)):
        raise MapFormatError("PCD FIELDS, SIZE, TYPE and COUNT disagree in length",
                             path=str(path))
    try:
        sizes_i = [int(s) for s in sizes]
        counts_i = [int(c) for c in counts]
        if "POINTS" in head:
            n_points = int(head["POINTS"][0])
        else:
            n_points = int(head["WIDTH"][0]) * int(head.get("HEIGHT", ["1"])[0])
    except (ValueError, IndexError, KeyError):
        raise MapFormatError("malformed PCD SIZE, COUNT or POINTS", path=str(path)) from None
    if n_points < 0:
        raise MapFormatError(f"PCD point count must not be negative, got {n_points}",
                             path=str(path))
    missing = [a for a in "xyz" if a not in fields]
    if missing:
        raise MapFormatError(f"PCD cloud has no {', '.join(missing)} field", path=str(path))
    return fields, counts_i, n_points, _pcd_dtype(fields, sizes_i, types, counts_i, path)


def _pcd_dtype(fields, sizes, types, counts, path) -> np.dtype:
    """The numpy record of one point: a field per PCD field, repeated names made unique."""
    dtypes = []
    for f, s, t, c in zip(fields, sizes, types, counts, strict=True):
        key = (t.upper(), s)
        if key not in _PCD_TYPES or not 1 <= c <= _MAX_FIELD_COUNT:
            raise MapFormatError(f"unsupported PCD field {f!r}: TYPE {t} SIZE {s} COUNT {c}",
                                 path=str(path))
        if f in ("x", "y", "z") and c != 1:
            raise MapFormatError(f"PCD field {f!r} is a coordinate and needs COUNT 1, got "
                                 f"COUNT {c}", path=str(path))
        dtypes.append((f, "<" + _PCD_TYPES[key], (c,)) if c > 1 else
                      (f, "<" + _PCD_TYPES[key]))
    # fields such as "_" (padding) may repeat: give each a unique name
    seen: dict[str, int] = {}
    uniq = []
    for d in dtypes:
        k = seen.get(d[0], 0)
        seen[d[0]] = k + 1
        uniq.append((d[0] if k == 0 else f"{d[0]}__{k}",) + tuple(d[1:]))
    try:
        return np.dtype(uniq)
    except (ValueError, TypeError, OverflowError):
        raise MapFormatError("PCD FIELDS, SIZE, TYPE and COUNT do not describe a valid point "
                             "layout", path=str(path)) from None


def _pcd_ascii(rows: list[str], fields, counts, n_points: int, header_lines: int,
               path) -> np.ndarray:
    """The x, y, z columns of ``DATA ascii`` point lines ``rows`` (blank lines skipped)."""
    col = {}
    width = 0
    for f, c in zip(fields, counts, strict=True):
        if f in ("x", "y", "z"):
            col[f] = width
        width += c
    xyz = [col[a] for a in "xyz"]
    pts = _ascii_table(rows[:n_points], width, xyz) if len(rows) >= n_points else None
    if pts is not None:  # no blank line among them: numpy speed
        return pts
    rows = [(i, r) for i, r in enumerate(rows) if r.strip()]
    if len(rows) < n_points:
        raise MapFormatError(f"PCD data ends early: {n_points} points announced, "
                             f"{len(rows)} lines found", path=str(path))
    pts = np.empty((n_points, 3))
    for k, (i, r) in enumerate(rows[:n_points]):
        parts = r.split()
        try:
            if len(parts) < width:
                raise ValueError
            pts[k] = [float(parts[col[a]]) for a in "xyz"]
        except ValueError:
            raise MapFormatError(f"expected {width} numbers on a point line, got {r!r}",
                                 path=str(path), line=header_lines + i + 1) from None
    return pts


def _pcd_compressed(data: bytes, body: int, dtype, n_points: int, path) -> np.ndarray:
    """``DATA binary_compressed``: two little-endian uint32 (compressed and uncompressed
    size), then the fields one after another, LZF-compressed.  Decoded by ``pypcd4``, once
    the sizes are checked against the header (so a damaged size is refused, never a request
    for gigabytes or a cloud read with shifted fields)."""
    need = dtype.itemsize * n_points
    if len(data) - body < 8:
        raise MapFormatError("binary_compressed PCD data ends before its sizes",
                             path=str(path))
    csize, usize = struct.unpack_from("<II", data, body)
    if usize != need:
        raise MapFormatError(f"binary_compressed PCD data holds {usize} bytes uncompressed; "
                             f"{n_points} points need {need}", path=str(path))
    if csize > len(data) - body - 8:
        raise MapFormatError(f"binary_compressed PCD data ends early: {csize} compressed "
                             f"bytes announced, {len(data) - body - 8} found", path=str(path))
    if n_points == 0:
        return np.empty((0, 3))
    from pypcd4 import PointCloud  # imports pydantic: only when such a file is read

    try:
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore")
            pts = PointCloud.from_fileobj(io.BytesIO(data)).numpy(("x", "y", "z"))
    except MemoryError:
        raise
    except Exception as exc:  # noqa: BLE001 - pypcd4 and LZF raise many kinds
        raise MapFormatError(f"malformed binary_compressed PCD data ({plain_message(exc)})",
                             path=str(path)) from None
    pts = np.asarray(pts, dtype=float).reshape(-1, 3)
    if len(pts) != n_points:
        raise MapFormatError(f"binary_compressed PCD data holds {len(pts)} points, "
                             f"{n_points} announced", path=str(path))
    return pts


def _read_xyz(data: bytes, path):
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise MapFormatError("an .xyz file must be text", path=str(path)) from None
    meta = None
    pts = []
    for no, line in enumerate(text.splitlines(), start=1):
        body, _, comment = line.partition("#")
        if comment and meta is None:
            m = _META.search(comment)
            meta = m.groups() if m else None
        parts = body.replace(",", " ").split()
        if not parts:
            continue
        try:
            if len(parts) < 3:
                raise ValueError
            pts.append((float(parts[0]), float(parts[1]), float(parts[2])))
        except ValueError:
            raise MapFormatError(f"expected x y z numbers, got {line.strip()!r}",
                                 path=str(path), line=no) from None
    return np.asarray(pts, dtype=float).reshape(-1, 3), meta


# ------------------------------------------------------------------ writers
def write_pointcloud(grid: VoxelGrid, path) -> Path:
    """Write the centres of the occupied cells as a text cloud (LAS/LAZ: binary, see
    :func:`antpath.io.las.write_las`), with the grid comment."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in LAS_SUFFIXES:
        return write_las(grid, path)
    pts = grid.cell_to_world(np.argwhere(grid.occupancy)).reshape(-1, 3)
    ox, oy, oz = (repr(float(v)) for v in grid.origin)
    nx, ny, nz = grid.shape
    meta = f"antpath grid {nx} {ny} {nz} {grid.cell_size!r} {ox} {oy} {oz}"
    rows = "".join(f"{x!r} {y!r} {z!r}\n" for x, y, z in pts.tolist())
    if suffix == ".ply":
        text = (f"ply\nformat ascii 1.0\ncomment {meta}\nelement vertex {len(pts)}\n"
                f"property double x\nproperty double y\nproperty double z\nend_header\n"
                + rows)
    elif suffix == ".pcd":
        text = (f"# .PCD v0.7 - Point Cloud Data file format\n# {meta}\nVERSION 0.7\n"
                f"FIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nCOUNT 1 1 1\nWIDTH {len(pts)}\n"
                f"HEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {len(pts)}\nDATA ascii\n" + rows)
    elif suffix == ".xyz":
        text = f"# {meta}\n" + rows
    else:
        raise MapFormatError(f"not a point cloud suffix: {path.suffix!r}", path=str(path))
    return write_text_atomic(path, text)
