"""OctoMap octrees (``.bt`` binary, ``.ot`` full) through the ``pyoctomap`` binding.

An OcTree stores cubic leaves of edge ``resolution · 2^k`` on a lattice anchored at the world
origin, each occupied, free or (absent) unknown.  :func:`read_octomap` voxelises it at a
chosen resolution (default: the tree's own): a cell is occupied iff it overlaps an occupied
leaf with positive volume.  The grid spans every known leaf (free or occupied), snapped
outwards to the chosen lattice.  Unknown space is free by default; ``unknown="occupied"``
blocks every cell that overlaps no known leaf.

:func:`write_octomap` stores every cell of a grid -- occupied cells as occupied leaves, free
cells as free leaves -- in a tree of the grid's cell size, so reading it back gives the same
grid.  The grid's origin must then lie on the octree lattice (a whole number of cells from
the world origin), and every cell within the tree's 16-bit key range: cells ``-2^15`` to
``2^15 - 1`` from the world origin along each axis (about ±3.3 km at 0.1 m cells).

Before the library reads a file, its node stream is walked to check it is complete: the
library itself reads a cut file as a different, garbage tree.

The C++ library reports read errors on stderr; they are captured and turned into the one-line
:class:`~antpath.errors.MapFormatError`.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

import numpy as np

from ..errors import MapFormatError
from ..grid import VoxelGrid
from .atomic import atomic_write
from .pointcloud import check_resolution, check_size
from .scene import DeferredScene

__all__ = ["UNKNOWN_MODES", "load_octomap_scene", "read_octomap", "write_octomap"]

UNKNOWN_MODES = ("free", "occupied")
_HEADERS = {".bt": b"# Octomap OcTree binary file", ".ot": b"# Octomap OcTree file"}
#: OctoMap addresses cells by 16-bit keys, ``key = floor(coord / res) + 2^15``: a tree can
#: hold cells ``-2^15 .. 2^15 - 1`` from the world origin along each axis, and no others.
_KEY_HALF = 2**15
_TREE_DEPTH = 16


def _binding():
    try:
        import pyoctomap
    except ImportError as exc:  # pragma: no cover - the package is a dependency
        raise MapFormatError(f"reading OctoMap files needs the 'pyoctomap' package "
                             f"(pip install pyoctomap): {exc}") from None
    return pyoctomap


@contextlib.contextmanager
def _captured_stderr():
    """Redirect the process's fd 2 (where the C++ library writes) into a buffer."""
    buf = {"text": ""}
    try:
        saved = os.dup(2)
    except OSError:  # pragma: no cover - no stderr at all
        yield buf
        return
    with tempfile.TemporaryFile() as tmp:
        try:
            os.dup2(tmp.fileno(), 2)
            yield buf
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            buf["text"] = tmp.read().decode("utf-8", errors="replace")


def _first_error(text: str) -> str:
    for line in text.splitlines():
        line = line.strip()
        if line:
            return line.removeprefix("ERROR:").strip()
    return ""


def _check_header(path: Path, head: bytes) -> None:
    suffix = path.suffix.lower()
    first = head.split(b"\n", 1)[0].rstrip(b"\r")
    want = _HEADERS[suffix]
    if not first.startswith(want):
        other = [s for s, h in _HEADERS.items() if first.startswith(h) and s != suffix]
        hint = f" (this looks like a {other[0]} file)" if other else ""
        raise MapFormatError(f"not an OctoMap {suffix} file: the first line must start with "
                             f"{want.decode()!r}{hint}", path=str(path), line=1)
    for line in head.split(b"\n")[1:]:
        parts = line.split()
        if parts[:1] == [b"id"]:
            tree_id = parts[1].decode("ascii", "replace") if len(parts) > 1 else ""
            if tree_id != "OcTree":
                raise MapFormatError(f"OctoMap tree type {tree_id!r} is not supported (only "
                                     f"'OcTree')", path=str(path))
            return
        if parts[:1] == [b"data"]:
            break
    raise MapFormatError("OctoMap header has no 'id' line", path=str(path))


#: The library keeps coordinates as float32: a tree whose 2^16 cells per axis at its
#: resolution span beyond float32's range has no finite leaf position.
_MAX_TREE_RESOLUTION = float(np.finfo(np.float32).max) / 2**17


def _check_tree_resolution(path: Path, head: bytes) -> None:
    """Refuse a header ``res`` for which the tree's positions are not finite, before the
    library reads it (it would print one error line per leaf)."""
    for line in head.split(b"\n")[1:]:
        parts = line.split()
        if parts[:1] == [b"res"]:
            try:
                res = float(parts[1])
            except (IndexError, ValueError):
                raise MapFormatError("malformed OctoMap 'res' line", path=str(path)) from None
            if not (0 < res <= _MAX_TREE_RESOLUTION):
                raise MapFormatError(f"OctoMap resolution {res:g} is not a positive number "
                                     f"up to {_MAX_TREE_RESOLUTION:.3g} m (the library's "
                                     f"float32 positions would not be finite)",
                                     path=str(path))
            return
        if parts[:1] == [b"data"]:
            return


def _check_body(path: Path, data: bytes) -> None:
    """Walk the serialised tree after the header and refuse a file whose node stream ends
    early or disagrees with the header's node count.

    The library reads past the end of a cut file without complaint (a ``.ot`` cut in half
    comes back as a larger, garbage tree), so the structure is checked here first.  ``.ot``
    stores every node depth first as a 4-byte value and a byte whose bit ``i`` says child
    ``i`` exists; ``.bt`` stores every inner node as two bytes of 2-bit child codes (0
    none, 1 occupied leaf, 2 free leaf, 3 inner node, whose record follows depth first).
    """
    pos = data.find(b"\n") + 1
    size = None
    while True:
        nl = data.find(b"\n", pos)
        if nl < 0:
            raise MapFormatError("OctoMap header has no 'data' line", path=str(path))
        parts = data[pos:nl].split()
        pos = nl + 1
        if parts[:1] == [b"data"]:
            break
        if parts[:1] == [b"size"]:
            try:
                size = int(parts[1])
            except (IndexError, ValueError):
                raise MapFormatError("malformed OctoMap 'size' line", path=str(path)) from None
    body = memoryview(data)[pos:]
    if size == 0:
        return
    binary = path.suffix.lower() == ".bt"
    record = 2 if binary else 5
    nodes = 1 if binary else 0  # .bt: the root has a record but is not among its children
    pending = [1]  # records still to read at each depth
    at = 0
    while pending:
        if pending[-1] == 0:
            pending.pop()
            continue
        pending[-1] -= 1
        if at + record > len(body):
            raise MapFormatError(f"malformed OctoMap file: the data ends early (the node "
                                 f"records need more than the {len(body)} bytes after the "
                                 f"header; a truncated file?)", path=str(path))
        if binary:  # records follow for the inner children only
            codes = [(b >> (2 * i)) & 3 for b in body[at:at + 2] for i in range(4)]
            nodes += sum(c != 0 for c in codes)
            records = codes.count(3)
        else:  # every child has a record
            nodes += 1
            records = int(body[at + 4]).bit_count()
        at += record
        if records:
            if len(pending) > _TREE_DEPTH:
                raise MapFormatError(f"malformed OctoMap file: the tree is deeper than "
                                     f"{_TREE_DEPTH} levels", path=str(path))
            pending.append(records)
    if size is not None and nodes != size:
        raise MapFormatError(f"malformed OctoMap file: the header announces {size} nodes, the "
                             f"data holds {nodes}", path=str(path))


def _read_tree(path: Path):
    if not path.is_file():
        raise MapFormatError("no such file", path=str(path))
    po = _binding()
    data = path.read_bytes()
    _check_header(path, data[:4096])
    _check_tree_resolution(path, data[:4096])
    _check_body(path, data)
    with _captured_stderr() as err:
        if path.suffix.lower() == ".bt":
            tree = po.OcTree(0.1)
            ok = tree.readBinary(str(path))
        else:
            tree = po.OcTree(0.1).read(str(path))
            ok = tree is not None
    if not ok:
        why = _first_error(err["text"]) or "the OctoMap library could not read it"
        raise MapFormatError(f"malformed OctoMap file: {why}", path=str(path))
    return tree


def _leaves(tree):
    """(centres (n,3), sizes (n,), occupied (n,) bool) of every leaf of the tree."""
    centres, sizes, occupied = [], [], []
    for it in tree.begin_leafs():
        centres.append(it.getCoordinate())
        sizes.append(it.getSize())
        occupied.append(bool(tree.isNodeOccupied(it)))
    return (np.asarray(centres, dtype=float).reshape(-1, 3), np.asarray(sizes, dtype=float),
            np.asarray(occupied, dtype=bool))


def read_octomap(path, *, resolution: float | None = None,
                 unknown: str = "free") -> VoxelGrid:
    """Read an OctoMap ``.bt`` or ``.ot`` file and voxelise its leaves.

    Parameters
    ----------
    path : path-like
        The octree file.
    resolution : float, optional
        Cell size in metres (default: the tree's resolution).
    unknown : {"free", "occupied"}, default "free"
        What space no leaf covers counts as.

    Raises
    ------
    MapFormatError
        If the file is missing, not an OcTree file or malformed, holds no leaf, or the grid
        would be larger than :data:`antpath.io.pointcloud.MAX_CELLS`.
    """
    path = Path(path)
    _check_unknown(unknown, path)  # before the file is read
    return _voxelise_tree(_read_tree(path), path, resolution, unknown)


def load_octomap_scene(path) -> DeferredScene:
    """Read an OctoMap now and voxelise it on first use, by default at the tree's
    resolution with unknown space free (see :class:`antpath.io.scene.DeferredScene`)."""
    path = Path(path)
    tree = _read_tree(path)

    def voxeliser(resolution: float | None = None, unknown: str = "free") -> VoxelGrid:
        return _voxelise_tree(tree, path, resolution, unknown)
    return DeferredScene(voxeliser=voxeliser, options=("resolution", "unknown"))


def _check_unknown(unknown, path: Path) -> None:
    if unknown not in UNKNOWN_MODES:
        raise MapFormatError(f"unknown space must be one of {', '.join(UNKNOWN_MODES)}, got "
                             f"{unknown!r}", path=str(path))


def _voxelise_tree(tree, path: Path, resolution, unknown: str) -> VoxelGrid:
    _check_unknown(unknown, path)
    res = float(tree.getResolution()) if resolution is None else \
        check_resolution(resolution, path)
    with _captured_stderr():  # the library prints per leaf on trouble: keep it off the terminal
        centres, sizes, occupied = _leaves(tree)
    if not (np.all(np.isfinite(centres)) and np.all(np.isfinite(sizes))):
        raise MapFormatError("the octree has leaves at non-finite positions", path=str(path))
    if len(sizes) == 0:
        raise MapFormatError("the octree has no leaves (an empty map)", path=str(path))
    half = sizes[:, None] / 2
    lo_m, hi_m = centres - half, centres + half
    # the leaves' centres are float32 in the library (off by up to 2^-24 of their magnitude,
    # half a millimetre at 3 km): snap cell bounds with a tolerance of 1e-4 cell plus that
    tol = np.minimum(1e-4 + 2.0**-21 * (np.abs(centres) + half) / res, 0.25)
    lo = np.floor(lo_m / res + tol).astype(np.int64)
    hi = np.ceil(hi_m / res - tol).astype(np.int64)  # exclusive
    hi = np.maximum(hi, lo + 1)
    k0 = lo.min(axis=0)
    shape = hi.max(axis=0) - k0
    check_size(shape, res, path)
    occ = np.zeros(tuple(int(s) for s in shape), dtype=bool)
    lo, hi = lo - k0, hi - k0
    _mark(occ, lo[occupied], hi[occupied])
    if unknown == "occupied":
        known = np.zeros_like(occ)
        _mark(known, lo, hi)
        occ |= ~known
    # rounding keeps k0·res on the decimal lattice (-3 · 0.1 -> -0.3, not -0.30000000000000004)
    return VoxelGrid(occ, cell_size=res, origin=np.round(k0 * res, 12), name=path.stem)


def _mark(out: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> None:
    """Set ``out`` over every box ``lo[i]:hi[i]`` (exclusive); the many one-cell boxes (leaves
    no larger than a cell) by one fancy index, only the larger ones one at a time."""
    one = np.all(hi - lo == 1, axis=1)
    c = lo[one]
    out[c[:, 0], c[:, 1], c[:, 2]] = True
    for a, b in zip(lo[~one].tolist(), hi[~one].tolist(), strict=True):
        out[a[0]:b[0], a[1]:b[1], a[2]:b[2]] = True


def write_octomap(grid: VoxelGrid, path) -> Path:
    """Write ``grid`` as an OcTree (``.bt`` or ``.ot`` by suffix) of its cell size."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in _HEADERS:
        raise MapFormatError(f"not an OctoMap suffix: {path.suffix!r}", path=str(path))
    cs = grid.cell_size
    k = grid.origin / cs
    if not np.allclose(k, np.round(k), rtol=0, atol=1e-6):
        raise MapFormatError(f"cannot write an octree: origin {grid.origin.tolist()} is not a "
                             f"whole number of {cs:g} m cells from the world origin",
                             path=str(path))
    lo = np.round(k).astype(np.int64)
    hi = lo + np.asarray(grid.shape) - 1
    if np.any(lo < -_KEY_HALF) or np.any(hi > _KEY_HALF - 1):
        span = _KEY_HALF * cs
        raise MapFormatError(f"cannot write an octree: the grid spans cells {lo.tolist()} to "
                             f"{hi.tolist()} from the world origin, outside the OctoMap key "
                             f"range of {-_KEY_HALF}..{_KEY_HALF - 1} cells (about ±{span:g} m "
                             f"at {cs:g} m cells); move the origin nearer the world origin",
                             path=str(path))
    po = _binding()
    tree = po.OcTree(cs)
    centres = grid.cell_to_world(np.argwhere(np.ones(grid.shape, dtype=bool))).reshape(-1, 3)
    flags = grid.occupancy.reshape(-1)  # argwhere order is C order, like reshape
    for c, f in zip(centres, flags, strict=True):
        tree.updateNode(c, bool(f), lazy_eval=True)
    tree.updateInnerOccupancy()

    def _w(tmp):
        ok = tree.writeBinary(tmp) if suffix == ".bt" else tree.write(tmp)
        if not ok:
            raise OSError(f"the OctoMap library could not write {path}")
    return atomic_write(path, _w)
