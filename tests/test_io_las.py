"""LAS and LAZ maps (through laspy + lazrs): files written by laspy itself are voxelised like
any point cloud, antpath's own LAS/LAZ round-trip exactly, and damaged files -- a lying
header, a cut, a non-LAS file -- are refused in one line naming the file, with nothing from
laspy's logger on the terminal."""

from __future__ import annotations

import laspy
import numpy as np
import pytest

from antpath import MapFormatError, VoxelGrid
from antpath.io import load_map, load_scene, save_map
from helpers import err_line


def laspy_file(path, pts, *, version="1.2", point_format=0, scale=0.001):
    """A cloud as a third-party scanner would write it: laspy, no antpath grid record."""
    header = laspy.LasHeader(point_format=point_format, version=version)
    header.scales = np.array([scale] * 3)
    header.offsets = np.zeros(3)
    las = laspy.LasData(header)
    las.x, las.y, las.z = np.asarray(pts, dtype=float).T
    with open(path, "wb") as out:
        las.write(out, do_compress=str(path).endswith(".laz"))
    return path


PTS = [(0.25, 0.25, 0.25), (1.25, 0.75, 0.25), (0.75, 0.25, 1.75)]
CELLS = {(0, 0, 0), (2, 1, 0), (1, 0, 3)}


def refused(path, match):
    with pytest.raises(MapFormatError, match=match) as exc:
        load_scene(path).grid  # noqa: B018 - deferred scenes voxelise on first use
    line = err_line(exc)
    assert str(path) in line and "Traceback" not in line and " object at 0x" not in line
    return line


@pytest.mark.parametrize("suffix", [".las", ".laz"])
@pytest.mark.parametrize("version, point_format", [("1.2", 0), ("1.2", 3), ("1.4", 6)])
def test_a_scanners_las_and_laz_are_voxelised(tmp_path, suffix, version, point_format):
    path = laspy_file(tmp_path / f"scan{suffix}", PTS, version=version,
                      point_format=point_format)
    g = load_map(path, resolution=0.5)
    assert g.origin.tolist() == [0, 0, 0] and g.shape == (3, 2, 4)
    assert {tuple(c) for c in np.argwhere(g.occupancy).tolist()} == CELLS
    assert load_map(path).cell_size == 0.1  # no grid record: the default resolution


@pytest.mark.parametrize("suffix", [".las", ".laz"])
def test_antpath_las_and_laz_round_trip_exactly(tmp_path, suffix):
    occ = np.zeros((5, 3, 4), bool)
    occ[0, 0, 0] = occ[4, 2, 3] = occ[2, 1, 1] = True
    g = VoxelGrid(occ, cell_size=0.3, origin=(-1.2, 7.0, 0.15), name="m")
    path = save_map(g, tmp_path / f"m{suffix}")
    with laspy.open(path) as r:
        assert r.header.are_points_compressed == (suffix == ".laz")
    back = load_map(path)
    assert back == g and back.cell_size == g.cell_size
    assert np.array_equal(back.origin, g.origin)


def test_las_of_an_empty_grid_is_refused_on_reading(tmp_path):
    path = save_map(VoxelGrid(np.zeros((2, 2, 2), bool)), tmp_path / "e.las")
    assert load_map(path).occupancy.sum() == 0  # the grid record rebuilds the empty grid
    laspy_file(tmp_path / "none.las", np.zeros((0, 3)))
    refused(tmp_path / "none.las", "no finite points")


def _header_field(data: bytes, offset: int, value: bytes) -> bytes:
    return data[:offset] + value + data[offset + len(value):]


@pytest.mark.parametrize("suffix", [".las", ".laz"])
def test_damaged_las_and_laz_are_refused_in_one_line(tmp_path, suffix, capsys):
    good = laspy_file(tmp_path / f"g{suffix}", PTS * 50).read_bytes()
    cases = {
        "not LAS": (b"PLY\n" + good[4:], "must start with 'LASF'"),
        "cut": (good[: len(good) // 2], "LA[SZ]"),
        "header only": (good[:100], "LA[SZ]"),
        # legacy point count (offset 107, uint32) far beyond the data
        "lying count": (_header_field(good, 107, np.uint32(10**9).tobytes()), "points"),
        # x scale (offset 131, float64) NaN or zero
        "nan scale": (_header_field(good, 131, np.float64(np.nan).tobytes()), "scales"),
        "zero scale": (_header_field(good, 131, np.float64(0).tobytes()), "scales"),
        "inf offset": (_header_field(good, 155, np.float64(np.inf).tobytes()), "offsets"),
    }
    for name, (data, match) in cases.items():
        path = tmp_path / f"{name.replace(' ', '_')}{suffix}"
        path.write_bytes(data)
        refused(path, match)
    out, err = capsys.readouterr()
    assert out == "" and err == ""  # laspy's logger stays quiet


def test_las_cli_plans_on_a_scanners_file(tmp_path, capsys):
    from antpath import cli
    pts = [(x / 2, y / 2, 0.25) for x in range(8) for y in range(8)]
    pts += [(1.75, y / 2, z / 2 + 0.75) for y in range(6) for z in range(2)]
    path = laspy_file(tmp_path / "room.laz", pts)
    code = cli.main(["plan", str(path), "--resolution", "0.5", "--start", "0,0,1",
                     "--goal", "7,7,1", "--quiet"])
    assert code == 0, capsys.readouterr().err


def test_a_laz_chunk_table_announcing_four_billion_chunks_is_refused(tmp_path):
    """lazrs allocates 16 bytes a chunk up front and aborts the process (not an exception)
    when 64 GiB fail: the count is checked before laspy sees the file."""
    import struct
    data = laspy_file(tmp_path / "g.laz", PTS).read_bytes()
    offset = struct.unpack_from("<I", data, 96)[0]
    table = struct.unpack_from("<q", data, offset)[0]
    bad = data[:table + 4] + struct.pack("<I", 2**32 - 1) + data[table + 8:]
    path = tmp_path / "chunks.laz"
    path.write_bytes(bad)
    refused(path, "chunk table announces 4294967295 chunks")
    path.write_bytes(data[:offset] + struct.pack("<q", 10**12) + data[offset + 8:])
    refused(path, "chunk table offset")
