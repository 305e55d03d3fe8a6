"""Figures of a study, from plain arrays: the gap distribution (ECDF), time against gap,
and a heatmap over a two-axis parameter grid.  They know nothing of the study's table;
:mod:`antpath.study.summary` hands them numbers."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure

from ..errors import InvalidParameterError
from .style import path_color

__all__ = ["plot_gap_ecdf", "plot_grid_heatmap", "plot_time_vs_gap"]


def _gap_axis(ax, axis: str) -> None:
    """Gaps span 0 to hundreds of percent: linear up to 1 %, logarithmic beyond."""
    if axis == "x":
        ax.set_xscale("symlog", linthresh=1.0)
        ax.set_xlim(left=-0.05)
    else:
        ax.set_yscale("symlog", linthresh=1.0)
        ax.set_ylim(bottom=-0.05)


def plot_gap_ecdf(gaps: Mapping[str, Sequence[float]], *, title: str | None = None,
                  figsize=(6.5, 4.2)) -> Figure:
    """Empirical distribution of the gap to the optimum, one step line per label.

    Parameters
    ----------
    gaps : mapping of label to sequence of float
        Relative gaps ``cost / optimum - 1`` of the solved runs (``nan`` ignored).
    """
    if not gaps:
        raise InvalidParameterError("no gaps to plot")
    fig = Figure(figsize=figsize, layout="constrained")
    ax = fig.add_subplot()
    for i, (name, g) in enumerate(gaps.items()):
        g = np.sort(100 * np.asarray(g, dtype=float)[np.isfinite(g)])
        if not g.size:
            continue
        share = np.arange(1, g.size + 1) / g.size
        ax.step(np.r_[0.0, g], 100 * np.r_[0.0, share], where="post", lw=1.6,
                color=path_color(i), gid=f"ecdf:{name}", label=f"{name} (n = {g.size})")
    _gap_axis(ax, "x")
    ax.set_ylim(-2, 102)
    ax.set_xlabel("gap to the exact optimum (%), cost / optimum - 1")
    ax.set_ylabel("runs with at most this gap (%)")
    ax.grid(True, lw=0.4, alpha=0.6)
    ax.legend(fontsize=7)
    ax.set_title(title or "gap to the exact optimum")
    return fig


def plot_time_vs_gap(points: Mapping[str, tuple[Sequence[float], Sequence[float]]], *,
                     title: str | None = None, figsize=(6.5, 4.2)) -> Figure:
    """Each run's wall time against its gap, one colour per label.

    Parameters
    ----------
    points : mapping of label to (times in seconds, relative gaps)
    """
    if not points:
        raise InvalidParameterError("no points to plot")
    fig = Figure(figsize=figsize, layout="constrained")
    ax = fig.add_subplot()
    for i, (name, (t, g)) in enumerate(points.items()):
        t, g = np.asarray(t, dtype=float), 100 * np.asarray(g, dtype=float)
        ok = np.isfinite(t) & np.isfinite(g) & (t > 0)
        ax.scatter(t[ok], g[ok], s=10, alpha=0.6, color=path_color(i), gid=f"runs:{name}",
                   label=name, edgecolors="none")
    ax.set_xscale("log")
    _gap_axis(ax, "y")
    ax.set_xlabel("wall time of the run (s)")
    ax.set_ylabel("gap to the exact optimum (%)")
    ax.grid(True, lw=0.4, alpha=0.6)
    ax.legend(fontsize=7)
    ax.set_title(title or "time against gap, one point per run")
    return fig


def plot_grid_heatmap(values, rows: Sequence, cols: Sequence, *, row_name: str,
                      col_name: str, title: str | None = None, label: str = "success (%)",
                      scale: float = 100.0, figsize=(6.0, 4.6)) -> Figure:
    """A heatmap over a grid of two parameters, each cell written out.

    Parameters
    ----------
    values : array (len(rows), len(cols))
        One number per setting (``nan``: not measured), e.g. success rates 0..1.
    rows, cols : sequences
        The values of the two parameters.
    scale : float
        Factor for the numbers shown (100 shows a share as a percentage).
    """
    v = np.asarray(values, dtype=float) * scale
    if v.shape != (len(rows), len(cols)):
        raise InvalidParameterError(f"values must be {len(rows)} x {len(cols)}, got "
                                    f"{v.shape}")
    fig = Figure(figsize=figsize, layout="constrained")
    ax = fig.add_subplot()
    im = ax.imshow(v, cmap="viridis", origin="lower", aspect="auto", gid="heatmap")
    ax.set_xticks(range(len(cols)), [str(c) for c in cols])
    ax.set_yticks(range(len(rows)), [str(r) for r in rows])
    ax.set_xlabel(col_name)
    ax.set_ylabel(row_name)
    finite = v[np.isfinite(v)]
    mid = (finite.min() + finite.max()) / 2 if finite.size else 0.0
    for i in range(v.shape[0]):
        for j in range(v.shape[1]):
            if np.isfinite(v[i, j]):
                ax.text(j, i, f"{v[i, j]:.0f}", ha="center", va="center", fontsize=8,
                        color="white" if v[i, j] < mid else "black")
    fig.colorbar(im, ax=ax, label=label)
    ax.set_title(title or f"{label} over {row_name} × {col_name}")
    return fig
