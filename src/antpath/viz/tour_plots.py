"""Figures of an inspection tour: the flight with its stops numbered in visiting order.

Like the rest of :mod:`antpath.viz`, these take plain data -- the flight as a
:class:`~antpath.result.Result` and the stops as cells -- and know nothing of how the tour
was planned.  Artists carry ``gid`` labels: ``"obstacles"``, ``"flight"``, ``"stops"``,
``"stop:<k>"`` (the label of the k-th stop), ``"best_cost"``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..result import Result
from .plot import MAX_VOXELS, draw_obstacles_3d, draw_top, save_figure, set_equal_3d
from .style import (
    DEFAULT_FIGURE_FORMATS,
    OBSTACLE_COLOR,
    OBSTACLE_EDGE_COLOR,
    TOUR_FIGURES,
    path_color,
)

__all__ = ["plot_tour", "plot_tour_convergence", "save_tour_figures"]


#: grids with more cells than this draw their (few) obstacles face by face: matplotlib's
#: ``voxels`` walks every cell of the grid in Python (a minute on Moving AI's Simple, 1.5 M
#: cells of which 512 are occupied); maps with many obstacles are decimated as ``plan``'s
#: big-map figures are (:func:`antpath.viz.plot.draw_obstacles_3d`)
VOXELS_MAX_CELLS = 200_000
_FACES = [  # (axis, side): the 4 corners of the face of a unit cube, in cell units
    (np.array([[0, 0, 0], [0, 1, 0], [0, 1, 1], [0, 0, 1]]), (-1, 0, 0)),
    (np.array([[1, 0, 0], [1, 1, 0], [1, 1, 1], [1, 0, 1]]), (1, 0, 0)),
    (np.array([[0, 0, 0], [1, 0, 0], [1, 0, 1], [0, 0, 1]]), (0, -1, 0)),
    (np.array([[0, 1, 0], [1, 1, 0], [1, 1, 1], [0, 1, 1]]), (0, 1, 0)),
    (np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]), (0, 0, -1)),
    (np.array([[0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]]), (0, 0, 1)),
]
_SHADE = (0.78, 0.78, 0.88, 0.88, 0.7, 1.0)   # faces lit from above, as voxels() shades


def _draw_obstacles(ax, grid, alpha: float) -> None:
    """The obstacles in 3D: every visible cube face (few obstacles on a big grid), else
    ``plan``'s drawing (cubes on small grids, a decimated surface on big maps)."""
    occ = grid.occupancy
    n_occ = int(np.count_nonzero(occ))
    if n_occ == 0 or occ.size <= VOXELS_MAX_CELLS or n_occ > MAX_VOXELS:
        draw_obstacles_3d(ax, grid, alpha)
        return
    from matplotlib.colors import to_rgb
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection
    cells = np.argwhere(occ)
    pad = np.pad(occ, 1, constant_values=False)
    quads, colors = [], []
    base = np.array(to_rgb(OBSTACLE_COLOR))
    for (corners, (dx, dy, dz)), shade in zip(_FACES, _SHADE, strict=True):
        nb = pad[cells[:, 0] + 1 + dx, cells[:, 1] + 1 + dy, cells[:, 2] + 1 + dz]
        seen = cells[~nb]
        if len(seen):
            quads.append(seen[:, None, :] + corners[None, :, :])
            colors += [(*(base * shade), alpha)] * len(seen)
    q = np.concatenate(quads).astype(float)
    q = grid.origin[None, None, :] + q * grid.cell_size
    poly = Poly3DCollection(q, facecolors=colors, edgecolors=OBSTACLE_EDGE_COLOR,
                            linewidths=0.3)
    poly.set_gid("obstacles")
    ax.add_collection3d(poly)


def _stops_m(flight: Result, stops) -> np.ndarray:
    return flight.problem.grid.cell_to_world(np.asarray(stops).reshape(-1, 3)).reshape(-1, 3)


def plot_tour(flight: Result, stops, labels: Sequence[str], *, title: str | None = None,
              figsize=(13.0, 6.5), elev: float = 28.0, azim: float = -62.0) -> Figure:
    """The flight in 3D beside its top view, each stop marked with its label.

    Parameters
    ----------
    flight : Result
        The whole flight (one path through every stop).
    stops : (k, 3) cells
        Where the flight stops, in visiting order.
    labels : sequence of str
        One label per stop, e.g. ``"1: wp 4"``: the top view shows it whole, the 3D view
        the part before ``": "`` (the visiting number).
    """
    grid = flight.problem.grid
    pts = _stops_m(flight, stops)
    labels = [str(s) for s in labels]
    fig = Figure(figsize=figsize, layout="constrained")
    # the constrained layout does not see a 3D axes' z label: room between the two views
    # keeps it off the top view's y label
    fig.get_layout_engine().set(wspace=0.12)
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    ax2 = fig.add_subplot(1, 2, 2)
    _draw_obstacles(ax3, grid, 0.25)
    draw_top(ax2, grid)
    p = flight.path_m
    color = path_color(0)
    label = f"W = {flight.cost:.2f} (L = {flight.length:.2f} m, h = {flight.climb:.2f} m)"
    ax3.plot(p[:, 0], p[:, 1], p[:, 2], "-", color=color, lw=2.0, gid="flight", label=label)
    ax2.plot(p[:, 0], p[:, 1], "-", color=color, lw=1.8, gid="flight", label=label)
    # labels on a pale box, so that they stay readable over obstacles, lines and each other
    box = {"boxstyle": "round,pad=0.15", "facecolor": "white", "edgecolor": "none",
           "alpha": 0.75}
    for ax, three_d in ((ax3, True), (ax2, False)):
        coords = (pts[:, 0], pts[:, 1], pts[:, 2]) if three_d else (pts[:, 0], pts[:, 1])
        # the markers over the labels: a label never hides another stop
        sc = ax.scatter(*coords, s=46, c="#d62728", edgecolors="black", zorder=7,
                        label="stop (visiting order: waypoint)")
        sc.set_gid("stops")
        for k, (pt, text) in enumerate(zip(pts, labels, strict=True)):
            # beside the marker, not over it (the way back to the start has no label: it
            # is labelled there already)
            style = {"fontsize": 8.5, "zorder": 6, "bbox": box if text else None}
            if three_d:
                # only the visiting number ("1" of "1: wp 4"): stops far apart in depth
                # can meet in the projection, and long labels would run into each other
                lift = np.array([0.0, 0.0, max(0.3, 0.025 * grid.shape[2]) * grid.cell_size])
                t = ax.text(*(pt + lift), text.split(": ", 1)[0], va="bottom", **style)
            else:
                t = ax.annotate(text, tuple(pt[:2]), xytext=(5, 4), textcoords="offset points",
                                **style)
            t.set_gid(f"stop:{k}")
    set_equal_3d(ax3, grid)
    ax3.view_init(elev=elev, azim=azim)
    # below both views, outside them: the constrained layout makes room for it
    fig.legend(*ax2.get_legend_handles_labels(), loc="outside lower center", fontsize=9,
               ncol=2)
    ax2.set_title("top view")
    n_stops = len({s for s in labels if s})   # the way back to the start is no new stop
    fig.suptitle(title or f"{grid.name or 'map'}: tour through {n_stops} stops")
    return fig


def plot_tour_convergence(best_cost, time_s, *, title: str | None = None,
                          figsize=(7.0, 4.0)) -> Figure:
    """The ordering colony's best tour cost over time."""
    fig = Figure(figsize=figsize, layout="constrained")
    ax = fig.add_subplot()
    line, = ax.plot(np.asarray(time_s), np.asarray(best_cost), "-", color=path_color(0))
    line.set_gid("best_cost")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("best tour cost")
    ax.set_title(title or "ordering colony: best tour so far")
    ax.grid(alpha=0.3)
    return fig


def save_tour_figures(flight: Result, stops, labels: Sequence[str], out_dir, *,
                      formats: Sequence[str] = DEFAULT_FIGURE_FORMATS,
                      progress: Callable[[int, int], None] | None = None) -> list[Path]:
    """The tour's figures saved into ``out_dir``: ``tour`` and, when the colony ordered
    it, ``tour_convergence``.  Returns the files written; ``progress(done, total)`` is
    called after each figure drawn and each file written."""
    out = Path(out_dir)
    h = flight.history
    convergence = h.get("best_cost") is not None and len(h["best_cost"]) > 0
    total = (1 + len(formats)) * (2 if convergence else 1)
    done = 0

    def step():
        nonlocal done
        done += 1
        if progress is not None:
            progress(done, total)

    if progress is not None:
        progress(0, total)
    tour_name, convergence_name = TOUR_FIGURES
    figures = [(tour_name, lambda: plot_tour(flight, stops, labels))]
    if convergence:
        figures.append((convergence_name,
                        lambda: plot_tour_convergence(h["best_cost"], h["time_s"])))
    written: list[Path] = []
    for name, draw in figures:
        fig = draw()
        step()
        for fmt in formats:
            written += save_figure(fig, out / name, [fmt])
            step()
    return written
