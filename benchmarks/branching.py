"""Calibration of the MAX-MIN ``branching`` (and ``p_best``) of the ``paper`` preset.

The paper gives no tau_min; we take Stützle & Hoos' formula, whose ``avg`` (our
``branching``) and ``p_best`` are free.  This prints, for each pair, how many of 100 seeds
reach the exact A* optimum on the lab's two cases with everything else at Table 1.

    .venv/bin/python benchmarks/branching.py [--seeds N]
"""

from __future__ import annotations

import argparse
import itertools
import math

import antpath as ap
from antpath.colony import preset


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=100)
    args = parser.parse_args()
    scene = ap.io.load_scene("lab")
    cases = []
    for name in ("case1", "case2"):
        problem = ap.Problem(scene.grid, *scene.pairs[name])
        cases.append((name, problem, ap.AStar().solve(problem).cost))
    print(f"| p_best | branching | {' | '.join(c[0] for c in cases)} |")
    print("|---|---|" + "---|" * len(cases))
    for p_best, branching in itertools.product((0.005, 0.05, 0.2), (5.0, 13.0)):
        hits = []
        for _, problem, opt in cases:
            colony = preset("paper", p_best=p_best, branching=branching)
            hits.append(sum(math.isclose(colony.solve(problem, seed=s).cost, opt, rel_tol=1e-9)
                            for s in range(args.seeds)))
        print(f"| {p_best:g} | {branching:g} | "
              + " | ".join(f"{h}/{args.seeds}" for h in hits) + " |")


if __name__ == "__main__":
    main()
