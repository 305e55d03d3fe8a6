"""``antpath study`` (and the engine options ``compare``/``experiment`` share): a study run and
resumed, and the contract -- one line on exit 2, nothing created on exit 2, a task bound
checked before anything is built, parts kept whatever fails later, corrupt parts rerun, Dask
addresses checked before connecting, a lost cluster one line with exit 4 (with the library
checks these rest on).  The study library is tested in test_study.py."""

from __future__ import annotations

import http.server
import os
import threading
from concurrent.futures import Future
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from antpath.errors import ExecutorLost, InvalidParameterError, MapFormatError
from antpath.study import engine
from antpath.study.engine import Inline, ProcessPool, check_scheduler_address, execute
from antpath.study.run import run_study
from antpath.study.spec import load_spec
from helpers import refused, run

SPEC = """
[study]
seeds = {seeds}
[[maps]]
path = "lab"
named = ["case1"]
[[planners]]
name = "paper"
params = {{ ants = 3, iterations = 2 }}
"""


def spec(tmp_path, text=None, seeds=2, name="s.toml") -> Path:
    p = tmp_path / name
    p.write_text(SPEC.format(seeds=seeds) if text is None else text)
    return p


# ------------------------------------------------------------------ the command

def test_study_command(tmp_path, capsys):
    f = spec(tmp_path)
    code, out, err = run(capsys, "study", f, "--out", tmp_path / "o", "--workers", "1")
    assert code == 0 and "study: 2 tasks (2 run now, 0 from earlier runs), 0 errors" in out
    code, out, err = run(capsys, "study", f, "--out", tmp_path / "o", "--scheduler",
                         "nowhere")
    assert code == 2 and "--scheduler" in err and err.count("\n") == 1
    code, out, err = run(capsys, "study", tmp_path / "none.toml", "--out", tmp_path / "o")
    assert code == 2 and "no such file" in err


def test_a_study_keeps_its_parts_whatever_fails_later(capsys, tmp_path, monkeypatch):
    spec = tmp_path / "s.toml"
    spec.write_text('[[maps]]\npath = "lab"\nnamed = ["case1"]\n[[planners]]\nname = '
                    '"astar"\n')

    def fails(*a, **k):
        raise OSError(28, "No space left on device", "summary.md")
    monkeypatch.setattr("antpath.study.summary.write_summary", fails)
    code, out, err = run(capsys, "study", spec, "--out", tmp_path / "o")
    assert code == 2 and err.count("\n") == 1
    assert list((tmp_path / "o" / "parts").glob("part-*.parquet"))


# ------------------------------------------------------------------ the spec
def test_a_deeply_nested_spec_is_one_line(capsys, tmp_path):
    f = spec(tmp_path, "[study]\nseeds = " + "[" * 3000 + "]" * 3000 + "\n")
    code, out, err = run(capsys, "study", f, "--out", tmp_path / "o")
    refused(code, out, err, "nested too deeply")
    assert not (tmp_path / "o").exists()


def test_a_spec_from_dev_zero_is_cut(capsys, tmp_path):
    f = tmp_path / "z.toml"
    os.symlink("/dev/zero", f)
    code, out, err = run(capsys, "study", f, "--out", tmp_path / "o")
    refused(code, out, err, "MiB")


@pytest.mark.parametrize("seeds", ["[18446744073709551615]", "[9223372036854775808]",
                                   "[-1]"])
def test_seeds_outside_int64_are_refused_before_any_part_is_written(capsys, tmp_path, seeds):
    f = spec(tmp_path, SPEC.format(seeds=seeds))
    code, out, err = run(capsys, "study", f, "--out", tmp_path / "o")
    refused(code, out, err, "study.seeds")
    assert not (tmp_path / "o").exists()


def test_the_largest_int64_seed_runs(tmp_path):
    outcome = run_study(spec(tmp_path, SPEC.format(seeds="[9223372036854775807]")),
                        tmp_path / "o", Inline())
    assert outcome.tasks == 1 and outcome.errors == 0


@pytest.mark.parametrize("text, key", [
    (SPEC.format(seeds=10**8), "study.seeds"),
    (SPEC.format(seeds=2).replace("ants = 3", "ants = [" + ",".join(["3"] * 1001) + "]"),
     "top level"),
    (SPEC.format(seeds=1000).replace('named = ["case1"]', "random_pairs = 1001"),
     "maps[0].random_pairs"),
])
def test_the_task_bound_is_checked_before_anything_is_built(tmp_path, monkeypatch, text,
                                                            key):
    import antpath.study.spec as spec_mod

    def no_planner(*a, **k):
        raise AssertionError("a setting was built before the bound was checked")
    monkeypatch.setattr(spec_mod, "make_planner", no_planner)
    with pytest.raises(InvalidParameterError, match="--max-tasks") as exc:
        load_spec(spec(tmp_path, text), max_tasks=1000)
    assert key in str(exc.value)


def test_max_tasks_lowers_and_raises_the_bound(capsys, tmp_path):
    f = spec(tmp_path, seeds=3)
    code, out, err = run(capsys, "study", f, "--out", tmp_path / "o", "--max-tasks", "2")
    refused(code, out, err, "3 seeds make 3 tasks", "bound of 2")
    assert not (tmp_path / "o").exists()
    code, out, err = run(capsys, "study", f, "--out", tmp_path / "o", "--max-tasks", "3",
                         "-q")
    assert code == 0, err


def test_an_empty_planners_table_names_what_it_needs(capsys, tmp_path):
    f = spec(tmp_path, "[[maps]]\npath = \"lab\"\nnamed = [\"case1\"]\n[[planners]]\n")
    code, out, err = run(capsys, "study", f, "--out", tmp_path / "o")
    refused(code, out, err, "planners[0]", "needs a `name`")
    assert "None" not in err


# ------------------------------------------------------------------ the study folder
def test_a_results_table_that_is_a_folder_is_refused_before_any_work(capsys, tmp_path,
                                                                   monkeypatch):
    out = tmp_path / "o"
    (out / "results.parquet").mkdir(parents=True)
    monkeypatch.setattr(engine, "execute", lambda *a, **k: pytest.fail("tasks ran"))
    code, o, err = run(capsys, "study", spec(tmp_path), "--out", out)
    refused(code, o, err, "results.parquet", "is a folder")
    assert sorted(p.name for p in out.iterdir()) == ["results.parquet"]


def test_a_failure_before_any_task_leaves_no_study_folder(capsys, tmp_path, monkeypatch):
    def refuse(self, maps):
        raise InvalidParameterError("cannot reach the Dask scheduler (as if)")
    monkeypatch.setattr(ProcessPool, "start", refuse)
    out = tmp_path / "new" / "o"
    code, o, err = run(capsys, "study", spec(tmp_path), "--out", out, "--workers", "1")
    refused(code, o, err, "Dask")
    assert not (tmp_path / "new").exists()


def test_a_corrupt_or_foreign_part_is_named_and_its_tasks_rerun(capsys, tmp_path):
    f, out = spec(tmp_path), tmp_path / "o"
    first = run_study(f, out, Inline())
    parts = sorted((out / "parts").glob("part-*.parquet"))
    parts[-1].write_bytes(b"not parquet at all")  # (the first is the A* reference's)
    pq.write_table(pa.table({"x": [1]}), out / "parts" / "part-0-foreign.parquet")
    (out / "results.parquet").unlink()
    code, o, err = run(capsys, "study", f, "--out", out)
    assert code == 0, err
    assert f"{parts[-1]}: not a readable part file" in err
    assert "part-0-foreign.parquet: not a readable part file" in err and "task_id" in err
    assert "Traceback" not in err
    assert f"{first.tasks} tasks (1 run now" in o


# ------------------------------------------------------------------ executors
@pytest.mark.parametrize("address, why", [
    ("tcp://host:notaport", "port"), ("tcp://host", "no port"), ("udp://host:1", "scheme"),
    ("nowhere", "no scheme"), ("tcp://:8786", "no host"), ("tcp://host:99999", "port"),
    ("tcp://host:1/path", "only scheme"),
])
def test_scheduler_addresses_are_checked_before_connecting(capsys, tmp_path, address, why):
    with pytest.raises(InvalidParameterError, match=why):
        check_scheduler_address(address)
    for cmd in (["study", spec(tmp_path), "--out", tmp_path / "o"],
                ["compare", "lab", "--pair", "case1", "--planners", "astar"]):
        code, out, err = run(capsys, *cmd, "--scheduler", address)
        refused(code, out, err, "--scheduler", address)
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("address", ["tcp://127.0.0.1:8786", "tls://scheduler.lan:8786",
                                     "tcp://[::1]:8786"])
def test_good_scheduler_addresses_pass(address):
    check_scheduler_address(address)


def test_a_listener_that_is_no_dask_scheduler_is_refused_in_time(tmp_path, monkeypatch):
    distributed = pytest.importorskip("distributed")
    class Quiet(http.server.BaseHTTPRequestHandler):
        def log_message(self, *args):
            pass
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Quiet)
    server.daemon_threads = True
    threading.Thread(target=server.serve_forever, daemon=True).start()
    monkeypatch.setattr(engine, "CONNECT_TIMEOUT_S", 2.0)
    try:
        with pytest.raises(InvalidParameterError, match="cannot reach the Dask scheduler"):
            engine._connect(distributed, f"tcp://127.0.0.1:{server.server_port}")
    finally:
        server.shutdown()


def test_workers_beyond_the_cores_are_capped_with_a_warning(capsys, tmp_path):
    code, out, err = run(capsys, "study", spec(tmp_path), "--out", tmp_path / "o",
                         "--workers", "1000000", "-q")
    assert code == 0, err
    assert "1000000 workers are more than this machine's" in err
    with pytest.warns(UserWarning, match="cores"):
        assert ProcessPool(10**6).workers == len(os.sched_getaffinity(0))


class _LostCluster(Inline):
    """An executor whose second batch fails as a Dask future does when its scheduler
    stops."""

    scheduler = "tcp://gone:8786"

    def __init__(self, good: int = 2):
        self.n, self.good = 0, good

    def wait(self, futures, timeout):
        return list(futures)  # in the order submitted

    def submit(self, map_key, batch, keep):
        self.n += 1
        if self.n <= self.good:
            return super().submit(map_key, batch, keep)
        f: Future = Future()
        f.set_exception(RuntimeError("FuturesCancelledError: scheduler-connection-lost"))
        return f

    explain = engine.DaskExecutor.explain


def test_a_lost_cluster_is_one_line_exit_4_and_a_rerun_resumes(capsys, tmp_path,
                                                               monkeypatch):
    import antpath.cli.study as cli_study

    f, out = spec(tmp_path, seeds=6), tmp_path / "o"
    monkeypatch.setattr(cli_study, "executor_from_args", lambda args: _LostCluster())
    code, o, err = run(capsys, "study", f, "--out", out)
    assert code == 4, err
    assert err.count("\n") == 1 and "was lost" in err and "rerun the same command" in err
    assert "tcp://gone:8786" in err
    kept = len(list((out / "parts").glob("part-*.parquet")))
    assert kept >= 1
    monkeypatch.undo()
    again = run_study(f, out, Inline())
    assert again.reused >= 1 and again.ran + again.reused == again.tasks == 6


def test_execute_turns_only_executor_failures_into_executor_lost(tmp_path):
    spec_ = load_spec(spec(tmp_path))
    from antpath.study.tasks import build_tasks, grid_payload

    payload = grid_payload(spec_.maps[0].grid)
    tasks, _ = build_tasks(spec_, {"lab": payload.key})
    ex = _LostCluster(good=1)
    ex.start([payload])
    with pytest.raises(ExecutorLost, match="1 of 2 tasks had finished"):
        execute(tasks, ex, on_batch=lambda outs: None)
    # an executor without `explain` (the pool, inline) raises what it raised
    bad = Inline()
    bad.submit = lambda *a: (_ for _ in ()).throw(MapFormatError("x"))
    with pytest.raises(MapFormatError):
        execute(tasks, bad, on_batch=lambda outs: None)


@pytest.mark.slow
def test_ctrl_c_from_a_terminal_on_a_local_cluster_is_one_line(tmp_path):
    """A terminal's Ctrl-C reaches the whole process group; the LocalCluster's workers
    start with it blocked, so only the driver answers (no worker tracebacks)."""
    import signal
    import subprocess
    import sys
    import time

    pytest.importorskip("distributed")
    f = spec(tmp_path, SPEC.format(seeds=3000).replace("iterations = 2", "iterations = 60"))
    p = subprocess.Popen([sys.executable, "-m", "antpath.cli", "study", str(f), "--out",
                          str(tmp_path / "o"), "--scheduler", "local", "--workers", "2", "-q"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                         start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while not list((tmp_path / "o" / "parts").glob("part-*.parquet")):
            assert p.poll() is None and time.monotonic() < deadline, p.stderr.read()
            time.sleep(0.1)
        os.killpg(p.pid, signal.SIGINT)
        _, err = p.communicate(timeout=60)
    finally:
        p.kill()
    assert p.returncode == 130 and err == "antpath: interrupted\n", err


def test_a_scheduler_without_workers_is_named_with_the_remedy(capsys, tmp_path):
    distributed = pytest.importorskip("distributed")
    import logging

    with distributed.LocalCluster(n_workers=0, processes=False, protocol="tcp",
                                  dashboard_address=":0",
                                  silence_logs=logging.ERROR) as cluster:
        address = cluster.scheduler_address
        code, out, err = run(capsys, "study", spec(tmp_path), "--out", tmp_path / "o",
                             "--scheduler", address)
    refused(code, out, err, address, "has no workers", "dask worker")
    assert not (tmp_path / "o").exists()


@pytest.mark.slow
def test_a_scheduler_stopped_mid_study_is_one_line_exit_4(capsys, tmp_path):
    distributed = pytest.importorskip("distributed")
    import logging
    import time

    f = spec(tmp_path, SPEC.format(seeds=3000).replace("iterations = 2", "iterations = 60"))
    out = tmp_path / "o"
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=":0", silence_logs=logging.ERROR)

    def stop_when_some_tasks_are_back():
        while not (out / "parts").is_dir() or not list((out / "parts").glob("part-*")):
            time.sleep(0.05)
        try:
            cluster.close()
        except Exception:  # noqa: BLE001 - the cluster's own shutdown noise, not antpath's
            pass
    t = threading.Thread(target=stop_when_some_tasks_are_back, daemon=True)
    t.start()
    code, o, err = run(capsys, "study", f, "--out", out, "--scheduler",
                       cluster.scheduler_address, "-q")
    t.join(30)
    assert code == 4, err
    line = err.strip().splitlines()[-1]
    assert err.count("antpath:") == 1 and "Traceback" not in err, err
    assert "was lost" in line and "rerun the same command to resume" in line
    assert list((out / "parts").glob("part-*.parquet"))
