"""Several planners on one problem, side by side (``antpath compare``)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from ..io.atomic import make_folders, write_text_atomic
from ..planners import EXACT_PLANNERS
from ..problem import Problem
from ..result import Result, gap_to_optimum, to_json
from ..viz.style import COMPARE_FIGURES
from .engine import run_results
from .paper import distinct_planners
from .spec import Rules
from .stats import is_optimal
from .tasks import grid_payload, query_task
from .text import fmt, fmt_ms

#: what :func:`write_compare` writes besides the figures
COMPARE_FILES = ("compare.md", "compare.json")

__all__ = ["compare", "compare_rows", "compare_table", "write_compare"]


def compare(problem: Problem, planners: Sequence[str], *, seed: int = 0,
            params: dict | None = None, progress=None, executor=None) -> list[Result]:
    """Run each planner in ``planners`` once on ``problem`` with ``seed``.

    ``params`` (e.g. ``{"ants": 31, "iterations": 50}``) go to the colony planners only.
    Each planner is warmed up first (:func:`antpath.planners.warm_up`), so that compiling or
    loading its kernels is not counted in its time.  ``executor`` (see
    :mod:`antpath.study.engine`) runs the planners side by side; default this process.
    """
    names = distinct_planners(planners, none="no planners to compare")
    payload = grid_payload(problem.grid)
    rules = Rules(problem.corner, problem.cost.climb_weight, problem.cost.climb)
    tasks = [query_task(problem.grid.name or "map", payload.key, "compare", problem.start,
                        problem.goal, n, {} if n in EXACT_PLANNERS else dict(params or {}),
                        seed, rules) for n in names]
    return run_results(tasks, [problem] * len(tasks), [payload], executor, progress=progress)


def compare_rows(results: Sequence[Result], optimum: float | None) -> list[dict]:
    """One plain row per result: status, W, L, h, cells, gap to W*, iterations, time."""
    rows = []
    for r in results:
        rows.append({
            "planner": r.planner, "status": r.status, "cost": r.cost, "length": r.length,
            "climb": r.climb, "cells": len(r.path),
            "optimal": is_optimal(r.cost, optimum) if optimum is not None else None,
            "gap_pct": (gap_to_optimum(r.cost, optimum) * 100
                        if optimum is not None and r.solved else None),
            "best_iteration": r.stats.get("best_iteration"),
            "elapsed_s": r.elapsed_s, "seed": r.seed})
    return rows


def compare_table(rows: Sequence[dict], *, markdown: bool = True) -> str:
    """The rows of :func:`compare_rows` as a Markdown (or aligned plain-text) table."""
    head = ["planner", "status", "W", "L (m)", "h (m)", "cells", "gap to W*", "best at it.",
            "time"]
    body = []
    for r in rows:
        gap = "–" if r["gap_pct"] is None else f"{r['gap_pct']:.2f}%"
        body.append([r["planner"], r["status"], fmt(r["cost"]), fmt(r["length"]),
                     fmt(r["climb"]), str(r["cells"]), gap,
                     "–" if r["best_iteration"] is None else str(r["best_iteration"]),
                     fmt_ms(r["elapsed_s"])])
    if markdown:
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        lines += ["| " + " | ".join(b) + " |" for b in body]
        return "\n".join(lines)
    widths = [max(len(x) for x in col) for col in zip(head, *body, strict=True)]
    line = "  ".join(f"{{:<{w}}}" for w in widths)
    return "\n".join(line.format(*row).rstrip() for row in [head, *body])


def write_compare(results: Sequence[Result], rows: Sequence[dict], out, *,
                  optimum: float | None = None,
                  formats: Sequence[str] = ("png", "svg")) -> list[Path]:
    """Write ``compare.md``, ``compare.json`` and the figures of a comparison into ``out``.

    ``optimum``, the exact W* the rows were measured against, is drawn on the convergence
    figure.
    """
    from ..viz.plot import plot_convergence, plot_paths, save_figure
    out = make_folders(out)
    paths, convergence = COMPARE_FIGURES
    written = save_figure(plot_paths(list(results)), out / paths, formats)
    colony = [r for r in results if r.history.get("iteration_best_cost") is not None]
    if colony:
        written += save_figure(plot_convergence(colony, optimum=optimum),
                               out / convergence, formats)
    p = results[0].problem
    md = [f"# Comparison on {p.grid.name or 'map'}: {p.start} → {p.goal} "
          f"(k = {p.cost.climb_weight:g}, {p.corner} corners)", "",
          compare_table(rows), "", "![paths](compare_paths.png)", ""]
    if colony:
        md += ["![convergence](compare_convergence.png)", ""]
    written.append(write_text_atomic(out / "compare.md", "\n".join(md)))
    written.append(write_text_atomic(out / "compare.json", to_json(
        {"problem": p.to_dict(), "rows": list(rows),
         "results": [r.to_dict() for r in results]})))
    return written
