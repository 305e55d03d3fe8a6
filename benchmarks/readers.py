"""Point-cloud readers: antpath's own PLY/PCD parsers against plyfile, pypcd4 and laspy.

Speed: best of several reads of clouds of 1e5 and 1e6 points (ascii and binary PLY, ascii,
binary and binary_compressed PCD, LAS and LAZ), from the page cache.  Strictness: each
reader is fed known-malformed files (the cases of tests/test_io_pointcloud.py) and seeded
random mutations of a valid file (the kinds of tests/contract/test_fuzz_files.py) and every
outcome is counted as

- ``refused``: the reader raised its own error type (ours: MapFormatError; plyfile:
  PlyParseError / PlyHeaderParseError / PlyElementParseError; laspy: LaspyException;
  pypcd4 has no error type of its own, so any ValueError counts),
- ``crash``: any other exception (IndexError, struct.error, a lazrs panic, ...), a hang
  past 5 s, 4 GiB more address space than the parent, or the process aborted (each
  read runs in a forked child),
- ``accepted``: points came back.  On a known-malformed file that is wrong data; on a
  mutation it may be a legitimately different file, so the table splits it into
  ``same`` (the seed's points) and ``changed``.

"ours" is antpath's ``read_points``: its own parsers for PLY and ascii/binary PCD, pypcd4
behind its header checks for binary_compressed, laspy behind its raw-header checks for
LAS/LAZ.  plyfile is needed only here: ``.venv/bin/pip install plyfile``.

Run: ``.venv/bin/python benchmarks/readers.py [--quick] [--reps N]``.
"""

from __future__ import annotations

import argparse
import os
import resource
import signal
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import load, machine  # noqa: E402
from antpath.errors import MapFormatError  # noqa: E402
from antpath.io import pointcloud  # noqa: E402


# ------------------------------------------------------------------ readers under test
def ours(path):
    return pointcloud.read_points(path)[0]


def via_plyfile(path):
    import plyfile
    v = plyfile.PlyData.read(str(path))["vertex"]
    return np.stack([np.asarray(v[a], dtype=float) for a in "xyz"], axis=1)


def via_pypcd4(path):
    from pypcd4 import PointCloud
    return PointCloud.from_path(path).numpy(("x", "y", "z")).astype(float)


def via_laspy(path):
    import laspy
    return np.asarray(laspy.read(str(path)).xyz, dtype=float)


def own_errors(name):
    if name == "ours":
        return (MapFormatError,)
    if name == "plyfile":
        import plyfile
        return (plyfile.PlyParseError, plyfile.PlyHeaderParseError,
                plyfile.PlyElementParseError)
    if name == "pypcd4":
        return (ValueError,)
    import laspy
    return (laspy.LaspyException,)


# ------------------------------------------------------------------ writing test clouds
def write_ply(path, pts, fmt):
    import plyfile
    arr = np.zeros(len(pts), dtype=[("x", "f4"), ("y", "f4"), ("z", "f4")])
    arr["x"], arr["y"], arr["z"] = pts.T
    el = plyfile.PlyElement.describe(arr, "vertex")
    plyfile.PlyData([el], text=(fmt == "ascii")).write(str(path))


def write_pcd(path, pts, mode):
    from pypcd4 import Encoding, PointCloud
    enc = {"ascii": Encoding.ASCII, "binary": Encoding.BINARY,
           "binary_compressed": Encoding.BINARY_COMPRESSED}[mode]
    PointCloud.from_xyz_points(pts.astype(np.float32)).save(path, encoding=enc)


def write_las(path, pts):
    import laspy
    header = laspy.LasHeader(point_format=0, version="1.2")
    header.scales = np.array([0.001, 0.001, 0.001])
    header.offsets = pts.min(axis=0)
    las = laspy.LasData(header)
    las.x, las.y, las.z = pts.T
    las.write(str(path))


CASES = [  # (label, suffix, writer, readers)
    ("PLY ascii", ".ply", lambda p, x: write_ply(p, x, "ascii"), ("ours", "plyfile")),
    ("PLY binary", ".ply", lambda p, x: write_ply(p, x, "binary"), ("ours", "plyfile")),
    ("PCD ascii", ".pcd", lambda p, x: write_pcd(p, x, "ascii"), ("ours", "pypcd4")),
    ("PCD binary", ".pcd", lambda p, x: write_pcd(p, x, "binary"), ("ours", "pypcd4")),
    ("PCD binary_compressed", ".pcd", lambda p, x: write_pcd(p, x, "binary_compressed"),
     ("ours", "pypcd4")),
    ("LAS", ".las", write_las, ("ours", "laspy")),
    ("LAZ", ".laz", write_las, ("ours", "laspy")),
]
READ = {"ours": ours, "plyfile": via_plyfile, "pypcd4": via_pypcd4, "laspy": via_laspy}


def best_of(fn, path, reps):
    best = float("inf")
    for _ in range(reps):
        t = time.perf_counter()
        fn(path)
        best = min(best, time.perf_counter() - t)
    return best


def speed(sizes, reps, d):
    rows = []
    rng = np.random.default_rng(0)
    for n in sizes:
        # a scan-like cloud: 5 cm quantised, sorted (LZF cannot shrink random floats, and
        # pypcd4 then silently writes DATA binary instead of binary_compressed)
        pts = np.round(rng.uniform(-50, 50, (n, 3)) / 0.05) * 0.05
        pts = pts[np.lexsort(pts.T[::-1])].astype(np.float32).astype(float)
        for label, suffix, writer, readers in CASES:
            path = Path(d) / f"c{n}{label.replace(' ', '_')}{suffix}"
            writer(path, pts)
            cells = []
            for name in readers:
                try:
                    got = READ[name](path)
                except Exception as exc:  # noqa: BLE001 - reported, not timed
                    cells.append((name, f"cannot read ({type(exc).__name__})"))
                    continue
                ok = np.allclose(got, pts, atol=1e-3)
                r = reps if n <= 100_000 or "ascii" not in label else max(1, reps // 2)
                t = best_of(READ[name], path, r)
                cells.append((name, f"{t * 1e3:.0f} ms" + ("" if ok else " (WRONG points)")))
            rows.append((label, n, path.stat().st_size, cells))
    return rows


# ------------------------------------------------------------------ strictness
MALFORMED = {  # known-bad files: accepting any of them is wrong data
    ".ply": [
        b"plx\n",
        b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n",
        b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n",
        b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
        b"property float z\nend_header\n1 2 3\n",
        b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
        b"property float z\nend_header\n1 two 3\n",
        b"ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
        b"property float y\nproperty float z\nend_header\n" + bytes(12),
        b"ply\nformat ebcdic 1.0\nend_header\n",
        b"ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n"
        b"property float x\nproperty float y\nproperty float z\nend_header\n" + bytes(16),
        b"ply\nformat ascii 1.0\nelement vertex -1\nproperty float x\nproperty float y\n"
        b"property float z\nend_header\n1 2 3\n",
        b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
        b"property float z\nend_header\n1 2\n",
    ],
    ".pcd": [
        b"VERSION 0.7\nFIELDS x y\nSIZE 4 4\nTYPE F F\nPOINTS 1\nDATA ascii\n1 2\n",
        b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
        b"POINTS 2\nDATA binary\n" + bytes(12),
        b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n"
        b"POINTS 1\nDATA ascii\n1 2 3\n",
        b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n"
        b"POINTS -1\nDATA ascii\n1 2 3\n",
        b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
        b"POINTS 2\nDATA ascii\n1 2 3\n",
        b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n"
        b"POINTS 1\nDATA ascii\n1 two 3\n",
        b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n"
        b"POINTS 1\nDATA binary_compressed\n" + bytes(6),
        b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE Q Q Q\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n"
        b"POINTS 1\nDATA binary\n" + bytes(12),
    ],
}


def _seed(suffix, label, d):
    pts = np.array([[1.25, -2.0, 0.5], [1.75, -1.5, 0.5], [2.25, -1.5, 1.0]] * 4)
    for lab, suf, writer, _ in CASES:
        if lab == label:
            p = Path(d) / f"seed{suf}"
            writer(p, pts)
            return p.read_bytes(), pts
    raise KeyError(label)


def mutate(data: bytes, rng) -> bytes:
    data = bytearray(data)
    for _ in range(rng.integers(1, 5)):
        kind = rng.choice(["flip", "insert", "delete", "cut", "absurd", "repeat"])
        i = int(rng.integers(0, max(len(data), 1)))
        if kind == "flip" and data:
            data[min(i, len(data) - 1)] ^= 1 << int(rng.integers(0, 8))
        elif kind == "insert":
            data[i:i] = rng.bytes(int(rng.integers(1, 9)))
        elif kind == "delete":
            del data[i:i + int(rng.integers(1, 17))]
        elif kind == "cut":
            del data[i:]
        elif kind == "absurd":
            digits = [j for j in range(len(data)) if chr(data[j]).isdigit()]
            j = int(rng.choice(digits)) if digits else i
            data[j:j + 1] = [b"1e308", b"nan", b"9" * 25, b"-1", b"0", b"\x00",
                             b"99999999999999999999"][int(rng.integers(0, 7))]
        elif kind == "repeat":
            data[i:i] = bytes(data[i:i + int(rng.integers(1, 65))]) * int(rng.integers(2, 51))
    return bytes(data)


OUTCOMES = ("refused", "accepted", "same", "changed", "crash")


def _outcome_here(name, path, seed_pts):
    try:
        got = READ[name](path)
    except own_errors(name):
        return "refused"
    except BaseException:  # noqa: BLE001 - that is what is counted (a lazrs panic too)
        return "crash"
    if seed_pts is None:
        return "accepted"
    same = got.shape == seed_pts.shape and np.allclose(got, seed_pts, equal_nan=True)
    return "same" if same else "changed"


def outcome(name, path, seed_pts):
    """One read in a forked child: a library that aborts the process (lazrs on a failed
    64 GiB allocation), hangs past 5 s or needs 4 GiB more than the parent counts as a crash."""
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # child
        os.close(r)
        vm = int(open("/proc/self/statm").read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
        resource.setrlimit(resource.RLIMIT_AS, (vm + 4 * 2**30, vm + 4 * 2**30))
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 2)
        try:
            code = OUTCOMES.index(_outcome_here(name, path, seed_pts))
        except BaseException:  # noqa: BLE001
            code = OUTCOMES.index("crash")
        os.write(w, bytes([code]))
        os._exit(0)
    os.close(w)
    deadline = time.monotonic() + 5
    while time.monotonic() < deadline:
        done, _ = os.waitpid(pid, os.WNOHANG)
        if done:
            break
        time.sleep(0.002)
    else:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
    got = os.read(r, 1)
    os.close(r)
    return OUTCOMES[got[0]] if got else "crash"


def strictness(n_mut, d):
    rows = []
    groups = [("PLY ascii", ".ply"), ("PLY binary", ".ply"), ("PCD ascii", ".pcd"),
              ("PCD binary", ".pcd"), ("PCD binary_compressed", ".pcd"), ("LAS", ".las"),
              ("LAZ", ".laz")]
    readers = {".ply": ("ours", "plyfile"), ".pcd": ("ours", "pypcd4"),
               ".las": ("ours", "laspy"), ".laz": ("ours", "laspy")}
    for suffix, cases in MALFORMED.items():
        for name in readers[suffix]:
            counts: dict[str, int] = {}
            for k, data in enumerate(cases):
                p = Path(d) / f"bad{k}{suffix}"
                p.write_bytes(data)
                o = outcome(name, p, None)
                counts[o] = counts.get(o, 0) + 1
            rows.append((f"{suffix} known-malformed ({len(cases)})", name, counts))
    for label, suffix in groups:
        seed, pts = _seed(suffix, label, d)
        rng = np.random.default_rng(9)
        muts = [mutate(seed, rng) for _ in range(n_mut)]
        for name in readers[suffix]:
            counts = {}
            for k, data in enumerate(muts):
                p = Path(d) / f"mut{k}{suffix}"
                p.write_bytes(data)
                o = outcome(name, p, pts)
                counts[o] = counts.get(o, 0) + 1
            rows.append((f"{label} mutations ({n_mut})", name, counts))
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="1e4/1e5 points, 50 mutations")
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--no-speed", action="store_true", help="the strictness table only")
    a = ap.parse_args(argv)
    sizes = (10_000, 100_000) if a.quick else (100_000, 1_000_000)
    n_mut = 50 if a.quick else 300
    print(machine(["numpy", "plyfile", "pypcd4", "laspy", "lazrs"]), "load", load())
    with tempfile.TemporaryDirectory() as d:
        print("\n| format | points | file size | ours | library |\n|---|---|---|---|---|")
        for label, n, size, cells in ([] if a.no_speed else speed(sizes, a.reps, d)):
            lib = [f"{nm}: {c}" for nm, c in cells if nm != "ours"]
            own = [c for nm, c in cells if nm == "ours"]
            print(f"| {label} | {n:,} | {size / 2**20:.1f} MiB | {own[0]} | {lib[0]} |")
        print("\n| input | reader | refused | accepted | same | changed | crash |\n"
              "|---|---|---|---|---|---|---|")
        for what, name, c in strictness(n_mut, d):
            print(f"| {what} | {name} | {c.get('refused', 0)} | {c.get('accepted', 0)} | "
                  f"{c.get('same', 0)} | {c.get('changed', 0)} | {c.get('crash', 0)} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
