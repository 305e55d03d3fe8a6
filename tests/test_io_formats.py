"""Map formats by suffix, .npy arrays, the format registry and whole-or-nothing writes."""

import os
import stat

import numpy as np
import pytest

from antpath import MapFormatError, VoxelGrid
from antpath.io import MAP_SUFFIXES, Scene, load_map, load_scene, register_format, save_map
from antpath.io import maps as maps_module
from antpath.io.atomic import atomic_write, write_bytes_atomic, write_text_atomic
from antpath.io.npy import read_npy, write_npy


def some_grid():
    occ = np.zeros((3, 4, 2), bool)
    occ[0, 1, 1] = occ[2, 3, 0] = True
    return VoxelGrid(occ, name="some")


# ------------------------------------------------------------------ dispatch
def test_known_suffixes():
    assert set(MAP_SUFFIXES) >= {".toml", ".3dmap", ".npy"}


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


def test_known_suffixes_list_every_readable_format():
    import antpath.io

    assert set(antpath.io.MAP_SUFFIXES) == set(maps_module._READERS)


def test_register_format_is_case_insensitive(tmp_path, monkeypatch):
    monkeypatch.setattr(maps_module, "_READERS", dict(maps_module._READERS))
    register_format(".VOX", lambda p: Scene(some_grid()))
    (tmp_path / "a.vox").write_text("")
    assert load_scene(tmp_path / "a.vox").grid == some_grid()


# ------------------------------------------------------------------ .npy
def test_npy_round_trip_and_placement_loss(tmp_path):
    g = VoxelGrid(some_grid().occupancy, cell_size=0.2, origin=(1, 2, 3))
    write_npy(g, tmp_path / "m.npy")
    arr = np.load(tmp_path / "m.npy")
    assert arr.dtype == bool and arr.shape == (3, 4, 2)
    back = read_npy(tmp_path / "m.npy")
    assert back.occupancy.tolist() == g.occupancy.tolist() and back.cell_size == 1.0


@pytest.mark.parametrize("dtype", [np.uint8, np.int64, np.float32])
def test_npy_accepts_zero_one_numbers(tmp_path, dtype):
    np.save(tmp_path / "m.npy", some_grid().occupancy.astype(dtype))
    assert read_npy(tmp_path / "m.npy").occupancy.tolist() == some_grid().occupancy.tolist()


@pytest.mark.parametrize("array, message", [
    (np.zeros((3, 3)), "non-empty 3D array"),
    (np.zeros((3, 0, 3)), "non-empty 3D array"),
    (np.full((2, 2, 2), 2), "boolean or 0/1"),
    (np.full((2, 2, 2), 0.5), "boolean or 0/1"),
    (np.full((2, 2, 2), np.nan), "boolean or 0/1"),
    (np.array([[["a"]]]), "boolean or 0/1"),
    (np.array([[[None]]], dtype=object), "not a valid .npy"),
])
def test_npy_rejects_other_arrays(tmp_path, array, message):
    f = tmp_path / "bad.npy"
    np.save(f, array, allow_pickle=True)
    with pytest.raises(MapFormatError, match=message) as err:
        read_npy(f)
    assert err.value.path == str(f)


def test_npy_missing_or_garbage_file(tmp_path):
    with pytest.raises(MapFormatError, match="no such file"):
        read_npy(tmp_path / "nope.npy")
    (tmp_path / "junk.npy").write_bytes(b"not numpy at all")
    with pytest.raises(MapFormatError, match="not a valid .npy"):
        read_npy(tmp_path / "junk.npy")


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
