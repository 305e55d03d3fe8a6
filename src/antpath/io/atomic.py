"""Write files whole or not at all: a temporary file in the same folder, then a rename."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path

__all__ = ["atomic_write", "write_text_atomic", "write_bytes_atomic"]


def _umask() -> int:
    """The process umask, read without changing it where the OS allows (Linux)."""
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0)  # elsewhere: briefly set and restore it
    os.umask(mask)
    return mask


def atomic_write(path, writer: Callable[[str], None]) -> Path:
    """Call ``writer(tmp_path)`` and rename the finished file onto ``path``.

    On any error the temporary file is removed and ``path`` is left as it was.
    """
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        # a short temporary name: the user's name may already be near the 255-byte limit
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name[:40]}.", suffix=".tmp", dir=folder)
    except OSError as exc:  # name the file the user asked for, not our temporary one
        raise OSError(exc.errno, exc.strerror, str(path)) from None
    os.close(fd)
    try:
        writer(tmp)
        # mkstemp makes the file private (0600); give it the mode a plain open() would
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        if isinstance(exc, OSError) and getattr(exc, "filename", None) == tmp:
            raise OSError(exc.errno, exc.strerror, str(path)) from None
        raise
    return path


def check_writable_folder(folder) -> None:
    """Raise ``OSError`` (naming ``folder``) unless a file can be created in ``folder``."""
    try:
        fd, tmp = tempfile.mkstemp(prefix=".antpath-check.", suffix=".tmp", dir=folder)
    except OSError as exc:
        raise OSError(exc.errno, exc.strerror, str(folder)) from None
    os.close(fd)
    os.unlink(tmp)


def write_text_atomic(path, text: str) -> Path:
    def _w(tmp):
        with open(tmp, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
    return atomic_write(path, _w)


def write_bytes_atomic(path, data: bytes) -> Path:
    def _w(tmp):
        with open(tmp, "wb") as fh:
            fh.write(data)
    return atomic_write(path, _w)
