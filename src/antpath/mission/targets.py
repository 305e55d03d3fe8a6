"""Output targets, checked before any work: a long run must not fail at its last step.

Every command that writes files checks them first (``plan``, ``tour``, ``compare``,
``study``, ``experiment``, ``convert``): each file can be written, each folder created, no
two options name one file, no output replaces an input, and no file lands where an output
folder puts one of its own.  :func:`check_targets` is the set a mission writes.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

from ..errors import InvalidParameterError
from ..export import check_export_target
from ..io.atomic import check_writable_folder, is_stream
from ..viz.style import figure_files

__all__ = ["check_distinct_targets", "check_folder_apart", "check_output_folder",
           "check_output_path", "check_outputs", "check_targets"]


def _check_creatable(p: Path) -> None:
    parent = p.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        raise InvalidParameterError(f"{p}: cannot be created, {parent} is not a folder")
    if parent == p.parent:  # the folder exists: make sure a file can really be made in it
        try:
            check_writable_folder(parent)
        except OSError as exc:
            raise InvalidParameterError(f"{p}: cannot be written ({exc.strerror})") from None


def check_output_path(path) -> None:
    """Fail before a long run, not after it, when the file ``path`` cannot be written.

    A FIFO or character device is written as a stream; a link is checked at its target."""
    if is_stream(path):
        if not os.access(path, os.W_OK):
            raise InvalidParameterError(f"{path}: cannot be written (permission denied)")
        return
    p = Path(path)
    if p.is_symlink():
        p = Path(os.path.realpath(p))
    if p.is_dir():
        raise InvalidParameterError(f"{p}: is a folder, not a file")
    _check_creatable(p)


def check_targets(options, inputs: dict, figures: Sequence[str] = ()) -> None:
    """The record, export, figure folder and view of a mission (``options``: a
    :class:`~antpath.mission.MissionOptions`): see :func:`check_outputs`."""
    o = options
    check_outputs(inputs, figures, out=o.out, export=o.export, home=o.home, plot=o.plot,
                  figure_formats=o.figure_formats, html=o.html)


def check_outputs(inputs: dict, figures: Sequence[str] = (), *, out=None, export=None,
                  home=None, plot=None, figure_formats=(), html=None) -> None:
    """A command's outputs, before any work: each can be written, no two name one file,
    none is one of ``inputs`` (option -> path), none is a file the figure folder ``plot``
    receives (``figures``: their names without the format)."""
    check_distinct_targets({"--out": out, "--export": export, "--plot": plot,
                            "--html": html}, inputs)
    if plot:
        check_folder_apart("--plot", plot, figure_files(figures, figure_formats),
                           {"--out": out, "--export": export, "--html": html})
    if out and out != "-":
        check_output_path(out)
    if export:
        check_export_target(export, home)
        check_output_path(export)
    if plot:
        check_output_folder(plot)
    if html:
        check_output_path(html)


def check_output_folder(path) -> None:
    """Fail before a long run, not after it, when the folder ``path`` cannot be created
    (a file stands where it or one of its parents should be)."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise InvalidParameterError(f"{p}: is a file, not a folder")
    _check_creatable(p)


def _real(path) -> str:
    return os.path.realpath(os.path.abspath(os.fspath(path)))


def check_folder_apart(option: str, folder, names, files: dict) -> None:
    """Refuse, before any work, a file output (``files``: option -> path) that is one of
    the files ``names`` the output folder ``folder`` receives, the folder itself, or a
    folder above it: one would overwrite the other."""
    root = _real(folder)
    taken = {os.path.join(root, n) for n in names}
    for other, path in files.items():
        if not path or str(path) == "-" or is_stream(path):
            continue
        p = _real(path)
        if p in taken:
            raise InvalidParameterError(f"{other} {path} is a file that {option} {folder} "
                                        f"writes; give it another name")
        if p == root or root.startswith(p.rstrip(os.sep) + os.sep):
            raise InvalidParameterError(f"{other} {path} would be a file where {option} "
                                        f"{folder} needs a folder")


def _identity(path):
    """What makes two names the same file: device and inode when it exists, else the
    resolved path."""
    try:
        st = os.stat(path)
        return ("inode", st.st_dev, st.st_ino)
    except (OSError, ValueError):
        return ("path", os.path.realpath(path))


def check_distinct_targets(outputs: dict, inputs: dict | None = None) -> None:
    """Refuse, before any work, two options naming one file, or an output onto an input.

    ``outputs`` and ``inputs`` map an option name (``--out``, ``MAP``) to a path or None;
    streams (``-``, FIFOs, character devices) are never replaced and may repeat.
    """
    seen: dict = {}
    for option, path in outputs.items():
        if not path or str(path) == "-" or is_stream(path):
            continue
        key = _identity(path)
        if key in seen:
            other, other_path = seen[key]
            raise InvalidParameterError(f"{other} {other_path} and {option} {path} name the "
                                        f"same file; give each its own")
        seen[key] = (option, path)
    for option, path in (inputs or {}).items():
        if not path or is_stream(path) or not os.path.isfile(path):
            continue
        key = _identity(path)
        if key in seen:
            out, out_path = seen[key]
            raise InvalidParameterError(f"{out} {out_path} would overwrite the input "
                                        f"{option} {path}")
