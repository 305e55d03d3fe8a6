"""The flight: a UAV that senses the true map, moves one cell a step along its plan and
replans when the plan meets what it learns.

:func:`fly` runs it.  At each step ``t`` (0 = take-off): the scripted events of step ``t``
change the true map; the sensor looks; what it saw goes into the known map; if the UAV is at
the goal the flight is ``solved``; otherwise it replans when it has no plan yet, when the
rest of its plan crosses a cell now known blocked (``replan="on-block"``) or at every step
(``"every-step"``); then it makes the plan's next move, checked on the true map first.  A
replan that finds no path ends the flight: ``unreachable`` when the known map proves the goal
cut off (unknown cells counted free), ``stuck`` when only the pessimistic known map does
(``unknown="occupied"``: the goal may lie beyond unexplored space), ``not_found`` when a
colony found no path where one exists.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..cost import CostModel
from ..errors import InvalidParameterError, InvalidProblemError
from ..exact import AStar
from ..grid import VoxelGrid
from ..planners import on_first_compile
from ..planners import warm_up as warm_colony
from ..problem import MOVES, Problem
from ..validate import PathInvalid, validate_path
from .colony import COLONY_PLANNERS, ColonyReplanner, Repair
from .events import Event
from .known import KnownMap, check_prior
from .replan import DStarLite, RepeatedAStar, warm_up
from .sensor import Sensor

__all__ = ["fly", "Flight", "FLY_PLANNERS", "REPLAN_RULES", "STATUSES"]

FLY_PLANNERS = ("dstar", "astar") + COLONY_PLANNERS
REPLAN_RULES = ("on-block", "every-step")
STATUSES = ("solved", "unreachable", "stuck", "not_found", "step_limit")

#: move (dx, dy, dz) -> its index in MOVES, as (dx + 1) * 9 + (dy + 1) * 3 + (dz + 1)
_MOVE_INDEX = np.full(27, -1, np.int64)
_MOVE_INDEX[(MOVES[:, 0] + 1) * 9 + (MOVES[:, 1] + 1) * 3 + (MOVES[:, 2] + 1)] = \
    np.arange(26)


@dataclass
class Flight:
    """The record of one flight (``to_dict`` gives the JSON of ``antpath fly --out``).

    ``path`` holds the flown cells; ``replans`` one dict per replan (``step``,
    ``cells_changed`` since the previous replan, ``seconds``, ``expanded``, ``cost`` of the
    new plan on the known map, ``None`` if it found none); ``optimum`` is A* on the true map
    at its most open -- at take-off, with every cell an event ever frees free too, so that no
    flight can cost less (its path in ``optimum_path``) -- and ``ratio`` the flown cost over
    it.
    ``frames`` (not in the JSON) keeps,
    per step, the position, the plan being flown and the cells first seen occupied then,
    for the figures."""

    status: str
    path: np.ndarray
    replans: list
    cost: float
    length: float
    climb: float
    optimum: float | None
    planning_s: float
    seed: int
    params: dict
    problem: dict
    ignored_events: list = field(default_factory=list)
    optimum_path: np.ndarray | None = field(default=None, repr=False)
    frames: list = field(default_factory=list, repr=False)

    @property
    def ratio(self) -> float | None:
        if self.optimum is None or self.status != "solved":
            return None
        return self.cost / self.optimum if self.optimum > 0 else 1.0

    def to_dict(self) -> dict:
        times = [r["seconds"] for r in self.replans]
        return {
            "status": self.status, "path": self.path.reshape(-1, 3).tolist(),
            "steps": max(len(self.path) - 1, 0), "cost": self.cost, "length": self.length,
            "climb": self.climb, "optimum": self.optimum, "ratio": self.ratio,
            "planning_s": self.planning_s, "replan_count": len(self.replans),
            "replan_s": _percentiles(times), "replans": self.replans, "seed": self.seed,
            "params": self.params, "problem": self.problem,
            "ignored_events": self.ignored_events}


def _percentiles(times) -> dict:
    if not times:
        return {"p50": None, "p95": None, "max": None}
    a = np.asarray(times, float)
    return {"p50": float(np.percentile(a, 50)), "p95": float(np.percentile(a, 95)),
            "max": float(a.max())}


def _check(grid, start, goal, prior, planner, replan, repair, colony) -> Problem:
    if not isinstance(grid, VoxelGrid):
        raise InvalidParameterError("the true map must be a VoxelGrid")
    if planner not in FLY_PLANNERS:
        raise InvalidParameterError(f"--planner must be one of {', '.join(FLY_PLANNERS)}, "
                                    f"got {planner!r}")
    if planner not in COLONY_PLANNERS and (repair is not None or colony):
        given = f"--repair {getattr(repair, 'name', repair)}" if repair is not None \
            else "colony parameters"
        raise InvalidParameterError(f"{given}: the {planner} planner has no pheromone; "
                                    f"repair rules and colony parameters belong to the "
                                    f"colony planners ({', '.join(COLONY_PLANNERS)})")
    if replan not in REPLAN_RULES:
        raise InvalidParameterError(f"--replan must be one of {', '.join(REPLAN_RULES)}, "
                                    f"got {replan!r}")
    truth = Problem(grid, start, goal)   # start and goal inside the grid, free in the truth
    if prior is not None:
        check_prior(prior, grid, label="--known: the prior map")
        if prior.occupancy[truth.goal]:
            raise InvalidProblemError(f"--known: the goal {','.join(map(str, truth.goal))} "
                                      f"is inside an obstacle of the prior map")
    return truth


class _World:
    """The true map during the flight: a padded flat blocked array changed by events."""

    def __init__(self, grid: VoxelGrid, events):
        self.grid = grid
        self.blocked = grid.padded_blocked().copy()
        self.px = grid.shape[0] + 2
        self.pxy = self.px * (grid.shape[1] + 2)
        self.events = sorted(events, key=lambda e: e.step)
        self._next = 0

    def flat(self, cell) -> int:
        return int(cell[0] + 1 + (cell[1] + 1) * self.px + (cell[2] + 1) * self.pxy)

    def due(self, step: int) -> bool:
        """Whether events are due at ``step``."""
        return self._next < len(self.events) and self.events[self._next].step <= step

    def apply(self, step: int, where) -> list:
        """Apply the events of ``step``; those that would occupy the UAV's cell ``where``
        are ignored and returned."""
        ignored = []
        while self._next < len(self.events) and self.events[self._next].step <= step:
            e = self.events[self._next]
            self._next += 1
            if e.occupied and tuple(e.cell) == tuple(where):
                ignored.append(e.to_dict())
                continue
            f = self.flat(e.cell)
            self.blocked[f] = 1 if e.occupied else 0
        return ignored

    def occupancy(self) -> np.ndarray:
        nx, ny, nz = self.grid.shape
        pad = self.blocked.reshape((nx + 2, ny + 2, nz + 2), order="F")
        return pad[1:-1, 1:-1, 1:-1].astype(bool)


def _plan_blocked(known: KnownMap, plan: np.ndarray, at: int) -> bool:
    """Whether a move of ``plan`` from index ``at`` on is illegal on the known map now."""
    rest = plan[at:]
    if len(rest) < 2:
        return False
    flat = known.to_flat(rest)
    d = np.diff(rest, axis=0)
    moves = _MOVE_INDEX[(d[:, 0] + 1) * 9 + (d[:, 1] + 1) * 3 + (d[:, 2] + 1)]
    tables = known.tables(tuple(rest[0]))
    checks = tables.check_offsets[moves]
    used = np.arange(checks.shape[1])[None, :] < tables.check_counts[moves][:, None]
    hit = known.blocked[flat[:-1, None] + checks] & used
    return bool(hit.any() or known.blocked[flat].any())


def _move_is_legal(world: _World, known: KnownMap, a, b) -> bool:
    """The move a -> b on the true map (its target and, by the corner rule, its box)."""
    d = np.asarray(b) - np.asarray(a)
    m = int(_MOVE_INDEX[(d[0] + 1) * 9 + (d[1] + 1) * 3 + (d[2] + 1)])
    if m < 0 or np.abs(d).max() != 1:
        return False
    tables = known.tables(tuple(a))
    f = world.flat(a)
    cells = f + tables.check_offsets[m, :tables.check_counts[m]]
    return not world.blocked[cells].any()


def _validate_segment(world: _World, path: list, first: int, cost: CostModel,
                      corner: str) -> None:
    """``validate_path`` of the cells flown since step ``first`` on the true map as it was
    while they were flown (the map changes only at event steps)."""
    seg = np.asarray(path[first:], np.int64)
    truth = Problem(world.grid.with_occupancy(world.occupancy()), tuple(seg[0]),
                    tuple(seg[-1]), cost=cost, corner=corner)
    validate_path(truth, seg)


def _make_replanner(planner: str, known: KnownMap, seed: int, colony, repair):
    if planner == "dstar":
        return DStarLite(known)
    if planner == "astar":
        return RepeatedAStar(known)
    return ColonyReplanner(known, planner, seed=seed, params=colony, repair=repair)


def _dead_end(planner: str, known: KnownMap, where) -> str:
    """The status of a flight whose replan found no path (see the module docstring)."""
    if planner in COLONY_PLANNERS and AStar().solve(known.problem(where)).solved:
        return "not_found"
    if known.unknown == "free" or not AStar().solve(
            known.problem(where, optimistic=True)).solved:
        return "unreachable"
    return "stuck"


def _heading(step, old):
    return (float(step[0]), float(step[1])) if step[0] or step[1] else old


def fly(grid: VoxelGrid, start, goal, *, prior: VoxelGrid | None = None,
        sensor: Sensor | None = None, unknown: str = "free", planner: str = "dstar",
        replan: str = "on-block", events: list[Event] = (), cost: CostModel | None = None,
        corner: str = "strict", seed: int = 0, colony: dict | None = None,
        repair: Repair | None = None, max_steps: int | None = None,
        keep_frames: bool = False, on_compile: Callable[[], None] | None = None) -> Flight:
    """Fly from ``start`` to ``goal`` on the true map ``grid``, knowing ``prior`` (default:
    nothing) and what ``sensor`` (default ``Sensor(8.0)``) sees on the way.

    Parameters
    ----------
    grid : VoxelGrid
        The true map; not modified (``events`` change a copy).
    start, goal : 3 ints
        0-based cells, free in the true map.
    prior : VoxelGrid, optional
        The map known at take-off (same shape and cell size); default all cells unknown.
    unknown : {"free", "occupied"}
        How the planners count cells not known yet.
    planner : {"dstar", "astar", "paper", "guided"}
        D* Lite, A* repeated from scratch, or a colony preset (``colony`` overrides its
        parameters, ``repair`` says what it keeps between replans, default
        :data:`~antpath.fly.DEFAULT_REPAIR`; both are refused for ``dstar`` and ``astar``).
    replan : {"on-block", "every-step"}
        Replan when the plan crosses a cell now known blocked, or at every step.
    events : list of Event
        Scripted changes of the true map (:func:`antpath.fly.read_events`).
    cost, corner
        As for :class:`~antpath.problem.Problem`.
    seed : int
        The colony's seed (each replan draws its own from it); recorded for every planner.
    max_steps : int, optional
        A guard on the flight's length (default: 4 x the cells of the grid).
    on_compile : callable, optional
        Called once when numba starts compiling the flight's kernels (the first flight on a
        machine), before the wait: the command line says then why it waits.

    Returns
    -------
    Flight
        Its every step checked on the true map by :func:`~antpath.validate.validate_path`.
    """
    sensor = sensor if sensor is not None else Sensor(8.0)
    cost = cost if cost is not None else CostModel()
    truth = _check(grid, start, goal, prior, planner, replan, repair, colony)
    start, goal = truth.start, truth.goal
    known = KnownMap(grid, start, goal, unknown=unknown, cost=cost, corner=corner,
                     prior=None if prior is None else prior.occupancy)
    pilot = _make_replanner(planner, known, seed, colony, repair)
    with on_first_compile(on_compile):  # said before the wait, as plan says it
        optimum = AStar().solve(Problem(grid.with_occupancy(_most_open(grid, events, start)),
                                        start, goal, cost=cost, corner=corner))
        warm_up()
        if planner in COLONY_PLANNERS:  # its first replan times its own work only
            warm_colony(pilot.colony, known.problem(start))
    run = _Run(known, pilot, _World(grid, events), sensor, replan, keep_frames)
    limit = max_steps if max_steps is not None else 4 * grid.n_cells
    status = run.go(start, goal, limit, planner)
    flown = np.asarray(run.path, np.int64)
    parts = cost.path_cost(flown, grid.cell_size)
    params = {"planner": planner, "replan": replan, "unknown": unknown,
              "prior": prior is not None, "events": len(events), **sensor.to_dict()}
    if planner in COLONY_PLANNERS:
        params["colony"] = run.pilot.get_params()
    return Flight(status, flown, run.replans, parts.cost, parts.length, parts.climb,
                  optimum.cost if optimum.solved else None,
                  float(sum(r["seconds"] for r in run.replans)), int(seed), params,
                  Problem(grid, start, goal, cost=cost, corner=corner).to_dict(), run.ignored,
                  optimum.path if optimum.solved else None, run.frames)


class _Run:
    """One flight under way: the known and true maps, the replanner, and what was flown."""

    def __init__(self, known: KnownMap, pilot, world: _World, sensor: Sensor, replan: str,
                 keep_frames: bool):
        self.known, self.pilot, self.world, self.sensor = known, pilot, world, sensor
        self.replan_rule, self.keep_frames = replan, keep_frames
        self.path, self.replans, self.ignored, self.frames = [], [], [], []
        self.pending = []          # the cells changed since the last replan
        self.plan, self.at = None, 0
        self.segment = 0           # where the flown path's unchecked part starts

    def go(self, start, goal, limit: int, planner: str) -> str:
        """Fly until the goal, a dead end or ``limit`` steps; return the status.  Every
        flown cell is checked on the true map before this returns."""
        where = start
        self.path.append(where)
        heading = (float(goal[0] - start[0]), float(goal[1] - start[1]))
        status = "step_limit"
        for step in range(limit + 1):
            self.look(step, where, heading)
            if where == goal:
                status = "solved"
                break
            if self.plan is None or self.replan_rule == "every-step" or \
                    _plan_blocked(self.known, self.plan, self.at):
                if not self.replan(step, where):
                    status = _dead_end(planner, self.known, where)
                    break
            nxt = self.move(step, where)
            heading = _heading(np.subtract(nxt, where), heading)
            where = nxt
        _validate_segment(self.world, self.path, self.segment, self.known.cost,
                          self.known.corner)
        return status

    def look(self, step: int, where, heading) -> None:
        """The events of ``step`` change the true map, the sensor looks, the known map
        learns what it saw."""
        world, known = self.world, self.known
        if world.due(step):
            _validate_segment(world, self.path, self.segment, known.cost, known.corner)
            self.segment = len(self.path) - 1
            self.ignored += world.apply(step, where)
        flat, occ = self.sensor.sense(world.blocked, world.px, world.pxy, world.flat(where),
                                      heading, known.space.cell_size)
        changed = known.observe(known.from_flat(flat).reshape(-1, 3), occ)
        self.pending.append(changed)
        if self.keep_frames:
            new = changed[known.blocked[known.to_flat(changed)] == 1] if len(changed) \
                else changed
            self.frames.append({"step": step, "at": where, "new": new})

    def replan(self, step: int, where) -> bool:
        """Ask the replanner for a plan from ``where``; False when it found none."""
        cells = np.concatenate(self.pending) if self.pending else np.empty((0, 3), np.int64)
        self.pending = []
        p = self.pilot.plan(where, cells)
        self.replans.append({"step": step, "cells_changed": int(len(cells)),
                             "seconds": p.seconds, "expanded": p.expanded,
                             "cost": p.cost if p.found else None})
        if p.found:
            self.plan, self.at = p.path, 0
        return p.found

    def move(self, step: int, where) -> tuple:
        """The plan's next move, checked on the true map first; returns the new cell."""
        nxt = tuple(int(v) for v in self.plan[self.at + 1])
        if not _move_is_legal(self.world, self.known, where, nxt):
            raise PathInvalid(f"step {step}: the planned move {where} -> {nxt} is blocked "
                              f"on the true map")
        self.at += 1
        self.path.append(nxt)
        if self.keep_frames:
            self.frames[-1]["plan"] = self.plan[self.at - 1:].copy()
        return nxt


def _most_open(grid: VoxelGrid, events, start) -> np.ndarray:
    """The true map at its most open: ``grid`` after the events of step 0 (but the ones
    that would occupy the start, which the flight ignores), with every cell that any later
    event frees free too.  Every cell the UAV enters, and every cell a move of it needs
    free, is free on it, so its optimum bounds every flight from below: with events that
    only close cells it is the true map at take-off."""
    occ = grid.occupancy.copy()
    for e in events:
        if e.step == 0 and not (e.occupied and tuple(e.cell) == tuple(start)):
            occ[e.cell] = e.occupied
    for e in events:
        if not e.occupied:
            occ[e.cell] = False
    return occ
