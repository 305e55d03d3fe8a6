"""The paper's claims, checked against the measurements with two-sided tests.

Each verdict is computed: a difference counts as shown when it points the paper's way and
its test gives p < 0.05 (Fisher's exact test on success counts, Mann-Whitney U on
iterations and times).  SciPy loads only when a verdict is computed.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from .text import fmt_ms, fmt_num, fmt_p, fmt_pct

__all__ = ["evaluate_claims"]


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
    # the modified algorithm's records against each other's, case by case
    pairs = []
    for case in ("case1", "case2"):
        if case in data["studies"]:
            vs = data["studies"][case]["variants"]
            pairs += [(case, o, vs[mod], vs[o]) for o in others]
    claims = [_premature_convergence(pairs, mod), _convergence_speed(pairs, mod),
              _time_claim(pairs, mod)]
    if "case2" in data["studies"] and "case2_k0" in data["studies"]:
        claims.append(_climb_weight_claim(data["studies"], mod))
    return claims


def _premature_convergence(pairs: list, mod: str) -> dict:
    """Claim 1: the modified algorithm is trapped in suboptimal paths less often."""
    rows = []
    for case, o, mine, theirs in pairs:
        a, b = mine["summary"], theirs["summary"]
        p = _fisher_p(a["successes"], a["runs"], b["successes"], b["runs"])
        rows.append({"case": case, "against": o, "modified": a["success_rate"],
                     "other": b["success_rate"], "p": p,
                     "verdict": _tested(a["success_rate"] > b["success_rate"],
                                        a["success_rate"] < b["success_rate"], p)})
    return _verdict(
        "premature_convergence",
        "The modified algorithm avoids premature convergence (being trapped in a local "
        "optimum) better than the traditional algorithm (§3.3, §5).",
        "share of runs that end on the exact optimum", rows,
        lambda r: f"{r['case']}: {mod} {fmt_pct(r['modified'])} vs {r['against']} "
                  f"{fmt_pct(r['other'])} (Fisher {fmt_p(r['p'])})")


def _convergence_speed(pairs: list, mod: str) -> dict:
    """Claim 2: the modified algorithm reaches the optimum in fewer iterations; a run that
    never reaches it counts as M + 1 (censored), so failures are not dropped."""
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
    return _verdict(
        "convergence_speed",
        "The modified algorithm converges faster: it finds the optimal path in fewer "
        "iterations (§3.3: 'convergence speed is improved').",
        "iteration at which a run first holds the exact optimum (M + 1 if never), median "
        "(mean)",
        rows,
        lambda r: f"{r['case']}: {mod} {fmt_num(r['modified'])} ({r['mean_modified']:.1f}) vs "
                  f"{r['against']} {fmt_num(r['other'])} ({r['mean_other']:.1f}) "
                  f"(Mann-Whitney {fmt_p(r['p'])})")


def _time_claim(pairs: list, mod: str) -> dict:
    """Claim 3: "good solution in much less time" (§5): wall time until the optimum."""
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
    return _verdict(
        "time",
        "The modified algorithm produces a good solution in much less time (§5).",
        "median wall time until a run first holds the exact optimum (a whole run if "
        "never; at most half counts as 'much less'), beside the mean time of a whole run",
        rows,
        lambda r: f"{r['case']}: {mod} {fmt_ms(r['modified'])} vs {r['against']} "
                  f"{fmt_ms(r['other'])} (Mann-Whitney {fmt_p(r['p'])}); whole run "
                  f"{fmt_ms(r['run_modified'])} vs {fmt_ms(r['run_other'])}")


def _climb_weight_claim(studies: dict, mod: str) -> dict:
    """Claim 4, the climb weight: case 2 bypasses horizontally with k = 1, climbs with
    k = 0."""
    s1, s0 = studies["case2"], studies["case2_k0"]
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
    return _verdict(
        "climb_weight",
        "With the climb weight (k = 1) the UAV bypasses the obstacles horizontally; the "
        "whole path of case 2 stays at one height (Fig. 7).",
        "share of runs whose whole path stays at the start's height", rows,
        lambda r: f"case 2, {mod}: {fmt_pct(r['flat_k1'])} of runs stay on the floor at "
                  f"k = 1; {fmt_pct(r['climb_k0'])} climb at k = 0; the exact optimum is "
                  f"{'flat' if r['exact_flat_k1'] else 'not flat'} at k = 1 and "
                  f"{'flat' if r['exact_flat_k0'] else 'climbs'} at k = 0")


def _iterations_to_optimum(runs: Sequence[dict]) -> list[float]:
    """Per run: the iteration that first held the optimum, or M + 1 if none did."""
    return [float(r["best_iteration"]) if r["success"] else float(r["iterations"] + 1)
            for r in runs]


def _time_to_optimum(runs: Sequence[dict]) -> list[float]:
    """Per run: wall time until the optimum was first held (pro rata of the iterations),
    or the whole run's time if it never was."""
    return [r["elapsed_s"] * r["best_iteration"] / r["iterations"] if r["success"]
            else r["elapsed_s"] for r in runs]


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
