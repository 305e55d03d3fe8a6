"""One entry point for every map format: by file suffix, or a built-in scene name.

The formats antpath reads and writes are listed here, in one table; a program may add its
own with :func:`register_format`.

Examples
--------
>>> scene = load_scene("lab")
>>> scene.grid.shape, sorted(scene.pairs)
((10, 10, 5), ['case1', 'case2'])
"""

from __future__ import annotations

from pathlib import Path

from ..errors import AntpathError, InvalidParameterError, MapFormatError, plain_message
from ..grid import VoxelGrid
from . import scenes
from .binvox import read_binvox, write_binvox
from .movingai import read_3dmap, write_3dmap
from .npy import read_npy, write_npy
from .octomap import UNKNOWN_MODES, load_octomap_scene, write_octomap
from .pointcloud import load_pointcloud_scene, write_pointcloud
from .scene import DeferredScene, Scene, read_scene, write_scene

__all__ = ["UNKNOWN_MODES", "load_map", "load_scene", "register_format",
           "save_map"]  # and MAP_SUFFIXES, computed on access


def _write_toml(grid, path, scene):
    return write_scene(grid, path, description=scene.description if scene else "",
                       pairs=scene.pairs if scene else None)


#: suffix -> (reader(path) -> Scene, writer(grid, path, scene) -> Path)
_FORMATS = {
    ".toml": (read_scene, _write_toml),
    ".3dmap": (lambda p: Scene(read_3dmap(p)), lambda g, p, s: write_3dmap(g, p)),
    ".npy": (lambda p: Scene(read_npy(p)), lambda g, p, s: write_npy(g, p)),
    ".binvox": (lambda p: Scene(read_binvox(p)), lambda g, p, s: write_binvox(g, p)),
    ".bt": (load_octomap_scene, lambda g, p, s: write_octomap(g, p)),
    ".ot": (load_octomap_scene, lambda g, p, s: write_octomap(g, p)),
    ".ply": (load_pointcloud_scene, lambda g, p, s: write_pointcloud(g, p)),
    ".pcd": (load_pointcloud_scene, lambda g, p, s: write_pointcloud(g, p)),
    ".xyz": (load_pointcloud_scene, lambda g, p, s: write_pointcloud(g, p)),
    ".las": (load_pointcloud_scene, lambda g, p, s: write_pointcloud(g, p)),
    ".laz": (load_pointcloud_scene, lambda g, p, s: write_pointcloud(g, p)),
}
_READERS = {suffix: rw[0] for suffix, rw in _FORMATS.items()}
_WRITERS = {suffix: rw[1] for suffix, rw in _FORMATS.items()}


def __getattr__(name):
    if name == "MAP_SUFFIXES":  # computed on access: a program may register more
        return tuple(_READERS)
    raise AttributeError(name)


def register_format(suffix: str, reader=None, writer=None) -> None:
    """Add a map format of your own: ``reader(path) -> Scene``, ``writer(grid, path, scene)``."""
    suffix = suffix.lower()
    if reader is not None:
        _READERS[suffix] = reader
    if writer is not None:
        _WRITERS[suffix] = writer


_WHERE = {"resolution": "the voxelisation options apply to OctoMap (.bt, .ot) and "
                        "point-cloud (.ply, .pcd, .xyz, .las, .laz) maps only",
          "unknown": "it applies to OctoMap (.bt, .ot) maps only"}


def _guarded(call, path: str, what: str):
    """Run ``call()`` (a reader or a voxeliser) so that any failure on a malformed file is
    the one-line :class:`MapFormatError` naming ``path``.

    The readers check what they know; this is the net under them for whatever a parser or a
    library raises on input nobody foresaw (a RecursionError on nesting thousands deep, an
    OverflowError on a 20-digit size): the message never shows a traceback or an object
    repr.  Out-of-memory and interrupts pass through to the CLI's own handling.
    """
    try:
        return call()
    except MapFormatError as exc:
        if exc.path is None:  # name the file the user gave
            raise MapFormatError(str(exc), path=path) from None
        raise
    except AntpathError as exc:  # e.g. a placement VoxelGrid refuses
        raise MapFormatError(str(exc), path=path) from None
    except MemoryError:
        raise
    except OSError as exc:
        raise MapFormatError(f"cannot read: {exc.strerror or plain_message(exc)}",
                             path=path) from None
    except Exception as exc:  # noqa: BLE001 - see the docstring
        raise MapFormatError(f"malformed {what} ({plain_message(exc)})", path=path) from None


def _read(source) -> Scene:
    text = str(source)
    if text in scenes.names():
        return scenes.get(text)
    path = Path(text)
    suffix = path.suffix.lower()
    if path.is_dir():
        raise MapFormatError("is a folder; MAP is a map file (one of "
                             f"{', '.join(_READERS)}) or a built-in scene name", path=text)
    if suffix not in _READERS:
        if not path.suffix and not path.exists():
            raise MapFormatError(f"unknown scene {text!r}; built-in scenes: "
                                 f"{', '.join(scenes.names())}")
        raise MapFormatError(f"unknown map format {path.suffix!r}; known: "
                             f"{', '.join(_READERS)}", path=text)
    what = f"{suffix} file"
    scene = _guarded(lambda: _READERS[suffix](path), text, what)
    if isinstance(scene, DeferredScene) and scene._voxeliser is not None:
        voxeliser = scene._voxeliser
        scene._voxeliser = lambda **opts: _guarded(lambda: voxeliser(**opts), text, what)
    return scene


def load_scene(source, *, resolution: float | None = None, unknown: str = "free") -> Scene:
    """Load a map file (by suffix) or a built-in scene (by name) as a :class:`Scene`.

    Parameters
    ----------
    source : str or path
        A map file or the name of a built-in scene.
    resolution : float, optional
        Cell size in metres to voxelise an OctoMap (default: the tree's) or a point cloud
        (default: its antpath grid comment, else 0.1 m).
    unknown : {"free", "occupied"}
        What an OctoMap's unknown space (no leaf covers it) becomes.

    Point clouds and OctoMaps are read at once (a malformed file fails here) and voxelised
    on first use, with these options: a cloud far too large for the default 0.1 m still
    loads at 10 m.  An option the map cannot take (either on a voxel map, ``unknown`` on a
    point cloud) is refused, never silently ignored.
    """
    scene = _read(source)
    opts = {}
    if resolution is not None:
        opts["resolution"] = resolution
    if unknown != "free":
        opts["unknown"] = unknown
    takes = scene.options if isinstance(scene, DeferredScene) else ()
    for key in opts:
        if key not in takes:
            raise InvalidParameterError(f"--{key} does not apply to {source}: "
                                        f"{_WHERE[key]}")
    if not opts:  # a point cloud or OctoMap stays deferred: voxelised on first use
        return scene
    return Scene(scene.voxelise(**opts), scene.description, scene.pairs)


def load_map(source, *, resolution: float | None = None, unknown: str = "free") -> VoxelGrid:
    """Load a map file (by suffix) or a built-in scene (by name) as a :class:`VoxelGrid`
    (options as for :func:`load_scene`)."""
    return load_scene(source, resolution=resolution, unknown=unknown).grid


def save_map(grid: VoxelGrid, path, *, scene: Scene | None = None) -> Path:
    """Write ``grid`` to ``path`` in the format its suffix names, whole or not at all."""
    suffix = Path(path).suffix.lower()
    if suffix not in _WRITERS:
        raise MapFormatError(f"cannot write format {Path(path).suffix!r}; writable: "
                             f"{', '.join(_WRITERS)}", path=str(path))
    return _WRITERS[suffix](grid, path, scene)
