"""The map commands: ``antpath convert``, ``antpath voxelize`` and ``antpath scenes``."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from ..io import scenes
from ..io.maps import load_scene, save_map
from .args import check_distinct_targets, check_output_path
from .plan import add_map_options

__all__ = ["PLACEMENT_FREE_FORMATS", "add_parsers", "run_convert", "run_scenes",
           "run_voxelize"]

#: formats that store occupancy only, without cell size and origin
PLACEMENT_FREE_FORMATS = (".3dmap", ".npy")


def add_parsers(sub) -> None:
    """The ``convert``, ``voxelize`` and ``scenes`` commands."""
    conv = sub.add_parser("convert", help="convert a map between formats (by suffix)")
    conv.add_argument("source", metavar="IN", help="map file or built-in scene name")
    conv.add_argument("target", metavar="OUT", help="output map file")

    vox = sub.add_parser("voxelize", help="convert an OctoMap or point cloud to a voxel map at "
                                          "a chosen resolution")
    vox.add_argument("source", metavar="IN", help="map file (.bt, .ot, .ply, .pcd, .xyz, ...)")
    vox.add_argument("target", metavar="OUT", help="output map file (format by suffix)")
    add_map_options(vox)

    sub.add_parser("scenes", help="list the built-in scenes")


def run_convert(args) -> bool:
    check_output_path(args.target)
    check_distinct_targets({"OUT": args.target}, {"IN": args.source})
    scene = load_scene(args.source)
    g = scene.grid
    suffix = Path(args.target).suffix.lower()
    if suffix in PLACEMENT_FREE_FORMATS and (g.cell_size != 1.0 or np.any(g.origin != 0)):
        print(f"antpath: note: {suffix} keeps occupancy only; the cell size {g.cell_size:g} m "
              f"and origin {tuple(float(v) for v in g.origin)} are not stored (reading it "
              f"back gives 1 m cells at the origin)", file=sys.stderr)
    save_map(scene.grid, args.target, scene=scene)
    print(f"wrote {args.target}: {'x'.join(map(str, g.shape))}, {g.n_occupied} occupied")
    return True


def run_voxelize(args) -> bool:
    check_output_path(args.target)
    check_distinct_targets({"OUT": args.target}, {"IN": args.source})
    scene = load_scene(args.source, resolution=args.resolution, unknown=args.unknown)
    save_map(scene.grid, args.target, scene=scene)
    g = scene.grid
    print(f"wrote {args.target}: {'x'.join(map(str, g.shape))} cells of {g.cell_size:g} m, "
          f"{g.n_occupied} occupied")
    return True


def run_scenes(args) -> bool:
    for name in scenes.names():
        s = scenes.get(name)
        pairs = ", ".join(f"{k} {s.grid.cell_to_number(a)}->{s.grid.cell_to_number(b)}"
                          for k, (a, b) in s.pairs.items())
        print(f"{name}: {'x'.join(map(str, s.grid.shape))} cells, {s.grid.n_occupied} "
              f"occupied; pairs: {pairs or 'none'}")
        if s.description:
            print("  " + s.description.strip().splitlines()[0])
    return True
