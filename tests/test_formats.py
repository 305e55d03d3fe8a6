"""Map formats: OctoMap (.bt/.ot), binvox, point clouds (.ply/.pcd/.xyz).

Round trips where a format can be written, hand-made files that pin the format's conventions
(voxel order, placement, endianness), and malformed inputs that must give the one-line
MapFormatError.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import antpath.io as io
from antpath import MapFormatError, VoxelGrid
from antpath.cli import main
from antpath.io.binvox import read_binvox
from antpath.io.octomap import read_octomap
from antpath.io.pointcloud import read_pointcloud, voxelize_points

pyoctomap = pytest.importorskip("pyoctomap")

WRITABLE = [".bt", ".ot", ".binvox", ".ply", ".pcd", ".xyz"]

occupancies = arrays(bool, st.tuples(st.integers(1, 6), st.integers(1, 6), st.integers(1, 4)))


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


def err_line(exc) -> str:
    msg = str(exc.value)
    assert "\n" not in msg
    return msg


def assert_refused(path, content: bytes, match: str, read=io.load_map) -> None:
    """Reading ``content`` from ``path`` fails with a one-line error naming the file."""
    path.write_bytes(content)
    with pytest.raises(MapFormatError, match=match) as exc:
        read(path)
    assert str(path) in err_line(exc)


# ------------------------------------------------------------------ OctoMap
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


def test_octomap_write_needs_a_lattice_origin(tmp_path):
    g = VoxelGrid(np.ones((2, 2, 2), bool), cell_size=0.5, origin=(0.1, 0, 0))
    with pytest.raises(MapFormatError, match="whole number"):
        io.save_map(g, tmp_path / "x.bt")
    assert not (tmp_path / "x.bt").exists()


@pytest.mark.parametrize("suffix", [".bt", ".ot"])
def test_octomap_cut_anywhere_in_the_data_is_an_error(tmp_path, suffix):
    g = VoxelGrid(np.random.default_rng(2).random((5, 4, 3)) < 0.3, cell_size=0.5)
    data = io.save_map(g, tmp_path / f"ok{suffix}").read_bytes()
    body = data.index(b"\ndata\n") + 6
    for cut in range(body, len(data)):
        (tmp_path / f"cut{suffix}").write_bytes(data[:cut])
        with pytest.raises(MapFormatError, match="malformed OctoMap file"):
            read_octomap(tmp_path / f"cut{suffix}")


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


def test_octomap_missing_file(tmp_path):
    with pytest.raises(MapFormatError, match="no such file"):
        read_octomap(tmp_path / "nope.bt")


# ------------------------------------------------------------------ binvox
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
    path = tmp_path / "m.binvox"
    path.write_bytes(binvox_bytes((2, 2, 2), flat, translate=(1.5, -2, 0.25), scale=3.0,
                                  version=2))
    g = read_binvox(path)
    assert g.cell_size == 1.5 and g.origin.tolist() == [1.5, -2.0, 0.25]
    assert {tuple(c) for c in np.argwhere(g.occupancy).tolist()} == {(0, 1, 0), (0, 0, 1),
                                                                     (1, 0, 0)}


def test_binvox_runs_longer_than_255(tmp_path):
    g = VoxelGrid(np.ones((10, 10, 5), bool), cell_size=0.5)
    io.save_map(g, tmp_path / "full.binvox")
    assert io.load_map(tmp_path / "full.binvox") == g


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


# ------------------------------------------------------------------ point clouds
def test_voxelisation_lattice_is_anchored_at_the_world_origin():
    pts = [(0.05, 0.05, 0.05), (0.31, -0.01, 0.0), (np.nan, 0, 0)]
    g = voxelize_points(pts, 0.1)
    assert g.origin.tolist() == [0.0, -0.1, 0.0]
    assert g.shape == (4, 2, 1)
    assert {tuple(c) for c in np.argwhere(g.occupancy).tolist()} == {(0, 1, 0), (3, 0, 0)}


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


@pytest.mark.parametrize("order", ["<", ">"])
def test_ply_binary(tmp_path, order):
    pts = [(0.25, 0.25, 0.25), (1.25, 0.75, 0.25), (0.75, 0.25, 1.75)]
    path = tmp_path / "c.ply"
    path.write_bytes(ply_binary(pts, order))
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
    path = tmp_path / "c.pcd"
    path.write_bytes(head.encode() + arr.tobytes())
    g = read_pointcloud(path, resolution=0.5)
    assert g.shape == (2, 1, 1) and g.occupancy.all()


def test_pcd_ascii_and_xyz(tmp_path):
    (tmp_path / "c.pcd").write_text("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                                    "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 1 1\n2 1 1\n")
    g = read_pointcloud(tmp_path / "c.pcd", resolution=1.0)
    assert g.shape == (2, 1, 1) and g.origin.tolist() == [1, 1, 1]
    (tmp_path / "c.xyz").write_text("# a comment\n1, 1, 1, 255\n\n2\t1\t1\n")
    assert read_pointcloud(tmp_path / "c.xyz", resolution=1.0) == g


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
              b"DATA binary_compressed\n", "binary_compressed"),
    ("a.pcd", b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 2\nDATA binary\n"
              + bytes(12), "ends early"),
    ("a.pcd", b"FIELDS x y z\nSIZE 4 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 2 3\n", "disagree"),
    ("a.xyz", b"1 2 3\n4 5\n", "line 2"),
    ("a.xyz", b"# nothing here\n", "no finite points"),
])
def test_point_clouds_malformed(tmp_path, name, content, match):
    assert_refused(tmp_path / name, content, match)


def test_too_fine_a_resolution_is_refused(tmp_path):
    (tmp_path / "c.xyz").write_text("0 0 0\n100 100 100\n")
    with pytest.raises(MapFormatError, match="coarser resolution"):
        read_pointcloud(tmp_path / "c.xyz", resolution=0.01)


# ------------------------------------------------------------------ CLI
def test_cli_convert_between_the_new_formats(tmp_path, capsys):
    assert main(["convert", "lab", str(tmp_path / "lab.bt")]) == 0
    assert main(["convert", str(tmp_path / "lab.bt"), str(tmp_path / "lab.binvox")]) == 0
    assert main(["convert", str(tmp_path / "lab.binvox"), str(tmp_path / "lab.pcd")]) == 0
    assert io.load_map(tmp_path / "lab.pcd") == io.load_map("lab")
    capsys.readouterr()
    (tmp_path / "bad.pcd").write_text("nonsense\n")
    assert main(["convert", str(tmp_path / "bad.pcd"), str(tmp_path / "x.npy")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "bad.pcd" in err
    assert not (tmp_path / "x.npy").exists()


def test_cli_plan_and_voxelize_at_a_resolution(tmp_path, capsys):
    # a wall of points between two free areas, at 0.5 m cells
    pts = [(x * 0.5 + 0.25, 1.25, z * 0.5 + 0.25) for x in range(0, 5) for z in range(0, 2)]
    pts += [(0.1, 0.1, 0.1), (2.4, 2.4, 0.9)]  # corners that fix the extent
    cloud = tmp_path / "room.xyz"
    cloud.write_text("".join(f"{x} {y} {z}\n" for x, y, z in pts))
    assert main(["voxelize", str(cloud), str(tmp_path / "room.npy"), "--resolution", "0.5"]) == 0
    assert "5x5x2 cells of 0.5 m" in capsys.readouterr().out
    g = read_pointcloud(cloud, resolution=0.5)
    assert g.occupancy[:, 2, :].all()
    out = tmp_path / "r.json"
    rc = main(["plan", str(cloud), "--resolution", "0.5", "--start", "1,0,0", "--goal", "1,4,0",
               "--planner", "astar", "--out", str(out), "-q"])
    assert rc == 1  # the wall spans the room: no path, proven by A*
    assert out.exists()
    assert main(["plan", "lab", "--resolution", "0.5", "--pair", "case1",
                 "--planner", "astar"]) == 2
    assert "apply to OctoMap" in capsys.readouterr().err


# ------------------------------------------------------------------ voxelisation options
def test_point_cloud_scene_is_read_once_and_voxelised_at_the_chosen_resolution(tmp_path):
    from antpath.io.scene import DeferredScene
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


def test_octomap_scene_takes_resolution_and_unknown(tmp_path):
    occ = np.zeros((4, 4, 2), bool)
    occ[1, 1, 0] = True
    io.save_map(VoxelGrid(occ, cell_size=0.5), tmp_path / "m.bt")
    scene = io.load_scene(tmp_path / "m.bt")
    grid = scene.voxelise(resolution=1.0, unknown="occupied")
    assert grid.cell_size == 1.0
    assert grid == read_octomap(tmp_path / "m.bt", resolution=1.0, unknown="occupied")


def test_plan_refuses_unknown_on_a_point_cloud(tmp_path, capsys):
    cloud = tmp_path / "c.xyz"
    cloud.write_text("0 0 0\n2 2 1\n")
    code = main(["plan", str(cloud), "--resolution", "1", "--unknown", "occupied",
                 "--planner", "astar", "--start", "0,1,0", "--goal", "1,0,0"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "--unknown does not apply" in err


def test_plan_resolution_on_a_point_cloud_is_used(tmp_path, capsys):
    cloud = tmp_path / "c.xyz"
    cloud.write_text("0.5 0.5 0.5\n2.5 2.5 1.5\n")
    out = tmp_path / "r.json"
    code = main(["plan", str(cloud), "--resolution", "1", "--planner", "astar",
                 "--start", "0,1,0", "--goal", "1,0,0", "--out", str(out), "-q"])
    assert code == 0
    import json
    assert json.loads(out.read_text())["problem"]["cell_size"] == 1.0


@pytest.mark.parametrize("argv, needle", [
    (["lab", "--resolution", "0.5"], "--resolution does not apply to lab"),
    (["c.xyz", "--unknown", "occupied"], "--unknown does not apply to c.xyz"),
])
def test_voxelize_refuses_options_the_map_cannot_take(tmp_path, capsys, monkeypatch, argv,
                                                      needle):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "c.xyz").write_text("0 0 0\n1 1 1\n")
    code = main(["voxelize", argv[0], "out.npy", *argv[1:]])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and needle in err
    assert not (tmp_path / "out.npy").exists()


def test_voxelize_point_cloud_at_a_resolution(tmp_path, capsys):
    (tmp_path / "c.xyz").write_text("0 0 0\n1.9 1.9 0.9\n")
    code = main(["voxelize", str(tmp_path / "c.xyz"), str(tmp_path / "c.npy"),
                 "--resolution", "0.5"])
    assert code == 0 and "4x4x2 cells of 0.5 m" in capsys.readouterr().out
