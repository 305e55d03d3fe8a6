"""binvox: hand-made files that pin the voxel order and placement, run-length coding, round
trips keeping the cell size, and malformed files giving one-line MapFormatErrors."""

import numpy as np
import pytest

import antpath.io as io
from antpath import VoxelGrid
from antpath.io.binvox import read_binvox, write_binvox
from helpers import assert_refused, write


def binvox_bytes(dims, flat_values, translate=(0, 0, 0), scale=1.0, version=1):
    head = (f"#binvox {version}\ndim {dims[0]} {dims[1]} {dims[2]}\n"
            f"translate {translate[0]} {translate[1]} {translate[2]}\nscale {scale}\ndata\n")
    out = bytearray()
    for v in flat_values:
        out += bytes((v, 1))
    return head.encode() + bytes(out)


def test_binvox_voxel_order_and_placement(tmp_path):
    # 2x2x2: index = x*W*H + z*W + y; set only index 1 (y=1) and index 2 (z=1)
    flat = [0] * 8
    flat[1] = 1
    flat[2] = 1
    flat[4] = 3  # version 2 values: x=1 voxel, nonzero means set
    path = write(tmp_path / "m.binvox", binvox_bytes((2, 2, 2), flat, translate=(1.5, -2, 0.25),
                                                     scale=3.0, version=2))
    g = read_binvox(path)
    assert g.cell_size == 1.5 and g.origin.tolist() == [1.5, -2.0, 0.25]
    assert {tuple(c) for c in np.argwhere(g.occupancy).tolist()} == {(0, 1, 0), (0, 0, 1),
                                                                     (1, 0, 0)}


def test_binvox_runs_longer_than_255(tmp_path):
    g = VoxelGrid(np.ones((10, 10, 5), bool), cell_size=0.5)
    io.save_map(g, tmp_path / "full.binvox")
    assert io.load_map(tmp_path / "full.binvox") == g


def test_binvox_round_trip_keeps_a_cell_size_of_one_third(tmp_path):
    g = VoxelGrid(np.zeros((3, 2, 1), bool), cell_size=1 / 3, origin=(0.1, 0.2, 0.3))
    write_binvox(g, tmp_path / "a.binvox")
    assert read_binvox(tmp_path / "a.binvox").cell_size == g.cell_size


@pytest.mark.parametrize("content, match", [
    (b"#voxels 1\ndim 1 1 1\ndata\n\x01\x01", "not a binvox file"),
    (b"#binvox 1\ndim 2 2\ndata\n\x01\x08", "needs 3"),
    (b"#binvox 1\ndim 2 2 2\n", "no 'data'"),
    (b"#binvox 1\ndata\n", "no 'dim'"),
    (b"#binvox 1\ndim 2 2 2\ndata\n\x01\x07", "holds 7 voxels"),
    (b"#binvox 1\ndim 2 2 2\ndata\n\x01\x08\x00", "odd number"),
    (b"#binvox 1\ndim 2 2 2\nscale -1\ndata\n\x01\x08", "scale positive"),
    (b"#binvox 1\ndim 2 2 2\ncolour 1\ndata\n\x01\x08", "unknown binvox header"),
])
def test_binvox_malformed(tmp_path, content, match):
    assert_refused(tmp_path / "bad.binvox", content, match)
