"""Path cost W = L + k·h (paper eq. 10) shared by every planner.

``L`` is the Euclidean length of the polyline through cell centres (paper eq. 3) in
metres, ``h`` the climb height in metres and ``k`` the climb weight.  The same object
gives exact planners their edge costs and admissible heuristic and gives the ant colony
its tour cost, so every planner ranks paths by the very same number.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import InvalidParameterError

__all__ = ["CostModel", "PathCost", "CLIMB_MODES"]

CLIMB_MODES = ("ascent", "abs")

#: Largest climb weight k accepted: far past any meaningful trade-off (at 1e6 one metre of
#: climb outweighs a thousand kilometres of flight) and far from float overflow.
MAX_CLIMB_WEIGHT = 1e6


@dataclass(frozen=True)
class PathCost:
    """The parts of a path's cost, all in metres (W in metre-equivalents)."""

    cost: float     #: W = L + k·h
    length: float   #: L, Euclidean length between cell centres
    climb: float    #: h, climb height


@dataclass(frozen=True)
class CostModel:
    """Cost W = L + k·h of a path (paper eq. 10).

    Parameters
    ----------
    climb_weight : float, default 1.0
        The paper's weighting k (Table 1: 1).  ``0`` makes the cost pure length.
    climb : {"ascent", "abs"}, default "ascent"
        How the climb height h is measured: ``"ascent"`` sums the positive z steps
        (energy spent going up), ``"abs"`` sums ``|Δz|`` (any change of height).
    """

    climb_weight: float = 1.0
    climb: str = "ascent"

    def __post_init__(self):
        try:
            k = float(self.climb_weight)
        except (TypeError, ValueError):
            k = math.nan
        if isinstance(self.climb_weight, bool) or not math.isfinite(k) or not \
                0 <= k <= MAX_CLIMB_WEIGHT:
            raise InvalidParameterError(
                f"climb weight must be a number in 0..{MAX_CLIMB_WEIGHT:g}, got "
                f"{self.climb_weight!r}")
        object.__setattr__(self, "climb_weight", k)
        if self.climb not in CLIMB_MODES:
            raise InvalidParameterError(
                f"climb must be one of {', '.join(CLIMB_MODES)}, got {self.climb!r}")

    # ------------------------------------------------------------------ edges
    def step_climb(self, dz) -> np.ndarray:
        """Climb height of z steps ``dz`` in cell units."""
        dz = np.asarray(dz, dtype=float)
        return np.maximum(dz, 0.0) if self.climb == "ascent" else np.abs(dz)

    def edge_costs(self, deltas: np.ndarray, cell_size: float) -> np.ndarray:
        """W of single moves ``deltas`` (shape (n, 3), integer steps) in metres."""
        d = np.asarray(deltas, dtype=float)
        length = np.sqrt((d * d).sum(axis=1)) * cell_size
        climb = self.step_climb(d[:, 2]) * cell_size
        return length + self.climb_weight * climb  # the order path_cost sums in

    # ------------------------------------------------------------------ paths
    def path_cost(self, cells, cell_size: float = 1.0) -> PathCost:
        """Recompute W, L and h of a path given as an (n, 3) array of cell indices.

        The sums are taken step by step in path order, exactly as the planners
        accumulate them, so a reported cost can be compared to this one tightly.
        """
        c = np.asarray(cells, dtype=float).reshape(-1, 3)
        if c.shape[0] < 2:
            return PathCost(cost=0.0, length=0.0, climb=0.0)
        d = np.diff(c, axis=0)
        step_len = np.sqrt((d * d).sum(axis=1)) * cell_size
        step_climb = self.step_climb(d[:, 2]) * cell_size
        # cumulative sums add one step after another, as a loop over the path would
        return PathCost(cost=float(np.cumsum(step_len + self.climb_weight * step_climb)[-1]),
                        length=float(np.cumsum(step_len)[-1]),
                        climb=float(np.cumsum(step_climb)[-1]))

    def lower_bound(self, a, b, cell_size: float = 1.0) -> float:
        """A consistent lower bound on W between cells ``a`` and ``b``.

        The 3D octile distance bounds L on a 26-connected grid whatever the corner
        rule; ``max(Δz, 0)`` (ascent) or ``|Δz|`` (abs) bounds h.  Both are consistent,
        so is their weighted sum.
        """
        d = np.abs(np.asarray(b, dtype=float) - np.asarray(a, dtype=float))
        d1, d2, d3 = sorted(d.tolist(), reverse=True)
        octile = math.sqrt(3) * d3 + math.sqrt(2) * (d2 - d3) + (d1 - d2)
        dz = float(np.asarray(b, float)[2] - np.asarray(a, float)[2])
        climb = max(dz, 0.0) if self.climb == "ascent" else abs(dz)
        return (octile + self.climb_weight * climb) * cell_size

    def to_dict(self) -> dict:
        return {"climb_weight": self.climb_weight, "climb": self.climb}
