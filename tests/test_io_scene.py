"""TOML scenes: parsing boxes, cell numbers and pairs; errors with line numbers; writing."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from antpath import MapFormatError, VoxelGrid
from antpath.io import Scene, load_scene, save_map
from antpath.io.scene import parse_scene, read_scene, write_scene

EXAMPLE = """\
name = "hall"
description = "A hall."
occupied_cells = [120]    # top level: after a table header it would belong to the table

[grid]
size = [6, 5, 4]
cell_size = 0.5
origin = [1.0, 2.0, 0.0]

[[box]]
name = "bench"
from = [4, 3, 1]
to = [1, 3, 0]          # corners in any order, both included

[[box]]
from_m = [1.0, 2.0, 1.5]   # metres: the cells it overlaps
to_m = [1.6, 2.4, 2.0]

[[pair]]
name = "a"
start_cell = 1
goal_cell = 119

[[pair]]
start = [5, 0, 0]
goal = [0, 4, 3]
"""


def occupied(grid):
    return sorted(map(tuple, np.argwhere(grid.occupancy).tolist()))


def test_parse_the_example():
    s = parse_scene(EXAMPLE)
    g = s.grid
    assert isinstance(s, Scene)
    assert g.name == "hall" and s.description == "A hall."
    assert g.shape == (6, 5, 4) and g.cell_size == 0.5
    np.testing.assert_array_equal(g.origin, [1.0, 2.0, 0.0])
    bench = [(x, 3, z) for x in range(1, 5) for z in range(2)]
    # x 1.0..1.6 m -> cells 0..1, y 2.0..2.4 -> cell 0, z 1.5..2.0 -> cells 3
    metres = [(0, 0, 3), (1, 0, 3)]
    assert occupied(g) == sorted(bench + metres + [(5, 4, 3)])   # cell 120 is the last one
    assert s.pairs == {"a": ((0, 0, 0), (4, 4, 3)), "pair2": ((5, 0, 0), (0, 4, 3))}


def test_name_defaults_to_the_file_stem(tmp_path):
    f = tmp_path / "my_room.toml"
    f.write_text("[grid]\nsize = [2, 2, 2]\n")
    s = read_scene(f)
    assert s.grid.name == "my_room" and s.description == "" and s.pairs == {}
    assert s.grid.cell_size == 1.0 and s.grid.n_occupied == 0
    assert load_scene(str(f)).grid == s.grid


def test_box_in_metres_partly_outside_is_clipped():
    s = parse_scene("[grid]\nsize = [4, 4, 4]\n[[box]]\nfrom_m = [-5, -5, 3.5]\n"
                    "to_m = [1.5, 0.5, 9]\n")
    assert occupied(s.grid) == [(0, 0, 3), (1, 0, 3)]


@pytest.mark.parametrize("body, line, message", [
    ("[grid\nsize = [2, 2, 2]\n", 1, "invalid TOML"),
    ("name = 'x'\n", None, r"missing \[grid\] table"),
    ("[grid]\ncell_size = 1.0\n", None, r"missing \[grid\] table"),
    ("\n[grid]\nsize = [2, 2]\n", 3, "grid size must be a list of 3 numbers"),
    ("[grid]\nsize = [2, 0, 2]\n", 2, "grid size must be positive"),
    ("[grid]\nsize = [2, 2.5, 2]\n", 2, "must hold integers"),
    ("[grid]\nsize = [2, true, 2]\n", 2, "list of 3 numbers"),
    ("[grid]\nsize = [2, 2, 2]\ncell_size = -1\n", 2, "cell_size must be a positive"),
    ("[grid]\nsize = [2, 2, 2]\norigin = [0, 0]\n", 2, "origin must be a list of 3"),
    ("[grid]\nsize = [2, 2, 2]\n[[box]]\nfrom = [0, 0, 0]\nto = [2, 0, 0]\n", 3,
     r"box 1: cells \[0, 0, 0\]..\[2, 0, 0\] reach outside the 2x2x2 grid"),
    ("[grid]\nsize = [2, 2, 2]\n[[box]]\nfrom = [0, 0, 0]\n[[box]]\nname = 'b'\n", 3,
     r"box 1: to must be a list of 3 numbers, got None"),
    ("[grid]\nsize = [2, 2, 2]\n[[box]]\nfrom = [0, 0, 0]\nto = [1, 1, 1]\n[[box]]\n"
     "name = 'b'\n", 6, r"box 2 \('b'\): needs from/to"),
    ("[grid]\nsize = [2, 2, 2]\n[[box]]\nfrom_m = [5, 5, 5]\nto_m = [6, 6, 6]\n", 3,
     "lies entirely outside the grid"),
    ("box = 3\n[grid]\nsize = [2, 2, 2]\n", 1, "'box' must be an array of tables"),
    ("pair = 3\n[grid]\nsize = [2, 2, 2]\n", 1, "'pair' must be an array of tables"),
    ("occupied_cells = [1, 9]\n[grid]\nsize = [2, 2, 2]\n", 1,
     "occupied_cells: cell number 9 is out of range 1..8"),
    ("occupied_cells = [1.5]\n[grid]\nsize = [2, 2, 2]\n", 1, "integer cell numbers"),
    ("[grid]\nsize = [2, 2, 2]\n[[pair]]\nstart_cell = 1\n", 3, "pair 1: needs goal"),
    ("[grid]\nsize = [2, 2, 2]\n[[pair]]\nstart_cell = 0\ngoal_cell = 2\n", 3,
     "pair 1: cell number 0 is out of range"),
    ("[grid]\nsize = [2, 2, 2]\n[[pair]]\nstart = [0, 0, 2]\ngoal_cell = 2\n", 3,
     r"pair 1: start \(0, 0, 2\) is outside the grid"),
    ("[grid]\nsize = [2, 2, 2]\n[[pair]]\nstart_cell = '1'\ngoal_cell = 2\n", 3,
     "start_cell must be an integer"),
])
def test_errors_name_the_file_and_line(body, line, message):
    with pytest.raises(MapFormatError, match=message) as err:
        parse_scene(body, path="room.toml")
    e = err.value
    assert e.path == "room.toml"
    assert e.line == line
    text = str(e)
    assert text.startswith("room.toml" + (f", line {line}: " if line else ": "))
    assert "\n" not in text


@pytest.mark.parametrize("table, body", [
    ("box", "from = [0, 0, 0]\nto = [5, 0, 0]\n"),
    ("pair", "start_cell = 99\ngoal_cell = 1\n"),
])
def test_error_line_after_a_blank_line(table, body):
    text = f"[grid]\nsize = [2, 2, 2]\n\n[[{table}]]\n{body}"
    with pytest.raises(MapFormatError) as err:
        parse_scene(text)
    assert err.value.line == 4


def test_occupied_cells_inside_a_box_table_is_an_unknown_key_error():
    text = "[grid]\nsize = [2, 2, 2]\n[[box]]\nfrom = [1, 1, 1]\nto = [1, 1, 1]\n" \
           "occupied_cells = [1]\n"
    with pytest.raises(MapFormatError, match="box 1: unknown key 'occupied_cells'") as err:
        parse_scene(text)
    assert err.value.line == 3


def test_missing_or_unreadable_files(tmp_path):
    with pytest.raises(MapFormatError, match="no such file"):
        read_scene(tmp_path / "nope.toml")
    (tmp_path / "bin.toml").write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(MapFormatError, match="cannot read"):
        read_scene(tmp_path / "bin.toml")
    (tmp_path / "dir.toml").mkdir()
    with pytest.raises(MapFormatError, match="dir.toml"):
        read_scene(tmp_path / "dir.toml")


# ------------------------------------------------------------------ writing
grids = st.tuples(st.integers(1, 7), st.integers(1, 7), st.integers(1, 4)).flatmap(
    lambda s: arrays(bool, s))


@settings(max_examples=60, deadline=None)
@given(grids, st.sampled_from([1.0, 0.25, 0.1, 3.0]),
       st.tuples(*[st.floats(-100, 100, allow_nan=False)] * 3), st.data())
def test_write_then_read_gives_the_same_scene(tmp_path_factory, occ, cs, origin, data):
    g = VoxelGrid(occ, cell_size=cs, origin=origin, name="room_1")
    cells = st.tuples(*(st.integers(0, n - 1) for n in occ.shape))
    pairs = data.draw(st.dictionaries(st.text("abc_12", min_size=1, max_size=4),
                                      st.tuples(cells, cells), max_size=3))
    f = tmp_path_factory.mktemp("scene") / "out.toml"
    assert write_scene(g, f, description="A plain room.", pairs=pairs) == f
    s = read_scene(f)
    assert s.grid == g and s.grid.name == "room_1"
    assert s.description == "A plain room."
    assert s.pairs == pairs


def test_written_boxes_cover_exactly_the_occupied_cells(tmp_path):
    occ = np.zeros((5, 4, 2), bool)
    occ[1:4, 0:3, 0] = True        # one box
    occ[0, 3, 1] = occ[4, 3, 1] = True
    write_scene(VoxelGrid(occ), tmp_path / "b.toml")
    text = (tmp_path / "b.toml").read_text()
    assert text.count("[[box]]") == 3
    assert "from = [1, 0, 0]\nto = [3, 2, 0]" in text
    assert read_scene(tmp_path / "b.toml").grid.occupancy.tolist() == occ.tolist()


def test_save_map_toml_keeps_pairs_and_description(tmp_path):
    s = parse_scene(EXAMPLE)
    f = save_map(s.grid, tmp_path / "hall.toml", scene=s)
    back = load_scene(f)
    assert back.grid == s.grid and back.pairs == s.pairs
    assert back.description == s.description
    no_scene = save_map(s.grid, tmp_path / "bare.toml")
    assert load_scene(no_scene).pairs == {}


@pytest.mark.parametrize("description", ["two\nlines", "C:\\maps", 'the "lab"'])
def test_any_description_survives_a_round_trip(tmp_path, description):
    g = VoxelGrid(np.zeros((2, 2, 2)), name="r")
    write_scene(g, tmp_path / "d.toml", description=description)
    assert read_scene(tmp_path / "d.toml").description == description


@pytest.mark.parametrize("label", ["bob's lab", 'the "lab"', "a\\b"])
def test_any_name_survives_a_round_trip(tmp_path, label):
    g = VoxelGrid(np.zeros((2, 2, 2)), name=label)
    write_scene(g, tmp_path / "n.toml", pairs={label: ((0, 0, 0), (1, 1, 1))})
    s = read_scene(tmp_path / "n.toml")
    assert s.grid.name == label
    assert s.pairs == {label: ((0, 0, 0), (1, 1, 1))}


# any valid text: control characters, DEL, quotes, backslashes, newlines (no lone
# surrogates, which UTF-8 cannot encode at all)
names = st.text(st.characters(exclude_categories=("Cs",)), max_size=12)


@settings(max_examples=60, deadline=None)
@given(names, names, st.dictionaries(names, st.just(((0, 0, 0), (1, 1, 1))), max_size=3))
def test_any_text_survives_a_round_trip(tmp_path_factory, label, description, pairs):
    f = tmp_path_factory.mktemp("t") / "t.toml"
    write_scene(VoxelGrid(np.zeros((2, 2, 2)), name=label), f, description=description,
                pairs=pairs)
    s = read_scene(f)
    assert s.grid.name == (label or "t")          # an empty name falls back to the stem
    assert s.description == description
    assert s.pairs == pairs


def test_a_del_character_survives_a_round_trip(tmp_path):
    write_scene(VoxelGrid(np.zeros((2, 2, 2)), name="a\x7fb"), tmp_path / "d.toml")
    assert read_scene(tmp_path / "d.toml").grid.name == "a\x7fb"


def test_the_lab_scene_survives_a_toml_round_trip(tmp_path):
    lab = load_scene("lab")
    save_map(lab.grid, tmp_path / "lab.toml", scene=lab)
    back = load_scene(tmp_path / "lab.toml")
    assert back.grid == lab.grid and back.pairs == lab.pairs
    assert back.description == lab.description
