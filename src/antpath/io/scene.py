"""Human-writable TOML scenes.

A scene file looks like this (every key but ``grid.size`` is optional)::

    name = "lab"
    description = "..."

    [grid]
    size = [10, 10, 5]        # cells along x, y, z
    cell_size = 1.0           # metres
    origin = [0.0, 0.0, 0.0]  # metres, low corner of cell 0,0,0

    occupied_cells = [55, 56]  # paper numbers (1-based, eq. 1-2); before any [[table]]

    [[box]]                   # an obstacle in cells: inclusive 0-based corners
    name = "bench"
    from = [1, 4, 0]
    to = [9, 5, 1]

    [[box]]                   # an obstacle in metres: every cell it overlaps
    from_m = [2.0, 2.0, 0.0]
    to_m = [3.5, 2.5, 1.2]

    [[pair]]                  # named start/goal pairs; cells or paper numbers
    name = "case1"
    start_cell = 18
    goal_cell = 163
"""

from __future__ import annotations

import json
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import AntpathError, MapFormatError
from ..grid import VoxelGrid, check_grid_shape, check_placement
from .atomic import write_text_atomic

__all__ = ["DeferredScene", "Scene", "read_scene", "parse_scene", "write_scene"]


@dataclass
class Scene:
    """A grid plus its description and named start/goal pairs (0-based cells)."""

    grid: VoxelGrid
    description: str = ""
    pairs: dict[str, tuple[tuple[int, int, int], tuple[int, int, int]]] = \
        field(default_factory=dict)


class DeferredScene(Scene):
    """A :class:`Scene` of a map that is read but not yet voxelised.

    :func:`antpath.io.load_scene` returns one for point clouds and OctoMaps: the file is
    parsed at once (so a missing or malformed file fails there), but the grid is built only
    when it is first needed, at the default settings, or earlier and once with chosen ones
    through :meth:`voxelise` (``plan --resolution``: a cloud too large for the default
    0.1 m can still be planned at 10 m cells, and it is read only once).

    ``options`` names the keyword settings :meth:`voxelise` accepts (``resolution`` for a
    point cloud, ``resolution`` and ``unknown`` for an OctoMap).
    """

    def __init__(self, grid=None, description: str = "", pairs=None, *, voxeliser=None,
                 options: tuple[str, ...] = ()):
        if grid is None and voxeliser is None:
            raise TypeError("DeferredScene needs a grid or a voxeliser")
        self._grid = grid
        self._voxeliser = voxeliser
        self.options = tuple(options)
        self.description = description
        self.pairs = {} if pairs is None else pairs

    @property
    def grid(self) -> VoxelGrid:
        if self._grid is None:
            self._grid = self._voxeliser()
            self._voxeliser = None  # the parsed data is no longer needed
        return self._grid

    @grid.setter
    def grid(self, grid: VoxelGrid) -> None:
        self._grid = grid
        self._voxeliser = None

    @property
    def voxelised(self) -> bool:
        """Whether the grid has been built (after which :meth:`voxelise` cannot rebuild)."""
        return self._grid is not None

    def voxelise(self, **options) -> VoxelGrid:
        """Build the grid now with ``options`` (see :attr:`options`); once only."""
        bad = [k for k in options if k not in self.options]
        if bad:
            raise TypeError(f"unknown voxelisation option {bad[0]!r}; this map takes "
                            f"{', '.join(self.options) or 'none'}")
        if self._grid is not None:
            raise RuntimeError("the map is already voxelised")
        self._grid = self._voxeliser(**options)
        self._voxeliser = None
        return self._grid


_TOP_KEYS = ("name", "description", "grid", "box", "occupied_cells", "pair")
_GRID_KEYS = ("size", "cell_size", "origin")
_BOX_KEYS = ("name", "from", "to", "from_m", "to_m")
_PAIR_KEYS = ("name", "start", "goal", "start_cell", "goal_cell")


def _toml_str(value: str) -> str:
    """A TOML basic string; JSON's escapes are valid TOML escapes."""
    text = str(value).encode("utf-8", "replace").decode("utf-8")  # lone surrogates -> ?
    return json.dumps(text, ensure_ascii=False).replace("\x7f", "\\u007f")


def _line_of(text: str, header: str, index: int) -> int | None:
    """1-based line of the ``index``-th ``[[header]]`` table in ``text``."""
    hits = [m.start() for m in re.finditer(rf"^[ \t]*\[\[[ \t]*{header}[ \t]*\]\]", text,
                                           re.M)]
    if index < len(hits):
        return text.count("\n", 0, hits[index]) + 1
    return None


def _line_of_key(text: str, key: str) -> int | None:
    m = re.search(rf"^[ \t]*{re.escape(key)}[ \t]*=", text, re.M)
    return text.count("\n", 0, m.start()) + 1 if m else None


#: largest whole number a scene may hold: every integer up to it is exact as a float
_MAX_EXACT = 2**53


def _shown(value) -> str:
    """A value as a message shows it: short, on one line."""
    if isinstance(value, int) and abs(value) >= 10**30:
        return "an integer of more than 30 digits"
    try:
        text = repr(value)
    except RecursionError:
        return "a value nested too deeply"
    except ValueError:  # an integer past Python's digit limit, inside a list
        return "a list holding a number too long to show"
    text = " ".join(text.split())
    return text if len(text) <= 60 else text[:57] + "..."


def _vec(value, n, what, kind=float):
    if not isinstance(value, list) or len(value) != n:
        raise ValueError(f"{what} must be a list of {n} numbers, got {_shown(value)}")
    out = []
    for v in value:
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise ValueError(f"{what} must be a list of {n} numbers, got {_shown(value)}")
        if isinstance(v, int) and abs(v) > _MAX_EXACT:
            raise ValueError(f"{what} holds a number too large to place ({_shown(v)})")
        if kind is int and (not float(v).is_integer()):
            raise ValueError(f"{what} must hold integers, got {_shown(value)}")
        if not math.isfinite(v):
            raise ValueError(f"{what} must hold finite numbers, got {_shown(value)}")
        out.append(kind(v))
    return out


def _metre_box(lo_m, hi_m, origin, cell):
    """A box's corners in metres as (low, high) in cell units along each axis (may be
    ±inf for corners beyond any float grid; never NaN)."""
    with np.errstate(over="ignore", invalid="ignore"):
        a = (np.asarray(lo_m, dtype=float) - origin) / cell
        z = (np.asarray(hi_m, dtype=float) - origin) / cell
    a, z = np.minimum(a, z), np.maximum(a, z)
    if np.any(z <= a):
        raise ValueError("has zero thickness along some axis, so it overlaps no cell")
    return a, z


def parse_scene(text: str, *, path: str = "<scene>", name: str = "") -> Scene:
    """Parse the text of a TOML scene; errors name ``path`` and the line."""
    data = _load_toml(text, path)
    _check_keys(data, text, path)
    shape, cell, origin = _scene_placement(data, text, path)
    occ = _scene_occupancy(data, text, path, shape, cell, np.asarray(origin))
    grid = VoxelGrid(occ, cell_size=cell, origin=origin,
                     name=str(data.get("name", name)))
    return Scene(grid, str(data.get("description", "")), _scene_pairs(data, text, path, grid))


def _load_toml(text: str, path: str) -> dict:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc)
        m = re.search(r"at line (\d+)", msg)
        raise MapFormatError(f"invalid TOML: {msg}", path=path,
                             line=int(m.group(1)) if m else None) from None
    except RecursionError:
        raise MapFormatError("invalid TOML: values nested too deeply", path=path) from None
    except ValueError:  # an integer past Python's digit limit (4300)
        raise MapFormatError("invalid TOML: an integer has too many digits",
                             path=path) from None


def _check_keys(data: dict, text: str, path: str) -> None:
    """Refuse a key the scene format does not know, at its line."""

    def check(table, allowed, where, line=None):
        if isinstance(table, dict):
            unknown = [k for k in table if k not in allowed]
            if unknown:
                raise MapFormatError(
                    f"{where}: unknown key {unknown[0]!r} (known: {', '.join(allowed)})",
                    path=path, line=line if line is not None else _line_of_key(text, unknown[0]))

    check(data, _TOP_KEYS, "scene")
    check(data.get("grid"), _GRID_KEYS, "[grid]")
    for name_, allowed in (("box", _BOX_KEYS), ("pair", _PAIR_KEYS)):
        tables = data.get(name_, [])
        for i, t in enumerate(tables if isinstance(tables, list) else []):
            check(t, allowed, f"{name_} {i + 1}", _line_of(text, name_, i))


def _scene_placement(data: dict, text: str, path: str):
    """The ``[grid]`` table: (shape, cell size, origin), checked."""
    grid_t = data.get("grid")
    if not isinstance(grid_t, dict) or "size" not in grid_t:
        raise MapFormatError("missing [grid] table with size = [nx, ny, nz]", path=path,
                             line=_line_of_key(text, "size"))
    gl = _line_of_key(text, "size")
    try:
        shape = _vec(grid_t["size"], 3, "grid size", int)
        if min(shape) < 1:
            raise ValueError(f"grid size must be positive, got {shape}")
        raw_cell = grid_t.get("cell_size", 1.0)
        if isinstance(raw_cell, bool) or not isinstance(raw_cell, int | float) \
                or (isinstance(raw_cell, int) and abs(raw_cell) > _MAX_EXACT):
            raise ValueError(f"cell_size must be a positive number, got {_shown(raw_cell)}")
        cell = float(raw_cell)
        if not math.isfinite(cell) or cell <= 0:
            raise ValueError(f"cell_size must be a positive number, got {cell!r}")
        origin = _vec(grid_t.get("origin", [0.0, 0.0, 0.0]), 3, "origin")
        check_placement(shape, cell, origin)
    except (ValueError, TypeError, OverflowError) as exc:
        raise MapFormatError(str(exc), path=path, line=gl) from None
    check_grid_shape(shape, path=path, line=gl)
    return shape, cell, origin


def _scene_occupancy(data: dict, text: str, path: str, shape, cell: float,
                     org: np.ndarray) -> np.ndarray:
    """The occupancy the ``[[box]]`` tables and ``occupied_cells`` fill."""
    occ = np.zeros(shape, dtype=bool)
    boxes = data.get("box", [])
    if not isinstance(boxes, list):
        raise MapFormatError("'box' must be an array of tables [[box]]", path=path,
                             line=_line_of_key(text, "box"))
    for i, b in enumerate(boxes):
        label = f"box {i + 1}" + (f" ({b['name']!r})" if isinstance(b, dict) and "name" in b
                                  else "")
        try:
            lo, hi = _box_cells(b, shape, org, cell)
        except (ValueError, TypeError) as exc:
            raise MapFormatError(f"{label}: {exc}", path=path,
                                 line=_line_of(text, "box", i)) from None
        occ[lo[0]:hi[0] + 1, lo[1]:hi[1] + 1, lo[2]:hi[2] + 1] = True

    numbers = data.get("occupied_cells", [])
    if numbers:
        line = _line_of_key(text, "occupied_cells")
        if not isinstance(numbers, list) or not all(
                isinstance(n, int) and not isinstance(n, bool) for n in numbers):
            raise MapFormatError("occupied_cells must be a list of integer cell numbers",
                                 path=path, line=line)
        try:
            extra = VoxelGrid.from_occupied_numbers(shape, numbers).occupancy
        except AntpathError as exc:
            raise MapFormatError(f"occupied_cells: {exc}", path=path, line=line) from None
        occ |= extra
    return occ


def _box_cells(b, shape, org: np.ndarray, cell: float):
    """The first and last cell (inclusive) a ``[[box]]`` covers; ValueError if it cannot."""
    if not isinstance(b, dict):
        raise ValueError("must be a table")
    has_cells = "from" in b or "to" in b
    if has_cells and ("from_m" in b or "to_m" in b):
        raise ValueError("give corners in cells (from/to) or in metres "
                         "(from_m/to_m), not both")
    if has_cells:
        lo = _vec(b.get("from"), 3, "from", int)
        hi = _vec(b.get("to"), 3, "to", int)
        lo, hi = np.minimum(lo, hi), np.maximum(lo, hi)
        if np.any(lo < 0) or np.any(hi >= np.asarray(shape)):
            raise ValueError(f"cells {lo.tolist()}..{hi.tolist()} reach outside the "
                             f"{'x'.join(map(str, shape))} grid")
        return lo, hi
    if "from_m" in b or "to_m" in b:
        a, z = _metre_box(_vec(b.get("from_m"), 3, "from_m"),
                          _vec(b.get("to_m"), 3, "to_m"), org, cell)
        # every cell the box overlaps with positive volume, clipped to the grid in
        # floating point first: a far corner never reaches an integer cast (which
        # would wrap it onto cells inside the grid)
        size = np.asarray(shape, dtype=float)
        if np.any(z <= 0) or np.any(a >= size):
            raise ValueError("lies entirely outside the grid")
        lo = np.floor(np.clip(a, 0.0, size)).astype(np.int64)
        hi = np.ceil(np.clip(z, 0.0, size)).astype(np.int64) - 1
        return lo, hi
    raise ValueError("needs from/to (cells) or from_m/to_m (metres)")


def _scene_pairs(data: dict, text: str, path: str, grid: VoxelGrid) -> dict:
    """The ``[[pair]]`` tables: name -> (start cell, goal cell)."""
    pairs = {}
    pair_list = data.get("pair", [])
    if not isinstance(pair_list, list):
        raise MapFormatError("'pair' must be an array of tables [[pair]]", path=path,
                             line=_line_of_key(text, "pair"))
    for i, p in enumerate(pair_list):
        line = _line_of(text, "pair", i)
        try:
            if not isinstance(p, dict):
                raise ValueError("must be a table")
            pname = str(p.get("name", f"pair{i + 1}"))
            ends = [_pair_end(p, end, grid) for end in ("start", "goal")]
        except (ValueError, TypeError, AntpathError) as exc:
            raise MapFormatError(f"pair {i + 1}: {exc}", path=path, line=line) from None
        if pname in pairs:
            raise MapFormatError(f"pair {i + 1}: the name {pname!r} is used twice", path=path,
                                 line=line)
        pairs[pname] = (ends[0], ends[1])
    return pairs


def _pair_end(p: dict, end: str, grid: VoxelGrid) -> tuple:
    """A pair's ``start`` or ``goal`` cell, given as ``[x, y, z]`` or as a cell number."""
    if f"{end}_cell" in p:
        num = p[f"{end}_cell"]
        if not isinstance(num, int) or isinstance(num, bool):
            raise ValueError(f"{end}_cell must be an integer cell number")
        return grid.number_to_cell(num)
    if end in p:
        c = tuple(_vec(p[end], 3, end, int))
        if not grid.contains(c):
            raise ValueError(f"{end} {c} is outside the grid")
        return c
    raise ValueError(f"needs {end} = [x, y, z] or {end}_cell = N")


def read_scene(path) -> Scene:
    """Read a TOML scene file."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise MapFormatError("no such file", path=str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise MapFormatError(f"cannot read: {exc}", path=str(path)) from None
    return parse_scene(text, path=str(path), name=path.stem)


def _boxes(occ: np.ndarray):
    """Cover the occupied cells with boxes: x-runs merged along y when identical."""
    nx, ny, nz = occ.shape
    out = []
    for z in range(nz):
        open_runs: dict[tuple[int, int], int] = {}  # (x0, x1) -> y0 of the box being grown
        for y in range(ny + 1):
            row = occ[:, y, z] if y < ny else np.zeros(nx, bool)
            runs = set()
            if row.any():
                padded = np.concatenate([[False], row, [False]])
                edges = np.flatnonzero(np.diff(padded.astype(np.int8)))
                runs = {(int(a), int(b) - 1) for a, b in zip(edges[::2], edges[1::2],
                                                                strict=True)}
            for run in list(open_runs):
                if run not in runs:
                    out.append((run[0], open_runs.pop(run), z, run[1], y - 1, z))
            for run in runs:
                open_runs.setdefault(run, y)
    return out


def write_scene(grid: VoxelGrid, path, *, description: str = "", pairs=None) -> Path:
    """Write ``grid`` as a TOML scene (obstacles as boxes in cells)."""
    lines = [f"name = {_toml_str(grid.name or Path(path).stem)}"]
    if description:
        lines.append(f"description = {_toml_str(description)}")
    lines += ["", "[grid]", "size = [{}, {}, {}]".format(*grid.shape),
              f"cell_size = {grid.cell_size!r}",
              "origin = [{!r}, {!r}, {!r}]".format(*map(float, grid.origin))]
    for b in _boxes(grid.occupancy):
        lines += ["", "[[box]]", f"from = [{b[0]}, {b[1]}, {b[2]}]",
                  f"to = [{b[3]}, {b[4]}, {b[5]}]"]
    for name, (s, g) in (pairs or {}).items():
        lines += ["", "[[pair]]", f"name = {_toml_str(name)}", "start = [{}, {}, {}]".format(*s),
                  "goal = [{}, {}, {}]".format(*g)]
    return write_text_atomic(path, "\n".join(lines) + "\n")
