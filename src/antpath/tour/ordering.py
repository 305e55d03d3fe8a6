"""The record of a visiting order: which nodes, in what order, at what cost, found how.

One record for every method that orders nodes -- Held-Karp, the ordering colony, the
trivial cases -- and for :func:`antpath.tour.solve_order`, which reads a colony's or
Held-Karp's closed cycle as an open or fixed-start tour.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Ordering"]


@dataclass(frozen=True, kw_only=True)
class Ordering:
    """Nodes in visiting order, ``sequence[0]`` first; a closed tour returns to it.

    Attributes
    ----------
    sequence : ndarray of int
        The nodes in visiting order (a colony's own result: its cycle, read from any node).
    cost : float
        The legs of the sequence, and the way back when ``closed``.
    closed : bool
    method : str
        ``"held_karp"``, ``"colony"`` or ``"trivial"``.
    elapsed_s : float
    stats, history : dict
        The method's counters and per-iteration records (the colony's).
    """

    sequence: np.ndarray
    cost: float
    closed: bool
    method: str
    elapsed_s: float
    stats: dict = field(default_factory=dict)
    history: dict = field(default_factory=dict)
