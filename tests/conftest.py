"""Fixtures shared by several test files; plain helpers are in ``helpers.py``."""

import os
from pathlib import Path

import pytest


@pytest.fixture
def unwritable() -> Path:
    """A file in an existing folder that cannot take new files (even as root): /proc."""
    if not os.path.isdir("/proc/self"):
        pytest.skip("needs Linux /proc")
    return Path("/proc/antpath-unwritable.json")


# ------------------------------------------------------------------ skips, said up front
def pytest_collection_modifyitems(config, items):
    """Count the tests that a ``skipif`` mark will skip (data that is not here: the shared
    Moving AI maps and TSPLIB files, an optional package), by reason."""
    reasons: dict[str, int] = {}
    for item in items:
        for mark in item.iter_markers("skipif"):
            condition = mark.args[0] if mark.args else mark.kwargs.get("condition")
            if isinstance(condition, bool) and condition:
                reason = mark.kwargs.get("reason", "no reason given")
                reasons[reason] = reasons.get(reason, 0) + 1
                break
    config._antpath_skips = reasons


def pytest_collection_finish(session):
    """Say once, before the run, which tests will skip and why (not only with ``-rs``)."""
    reasons = getattr(session.config, "_antpath_skips", None)
    reporter = session.config.pluginmanager.get_plugin("terminalreporter")
    if reasons and reporter is not None:
        total = sum(reasons.values())
        said = "; ".join(f"{n} {reason}" for reason, n in sorted(reasons.items()))
        reporter.write_line(f"antpath: {total} test{'s' * (total != 1)} will skip: {said} "
                            f"(-rs lists them)")


def pytest_terminal_summary(terminalreporter):
    """Say once, at the end, which tests skipped for a reason found only while running (a
    browser, a file system's limits), beside the skips said up front."""
    up_front = set(getattr(terminalreporter.config, "_antpath_skips", None) or ())
    reasons: dict[str, int] = {}
    for report in terminalreporter.stats.get("skipped", []):
        if not isinstance(report.longrepr, tuple):
            continue
        reason = str(report.longrepr[2]).removeprefix("Skipped: ")
        if reason not in up_front:
            reasons[reason] = reasons.get(reason, 0) + 1
    if reasons:
        total = sum(reasons.values())
        said = "; ".join(f"{n} {reason}" for reason, n in sorted(reasons.items()))
        terminalreporter.write_line(f"antpath: {total} more test{'s' * (total != 1)} skipped "
                                    f"while running: {said}")
