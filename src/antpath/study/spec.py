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
from ..io.text import read_text_limited
from ..planners import EXACT_PLANNERS, make_planner, planner_names
from ..problem import CORNER_RULES
from .flights import FlightSetting, flight_grid_size, flight_settings

__all__ = ["MAX_SPEC_BYTES", "MAX_TASKS", "MapEntry", "PlannerSetting", "Query", "Rules",
           "StudySpec", "load_spec", "setting_json"]

_STUDY_KEYS = {"seeds", "corner", "climb_weight", "climb"}
_MAP_KEYS = {"path", "name", "scenarios", "lines", "named", "pairs", "random_pairs",
             "random_seed"}
_PLANNER_KEYS = {"name", "params"}
#: attempts per wanted pair before random_pairs gives up on a map with little free space
_RANDOM_TRIES = 1000
#: the most tasks a study may hold unless told otherwise (``antpath study --max-tasks N``);
#: checked before any task, setting or seed list is built
MAX_TASKS = 10**6
#: the largest spec file read
MAX_SPEC_BYTES = 16 << 20
#: seeds are stored as int64
_MAX_SEED = 2**63 - 1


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
    #: the ``[[flights]]`` settings (:mod:`.flights`): ``fly`` tasks
    flights: list[FlightSetting] = field(default_factory=list)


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


def load_spec(path, *, max_tasks: int = MAX_TASKS) -> StudySpec:
    """Read and check a study spec (see :mod:`antpath.study.spec` and ``docs/study.md``).

    Loads every map and scenario file it names, expands parameter grids (a list value is an
    axis: one setting per combination) and draws ``random_pairs``.  A study of more than
    ``max_tasks`` tasks (seeds x scenarios x settings) is refused before its seeds, settings
    or pairs are built.

    Raises
    ------
    MapFormatError
        The spec or a file it names is missing or malformed.
    InvalidParameterError
        A key or value is wrong; the message names the spec file and the key.
    """
    path = Path(path)
    if not path.exists():
        raise MapFormatError("no such file", path=str(path))
    if path.is_dir():
        raise MapFormatError("is a folder, not a file", path=str(path))
    text = read_text_limited(path, limit=MAX_SPEC_BYTES, what="a study spec")
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise MapFormatError(f"not valid TOML: {exc}", path=str(path)) from None
    except RecursionError:
        raise MapFormatError("not valid TOML: it is nested too deeply",
                             path=str(path)) from None
    w = _Where(path)
    w.unknown_keys("top level", doc, {"study", "maps", "planners", "flights"})
    head = doc.get("study", {})
    if not isinstance(head, dict):
        raise w.bad("study", "must be a table ([study])")
    w.unknown_keys("study", head, _STUDY_KEYS)
    rules = _rules(w, head)
    bound = _TaskBound(w, max_tasks)
    spec = StudySpec(path=path, seeds=_seeds(w, head.get("seeds", 1), bound), rules=rules)
    maps = doc.get("maps")
    if not isinstance(maps, list) or not maps or not all(isinstance(m, dict) for m in maps):
        raise w.bad("maps", "the study needs at least one [[maps]] table")
    planners, flights = _tables(w, doc, "planners"), _tables(w, doc, "flights")
    if not planners and not flights:
        raise w.bad("planners", "the study needs at least one [[planners]] or [[flights]] "
                                "table")
    bound.per_query = len(spec.seeds) * (sum(_grid_size(p) for p in planners)
                                         + sum(flight_grid_size(f) for f in flights))
    bound.check(bound.per_query, "seeds x settings")
    for i, m in enumerate(maps):
        spec.maps.append(_map_entry(w, f"maps[{i}]", m, rules, bound))
    names = [m.name for m in spec.maps]
    for i, n in enumerate(names):
        if names.index(n) != i:
            raise w.bad(f"maps[{i}]", f"the map name {n!r} is used twice; give one a "
                                      f"`name`")
    bound.check(bound.per_query * sum(len(m.queries) for m in spec.maps),
                "seeds x settings x scenarios")
    seen: dict[str, int] = {}
    for i, p in enumerate(planners):
        for s in _settings(w, i, p):
            key = s.planner + s.params
            if key in seen:
                raise w.bad(f"planners[{i}]", f"setting {s.label!r} is already in "
                                              f"planners[{seen[key]}]")
            seen[key] = i
            spec.settings.append(s)
    for i, f in enumerate(flights):
        for s in flight_settings(w.bad, f"flights[{i}]", f, i, path.parent, spec.maps):
            if any(s.params == o.params for o in spec.flights):
                raise w.bad(f"flights[{i}]", f"setting {s.label!r} is listed twice")
            spec.flights.append(s)
    return spec


def _tables(w: _Where, doc: dict, name: str) -> list[dict]:
    """The ``[[name]]`` tables of a spec (none when absent)."""
    tables = doc.get(name, [])
    if not isinstance(tables, list) or not all(isinstance(t, dict) for t in tables):
        raise w.bad(name, f"must be [[{name}]] tables")
    return tables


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


class _TaskBound:
    """The study's task bound: a count past it is refused before it is built."""

    def __init__(self, w: _Where, max_tasks: int):
        self.w, self.max_tasks = w, max_tasks
        self.per_query = 1  #: tasks per scenario (seeds x settings), once known

    def check(self, count: int, what: str, key: str = "top level") -> None:
        if count > self.max_tasks:
            raise self.w.bad(key, f"{what} make {count} tasks, more than the bound of "
                                  f"{self.max_tasks} (antpath study --max-tasks N raises it)")


def _grid_size(p: dict) -> int:
    """How many settings a ``[[planners]]`` table's grid holds (its axes' lengths
    multiplied), counted before the settings are built; at least 1."""
    params = p.get("params", {})
    if not isinstance(params, dict):
        return 1
    return max(1, math.prod(len(v) for v in params.values() if isinstance(v, list)))


def _seeds(w: _Where, seeds, bound: _TaskBound) -> list[int]:
    if isinstance(seeds, int) and not isinstance(seeds, bool):
        if seeds < 1:
            raise w.bad("study.seeds", f"must be >= 1 (seeds 0..n-1) or a list, got {seeds}")
        bound.check(seeds, f"{seeds} seeds", "study.seeds")
        return list(range(seeds))
    if isinstance(seeds, list) and seeds and all(
            isinstance(s, int) and not isinstance(s, bool) and 0 <= s <= _MAX_SEED
            for s in seeds):
        if len(set(seeds)) != len(seeds):
            raise w.bad("study.seeds", "a seed is listed twice")
        return list(seeds)
    shown = repr(seeds)
    shown = shown if len(shown) <= 80 else shown[:77] + "..."
    raise w.bad("study.seeds", f"expected a count n (seeds 0..n-1) or a list of whole "
                               f"numbers in 0..2^63-1, got {shown}")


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


def _map_entry(w: _Where, key: str, m: dict, rules: Rules, bound: _TaskBound) -> MapEntry:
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
        queries += _random_pairs(w, key, m, grid, rules, bound)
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


def _random_pairs(w: _Where, key: str, m: dict, grid: VoxelGrid, rules: Rules,
                  bound: _TaskBound) -> list[Query]:
    n = m["random_pairs"]
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise w.bad(f"{key}.random_pairs", f"expected a count >= 1, got {n!r}")
    bound.check(n * bound.per_query, f"{n} random pairs x seeds x settings",
                f"{key}.random_pairs")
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
    if "name" not in p:
        raise w.bad(key, f"needs a `name`, one of {', '.join(planner_names())}")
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
