"""A study's summary: ``summary.md`` and its figures, from the results table.

Per map × planner × setting: runs, errors, the success rate (the exact optimum reached
within a relative :data:`~antpath.study.stats.SUCCESS_RTOL`), the median and p95 gap to the
optimum and the median and p95 wall time, each with a seeded percentile-bootstrap 95 %
confidence interval.  Figures: the gap distribution per planner setting (ECDF), time
against gap, and a heatmap of the success rate for every ``[[planners]]`` table whose grid
has two axes (e.g. α × β, the study behind a table like the paper's Table 1).
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..io.atomic import write_text_atomic
from ..planners import EXACT_PLANNERS
from .spec import StudySpec
from .stats import SUCCESS_RTOL, bootstrap_ci, p95
from .text import fmt_ms

__all__ = ["N_BOOT", "summarise", "summary_markdown", "write_summary"]

#: bootstrap resamples per interval
N_BOOT = 1000


def _ci(values, stat) -> tuple[float | None, tuple[float, float] | None]:
    v = np.asarray(values, dtype=float)
    if v.size == 0:
        return None, None
    return float(stat(v)), bootstrap_ci(v, stat, n_boot=N_BOOT)


def summarise(table: Sequence[dict]) -> list[dict]:
    """One record per (map, planner, setting), in the table's order: counts, success rate,
    median/p95 gap (solved runs) and median/p95 time (runs that did not fail), each as
    ``(value, (low, high))``."""
    groups: dict[tuple, list[dict]] = {}
    for r in table:
        if r.get("kind", "plan") == "plan":
            groups.setdefault((r["map"], r["planner"], r["setting"]), []).append(r)
    out = []
    for (m, planner, setting), rows in groups.items():
        ok = [r for r in rows if r["status"] != "error"]
        gaps = [r["gap"] for r in ok if r["gap"] is not None]
        times = [r["elapsed_s"] for r in ok if r["elapsed_s"] is not None]
        success = [1.0 if r["success"] else 0.0 for r in rows]
        out.append({
            "map": m, "planner": planner, "setting": setting, "runs": len(rows),
            "errors": len(rows) - len(ok),
            "solved": sum(r["status"] == "solved" for r in ok),
            "success": _ci(success, np.mean), "gaps": gaps, "times": times,
            "median_gap": _ci(gaps, np.median), "p95_gap": _ci(gaps, p95),
            "median_time": _ci(times, np.median), "p95_time": _ci(times, p95),
        })
    return out


def _label(planner: str, setting: str) -> str:
    given = json.loads(setting)
    return " ".join([planner, *(f"{k}={v}" for k, v in given.items())])


def _pct(x, nd=1) -> str:
    return "–" if x is None else f"{100 * x:.{nd}f}%"


def _with_ci(stat, fmt) -> str:
    value, ci = stat
    if value is None:
        return "–"
    return f"{fmt(value)} [{fmt(ci[0])}, {fmt(ci[1])}]" if ci else fmt(value)


def summary_markdown(table: Sequence[dict], spec: StudySpec, *,
                     figures: Sequence[tuple[str, str]] = ()) -> str:
    """The Markdown summary of ``table`` (``figures``: (caption, file) pairs to show)."""
    groups = summarise(table)
    r = spec.rules
    n_scen = sum(len(m.queries) for m in spec.maps)
    seeds = spec.seeds
    seed_text = (f"{seeds[0]}..{seeds[-1]}" if seeds == list(range(seeds[0], seeds[-1] + 1))
                 else ", ".join(map(str, seeds)))
    L = [f"# Study `{spec.path.name}`", "",
         f"{len(table)} tasks: {len(spec.maps)} map{'s' * (len(spec.maps) != 1)}, "
         f"{n_scen} scenarios, {len(spec.settings)} planner settings"
         + (f", {len(spec.flights)} flight settings" if spec.flights else "")
         + f", seeds {seed_text} (exact planners run once per scenario). Rules: "
         f"{r.corner} corners, W = L + k·h "
         f"with k = {r.climb_weight:g} ({r.climb}). Every path was checked by "
         f"`validate_path`; the optimum is A*'s under these rules, computed once per "
         f"scenario. A run *succeeds* when its cost equals the optimum within a relative "
         f"{SUCCESS_RTOL:g}. Brackets: 95 % percentile-bootstrap confidence intervals "
         f"({N_BOOT} resamples, seeded). Gaps are over solved runs, times over runs that did "
         f"not fail. Every row is in `results.parquet`.", ""]
    errors = [x for x in table if x["status"] == "error"]
    if errors:
        L += [f"**{len(errors)} task{'s' * (len(errors) != 1)} ended in status `error`** "
              f"(first: {errors[0]['planner']} on {errors[0]['map']} "
              f"{errors[0]['scenario']}, seed {errors[0]['seed']}: {errors[0]['error']}).", ""]
    listed = [(x["optimum"], x["listed_optimum"]) for x in table
              if x["planner"] == "astar" and x["listed_optimum"] is not None
              and x["optimum"] is not None]
    if listed:
        off = [abs(o - li) for o, li in listed if abs(o - li) > 1e-6 * max(li, 1.0)]
        L += [f"Listed optima (scenario files): {len(listed) - len(off)} of {len(listed)} "
              f"agree with the exact optimum under these rules within 1e-6"
              + (f"; the largest difference is {max(off):.4g}." if off else "."), ""]
    for m in spec.maps:
        L += [f"## {m.name} ({len(m.queries)} scenarios)", "",
              "| planner | setting | runs | errors | success | median gap | p95 gap | "
              "median time | p95 time |", "|---|---|---|---|---|---|---|---|---|"]
        for g in groups:
            if g["map"] != m.name:
                continue
            setting = ", ".join(f"{k} = {v}" for k, v in json.loads(g["setting"]).items())
            L.append(f"| {g['planner']} | {setting or '–'} | {g['runs']} | {g['errors']} | "
                     f"{_with_ci(g['success'], lambda x: f'{100 * x:.0f}%')} | "
                     f"{_with_ci(g['median_gap'], lambda x: _pct(x, 2))} | "
                     f"{_with_ci(g['p95_gap'], lambda x: _pct(x, 2))} | "
                     f"{_with_ci(g['median_time'], fmt_ms)} | "
                     f"{_with_ci(g['p95_time'], fmt_ms)} |")
        L.append("")
    L += _flight_lines(table)
    if figures:
        L += ["## Figures", ""]
        for caption, file in figures:
            L += [f"![{caption}]({file})", ""]
    return "\n".join(L)


def _median(values) -> float | None:
    v = [x for x in values if x is not None]
    return float(np.median(v)) if v else None


def _flight_lines(table: Sequence[dict]) -> list[str]:
    """The flights' table: per map x planner x setting, flights, errors, solved, the
    flown cost over the optimum (median and p95, with intervals), replans and planning."""
    groups: dict[tuple, list[dict]] = {}
    for r in table:
        if r.get("kind") == "fly":
            groups.setdefault((r["map"], r["planner"], r["setting"]), []).append(r)
    if not groups:
        return []
    L = ["## Flights", "",
         "Flown cost over the omniscient optimum (solved flights); planning per replan is "
         "the median over flights of each flight's p95 and max.", "",
         "| map | planner | setting | flights | errors | solved | median ratio | p95 ratio "
         "| median replans | planning per flight, median | per replan p95 / max |",
         "|---|---|---|---|---|---|---|---|---|---|---|"]
    for (m, planner, setting), rows in groups.items():
        ok = [r for r in rows if r["status"] != "error"]
        ratios = [r["ratio"] for r in ok if r["ratio"] is not None]
        given = ", ".join(f"{k} = {v}" for k, v in json.loads(setting).items()
                          if k != "planner")
        med, p = _median([r["planning_s"] for r in ok]), _median([r["replans"] for r in ok])
        p95s, maxs = (_median([r[k] for r in ok]) for k in ("replan_p95_s", "replan_max_s"))
        L.append(f"| {m} | {planner} | {given or '–'} | {len(rows)} | {len(rows) - len(ok)} | "
                 f"{sum(r['status'] == 'solved' for r in ok)} | "
                 f"{_with_ci(_ci(ratios, np.median), lambda x: f'{x:.4f}')} | "
                 f"{_with_ci(_ci(ratios, p95), lambda x: f'{x:.4f}')} | "
                 f"{'–' if p is None else f'{p:g}'} | "
                 f"{'–' if med is None else fmt_ms(med)} | "
                 f"{'–' if p95s is None else fmt_ms(p95s)} / "
                 f"{'–' if maxs is None else fmt_ms(maxs)} |")
    return L + [""]


def _safe(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", text)


def _heatmaps(groups: list[dict], spec: StudySpec):
    """(name, values, rows, cols, row axis, col axis, title) per two-axis grid and map."""
    for i, entry in enumerate(_entries(spec)):
        planner, axes = entry
        if len(axes) != 2:
            continue
        a, b = axes
        for m in spec.maps:
            cells = {}
            for g in groups:
                if g["map"] != m.name or g["planner"] != planner:
                    continue
                given = json.loads(g["setting"])
                if a in given and b in given and g["success"][0] is not None:
                    cells[(given[a], given[b])] = g["success"][0]
            if not cells:
                continue
            rows = sorted({k[0] for k in cells})
            cols = sorted({k[1] for k in cells})
            values = [[cells.get((x, y), math.nan) for y in cols] for x in rows]
            yield (f"heatmap_{i}_{_safe(planner)}_{_safe(m.name)}", values, rows, cols, a, b,
                   f"{planner} on {m.name}: success over {a} × {b}")


def _entries(spec: StudySpec) -> list[tuple[str, tuple[str, ...]]]:
    entries: dict[int, tuple[str, tuple[str, ...]]] = {}
    for s in spec.settings:
        entries.setdefault(s.entry, (s.planner, s.axes))
    return [entries[k] for k in sorted(entries)]


def write_summary(table: Sequence[dict], spec: StudySpec, out, *,
                  formats: Sequence[str] = ("png",)) -> list[Path]:
    """Write ``summary.md`` and the figures into ``out``; returns the files written."""
    from ..viz.plot import save_figure
    from ..viz.study_plots import plot_gap_ecdf, plot_grid_heatmap, plot_time_vs_gap

    out = Path(out)
    groups = summarise(table)
    colony = [g for g in groups if g["planner"] not in EXACT_PLANNERS] or groups
    labels = {(g["planner"], g["setting"]) for g in colony}
    by_setting = len(labels) <= 10   # else one line per planner, its settings pooled
    gaps: dict[str, list[float]] = {}
    points: dict[str, tuple[list[float], list[float]]] = {}
    for r in table:
        if r["planner"] not in {g["planner"] for g in colony} or r["status"] == "error" \
                or r.get("kind", "plan") != "plan":
            continue
        key = _label(r["planner"], r["setting"]) if by_setting else r["planner"]
        if r["gap"] is not None:
            gaps.setdefault(key, []).append(r["gap"])
            if r["elapsed_s"] is not None:
                t, g = points.setdefault(key, ([], []))
                t.append(r["elapsed_s"])
                g.append(r["gap"])
    files: list[Path] = []
    shown: list[tuple[str, str]] = []
    first = "png" if "png" in formats else formats[0]

    def save(name, caption, fig):
        files.extend(save_figure(fig, out / name, formats))
        shown.append((caption, f"{name}.{first}"))

    if gaps:
        save("gap_ecdf", "gap to the optimum (ECDF)", plot_gap_ecdf(gaps))
    if points:
        save("time_vs_gap", "time against gap", plot_time_vs_gap(points))
    for name, values, rows, cols, a, b, title in _heatmaps(groups, spec):
        save(name, title, plot_grid_heatmap(values, rows, cols, row_name=a, col_name=b,
                                            title=title))
    md = summary_markdown(table, spec, figures=shown)
    files.insert(0, write_text_atomic(out / "summary.md", md))
    return files
