"""A study's spec: the TOML file that names its maps, scenarios, planners, settings and seeds.

:func:`load_spec` reads and checks the whole file before anything runs; every mistake is
one line naming the spec file and the key (``study.toml: maps[1].lines[3]: ...``).  Paths
are relative to the spec file; a built-in scene name (``lab``) is a valid map ``path``.

Examples
--------
>>> import tempfile, pathlib
>>> spec_file = pathlib.Path(tempfile.mkdtemp()) / "s.toml"
>>> _ = spec_file.write_text('''
... [study]
... seeds = 2
... [[maps]]
... path = "lab"
... named = ["case1"]
... [[planners]]
... name = "paper"
... params = { ants = [5, 10], iterations = 3 }
... ''')
>>> spec = load_spec(spec_file)
>>> spec.seeds, [m.name for m in spec.maps], [s.label for s in spec.settings]
([0, 1], ['lab'], ['paper ants=5 iterations=3', 'paper ants=10 iterations=3'])
"""

from __future__ import annotations

import itertools
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..cost import CLIMB_MODES, CostModel
from ..errors import AntpathError, InvalidParameterError, MapFormatError
from ..grid import VoxelGrid
from ..io import scenes
from ..io.maps import load_scene
from ..io.movingai import load_scenarios
from ..planners import EXACT_PLANNERS, make_planner, planner_names
from ..problem import CORNER_RULES

__all__ = ["MapEntry", "PlannerSetting", "Query", "Rules", "StudySpec", "load_spec",
           "setting_json"]

_STUDY_KEYS = {"seeds", "corner", "climb_weight", "climb"}
_MAP_KEYS = {"path", "name", "scenarios", "lines", "named", "pairs", "random_pairs",
             "random_seed"}
_PLANNER_KEYS = {"name", "params"}
#: attempts per wanted pair before random_pairs gives up on a map with little free space
_RANDOM_TRIES = 1000


@dataclass(frozen=True)
class Rules:
    """The rules of every problem of a study: corner rule and cost W = L + k·h (eq. 10)."""

    corner: str = "strict"
    climb_weight: float = 0.0
    climb: str = "ascent"

    def cost(self) -> CostModel:
        return CostModel(climb_weight=self.climb_weight, climb=self.climb)


@dataclass(frozen=True)
class Query:
    """One scenario of a map: a label (``"500"``, ``"case1"``, ``"pair0"``, ``"random3"``),
    0-based start and goal, and the optimum a scenario file lists (``None`` without one)."""

    label: str
    start: tuple[int, int, int]
    goal: tuple[int, int, int]
    listed_optimum: float | None = None


@dataclass
class MapEntry:
    """A map of the study, loaded, with its scenarios."""

    name: str
    source: str
    grid: VoxelGrid
    queries: list[Query]


@dataclass(frozen=True)
class PlannerSetting:
    """One planner with one parameter setting (a point of its grid).

    ``given`` holds the parameters the spec set (JSON text, sorted keys), ``params`` every
    parameter of the built planner (its ``get_params()``, JSON text), ``entry`` the index of
    the ``[[planners]]`` table it came from and ``axes`` that table's grid axes.
    """

    planner: str
    given: str
    params: str
    entry: int
    axes: tuple[str, ...] = ()

    @property
    def label(self) -> str:
        given = json.loads(self.given)
        return " ".join([self.planner, *(f"{k}={_short(v)}" for k, v in given.items())])


@dataclass
class StudySpec:
    """A checked study: its file, seeds, rules, maps (loaded) and planner settings."""

    path: Path
    seeds: list[int]
    rules: Rules
    maps: list[MapEntry] = field(default_factory=list)
    settings: list[PlannerSetting] = field(default_factory=list)


def setting_json(params: dict) -> str:
    """Canonical JSON text of a parameter dict (sorted keys), as the table stores it."""
    return json.dumps(params, sort_keys=True, separators=(",", ":"))


def _short(v) -> str:
    return json.dumps(v) if isinstance(v, str | bool) or v is None else f"{v:g}" \
        if isinstance(v, float) else str(v)


class _Where:
    """Builds the one-line errors of one spec file."""

    def __init__(self, path: Path):
        self.path = path

    def bad(self, key: str, message: str) -> InvalidParameterError:
        return InvalidParameterError(f"{self.path}: {key}: {message}")

    def unknown_keys(self, key: str, table: dict, known: set[str]) -> None:
        extra = sorted(set(table) - known)
        if extra:
            raise self.bad(key, f"unknown key {extra[0]!r}; known: {', '.join(sorted(known))}")


def load_spec(path) -> StudySpec:
    """Read and check a study spec (see :mod:`antpath.study.spec` and ``docs/study.md``).

    Loads every map and scenario file it names, expands parameter grids (a list value is an
    axis: one setting per combination) and draws ``random_pairs``.

    Raises
    ------
    MapFormatError
        The spec or a file it names is missing or malformed.
    InvalidParameterError
        A key or value is wrong; the message names the spec file and the key.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise MapFormatError("no such file", path=str(path)) from None
    except IsADirectoryError:
        raise MapFormatError("is a folder, not a file", path=str(path)) from None
    except (UnicodeDecodeError, OSError) as exc:
        raise MapFormatError(f"cannot read: {exc}", path=str(path)) from None
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise MapFormatError(f"not valid TOML: {exc}", path=str(path)) from None
    w = _Where(path)
    w.unknown_keys("top level", doc, {"study", "maps", "planners"})
    head = doc.get("study", {})
    if not isinstance(head, dict):
        raise w.bad("study", "must be a table ([study])")
    w.unknown_keys("study", head, _STUDY_KEYS)
    rules = _rules(w, head)
    spec = StudySpec(path=path, seeds=_seeds(w, head.get("seeds", 1)), rules=rules)
    maps = doc.get("maps")
    if not isinstance(maps, list) or not maps or not all(isinstance(m, dict) for m in maps):
        raise w.bad("maps", "the study needs at least one [[maps]] table")
    for i, m in enumerate(maps):
        spec.maps.append(_map_entry(w, f"maps[{i}]", m, rules))
    names = [m.name for m in spec.maps]
    for i, n in enumerate(names):
        if names.index(n) != i:
            raise w.bad(f"maps[{i}]", f"the map name {n!r} is used twice; give one a "
                                      f"`name`")
    planners = doc.get("planners")
    if not isinstance(planners, list) or not planners \
            or not all(isinstance(p, dict) for p in planners):
        raise w.bad("planners", "the study needs at least one [[planners]] table")
    seen: dict[str, int] = {}
    for i, p in enumerate(planners):
        for s in _settings(w, i, p):
            key = s.planner + s.params
            if key in seen:
                raise w.bad(f"planners[{i}]", f"setting {s.label!r} is already in "
                                              f"planners[{seen[key]}]")
            seen[key] = i
            spec.settings.append(s)
    return spec


def _rules(w: _Where, head: dict) -> Rules:
    corner = head.get("corner", "strict")
    if corner not in CORNER_RULES:
        raise w.bad("study.corner", f"must be one of {', '.join(CORNER_RULES)}, got {corner!r}")
    k = head.get("climb_weight", 0.0)
    if isinstance(k, bool) or not isinstance(k, int | float) or not math.isfinite(k) or k < 0:
        raise w.bad("study.climb_weight", f"must be a number >= 0, got {k!r}")
    climb = head.get("climb", "ascent")
    if climb not in CLIMB_MODES:
        raise w.bad("study.climb", f"must be one of {', '.join(CLIMB_MODES)}, got {climb!r}")
    return Rules(corner, float(k), climb)


def _seeds(w: _Where, seeds) -> list[int]:
    if isinstance(seeds, int) and not isinstance(seeds, bool):
        if seeds < 1:
            raise w.bad("study.seeds", f"must be >= 1 (seeds 0..n-1) or a list, got {seeds}")
        return list(range(seeds))
    if isinstance(seeds, list) and seeds and all(
            isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in seeds):
        if len(set(seeds)) != len(seeds):
            raise w.bad("study.seeds", "a seed is listed twice")
        return list(seeds)
    raise w.bad("study.seeds", f"expected a count n (seeds 0..n-1) or a list of whole "
                               f"numbers >= 0, got {seeds!r}")


def _resolve(w: _Where, key: str, value) -> Path:
    if not isinstance(value, str) or not value:
        raise w.bad(key, f"expected a file name, got {value!r}")
    p = Path(value)
    return p if p.is_absolute() else w.path.parent / p


def _cell(w: _Where, key: str, value, grid: VoxelGrid) -> tuple[int, int, int]:
    if not (isinstance(value, list) and len(value) == 3 and all(
            isinstance(v, int) and not isinstance(v, bool) for v in value)):
        raise w.bad(key, f"expected [x, y, z], three whole numbers, got {value!r}")
    c = tuple(value)
    if not grid.contains(c):
        raise w.bad(key, f"cell {list(c)} is outside the "
                         f"{'x'.join(map(str, grid.shape))} grid")
    if grid.occupancy[c]:
        raise w.bad(key, f"cell {list(c)} is inside an obstacle")
    return c  # type: ignore[return-value]


def _map_entry(w: _Where, key: str, m: dict, rules: Rules) -> MapEntry:
    w.unknown_keys(key, m, _MAP_KEYS)
    if "path" not in m:
        raise w.bad(key, "needs a `path` (a map file or a built-in scene name)")
    raw = m["path"]
    file = _resolve(w, f"{key}.path", raw)
    if not file.exists() and raw in scenes.names():
        source, default_name = raw, raw
    else:
        source, default_name = str(file), Path(raw).stem
    try:
        scene = load_scene(source)
        grid = scene.grid
    except AntpathError as exc:
        raise w.bad(f"{key}.path", str(exc)) from None
    name = m.get("name", default_name)
    if not isinstance(name, str) or not name:
        raise w.bad(f"{key}.name", f"expected a non-empty text, got {name!r}")
    queries: list[Query] = []
    if "lines" in m and "scenarios" not in m:
        raise w.bad(f"{key}.lines", "needs a `scenarios` file to pick its lines from")
    if "scenarios" in m:
        queries += _lines(w, key, m, grid)
    if "named" in m:
        named = m["named"]
        if not isinstance(named, list) or not named or not all(isinstance(n, str)
                                                                 for n in named):
            raise w.bad(f"{key}.named", f"expected a list of pair names, got {named!r}")
        for j, n in enumerate(named):
            if n not in scene.pairs:
                raise w.bad(f"{key}.named[{j}]", f"no pair {n!r} in {raw!r} (pairs: "
                                                 f"{', '.join(scene.pairs) or 'none'})")
            s, g = scene.pairs[n]
            queries.append(Query(n, tuple(s), tuple(g)))
    if "pairs" in m:
        pairs = m["pairs"]
        if not isinstance(pairs, list) or not pairs:
            raise w.bad(f"{key}.pairs", "expected a list of [[x,y,z], [x,y,z]] pairs")
        for j, pair in enumerate(pairs):
            if not isinstance(pair, list) or len(pair) != 2:
                raise w.bad(f"{key}.pairs[{j}]", f"expected [[x,y,z], [x,y,z]], got {pair!r}")
            queries.append(Query(f"pair{j}", _cell(w, f"{key}.pairs[{j}][0]", pair[0], grid),
                                 _cell(w, f"{key}.pairs[{j}][1]", pair[1], grid)))
    if "random_pairs" in m:
        queries += _random_pairs(w, key, m, grid, rules)
    elif "random_seed" in m:
        raise w.bad(f"{key}.random_seed", "applies to random_pairs only")
    if not queries:
        raise w.bad(key, "no scenarios: give `scenarios` (with `lines`), `named`, `pairs` "
                         "or `random_pairs`")
    labels = [q.label for q in queries]
    for j, lab in enumerate(labels):
        if labels.index(lab) != j:
            raise w.bad(key, f"scenario {lab!r} is listed twice")
    return MapEntry(name, source, grid, queries)


def _lines(w: _Where, key: str, m: dict, grid: VoxelGrid) -> list[Query]:
    file = _resolve(w, f"{key}.scenarios", m["scenarios"])
    try:
        scens = load_scenarios(file)
    except AntpathError as exc:
        raise w.bad(f"{key}.scenarios", str(exc)) from None
    lines = m.get("lines")
    if lines is None:
        lines = list(range(len(scens)))
    elif not isinstance(lines, list) or not lines or not all(
            isinstance(i, int) and not isinstance(i, bool) for i in lines):
        raise w.bad(f"{key}.lines", f"expected a list of 0-based scenario numbers, got "
                                    f"{lines!r}")
    out = []
    for j, i in enumerate(lines):
        if not 0 <= i < len(scens):
            raise w.bad(f"{key}.lines[{j}]", f"no scenario {i} in {m['scenarios']} (it has "
                                             f"{len(scens)}: 0..{len(scens) - 1})")
        s = scens[i]
        for end in (s.start, s.goal):
            if not grid.contains(end) or grid.occupancy[tuple(end)]:
                raise w.bad(f"{key}.lines[{j}]", f"scenario {i}: cell {list(end)} is outside "
                                                 f"the grid or inside an obstacle")
        out.append(Query(str(i), tuple(s.start), tuple(s.goal), float(s.optimal)))
    return out


def _components(grid: VoxelGrid, corner: str) -> np.ndarray:
    """Connected components of free space under the corner rule.

    Under the strict rule a diagonal move needs every cell of its box free, so it can
    always be replaced by face moves: the components are those of the 6-neighbourhood.
    Under the loose rule any free neighbour is reachable: the 26-neighbourhood.
    """
    from scipy import ndimage

    structure = ndimage.generate_binary_structure(3, 1 if corner == "strict" else 3)
    labels, _ = ndimage.label(~grid.occupancy, structure=structure, output=np.int32)
    return labels


def _random_pairs(w: _Where, key: str, m: dict, grid: VoxelGrid, rules: Rules) -> list[Query]:
    n = m["random_pairs"]
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise w.bad(f"{key}.random_pairs", f"expected a count >= 1, got {n!r}")
    seed = m.get("random_seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise w.bad(f"{key}.random_seed", f"expected a whole number >= 0, got {seed!r}")
    labels = _components(grid, rules.corner)
    rng = np.random.default_rng(seed)
    shape = grid.shape
    out: list[Query] = []
    for _ in range(n * _RANDOM_TRIES):
        a = tuple(int(v) for v in rng.integers(0, shape))
        b = tuple(int(v) for v in rng.integers(0, shape))
        if a != b and labels[a] and labels[a] == labels[b]:
            out.append(Query(f"random{len(out)}", a, b))  # type: ignore[arg-type]
            if len(out) == n:
                return out
    raise w.bad(f"{key}.random_pairs", f"found only {len(out)} of {n} reachable pairs in "
                                       f"{n * _RANDOM_TRIES} draws (the map has little "
                                       f"connected free space)")


def _settings(w: _Where, i: int, p: dict) -> list[PlannerSetting]:
    key = f"planners[{i}]"
    w.unknown_keys(key, p, _PLANNER_KEYS)
    name = p.get("name")
    if name not in planner_names():
        raise w.bad(f"{key}.name", f"unknown planner {name!r}; known: "
                                   f"{', '.join(planner_names())}")
    params = p.get("params", {})
    if not isinstance(params, dict):
        raise w.bad(f"{key}.params", "must be a table, e.g. { ants = [15, 31], beta = 5 }")
    if params and name in EXACT_PLANNERS:
        raise w.bad(f"{key}.params", f"{name} is exact and takes no parameters")
    axes = tuple(k for k, v in params.items() if isinstance(v, list))
    for a in axes:
        if not params[a]:
            raise w.bad(f"{key}.params.{a}", "an axis needs at least one value")
    out = []
    for combo in itertools.product(*(params[a] for a in axes)):
        given = {**params, **dict(zip(axes, combo, strict=True))}
        try:
            planner = make_planner(name, **given)
        except (AntpathError, TypeError) as exc:
            raise w.bad(f"{key}.params", f"{_short_setting(given)}: {exc}") from None
        out.append(PlannerSetting(name, setting_json(given),
                                  setting_json(planner.get_params()), i, axes))
    return out


def _short_setting(given: dict) -> str:
    return ", ".join(f"{k} = {_short(v)}" for k, v in given.items()) or "no parameters"
