"""Per-iteration histories of colony runs: one run's curve, and a band over many runs.

Plain numpy, shared by the figures (:mod:`antpath.viz.plot`) and the studies
(:mod:`antpath.study`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .errors import InvalidParameterError
from .result import Result

__all__ = ["band", "history"]


def history(r: Result, key: str) -> np.ndarray:
    """The history array ``key`` of ``r`` as floats; refused for a run without one."""
    h = r.history.get(key) if r.history else None
    if h is None:
        raise InvalidParameterError(
            f"result of {r.planner!r} has no per-iteration history {key!r} "
            f"(exact planners have none)")
    return np.asarray(h, dtype=float)


def _stack(runs: Sequence[Result], key: str, pad_last: bool) -> np.ndarray:
    """Histories of ``runs`` as rows of one array; shorter runs (early stop) are padded."""
    rows = [history(r, key) for r in runs]
    n = max(len(h) for h in rows)
    out = np.full((len(rows), n), np.nan)
    for i, h in enumerate(rows):
        out[i, :len(h)] = h
        if pad_last and len(h) and len(h) < n:
            out[i, len(h):] = h[-1]
    return out


def band(runs: Sequence[Result], key: str, *, lower: float = 10.0, upper: float = 90.0,
         pad_last: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Median and percentile band of a history array over runs: ``(median, low, high)``.

    Iterations where no run has a value give ``nan``.
    """
    a = _stack(list(runs), key, pad_last)
    ok = np.isfinite(a).any(axis=0)
    med = np.full(a.shape[1], np.nan)
    lo = med.copy()
    hi = med.copy()
    if ok.any():
        med[ok] = np.nanmedian(a[:, ok], axis=0)
        lo[ok] = np.nanpercentile(a[:, ok], lower, axis=0)
        hi[ok] = np.nanpercentile(a[:, ok], upper, axis=0)
    return med, lo, hi
