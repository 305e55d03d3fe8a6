"""``antpath plan``'s options beyond the endpoints: the colony's flags reaching the colony and
the record, the clearance (--uav-radius, --margin, --clearance-measure), point clouds at a
--resolution and --unknown, a Moving AI scenario line (--scen, --line), the stop reason."""

from __future__ import annotations

import json

import numpy as np
import pytest

from antpath import cli
from antpath.cli import main
from antpath.colony import FLAT_PARAMS, AntColony
from antpath.colony.presets import preset_names
from antpath.io import scenes
from antpath.io.pointcloud import read_pointcloud
from helpers import MOVINGAI, needs_movingai, refused, run, write
from inflate_oracle import oracle_distance

# ------------------------------------------------------------------ the colony's flags
BASE = ("plan", "lab", "--pair", "case1", "--planner", "aco", "--quiet")


def test_cli_flags_reach_the_colony_and_the_json(capsys, tmp_path):
    out = tmp_path / "r.json"
    code, _, err = run(capsys, *BASE, "--preset", "max_min_ant_system", "--ants", 4,
                       "--iterations", 3, "--alpha", 2, "--beta", 3, "--rho", 0.6, "--q", 7,
                       "--q0", 0.25, "--xi", 0.2, "--p-best", 0.1, "--reinit-after", 2,
                       "--max-steps", 300, "--target-cost", 0, "--deposit", "ant_density",
                       "--depositors", "best_so_far", "--dead-end", "discard",
                       "--local-search", 1, "--seed", 5, "--out", out)
    assert code == 0 and err == ""
    data = json.loads(out.read_text())
    p = data["params"]
    assert p["name"] == "max_min_ant_system"
    assert (p["ants"], p["iterations"], p["alpha"], p["beta"], p["rho"], p["q"], p["q0"],
            p["xi"], p["p_best"], p["reinit_after"], p["max_steps"], p["target_cost"]) == \
        (4, 3, 2.0, 3.0, 0.6, 7.0, 0.25, 0.2, 0.1, 2, 300, 0.0)
    assert (p["deposit"], p["depositors"], p["dead_end"], p["local_search"],
            p["local_search_radius"], p["local_update"], p["bounds"]) == \
        ("ant_density", "best_so_far", "discard", True, 1, True, True)
    assert set(data["history"]) == {"best_cost", "iteration_best_cost", "mean_cost",
                                    "n_reached", "tau_min", "tau_max"}
    assert all(len(v) == data["stats"]["iterations"] for v in data["history"].values())
    # the JSON rebuilds the colony
    again = AntColony().with_params(**p)
    assert again.get_params() == p


@pytest.mark.parametrize("argv", [
    ("--ants", "0"), ("--ants", "1.5"), ("--rho", "1"), ("--rho", "0"), ("--q0", "1.01"),
    ("--xi", "1"), ("--alpha", "nan"), ("--beta", "inf"), ("--time-limit", "0"),
    ("--preset", "ant_farm"), ("--p-best", "1"), ("--patience", "-3"), ("--q", "0"),
])
def test_cli_bad_colony_values_are_one_line_exit_2(capsys, argv):
    code, out, err = run(capsys, *BASE, *argv)
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1, err


@pytest.mark.parametrize("flag", ["--ants", "--max-steps"])
def test_cli_huge_counts_are_bad_input(capsys, flag):
    code, out, err = run(capsys, *BASE, "--iterations", 1, flag, 10**20)
    assert code == 2 and len(err.strip().splitlines()) == 1, err


def test_every_colony_parameter_has_a_cli_flag():
    parser = cli.build_parser()
    plan = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction") \
        .choices["plan"]
    dests = {a.dest for a in plan._actions}
    missing = [k for k in FLAT_PARAMS if f"aco_{k}" not in dests]
    assert missing == []


@pytest.mark.parametrize("name", preset_names())
def test_preset_names_are_planners_in_the_cli(capsys, name):
    code, out, err = run(capsys, "plan", "lab", "--pair", "case2", "--planner", name,
                         "--ants", 3, "--iterations", 2, "--seed", 1)
    assert code == 0 and err == "" and out.startswith(f"{name}: solved")


# ------------------------------------------------------------------ the clearance
def test_cli_endpoint_inside_the_inflated_zone(capsys):
    # lab case1's goal 2,6,1 sits right above the bench: its centre is 0.5 m from it
    rc = main(["plan", "lab", "--pair", "case1", "--planner", "astar", "--uav-radius", "0.4",
               "--margin", "0.2"])
    assert rc == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "goal 2,6,1" in err and "0.500 m" in err and "clearance 0.6 m" in err
    assert "uav radius 0.4 m + margin 0.2 m" in err


@pytest.mark.parametrize("measure", ["centre", "cell"])
def test_cli_path_keeps_the_clearance(tmp_path, measure):
    out = tmp_path / "r.json"
    rc = main(["plan", "lab", "--start", "5,0,0", "--goal", "0,9,0", "--planner", "astar",
               "--uav-radius", "0.3", "--margin", "0.2", "--clearance-measure", measure,
               "--smooth", "shortcut", "--out", str(out), "-q"])
    assert rc == 0
    data = json.loads(out.read_text())
    assert data["stats"]["inflation"]["clearance"] == 0.5
    lab = scenes.get("lab").grid
    occupied = list(zip(*np.nonzero(lab.occupancy), strict=True))
    for cell in data["path"]:
        d = min(oracle_distance(cell, o, lab.cell_size, measure) for o in occupied)
        assert d >= 0.5


def test_plan_warns_when_the_centre_clearance_blocks_no_cell(capsys):
    code = main(["plan", "lab", "--pair", "case1", "--planner", "astar", "--uav-radius", "0.3",
                 "--margin", "0.1", "-q"])
    err = capsys.readouterr().err
    assert code == 0
    assert err == ("antpath: warning: clearance 0.4 m blocks no extra cell at 1 m cells with "
                   "--clearance-measure centre; use --clearance-measure cell for a guarantee "
                   "at every point\n")
    # more than half a cell blocks cells: no warning
    main(["plan", "lab", "--pair", "case1", "--planner", "astar", "--uav-radius", "0.6", "-q"])
    assert "warning" not in capsys.readouterr().err


# ------------------------------------------------------------------ point clouds
def test_cli_plan_and_voxelize_at_a_resolution(tmp_path, capsys):
    # a wall of points between two free areas, at 0.5 m cells
    pts = [(x * 0.5 + 0.25, 1.25, z * 0.5 + 0.25) for x in range(0, 5) for z in range(0, 2)]
    pts += [(0.1, 0.1, 0.1), (2.4, 2.4, 0.9)]  # corners that fix the extent
    cloud = write(tmp_path / "room.xyz", "".join(f"{x} {y} {z}\n" for x, y, z in pts))
    code, out, _ = run(capsys, "voxelize", cloud, tmp_path / "room.npy", "--resolution", "0.5")
    assert code == 0
    assert "5x5x2 cells of 0.5 m" in out
    g = read_pointcloud(cloud, resolution=0.5)
    assert g.occupancy[:, 2, :].all()
    out = tmp_path / "r.json"
    rc = run(capsys, "plan", cloud, "--resolution", "0.5", "--start", "1,0,0", "--goal",
             "1,4,0", "--planner", "astar", "--out", out, "-q")[0]
    assert rc == 1  # the wall spans the room: no path, proven by A*
    assert out.exists()
    code, _, err = run(capsys, "plan", "lab", "--resolution", "0.5", "--pair", "case1",
                       "--planner", "astar")
    assert code == 2
    assert "apply to OctoMap" in err


def test_plan_resolution_on_a_point_cloud_is_used(tmp_path, capsys):
    cloud = write(tmp_path / "c.xyz", "0.5 0.5 0.5\n2.5 2.5 1.5\n")
    out = tmp_path / "r.json"
    code = run(capsys, "plan", cloud, "--resolution", "1", "--planner", "astar",
               "--start", "0,1,0", "--goal", "1,0,0", "--out", out, "-q")[0]
    assert code == 0
    assert json.loads(out.read_text())["problem"]["cell_size"] == 1.0


def test_plan_resolution_is_used_for_a_large_point_cloud(tmp_path, capsys):
    cloud = write(tmp_path / "hall.xyz", "5 5 5\n605 605 65\n")  # 600 m: too many 0.1 m cells
    code, out, err = run(capsys, "plan", cloud, "--resolution", "10", "--planner", "astar",
                         "--start", "1,1,0", "--goal", "3,3,0", "-q")
    assert (code, err) == (0, "")


def test_plan_refuses_unknown_on_a_point_cloud(tmp_path, capsys):
    cloud = write(tmp_path / "c.xyz", "0 0 0\n2 2 1\n")
    code, _, err = run(capsys, "plan", cloud, "--resolution", "1", "--unknown", "occupied",
                       "--planner", "astar", "--start", "0,1,0", "--goal", "1,0,0")
    assert code == 2 and err.count("\n") == 1 and "--unknown does not apply" in err


# ------------------------------------------------------------------ scenario lines, stop reasons
def test_a_stop_reason_other_than_iterations_is_said(capsys):
    code, out, _ = run(capsys, "plan", "lab", "--pair", "case1", "--planner", "paper",
                       "--patience", "1")
    assert code == 0 and "stopped by patience" in out.splitlines()[0]


@needs_movingai
def test_scen_line_runs_a_benchmark_line_and_prints_the_listed_optimum(capsys):
    code, out, err = run(capsys, "plan", MOVINGAI / "Complex.3dmap", "--scen",
                         MOVINGAI / "Complex.3dmap.3dscen", "--line", "0", "--planner", "astar")
    assert code == 0, err
    assert "k=0" in out and "listed optimum" in out and "gap +0.00%" in out
    # coordinates, not 8-digit cell numbers, on a big map
    assert "cells x,y,z:" in out


def test_scen_needs_line_and_refuses_other_rules(capsys, tmp_path):
    refused(*run(capsys, "plan", "lab", "--scen", tmp_path / "x.3dscen"))
