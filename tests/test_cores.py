"""How many cores antpath may use and how many are free (antpath.cores)."""

from __future__ import annotations

import os

import pytest

from antpath import cores


def test_usable_cores_follow_the_affinity_and_the_quota(monkeypatch):
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0, 1, 2, 3}, raising=False)
    monkeypatch.setattr(cores, "_quota_cores", lambda: float("inf"))
    assert cores.usable_cores() == 4
    monkeypatch.setattr(cores, "_quota_cores", lambda: 1.5)   # docker --cpus 1.5
    assert cores.usable_cores() == 2
    monkeypatch.setattr(cores, "_quota_cores", lambda: 0.2)
    assert cores.usable_cores() == 1


@pytest.mark.parametrize("others, limit, free", [
    (0.0, None, 4), (1.0, None, 3), (2.9, None, 2), (4.0, None, 1), (12.0, None, 1),
    (0.0, 2, 2), (3.0, 2, 1),
])
def test_free_cores_leave_what_others_use(monkeypatch, others, limit, free):
    monkeypatch.delenv("NUMBA_NUM_THREADS", raising=False)
    monkeypatch.setattr(cores, "usable_cores", lambda: 4)
    monkeypatch.setattr(cores, "others_running", lambda: others)
    assert cores.free_cores(limit) == free


@pytest.mark.parametrize("value, cap, free", [
    ("1", 1, 1), ("3", 3, 3), ("16", 16, 4), ("0", None, 4), ("two", None, 4),
])
def test_numba_num_threads_caps_every_threaded_part(monkeypatch, value, cap, free):
    monkeypatch.setenv("NUMBA_NUM_THREADS", value)
    monkeypatch.setattr(cores, "usable_cores", lambda: 4)
    monkeypatch.setattr(cores, "others_running", lambda: 0.0)
    assert cores.thread_cap() == cap
    assert cores.free_cores() == free


def test_one_numba_thread_means_one_leg_thread(monkeypatch):
    from antpath.tour.colony import default_workers
    monkeypatch.setattr(cores, "others_running", lambda: 0.0)
    monkeypatch.setenv("NUMBA_NUM_THREADS", "1")
    assert default_workers() == 1


def test_the_runnable_count_is_read_from_proc_loadavg_less_the_caller(monkeypatch, tmp_path):
    fake = tmp_path / "loadavg"
    fake.write_text("0.50 0.40 0.30 3/250 12345\n")
    real_open = open
    monkeypatch.setattr("builtins.open", lambda path, *a, **k: real_open(
        fake if path == "/proc/loadavg" else path, *a, **k))
    monkeypatch.setattr(cores, "_running_here", lambda: 1)
    assert cores.others_running() == 2.0
    monkeypatch.setattr(cores, "_running_here", lambda: 2)   # a worker thread on its way
    assert cores.others_running() == 1.0


def test_this_process_counts_at_least_the_caller():
    assert cores._running_here() >= 1


def test_without_proc_the_load_average_stands_in(monkeypatch):
    def no_proc(path, *a, **k):
        raise OSError("no /proc here")
    monkeypatch.setattr("builtins.open", no_proc)
    monkeypatch.setattr(os, "getloadavg", lambda: (2.5, 1.0, 1.0))
    assert cores.others_running() == 1.5


def test_on_this_machine_the_numbers_are_sane():
    n = cores.usable_cores()
    assert 1 <= n <= (os.cpu_count() or 1)
    assert 1 <= cores.free_cores() <= n
    assert cores.others_running() >= 0


def test_one_numba_thread_caps_the_legs_even_when_workers_are_asked_for(monkeypatch):
    import numpy as np

    from antpath import Space, VoxelGrid
    from antpath.tour import leg_matrix
    monkeypatch.setenv("NUMBA_NUM_THREADS", "1")
    cells = np.array([(0, 0, 0), (5, 5, 0), (9, 0, 0), (0, 9, 0)])
    legs = leg_matrix(Space(VoxelGrid(np.zeros((10, 10, 1), bool))), cells, list("abcd"),
                      workers=4)
    assert legs.workers == 1
