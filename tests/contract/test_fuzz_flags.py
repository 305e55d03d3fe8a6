"""Property-based fuzzing of the contract with random flag sets of ``plan``, ``tour``,
``compare``, ``convert`` and ``experiment``: exit 0/1/2, one stderr line on 2, no file on 2,
in bounded time.  Damaged input files are in test_fuzz_files.py."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from helpers import cli_in_a_folder


def mostly(good, bad):
    """Values of one flag: a good one three times in four."""
    return st.one_of(st.sampled_from(good), st.sampled_from(good), st.sampled_from(good),
                     st.sampled_from(bad))


# ------------------------------------------------------------------ plan and tour
VALUES = {
    "--planner": st.sampled_from(["astar", "dijkstra", "paper", "nosuch"]),
    "--pair": st.sampled_from(["case1", "case2", "nope"]),
    "--start": st.sampled_from(["7,1,0", "0,0,0", "99,0,0", "-1,2,3", "a,b,c", "1,2"]),
    "--goal": st.sampled_from(["2,6,1", "9,9,4", "5,5,5", "1e9,0,0"]),
    "--start-cell": st.sampled_from(["18", "0", "501", "9" * 30]),
    "--corner": st.sampled_from(["strict", "loose", "sideways"]),
    "--climb-weight": st.sampled_from(["0", "1", "2.5", "-1", "nan", "1e308", "1e400"]),
    "--climb": st.sampled_from(["ascent", "abs"]),
    "--seed": st.sampled_from(["0", "7", "-3", "x"]),
    "--iterations": st.sampled_from(["1", "3", "0", "1e3"]),
    "--ants": st.sampled_from(["2", "5", "0"]),
    "--uav-radius": st.sampled_from(["0", "0.1", "0.6", "5", "inf"]),
    "--margin": st.sampled_from(["0", "0.2", "-1"]),
    "--clearance-measure": st.sampled_from(["centre", "cell"]),
    "--smooth": st.sampled_from(["none", "shortcut", "spline", "bogus"]),
    "--export": st.sampled_from(["w.csv", "w.plan", "w.waypoints", "w.txt", "r.json"]),
    "--home": st.sampled_from(["47.3,8.5,400", "91,0,0", "x"]),
    "--heading": st.sampled_from(["30", "nan"]),
    "--out": st.sampled_from(["r.json", "-", "sub/r.json", "w.csv"]),
    "--resolution": st.sampled_from(["0.5", "0"]),
    "--plann": st.just("astar"),
}


FLAGS = sorted(VALUES)


@st.composite
def flag_sets(draw):
    argv = ["plan", draw(st.sampled_from(["lab", "nosuchscene"]))]
    for flag in draw(st.lists(st.sampled_from(FLAGS), max_size=6, unique=True)):
        argv += [flag, draw(VALUES[flag])]
    if draw(st.booleans()):
        argv.append("--quiet")
    return argv


TOUR_WAYPOINT = mostly(["7,1,0", "2,6,1", "0,0,0", "1,9,0", "9,2,2"], ["99,0,0", "a,b,c", "1,2"])


TOUR_VALUES = {
    "--waypoint": TOUR_WAYPOINT,
    "--waypoints": st.sampled_from(["w.csv", "nosuch.csv"]),
    "--start": mostly(["6,0,0", "9,9,4"], ["-1,0,0"]),
    "--open": None,
    "--method": mostly(["auto", "exact", "colony"], ["greedy"]),
    "--preset": mostly(["mmas", "acs"], ["as"]),
    "--corner": mostly(["strict", "loose"], ["sideways"]),
    "--climb-weight": mostly(["0", "1", "2.5"], ["-1", "nan", "1e400"]),
    "--seed": mostly(["0", "7"], ["-3"]),
    "--time-limit": mostly(["1", "5"], ["0", "-1", "inf"]),
    "--workers": mostly(["0", "1", "2"], ["-1"]),
    "--uav-radius": mostly(["0", "0.1", "0.4"], ["5", "inf"]),
    "--smooth": mostly(["none", "shortcut", "spline"], ["bogus"]),
    "--export": mostly(["t.csv", "t.plan"], ["t.txt", "r.json"]),
    "--home": mostly(["47.3,8.5,400"], ["91,0,0"]),
    "--out": mostly(["r.json", "-", "sub/r.json"], ["t.csv"]),
}


TOUR_FLAGS = sorted(TOUR_VALUES)


@st.composite
def tour_flag_sets(draw):
    argv = ["tour", draw(mostly(["lab"], ["nosuchscene"]))]
    for flag in draw(st.lists(st.sampled_from(TOUR_FLAGS), max_size=6, unique=True)):
        argv += [flag] if TOUR_VALUES[flag] is None else [flag, draw(TOUR_VALUES[flag])]
    for _ in range(draw(st.integers(1, 4))):  # more waypoints, repeats allowed
        argv += ["--waypoint", draw(TOUR_WAYPOINT)]
    if draw(st.booleans()):
        argv.append("--quiet")
    return argv


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(flag_sets())
def test_random_flag_sets_keep_the_contract(argv):
    with cli_in_a_folder(argv, seconds=30):
        pass


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tour_flag_sets())
def test_random_tour_flag_sets_keep_the_contract(argv):
    with cli_in_a_folder(argv, {"w.csv": "x,y,z\n7,1,0\n2,6,1\n1,9,0\n"}, seconds=30):
        pass


# ------------------------------------------------------------------ compare, convert, experiment
COMPARE_VALUES = {
    "--pair": mostly(["case1", "case2"], ["nope"]),
    "--start": mostly(["7,1,0", "2,6,1"], ["99,0,0", "a,b,c", "9" * 25 + ",0,0"]),
    "--goal": mostly(["2,6,1", "7,1,0"], ["-1,0,0"]),
    "--planners": mostly(["astar", "astar,dijkstra", "paper,astar"], ["nosuch", ","]),
    "--iterations": mostly(["2", "3"], ["0", "x"]),
    "--ants": mostly(["3"], ["0"]),
    "--out": mostly(["out", "out/sub"], ["r.json"]),
    "--html": mostly(["v.html", "out/v.html"], ["out", "out/compare.md"]),
    "--formats": mostly(["png"], ["gif"]),
    "--scheduler": st.sampled_from(["tcp://h:notaport", "udp://h:1", "tcp://h"]),
    "--corner": mostly(["strict", "loose"], ["sideways"]),
}


@st.composite
def compare_flag_sets(draw):
    argv = ["compare", draw(mostly(["lab"], ["nosuchscene"]))]
    for flag in draw(st.lists(st.sampled_from(sorted(COMPARE_VALUES)), max_size=5,
                              unique=True)):
        argv += [flag, draw(COMPARE_VALUES[flag])]
    if "--planners" not in argv:
        argv += ["--planners", "astar"]
    return argv + ["-q"]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(compare_flag_sets())
def test_random_compare_flag_sets_keep_the_contract(argv):
    with cli_in_a_folder(argv):
        pass


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(["lab", "nosuch", "m.toml", "m.npy", "bad.toml"]),
       st.sampled_from(["out.npy", "out.toml", "out.3dmap", "out.gif", "m.toml", "out",
                        "out/sub/x.npy", "/dev/null"]))
def test_random_convert_arguments_keep_the_contract(src, dst):
    files = {"m.toml": "[map]\nsize = [3, 3, 2]\n", "bad.toml": "[map\nsize = ["}
    with cli_in_a_folder(["convert", src, dst], files) as (code, out, err, d):
        if code == 0 and dst.endswith(".npy") and dst != "/dev/null":
            assert (d / dst).is_file()


EXPERIMENT_BAD = {
    "--seeds": st.sampled_from(["0", "-1", "x", "1e3"]),
    "--first-seed": st.sampled_from(["-1", "y"]),
    "--ants": st.sampled_from(["0", "-3"]),
    "--iterations": st.sampled_from(["0", "z"]),
    "--variants": st.sampled_from(["nosuch", "astar", ","]),
    "--corner": st.sampled_from(["sideways"]),
    "--formats": st.sampled_from(["gif", ""]),
    "--workers": st.sampled_from(["0", "-2"]),
    "--scheduler": st.sampled_from(["tcp://h:notaport", "nowhere", "udp://h:1"]),
    "--plann": st.just("x"),
}


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.sampled_from(sorted(EXPERIMENT_BAD)), min_size=1, max_size=3, unique=True),
       st.data())
def test_bad_experiment_flags_are_one_line_and_write_nothing(flags, data):
    argv = ["experiment", "paper", "--seeds", "1", "--out", "out"]
    for f in flags:
        argv += [f, data.draw(EXPERIMENT_BAD[f])]
    with cli_in_a_folder(argv) as (code, out, err, d):
        assert code == 2, (argv, err)
