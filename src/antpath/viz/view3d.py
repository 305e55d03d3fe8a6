"""An interactive 3D view of a map and its paths: one self-contained HTML file (plotly).

The file embeds plotly.js, so it opens offline in any browser.  The scene can be rotated
and zoomed; clicking a legend entry shows or hides that path or the obstacles, and two
buttons show or hide all obstacles at once.  Hovering a path point shows its step, cell
index, the paper's 1-based cell number and the cost so far (W, L and h up to that point).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import plotly.graph_objects as go

from ..errors import InvalidParameterError
from ..grid import VoxelGrid
from ..io.atomic import write_text_atomic
from ..result import Result
from .style import OBSTACLE_COLOR, path_color

__all__ = ["DIV_ID", "MAX_TRIANGLES", "cost_so_far", "display_mesh", "obstacle_mesh",
           "scene_figure", "write_html"]

#: id of the plot's ``<div>`` in the HTML written by :func:`write_html`
DIV_ID = "antpath-view"

# the 6 faces of a unit cube: outward direction and its 4 corners (counter-clockwise)
_FACES = (
    ((-1, 0, 0), ((0, 0, 0), (0, 1, 0), (0, 1, 1), (0, 0, 1))),
    ((1, 0, 0), ((1, 0, 0), (1, 0, 1), (1, 1, 1), (1, 1, 0))),
    ((0, -1, 0), ((0, 0, 0), (0, 0, 1), (1, 0, 1), (1, 0, 0))),
    ((0, 1, 0), ((0, 1, 0), (1, 1, 0), (1, 1, 1), (0, 1, 1))),
    ((0, 0, -1), ((0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0))),
    ((0, 0, 1), ((0, 0, 1), (0, 1, 1), (1, 1, 1), (1, 0, 1))),
)


def obstacle_mesh(grid: VoxelGrid) -> tuple[np.ndarray, np.ndarray]:
    """Triangles of the obstacles' outer surface: ``(vertices (n, 3) m, triangles (t, 3))``.

    Only faces between an occupied cell and a free cell (or the outside) are kept, so a
    solid block costs its surface, not its volume.
    """
    occ = grid.occupancy
    pad = np.pad(occ, 1, constant_values=False)
    verts = []
    for (dx, dy, dz), corners in _FACES:
        nb = pad[1 + dx:pad.shape[0] - 1 + dx, 1 + dy:pad.shape[1] - 1 + dy,
                 1 + dz:pad.shape[2] - 1 + dz]
        cells = np.argwhere(occ & ~nb)
        if len(cells):
            quad = cells[:, None, :] + np.asarray(corners)[None, :, :]
            verts.append(quad.reshape(-1, 3))
    if not verts:
        return np.empty((0, 3)), np.empty((0, 3), np.int64)
    v = np.concatenate(verts).astype(float)
    n_quads = len(v) // 4
    base = np.arange(n_quads)[:, None] * 4
    tris = np.concatenate([base + [0, 1, 2], base + [0, 2, 3]], axis=0)
    return grid.origin + v * grid.cell_size, tris.astype(np.int64)


#: most triangles the obstacle surface of an HTML view holds (a bigger map is drawn at
#: coarser blocks: the file stays a few MB and opens quickly)
MAX_TRIANGLES = 150_000


def _coarsened(grid: VoxelGrid, factor: int) -> VoxelGrid:
    """``grid`` in blocks of ``factor``³ cells, a block occupied if any of its cells is."""
    occ = grid.occupancy
    n = [-(-s // factor) * factor for s in occ.shape]
    pad = np.zeros(n, dtype=bool)
    pad[:occ.shape[0], :occ.shape[1], :occ.shape[2]] = occ
    blocks = pad.reshape(n[0] // factor, factor, n[1] // factor, factor, n[2] // factor,
                         factor).any(axis=(1, 3, 5))
    return VoxelGrid(blocks, cell_size=grid.cell_size * factor, origin=grid.origin)


def _shared_vertices(v: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Merge equal vertices (each corner is shared by up to 12 triangles)."""
    if len(v) == 0:
        return v, t
    uniq, inverse = np.unique(v, axis=0, return_inverse=True)
    return uniq, inverse.reshape(-1)[t]


def display_mesh(grid: VoxelGrid) -> tuple[np.ndarray, np.ndarray, int]:
    """The obstacle surface an HTML view draws: :func:`obstacle_mesh` of the grid, or of
    blocks of ``factor``³ cells when that would pass :data:`MAX_TRIANGLES`; returns
    ``(vertices, triangles, factor)``."""
    factor = max(1, int(np.ceil((grid.n_cells / 2e6) ** (1 / 3))))
    while True:
        g = grid if factor == 1 else _coarsened(grid, factor)
        v, t = obstacle_mesh(g)
        if len(t) <= MAX_TRIANGLES:
            v, t = _shared_vertices(v, t)
            return v.astype(np.float32), t.astype(np.int32), factor
        factor += 1


def cost_so_far(result: Result) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """W, L and h accumulated along the path up to each point: three arrays of length n.

    The steps are summed in path order with the problem's cost model (paper eq. 10), so
    the last entries equal the result's cost, length and climb.
    """
    cells = np.asarray(result.path, dtype=float).reshape(-1, 3)
    if len(cells) == 0:
        z = np.empty(0)
        return z, z, z
    cost = result.problem.cost
    cs = result.problem.grid.cell_size
    d = np.diff(cells, axis=0)
    steps = (cost.edge_costs(d, cs), np.sqrt((d * d).sum(axis=1)) * cs,
             cost.step_climb(d[:, 2]) * cs)
    w, length, climb = (np.concatenate([[0.0], np.cumsum(s)]) for s in steps)
    return w, length, climb


def _hover_text(result: Result, label: str) -> list[str]:
    grid = result.problem.grid
    w, length, climb = cost_so_far(result)
    n = len(result.path)
    out = []
    for i, cell in enumerate(np.asarray(result.path).reshape(-1, 3)):
        x, y, z = (int(v) for v in cell)
        out.append(f"<b>{label}</b> step {i}/{n - 1}<br>cell ({x}, {y}, {z})"
                   f"<br>number {grid.cell_to_number((x, y, z))}"
                   f"<br>W so far {w[i]:.4f}<br>L {length[i]:.4f} m, h {climb[i]:.4f} m")
    return out


def scene_figure(grid: VoxelGrid, results: Result | Sequence[Result] = (), *,
                 labels: Sequence[str] | None = None, title: str | None = None,
                 obstacle_opacity: float = 0.45, stops=None,
                 stop_labels: Sequence[str] | None = None) -> go.Figure:
    """A plotly figure of the map (obstacles as a voxel surface) with the paths drawn.

    Parameters
    ----------
    grid : VoxelGrid
        The map.
    results : Result or sequence of Result, optional
        Paths to draw; each must be planned on ``grid``.  Unsolved results are listed in
        the legend without a line.
    labels : sequence of str, optional
        Legend names; default the planner names.
    title : str, optional
    obstacle_opacity : float, default 0.45
    stops : (k, 3) cells, optional
        Stops to mark with ``stop_labels`` (e.g. a tour's waypoints in visiting order),
        drawn as one last trace named ``"stops (visiting order)"``.

    Returns
    -------
    plotly.graph_objects.Figure
        Trace 0 is the obstacle mesh (named ``"obstacles"``), then one line trace per
        result, then the start and goal markers of the first result.
    """
    rs = [results] if isinstance(results, Result) else list(results)
    if labels is None:
        labels = [r.planner for r in rs]
    labels = [str(s) for s in labels]
    if len(labels) != len(rs):
        raise InvalidParameterError(f"{len(labels)} labels given for {len(rs)} results")
    for r in rs:
        if r.problem.grid is not grid and r.problem.grid != grid:
            raise InvalidParameterError("every result must be planned on the grid shown")
    fig = go.Figure()
    fig.add_trace(_obstacle_trace(grid, obstacle_opacity))
    for i, (r, name) in enumerate(zip(rs, labels, strict=True)):
        fig.add_trace(_path_trace(r, name, path_color(i)))
    if rs:
        for trace in _end_markers(grid, rs[0].problem):
            fig.add_trace(trace)
    if stops is not None:
        sp = grid.cell_to_world(np.asarray(stops).reshape(-1, 3)).reshape(-1, 3)
        names = [str(t) for t in (stop_labels or range(1, len(sp) + 1))]
        fig.add_trace(go.Scatter3d(
            x=sp[:, 0], y=sp[:, 1], z=sp[:, 2], mode="markers+text", text=names,
            name="stops (visiting order)", textposition="top center",
            marker={"size": 5, "color": "#d62728"}, hovertemplate="%{text}<extra></extra>"))
    _lay_out(fig, grid, title)
    return fig


def _obstacle_trace(grid: VoxelGrid, opacity: float) -> go.Mesh3d:
    v, t, factor = display_mesh(grid)
    blocks = "" if factor == 1 else f", drawn in blocks of {factor}³"
    return go.Mesh3d(
        x=v[:, 0], y=v[:, 1], z=v[:, 2], i=t[:, 0], j=t[:, 1], k=t[:, 2],
        color=OBSTACLE_COLOR, opacity=opacity, flatshading=True,
        name=f"obstacles ({grid.n_occupied} cells{blocks})", showlegend=True,
        hoverinfo="skip",
        lighting={"ambient": 0.6, "diffuse": 0.7})


def _path_trace(r: Result, name: str, color) -> go.Scatter3d:
    """One result's line (an empty legend entry naming its status if it is unsolved)."""
    if not r.solved:
        return go.Scatter3d(x=[], y=[], z=[], mode="lines", name=f"{name}: {r.status}",
                            line={"color": color})
    p = r.path_m
    return go.Scatter3d(
        x=p[:, 0], y=p[:, 1], z=p[:, 2], mode="lines+markers",
        name=f"{name}: W = {r.cost:.3f}", line={"color": color, "width": 6},
        marker={"size": 3.5, "color": color}, text=_hover_text(r, name),
        hovertemplate="%{text}<extra></extra>")


def _end_markers(grid: VoxelGrid, problem) -> list[go.Scatter3d]:
    out = []
    for cell, what, color, symbol in ((problem.start, "start", "#2ca02c", "circle"),
                                      (problem.goal, "goal", "#d62728", "diamond")):
        pos = grid.cell_to_world(cell)
        num = grid.cell_to_number(cell)
        out.append(go.Scatter3d(
            x=[pos[0]], y=[pos[1]], z=[pos[2]], mode="markers",
            name=f"{what} {num}", marker={"size": 8, "color": color, "symbol": symbol},
            hovertemplate=f"{what}<br>cell {tuple(int(c) for c in cell)}<br>"
                          f"number {num}<extra></extra>"))
    return out


def _lay_out(fig: go.Figure, grid: VoxelGrid, title: str | None) -> None:
    """Title, metric axes at one scale, the legend and the obstacle buttons."""
    lo = grid.origin
    hi = grid.origin + np.asarray(grid.shape) * grid.cell_size
    axis = {"showspikes": False}
    fig.update_layout(
        title=title or f"{grid.name or 'map'}: {'x'.join(map(str, grid.shape))} cells",
        scene={"xaxis": {**axis, "title": "x (m)", "range": [lo[0], hi[0]]},
               "yaxis": {**axis, "title": "y (m)", "range": [lo[1], hi[1]]},
               "zaxis": {**axis, "title": "z (m)", "range": [lo[2], hi[2]]},
               # one metre is as long on every axis
               "aspectmode": "manual",
               "camera": {"eye": {"x": -0.7, "y": -1.7, "z": 1.1}},
               "aspectratio": dict(zip("xyz", (hi - lo) / (hi - lo).max(), strict=True))},
        legend={"itemclick": "toggle", "title": {"text": "click to show/hide"}},
        margin={"l": 0, "r": 0, "t": 40, "b": 0},
        updatemenus=[{
            "type": "buttons", "direction": "left", "x": 0.0, "y": 1.0, "xanchor": "left",
            "buttons": [
                {"label": "obstacles on", "method": "restyle", "args": [{"visible": True}, [0]]},
                {"label": "obstacles off", "method": "restyle",
                 "args": [{"visible": "legendonly"}, [0]]},
            ]}])


def write_html(fig: go.Figure, path) -> Path:
    """Write ``fig`` as one self-contained HTML file (plotly.js embedded, works offline).

    The file is written whole or not at all; the plot's ``<div>`` has the id
    :data:`DIV_ID`.  Returns the path written.
    """
    if Path(path).is_dir():  # else the rename fails naming the hidden temporary file
        raise InvalidParameterError(f"{path}: is a folder, not a file")
    html = fig.to_html(include_plotlyjs=True, full_html=True, div_id=DIV_ID,
                       config={"displaylogo": False, "responsive": True})
    return write_text_atomic(path, html)  # its errors name ``path``, not the temporary file
