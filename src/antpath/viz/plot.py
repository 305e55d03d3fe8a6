"""Matplotlib figures over Results: paths in 3D, a top view, convergence curves.

Every function takes :class:`~antpath.result.Result` objects (or a grid) and returns a
:class:`matplotlib.figure.Figure`; nothing here plans, and planners never plot.  Figures
are built without ``pyplot`` (no global state, no GUI backend), so they work headless and
can be saved with :func:`save_figure`, which writes each file whole or not at all.

The paper presents its results as three figures (its §4): the optimal path in the
environment (Fig. 4, and the top view of Fig. 7), the cost of the iteration-best path per
iteration and the mean cost of the ants per iteration.  :func:`plot_path_3d`,
:func:`plot_top_view` and :func:`plot_convergence` draw those; :func:`plot_convergence_band`
draws the same curves summarised over many seeds.

Artists carry ``gid`` labels so callers and tests can find them: ``"obstacles"``
(voxel faces), ``"path:<label>"``, ``"start"``, ``"goal"``, ``"iteration_best:<label>"``,
``"mean:<label>"``, ``"best_so_far:<label>"``, ``"band:<label>"``, ``"optimum"``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..errors import InvalidParameterError
from ..grid import VoxelGrid
from ..history import band, history
from ..io.atomic import atomic_write
from ..result import Result
from .style import (
    DEFAULT_FIGURE_FORMATS,
    OBSTACLE_COLOR,
    OBSTACLE_EDGE_COLOR,
    PLAN_FIGURES,
    path_color,
)

__all__ = [
    "plot_path_3d",
    "plot_paths",
    "plot_top_view",
    "plot_convergence",
    "plot_convergence_band",
    "plot_success_curve",
    "save_figure",
    "DEFAULT_FIGURE_FORMATS",
    "save_result_figures",
]

#: above this many occupied cells the 3D view draws obstacle centres as points, because
#: one polygon collection per voxel becomes slow to draw and heavy to save as SVG
MAX_VOXELS = 6000
#: most obstacle points a big map's 3D figure draws
MAX_POINTS = 40_000
#: a top view draws cell edges and grid lines only up to this many cells along x or y
MAX_VISIBLE_CELLS = 60


def _as_list(results) -> list[Result]:
    if isinstance(results, Result):
        return [results]
    out = list(results)
    if not out:
        raise InvalidParameterError("no results to plot")
    for r in out:
        if not isinstance(r, Result):
            raise InvalidParameterError(f"expected Result objects, got {type(r).__name__}")
    return out


def _labels(results: Sequence[Result], labels) -> list[str]:
    if labels is None:
        labels = [r.planner for r in results]
    labels = [str(s) for s in labels]
    if len(labels) != len(results):
        raise InvalidParameterError(
            f"{len(labels)} labels given for {len(results)} results")
    return labels


def _same_grid(results: Sequence[Result]) -> VoxelGrid:
    grid = results[0].problem.grid
    for r in results[1:]:
        if r.problem.grid is not grid and r.problem.grid != grid:
            raise InvalidParameterError("results to draw on one map must share one grid")
    return grid


def _grid_edges(grid: VoxelGrid) -> list[np.ndarray]:
    return [grid.origin[a] + np.arange(n + 1) * grid.cell_size
            for a, n in enumerate(grid.shape)]


def _surface_cells(occ: np.ndarray) -> np.ndarray:
    """Occupied cells with a free (or outside) face neighbour: what can be seen."""
    pad = np.pad(occ, 1, constant_values=False)
    inner = np.ones_like(occ)
    for a in range(3):
        for d in (-1, 1):
            inner &= np.roll(pad, d, axis=a)[1:-1, 1:-1, 1:-1]
    return np.argwhere(occ & ~inner)


def draw_obstacles_3d(ax, grid: VoxelGrid, alpha: float) -> None:
    """Draw the occupied cells on 3D axes ``ax``: one polygon per voxel, or their centres as
    points past :data:`MAX_VOXELS` (shared by the path and tour figures)."""
    occ = grid.occupancy
    if not occ.any():
        return
    if int(occ.sum()) > MAX_VOXELS:
        # a big map: the visible surface only, at most MAX_POINTS points, rasterised (an
        # SVG of every cell is tens of MB); the path is drawn on top of it
        cells = _surface_cells(occ)
        if len(cells) > MAX_POINTS:
            cells = cells[np.random.default_rng(0).choice(len(cells), MAX_POINTS,
                                                          replace=False)]
        pts = grid.cell_to_world(cells)
        size = max(1.0, 4.0 * 150 / max(grid.shape))
        # the darker obstacle colour, shaded by depth, at most half opaque: the fill colour
        # at a quarter was a pale haze on white (Moving AI Complex)
        ax.scatter(pts[:, 0], pts[:, 1], pts[:, 2], s=size, c=OBSTACLE_EDGE_COLOR,
                   alpha=min(1.5 * alpha, 0.5), depthshade=True, gid="obstacles",
                   rasterized=True, linewidths=0)
        return
    ex, ey, ez = _grid_edges(grid)
    X, Y, Z = np.meshgrid(ex, ey, ez, indexing="ij")
    polys = ax.voxels(X, Y, Z, occ, facecolors=OBSTACLE_COLOR, edgecolors=OBSTACLE_EDGE_COLOR,
                      linewidth=0.3, alpha=alpha)
    for poly in polys.values():
        poly.set_gid("obstacles")


def set_equal_3d(ax, grid: VoxelGrid) -> None:
    """Limit 3D axes ``ax`` to the grid, with one metre as long on every axis."""
    ex, ey, ez = _grid_edges(grid)
    ax.set_xlim(ex[0], ex[-1])
    ax.set_ylim(ey[0], ey[-1])
    ax.set_zlim(ez[0], ez[-1])
    # one metre is as long on every axis
    ax.set_box_aspect((ex[-1] - ex[0], ey[-1] - ey[0], ez[-1] - ez[0]))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")


def _endpoint_markers(ax, grid: VoxelGrid, start, goal, three_d: bool) -> None:
    s = grid.cell_to_world(start)
    g = grid.cell_to_world(goal)
    if grid.n_cells <= 99_999:  # the paper's numbers; on big maps coordinates say more
        n_s, n_g = grid.cell_to_number(start), grid.cell_to_number(goal)
    else:
        n_s, n_g = ("({},{},{})".format(*map(int, c)) for c in (start, goal))
    for pos, gid, marker, color, text in ((s, "start", "o", "#2ca02c", f"start {n_s}"),
                                          (g, "goal", "*", "#d62728", f"goal {n_g}")):
        if three_d:
            ax.scatter([pos[0]], [pos[1]], [pos[2]], marker=marker, s=90, c=color,
                       edgecolors="black", depthshade=False, gid=gid, label=text,
                       zorder=5)
        else:
            ax.scatter([pos[0]], [pos[1]], marker=marker, s=110, c=color,
                       edgecolors="black", gid=gid, label=text, zorder=5)


def _describe(r: Result) -> str:
    if not r.solved:
        return f"{r.planner}: {r.status}"
    return f"W = {r.cost:.3f} (L = {r.length:.3f}, h = {r.climb:.3f})"


def plot_path_3d(results, *, labels: Sequence[str] | None = None, title: str | None = None,
                 obstacles: bool = True, obstacle_alpha: float = 0.35,
                 figsize=(8.0, 6.5), elev: float = 28.0, azim: float = -62.0) -> Figure:
    """The path(s) in 3D over the map, obstacles drawn as voxels (paper Fig. 4).

    Parameters
    ----------
    results : Result or sequence of Result
        One result, or several on the same grid (e.g. several planners; they may have
        different start/goal cells; the endpoints of the first are marked).
    labels : sequence of str, optional
        Legend label of each result; default its planner name.
    title : str, optional
        Figure title; default names the map and, for one result, its cost.
    obstacles : bool, default True
        Draw occupied cells as voxels.
    obstacle_alpha : float, default 0.35
        Opacity of the obstacle voxels.
    figsize, elev, azim
        Figure size in inches and the camera's elevation and azimuth in degrees.

    Returns
    -------
    matplotlib.figure.Figure
        With one 3D axes; the axes are scaled equally (one metre is equally long along
        x, y and z).  Results without a path are listed in the legend only.
    """
    rs = _as_list(results)
    names = _labels(rs, labels)
    grid = _same_grid(rs)
    fig = Figure(figsize=figsize, layout="constrained")
    # draw in the order given (the path last, on top), not by depth: in a big map's
    # obstacle cloud a depth-sorted path disappears
    ax = fig.add_subplot(projection="3d", computed_zorder=False)
    if obstacles:
        draw_obstacles_3d(ax, grid, obstacle_alpha)
    big = max(grid.shape) > MAX_VISIBLE_CELLS
    for i, (r, name) in enumerate(zip(rs, names, strict=True)):
        color = path_color(i)
        if r.solved:
            p = r.path_m
            ax.plot(p[:, 0], p[:, 1], p[:, 2], "-" if big else "-o", color=color, lw=2.4,
                    ms=3.5, gid=f"path:{name}", label=f"{name}: {_describe(r)}", zorder=4)
        else:
            ax.plot([], [], [], color=color, gid=f"path:{name}", label=_describe(r))
    _endpoint_markers(ax, grid, rs[0].problem.start, rs[0].problem.goal, three_d=True)
    set_equal_3d(ax, grid)
    ax.view_init(elev=elev, azim=azim)
    ax.legend(loc="upper left", fontsize=8, framealpha=0.85)
    if title is None:
        title = f"{grid.name or 'map'}: " + (
            f"{names[0]} path" if len(rs) == 1 else f"{len(rs)} paths")
    ax.set_title(title)
    return fig


def plot_paths(results, *, labels: Sequence[str] | None = None, title: str | None = None,
               obstacles: bool = True, obstacle_alpha: float = 0.3,
               figsize=(13.0, 6.5), elev: float = 28.0, azim: float = -62.0) -> Figure:
    """Several planners' paths on one map in one figure: a 3D view beside a top view.

    The options are those of :func:`plot_path_3d`.
    """
    rs = _as_list(results)
    names = _labels(rs, labels)
    grid = _same_grid(rs)
    fig = Figure(figsize=figsize, layout="constrained")
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    ax2 = fig.add_subplot(1, 2, 2)
    if obstacles:
        draw_obstacles_3d(ax3, grid, obstacle_alpha)
    draw_top(ax2, grid)
    for i, (r, name) in enumerate(zip(rs, names, strict=True)):
        color = path_color(i)
        # offset the lines a little so identical paths remain visible side by side
        shift = (i - (len(rs) - 1) / 2) * 0.06 * grid.cell_size
        label = f"{name}: {_describe(r)}"
        if r.solved:
            p = r.path_m
            ax3.plot(p[:, 0] + shift, p[:, 1] + shift, p[:, 2], "-o", color=color, lw=2.2,
                     ms=3, gid=f"path:{name}", label=label, zorder=4)
            ax2.plot(p[:, 0] + shift, p[:, 1] + shift, "-o", color=color, lw=2.0, ms=3,
                     gid=f"path:{name}", label=label, zorder=4)
        else:
            ax2.plot([], [], color=color, gid=f"path:{name}", label=label)
    p0 = rs[0].problem
    _endpoint_markers(ax3, grid, p0.start, p0.goal, three_d=True)
    _endpoint_markers(ax2, grid, p0.start, p0.goal, three_d=False)
    set_equal_3d(ax3, grid)
    ax3.view_init(elev=elev, azim=azim)
    handles, names_ = ax2.get_legend_handles_labels()
    fig.legend(handles, names_, loc="outside lower center", fontsize=8, ncol=3)
    ax2.set_title("top view")
    fig.suptitle(title or f"{grid.name or 'map'}: {len(rs)} paths")
    return fig


def _column_colormap():
    """YlOrBr without its palest quarter: the shading of an obstacle column seen from above."""
    from matplotlib import colormaps
    from matplotlib.colors import ListedColormap
    return ListedColormap(colormaps["YlOrBr"](np.linspace(0.25, 1.0, 256)),
                          name="obstacle_columns")


def draw_top(ax, grid: VoxelGrid) -> None:
    """Obstacles seen from above: each column shaded by how many of its cells are occupied."""
    occ = grid.occupancy
    ex, ey, _ = _grid_edges(grid)
    levels = occ.sum(axis=2).astype(float)
    masked = np.ma.masked_equal(levels, 0.0)
    # cell edges and grid lines only where cells are big enough to see; a big map's
    # shading is one raster image (its cells as vector patches make a grey, huge SVG)
    visible = max(grid.shape[0], grid.shape[1]) <= MAX_VISIBLE_CELLS
    # the scale ends at this map's deepest column, and one occupied cell is already a clear
    # tan: on Moving AI's maps no column is a tenth of the height, and shaded against the
    # whole height every obstacle was a near-white smudge
    deepest = max(1.0, float(levels.max()))
    mesh = ax.pcolormesh(ex, ey, masked.T, cmap=_column_colormap(), vmin=0, vmax=deepest,
                         edgecolors="#bbbbbb" if visible else "face",
                         linewidth=0.2 if visible else 0.0, rasterized=not visible)
    mesh.set_gid("obstacles")
    cb = ax.figure.colorbar(mesh, ax=ax, shrink=0.8, pad=0.01)
    cb.set_label(f"occupied cells in the column (of {grid.shape[2]})")
    ax.set_xlim(ex[0], ex[-1])
    ax.set_ylim(ey[0], ey[-1])
    ax.set_aspect("equal")
    if visible:
        ax.set_xticks(ex, minor=True)
        ax.set_yticks(ey, minor=True)
        ax.grid(which="minor", color="#dddddd", lw=0.4)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def plot_top_view(results, *, labels: Sequence[str] | None = None,
                  title: str | None = None, figsize=(8.5, 7.5)) -> Figure:
    """The path(s) seen from above (paper Fig. 7), points coloured by height.

    Obstacle columns are shaded by how many of their cells are occupied, so a path that
    stays on the floor beside an obstacle can be told from one that flies over it.
    """
    rs = _as_list(results)
    names = _labels(rs, labels)
    grid = _same_grid(rs)
    fig = Figure(figsize=figsize, layout="constrained")
    ax = fig.add_subplot()
    draw_top(ax, grid)
    zmax = grid.origin[2] + grid.shape[2] * grid.cell_size
    for i, (r, name) in enumerate(zip(rs, names, strict=True)):
        color = path_color(i)
        if not r.solved:
            ax.plot([], [], color=color, gid=f"path:{name}", label=_describe(r))
            continue
        p = r.path_m
        ax.plot(p[:, 0], p[:, 1], "-", color=color, lw=2.2, gid=f"path:{name}",
                label=f"{name}: {_describe(r)}", zorder=3)
        sc = ax.scatter(p[:, 0], p[:, 1], c=p[:, 2], cmap="viridis", vmin=grid.origin[2],
                        vmax=zmax, s=28 if len(p) <= 60 else 12, edgecolors=color,
                        linewidths=1.0 if len(p) <= 60 else 0.5, zorder=4)
        sc.set_gid(f"heights:{name}")
        if i == 0:
            cb = fig.colorbar(sc, ax=ax, shrink=0.8, pad=0.01)
            cb.set_label("height of the path point z (m)")
    _endpoint_markers(ax, grid, rs[0].problem.start, rs[0].problem.goal, three_d=False)
    # below the axes, outside them: the constrained layout keeps it off the x label
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", fontsize=8,
               ncol=2)
    if title is None:
        title = f"{grid.name or 'map'}: top view (path points coloured by height z)"
    # a figure title: the constrained layout keeps it inside the image (an axes title over
    # an equal-aspect axes and two colour bars was cut by the image's top edge)
    fig.suptitle(title)
    return fig


def plot_convergence(results, *, labels: Sequence[str] | None = None,
                     optimum: float | None = None, title: str | None = None,
                     figsize=(11.0, 4.2)) -> Figure:
    """Iteration-best cost and mean cost per iteration (paper Figs. 5-6 and 9-10).

    Parameters
    ----------
    results : Result or sequence of Result
        Colony results whose ``history`` holds ``iteration_best_cost`` and ``mean_cost``
        (``best_cost``, the best so far, is drawn dashed when present).
    labels : sequence of str, optional
        Legend labels; default the planner names.
    optimum : float, optional
        The exact optimum W*, drawn as a horizontal line on both panels.

    Returns
    -------
    matplotlib.figure.Figure
        Two axes: left the iteration-best W, right the mean W of the ants that reached
        the goal (iterations where none did are gaps).

    Raises
    ------
    InvalidParameterError
        If a result has no per-iteration history (exact planners).
    """
    rs = _as_list(results)
    names = _labels(rs, labels)
    fig = Figure(figsize=figsize, layout="constrained")
    ax_best, ax_mean = fig.subplots(1, 2, sharex=True)
    for i, (r, name) in enumerate(zip(rs, names, strict=True)):
        color = path_color(i)
        it_best = history(r, "iteration_best_cost")
        mean = history(r, "mean_cost")
        x = np.arange(1, len(it_best) + 1)
        ax_best.plot(x, it_best, "-", color=color, lw=1.8, gid=f"iteration_best:{name}",
                     label=f"{name} iteration best")
        if r.history.get("best_cost") is not None:
            best = history(r, "best_cost")
            ax_best.plot(np.arange(1, len(best) + 1), best, "--", color=color, lw=1.0,
                         gid=f"best_so_far:{name}", label=f"{name} best so far")
        ax_mean.plot(np.arange(1, len(mean) + 1), mean, "-", color=color, lw=1.8,
                     gid=f"mean:{name}", label=name)
    _finish_convergence(ax_best, ax_mean, optimum)
    fig.suptitle(title or "cost W per iteration")
    return fig


def _finish_convergence(ax_best, ax_mean, optimum) -> None:
    if optimum is not None:
        for ax in (ax_best, ax_mean):
            ax.axhline(optimum, color="black", lw=0.9, ls=":", gid="optimum",
                       label=f"exact optimum W* = {optimum:.3f}")
    ax_best.set_title("iteration-best path cost")
    ax_mean.set_title("mean cost of the ants that reached the goal")
    for ax in (ax_best, ax_mean):
        ax.set_xlabel("iteration")
        ax.set_ylabel("W = L + k·h")
        ax.grid(True, lw=0.4, alpha=0.6)
        ax.legend(fontsize=8)


def plot_convergence_band(groups: Mapping[str, Sequence[Result]], *,
                          optimum: float | None = None, title: str | None = None,
                          lower: float = 10.0, upper: float = 90.0,
                          figsize=(11.0, 4.2)) -> Figure:
    """Convergence curves over many seeds: the median with a percentile band.

    Parameters
    ----------
    groups : mapping of label to sequence of Result
        For each algorithm, its runs (one per seed) on the same problem.
    optimum : float, optional
        The exact optimum W*, drawn as a horizontal line.
    lower, upper : float, default 10 and 90
        Percentiles bounding the shaded band.

    Returns
    -------
    matplotlib.figure.Figure
        Left: the iteration-best W (median line, band); right: the mean W per iteration.
    """
    if not groups:
        raise InvalidParameterError("no runs to plot")
    fig = Figure(figsize=figsize, layout="constrained")
    ax_best, ax_mean = fig.subplots(1, 2, sharex=True)
    for i, (name, runs) in enumerate(groups.items()):
        runs = _as_list(runs)
        color = path_color(i)
        for ax, key, kind in ((ax_best, "iteration_best_cost", "iteration_best"),
                              (ax_mean, "mean_cost", "mean")):
            med, lo, hi = band(runs, key, lower=lower, upper=upper)
            x = np.arange(1, len(med) + 1)
            ax.plot(x, med, "-", color=color, lw=1.8, gid=f"{kind}:{name}",
                    label=f"{name} (median of {len(runs)})")
            fill = ax.fill_between(x, lo, hi, color=color, alpha=0.18, lw=0)
            fill.set_gid(f"band:{name}")
    _finish_convergence(ax_best, ax_mean, optimum)
    fig.suptitle(title or f"cost W per iteration: median and {lower:g}-{upper:g} "
                          f"percentile band over seeds")
    return fig


def plot_success_curve(curves: Mapping[str, Sequence[float]], *, title: str | None = None,
                       figsize=(6.5, 4.2)) -> Figure:
    """Share of runs holding the exact optimum after each iteration, one line per algorithm.

    Parameters
    ----------
    curves : mapping of label to sequence of float
        For each algorithm, the fraction (0..1) of its runs whose best-so-far equals the
        optimum after iteration 1, 2, ...
    """
    if not curves:
        raise InvalidParameterError("no curves to plot")
    fig = Figure(figsize=figsize, layout="constrained")
    ax = fig.add_subplot()
    for i, (name, frac) in enumerate(curves.items()):
        frac = np.asarray(frac, dtype=float)
        ax.step(np.arange(1, len(frac) + 1), 100 * frac, where="post", lw=1.8,
                color=path_color(i), gid=f"success:{name}", label=name)
    ax.set_ylim(-3, 103)
    ax.set_xlabel("iteration")
    ax.set_ylabel("runs holding the exact optimum (%)")
    ax.grid(True, lw=0.4, alpha=0.6)
    ax.legend(fontsize=8)
    ax.set_title(title or "share of runs that have found the exact optimum")
    return fig


def save_figure(fig: Figure, path, formats: Sequence[str] = DEFAULT_FIGURE_FORMATS, *,
                dpi: int = 130) -> list[Path]:
    """Save ``fig`` once per format, each file written whole or not at all.

    Parameters
    ----------
    fig : Figure
    path : str or Path
        File name without suffix (a suffix given is replaced), e.g. ``out/path3d``.
    formats : sequence of str, default ("png", "svg")

    Returns
    -------
    list of Path
        The files written.
    """
    base = Path(path)
    if base.suffix.lstrip(".") in ("png", "svg", "pdf"):
        base = base.with_suffix("")
    written = []
    for fmt in formats:
        target = base.with_name(f"{base.name}.{fmt}")

        def _w(tmp, fmt=fmt):
            # the temporary name ends in .tmp, so the format must be named
            fig.savefig(tmp, format=fmt, dpi=dpi,
                        metadata={"Date": None} if fmt == "svg" else None)
        written.append(atomic_write(target, _w))
    return written


def save_result_figures(result: Result, out_dir, *,
                        formats: Sequence[str] = DEFAULT_FIGURE_FORMATS) -> list[Path]:
    """The figures of one plan, saved into ``out_dir``: the path in 3D, the top view and,
    for a colony, the cost per iteration.  Returns the files written."""
    out = Path(out_dir)
    path3d, top, conv = PLAN_FIGURES
    written = save_figure(plot_path_3d(result), out / path3d, formats)
    written += save_figure(plot_top_view(result), out / top, formats)
    if result.history.get("iteration_best_cost") is not None:
        written += save_figure(plot_convergence(result), out / conv, formats)
    return written
