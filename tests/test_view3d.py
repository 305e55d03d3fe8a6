"""The interactive view: its data, a self-contained file, and a real headless browser."""

import io
import os
import shutil

import numpy as np
import pytest

from antpath import AStar, CostModel, Problem, VoxelGrid
from antpath.viz import view3d as V
from helpers import lab, tiny


def test_obstacle_mesh_keeps_only_outer_faces():
    one = np.zeros((3, 3, 3), bool)
    one[1, 1, 1] = True
    v, t = V.obstacle_mesh(VoxelGrid(one))
    assert t.shape == (12, 3) and v.shape == (24, 3)      # 6 faces, 2 triangles each
    np.testing.assert_allclose(v.min(axis=0), [1, 1, 1])
    np.testing.assert_allclose(v.max(axis=0), [2, 2, 2])
    two = one.copy()
    two[2, 1, 1] = True
    _, t2 = V.obstacle_mesh(VoxelGrid(two))
    assert len(t2) == 2 * 10                                # the shared face is hidden
    empty, te = V.obstacle_mesh(VoxelGrid(np.zeros((2, 2, 2), bool)))
    assert len(empty) == 0 and len(te) == 0


def test_obstacle_mesh_is_placed_in_metres():
    occ = np.zeros((2, 2, 2), bool)
    occ[1, 0, 0] = True
    v, _ = V.obstacle_mesh(VoxelGrid(occ, cell_size=0.5, origin=(10, 0, 0)))
    np.testing.assert_allclose(v.min(axis=0), [10.5, 0, 0])
    np.testing.assert_allclose(v.max(axis=0), [11.0, 0.5, 0.5])


def test_cost_so_far_ends_at_the_result_cost():
    r = AStar().solve(lab("case1", cost=CostModel(2.0)))
    w, length, climb = V.cost_so_far(r)
    assert w[0] == length[0] == climb[0] == 0.0
    assert np.all(np.diff(w) > 0)
    assert w[-1] == pytest.approx(r.cost, rel=1e-12)
    assert length[-1] == pytest.approx(r.length, rel=1e-12)
    assert climb[-1] == pytest.approx(r.climb, rel=1e-12)


def test_scene_figure_traces_and_hover_text():
    g = tiny()
    r = AStar().solve(Problem(g, (0, 1, 0), (3, 1, 0)))
    fig = V.scene_figure(g, [r], labels=["exact"])
    types = [t.type for t in fig.data]
    assert types == ["mesh3d", "scatter3d", "scatter3d", "scatter3d"]
    assert fig.data[0].name.startswith("obstacles")
    path = fig.data[1]
    np.testing.assert_allclose(np.c_[path.x, path.y, path.z], r.path_m)
    last = path.text[-1]
    x, y, z = r.path[-1]
    assert f"cell ({x}, {y}, {z})" in last
    assert f"number {g.cell_to_number(r.path[-1])}" in last
    assert f"W so far {r.cost:.4f}" in last
    assert fig.layout.scene.aspectmode == "manual"
    ar = fig.layout.scene.aspectratio
    assert (ar.x, ar.y, ar.z) == pytest.approx((1.0, 0.75, 0.5))


def test_write_html_is_self_contained(tmp_path):
    g = tiny()
    r = AStar().solve(Problem(g, (0, 1, 0), (3, 1, 0)))
    out = tmp_path / "v.html"
    V.write_html(V.scene_figure(g, r), out)
    html = out.read_text(encoding="utf-8")
    assert f'id="{V.DIV_ID}"' in html
    assert "<script src=" not in html          # nothing fetched from a CDN
    assert len(html) > 1_000_000               # plotly.js itself is embedded


def test_write_html_into_a_folder_names_the_path_given(tmp_path):
    from antpath import InvalidParameterError

    g = tiny()
    folder = tmp_path / "view"
    folder.mkdir()
    with pytest.raises(InvalidParameterError, match="is a folder") as exc:
        V.write_html(V.scene_figure(g), folder)
    assert str(folder) in str(exc.value) and ".tmp" not in str(exc.value)
    assert [p.name for p in tmp_path.iterdir()] == ["view"]


# ------------------------------------------------------------------ the real browser
CHROMIUM = shutil.which("chromium") or ("/usr/bin/chromium"
                                        if os.path.exists("/usr/bin/chromium") else None)
IN_CI = os.environ.get("CI", "").lower() == "true"
LAUNCH_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
               "--no-first-run", "--disable-background-networking",
               "--disable-component-update", "--disable-sync",
               # WebGL through the software rasteriser, since there is no GPU
               "--enable-unsafe-swiftshader"]


def _browser_or_skip():
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        sync_playwright = None
    missing = [what for what, ok in (("chromium (apt-get install chromium)", CHROMIUM),
                                     ("playwright (pip install playwright)", sync_playwright))
               if not ok]
    if missing:
        msg = "headless browser test needs " + " and ".join(missing)
        if IN_CI:
            pytest.fail(msg + " -- .ci/run must install it")
        pytest.skip(msg)
    return sync_playwright


def _pixels(png: bytes) -> np.ndarray:
    import matplotlib.image as mpimg
    return (mpimg.imread(io.BytesIO(png), format="png")[..., :3] * 255).astype(int)


def test_html_view_renders_in_headless_chromium(tmp_path):
    sync_playwright = _browser_or_skip()
    problem = lab("case2")
    r = AStar().solve(problem)
    page_file = tmp_path / "view.html"
    V.write_html(V.scene_figure(problem.grid, [r]), page_file)

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=LAUNCH_ARGS)
        try:
            ctx = browser.new_context(viewport={"width": 1000, "height": 750})
            # the page must not need the network: refuse every request but the file
            ctx.route("**/*", lambda route: route.continue_()
                      if route.request.url.startswith("file:") else route.abort())
            page = ctx.new_page()
            errors = []
            page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.goto(page_file.as_uri())
            page.wait_for_function(
                f"() => {{ const d = document.getElementById('{V.DIV_ID}');"
                f" return d && d._fullLayout && d._fullLayout.scene && "
                f"d.querySelector('canvas'); }}", timeout=30_000)
            page.wait_for_timeout(500)
            info = page.evaluate(f"""() => {{
                const d = document.getElementById('{V.DIV_ID}');
                const c = d.querySelector('canvas');
                const scene = d._fullLayout.scene._scene;
                return {{types: d.data.map(t => t.type), n_points: d._fullData[1].x.length,
                         width: c.width, height: c.height,
                         webgl: !!(scene && scene.glplot && scene.glplot.gl),
                         legend: d.querySelectorAll('.legend .traces').length}};
            }}""")
            shot = page.screenshot()
            page.click("text=obstacles off")
            page.wait_for_timeout(300)
            hidden = page.evaluate(f"document.getElementById('{V.DIV_ID}').data[0].visible")
            shot_hidden = page.screenshot()
        finally:
            browser.close()

    assert errors == []
    assert info["types"] == ["mesh3d", "scatter3d", "scatter3d", "scatter3d"]
    assert info["n_points"] == len(r.path)
    assert info["webgl"] and info["width"] > 300 and info["height"] > 300
    assert info["legend"] == 4
    assert hidden == "legendonly"
    # the scene really was drawn: yellowish obstacle pixels, which go when hidden
    def yellow(img):
        r_, g_, b_ = img[..., 0], img[..., 1], img[..., 2]
        return int(((r_ > 150) & (g_ > 120) & (b_ < 120) & (r_ - b_ > 80)).sum())
    before, after = yellow(_pixels(shot)), yellow(_pixels(shot_hidden))
    assert before > 2000
    assert after < before / 10
