"""The paper experiment's report: ``report.md``, ``results.json`` and its figures."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

from ..io.atomic import make_folders, write_text_atomic
from ..result import to_json
from .paper import VARIANT_TEXT, Experiment
from .text import fmt, fmt_ms, fmt_pct

__all__ = ["N_FIGURES", "report_markdown", "write_report"]

_STUDY_TITLE = {"case1": "Case 1", "case2": "Case 2", "case2_k0": "Case 2 with k = 0"}


def _summary_table(entry: dict) -> list[str]:
    lines = ["| algorithm | success (found W*) | best W | mean W | worst W | mean gap | "
             "iteration of best, median (mean) | same, successful runs | mean time / run | "
             "paths at one height |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for v, rec in entry["variants"].items():
        s = rec["summary"]
        lines.append(
            f"| `{v}` | {s['successes']}/{s['runs']} ({fmt_pct(s['success_rate'])}) | "
            f"{fmt(s['best_cost'])} | {fmt(s['mean_cost'])} | {fmt(s['worst_cost'])} | "
            f"{fmt(s['mean_gap_pct'], 2)}% | {fmt(s['best_iteration_median'], 1)} "
            f"({fmt(s['best_iteration_mean'], 1)}) | "
            f"{fmt(s['best_iteration_median_successes'], 1)} "
            f"({fmt(s['best_iteration_mean_successes'], 1)}) | "
            f"{fmt_ms(s['time_mean_s'])} | {s['flat_runs']}/{s['runs']} |")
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
        lines.append(f"| {k} | " + " | ".join(fmt(params[v].get(k), 3) for v in variants)
                     + " |")
    return lines


#: how many figures :func:`write_report` draws
N_FIGURES = 12


def _figures(exp: Experiment, out: Path, formats: Sequence[str],
             progress=None) -> tuple[dict[str, str], list[Path]]:
    """Draw and save every figure: ``({name: file the report links}, files written)``."""
    from ..viz.plot import (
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
    out = make_folders(out)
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
        L.append(f"- `{v}`: {VARIANT_TEXT.get(v, v)}")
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
