"""Point clouds (.ply ascii/binary, .pcd ascii/binary/binary_compressed, .xyz; LAS/LAZ in
test_io_las.py): voxelisation on the world
lattice, hand-made files of each format, and malformed files giving one-line
MapFormatErrors."""

import numpy as np
import pytest

import antpath.io as io
from antpath import MapFormatError
from antpath.io.pointcloud import read_pointcloud, voxelize_points
from helpers import assert_refused, write


def pcd(points_line: str, *, count="1 1 1", mode="ascii") -> str:
    """A one-point PCD header with the ``POINTS`` line and field ``COUNT`` given."""
    return ("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT " + count
            + "\nWIDTH 1\nHEIGHT 1\n" + points_line + "\nDATA " + mode + "\n")


def ply_binary(points, order="<", with_faces=True):
    n = len(points)
    fmt = "binary_little_endian" if order == "<" else "binary_big_endian"
    head = (f"ply\nformat {fmt} 1.0\ncomment made by a test\nelement vertex {n}\n"
            f"property float x\nproperty float y\nproperty float z\nproperty uchar red\n")
    if with_faces:
        head += "element face 1\nproperty list uchar int vertex_indices\n"
    head += "end_header\n"
    dt = np.dtype([("x", order + "f4"), ("y", order + "f4"), ("z", order + "f4"),
                   ("red", "u1")])
    arr = np.zeros(n, dtype=dt)
    for i, p in enumerate(points):
        arr[i] = (*p, 200)
    tail = bytes([3]) + np.array([0, 1, 2], dtype=order + "i4").tobytes() if with_faces else b""
    return head.encode() + arr.tobytes() + tail


# ------------------------------------------------------------------ voxelisation
def test_voxelisation_lattice_is_anchored_at_the_world_origin():
    pts = [(0.05, 0.05, 0.05), (0.31, -0.01, 0.0), (np.nan, 0, 0)]
    g = voxelize_points(pts, 0.1)
    assert g.origin.tolist() == [0.0, -0.1, 0.0]
    assert g.shape == (4, 2, 1)
    assert {tuple(c) for c in np.argwhere(g.occupancy).tolist()} == {(0, 1, 0), (3, 0, 0)}


def test_too_fine_a_resolution_is_refused(tmp_path):
    (tmp_path / "c.xyz").write_text("0 0 0\n100 100 100\n")
    with pytest.raises(MapFormatError, match="coarser resolution"):
        read_pointcloud(tmp_path / "c.xyz", resolution=0.01)


def test_point_too_far_from_the_origin_for_the_lattice_is_refused(tmp_path):
    p = write(tmp_path / "far.xyz", "1e300 1e300 1e300\n")
    with pytest.raises(MapFormatError, match="too far from the origin"):
        read_pointcloud(p, resolution=0.1)


# ------------------------------------------------------------------ the formats
@pytest.mark.parametrize("order", ["<", ">"])
def test_ply_binary(tmp_path, order):
    pts = [(0.25, 0.25, 0.25), (1.25, 0.75, 0.25), (0.75, 0.25, 1.75)]
    path = write(tmp_path / "c.ply", ply_binary(pts, order))
    g = read_pointcloud(path, resolution=0.5)
    assert g.origin.tolist() == [0, 0, 0] and g.shape == (3, 2, 4)
    assert {tuple(c) for c in np.argwhere(g.occupancy).tolist()} == {(0, 0, 0), (2, 1, 0),
                                                                     (1, 0, 3)}


def test_ply_ascii_with_extra_properties_and_the_default_resolution(tmp_path):
    path = tmp_path / "c.ply"
    path.write_text("ply\nformat ascii 1.0\nelement vertex 2\nproperty float nx\n"
                    "property float x\nproperty float y\nproperty float z\nend_header\n"
                    "9 0.01 0.01 0.01\n9 0.29 0.01 0.01\n")
    g = io.load_map(path)
    assert g.cell_size == 0.1 and g.shape == (3, 1, 1)
    assert g.occupancy[:, 0, 0].tolist() == [True, False, True]


def test_pcd_binary_with_nans_and_padding_fields(tmp_path):
    dt = np.dtype([("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("_", "<f4"), ("rgb", "<f4")])
    arr = np.zeros(3, dtype=dt)
    arr[0] = (0.1, 0.1, 0.1, 0, 0)
    arr[1] = (np.nan, np.nan, np.nan, 0, 0)
    arr[2] = (0.9, 0.1, 0.1, 0, 0)
    head = ("# .PCD v0.7\nVERSION 0.7\nFIELDS x y z _ rgb\nSIZE 4 4 4 4 4\nTYPE F F F F F\n"
            "COUNT 1 1 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\n"
            "DATA binary\n")
    path = write(tmp_path / "c.pcd", head.encode() + arr.tobytes())
    g = read_pointcloud(path, resolution=0.5)
    assert g.shape == (2, 1, 1) and g.occupancy.all()


def test_pcd_ascii_and_xyz(tmp_path):
    (tmp_path / "c.pcd").write_text("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                                    "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 1 1\n2 1 1\n")
    g = read_pointcloud(tmp_path / "c.pcd", resolution=1.0)
    assert g.shape == (2, 1, 1) and g.origin.tolist() == [1, 1, 1]
    (tmp_path / "c.xyz").write_text("# a comment\n1, 1, 1, 255\n\n2\t1\t1\n")
    assert read_pointcloud(tmp_path / "c.xyz", resolution=1.0) == g


# ------------------------------------------------------------------ malformed files
@pytest.mark.parametrize("name, content, match", [
    ("a.ply", b"plx\n", "first line must be 'ply'"),
    ("a.ply", b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", "end_header"),
    ("a.ply", b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n",
     "no y, z property"),
    ("a.ply", b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
              b"property float z\nend_header\n1 2 3\n", "ends early"),
    ("a.ply", b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
              b"property float z\nend_header\n1 two 3\n", "line 8"),
    ("a.ply", b"ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
              b"property float y\nproperty float z\nend_header\n" + bytes(12), "ends early"),
    ("a.ply", b"ply\nformat ebcdic 1.0\nend_header\n", "unknown PLY format"),
    ("a.pcd", b"VERSION 0.7\nFIELDS x y\nSIZE 4 4\nTYPE F F\nPOINTS 1\nDATA ascii\n1 2\n",
     "no z field"),
    ("a.pcd", b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\n"
              b"DATA binary_compressed\n", "binary_compressed PCD data ends before its sizes"),
    ("a.pcd", b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 2\nDATA binary\n"
              + bytes(12), "ends early"),
    ("a.pcd", b"FIELDS x y z\nSIZE 4 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 2 3\n", "disagree"),
    ("a.xyz", b"1 2 3\n4 5\n", "line 2"),
    ("a.xyz", b"# nothing here\n", "no finite points"),
])
def test_point_clouds_malformed(tmp_path, name, content, match):
    assert_refused(tmp_path / name, content, match)


def test_binary_ply_duplicate_property_is_a_map_format_error(tmp_path):
    head = ("ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n"
            "property float x\nproperty float y\nproperty float z\nend_header\n")
    p = write(tmp_path / "dup.ply", head.encode() + np.zeros(4, "<f4").tobytes())
    with pytest.raises(MapFormatError):
        read_pointcloud(p)


def test_pcd_negative_points_ascii_is_a_map_format_error(tmp_path):
    p = write(tmp_path / "neg.pcd", pcd("POINTS -1") + "1 2 3\n")
    with pytest.raises(MapFormatError):
        read_pointcloud(p)


def test_pcd_negative_points_binary_is_a_map_format_error(tmp_path):
    p = write(tmp_path / "negb.pcd",
              pcd("POINTS -2", mode="binary").encode() + np.zeros(3, "<f4").tobytes())
    with pytest.raises(MapFormatError):
        read_pointcloud(p)


def test_pcd_huge_field_count_is_a_map_format_error(tmp_path):
    p = write(tmp_path / "big.pcd", pcd("POINTS 1", count="1 1 1000000000000000000",
                                        mode="binary"))
    with pytest.raises(MapFormatError):
        read_pointcloud(p)


def test_pcd_xyz_field_with_count_2_is_a_map_format_error(tmp_path):
    p = write(tmp_path / "xc.pcd", pcd("POINTS 1", count="2 1 1", mode="binary").encode()
              + np.array([0.5, 7.5, 0.5, 0.5], "<f4").tobytes())
    with pytest.raises(MapFormatError, match="needs COUNT 1"):
        read_pointcloud(p, resolution=1.0)


# ------------------------------------------------------------------ binary_compressed (pypcd4)
def compressed_pcd(path, pts, fields=None):
    """A ``DATA binary_compressed`` PCD as PCL would write it, by pypcd4."""
    from pypcd4 import Encoding, PointCloud
    pts = np.asarray(pts, np.float32)
    pc = PointCloud.from_xyz_points(pts) if fields is None else \
        PointCloud.from_points(pts, fields, (np.float32,) * len(fields))
    pc.save(path, encoding=Encoding.BINARY_COMPRESSED)
    assert b"DATA binary_compressed" in path.read_bytes()
    return path


def test_pcd_binary_compressed_is_read(tmp_path):
    pts = [(0.25, 0.25, 0.25), (1.25, 0.75, 0.25), (0.75, 0.25, 1.75)] * 6
    g = read_pointcloud(compressed_pcd(tmp_path / "c.pcd", pts), resolution=0.5)
    assert g.origin.tolist() == [0, 0, 0] and g.shape == (3, 2, 4)
    assert {tuple(c) for c in np.argwhere(g.occupancy).tolist()} == {(0, 0, 0), (2, 1, 0),
                                                                     (1, 0, 3)}


def test_pcd_binary_compressed_with_extra_fields_and_nans(tmp_path):
    pts = [(9, 0.1, 0.1, 0.1), (9, np.nan, np.nan, np.nan), (9, 0.9, 0.1, 0.1)] * 6
    path = compressed_pcd(tmp_path / "c.pcd", pts, fields=("intensity", "x", "y", "z"))
    g = io.load_map(path, resolution=0.5)
    assert g.shape == (2, 1, 1) and g.occupancy.all()


def _sizes(data: bytes) -> int:
    return data.index(b"DATA binary_compressed\n") + len(b"DATA binary_compressed\n")


@pytest.mark.parametrize("damage, match", [
    (lambda d, i: d[:i + 4], "ends before its sizes"),
    (lambda d, i: d[:i + 4] + np.uint32(2**31).tobytes() + d[i + 8:], "uncompressed"),
    (lambda d, i: d[:i] + np.uint32(2**31).tobytes() + d[i + 4:], "ends early"),
    (lambda d, i: d[:i + 8] + bytes(len(d) - i - 8), "malformed binary_compressed"),
    (lambda d, i: d[:-3], "ends early"),
    (lambda d, i: d.replace(b"POINTS 18", b"POINTS 17").replace(b"WIDTH 18", b"WIDTH 17"),
     "uncompressed"),
])
def test_pcd_binary_compressed_damaged_is_refused_in_one_line(tmp_path, damage, match):
    pts = [(0.25, 0.25, 0.25), (1.25, 0.75, 0.25), (0.75, 0.25, 1.75)] * 6
    good = compressed_pcd(tmp_path / "g.pcd", pts).read_bytes()
    assert_refused(tmp_path / "bad.pcd", damage(good, _sizes(good)), match)
