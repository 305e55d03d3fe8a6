"""The rules both colonies share, compiled once: the MAX-MIN bounds and the stop rule.

The path colony evaluates them inside its compiled run (:mod:`.run`), the tour colony and
the rule objects (:class:`antpath.colony.rules.MaxMinBounds`,
:class:`antpath.colony.rules.StopRule`) call these same compiled functions from Python, so
every side computes the same numbers by the same compiled operations (the run inlines
them: they are a few floating-point operations, not worth a compilation of their own).
"""

from __future__ import annotations

from numba import njit

#: :func:`stop_code`'s answers: go on, the target cost is met, patience ran out
GO_ON, STOP_TARGET_COST, STOP_PATIENCE = 0, 1, 2
#: the stop reason recorded in a result, by :func:`stop_code`'s answer
STOP_REASONS = ("", "target_cost", "patience")


@njit(cache=True, inline="always")
def tau_max_of(q, persistence, best_cost):
    """The MAX-MIN upper bound ``tau_max = Q / ((1 - ρ) W_best)`` (Stützle & Hoos 2000;
    paper sec. 3.3): the limit of an edge reinforced by ``Q / W_best`` every iteration under
    persistence ρ (eq. 7)."""
    return q / ((1.0 - persistence) * best_cost)


@njit(cache=True, inline="always")
def tau_min_of(tau_max, p_best, branching, n_moves):
    """The MAX-MIN lower bound ``tau_max (1 - p_best**(1/n)) / ((avg - 1) p_best**(1/n))``,
    at most ``tau_max``: ``n`` the moves of the best tour (at least 1), ``avg`` the mean
    choices at a decision (``branching``)."""
    root = p_best ** (1.0 / max(n_moves, 1))
    return min(tau_max, tau_max * (1.0 - root) / ((branching - 1.0) * root))


@njit(cache=True, inline="always")
def stop_code(best_cost, since_improved, target_cost, patience):
    """The stop rule after an iteration: :data:`STOP_TARGET_COST` once the best cost is at
    most ``target_cost`` (``-inf``: no target), :data:`STOP_PATIENCE` after ``patience``
    iterations without improvement (0: no patience), else :data:`GO_ON`."""
    if best_cost <= target_cost:
        return STOP_TARGET_COST
    if patience > 0 and since_improved >= patience:
        return STOP_PATIENCE
    return GO_ON
