"""Figures of a flight (:class:`antpath.fly.Flight`): the flown path against the omniscient
optimum, the replan latency per step, and an animated 3D view (plotly frames: the cells
found occupied so far, the plan being flown, the trail flown).

matplotlib and plotly are imported inside the functions, so that the command line can name
these figures (:data:`FLY_FIGURES`) without loading either.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..grid import VoxelGrid
from .style import DEFAULT_FIGURE_FORMATS, OBSTACLE_COLOR, path_color

__all__ = ["FLY_FIGURES", "MAX_FRAMES", "flight_figure", "flight_view", "latency_figure",
           "save_flight_figures"]

#: the files (without their format) a fly ``--plot`` folder receives
FLY_FIGURES = ("flight", "replan_latency")
#: the most frames the animated view keeps (a longer flight shows every n-th step)
MAX_FRAMES = 150


def flight_figure(grid: VoxelGrid, flight):
    """Top view and height profile of the flown path beside the omniscient optimum (A* on
    the true map at take-off)."""
    from matplotlib.figure import Figure
    fig = Figure(figsize=(11, 4.6), layout="constrained")
    top, side = fig.subplots(1, 2, width_ratios=(1.3, 1))
    occ = grid.occupancy.mean(axis=2)   # the share of each column that is occupied
    ext = (grid.origin[0], grid.origin[0] + grid.shape[0] * grid.cell_size,
           grid.origin[1], grid.origin[1] + grid.shape[1] * grid.cell_size)
    top.imshow(occ.T, origin="lower", extent=ext, cmap="Greys", vmin=0, vmax=1.3,
               interpolation="nearest")
    flown = grid.cell_to_world(flight.path).reshape(-1, 3)
    lines = [(flown, f"flown ({flight.params['planner']}): W = {flight.cost:.2f}", 0)]
    if flight.optimum_path is not None and len(flight.optimum_path):
        best = grid.cell_to_world(flight.optimum_path).reshape(-1, 3)
        lines.append((best, f"omniscient optimum: W = {flight.optimum:.2f}", 1))
    for pts, label, i in lines:
        top.plot(pts[:, 0], pts[:, 1], "-", color=path_color(i), lw=2, label=label)
        steps = np.arange(len(pts))
        side.plot(steps, pts[:, 2], "-", color=path_color(i), lw=2, label=label)
    s, g = flown[0], grid.cell_to_world(flight.problem["goal"])
    top.plot([s[0]], [s[1]], "o", color="#2ca02c", label="start")
    top.plot([g[0]], [g[1]], "D", color="#d62728", label="goal")
    top.set(xlabel="x (m)", ylabel="y (m)", aspect="equal",
            title=f"{flight.status}: flown / optimum = "
                  + (f"{flight.ratio:.3f}" if flight.ratio is not None else "n/a"))
    top.legend(loc="best", fontsize=8)
    side.set(xlabel="step", ylabel="z (m)", title="height along the path")
    return fig


def latency_figure(flight):
    """Planner time (ms) of every replan against the step it was made at, with the cells it
    expanded."""
    from matplotlib.figure import Figure
    fig = Figure(figsize=(8, 4), layout="constrained")
    ax = fig.subplots()
    steps = np.array([r["step"] for r in flight.replans], float)
    ms = np.array([r["seconds"] * 1e3 for r in flight.replans], float)
    ax.plot(steps, ms, "o-", color=path_color(0), ms=3, lw=1, label="planner time")
    ax.set(xlabel="step", ylabel="replan time (ms)",
           title=f"{flight.params['planner']}: {len(ms)} replans, "
                 f"{flight.planning_s * 1e3:.1f} ms in all")
    if len(ms):
        ax.set_yscale("log" if ms.max() > 20 * max(ms.min(), 1e-6) else "linear")
    twin = ax.twinx()
    twin.plot(steps, [r["expanded"] for r in flight.replans], ".", color=path_color(1),
              label="cells expanded")
    twin.set_ylabel("cells expanded")
    fig.legend(loc="upper right", fontsize=8)
    return fig


def save_flight_figures(grid: VoxelGrid, flight, out_dir, *,
                        formats=DEFAULT_FIGURE_FORMATS) -> list[Path]:
    """:func:`flight_figure` and :func:`latency_figure` saved into ``out_dir`` as
    :data:`FLY_FIGURES`; returns the files written."""
    from .plot import save_figure
    out = Path(out_dir)
    written = save_figure(flight_figure(grid, flight), out / FLY_FIGURES[0], formats)
    return written + save_figure(latency_figure(flight), out / FLY_FIGURES[1], formats)


def _line(grid, cells, name, color, width):
    import plotly.graph_objects as go
    p = grid.cell_to_world(np.asarray(cells).reshape(-1, 3)).reshape(-1, 3)
    return go.Scatter3d(x=p[:, 0], y=p[:, 1], z=p[:, 2], mode="lines", name=name,
                        line={"color": color, "width": width})


def _cells(grid, cells, name):
    import plotly.graph_objects as go
    p = grid.cell_to_world(np.asarray(cells).reshape(-1, 3)).reshape(-1, 3)
    return go.Scatter3d(x=p[:, 0], y=p[:, 1], z=p[:, 2], mode="markers", name=name,
                        marker={"size": 2.5, "color": "#444444", "symbol": "square"})


def flight_view(grid: VoxelGrid, flight):
    """An animated plotly figure of a flight recorded with ``keep_frames=True``: the true
    obstacles faint, then per frame the cells known occupied so far, the plan being flown
    and the trail flown (a slider and a play button step through them)."""
    import plotly.graph_objects as go

    from .view3d import display_mesh
    frames = flight.frames
    every = max(1, -(-len(frames) // MAX_FRAMES))
    shown = list(range(0, len(frames), every))
    if frames and shown[-1] != len(frames) - 1:
        shown.append(len(frames) - 1)
    v, t, _ = display_mesh(grid)
    mesh = go.Mesh3d(x=v[:, 0], y=v[:, 1], z=v[:, 2], i=t[:, 0], j=t[:, 1], k=t[:, 2],
                     color=OBSTACLE_COLOR, opacity=0.12, name="true obstacles",
                     hoverinfo="skip", showlegend=True)
    known = [np.empty((0, 3), np.int64)]
    for f in frames:
        known.append(np.concatenate([known[-1], np.asarray(f["new"]).reshape(-1, 3)]))
    steps = []
    for i in shown:
        f = frames[i]
        plan = f.get("plan", np.asarray([f["at"]]))
        steps.append(go.Frame(name=str(f["step"]), data=[
            _cells(grid, known[i + 1], "known occupied"),
            _line(grid, plan, "current plan", path_color(1), 4),
            _line(grid, flight.path[:f["step"] + 1], "flown", path_color(0), 7)],
            traces=[1, 2, 3]))
    first = steps[0].data if steps else [_cells(grid, known[0], "known occupied"),
                                         _line(grid, flight.path[:1], "current plan",
                                               path_color(1), 4),
                                         _line(grid, flight.path[:1], "flown", path_color(0),
                                               7)]
    fig = go.Figure(data=[mesh, *first], frames=steps)
    slider = {"steps": [{"label": s.name, "method": "animate",
                         "args": [[s.name], {"mode": "immediate", "frame": {"duration": 0},
                                             "transition": {"duration": 0}}]}
                        for s in steps], "currentvalue": {"prefix": "step "}}
    lo = grid.origin
    hi = grid.origin + np.asarray(grid.shape) * grid.cell_size
    fig.update_layout(
        title=f"{grid.name or 'map'}: {flight.params['planner']} flight, {flight.status}",
        sliders=[slider],
        updatemenus=[{"type": "buttons", "x": 0.0, "y": 1.0, "xanchor": "left", "buttons": [
            {"label": "play", "method": "animate",
             "args": [None, {"frame": {"duration": 120, "redraw": True},
                             "fromcurrent": True}]}]}],
        scene={"xaxis": {"title": "x (m)", "range": [lo[0], hi[0]]},
               "yaxis": {"title": "y (m)", "range": [lo[1], hi[1]]},
               "zaxis": {"title": "z (m)", "range": [lo[2], hi[2]]}, "aspectmode": "manual",
               "aspectratio": dict(zip("xyz", (hi - lo) / (hi - lo).max(), strict=True))},
        margin={"l": 0, "r": 0, "t": 40, "b": 0})
    return fig
