"""The map format table (antpath.io.maps): dispatch by suffix and scene name, registered
formats, a round trip through every writable format, load_scene's voxelisation options, and
whole-or-nothing writes (antpath.io.atomic)."""

import os
import stat

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import antpath.io as io
from antpath import MapFormatError, VoxelGrid
from antpath.io import MAP_SUFFIXES, Scene, load_map, load_scene, register_format, save_map
from antpath.io import maps as maps_module
from antpath.io.atomic import atomic_write, write_bytes_atomic, write_text_atomic
from antpath.io.octomap import read_octomap
from antpath.io.scene import DeferredScene
from helpers import needs_pyoctomap, some_grid

WRITABLE = [".bt", ".ot", ".binvox", ".ply", ".pcd", ".xyz"]

occupancies = arrays(bool, st.tuples(st.integers(1, 6), st.integers(1, 6), st.integers(1, 4)))


# ------------------------------------------------------------------ dispatch
def test_known_suffixes():
    assert set(MAP_SUFFIXES) >= {".toml", ".3dmap", ".npy"}


def test_known_suffixes_list_every_readable_format():
    assert set(io.MAP_SUFFIXES) == set(maps_module._READERS)


@pytest.mark.parametrize("suffix", [".toml", ".3dmap", ".npy", ".NPY", ".Toml"])
def test_save_and_load_by_suffix(tmp_path, suffix):
    g = some_grid()
    f = tmp_path / f"room{suffix}"
    assert save_map(g, f) == f
    back = load_map(f)
    assert back.occupancy.tolist() == g.occupancy.tolist()
    # a TOML scene records the grid's name; the other formats take the file's
    assert back.name == ("some" if suffix.lower() == ".toml" else "room")
    assert isinstance(load_scene(str(f)), Scene)


@needs_pyoctomap
@settings(max_examples=15, deadline=None)
@given(occ=occupancies, suffix=st.sampled_from(WRITABLE),
       cell=st.sampled_from([0.05, 0.1, 0.25, 1.0, 2.0]),
       k=st.tuples(st.integers(-20, 20), st.integers(-20, 20), st.integers(-5, 5)))
def test_round_trip(tmp_path_factory, occ, suffix, cell, k):
    origin = np.round(np.asarray(k) * cell, 12)  # on the octree lattice, so .bt/.ot can hold it
    g = VoxelGrid(occ, cell_size=cell, origin=origin)
    path = tmp_path_factory.mktemp("rt") / f"map{suffix}"
    io.save_map(g, path)
    h = io.load_map(path)
    assert h == g, (h, g, h.origin, g.origin)


def test_builtin_scene_by_name():
    s = load_scene("lab")
    assert s.grid.name == "lab" and s.grid.shape == (10, 10, 5)
    assert load_map("lab") == s.grid


def test_unknown_names_and_suffixes(tmp_path):
    with pytest.raises(MapFormatError, match="unknown scene 'labb'; built-in scenes: .*lab"):
        load_scene("labb")
    with pytest.raises(MapFormatError, match=r"unknown map format '\.png'; known: "):
        load_scene(tmp_path / "room.png")
    (tmp_path / "plain").write_text("x")
    with pytest.raises(MapFormatError, match="unknown map format ''"):
        load_scene(tmp_path / "plain")
    with pytest.raises(MapFormatError, match=r"cannot write format '\.png'") as err:
        save_map(some_grid(), tmp_path / "room.png")
    assert err.value.path == str(tmp_path / "room.png")
    assert not (tmp_path / "room.png").exists()


def test_register_format(tmp_path, monkeypatch):
    monkeypatch.setattr(maps_module, "_READERS", dict(maps_module._READERS))
    monkeypatch.setattr(maps_module, "_WRITERS", dict(maps_module._WRITERS))
    seen = {}

    def writer(grid, path, scene):
        seen["scene"] = scene
        np.savetxt(path, grid.occupancy.reshape(-1).astype(int), fmt="%d",
                   header=" ".join(map(str, grid.shape)))

    def reader(path):
        with open(path) as fh:
            shape = tuple(int(v) for v in fh.readline()[1:].split())
        occ = np.loadtxt(path, dtype=int).astype(bool).reshape(shape)
        return Scene(VoxelGrid(occ, name="custom"), "from text", {})

    register_format(".vox", reader, writer)
    g = some_grid()
    save_map(g, tmp_path / "a.vox", scene=Scene(g, "s"))
    assert seen["scene"].description == "s"
    s = load_scene(tmp_path / "a.vox")
    assert s.grid.occupancy.tolist() == g.occupancy.tolist()
    assert s.description == "from text"


def test_register_format_is_case_insensitive(tmp_path, monkeypatch):
    monkeypatch.setattr(maps_module, "_READERS", dict(maps_module._READERS))
    register_format(".VOX", lambda p: Scene(some_grid()))
    (tmp_path / "a.vox").write_text("")
    assert load_scene(tmp_path / "a.vox").grid == some_grid()


# ------------------------------------------------------------------ voxelisation options
def test_point_cloud_scene_is_read_once_and_voxelised_at_the_chosen_resolution(tmp_path):
    cloud = tmp_path / "hall.xyz"
    cloud.write_text("5 5 5\n605 605 65\n")  # far too many cells at the default 0.1 m
    scene = io.load_scene(cloud)
    assert isinstance(scene, DeferredScene) and not scene.voxelised
    grid = scene.voxelise(resolution=10)
    assert grid.cell_size == 10 and grid.shape == (61, 61, 7)
    assert scene.grid is grid
    with pytest.raises(MapFormatError, match="coarser resolution"):
        _ = io.load_scene(cloud).grid  # the default still refuses it
    with pytest.raises(MapFormatError, match="no such file"):
        io.load_scene(tmp_path / "missing.xyz")  # a missing file still fails at once


@needs_pyoctomap
def test_octomap_scene_takes_resolution_and_unknown(tmp_path):
    occ = np.zeros((4, 4, 2), bool)
    occ[1, 1, 0] = True
    io.save_map(VoxelGrid(occ, cell_size=0.5), tmp_path / "m.bt")
    scene = io.load_scene(tmp_path / "m.bt")
    grid = scene.voxelise(resolution=1.0, unknown="occupied")
    assert grid.cell_size == 1.0
    assert grid == read_octomap(tmp_path / "m.bt", resolution=1.0, unknown="occupied")


# ------------------------------------------------------------------ atomic writes
def test_atomic_write_replaces_whole_and_creates_folders(tmp_path):
    f = tmp_path / "deep" / "er" / "out.txt"
    assert write_text_atomic(f, "one\n") == f
    assert f.read_text() == "one\n"
    write_bytes_atomic(f, b"two")
    assert f.read_bytes() == b"two"
    assert os.listdir(f.parent) == ["out.txt"]          # no temporary file left behind


def test_atomic_write_leaves_the_old_file_on_failure(tmp_path):
    f = tmp_path / "out.txt"
    f.write_text("old")

    def broken(tmp):
        with open(tmp, "w") as fh:
            fh.write("half")
        raise RuntimeError("disk on fire")

    with pytest.raises(RuntimeError, match="disk on fire"):
        atomic_write(f, broken)
    assert f.read_text() == "old"
    assert os.listdir(tmp_path) == ["out.txt"]
    with pytest.raises(RuntimeError):
        atomic_write(tmp_path / "new.txt", broken)
    assert os.listdir(tmp_path) == ["out.txt"]


def test_atomic_write_in_the_current_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    write_text_atomic("here.txt", "x")
    assert (tmp_path / "here.txt").read_text() == "x"


def test_writing_onto_a_folder_fails_cleanly(tmp_path):
    (tmp_path / "taken").mkdir()
    with pytest.raises(OSError):
        write_text_atomic(tmp_path / "taken", "x")
    assert os.listdir(tmp_path) == ["taken"]


def test_atomic_write_honours_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        write_text_atomic(tmp_path / "out.txt", "x")
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(tmp_path / "out.txt").st_mode) == 0o644
