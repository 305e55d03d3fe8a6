"""What the benchmarks record about the machine and the code they measured."""

from __future__ import annotations

import os
import platform
import subprocess
from importlib import metadata
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def _first(path: str, key: str) -> str | None:
    try:
        for line in Path(path).read_text().splitlines():
            if line.startswith(key):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return None


def source_state() -> str:
    """The commit the measured antpath comes from, and whether src/ differs from it."""
    try:
        head = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"],
                              capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(REPO), "status", "--porcelain", "--", "src"],
                               capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown (not a git checkout)"
    return head + (" + uncommitted changes in src/" if dirty else "")


def machine(packages) -> dict:
    """CPU, cores, memory, Python, OS, the versions of ``packages`` and antpath's commit."""
    mem = _first("/proc/meminfo", "MemTotal")
    versions = {}
    for pkg in packages:
        try:
            versions[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            versions[pkg] = "not installed"
    return {"cpu": _first("/proc/cpuinfo", "model name") or "unknown",
            "cores": os.cpu_count(),
            "memory": f"{int(mem.split()[0]) / 2**20:.1f} GiB" if mem else "unknown",
            "python": platform.python_version(), "os": platform.platform(),
            "versions": versions, "antpath_commit": source_state()}


def load() -> str:
    """The 1, 5 and 15 minute load averages."""
    return " ".join(f"{v:.2f}" for v in os.getloadavg())
