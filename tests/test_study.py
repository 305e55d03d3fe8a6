"""The study library (``antpath.study``): the spec, the tasks and their rows, the executors
(process pool, Dask LocalCluster, in-process), resume, a killed worker, a killed driver, the
summary.  The command is tested in cli/test_study.py."""

from __future__ import annotations

import json
import logging
import math
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import psutil
import pytest

from antpath import AStar, CostModel, InvalidParameterError, MapFormatError, Problem
from antpath.io import load_scene, save_map
from antpath.study.engine import DaskExecutor, Inline, ProcessPool, execute, make_executor
from antpath.study.run import run_study
from antpath.study.spec import load_spec
from antpath.study.store import read_table
from antpath.study.tasks import build_tasks, grid_payload, install_maps, run_task

MAI = Path("/work/shared/benchmarks/movingai3d")
needs_mai = pytest.mark.skipif(not (MAI / "Simple.3dmap").exists(),
                               reason="needs the Moving AI data in shared/benchmarks")

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")

LAB = """
[study]
seeds = {seeds}
corner = "strict"
climb_weight = 1.0
[[maps]]
path = "lab"
named = ["case1", "case2"]
[[planners]]
name = "paper"
params = {{ ants = [3, 5], iterations = 4 }}
[[planners]]
name = "astar"
"""


def spec_file(tmp_path, text, name="study.toml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def rows_of(out) -> list[dict]:
    return read_table(Path(out) / "results.parquet").to_pylist()


def without_timing(rows):
    return [{k: v for k, v in r.items() if k != "elapsed_s"} for r in rows]


# ------------------------------------------------------------------ the spec
def test_spec_expands_grids_seeds_and_paths(tmp_path):
    scene = load_scene("lab")
    save_map(scene.grid, tmp_path / "maps" / "room.3dmap")
    spec = load_spec(spec_file(tmp_path, """
[study]
seeds = [0, 7, 9]
climb_weight = 0.5
[[maps]]
path = "maps/room.3dmap"
pairs = [[[7, 1, 0], [2, 6, 1]]]
[[maps]]
path = "lab"
named = ["case2"]
[[planners]]
name = "paper"
params = { ants = [15, 31], beta = [2, 5], iterations = 3 }
[[planners]]
name = "dijkstra"
"""))
    assert spec.seeds == [0, 7, 9] and spec.rules.climb_weight == 0.5
    assert [m.name for m in spec.maps] == ["room", "lab"]   # a file by its stem
    assert spec.maps[0].queries[0].start == (7, 1, 0)
    assert spec.maps[1].queries[0].label == "case2"
    paper = [s for s in spec.settings if s.planner == "paper"]
    assert len(paper) == 4 and paper[0].axes == ("ants", "beta")
    assert {json.loads(s.given)["ants"] for s in paper} == {15, 31}
    assert json.loads(paper[0].params)["rho"] == 0.3          # the full setting
    tasks, refs = build_tasks(spec, {m.name: "k" + m.name for m in spec.maps})
    assert len(tasks) == 2 * (4 * 3 + 1) and len(refs) == 2
    assert len({t.task_id for t in tasks}) == len(tasks)
    assert [t.seed for t in tasks if t.planner == "dijkstra"] == [None, None]


MAP_OK = "[[maps]]\npath = 'lab'\nnamed = ['case1']\n"
PLANNER_OK = "[[planners]]\nname = 'astar'\n"


@pytest.mark.parametrize("text, key", [
    ("[study]\nseeds = 0\n" + MAP_OK + PLANNER_OK, "study.seeds"),
    ("[study]\nseeds = [1, 1]\n" + MAP_OK + PLANNER_OK, "study.seeds"),
    ("[study]\ncorner = 'diagonal'\n" + MAP_OK + PLANNER_OK, "study.corner"),
    ("[study]\nseed = 3\n" + MAP_OK + PLANNER_OK, "study: unknown key 'seed'"),
    ("[[maps]]\npath = 'lab'\nnamed = ['case9']\n" + PLANNER_OK, "maps[0].named[0]"),
    ("[[maps]]\npath = 'nowhere.3dmap'\nnamed = ['a']\n" + PLANNER_OK, "maps[0].path"),
    ("[[maps]]\npath = 'lab'\nlines = [1]\n" + PLANNER_OK, "maps[0].lines"),
    ("[[maps]]\npath = 'lab'\npairs = [[[0, 0, 0], [9, 9, 40]]]\n" + PLANNER_OK,
     "maps[0].pairs[0][1]: cell [9, 9, 40] is outside"),
    ("[[maps]]\npath = 'lab'\n" + PLANNER_OK, "maps[0]: no scenarios"),
    (MAP_OK + MAP_OK + PLANNER_OK, "maps[1]: the map name 'lab' is used twice"),
    (MAP_OK + "[[planners]]\nname = 'nope'\n", "planners[0].name"),
    (MAP_OK + "[[planners]]\nname = 'paper'\nparams = { ants = [5, -1] }\n",
     "planners[0].params: ants = -1"),
    (MAP_OK + "[[planners]]\nname = 'astar'\nparams = { ants = 3 }\n", "planners[0].params"),
    (MAP_OK + "[[planners]]\nname = 'paper'\nparams = { colour = 1 }\n",
     "planners[0].params"),
    (MAP_OK + PLANNER_OK + PLANNER_OK, "planners[1]: setting 'astar' is already"),
    (MAP_OK, "planners: the study needs"),
    (PLANNER_OK, "maps: the study needs"),
])
def test_spec_errors_name_the_file_and_key(tmp_path, text, key):
    p = spec_file(tmp_path, text)
    with pytest.raises(InvalidParameterError) as info:
        load_spec(p)
    msg = str(info.value)
    assert msg.startswith(f"{p}: ") and key in msg and "\n" not in msg


def test_spec_file_errors(tmp_path):
    with pytest.raises(MapFormatError, match="no such file"):
        load_spec(tmp_path / "missing.toml")
    with pytest.raises(MapFormatError, match="not valid TOML"):
        load_spec(spec_file(tmp_path, "[study\n"))


def test_random_pairs_are_seeded_and_reachable(tmp_path):
    text = ("[[maps]]\npath = 'lab'\nrandom_pairs = 6\nrandom_seed = 3\n"
            "[[planners]]\nname = 'astar'\n")
    a = load_spec(spec_file(tmp_path, text, "a.toml")).maps[0].queries
    b = load_spec(spec_file(tmp_path, text, "b.toml")).maps[0].queries
    assert a == b and len(a) == 6 and [q.label for q in a][:2] == ["random0", "random1"]
    grid = load_scene("lab").grid
    for q in a:
        assert q.start != q.goal
        assert AStar().solve(Problem(grid, q.start, q.goal)).solved


# ------------------------------------------------------------------ rows and executors
def test_a_study_on_the_process_pool(tmp_path):
    out = tmp_path / "out"
    outcome = run_study(spec_file(tmp_path, LAB.format(seeds=3)), out, ProcessPool(2))
    rows = rows_of(out)
    assert outcome.tasks == len(rows) == 2 * (2 * 3 + 1) and outcome.errors == 0
    assert len({r["task_id"] for r in rows}) == len(rows)
    scene = load_scene("lab")
    for case in ("case1", "case2"):
        mine = [r for r in rows if r["scenario"] == case]
        exact = AStar().solve(Problem(scene.grid, *scene.pairs[case]))
        # one optimum per scenario, A*'s under the study's rules, shared by every row
        assert {r["optimum"] for r in mine} == {exact.cost}
        for r in mine:
            assert r["status"] == "solved" and r["valid"] is True
            assert r["gap"] == pytest.approx(r["cost"] / r["optimum"] - 1) and r["gap"] >= 0
            assert r["success"] == (r["gap"] <= 1e-9)
            assert r["planner"] == "astar" or json.loads(r["params"])["ants"] in (3, 5)
        astar = [r for r in mine if r["planner"] == "astar"]
        assert len(astar) == 1 and astar[0]["seed"] is None and astar[0]["gap"] == 0
    summary = (out / "summary.md").read_text()
    assert "| paper | ants = 3, iterations = 4 | 6 | 0 |" in summary
    assert (out / "gap_ecdf.png").exists() and (out / "time_vs_gap.png").exists()


@pytest.fixture(scope="module")
def dask_cluster():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=":0", silence_logs=logging.ERROR)
    yield cluster
    cluster.close()


def test_same_rows_on_every_executor(tmp_path):
    """This process, a pool of 1 and of 2, and a LocalCluster of two worker processes."""
    pytest.importorskip("distributed")
    spec = spec_file(tmp_path, LAB.format(seeds=2))
    runs = {}
    for name, executor in (("inline", Inline()), ("pool1", ProcessPool(1)),
                           ("pool2", ProcessPool(2)), ("local", make_executor(2, "local"))):
        run_study(spec, tmp_path / name, executor)
        runs[name] = without_timing(rows_of(tmp_path / name))
    assert runs["inline"] == runs["pool1"] == runs["pool2"] == runs["local"]
    assert all(r["status"] == "solved" for r in runs["local"])


# ------------------------------------------------------------------ resume
def test_resume_runs_only_what_is_missing(tmp_path):
    spec = spec_file(tmp_path, LAB.format(seeds=3))
    out = tmp_path / "out"
    first = run_study(spec, out, Inline())
    before = without_timing(rows_of(out))
    parts = sorted((out / "parts").glob("part-*.parquet"))
    lost = sum(read_table(p).num_rows for p in parts[-3:])
    for p in parts[-3:]:   # as if the driver had died before these batches were back
        p.unlink()
    (out / "results.parquet").unlink()
    again = run_study(spec, out, Inline())
    assert again.ran == lost and again.reused == first.tasks - lost
    assert without_timing(rows_of(out)) == before
    third = run_study(spec, out, Inline())
    assert third.ran == 0


def test_a_changed_spec_runs_only_the_tasks_it_adds(tmp_path):
    out = tmp_path / "out"
    run_study(spec_file(tmp_path, LAB.format(seeds=2)), out, Inline())
    grown = run_study(spec_file(tmp_path, LAB.format(seeds=3), "grown.toml"), out, Inline())
    assert grown.ran == 2 * 2          # seed 2 of two settings on two scenarios
    assert grown.tasks == len(rows_of(out)) == 2 * (2 * 3 + 1)
    shrunk = run_study(spec_file(tmp_path, LAB.format(seeds=1), "s.toml"), out, Inline())
    assert shrunk.ran == 0 and len(rows_of(out)) == 2 * (2 + 1)


def test_a_second_driver_on_the_same_folder_is_refused(tmp_path):
    from antpath.study.store import Store

    with Store(tmp_path / "out"):
        with pytest.raises(InvalidParameterError, match="another antpath study"):
            Store(tmp_path / "out")


# ------------------------------------------------------------------ rows that fail
def _one_task(tmp_path, **change):
    spec = load_spec(spec_file(tmp_path, LAB.format(seeds=1)))
    payload = grid_payload(spec.maps[0].grid)
    tasks, refs = build_tasks(spec, {"lab": payload.key})
    install_maps([payload])
    from dataclasses import replace
    return replace(tasks[0], **change)


def test_a_task_that_raises_is_an_error_row(tmp_path, monkeypatch):
    import antpath.study.tasks as tasks_module

    task = _one_task(tmp_path, given='{"ants": 3}')

    def broken(name, **params):
        raise RuntimeError("kernel exploded")
    monkeypatch.setattr(tasks_module, "make_planner", broken)
    row = run_task(task).row
    assert row["status"] == "error" and row["error"] == "RuntimeError: kernel exploded"
    assert row["task_id"] == task.task_id and row["cost"] is None


def test_a_cost_below_the_optimum_is_an_error_row_not_a_negative_gap(tmp_path):
    row = run_task(_one_task(tmp_path, optimum=100.0)).row
    assert row["status"] == "error" and "below the exact optimum" in row["error"]
    assert row["gap"] < 0 and row["valid"] is True


def _no_ants_today(monkeypatch):
    """Make every task with 5 ants raise; returns the real ``make_planner``."""
    import antpath.study.tasks as tasks_module

    real = tasks_module.make_planner

    def flaky(name, **params):
        if params.get("ants") == 5:
            raise RuntimeError("no ants today")
        return real(name, **params)
    monkeypatch.setattr(tasks_module, "make_planner", flaky)
    tasks_module.clear_worker()
    return real


def test_error_rows_reach_the_table_and_the_exit_code(tmp_path, monkeypatch, capsys):
    _no_ants_today(monkeypatch)
    out = tmp_path / "out"
    outcome = run_study(spec_file(tmp_path, LAB.format(seeds=2)), out, Inline())
    rows = rows_of(out)
    bad = [r for r in rows if r["status"] == "error"]
    assert outcome.errors == len(bad) == 2 * 2
    assert all(json.loads(r["setting"])["ants"] == 5 for r in bad)
    assert "RuntimeError: no ants today" in bad[0]["error"]
    assert "4 tasks ended in status `error`" in (out / "summary.md").read_text()


def test_error_rows_are_kept_on_a_rerun_and_run_again_with_retry_errors(tmp_path,
                                                                        monkeypatch):
    import antpath.study.tasks as tasks_module

    real = _no_ants_today(monkeypatch)
    out, spec = tmp_path / "out", spec_file(tmp_path, LAB.format(seeds=2))
    first = run_study(spec, out, Inline())
    assert first.errors == 4
    again = run_study(spec, out, Inline())
    assert again.ran == 0 and again.errors == 4          # kept as they are by default
    monkeypatch.setattr(tasks_module, "make_planner", real)   # the bug is fixed
    tasks_module.clear_worker()
    retried = run_study(spec, out, Inline(), retry_errors=True)
    assert retried.ran == 4 and retried.errors == 0
    assert retried.reused == first.tasks - 4
    rows = rows_of(out)
    assert all(r["status"] == "solved" for r in rows) and len(rows) == first.tasks
    # the retried rows win over the error rows still in parts/, on every later load
    later = run_study(spec, out, Inline())
    assert later.ran == 0 and later.errors == 0


# ------------------------------------------------------------------ Moving AI
@needs_mai
def test_listed_optimum_comes_from_the_scenario_file(tmp_path):
    from antpath.io.movingai import load_scenarios

    out = tmp_path / "out"
    run_study(spec_file(tmp_path, f"""
[[maps]]
path = "{MAI / 'Simple.3dmap'}"
scenarios = "{MAI / 'Simple.3dmap.3dscen'}"
lines = [0, 9999]
[[planners]]
name = "astar"
"""), out, Inline())
    rows = rows_of(out)
    listed = load_scenarios(MAI / "Simple.3dmap.3dscen")
    assert [r["scenario"] for r in rows] == ["0", "9999"]
    for r, i in zip(rows, (0, 9999), strict=True):
        assert r["listed_optimum"] == listed[i].optimal
        assert r["start"] == list(listed[i].start)
        # strict corners and k = 0 are the rules of the listed optima
        assert r["optimum"] == pytest.approx(listed[i].optimal, abs=1e-6)
    assert "2 of 2 agree" in (out / "summary.md").read_text()


@needs_mai
def test_the_optimum_follows_the_study_rules_not_the_listed_value(tmp_path):
    out = tmp_path / "out"
    run_study(spec_file(tmp_path, f"""
[study]
climb_weight = 2.0
[[maps]]
path = "{MAI / 'Simple.3dmap'}"
scenarios = "{MAI / 'Simple.3dmap.3dscen'}"
lines = [0]
[[planners]]
name = "astar"
"""), out, Inline())
    [row] = rows_of(out)
    grid = load_scene(MAI / "Simple.3dmap").grid
    exact = AStar().solve(Problem(grid, row["start"], row["goal"],
                                  cost=CostModel(climb_weight=2.0)))
    assert row["optimum"] == exact.cost != row["listed_optimum"]


# ------------------------------------------------------------------ killed workers/drivers
BUSY = LAB.replace("params = {{ ants = [3, 5], iterations = 4 }}",
                   "params = {{ ants = [20, 31], iterations = 30 }}")


def _wait_for_parts(out: Path, n: int, timeout: float = 60) -> None:
    t0 = time.monotonic()
    while len(list((out / "parts").glob("part-*.parquet"))) < n:
        assert time.monotonic() - t0 < timeout, "the study made no progress"
        time.sleep(0.02)


def test_a_dask_worker_killed_mid_study(tmp_path, dask_cluster):
    distributed = pytest.importorskip("distributed")
    spec = spec_file(tmp_path, BUSY.format(seeds=40))
    out = tmp_path / "out"
    with distributed.Client(dask_cluster) as client:
        pids = list(client.run(os.getpid).values())
    done = {}
    t = threading.Thread(target=lambda: done.setdefault(
        "outcome", run_study(spec, out, DaskExecutor(dask_cluster.scheduler_address))))
    t.start()
    _wait_for_parts(out, 4)
    os.kill(pids[0], signal.SIGKILL)
    t.join(120)
    outcome = done["outcome"]
    rows = rows_of(out)
    assert len(rows) == len({r["task_id"] for r in rows}) == outcome.tasks == 2 * (2 * 40 + 1)
    assert outcome.errors == 0 and outcome.ran == outcome.tasks


@pytest.mark.slow
def test_a_pool_worker_killed_mid_study(tmp_path):
    spec = spec_file(tmp_path, BUSY.format(seeds=40))
    out = tmp_path / "out"
    done = {}
    t = threading.Thread(target=lambda: done.setdefault(
        "outcome", run_study(spec, out, ProcessPool(2))))
    t.start()
    _wait_for_parts(out, 4)
    # the pool's workers are forked by the fork server (and share its command line)
    servers = [p for p in psutil.Process().children()
               if "forkserver" in " ".join(p.cmdline())]
    workers = [w for p in servers for w in p.children()]
    assert workers
    workers[0].kill()
    t.join(120)
    rows = rows_of(out)
    assert len(rows) == len({r["task_id"] for r in rows}) == done["outcome"].tasks
    assert done["outcome"].errors == 0


def test_a_driver_killed_with_sigkill_resumes(tmp_path):
    spec = spec_file(tmp_path, BUSY.format(seeds=60))
    out = tmp_path / "out"
    argv = [sys.executable, "-m", "antpath.cli", "study", str(spec), "--out", str(out),
            "--workers", "2", "--quiet"]
    proc = subprocess.Popen(argv)
    try:
        _wait_for_parts(out, 3)
        # the pool's workers, its fork server and the resource tracker
        helpers = psutil.Process(proc.pid).children(recursive=True)
    finally:
        proc.kill()
        proc.wait()
    assert len(helpers) >= 3
    # none outlives the driver: each worker watches the driver itself, not the fork server
    # (which stays as long as a worker holds its pipe); the others follow the workers
    _, alive = psutil.wait_procs(helpers, timeout=30)
    assert not alive, [p.cmdline()[:4] for p in alive]
    assert not (out / "results.parquet").exists()
    kept = {r["task_id"] for p in (out / "parts").glob("part-*.parquet")
            for r in read_table(p).to_pylist()}
    done = subprocess.run(argv[:-1], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    rows = rows_of(out)
    assert len(rows) == len({r["task_id"] for r in rows}) == 2 * (2 * 60 + 1)
    assert f"{len(kept)} from earlier runs" in done.stdout
    assert len(kept) < len(rows)


def test_execute_hands_every_outcome_over_once(tmp_path):
    spec = load_spec(spec_file(tmp_path, LAB.format(seeds=5)))
    payload = grid_payload(spec.maps[0].grid)
    tasks, _ = build_tasks(spec, {"lab": payload.key})
    ex = Inline()
    ex.start([payload])
    seen = []
    try:
        assert execute(tasks, ex, on_batch=lambda outs: seen.extend(o.row["task_id"]
                                                                    for o in outs)) == len(tasks)
    finally:
        ex.close()
    assert sorted(seen) == sorted(t.task_id for t in tasks)
    assert not math.isnan(len(seen))


def test_ctrl_c_keeps_every_finished_task(tmp_path):
    spec = spec_file(tmp_path, BUSY.format(seeds=60))
    out = tmp_path / "out"
    argv = [sys.executable, "-m", "antpath.cli", "study", str(spec), "--out", str(out),
            "--workers", "2", "--quiet"]
    proc = subprocess.Popen(argv, stderr=subprocess.PIPE, text=True)
    try:
        _wait_for_parts(out, 3)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 130 and err == "antpath: interrupted\n"  # no leaked semaphores
    kept = {r["task_id"] for p in (out / "parts").glob("part-*.parquet")
            for r in read_table(p).to_pylist()}
    outcome = run_study(spec, out, ProcessPool(2))
    assert outcome.reused == len(kept) > 0   # (the A* references are the astar tasks)
    assert len(rows_of(out)) == outcome.tasks == outcome.ran + outcome.reused


def test_the_optimum_is_computed_once_per_scenario_without_an_astar_planner(tmp_path):
    out = tmp_path / "out"
    text = LAB.format(seeds=2).replace('[[planners]]\nname = "astar"\n', "")
    outcome = run_study(spec_file(tmp_path, text), out, Inline())
    rows = rows_of(out)
    assert {r["planner"] for r in rows} == {"paper"} and outcome.tasks == len(rows) == 8
    assert outcome.ran == len(rows)              # the study's tasks: references apart
    assert outcome.references == 2               # one A* reference per scenario, not per row
    for case in ("case1", "case2"):
        assert len({r["optimum"] for r in rows if r["scenario"] == case}) == 1


@pytest.mark.skipif(not (MAI / "DA1.3dmap").exists(), reason="needs the Moving AI data")
def test_a_batch_carries_no_map(tmp_path):
    import pickle

    spec = load_spec(spec_file(tmp_path, f"""
[[maps]]
path = "{MAI / 'DA1.3dmap'}"
scenarios = "{MAI / 'DA1.3dmap.3dscen'}"
lines = [0, 1, 2, 3]
[[planners]]
name = "paper"
"""))
    payload = grid_payload(spec.maps[0].grid)
    tasks, _ = build_tasks(spec, {"DA1": payload.key})
    assert len(pickle.dumps(tasks)) < 8_000          # DA1 itself packs to 7.8 MB
    assert payload.bits.nbytes > 7_000_000


def test_workers_share_the_cores_for_their_ants(monkeypatch):
    """Each worker's colonies get its share of the cores (results do not depend on it)."""
    import numba

    from antpath import cores
    from antpath.study import tasks

    monkeypatch.setattr(cores, "usable_cores", lambda: 8)
    assert [tasks.threads_per_worker(w) for w in (1, 2, 3, 8, 16)] == [8, 4, 2, 1, 1]
    before = numba.get_num_threads()
    try:
        tasks.share_threads(1)
        assert numba.get_num_threads() == 1
        tasks.share_threads(10**6)
        assert numba.get_num_threads() == numba.config.NUMBA_NUM_THREADS
    finally:
        numba.set_num_threads(before)


def test_a_dask_worker_with_several_threads_runs_its_colonies_on_one():
    """`dask worker --nthreads 2`: each Dask thread is taken to own a core, so the colony in
    a task walks its ants on one thread; a single-threaded worker keeps its share."""
    distributed = pytest.importorskip("distributed")
    from antpath.study import tasks

    assert not tasks._threaded_dask_worker()          # not on a worker at all
    for nthreads, expected in ((2, True), (1, False)):
        with distributed.LocalCluster(n_workers=1, threads_per_worker=nthreads,
                                      processes=False, dashboard_address=":0",
                                      silence_logs=logging.ERROR) as cluster, \
                distributed.Client(cluster) as client:
            assert client.submit(tasks._threaded_dask_worker, pure=False).result() \
                is expected


def test_run_batch_on_a_threaded_dask_worker_shares_one_thread(monkeypatch):
    from antpath.study import tasks

    shared = []
    monkeypatch.setattr(tasks, "_threaded_dask_worker", lambda: True)
    monkeypatch.setattr(tasks, "share_threads", shared.append)
    assert tasks.run_batch([], [], threads=None) == []
    assert tasks.run_batch([], [], threads=4) == []
    assert shared == [1, 1]
