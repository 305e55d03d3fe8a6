"""Write files whole or not at all: a temporary file in the same folder, then a rename.

What the target is decides how it is written:

- a regular file, or nothing yet: a temporary file beside it, renamed onto it when complete;
- a symbolic link: the same, onto the file the link points to (the link stays a link);
- a FIFO or a character device (``/dev/stdout``, ``/dev/null``): opened and written as a
  stream, never replaced by a regular file.

A stream whose reader has gone (``--out /dev/stdout | head -1``) is dropped silently, as
a closed stdout is.  Each file written and folder made is noted in a journal, so that a
command that fails after its work can remove the files and folders it added
(:func:`undo_new_writes`; a file it replaced cannot be brought back, which is why every
target is checked before the work).

A temporary file is named ``.NAME.antpath-partial-PID-XXXXXXXX.tmp``: hidden, and saying
what it is.  One left behind by a process that was killed hard is removed on the next write
to the same target; while a write is under way, :func:`remove_partial_files` (which the CLI
calls on Ctrl-C) removes this process's own.
"""

from __future__ import annotations

import os
import re
import stat
import tempfile
from collections.abc import Callable
from pathlib import Path

__all__ = ["WritesAborted", "abort_writes", "allow_writes", "atomic_write",
           "check_writable_folder", "is_stream", "make_folders", "remove_partial_files",
           "stop_journal", "undo_new_writes", "write_bytes_atomic", "write_text_atomic"]

_TAG = "antpath-partial"
#: temporary files this process is writing right now
_PENDING: set[str] = set()
#: set on Ctrl-C: no write that is under way may still be renamed onto its target
_ABORTED = False
#: what this command wrote (file, whether it existed before) and the folders it made; kept
#: only from :func:`allow_writes` (the CLI, when a command starts), so a library user's
#: long run collects nothing
_WRITTEN: list[tuple[Path, bool]] = []
_MADE: list[Path] = []
_JOURNAL = False


class WritesAborted(Exception):
    """A write was stopped because the command was interrupted."""


def abort_writes() -> None:
    """Stop every write: remove this process's temporary files, and let none that is
    still being written be renamed onto its target (the CLI calls it on Ctrl-C)."""
    global _ABORTED
    _ABORTED = True
    remove_partial_files()


def allow_writes() -> None:
    """Undo :func:`abort_writes` (a new command starts) and start a new journal."""
    global _ABORTED, _JOURNAL
    _ABORTED = False
    _JOURNAL = True
    _WRITTEN.clear()
    _MADE.clear()


def stop_journal() -> None:
    """Note no more writes of this command (a study keeps every part it wrote)."""
    global _JOURNAL
    _JOURNAL = False
    _WRITTEN.clear()
    _MADE.clear()


def undo_new_writes() -> list[Path]:
    """Remove the files this command created (not those it replaced) and the folders it
    made, once empty; returns what was removed.  The CLI calls it when a command fails
    after some of its outputs were written."""
    removed = []
    for path, existed in reversed(_WRITTEN):
        if not existed:
            try:
                os.unlink(path)
                removed.append(path)
            except OSError:
                pass
    for folder in reversed(_MADE):
        try:
            folder.rmdir()
            removed.append(folder)
        except OSError:
            pass
    _WRITTEN.clear()
    _MADE.clear()
    return removed


def make_folders(folder) -> Path:
    """``folder.mkdir(parents=True, exist_ok=True)``, noting the folders it makes."""
    folder = Path(folder)
    missing = []
    for p in (folder, *folder.parents):
        if p.exists() or not str(p):
            break
        missing.append(p)
    folder.mkdir(parents=True, exist_ok=True)
    if _JOURNAL:
        _MADE.extend(reversed(missing))
    return folder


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


def is_stream(path) -> bool:
    """Whether ``path`` (links followed) is a FIFO or a character device: written as a
    stream, never replaced."""
    try:
        mode = os.stat(path).st_mode
    except (OSError, ValueError):
        return False
    return stat.S_ISFIFO(mode) or stat.S_ISCHR(mode)


def _prefix(name: str) -> str:
    # a short name: the user's may already be near the 255-byte limit
    return f".{name[:40]}.{_TAG}-"


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, ValueError):
        return True
    return True


def _remove_stale(folder: Path, name: str) -> None:
    """Remove temporary files of ``name`` whose writing process no longer runs."""
    pattern = re.compile(re.escape(_prefix(name)) + r"(\d+)-[^/]*\.tmp$")
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return
    for entry in entries:
        m = pattern.match(entry.name)
        if m and int(m.group(1)) != os.getpid() and not _pid_alive(int(m.group(1))):
            try:
                os.unlink(entry.path)
            except OSError:
                pass


def remove_partial_files() -> None:
    """Remove the temporary files this process is writing (on an interrupt)."""
    for tmp in list(_PENDING):
        try:
            os.unlink(tmp)
        except OSError:
            pass
        _PENDING.discard(tmp)


def atomic_write(path, writer: Callable[[str], None]) -> Path:
    """Call ``writer(tmp_path)`` and rename the finished file onto ``path``.

    On any error the temporary file is removed and ``path`` is left as it was.  A link is
    followed (its target is replaced, the link stays); a FIFO or character device is handed
    to ``writer`` itself and written as a stream.
    """
    path = Path(path)
    if _ABORTED:
        raise WritesAborted(str(path))
    if is_stream(path):
        try:
            writer(str(path))
        except BrokenPipeError:  # the reader has gone (| head -1): the rest is dropped
            pass
        return path
    target = Path(os.path.realpath(path)) if path.is_symlink() else path
    folder = target.parent if str(target.parent) else Path(".")
    try:
        make_folders(folder)
        _remove_stale(folder, target.name)
        fd, tmp = tempfile.mkstemp(prefix=f"{_prefix(target.name)}{os.getpid()}-",
                                   suffix=".tmp", dir=folder)
    except OSError as exc:  # name the file the user asked for, not our temporary one
        raise OSError(exc.errno, exc.strerror, str(path)) from None
    _PENDING.add(tmp)
    os.close(fd)
    try:
        writer(tmp)
        # mkstemp makes the file private (0600); give it the mode a plain open() would
        os.chmod(tmp, 0o666 & ~_umask())
        if _ABORTED:
            raise WritesAborted(str(path))
        existed = os.path.lexists(target)
        os.replace(tmp, target)
        if _JOURNAL:
            _WRITTEN.append((target, existed))
    except BaseException as exc:
        full = isinstance(exc, OSError) and exc.errno is None and _disk_full(folder)
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        if isinstance(exc, OSError) and getattr(exc, "filename", None) in (tmp, None):
            # name the file the user asked for; a writer's own message without an errno
            # (numpy: "N requested and M written") on a full disk says what happened
            why = exc.strerror or " ".join(str(exc).split()) or type(exc).__name__
            if full:
                why = "No space left on device"
            raise OSError(exc.errno, why, str(path)) from None
        raise
    finally:
        _PENDING.discard(tmp)
    return path


def _disk_full(folder: Path) -> bool:
    try:
        return os.statvfs(folder).f_bavail == 0
    except OSError:
        return False


def check_writable_folder(folder) -> None:
    """Raise ``OSError`` (naming ``folder``) unless a file can be created in ``folder``."""
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{_TAG}-check.", suffix=".tmp", dir=folder)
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
