"""The paper's study, measured: its modified colony against the traditional ones.

:func:`run_paper_experiment` reproduces the simulation study of the paper (§4) on the
built-in ``lab`` scene, both of its cases (cells 18 → 163 and 7 → 92): the traditional
algorithm (Ant System, ant-cycle deposit by every ant; and Ant Colony System, with its
local update) against the paper's modified algorithm, all with the same number of ants
and iterations, over many seeds.  Every number is measured here: the exact optimum W* of
each case comes from A*, and a run *succeeds* when its best cost equals W* within a
relative 1e-9.  Case 2 is also run with the climb weight k = 0, to see whether the
weight is what makes the UAV bypass the racks horizontally (the paper's Fig. 7).

:func:`write_report` turns the measurements into a Markdown report with figures and a
JSON file of every number; the report's verdicts on the paper's claims are computed from
the measurements, not written by hand.

:func:`compare` runs several planners on one problem (``antpath compare``).
"""

from __future__ import annotations

import math
import platform
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .cost import CostModel
from .errors import InvalidParameterError
from .exact import AStar
from .io.atomic import write_text_atomic
from .io.maps import load_scene
from .planners import make_planner, planner_names
from .problem import Problem
from .progress import Progress
from .result import Result, to_json

__all__ = [
    "PAPER_VARIANTS",
    "SUCCESS_RTOL",
    "Experiment",
    "is_optimal",
    "summarise_runs",
    "check_variants",
    "run_paper_experiment",
    "write_report",
    "compare",
    "compare_rows",
    "compare_table",
    "write_compare",
]

#: the modified algorithm first, then the traditional ones it is compared with
PAPER_VARIANTS = ("paper", "ant_system", "ant_colony_system")
#: a run found the optimum when its cost is within this relative tolerance of W*
SUCCESS_RTOL = 1e-9
_EXACT = ("astar", "dijkstra")
_VARIANT_TEXT = {
    "paper": "modified (paper §3.3): no local update, iteration-best deposit, MAX-MIN bounds",
    "ant_system": "traditional Ant System: ant-cycle deposit by every ant, no bounds",
    "ant_colony_system": "Ant Colony System: q0 rule, local update, best-so-far deposit",
    "max_min_ant_system": "MAX-MIN Ant System",
    "paper_ls": "paper + corridor local search (beyond the paper)",
}


def is_optimal(cost: float, optimum: float, rtol: float = SUCCESS_RTOL) -> bool:
    """Whether ``cost`` equals the exact optimum ``optimum`` within relative ``rtol``."""
    if not (math.isfinite(cost) and math.isfinite(optimum)):
        return False
    return abs(cost - optimum) <= rtol * max(abs(optimum), 1.0)


def _is_flat(result: Result) -> bool:
    """Whether the whole path stays at the start's height (the paper's Fig. 7)."""
    return bool(result.solved and np.all(result.path[:, 2] == result.path[0, 2]))


def _max_z(result: Result) -> int | None:
    """The highest level the path reaches (``None`` without a path)."""
    return int(result.path[:, 2].max()) if result.solved else None


def _run_record(r: Result, optimum: float) -> dict:
    return {
        "seed": r.seed, "status": r.status, "cost": r.cost, "length": r.length,
        "climb": r.climb, "success": is_optimal(r.cost, optimum),
        "gap": (r.cost - optimum) / optimum if r.solved else None,
        "best_iteration": r.stats.get("best_iteration"),
        "iterations": r.stats.get("iterations"), "stop_reason": r.stats.get("stop_reason"),
        "elapsed_s": r.elapsed_s, "flat": _is_flat(r),
        "max_z": _max_z(r), "path_cells": r.path_cells,
    }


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
        "mean_gap_pct": stat((costs - optimum) / optimum * 100.0, np.mean),
        "best_iteration_median": stat(best_it, np.median),
        "best_iteration_mean": stat(best_it, np.mean),
        "best_iteration_median_successes": stat(best_it[ok], np.median),
        "best_iteration_mean_successes": stat(best_it[ok], np.mean),
        "time_mean_s": stat(elapsed, np.mean),
        "time_to_best_mean_s": stat(elapsed * best_it / iters, np.mean),
        "flat_runs": int(sum(_is_flat(r) for r in runs)),
    }


def _curves(runs: Sequence[Result]) -> dict:
    from .plot import band
    out = {}
    for key in ("iteration_best_cost", "mean_cost", "best_cost"):
        if all(key in r.history for r in runs):
            med, lo, hi = band(runs, key, pad_last=key == "best_cost")
            out[key] = {"median": med, "p10": lo, "p90": hi}
    return out


def _success_curve(runs: Sequence[Result], optimum: float) -> np.ndarray:
    """Fraction of runs whose best-so-far equals the optimum after each iteration."""
    rows = [[is_optimal(v, optimum) for v in r.history.get("best_cost", [])] for r in runs]
    n = max(map(len, rows), default=0)
    hit = np.zeros((len(rows), n), dtype=bool)
    for i, row in enumerate(rows):
        if row:  # a run that stopped early holds its last state to the end
            hit[i, :len(row)] = row
            hit[i, len(row):] = row[-1]
    return hit.mean(axis=0) if rows else np.empty(0)


@dataclass
class Experiment:
    """What :func:`run_paper_experiment` measured.

    Attributes
    ----------
    data : dict
        Every number (JSON-ready through :func:`antpath.result.to_json`).
    results : dict
        ``results[study][variant]`` is the list of colony Results over seeds, where
        ``study`` is ``"case1"``, ``"case2"`` or ``"case2_k0"``.
    reference : dict
        ``reference[study]`` is the exact A* Result of that study.
    """

    data: dict
    results: dict[str, dict[str, list[Result]]] = field(default_factory=dict)
    reference: dict[str, Result] = field(default_factory=dict)


def _distinct_planners(names: Sequence[str], *, none: str) -> list[str]:
    """``names`` without repeats, in order; refused (with ``none``) when empty, and when
    one is not a planner, before any planner runs."""
    names = list(dict.fromkeys(names))
    if not names:
        raise InvalidParameterError(none)
    known = planner_names()
    for n in names:
        if n not in known:
            raise InvalidParameterError(f"unknown planner {n!r}; known: {', '.join(known)}")
    return names


def check_variants(variants: Sequence[str]) -> list[str]:
    """The distinct ``variants`` in order; refused unless they are at least two colony
    presets (the experiment compares the first with the others)."""
    variants = _distinct_planners(variants, none="no variants to run")
    for v in variants:
        if v in _EXACT:
            raise InvalidParameterError(
                f"{v!r} is an exact planner; the experiment compares colony variants")
    if len(variants) < 2:
        raise InvalidParameterError(
            f"nothing to compare: the experiment compares the first variant with at least "
            f"one other, got only {variants[0]!r} (e.g. --variants "
            f"{variants[0]},{next(v for v in PAPER_VARIANTS if v != variants[0])})")
    return variants


def run_paper_experiment(*, seeds: int = 30, ants: int = 31, iterations: int = 50,
                         variants: Sequence[str] = PAPER_VARIANTS, scene: str = "lab",
                         corner: str = "strict", first_seed: int = 0,
                         progress=None) -> Experiment:
    """Run the paper's study: each variant × case × seed, plus case 2 with k = 0.

    Parameters
    ----------
    seeds : int, default 30
        Runs per variant and case, with seeds ``first_seed .. first_seed + seeds - 1``.
    ants, iterations : int, default 31 and 50
        m and M of the paper's Table 1, the same for every variant.
    variants : sequence of str, default :data:`PAPER_VARIANTS`
        Colony presets; the first is the one whose claims are checked (``paper``).
    scene : str, default "lab"
        A scene with pairs ``case1`` and ``case2``.
    corner : {"strict", "loose"}, default "strict"
    progress : antpath.progress.Progress, optional
        Advanced once per run.

    Returns
    -------
    Experiment
    """
    if seeds < 1:
        raise InvalidParameterError(f"seeds must be >= 1, got {seeds}")
    variants = check_variants(variants)
    sc = load_scene(scene)
    for case in ("case1", "case2"):
        if case not in sc.pairs:
            raise InvalidParameterError(f"scene {scene!r} has no pair {case!r}")
    progress = progress or Progress(0, enabled=False)
    # (study, pair, climb weight k, variants): case 2 again with k = 0, modified only
    studies = [("case1", "case1", 1.0, variants), ("case2", "case2", 1.0, variants),
               ("case2_k0", "case2", 0.0, [variants[0]])]
    exp = Experiment(data={})
    data = exp.data
    data["config"] = {
        "scene": scene, "seeds": seeds, "first_seed": first_seed, "ants": ants,
        "iterations": iterations, "variants": variants, "corner": corner,
        "success_rtol": SUCCESS_RTOL, "python": platform.python_version(),
    }
    data["studies"] = {}
    seed_list = list(range(first_seed, first_seed + seeds))
    for study, pair, k, study_variants in studies:
        start, goal = sc.pairs[pair]
        problem = Problem(sc.grid, start, goal, cost=CostModel(climb_weight=k), corner=corner)
        ref = AStar().solve(problem)
        if not ref.solved:
            raise InvalidParameterError(f"{study}: no path exists ({ref.status})")
        exp.reference[study] = ref
        entry = {
            "pair": pair, "climb_weight": k,
            "start": list(problem.start), "goal": list(problem.goal),
            "start_cell": sc.grid.cell_to_number(problem.start),
            "goal_cell": sc.grid.cell_to_number(problem.goal),
            "optimum": {"cost": ref.cost, "length": ref.length, "climb": ref.climb,
                        "path_cells": ref.path_cells, "flat": _is_flat(ref),
                        "max_z": _max_z(ref)},
            "variants": {},
        }
        exp.results[study] = {}
        for v in study_variants:
            planner = make_planner(v, ants=ants, iterations=iterations)
            # one discarded run first, so compiling the kernels is not timed as a run
            planner.solve(problem, seed=seed_list[0])
            runs = []
            for seed in seed_list:
                progress.set_label(f"{study} {v} seed {seed}")
                runs.append(planner.solve(problem, seed=seed,
                                          callback=progress.colony_callback()))
                progress.advance()
            exp.results[study][v] = runs
            entry["variants"][v] = {
                "description": _VARIANT_TEXT.get(v, v),
                "params": runs[0].params,
                "summary": summarise_runs(runs, ref.cost),
                "curves": _curves(runs),
                "success_curve": _success_curve(runs, ref.cost),
                "runs": [_run_record(r, ref.cost) for r in runs],
            }
        data["studies"][study] = entry
    data["claims"] = evaluate_claims(data)
    return exp


def n_runs(seeds: int, variants: Sequence[str] = PAPER_VARIANTS) -> int:
    """How many colony runs :func:`run_paper_experiment` makes."""
    return seeds * (2 * len(set(variants)) + 1)


# ------------------------------------------------------------------ the claims
def _fisher_p(a_succ: int, a_n: int, b_succ: int, b_n: int) -> float:
    """Two-sided Fisher exact test p-value for two success rates."""
    from scipy.stats import fisher_exact
    table = [[a_succ, a_n - a_succ], [b_succ, b_n - b_succ]]
    return float(fisher_exact(table)[1])


def _mwu_p(a: Sequence[float], b: Sequence[float]) -> float | None:
    """Two-sided Mann-Whitney U p-value (``None`` when either side is empty or constant)."""
    a = [x for x in a if x is not None and math.isfinite(x)]
    b = [x for x in b if x is not None and math.isfinite(x)]
    if not a or not b or len(set(a) | set(b)) < 2:
        return None
    from scipy.stats import mannwhitneyu
    return float(mannwhitneyu(a, b, alternative="two-sided").pvalue)


def _fmt_p(p) -> str:
    return "p n/a" if p is None else (f"p = {p:.2g}" if p >= 1e-4 else "p < 1e-4")


def _pct(x) -> str:
    return "n/a" if x is None else f"{100 * x:.0f}%"


def _tested(better: bool, worse: bool, p: float | None) -> str:
    """The verdict of one comparison: it counts only with a two-sided p < 0.05."""
    sig = p is not None and p < 0.05
    return "agrees" if better and sig else "disagrees" if worse and sig else "not shown"


def evaluate_claims(data: dict) -> list[dict]:
    """Compare the measurements with the paper's claims; each verdict is computed.

    A difference counts as shown when it points the paper's way and its two-sided test
    gives p < 0.05 (Fisher's exact test on success counts, Mann-Whitney U on iterations);
    a difference the test cannot tell from chance is reported as *not shown*.
    """
    variants = data["config"]["variants"]
    mod = variants[0]
    others = variants[1:]
    claims = []
    # the modified algorithm's records against each other's, case by case
    pairs = []
    for case in ("case1", "case2"):
        if case in data["studies"]:
            vs = data["studies"][case]["variants"]
            pairs += [(case, o, vs[mod], vs[o]) for o in others]

    # 1. premature convergence: the modified algorithm is trapped in suboptimal paths less
    rows = []
    for case, o, mine, theirs in pairs:
        a, b = mine["summary"], theirs["summary"]
        p = _fisher_p(a["successes"], a["runs"], b["successes"], b["runs"])
        rows.append({"case": case, "against": o, "modified": a["success_rate"],
                     "other": b["success_rate"], "p": p,
                     "verdict": _tested(a["success_rate"] > b["success_rate"],
                                        a["success_rate"] < b["success_rate"], p)})
    claims.append(_verdict(
        "premature_convergence",
        "The modified algorithm avoids premature convergence (being trapped in a local "
        "optimum) better than the traditional algorithm (§3.3, §5).",
        "share of runs that end on the exact optimum", rows,
        lambda r: f"{r['case']}: {mod} {_pct(r['modified'])} vs {r['against']} "
                  f"{_pct(r['other'])} (Fisher {_fmt_p(r['p'])})"))

    # 2. speed: the modified algorithm reaches the optimum in fewer iterations; a run
    # that never reaches it counts as M + 1 (censored), so failures are not dropped
    rows = []
    for case, o, mine, theirs in pairs:
        a_it = _iterations_to_optimum(mine["runs"])
        b_it = _iterations_to_optimum(theirs["runs"])
        p = _mwu_p(a_it, b_it)
        mean_a, mean_b = float(np.mean(a_it)), float(np.mean(b_it))
        rows.append({"case": case, "against": o, "modified": float(np.median(a_it)),
                     "other": float(np.median(b_it)), "mean_modified": mean_a,
                     "mean_other": mean_b, "p": p,
                     "verdict": _tested(mean_a < mean_b, mean_a > mean_b, p)})
    claims.append(_verdict(
        "convergence_speed",
        "The modified algorithm converges faster: it finds the optimal path in fewer "
        "iterations (§3.3: 'convergence speed is improved').",
        "iteration at which a run first holds the exact optimum (M + 1 if never), median "
        "(mean)",
        rows,
        lambda r: f"{r['case']}: {mod} {_num(r['modified'])} ({r['mean_modified']:.1f}) vs "
                  f"{r['against']} {_num(r['other'])} ({r['mean_other']:.1f}) "
                  f"(Mann-Whitney {_fmt_p(r['p'])})"))

    # 3. time: "good solution in much less time" (§5): wall time until the optimum
    rows = []
    for case, o, mine, theirs in pairs:
        a_t = _time_to_optimum(mine["runs"])
        b_t = _time_to_optimum(theirs["runs"])
        p = _mwu_p(a_t, b_t)
        ta, tb = float(np.median(a_t)), float(np.median(b_t))
        rows.append({"case": case, "against": o, "modified": ta, "other": tb, "p": p,
                     "run_modified": mine["summary"]["time_mean_s"],
                     "run_other": theirs["summary"]["time_mean_s"],
                     # "much less": at most half, and a test that tells the two apart
                     "verdict": _tested(ta <= 0.5 * tb, ta > tb, p)})
    claims.append(_verdict(
        "time",
        "The modified algorithm produces a good solution in much less time (§5).",
        "median wall time until a run first holds the exact optimum (a whole run if "
        "never; at most half counts as 'much less'), beside the mean time of a whole run",
        rows,
        lambda r: f"{r['case']}: {mod} {_ms(r['modified'])} vs {r['against']} "
                  f"{_ms(r['other'])} (Mann-Whitney {_fmt_p(r['p'])}); whole run "
                  f"{_ms(r['run_modified'])} vs {_ms(r['run_other'])}"))

    # 4. the climb weight: case 2 bypasses horizontally with k = 1, climbs with k = 0
    if "case2" in data["studies"] and "case2_k0" in data["studies"]:
        s1, s0 = data["studies"]["case2"], data["studies"]["case2_k0"]
        a1 = s1["variants"][mod]["summary"]
        a0 = s0["variants"][mod]["summary"]
        flat1 = a1["flat_runs"] / a1["runs"]
        climb0 = 1 - a0["flat_runs"] / a0["runs"]
        exact_ok = s1["optimum"]["flat"] and not s0["optimum"]["flat"]
        verdict = ("agrees" if exact_ok and flat1 >= 0.5 and climb0 >= 0.5 else
                   "disagrees" if not s1["optimum"]["flat"] or flat1 < 0.5 else "partly")
        rows = [{"case": "case2", "verdict": verdict, "flat_k1": flat1, "climb_k0": climb0,
                 "exact_flat_k1": s1["optimum"]["flat"],
                 "exact_flat_k0": s0["optimum"]["flat"]}]
        claims.append(_verdict(
            "climb_weight",
            "With the climb weight (k = 1) the UAV bypasses the obstacles horizontally; the "
            "whole path of case 2 stays at one height (Fig. 7).",
            "share of runs whose whole path stays at the start's height", rows,
            lambda r: f"case 2, {mod}: {_pct(r['flat_k1'])} of runs stay on the floor at "
                      f"k = 1; {_pct(r['climb_k0'])} climb at k = 0; the exact optimum is "
                      f"{'flat' if r['exact_flat_k1'] else 'not flat'} at k = 1 and "
                      f"{'flat' if r['exact_flat_k0'] else 'climbs'} at k = 0"))
    return claims


def _iterations_to_optimum(runs: Sequence[dict]) -> list[float]:
    """Per run: the iteration that first held the optimum, or M + 1 if none did."""
    return [float(r["best_iteration"]) if r["success"] else float(r["iterations"] + 1)
            for r in runs]


def _time_to_optimum(runs: Sequence[dict]) -> list[float]:
    """Per run: wall time until the optimum was first held (pro rata of the iterations),
    or the whole run's time if it never was."""
    return [r["elapsed_s"] * r["best_iteration"] / r["iterations"] if r["success"]
            else r["elapsed_s"] for r in runs]


def _num(x) -> str:
    return "n/a" if x is None else f"{x:g}"


def _ms(x) -> str:
    return "n/a" if x is None else f"{1000 * x:.1f} ms"


def _verdict(key: str, claim: str, measure: str, rows: list[dict],
             line: Callable[[dict], str]) -> dict:
    verdicts = {r["verdict"] for r in rows}
    if verdicts == {"agrees"}:
        overall = "agrees"
    elif verdicts & {"agrees", "partly"}:  # some support, not everywhere
        overall = "partly"
    elif "disagrees" in verdicts:  # nothing supports it and something contradicts it
        overall = "disagrees"
    else:
        overall = "not shown"
    return {"key": key, "claim": claim, "measure": measure, "verdict": overall,
            "rows": rows, "evidence": [f"{line(r)}: {r['verdict']}" for r in rows]}


# ------------------------------------------------------------------ the report
_STUDY_TITLE = {"case1": "Case 1", "case2": "Case 2", "case2_k0": "Case 2 with k = 0"}


def _fmt(x, nd: int = 4) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    if isinstance(x, float):
        return f"{x:.{nd}f}"
    return str(x)


def _summary_table(entry: dict) -> list[str]:
    lines = ["| algorithm | success (found W*) | best W | mean W | worst W | mean gap | "
             "iteration of best, median (mean) | same, successful runs | mean time / run | "
             "paths at one height |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for v, rec in entry["variants"].items():
        s = rec["summary"]
        lines.append(
            f"| `{v}` | {s['successes']}/{s['runs']} ({_pct(s['success_rate'])}) | "
            f"{_fmt(s['best_cost'])} | {_fmt(s['mean_cost'])} | {_fmt(s['worst_cost'])} | "
            f"{_fmt(s['mean_gap_pct'], 2)}% | {_fmt(s['best_iteration_median'], 1)} "
            f"({_fmt(s['best_iteration_mean'], 1)}) | "
            f"{_fmt(s['best_iteration_median_successes'], 1)} "
            f"({_fmt(s['best_iteration_mean_successes'], 1)}) | "
            f"{_ms(s['time_mean_s'])} | {s['flat_runs']}/{s['runs']} |")
    return lines


def _params_table(data: dict) -> list[str]:
    first = next(iter(data["studies"].values()))
    keys = ["ants", "iterations", "alpha", "beta", "rho", "q", "q0", "xi", "depositors",
            "local_update", "bounds"]
    variants = list(first["variants"])
    params = {v: first["variants"][v]["params"] for v in variants}
    lines = ["| parameter | " + " | ".join(f"`{v}`" for v in variants) + " |",
             "|---|" + "---|" * len(variants)]
    for k in keys:
        if not any(k in params[v] for v in variants):
            continue
        lines.append(f"| {k} | " + " | ".join(_fmt(params[v].get(k), 3) for v in variants)
                     + " |")
    return lines


#: how many figures :func:`write_report` draws
N_FIGURES = 12


def _figures(exp: Experiment, out: Path, formats: Sequence[str],
             progress=None) -> tuple[dict[str, str], list[Path]]:
    """Draw and save every figure: ``({name: file the report links}, files written)``."""
    from .plot import (
        plot_convergence,
        plot_convergence_band,
        plot_path_3d,
        plot_paths,
        plot_success_curve,
        plot_top_view,
        save_figure,
    )
    figs: dict[str, str] = {}
    files: list[Path] = []
    variants = exp.data["config"]["variants"]
    mod = variants[0]

    def save(name, fig):
        files.extend(save_figure(fig, out / name, formats))
        figs[name] = f"{name}.png" if "png" in formats else f"{name}.{formats[0]}"
        if progress is not None:
            progress.advance()

    for study in ("case1", "case2"):
        ref = exp.reference[study]
        runs = exp.results[study]
        title = _STUDY_TITLE[study]
        best_runs = [min(runs[v], key=lambda r: (r.cost if r.solved else math.inf, r.seed))
                     for v in variants]
        # the paper's three figures, for the modified algorithm's first seed
        first = runs[mod][0]
        save(f"{study}_path3d", plot_path_3d(
            first, title=f"{title}: {mod} path, seed {first.seed}"))
        save(f"{study}_convergence_seed{first.seed}", plot_convergence(
            first, optimum=ref.cost, title=f"{title}: {mod}, seed {first.seed}"))
        save(f"{study}_convergence_band", plot_convergence_band(
            {v: runs[v] for v in variants}, optimum=ref.cost,
            title=f"{title}: cost per iteration over {len(runs[mod])} seeds "
                  f"(median, 10-90 percentile band)"))
        save(f"{study}_success", plot_success_curve(
            {v: exp.data["studies"][study]["variants"][v]["success_curve"] for v in variants},
            title=f"{title}: share of {len(runs[mod])} runs holding W* = {ref.cost:.3f}"))
        save(f"{study}_paths", plot_paths(
            [ref, *best_runs], labels=["astar (exact)", *[f"{v} best" for v in variants]],
            title=f"{title}: the exact optimum and each algorithm's best run"))
    # case 2: k = 1 against k = 0
    k1, k0 = exp.reference["case2"], exp.reference["case2_k0"]
    c1 = exp.results["case2"][mod][0]
    c0 = exp.results["case2_k0"][mod][0]
    labels = ["astar k=1", f"{mod} k=1 seed {c1.seed}", "astar k=0", f"{mod} k=0 seed {c0.seed}"]
    save("case2_climb_weight_top", plot_top_view(
        [k1, c1, k0, c0], labels=labels,
        title="Case 2: climb weight k = 1 against k = 0 (top view, cf. paper Fig. 7)"))
    save("case2_climb_weight_3d", plot_paths(
        [k1, c1, k0, c0], labels=labels, title="Case 2: climb weight k = 1 against k = 0"))
    return figs, files


def write_report(exp: Experiment, out, *, formats: Sequence[str] = ("png", "svg"),
                 json_name: str = "results.json", report_name: str = "report.md",
                 progress=None) -> list[Path]:
    """Write the figures, ``results.json`` (every number) and ``report.md`` into ``out``.

    Each file is written whole or not at all; ``progress`` (optional) is advanced once per
    figure (:data:`N_FIGURES`).  Returns the paths written.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    figs, files = _figures(exp, out, formats, progress)
    data = exp.data
    data["figures"] = figs
    json_file = write_text_atomic(out / json_name, to_json(data))
    report = write_text_atomic(out / report_name, report_markdown(data, json_name=json_name))
    return [report, json_file, *files]


def report_markdown(data: dict, *, json_name: str = "results.json") -> str:
    """The Markdown report of an experiment's ``data`` (figures referenced by name)."""
    cfg = data["config"]
    figs = data.get("figures", {})
    mod = cfg["variants"][0]
    L = [f"# The paper's experiment, measured ({cfg['scene']}, {cfg['seeds']} seeds)", ""]
    L += [f"Every number below was measured by `antpath experiment paper --seeds "
          f"{cfg['seeds']}` and is in [`{json_name}`]({json_name}). Each algorithm runs "
          f"m = {cfg['ants']} ants for M = {cfg['iterations']} iterations, seeds "
          f"{cfg['first_seed']}..{cfg['first_seed'] + cfg['seeds'] - 1}, on the "
          f"`{cfg['scene']}` scene under the {cfg['corner']} corner rule. A run *succeeds* "
          f"when its best W equals the exact A* optimum W* within a relative "
          f"{cfg['success_rtol']:g}.", ""]
    L += ["The `lab` map is our reconstruction (the paper's Fig. 2 is not in its text, see "
          "`docs/lab.md`), and the paper reports no numbers, only single-run figures; so "
          "what can be checked are its qualitative claims, below.", ""]
    L += ["## The paper's claims against our measurements", ""]
    L += ["| claim | measured by | verdict |", "|---|---|---|"]
    for c in data["claims"]:
        L.append(f"| {c['claim']} | {c['measure']} | **{c['verdict']}** |")
    L.append("")
    for c in data["claims"]:
        L.append(f"- **{c['key']}: {c['verdict']}.** " + "; ".join(c["evidence"]) + ".")
    L += ["", "In plain words:", ""]
    for c in data["claims"]:
        groups: dict[str, list[str]] = {}
        for r in c["rows"]:
            where = r["case"] + (f" against `{r['against']}`" if "against" in r else "")
            groups.setdefault(r["verdict"], []).append(where)
        parts = [f"{verdict} in {', '.join(ws)}" for verdict, ws in groups.items()]
        L.append(f"- *{c['claim']}* Our measurements: " + "; ".join(parts) + ".")
    L += ["", "A difference counts as shown only when it points the paper's way and a "
          "two-sided test gives p < 0.05 (Fisher's exact test for success counts, "
          "Mann-Whitney U for iterations); *not shown* means the measurements cannot tell "
          "the algorithms apart, *disagrees* that they point the other way.", ""]
    L += ["## Algorithms and parameters", ""]
    for v in cfg["variants"]:
        L.append(f"- `{v}`: {_VARIANT_TEXT.get(v, v)}")
    L.append("")
    L += _params_table(data)
    L.append("")
    for study, entry in data["studies"].items():
        opt = entry["optimum"]
        L += [f"## {_STUDY_TITLE.get(study, study)}: cell {entry['start_cell']} → "
              f"{entry['goal_cell']}, k = {entry['climb_weight']:g}", ""]
        L += [f"Exact optimum (A*): W* = {opt['cost']:.4f} (L = {opt['length']:.4f} m, "
              f"h = {opt['climb']:.4f} m), highest level z = {opt['max_z']}, cells "
              f"{' '.join(map(str, opt['path_cells']))}.", ""]
        L += _summary_table(entry)
        L.append("")
        for key, text in ((f"{study}_success", "share of runs holding the optimum"),
                          (f"{study}_convergence_band", "convergence over seeds"),
                          (f"{study}_paths", "paths"),
                          (f"{study}_path3d", f"{mod} path in 3D (paper Fig. 4)"),
                          (f"{study}_convergence_seed{cfg['first_seed']}",
                           f"{mod}, one run: iteration-best and mean cost (paper Figs. "
                           f"5-6)")):
            if key in figs:
                L += [f"![{text}]({figs[key]})", ""]
    L += ["## Case 2: what the climb weight does", ""]
    s1, s0 = data["studies"].get("case2"), data["studies"].get("case2_k0")
    if s1 and s0:
        a1, a0 = s1["variants"][mod]["summary"], s0["variants"][mod]["summary"]
        L += [f"- k = 1: exact optimum W* = {s1['optimum']['cost']:.4f}, "
              f"{'stays at one height' if s1['optimum']['flat'] else 'changes height'} "
              f"(highest z = {s1['optimum']['max_z']}); `{mod}` keeps to one height in "
              f"{a1['flat_runs']}/{a1['runs']} runs.",
              f"- k = 0: exact optimum W* = {s0['optimum']['cost']:.4f} (L = "
              f"{s0['optimum']['length']:.4f} m), "
              f"{'stays at one height' if s0['optimum']['flat'] else 'climbs'} "
              f"(highest z = {s0['optimum']['max_z']}); `{mod}` climbs in "
              f"{a0['runs'] - a0['flat_runs']}/{a0['runs']} runs and finds W* in "
              f"{a0['successes']}/{a0['runs']}.", ""]
    for key, text in (("case2_climb_weight_top", "k = 1 against k = 0, top view"),
                      ("case2_climb_weight_3d", "k = 1 against k = 0")):
        if key in figs:
            L += [f"![{text}]({figs[key]})", ""]
    return "\n".join(L)


# ------------------------------------------------------------------ compare
def compare(problem: Problem, planners: Sequence[str], *, seed: int = 0,
            params: dict | None = None, progress=None,
            warm_up: Callable | None = None) -> list[Result]:
    """Run each planner in ``planners`` once on ``problem`` with ``seed``.

    ``params`` (e.g. ``{"ants": 31, "iterations": 50}``) go to the colony planners only.
    ``warm_up(planner, problem)``, when given (the CLI passes :func:`antpath.cli.warm_up`),
    is called before each timed run, so that compiling or loading a planner's kernels is
    not counted in its time.
    """
    names = _distinct_planners(planners, none="no planners to compare")
    progress = progress or Progress(0, enabled=False)
    out = []
    for n in names:
        planner = make_planner(n, **({} if n in _EXACT else dict(params or {})))
        progress.set_label(n)
        if warm_up is not None:
            warm_up(planner, problem)
        out.append(planner.solve(problem, seed=seed, callback=progress.colony_callback()))
        progress.advance()
    return out


def compare_rows(results: Sequence[Result], optimum: float | None) -> list[dict]:
    """One plain row per result: status, W, L, h, cells, gap to W*, iterations, time."""
    rows = []
    for r in results:
        rows.append({
            "planner": r.planner, "status": r.status, "cost": r.cost, "length": r.length,
            "climb": r.climb, "cells": len(r.path),
            "optimal": is_optimal(r.cost, optimum) if optimum is not None else None,
            "gap_pct": ((r.cost - optimum) / optimum * 100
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
        body.append([r["planner"], r["status"], _fmt(r["cost"]), _fmt(r["length"]),
                     _fmt(r["climb"]), str(r["cells"]), gap,
                     "–" if r["best_iteration"] is None else str(r["best_iteration"]),
                     _ms(r["elapsed_s"])])
    if markdown:
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        lines += ["| " + " | ".join(b) + " |" for b in body]
        return "\n".join(lines)
    widths = [max(len(x) for x in col) for col in zip(head, *body, strict=True)]
    fmt = "  ".join(f"{{:<{w}}}" for w in widths)
    return "\n".join(fmt.format(*row).rstrip() for row in [head, *body])


def write_compare(results: Sequence[Result], rows: Sequence[dict], out, *,
                  optimum: float | None = None,
                  formats: Sequence[str] = ("png", "svg")) -> list[Path]:
    """Write ``compare.md``, ``compare.json`` and the figures of a comparison into ``out``.

    ``optimum``, the exact W* the rows were measured against, is drawn on the convergence
    figure.
    """
    from .plot import plot_convergence, plot_paths, save_figure
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = save_figure(plot_paths(list(results)), out / "compare_paths", formats)
    colony = [r for r in results if r.history.get("iteration_best_cost") is not None]
    if colony:
        written += save_figure(plot_convergence(colony, optimum=optimum),
                               out / "compare_convergence", formats)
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
