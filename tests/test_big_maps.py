"""Big maps stay readable: on Moving AI Complex (246x154x205) the figures and the
HTML view stay small and quick, and the path is drawn on top of the obstacles."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

import antpath as ap
from antpath.io.movingai import load_scenarios

SHARED = Path(__file__).resolve().parents[2] / "shared" / "benchmarks" / "movingai3d"
pytestmark = pytest.mark.skipif(not (SHARED / "Complex.3dmap").is_file(),
                                reason="needs ../shared/benchmarks/movingai3d")


@pytest.fixture(scope="module")
def complex_result():
    grid = ap.load_map(SHARED / "Complex.3dmap")
    s = load_scenarios(SHARED / "Complex.3dmap.3dscen")[0]
    problem = ap.Problem(grid, s.start, s.goal, cost=ap.CostModel(climb_weight=0.0))
    return ap.make_planner("astar").solve(problem)


def test_complex_figures_and_html_are_small_and_quick(complex_result, tmp_path):
    from antpath.viz.plot import save_result_figures
    from antpath.viz.view3d import scene_figure, write_html

    t = time.perf_counter()
    files = save_result_figures(complex_result, tmp_path / "figs")
    html = write_html(scene_figure(complex_result.problem.grid, [complex_result]),
                      tmp_path / "v.html")
    assert time.perf_counter() - t < 10.0  # 5 s on an idle machine; CI shares cores
    assert html.stat().st_size <= 10 * 2**20
    for f in files:
        assert Path(f).stat().st_size <= 5 * 2**20, f


def test_complex_figures_draw_the_path_on_top_without_cell_grid_lines(complex_result):
    from antpath.viz.plot import plot_path_3d, plot_top_view

    fig = plot_path_3d(complex_result)
    ax = fig.axes[0]
    assert ax.computed_zorder is False
    obstacles = [c for c in ax.collections if c.get_gid() == "obstacles"]
    path = [ln for ln in ax.lines if str(ln.get_gid()).startswith("path:")]
    assert obstacles and path and obstacles[0].get_rasterized()
    assert path[0].get_zorder() > obstacles[0].get_zorder()
    top = plot_top_view(complex_result).axes[0]
    mesh = [c for c in top.collections if c.get_gid() == "obstacles"][0]
    assert mesh.get_rasterized() and not top.xaxis.get_minorticklocs().size
