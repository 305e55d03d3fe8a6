"""OctoMap (.bt binary, .ot full): trees built through the binding, round trips keeping cell
size and origin, the 16-bit key range, and malformed or cut files giving one-line
MapFormatErrors."""

import numpy as np
import pytest

import antpath.io as io
from antpath import MapFormatError, VoxelGrid
from antpath.io.octomap import read_octomap, write_octomap
from helpers import assert_refused, err_line, grid, write

pyoctomap = pytest.importorskip("pyoctomap")


def placed_grid() -> VoxelGrid:
    """Two occupied cells of 0.2 m, the grid placed off the world origin on the lattice."""
    return grid((4, 3, 2), blocked=[(1, 1, 0), (3, 2, 1)], cell_size=0.2,
                origin=(0.4, -0.6, 0.2))


def test_octree_built_through_the_binding(tmp_path):
    res = 0.1
    tree = pyoctomap.OcTree(res)
    for p in [(0.05, 0.05, 0.05), (0.25, 0.15, 0.05)]:
        tree.updateNode(np.array(p), True)
    tree.updateNode(np.array((0.35, 0.35, 0.35)), False)
    # a whole 2x2x2 block of occupied voxels: the library prunes it to one 0.2 m leaf
    for x in (0.45, 0.55):
        for y in (0.45, 0.55):
            for z in (0.45, 0.55):
                tree.updateNode(np.array((x, y, z)), True)
    tree.updateInnerOccupancy()
    assert any(it.getSize() > res * 1.5 for it in tree.begin_leafs())
    path = tmp_path / "room.bt"
    assert tree.writeBinary(str(path))
    g = read_octomap(path)
    assert g.cell_size == pytest.approx(res)
    assert g.origin.tolist() == [0.0, 0.0, 0.0]
    assert g.shape == (6, 6, 6)
    want = {(0, 0, 0), (2, 1, 0)} | {(x, y, z) for x in (4, 5) for y in (4, 5) for z in (4, 5)}
    assert {tuple(c) for c in np.argwhere(g.occupancy).tolist()} == want
    # coarser: a cell is occupied iff it overlaps an occupied leaf
    g2 = read_octomap(path, resolution=0.2)
    assert g2.cell_size == 0.2 and g2.shape == (3, 3, 3)
    assert {tuple(c) for c in np.argwhere(g2.occupancy).tolist()} == {(0, 0, 0), (1, 0, 0),
                                                                      (2, 2, 2)}
    # unknown space blocked: only the free leaf at (3, 3, 3) stays free
    g3 = read_octomap(path, unknown="occupied")
    assert (~g3.occupancy).sum() == 1 and not g3.occupancy[3, 3, 3]
    # the full .ot format holds the same tree
    assert tree.write(str(tmp_path / "room.ot"))
    assert read_octomap(tmp_path / "room.ot") == g


def test_octomap_round_trip_keeps_cell_size_and_origin(tmp_path):
    g = placed_grid()
    for suffix in (".bt", ".ot"):
        back = read_octomap(write_octomap(g, tmp_path / f"t{suffix}"))
        assert back.cell_size == g.cell_size
        assert np.array_equal(back.origin, g.origin)
        assert np.array_equal(back.occupancy, g.occupancy)


# ------------------------------------------------------------------ the key range
def test_octomap_write_needs_a_lattice_origin(tmp_path):
    g = VoxelGrid(np.ones((2, 2, 2), bool), cell_size=0.5, origin=(0.1, 0, 0))
    with pytest.raises(MapFormatError, match="whole number"):
        io.save_map(g, tmp_path / "x.bt")
    assert not (tmp_path / "x.bt").exists()


@pytest.mark.parametrize("suffix", [".bt", ".ot"])
def test_octomap_round_trip_at_the_edges_of_the_key_range(tmp_path, suffix):
    occ = np.random.default_rng(3).random((3, 3, 2)) < 0.5
    # cells -32768 .. 32767 fit the 16-bit keys; float32 leaf centres at 3.3 km still snap
    g = VoxelGrid(occ, cell_size=0.1, origin=(3276.5, -3276.8, 0.0))
    assert read_octomap(io.save_map(g, tmp_path / f"edge{suffix}")) == g
    far = VoxelGrid(occ, cell_size=0.1, origin=(3276.6, 0.0, 0.0))  # last cell at key 2^15
    with pytest.raises(MapFormatError, match="key range") as exc:
        io.save_map(far, tmp_path / f"far{suffix}")
    err_line(exc)
    assert not (tmp_path / f"far{suffix}").exists()


def test_octomap_write_far_beyond_the_key_range_is_refused(tmp_path):
    occ = np.zeros((4, 3, 2), bool)
    occ[1, 1, 0] = True
    g = VoxelGrid(occ, cell_size=0.1, origin=(4000.0, 0.0, 0.0))
    with pytest.raises(MapFormatError, match="key range"):
        write_octomap(g, tmp_path / "far.bt")
    assert not (tmp_path / "far.bt").exists()


# ------------------------------------------------------------------ malformed files
@pytest.mark.parametrize("content, match", [
    (b"garbage\n", "must start with"),
    (b"# Octomap OcTree file\nid OcTree\nsize 1\nres 0.1\ndata\n", "looks like a .ot"),
    (b"# Octomap OcTree binary file\nid ColorOcTree\nsize 1\nres 0.1\ndata\n", "ColorOcTree"),
    (b"# Octomap OcTree binary file\nres 0.1\ndata\n", "no 'id'"),
])
def test_octomap_malformed_headers(tmp_path, content, match):
    assert_refused(tmp_path / "bad.bt", content, match, read=read_octomap)


def test_octomap_truncated_data_is_an_error(tmp_path, capfd):
    g = VoxelGrid(np.random.default_rng(1).random((8, 8, 4)) < 0.3, cell_size=0.5)
    io.save_map(g, tmp_path / "ok.bt")
    data = (tmp_path / "ok.bt").read_bytes()
    (tmp_path / "cut.bt").write_bytes(data[: len(data) - 40])
    with pytest.raises(MapFormatError, match="malformed OctoMap file") as exc:
        read_octomap(tmp_path / "cut.bt")
    err_line(exc)
    assert "ERROR" not in capfd.readouterr().err  # the library's own message is captured


def test_truncated_ot_file_is_a_map_format_error(tmp_path):
    g = placed_grid()
    write_octomap(g, tmp_path / "t.ot")
    data = (tmp_path / "t.ot").read_bytes()
    cut = write(tmp_path / "cut.ot", data[:len(data) // 2])
    with pytest.raises(MapFormatError):
        read_octomap(cut)


@pytest.mark.parametrize("suffix", [".bt", ".ot"])
def test_octomap_cut_anywhere_in_the_data_is_an_error(tmp_path, suffix):
    g = VoxelGrid(np.random.default_rng(2).random((5, 4, 3)) < 0.3, cell_size=0.5)
    data = io.save_map(g, tmp_path / f"ok{suffix}").read_bytes()
    body = data.index(b"\ndata\n") + 6
    for cut in range(body, len(data)):
        (tmp_path / f"cut{suffix}").write_bytes(data[:cut])
        with pytest.raises(MapFormatError, match="malformed OctoMap file"):
            read_octomap(tmp_path / f"cut{suffix}")


def test_octomap_missing_file(tmp_path):
    with pytest.raises(MapFormatError, match="no such file"):
        read_octomap(tmp_path / "nope.bt")
