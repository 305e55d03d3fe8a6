"""The map commands of the CLI (``antpath.cli.maps``: convert, voxelize, scenes): exit
codes, files written or not, one-line errors (plan's own --resolution and --unknown are in
test_plan_options.py)."""


import pytest

from antpath.io import load_map, load_scene
from helpers import needs_pyoctomap, run, write

SMALL = """\
name = "small"
[grid]
size = [8, 6, 4]
cell_size = 0.25
origin = [1.0, -2.0, 0.5]
[[box]]
from = [3, 0, 0]
to = [3, 4, 3]
"""


# ------------------------------------------------------------------ convert
@pytest.mark.parametrize("suffix", [".npy", ".3dmap"])
def test_convert(capsys, tmp_path, suffix):
    f = tmp_path / f"lab{suffix}"
    code, out, _ = run(capsys, "convert", "lab", f)
    assert code == 0
    assert out == f"wrote {f}: 10x10x5, 76 occupied\n"
    assert load_map(f).occupancy.tolist() == load_map("lab").occupancy.tolist()


def test_convert_to_an_unknown_format_is_exit_2(capsys, tmp_path):
    code, out, err = run(capsys, "convert", "lab", tmp_path / "lab.png")
    assert code == 2 and out == "" and "cannot write format '.png'" in err
    assert list(tmp_path.iterdir()) == []


def test_convert_lab_to_toml_and_plan_on_it(capsys, tmp_path):
    f = tmp_path / "lab.toml"
    assert run(capsys, "convert", "lab", f)[0] == 0
    assert load_scene(f).pairs == load_scene("lab").pairs
    assert run(capsys, "plan", f, "--pair", "case1", "--planner", "astar")[0] == 0


@needs_pyoctomap
def test_cli_convert_between_the_new_formats(tmp_path, capsys):
    assert run(capsys, "convert", "lab", tmp_path / "lab.bt")[0] == 0
    assert run(capsys, "convert", tmp_path / "lab.bt", tmp_path / "lab.binvox")[0] == 0
    assert run(capsys, "convert", tmp_path / "lab.binvox", tmp_path / "lab.pcd")[0] == 0
    assert load_map(tmp_path / "lab.pcd") == load_map("lab")
    bad = write(tmp_path / "bad.pcd", "nonsense\n")
    code, _, err = run(capsys, "convert", bad, tmp_path / "x.npy")
    assert code == 2
    assert err.count("\n") == 1 and "bad.pcd" in err
    assert not (tmp_path / "x.npy").exists()


@pytest.mark.parametrize("suffix", [".3dmap", ".npy"])
def test_convert_to_a_format_without_cell_size_says_so(tmp_path, capsys, suffix):
    src = write(tmp_path / "small.toml", SMALL)
    target = tmp_path / f"small{suffix}"
    code, out, err = run(capsys, "convert", src, target)
    assert code == 0 and "cell size" in err


def test_convert_into_a_file_used_as_folder_says_why(tmp_path, capsys):
    (tmp_path / "notes.txt").write_text("x")
    code, out, err = run(capsys, "convert", "lab", tmp_path / "notes.txt" / "x.npy")
    assert code == 2 and err.count("\n") == 1
    assert "File exists" not in err and "folder" in err


# ------------------------------------------------------------------ voxelize
def test_voxelize_point_cloud_at_a_resolution(tmp_path, capsys):
    cloud = write(tmp_path / "c.xyz", "0 0 0\n1.9 1.9 0.9\n")
    code, out, _ = run(capsys, "voxelize", cloud, tmp_path / "c.npy", "--resolution", "0.5")
    assert code == 0 and "4x4x2 cells of 0.5 m" in out


@pytest.mark.parametrize("argv, needle", [
    (["lab", "--resolution", "0.5"], "--resolution does not apply to lab"),
    (["c.xyz", "--unknown", "occupied"], "--unknown does not apply to c.xyz"),
])
def test_voxelize_refuses_options_the_map_cannot_take(tmp_path, capsys, monkeypatch, argv,
                                                      needle):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "c.xyz").write_text("0 0 0\n1 1 1\n")
    code, _, err = run(capsys, "voxelize", argv[0], "out.npy", *argv[1:])
    assert code == 2 and err.count("\n") == 1 and needle in err
    assert not (tmp_path / "out.npy").exists()


def test_voxelize_resolution_on_a_voxel_map_is_refused(tmp_path, capsys):
    target = tmp_path / "lab.npy"
    code, out, err = run(capsys, "voxelize", "lab", target, "--resolution", "0.5")
    assert code == 2 and err.count("\n") == 1 and not target.exists()


# ------------------------------------------------------------------ scenes
def test_scenes_lists_the_lab(capsys):
    code, out, _ = run(capsys, "scenes")
    assert code == 0
    assert "lab: 10x10x5 cells, 76 occupied; pairs: case1 18->163, case2 7->92" in out
