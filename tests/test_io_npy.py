"""The .npy format: a boolean or 0/1 array round trip (placement is lost), and other arrays or
files refused with a MapFormatError naming the file."""

import numpy as np
import pytest

from antpath import MapFormatError, VoxelGrid
from antpath.io.npy import read_npy, write_npy
from helpers import some_grid


def test_npy_round_trip_and_placement_loss(tmp_path):
    g = VoxelGrid(some_grid().occupancy, cell_size=0.2, origin=(1, 2, 3))
    write_npy(g, tmp_path / "m.npy")
    arr = np.load(tmp_path / "m.npy")
    assert arr.dtype == bool and arr.shape == (3, 4, 2)
    back = read_npy(tmp_path / "m.npy")
    assert back.occupancy.tolist() == g.occupancy.tolist() and back.cell_size == 1.0


@pytest.mark.parametrize("dtype", [np.uint8, np.int64])
def test_npy_accepts_zero_one_numbers(tmp_path, dtype):
    np.save(tmp_path / "m.npy", some_grid().occupancy.astype(dtype))
    assert read_npy(tmp_path / "m.npy").occupancy.tolist() == some_grid().occupancy.tolist()


def test_npy_refuses_a_float_array_even_of_zeros_and_ones(tmp_path):
    # docs say boolean: a float grid is a cost or distance field saved by mistake
    np.save(tmp_path / "m.npy", some_grid().occupancy.astype(np.float32))
    with pytest.raises(MapFormatError, match="got a float array"):
        read_npy(tmp_path / "m.npy")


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
