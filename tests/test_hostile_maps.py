"""Hostile and absurd map files: every reader turns every malformed input into
one line naming the file; numbers that overflow are refused; geometry outside the grid is
clipped exactly, never mapped onto wrong cells."""

from __future__ import annotations

import io
import math

import numpy as np
import pytest

from antpath import MapFormatError, Problem, VoxelGrid, validate_path
from antpath.errors import AntpathError, InvalidParameterError
from antpath.io import load_scene, save_map
from antpath.io.scene import parse_scene
from antpath.validate import PathInvalid
from helpers import needs_pyoctomap


def one_line_naming(exc, path) -> None:
    msg = str(exc.value)
    assert "\n" not in msg and str(path) in msg
    assert " object at 0x" not in msg and "Traceback" not in msg


def refused(path, match=None):
    with pytest.raises(MapFormatError, match=match) as exc:
        load_scene(path).grid  # noqa: B018 - deferred scenes voxelise on first use
    one_line_naming(exc, path)
    return str(exc.value)


# ------------------------------------------------------------------ wrong maps
BOX = "[grid]\nsize = [10, 4, 3]\n[[box]]\nfrom_m = [{a}, 1, 0]\nto_m = [{b}, 2, 1]\n"


@pytest.mark.parametrize("a, b, cells", [
    ("1e19", "2e19", None),          # entirely outside: refused
    ("-1e19", "-1e18", None),
    ("-1e19", "3", range(0, 3)),      # clipped exactly at the low side
    ("7.5", "1e19", range(7, 10)),    # and at the high side
    ("-1e308", "1e308", range(0, 10)),  # corners beyond any cast: the whole row, exactly
])
def test_a_metre_box_far_outside_is_clipped_exactly_or_refused(tmp_path, a, b, cells):
    text = BOX.format(a=a, b=b)
    if cells is None:
        with pytest.raises(MapFormatError, match="entirely outside"):
            parse_scene(text)
        return
    occ = parse_scene(text).grid.occupancy
    want = np.zeros_like(occ)
    want[list(cells), 1, 0] = True
    assert np.array_equal(occ, want)


@pytest.mark.parametrize("grid_lines", [
    "cell_size = 1e308", "cell_size = 1e306\norigin = [1.79e308, 0, 0]",
    "cell_size = 1e306\norigin = [0, -1.79e308, 0]",
])
def test_positions_or_costs_that_overflow_are_refused(tmp_path, grid_lines):
    f = tmp_path / "big.toml"
    f.write_text(f"[grid]\nsize = [10, 10, 5]\n{grid_lines}\n")
    assert "floating-point range" in refused(f)


def test_voxelgrid_refuses_a_placement_beyond_floats():
    with pytest.raises(InvalidParameterError, match="floating-point range"):
        VoxelGrid(np.zeros((4, 4, 4), bool), cell_size=1e308)
    VoxelGrid(np.zeros((4, 4, 4), bool), cell_size=1e300)  # large, but every cost is finite


def test_validate_path_rejects_a_non_finite_cost():
    p = Problem(VoxelGrid(np.zeros((3, 1, 1), bool)), (0, 0, 0), (2, 0, 0))
    path = [(0, 0, 0), (1, 0, 0), (2, 0, 0)]
    assert validate_path(p, path, 2.0) == 2.0
    for bad in (math.inf, math.nan, -math.inf):
        with pytest.raises(PathInvalid, match="not finite"):
            validate_path(p, path, bad)


# ------------------------------------------------------------------ hostile files
@pytest.mark.parametrize("name, text, match", [
    ("deep.toml", "a = " + "[" * 5000 + "]" * 5000, "nested too deeply"),
    ("digits.toml", "[grid]\nsize = [10, 10, 5]\norigin = [" + "9" * 5000 + ", 0, 0]\n",
     "too many digits"),
    ("long.toml", "[grid]\nsize = [10, 10, 5]\norigin = [" + "9" * 40 + ", 0, 0]\n",
     "too large"),
    ("cells.toml", "occupied_cells = [" + "9" * 40 + "]\n[grid]\nsize = [2, 2, 2]\n",
     "out of range"),
    ("pair.toml", "[grid]\nsize = [2, 2, 2]\n[[pair]]\nstart_cell = " + "9" * 40
     + "\ngoal_cell = 1\n", "out of range"),
    ("huge.3dmap", "voxel 99999999999999999999 2 2\n", "more than"),
    ("big.3dmap", "voxel 2 2 2\n0 0 99999999999999999999\n", None),
    ("trans.binvox", "#binvox 1\ndim 1 1 1\ntranslate 1e308 0 0\nscale 1e308\ndata\n",
     None),
    ("text.npy", "just some text\n", "not a valid .npy"),
    ("cloud.xyz", "1e308 0 0\n-1e308 0 0\n", None),
    ("cloud.ply", "ply\nformat ascii 1.0\nelement vertex 99999999999999999999\n"
     "property float x\nproperty float y\nproperty float z\nend_header\n", None),
    ("cloud.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
     "POINTS 99999999999999999999\nDATA binary\n", None),
])
def test_hostile_text_files_give_one_line_naming_the_file(tmp_path, name, text, match):
    f = tmp_path / name
    f.write_text(text)
    refused(f, match)


def _npy(shape=(2, 2, 2), dtype=bool) -> bytes:
    buf = io.BytesIO()
    np.save(buf, np.zeros(shape, dtype))
    return buf.getvalue()


@pytest.mark.parametrize("mutate, match", [
    (lambda b: b.replace(b"}", b" "), "malformed header"),              # dict not closed
    (lambda b: b.replace(b"(2, 2, 2)", b"(22222222222222222222, 2, 2)"), "more than"),
    (lambda b: b.replace(b"'|b1'", b"x"), "malformed header"),          # a name, not a str
    (lambda b: b[:-3], "not a valid .npy"),                              # body cut short
    (lambda b: _npy(dtype=np.float64), "float array"),
])
def test_hostile_npy_files(tmp_path, mutate, match):
    f = tmp_path / "m.npy"
    f.write_bytes(mutate(_npy()))
    msg = refused(f, match)
    assert "pickled" not in msg and "ast." not in msg


def test_a_folder_as_map_says_so(tmp_path):
    msg = refused(tmp_path, "is a folder")
    assert "unknown map format" not in msg


@needs_pyoctomap
@pytest.mark.parametrize("suffix", [".bt", ".ot"])
def test_octomap_absurd_resolution_refused_without_library_noise(tmp_path, capfd, suffix):
    g = VoxelGrid(np.eye(4, dtype=bool)[:, :, None].repeat(2, 2))
    src = tmp_path / f"o{suffix}"
    save_map(g, src)
    data = src.read_bytes()
    i = data.index(b"res ")
    j = data.index(b"\n", i)
    bad = tmp_path / f"bad{suffix}"
    bad.write_bytes(data[:i] + b"res 1e300" + data[j:])
    capfd.readouterr()
    assert "resolution" in refused(bad)
    out, err = capfd.readouterr()
    assert out == "" and err == ""


def test_every_reader_error_is_an_antpath_error(tmp_path):
    # the net under the readers: whatever a parser raises becomes MapFormatError
    from antpath.io import maps

    def explode(path):
        raise RecursionError("maximum recursion depth exceeded <ast.Name object at 0x7f>")
    maps.register_format(".boom", reader=explode)
    try:
        f = tmp_path / "x.boom"
        f.write_text("")
        with pytest.raises(AntpathError) as exc:
            load_scene(f)
        one_line_naming(exc, f)
    finally:
        maps._READERS.pop(".boom")
