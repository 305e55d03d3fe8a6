"""Statistics of colony runs against the exact optimum: success, gaps, curves over seeds."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..history import band
from ..result import Result, gap_to_optimum

__all__ = ["SUCCESS_RTOL", "bootstrap_ci", "is_flat", "is_optimal", "max_z", "p95",
           "run_curves", "success_curve", "summarise_runs"]

#: a run found the optimum when its cost is within this relative tolerance of W*
SUCCESS_RTOL = 1e-9


def is_optimal(cost: float, optimum: float, rtol: float = SUCCESS_RTOL) -> bool:
    """Whether ``cost`` equals the exact optimum ``optimum`` within relative ``rtol``."""
    if not (math.isfinite(cost) and math.isfinite(optimum)):
        return False
    return abs(cost - optimum) <= rtol * max(abs(optimum), 1.0)


def is_flat(result: Result) -> bool:
    """Whether the whole path stays at the start's height (the paper's Fig. 7)."""
    return bool(result.solved and np.all(result.path[:, 2] == result.path[0, 2]))


def max_z(result: Result) -> int | None:
    """The highest level the path reaches (``None`` without a path)."""
    return int(result.path[:, 2].max()) if result.solved else None


def summarise_runs(runs: Sequence[Result], optimum: float) -> dict:
    """Success rate, best/mean/worst W, iterations to the best and time over ``runs``.

    ``best_iteration`` is the 1-based iteration at which a run's final best was first
    found; ``time_to_best_s`` scales a run's wall time by ``best_iteration / iterations``
    (the colony spends about the same time on every iteration).
    """
    costs = np.array([r.cost if r.solved else np.nan for r in runs], dtype=float)
    ok = np.array([is_optimal(r.cost, optimum) for r in runs])
    best_it = np.array([r.stats.get("best_iteration") or np.nan for r in runs], dtype=float)
    iters = np.array([r.stats.get("iterations") or np.nan for r in runs], dtype=float)
    elapsed = np.array([r.elapsed_s for r in runs], dtype=float)
    solved = np.isfinite(costs)

    def stat(a, fn):
        a = a[np.isfinite(a)]
        return float(fn(a)) if a.size else None

    return {
        "runs": len(runs),
        "solved": int(solved.sum()),
        "successes": int(ok.sum()),
        "success_rate": float(ok.mean()) if len(runs) else None,
        "best_cost": stat(costs, np.min),
        "mean_cost": stat(costs, np.mean),
        "worst_cost": stat(costs, np.max),
        "std_cost": stat(costs, np.std),
        "mean_gap_pct": stat(np.array([gap_to_optimum(c, optimum) for c in costs]) * 100.0,
                             np.mean),
        "best_iteration_median": stat(best_it, np.median),
        "best_iteration_mean": stat(best_it, np.mean),
        "best_iteration_median_successes": stat(best_it[ok], np.median),
        "best_iteration_mean_successes": stat(best_it[ok], np.mean),
        "time_mean_s": stat(elapsed, np.mean),
        "time_to_best_mean_s": stat(elapsed * best_it / iters, np.mean),
        "flat_runs": int(sum(is_flat(r) for r in runs)),
    }


def run_curves(runs: Sequence[Result]) -> dict:
    out = {}
    for key in ("iteration_best_cost", "mean_cost", "best_cost"):
        if all(key in r.history for r in runs):
            med, lo, hi = band(runs, key, pad_last=key == "best_cost")
            out[key] = {"median": med, "p10": lo, "p90": hi}
    return out


def success_curve(runs: Sequence[Result], optimum: float) -> np.ndarray:
    """Fraction of runs whose best-so-far equals the optimum after each iteration."""
    rows = [[is_optimal(v, optimum) for v in r.history.get("best_cost", [])] for r in runs]
    n = max(map(len, rows), default=0)
    hit = np.zeros((len(rows), n), dtype=bool)
    for i, row in enumerate(rows):
        if row:  # a run that stopped early holds its last state to the end
            hit[i, :len(row)] = row
            hit[i, len(row):] = row[-1]
    return hit.mean(axis=0) if rows else np.empty(0)


def bootstrap_ci(values, stat, *, n_boot: int = 1000, level: float = 0.95,
                 seed: int = 0) -> tuple[float, float] | None:
    """Percentile bootstrap confidence interval of ``stat`` over ``values``.

    ``stat(samples, axis=1)`` reduces each resample (a row); ``seed`` makes the interval
    the same on every run.  ``None`` for no values.

    Examples
    --------
    >>> lo, hi = bootstrap_ci([1.0, 2.0, 3.0, 4.0, 5.0], np.median)
    >>> bool(1.0 <= lo <= 3.0 <= hi <= 5.0)
    True
    """
    v = np.asarray(values, dtype=float)
    if v.size == 0:
        return None
    rng = np.random.default_rng(seed)
    out = []
    chunk = max(1, 2_000_000 // v.size)   # resamples per step: bounded memory
    for start in range(0, n_boot, chunk):
        idx = rng.integers(0, v.size, size=(min(chunk, n_boot - start), v.size))
        out.append(np.asarray(stat(v[idx], axis=1), dtype=float))
    boots = np.concatenate(out)
    tail = (1 - level) / 2 * 100
    lo, hi = np.percentile(boots, [tail, 100 - tail])
    return float(lo), float(hi)


def p95(a, axis=None):
    """The 95th percentile (linear interpolation)."""
    return np.quantile(a, 0.95, axis=axis)
