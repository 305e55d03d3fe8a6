"""The contract's messages and options for every command: one line and one prefix on exit 2,
options refused without the option they modify, no abbreviation guessed, the version, the
one table of commands and the module entry point."""

from __future__ import annotations

import subprocess
import sys

import pytest

from antpath import __version__, cli
from helpers import refused, run

COMMANDS = {"plan": ["plan", "lab", "--pair", "case1", "--planner", "astar"],
            "tour": ["tour", "lab", "--waypoint", "7,1,0", "--waypoint", "2,6,1"]}


# ------------------------------------------------------------------ options
@pytest.mark.parametrize("extra, match", [
    (["--home", "47,8,400"], "--home needs --export"),
    (["--heading", "30"], "--heading needs --export"),
    (["--firmware", "ardupilot"], "--firmware needs --export"),
    (["--plot-formats", "png"], "--plot-formats needs --plot"),
    (["--clearance-measure", "cell"], "--clearance-measure needs --uav-radius"),
])
@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_plan_and_tour_refuse_a_modifier_without_its_base_alike(capsys, command, extra, match):
    code, out, err = run(capsys, *COMMANDS[command], *extra)
    refused(code, out, err, match)
    assert out == ""




def test_abbreviations_are_not_guessed(capsys):
    refused(*run(capsys, "plan", "lab", "--pair", "case1", "--plann", "astar"))


def test_version(capsys):
    code, out, _ = run(capsys, "--version")
    assert code == 0 and out.strip() == f"antpath {__version__}"


# ------------------------------------------------------------------ messages
def test_exactly_one_line_on_exit_2_even_after_a_warning(capsys):
    # --uav-radius 0.1 warns (blocks no cell); the start outside the grid then refuses
    code, out, err = run(capsys, "plan", "lab", "--start", "99,0,0", "--goal", "2,6,1",
                         "--planner", "astar", "--uav-radius", "0.1")
    refused(code, out, err)
    assert "warning" not in err


def test_every_error_has_one_prefix(capsys):
    for argv in (["plan"], ["plan", "lab", "--bogus"], ["nosuch"],
                 ["plan", "lab", "--pair", "case1", "--seed", "x"]):
        code, out, err = run(capsys, *argv)
        refused(code, out, err)
        assert "error::" not in err


# ------------------------------------------------------------------ the commands
def test_every_command_is_in_the_one_table(capsys):
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    assert sorted(sub.choices) == sorted(cli.COMMANDS)
    assert run(capsys, "scenes")[0] == 0


def test_module_entry_point_runs():
    p = subprocess.run([sys.executable, "-m", "antpath.cli", "scenes"], capture_output=True,
                       text=True, timeout=120)
    assert p.returncode == 0 and "lab: 10x10x5" in p.stdout
