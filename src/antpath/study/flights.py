"""Flights in a study: the ``[[flights]]`` tables of a spec and the run of a ``fly`` task.

A ``[[flights]]`` table is one flight setting, or a grid of them (a list value is an axis,
as in ``[[planners]]``): ``planner`` (``dstar``, ``astar``, ``paper``, ``guided``),
``sensor_range`` (m), ``fov`` (degrees), ``unknown``, ``prior`` (``"none"``: nothing known
at take-off; ``"true"``: the true map; else a map file, relative to the spec, or a built-in
scene name: the map known at take-off, read and checked by
:func:`antpath.fly.load_prior` as ``antpath fly --known`` reads it), ``replan``, ``events``
(an events file, relative to the spec), ``max_steps``, and for the colonies ``repair`` /
``repair_radius`` and ``params`` (colony parameters by their flat names).  Each setting is
checked by building what the flight would build, so a bad value fails when the spec is
read.  A prior file travels to the workers beside the maps (:mod:`.payload`); the setting
names it by its content's digest (``prior_key``), so a changed file makes new tasks.

:func:`run_flight` flies one task with :func:`antpath.fly.fly` (which checks the flown path
on the true map) and fills the row's flight columns: flown cost, ratio to the optimum,
replans and the planning time per replan (p50 / p95 / max).
"""

from __future__ import annotations

import itertools
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import AntpathError, InvalidParameterError
from ..fly import (
    DEFAULT_REPAIR,
    Event,
    Sensor,
    check_prior,
    fly,
    load_prior,
    read_events,
    repair_rule,
)
from ..fly.colony import COLONY_PLANNERS
from ..fly.flight import FLY_PLANNERS, REPLAN_RULES
from ..fly.known import UNKNOWN_RULES
from ..grid import VoxelGrid
from ..io import scenes
from ..result import gap_to_optimum
from .payload import MapPayload, grid_payload
from .stats import SUCCESS_RTOL, is_optimal

__all__ = ["FLIGHT_KEYS", "PRIORS", "FlightSetting", "flight_settings", "run_flight",
           "EXACT_FLIGHTS"]

FLIGHT_KEYS = {"planner", "sensor_range", "fov", "unknown", "prior", "replan", "events",
               "max_steps", "repair", "repair_radius", "params"}
#: the priors that are no file: nothing known at take-off, or the true map
PRIORS = ("none", "true")
#: flight planners that draw no random numbers: flown once per scenario, seed empty
EXACT_FLIGHTS = ("dstar", "astar")
_DEFAULTS = {"planner": "dstar", "sensor_range": 8.0, "fov": 360.0, "unknown": "free",
             "prior": "none", "replan": "on-block", "max_steps": None}


@dataclass(frozen=True)
class FlightSetting:
    """One flight setting: ``given`` (JSON, sorted keys) is what the spec wrote, ``params``
    (JSON) every option of the flight with its default filled in -- the colony's full
    parameters and the events' cells included -- ``entry`` the ``[[flights]]`` table it
    came from, ``axes`` that table's grid axes and ``prior`` a prior map file's grid as it
    travels to the workers (None for ``"none"`` and ``"true"``)."""

    planner: str
    given: str
    params: str
    entry: int
    axes: tuple[str, ...] = ()
    prior: MapPayload | None = field(default=None, compare=False, repr=False)

    @property
    def label(self) -> str:
        given = {k: v for k, v in json.loads(self.given).items() if k != "planner"}
        return " ".join(["fly", self.planner, *(f"{k}={v}" for k, v in given.items())])


def _canonical(d: dict) -> str:
    return json.dumps(d, sort_keys=True, separators=(",", ":"))


def flight_grid_size(table: dict) -> int:
    """How many settings a ``[[flights]]`` table's grid holds (at least 1)."""
    values = [v for k, v in table.items() if k != "params"]
    params = table.get("params", {})
    values += list(params.values()) if isinstance(params, dict) else []
    return max(1, math.prod(len(v) for v in values if isinstance(v, list)))


def _axes(table: dict) -> list[tuple[str, tuple[str, ...]]]:
    """The grid axes of a table as (name, path): top-level keys and ``params.KEY``."""
    out = [(k, (k,)) for k, v in table.items() if k != "params" and isinstance(v, list)]
    params = table.get("params", {})
    if isinstance(params, dict):
        out += [(f"params.{k}", ("params", k)) for k, v in params.items()
                if isinstance(v, list)]
    return out


def _point(table: dict, axes, combo) -> dict:
    given = {k: (dict(v) if k == "params" else v) for k, v in table.items()}
    for (_, path), value in zip(axes, combo, strict=True):
        if len(path) == 1:
            given[path[0]] = value
        else:
            given["params"][path[1]] = value
    return given


def flight_settings(bad, key: str, table: dict, entry: int, spec_dir: Path,
                    maps) -> list[FlightSetting]:
    """The settings of one ``[[flights]]`` table; ``bad(key, message)`` makes the error,
    ``maps`` (the study's :class:`~.spec.MapEntry` list) check an events file's cells."""
    extra = sorted(set(table) - FLIGHT_KEYS)
    if extra:
        raise bad(key, f"unknown key {extra[0]!r}; known: {', '.join(sorted(FLIGHT_KEYS))}")
    if "params" in table and not isinstance(table["params"], dict):
        raise bad(f"{key}.params", "must be a table, e.g. { iterations = 20 }")
    axes = _axes(table)
    for name, path in axes:
        node = table if len(path) == 1 else table["params"]
        if not node[path[-1]]:
            raise bad(f"{key}.{name}", "an axis needs at least one value")
    out = []
    for combo in itertools.product(*(_value_list(table, p) for _, p in axes)):
        given = _point(table, axes, combo)
        try:
            full, prior = _full_setting(given, spec_dir, maps)
        except (AntpathError, TypeError, ValueError) as exc:
            shown = ", ".join(f"{k} = {v}" for k, v in given.items()) or "defaults"
            raise bad(key, f"{shown}: {exc}") from None
        out.append(FlightSetting(full["planner"], _canonical(given), _canonical(full), entry,
                                 tuple(n for n, _ in axes), prior))
    return out


def _value_list(table: dict, path) -> list:
    return table[path[0]] if len(path) == 1 else table["params"][path[1]]


def _full_setting(given: dict, spec_dir: Path, maps) -> tuple[dict, MapPayload | None]:
    """Every option of the flight ``given`` describes, checked by building it, and its
    prior map file's payload (None without one)."""
    from ..colony.presets import preset

    s = {**_DEFAULTS, **{k: v for k, v in given.items() if k not in ("params", "events")}}
    if s["planner"] not in FLY_PLANNERS:
        raise InvalidParameterError(f"planner must be one of {', '.join(FLY_PLANNERS)}, "
                                    f"got {s['planner']!r}")
    for name, options in (("unknown", UNKNOWN_RULES), ("replan", REPLAN_RULES)):
        if s[name] not in options:
            raise InvalidParameterError(f"{name} must be one of {', '.join(options)}, got "
                                        f"{s[name]!r}")
    sensor = Sensor(s["sensor_range"], s["fov"])
    s["sensor_range"], s["fov"] = float(sensor.range_m), float(sensor.fov_deg)
    colony = s["planner"] in COLONY_PLANNERS
    if not colony and ({"repair", "repair_radius", "params"} & set(given)):
        raise InvalidParameterError(f"{s['planner']} is exact: repair, repair_radius and "
                                    f"params belong to the colony planners")
    if colony:
        rule = repair_rule(s.pop("repair", None) or DEFAULT_REPAIR.name,
                           radius=s.pop("repair_radius", None))
        s.update(rule.to_dict())
        s["params"] = dict(given.get("params", {}))
        s["colony"] = preset(s["planner"], **s["params"]).get_params()
    if s["max_steps"] is not None and (isinstance(s["max_steps"], bool) or not isinstance(
            s["max_steps"], int) or s["max_steps"] < 1):
        raise InvalidParameterError(f"max_steps must be a whole number >= 1, got "
                                    f"{s['max_steps']!r}")
    s["events"] = _events(given.get("events"), spec_dir, maps)
    prior = _prior(s["prior"], spec_dir, maps)
    if prior is not None:
        s["prior_key"] = prior.key
    return s, prior


def _prior(name, spec_dir: Path, maps) -> MapPayload | None:
    """A prior map file (None for :data:`PRIORS`), read by :func:`antpath.fly.load_prior`
    and checked against every map of the study -- its shape and cell size -- and every
    scenario goal, which must be free in it (as :func:`antpath.fly.fly` requires)."""
    if name in PRIORS:
        return None
    if not isinstance(name, str) or not name:
        raise InvalidParameterError(f"prior must be one of {', '.join(PRIORS)} or a map "
                                    f"file, got {name!r}")
    path = Path(name) if Path(name).is_absolute() else spec_dir / name
    source = name if not path.exists() and name in scenes.names() else path
    if source is path and not path.exists():
        raise InvalidParameterError(f"prior must be one of {', '.join(PRIORS)} or a map "
                                    f"file, got {name!r}: no file {path}")
    prior = load_prior(source, maps[0].grid, what=f"map {maps[0].name!r}")
    for m in maps:
        check_prior(prior, m.grid, label=str(source), what=f"map {m.name!r}")
        for q in m.queries:
            if prior.occupancy[q.goal]:
                raise InvalidParameterError(
                    f"{source}: the goal {','.join(map(str, q.goal))} of scenario "
                    f"{q.label!r} of map {m.name!r} is inside an obstacle of the prior")
    return grid_payload(prior)


def _events(name, spec_dir: Path, maps) -> list:
    """The events file's changes as ``[step, x, y, z, state]``, checked against every map
    and scenario goal of the study."""
    if name is None:
        return []
    path = Path(name) if Path(name).is_absolute() else spec_dir / name
    events = []
    for m in maps:
        for q in m.queries:
            events = read_events(path, m.grid.shape, goal=q.goal)
    return [[e.step, *e.cell, "occupied" if e.occupied else "free"] for e in events]


# ------------------------------------------------------------------ the worker side
def run_flight(task, grid: VoxelGrid, row: dict, *, prior: VoxelGrid | None = None) -> None:
    """Fly ``task`` (a ``fly`` task of :mod:`.tasks`) on the true map ``grid`` knowing
    ``prior`` at take-off (its prior map file's grid; the setting's ``"true"`` and
    ``"none"`` need none) and fill ``row``; raises what the flight raises (the caller makes
    it an ``error`` row)."""
    s = json.loads(task.params)
    if s["prior"] == "true":
        prior = grid
    elif s["prior"] == "none":
        prior = None
    elif prior is None:
        raise InvalidParameterError(f"the prior map {s['prior']!r} did not reach the worker")
    repair = None
    if s["planner"] in COLONY_PLANNERS:
        repair = repair_rule(s["repair"], radius=s.get("repair_radius"))
    events = [Event(int(e[0]), (int(e[1]), int(e[2]), int(e[3])), e[4] == "occupied")
              for e in s["events"]]
    t0 = time.perf_counter()
    flight = fly(grid, task.start, task.goal, prior=prior,
                 sensor=Sensor(s["sensor_range"], s["fov"]), unknown=s["unknown"],
                 planner=s["planner"], replan=s["replan"], events=events,
                 cost=task.rules.cost(), corner=task.rules.corner,
                 seed=task.seed if task.seed is not None else 0, colony=s.get("params"),
                 repair=repair, max_steps=s["max_steps"])
    elapsed = time.perf_counter() - t0
    times = flight.to_dict()["replan_s"]
    row.update(status=flight.status, elapsed_s=elapsed, cost=float(flight.cost),
               length=float(flight.length), climb=float(flight.climb),
               cells=len(flight.path), optimum=flight.optimum, valid=True,
               replans=len(flight.replans), planning_s=float(flight.planning_s),
               replan_p50_s=times["p50"], replan_p95_s=times["p95"],
               replan_max_s=times["max"], steps=max(len(flight.path) - 1, 0),
               ratio=flight.ratio)
    if flight.status != "solved" or flight.optimum is None:
        return
    gap = gap_to_optimum(flight.cost, flight.optimum)
    frees = any(e[4] == "free" for e in s["events"])
    if gap < -SUCCESS_RTOL and not frees:
        row.update(gap=gap, status="error",
                   error=f"flown cost W = {flight.cost!r} is below the omniscient optimum "
                         f"W* = {flight.optimum!r} (a planner or kernel bug)")
        return
    row.update(gap=max(gap, 0.0) if -SUCCESS_RTOL <= gap < 0 else gap,
               success=is_optimal(flight.cost, flight.optimum))
