"""What a planner returns: status, path, cost and its parts, and the record of the run."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .problem import Problem

__all__ = ["Result", "STATUSES", "to_json"]

#: ``solved``: a path was found.  ``no_path``: an exact planner proved that none exists.
#: ``not_found``: a heuristic planner found none within its budget (proves nothing).
STATUSES = ("solved", "no_path", "not_found")


def to_json(data) -> str:
    """JSON text with one key per line but lists of scalars kept on one line."""
    return _dump(_plain(data), 0) + "\n"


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


def _plain(value):
    """Convert numpy scalars/arrays inside ``value`` to JSON-ready Python values."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, np.generic):
        return _plain(value.item())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


@dataclass
class Result:
    """The outcome of one planner run on one problem.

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
        return _plain({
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
