"""LAS and LAZ point clouds (ASPRS LAS 1.0-1.4), read and written through ``laspy``.

LAZ (compressed LAS) goes through laspy's ``lazrs`` backend.  The points are voxelised like
every other point cloud (see :mod:`antpath.io.pointcloud`).  The writer puts one point at the
centre of every occupied cell, with a scale of an eighth of a cell so that every centre is
exact, and stores the ``antpath grid NX NY NZ CELL_SIZE OX OY OZ`` line in a variable-length
record (user ``antpath``, record 1); a reader that finds it rebuilds exactly that grid.

laspy trusts its header more than antpath does: before any point is decoded, the header's
point count is checked against the bytes the file holds, and the scales and offsets must be
finite, so a damaged header is refused rather than read as a different cloud or a request
for gigabytes.  Whatever laspy or lazrs raise on a malformed file becomes the one-line
:class:`~antpath.errors.MapFormatError` naming it; laspy's log messages never reach the
terminal.
"""

from __future__ import annotations

import contextlib
import io
import logging
import math
import os
import struct
import tempfile
import warnings
from pathlib import Path

import numpy as np

from ..errors import MapFormatError, plain_message
from .atomic import atomic_write

__all__ = ["LAS_SUFFIXES", "read_las_points", "write_las"]

LAS_SUFFIXES = (".las", ".laz")
_VLR_USER, _VLR_ID = "antpath", 1
#: a LAZ file expands to at most this many times its size (LASzip reaches 5-15 on scans; a
#: header announcing more points than this is damaged or hostile, never a real cloud)
_MAX_LAZ_RATIO = 1000


@contextlib.contextmanager
def _quiet():
    """laspy logs warnings (unknown versions, odd sizes) to the root handler: keep them, and
    numpy's overflow warnings, off the user's terminal -- the outcome is the error or the
    points."""
    log = logging.getLogger("laspy")
    level, propagate = log.level, log.propagate
    log.setLevel(logging.CRITICAL + 1)
    log.propagate = False
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            with np.errstate(all="ignore"):
                yield
    finally:
        log.setLevel(level)
        log.propagate = propagate


@contextlib.contextmanager
def _captured_stderr():
    """Send the process's fd 2 (where a lazrs panic prints its backtrace) to a scratch file
    (as antpath.io.octomap does for the C++ library)."""
    try:
        saved = os.dup(2)
    except OSError:  # pragma: no cover - no stderr at all
        yield
        return
    with tempfile.TemporaryFile() as tmp:
        try:
            os.dup2(tmp.fileno(), 2)
            yield
        finally:
            os.dup2(saved, 2)
            os.close(saved)


def _fail(msg, path):
    raise MapFormatError(msg, path=str(path))


def read_las_points(data: bytes, path) -> tuple[np.ndarray, tuple | None]:
    """The points (n, 3) of a ``.las``/``.laz`` file's bytes and its grid record, if any."""
    import laspy  # a few hundred ms: only when a LAS file is read

    if not data.startswith(b"LASF"):
        _fail("not a LAS file: it must start with 'LASF'", path)
    compressed = Path(path).suffix.lower() == ".laz"
    _check_raw(data, compressed, path)
    with _quiet(), _captured_stderr():  # a lazrs panic prints a Rust backtrace on fd 2
        try:
            with laspy.open(io.BytesIO(data)) as reader:
                header = reader.header
                _check_header(header, len(data), compressed, path)
                las = reader.read()
            xyz = np.stack([np.asarray(las.x, dtype=float), np.asarray(las.y, dtype=float),
                            np.asarray(las.z, dtype=float)], axis=1)
        except (MapFormatError, MemoryError, KeyboardInterrupt, SystemExit):
            raise
        except BaseException as exc:  # noqa: BLE001 - laspy raises many kinds, and a lazrs
            # panic (pyo3's PanicException) is a BaseException
            _fail(f"malformed {'LAZ' if compressed else 'LAS'} file ({plain_message(exc)})",
                  path)
    if len(xyz) != header.point_count:
        _fail(f"LAS data ends early: {header.point_count} points announced, {len(xyz)} read",
              path)
    return xyz, _meta(header)


def _check_raw(data: bytes, compressed: bool, path) -> None:
    """The public header block's counts, sizes and scales, checked on the raw bytes before
    laspy sees them: laspy loops over a header's VLR count and allocates by its sizes, so a
    damaged count would cost minutes and gigabytes before its own error."""
    if len(data) < 227:
        _fail(f"LAS header needs 227 bytes, the file has {len(data)}", path)
    header_size, offset, n_vlrs = struct.unpack_from("<HII", data, 94)
    record, legacy = struct.unpack_from("<HI", data, 105)
    scales = struct.unpack_from("<3d", data, 131)
    offsets = struct.unpack_from("<3d", data, 155)
    counts = [legacy]
    if not 227 <= header_size <= offset <= len(data):
        _fail(f"LAS header size {header_size} and point data offset {offset} do not fit a "
              f"file of {len(data)} bytes", path)
    if n_vlrs * 54 > offset - header_size:
        _fail(f"LAS header announces {n_vlrs} variable-length records, more than fit before "
              f"the point data", path)
    if data[25] >= 4 and header_size >= 375:  # LAS 1.4: extended records, 64-bit count
        evlr_start, n_evlrs, count = struct.unpack_from("<QIQ", data, 235)
        counts.append(count)
        if n_evlrs and (evlr_start > len(data) or n_evlrs * 60 > len(data) - evlr_start):
            _fail(f"LAS header announces {n_evlrs} extended records past the end of the "
                  f"file", path)
    if not all(math.isfinite(v) and v != 0 for v in scales):
        _fail(f"LAS scales must be finite and non-zero, got {[f'{v:g}' for v in scales]}",
              path)
    if not all(math.isfinite(v) for v in offsets):
        _fail(f"LAS offsets must be finite, got {[f'{v:g}' for v in offsets]}", path)
    body = len(data) - offset
    if compressed:
        _check_chunk_table(data, offset, max(counts), path)
    for n in counts:
        if not compressed and n * record > body:
            _fail(f"LAS data ends early: {n} points of {record} bytes need {n * record} "
                  f"bytes, {body} found", path)
        if compressed and n * record > _MAX_LAZ_RATIO * max(body, 1):
            _fail(f"LAZ header announces {n} points, more than {body} bytes of compressed "
                  f"data can hold", path)


def _check_chunk_table(data: bytes, offset: int, n_points: int, path) -> None:
    """LAZ point data starts with the offset of its chunk table (-1: none), which starts
    with a version and the number of chunks; lazrs allocates 16 bytes a chunk up front and
    aborts the whole process when that fails (2**32 - 1 chunks: 64 GiB).  A chunk holds at
    least one point and one byte."""
    if len(data) - offset < 8:
        _fail("LAZ point data ends before its chunk table offset", path)
    (table,) = struct.unpack_from("<q", data, offset)
    if table == -1:
        return
    if not offset + 8 <= table <= len(data) - 8:
        _fail(f"LAZ chunk table offset {table} lies outside the file", path)
    (chunks,) = struct.unpack_from("<I", data, table + 4)
    if chunks > min(n_points + 1, len(data) - offset):
        _fail(f"LAZ chunk table announces {chunks} chunks for {n_points} points", path)


def _check_header(header, size: int, compressed: bool, path) -> None:
    scales = np.asarray(header.scales, dtype=float)
    offsets = np.asarray(header.offsets, dtype=float)
    if not (np.all(np.isfinite(scales)) and np.all(scales != 0)):
        _fail(f"LAS scales must be finite and non-zero, got {scales.tolist()}", path)
    if not np.all(np.isfinite(offsets)):
        _fail(f"LAS offsets must be finite, got {offsets.tolist()}", path)
    n = int(header.point_count)
    record = int(header.point_format.size)
    body = size - int(header.offset_to_point_data)
    if body < 0:
        _fail("LAS header points past the end of the file", path)
    if not compressed and n * record > body:
        _fail(f"LAS data ends early: {n} points of {record} bytes need {n * record} bytes, "
              f"{body} found", path)
    if compressed and n * record > _MAX_LAZ_RATIO * max(body, 1):
        _fail(f"LAZ header announces {n} points, more than {body} bytes of compressed data "
              f"can hold", path)


def _meta(header) -> tuple | None:
    for vlr in header.vlrs:
        if getattr(vlr, "user_id", "") == _VLR_USER and getattr(vlr, "record_id", 0) == _VLR_ID:
            raw = getattr(vlr, "record_data", b"")
            parts = bytes(raw).decode("ascii", errors="replace").split()
            if len(parts) == 9 and parts[:2] == ["antpath", "grid"]:
                return tuple(parts[2:])
    return None


def write_las(grid, path) -> Path:
    """Write the centres of ``grid``'s occupied cells as LAS (or LAZ, by suffix)."""
    import laspy

    path = Path(path)
    cell = float(grid.cell_size)
    origin = [float(v) for v in grid.origin]
    idx = np.argwhere(grid.occupancy)
    nx, ny, nz = grid.shape
    if max(grid.shape) * 8 + 4 >= 2**31 or not math.isfinite(cell / 8):
        _fail("grid too large for LAS integer coordinates", path)
    header = laspy.LasHeader(point_format=0, version="1.2")
    header.scales = np.array([cell / 8] * 3)
    header.offsets = np.asarray(origin)
    meta = (f"antpath grid {nx} {ny} {nz} {cell!r} {origin[0]!r} {origin[1]!r} "
            f"{origin[2]!r}")
    header.vlrs.append(laspy.VLR(user_id=_VLR_USER, record_id=_VLR_ID,
                                 description="antpath grid", record_data=meta.encode()))
    las = laspy.LasData(header)
    # integer coordinates: centre of cell i is (8 i + 4) eighths of a cell from the origin
    ints = (idx * 8 + 4).astype(np.int32)
    las.X, las.Y, las.Z = ints[:, 0], ints[:, 1], ints[:, 2]
    compress = path.suffix.lower() == ".laz"

    def _w(tmp):
        with _quiet(), open(tmp, "wb") as out:  # a stream: laspy would go by tmp's suffix
            las.write(out, do_compress=compress)
    return atomic_write(path, _w)
