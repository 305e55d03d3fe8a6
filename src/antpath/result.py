"""What a planner returns: status, path, cost and its parts, and the record of the run."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .problem import Problem

__all__ = ["Result", "STATUSES", "gap_to_optimum", "to_json", "to_plain"]

#: ``solved``: a path was found.  ``no_path``: an exact planner proved that none exists.
#: ``not_found``: a heuristic planner found none within its budget (proves nothing).
STATUSES = ("solved", "no_path", "not_found")


def to_json(data) -> str:
    """JSON text with one key per line but lists of scalars kept on one line."""
    return _dump(to_plain(data), 0) + "\n"


def _dump(value, depth: int) -> str:
    pad, inner = " " * depth, " " * (depth + 1)
    if isinstance(value, dict):
        if not value:
            return "{}"
        items = [f"{inner}{json.dumps(k)}: {_dump(v, depth + 1)}" for k, v in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(value, list) and any(isinstance(v, dict | list) for v in value):
        items = [inner + _dump(v, depth + 1) for v in value]
        return "[\n" + ",\n".join(items) + "\n" + pad + "]"
    return json.dumps(value, separators=(", ", ": "))


def to_plain(value):
    """``value`` with numpy scalars and arrays turned into JSON-ready Python values (dict
    keys as text, tuples as lists, non-finite floats as ``None``)."""
    if isinstance(value, dict):
        return {str(k): to_plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [to_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_plain(value.tolist())
    if isinstance(value, np.generic):
        return to_plain(value.item())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def gap_to_optimum(cost: float, optimum: float) -> float:
    """The gap of a cost W to the exact optimum W*, as a fraction: ``(W - W*) / W*``.

    The one formula every report uses (a study's ``gap`` column, ``compare``'s percent,
    the paper experiment, a Moving AI line's listed optimum).  A start that is its goal has
    W* = 0: the gap is 0 for W = 0 and infinite above.  No path (W is NaN) or no known
    optimum (W* NaN) gives NaN.

    Examples
    --------
    >>> gap_to_optimum(11.0, 10.0) == (11.0 - 10.0) / 10.0
    True
    >>> gap_to_optimum(0.0, 0.0), gap_to_optimum(1.0, 0.0)
    (0.0, inf)
    >>> math.isnan(gap_to_optimum(math.nan, 10.0))
    True
    """
    cost, optimum = float(cost), float(optimum)
    if math.isnan(cost) or math.isnan(optimum):
        return math.nan
    if optimum > 0:
        return (cost - optimum) / optimum
    return 0.0 if cost <= optimum else math.inf


@dataclass(frozen=True, kw_only=True)
class Result:
    """The outcome of one planner run on one problem: a record, built by keyword and never
    edited (compose a new one with :func:`dataclasses.replace`).

    Attributes
    ----------
    status : str
        One of :data:`STATUSES`.
    planner : str
        Name of the planner (or colony preset) that produced it.
    problem : Problem
        The query that was solved (not modified by the planner).
    path : ndarray of int, shape (n, 3)
        0-based cell indices from start to goal; empty when no path was found.
    cost, length, climb : float
        W = L + k·h, L and h of ``path`` in metres (``nan`` without a path).
    seed : int or None
        The seed the run used (exact planners record it but draw no random numbers).
    params : dict
        Every parameter of the planner, enough to rerun it.
    elapsed_s : float
        Wall time of ``solve`` in seconds.
    history : dict of str to ndarray
        Per-iteration records (colony planners); empty for exact planners.
    stats : dict
        Other counters (expanded nodes, iterations run, stop reason...).
    leg_ends : tuple of int
        Index in ``path`` where each leg of a flight through several stops ends (a tour's
        waypoints); empty for a path of one leg.  Smoothing keeps every one of these cells.
    """

    status: str
    planner: str
    problem: Problem = field(repr=False)
    path: np.ndarray
    cost: float
    length: float
    climb: float
    seed: int | None
    params: dict[str, Any]
    elapsed_s: float
    history: dict[str, np.ndarray] = field(default_factory=dict, repr=False)
    stats: dict[str, Any] = field(default_factory=dict)
    leg_ends: tuple[int, ...] = ()

    @property
    def solved(self) -> bool:
        return self.status == "solved"

    @property
    def path_cells(self) -> list[int]:
        """The path as the paper's 1-based cell numbers."""
        g = self.problem.grid
        return [g.cell_to_number(c) for c in self.path]

    @property
    def path_m(self) -> np.ndarray:
        """Cell centres of the path in world metres, shape (n, 3)."""
        return self.problem.grid.cell_to_world(self.path).reshape(-1, 3)

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-ready data: everything needed to audit or rerun this result."""
        return to_plain({
            "status": self.status,
            "planner": self.planner,
            "cost": self.cost,
            "length": self.length,
            "climb": self.climb,
            "path": self.path.reshape(-1, 3),
            "path_cells": self.path_cells,
            "path_m": self.path_m,
            "seed": self.seed,
            "params": self.params,
            "problem": self.problem.to_dict(),
            "elapsed_s": self.elapsed_s,
            "stats": self.stats,
            "history": self.history,
        })
