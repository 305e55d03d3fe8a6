"""The visibility term of the transition rule: ``eta_j**beta`` with ``eta_j = 1 / d(j, goal)``
(paper eq. 4), tabulated by squared cell distance for the colony's kernel."""

from __future__ import annotations

import numpy as np

from ..space import Space

__all__ = ["eta_pow_table", "visibility_table", "space_visibility"]


def _log_eta(shape, cell_size: float) -> np.ndarray:
    """``log d`` in metres for every squared cell distance ``d2`` a grid of ``shape`` holds."""
    d2max = sum((int(s) - 1) ** 2 for s in shape)
    with np.errstate(divide="ignore"):
        return np.log(cell_size * np.sqrt(np.arange(d2max + 1, dtype=np.float64)))


def _eta_table(logd: np.ndarray, beta: float, log: bool) -> np.ndarray:
    with np.errstate(invalid="ignore"):  # d = 0 (index 0) with beta = 0; overwritten below
        table = -beta * logd if log else np.exp(-beta * logd)
    table[0] = np.inf  # never read: the goal itself is taken, not weighed
    return table


def eta_pow_table(shape, cell_size: float, beta: float, *, log: bool = False) -> np.ndarray:
    """``eta**beta = d**-beta`` (paper eq. 4) for every squared cell distance in the grid.

    With ``log`` the table holds ``-beta * log(d)`` for the kernel's log-space weighing.
    """
    return _eta_table(_log_eta(shape, cell_size), beta, log)


def visibility_table(shape, cell_size: float, alpha: float, beta: float):
    """The eta table the colony's kernel needs, and whether it is in log space.

    Log space is chosen when ``tau**alpha * eta**beta`` could leave float range.
    """
    logd = _log_eta(tuple(int(s) for s in shape), float(cell_size))
    span = beta * float(np.abs(logd[1:]).max()) if logd.size > 1 else 0.0
    log = span > 300 or alpha > 20
    return _eta_table(logd, float(beta), log), log


def space_visibility(space: Space, alpha: float, beta: float):
    """:func:`visibility_table` for ``space``'s map, kept with the space so that every run
    and every query on the map shares it (on Moving AI Complex it holds 195 k values:
    building it took most of a run's set-up)."""
    alpha, beta = float(alpha), float(beta)
    return space.derived(("visibility", alpha, beta), lambda: visibility_table(
        space.grid.shape, space.grid.cell_size, alpha, beta))
