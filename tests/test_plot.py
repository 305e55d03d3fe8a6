"""Figure functions on a tiny map: the expected artists are there and the files are whole."""

import dataclasses

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Line3D, Poly3DCollection  # noqa: E402

from antpath import AStar, Problem, VoxelGrid  # noqa: E402
from antpath.errors import InvalidParameterError  # noqa: E402
from antpath.viz import plot as P  # noqa: E402
from helpers import tiny  # noqa: E402


def _astar(grid, start=(0, 1, 0), goal=(3, 1, 0)):
    return AStar().solve(Problem(grid, start, goal))


def _fake_colony(result, n=12, seed=0):
    rng = np.random.default_rng(seed)
    it_best = result.cost + np.abs(rng.normal(0, 1, n))
    it_best[-3:] = result.cost
    hist = {"iteration_best_cost": it_best, "best_cost": np.minimum.accumulate(it_best),
            "mean_cost": it_best + 2.0}
    hist["mean_cost"][2] = np.nan  # an iteration where no ant reached the goal
    return dataclasses.replace(result, planner="fake", history=hist, seed=seed)


def _by_gid(artists, gid):
    return [a for a in artists if a.get_gid() == gid]


def _drawn(plot):
    """``plot`` of the A* path on the tiny map: (grid, result, first axes, the path line)."""
    g = tiny()
    r = _astar(g)
    ax = plot(r).axes[0]
    (line,) = _by_gid(ax.lines, "path:astar")
    return g, r, ax, line


def test_path_3d_has_path_voxels_endpoints_and_equal_scale():
    g, r, ax, line = _drawn(P.plot_path_3d)
    assert isinstance(line, Line3D)
    xs, ys, zs = line.get_data_3d()
    np.testing.assert_allclose(np.c_[xs, ys, zs], r.path_m)
    voxels = _by_gid(ax.collections, "obstacles")
    assert voxels and all(isinstance(v, Poly3DCollection) for v in voxels)
    assert len(voxels) == g.n_occupied      # one collection per occupied voxel
    assert _by_gid(ax.collections, "start") and _by_gid(ax.collections, "goal")
    aspect = ax.get_box_aspect()
    np.testing.assert_allclose(aspect / aspect[0], np.array(g.shape) / g.shape[0])


def test_paths_of_several_planners_on_one_map():
    g = tiny()
    a = _astar(g)
    b = dataclasses.replace(_astar(g), planner="other")
    fig = P.plot_paths([a, b], labels=["one", "two"])
    ax3, ax2 = fig.axes[0], fig.axes[1]
    for name in ("one", "two"):
        assert len(_by_gid(ax3.lines, f"path:{name}")) == 1
        assert len(_by_gid(ax2.lines, f"path:{name}")) == 1


def test_top_view_draws_path_in_plan_and_obstacle_columns():
    _, r, ax, line = _drawn(P.plot_top_view)
    np.testing.assert_allclose(np.c_[line.get_xdata(), line.get_ydata()], r.path_m[:, :2])
    (mesh,) = _by_gid(ax.collections, "obstacles")
    assert np.ma.count(mesh.get_array()) == 2   # two occupied columns seen from above


def test_convergence_has_both_curves_with_the_history_values():
    r = _fake_colony(_astar(tiny()))
    fig = P.plot_convergence(r, optimum=r.cost)
    ax_best, ax_mean = fig.axes[:2]
    (best,) = _by_gid(ax_best.lines, "iteration_best:fake")
    (mean,) = _by_gid(ax_mean.lines, "mean:fake")
    np.testing.assert_allclose(best.get_ydata(), r.history["iteration_best_cost"])
    np.testing.assert_allclose(mean.get_ydata(), r.history["mean_cost"])
    assert np.isnan(mean.get_ydata()[2])
    assert _by_gid(ax_best.lines, "best_so_far:fake")
    assert _by_gid(ax_best.lines, "optimum") and _by_gid(ax_mean.lines, "optimum")


def test_band_over_seeds_is_the_median_with_a_band():
    base = _astar(tiny())
    runs = [_fake_colony(base, seed=s) for s in range(5)]
    fig = P.plot_convergence_band({"fake": runs}, optimum=base.cost)
    ax_best = fig.axes[0]
    (med,) = _by_gid(ax_best.lines, "iteration_best:fake")
    stack = np.array([r.history["iteration_best_cost"] for r in runs])
    np.testing.assert_allclose(med.get_ydata(), np.median(stack, axis=0))
    (fill,) = _by_gid(ax_best.collections, "band:fake")
    assert isinstance(fill, PolyCollection)


def test_band_pads_runs_that_stopped_early():
    base = _astar(tiny())
    a = _fake_colony(base, n=10)
    b = _fake_colony(base, n=6, seed=1)
    med, lo, hi = P.band([a, b], "best_cost", pad_last=True)
    assert len(med) == 10 and np.all(np.isfinite(med))
    assert lo[-1] <= med[-1] <= hi[-1]


def test_exact_result_has_no_history_to_plot():
    with pytest.raises(InvalidParameterError, match="history"):
        P.plot_convergence(_astar(tiny()))


def test_results_on_different_maps_are_refused():
    a = _astar(tiny())
    other = VoxelGrid(np.zeros((4, 3, 2), bool))
    b = _astar(other)
    with pytest.raises(InvalidParameterError, match="share one grid"):
        P.plot_path_3d([a, b])


def test_unsolved_result_is_listed_without_a_line():
    g = tiny()
    r = dataclasses.replace(_astar(g), status="not_found", path=np.empty((0, 3), np.int64))
    fig = P.plot_path_3d(r)
    (line,) = _by_gid(fig.axes[0].lines, "path:astar")
    assert len(line.get_data_3d()[0]) == 0


def test_save_figure_writes_png_and_svg_whole(tmp_path):
    fig = P.plot_path_3d(_astar(tiny()))
    written = P.save_figure(fig, tmp_path / "sub" / "path.png")
    assert [p.name for p in written] == ["path.png", "path.svg"]
    assert written[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert b"<svg" in written[1].read_bytes()[:400]
    assert not list((tmp_path / "sub").glob("*.tmp"))


def test_save_figure_failure_leaves_no_file(tmp_path):
    fig = P.plot_path_3d(_astar(tiny()))
    with pytest.raises(ValueError):
        P.save_figure(fig, tmp_path / "bad", formats=("nosuchformat",))
    assert list(tmp_path.iterdir()) == []
