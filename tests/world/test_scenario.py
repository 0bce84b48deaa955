"""Scenario files (SPEC 1.6): the good ones load, each error class names its line and column.

The map of these scenarios is fig2: A at (5, 1), B at (5, 48), C at (25, 25); its row 0
has a wall at column 20.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from attentional.errors import InputError
from attentional.world.scenario import load_scenario, parse_scenario
from tests.conftest import OPEN_5X5


def error_of(text: str, source: str = "s.toml") -> InputError:
    with pytest.raises(InputError) as caught:
        parse_scenario(text, source)
    return caught.value


GOOD = """\
layout = "fig2"

[[moving]]
kind = "patrol"
start = [3, 3]
end = [3, 6]
phase = 2

[[moving]]
kind = "loop"
id = 10
top_left = [12, 30]
bottom_right = [14, 33]
clockwise = false
erratic = true

[[moving]]
kind = "cells"
cells = [[3, 10], [3, 11], [3, 11], [4, 11]]
"""


def test_a_good_scenario_loads() -> None:
    scenario = parse_scenario(GOOD, "good.toml")
    assert scenario.layout.name == "fig2"
    assert scenario.generate_count is None
    objects = scenario.moving_objects
    assert objects is not None
    patrol, loop, cells = objects
    assert patrol.id == 0  # the default id is the entry's index
    assert patrol.path == ((3, 3), (3, 4), (3, 5), (3, 6), (3, 5), (3, 4))
    assert patrol.start == 2
    assert not patrol.erratic
    assert loop.id == 10
    assert loop.erratic
    # Counter-clockwise from the top-left: down the left side first.
    assert loop.path[:4] == ((12, 30), (13, 30), (14, 30), (14, 31))
    assert len(loop.path) == 10  # perimeter of a 3x4 rectangle
    assert cells.id == 2
    assert cells.path == ((3, 10), (3, 11), (3, 11), (4, 11))


def test_phase_wraps_around_the_cycle() -> None:
    text = 'layout = "fig2"\n[[moving]]\nkind = "patrol"\nstart = [3, 3]\nend = [3, 4]\nphase = 5\n'
    objects = parse_scenario(text).moving_objects
    assert objects is not None
    assert objects[0].start == 1  # the cycle has 2 cells


def test_generate_section() -> None:
    scenario = parse_scenario('layout = "fig2"\n\n[generate]\ncount = 7\n')
    assert scenario.moving_objects is None
    assert scenario.generate_count == 7
    scenario = parse_scenario('layout = "fig2"\n\n[generate]\n')
    assert (scenario.moving_objects, scenario.generate_count) == (None, None)
    scenario = parse_scenario('layout = "fig2"\n')
    assert (scenario.moving_objects, scenario.generate_count) == (None, None)


def test_layout_path_is_relative_to_the_scenario(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    folder = tmp_path / "scenarios"
    folder.mkdir()
    (folder / "tiny.txt").write_text(OPEN_5X5)
    (folder / "tiny.toml").write_text('layout = "tiny.txt"\n')
    monkeypatch.chdir(tmp_path)
    scenario = load_scenario(folder / "tiny.toml")
    assert scenario.layout.shape == (5, 5)
    assert scenario.source == str(folder / "tiny.toml")


def test_layout_path_is_not_looked_up_in_the_working_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    (tmp_path / "tiny.txt").write_text(OPEN_5X5)
    folder = tmp_path / "scenarios"
    folder.mkdir()
    (folder / "s.toml").write_text('layout = "tiny.txt"\n')
    monkeypatch.chdir(tmp_path)
    with pytest.raises(InputError) as caught:
        load_scenario(folder / "s.toml")
    message = str(caught.value)
    assert message.startswith(f"{folder / 's.toml'}:1:10: layout 'tiny.txt': ")
    assert f"{folder / 'tiny.txt'}: no such layout file" in message


def test_layout_path_without_suffix(tmp_path: Path) -> None:
    (tmp_path / "tinymap").write_text(OPEN_5X5)
    (tmp_path / "s.toml").write_text('layout = "tinymap"\n')
    assert load_scenario(tmp_path / "s.toml").layout.name == "tinymap"


def test_the_old_map_key_is_refused_with_a_hint() -> None:
    error = error_of('\nmap = "fig2"\n')
    assert str(error) == "s.toml:2:7: 'map' is now 'layout'"


def test_invalid_toml() -> None:
    error = error_of('layout = "fig2"\n[[moving]\nkind = "patrol"\n')
    assert str(error).startswith("s.toml:2:9: invalid TOML: ")
    assert "at line" not in str(error)  # the position is not repeated


def test_invalid_toml_value() -> None:
    error = error_of('layout = "fig2"\n\n[[moving]]\nkind = patrol\n')
    assert str(error).startswith("s.toml:4:8: invalid TOML: ")


def test_unknown_top_level_key() -> None:
    error = error_of('layout = "fig2"\nspeed = 3\n')
    assert str(error) == "s.toml:2:9: speed: unknown field"


def test_unknown_key_in_a_moving_object() -> None:
    text = (
        'layout = "fig2"\n\n[[moving]]\nkind = "patrol"\nstart = [1, 1]\nend = [1, 5]\n'
        "speed = 2\n"
    )
    error = error_of(text)
    assert str(error) == "s.toml:7:9: moving.0.speed: unknown field"


def test_unknown_key_in_the_second_moving_object() -> None:
    text = (
        'layout = "fig2"\n\n[[moving]]\nkind = "patrol"\nstart = [1, 1]\nend = [1, 5]\n'
        '\n[[moving]]\nkind = "loop"\ntop_left = [1, 1]\nbottom_right = [3, 3]\nclock = 1\n'
    )
    error = error_of(text)
    assert str(error) == (
        "s.toml:12:9: moving.1.clock: unknown field (did you mean moving.1.clockwise?)"
    )


def test_bad_kind() -> None:
    error = error_of('layout = "fig2"\n\n[[moving]]\nkind = "zigzag"\nstart = [1, 1]\n')
    assert str(error).startswith("s.toml:4:8: moving.0: Input tag 'zigzag'")


def test_missing_kind_points_at_the_entry() -> None:
    error = error_of('layout = "fig2"\n\n[[moving]]\nstart = [1, 1]\n')
    assert str(error).startswith("s.toml:3:1: moving.0: Unable to extract tag")


def test_missing_field() -> None:
    error = error_of('layout = "fig2"\n\n[[moving]]\nkind = "patrol"\nstart = [1, 1]\n')
    assert str(error) == "s.toml:3:1: moving.0.end: Field required"


def test_a_cell_needs_two_coordinates() -> None:
    error = error_of('layout = "fig2"\n\n[[moving]]\nkind = "cells"\ncells = [[3, 3], [3]]\n')
    assert str(error).startswith("s.toml:5:18: moving.0.cells.1: List should have at least 2")


def test_missing_layout() -> None:
    error = error_of('[generate]\ncount = 3\n')
    assert str(error) == "s.toml: layout: Field required"


def test_path_through_a_wall() -> None:
    text = 'layout = "fig2"\n\n[[moving]]\nkind = "patrol"\nstart = [0, 18]\nend = [0, 22]\n'
    error = error_of(text)
    assert str(error) == "s.toml:5:9: moving object 0: path cell [0, 20] goes through a wall (SObj)"


def test_path_entering_a_terminal() -> None:
    text = 'layout = "fig2"\n\n[[moving]]\nkind = "patrol"\nstart = [5, 0]\nend = [5, 4]\n'
    error = error_of(text)
    assert str(error) == "s.toml:5:9: moving object 0: path cell [5, 1] enters terminal A"


def test_cells_path_entering_a_terminal_points_at_the_cell() -> None:
    text = 'layout = "fig2"\n\n[[moving]]\nkind = "cells"\ncells = [[24, 25], [25, 25]]\n'
    error = error_of(text)
    assert str(error) == "s.toml:5:20: moving object 0: path cell [25, 25] enters terminal C"


@pytest.mark.parametrize(
    ("ends", "line", "col", "cell"),
    [
        ("start = [29, 45]\nend = [29, 55]", 6, 7, "[29, 55]"),
        ("start = [-1, 3]\nend = [2, 3]", 5, 9, "[-1, 3]"),
        ("start = [3, 3]\nend = [3, 100000000000]", 6, 7, "[3, 100000000000]"),
    ],
)
def test_path_off_the_grid(ends: str, line: int, col: int, cell: str) -> None:
    error = error_of(f'layout = "fig2"\n\n[[moving]]\nkind = "patrol"\n{ends}\n')
    assert str(error) == (
        f"s.toml:{line}:{col}: moving object 0: path cell {cell} is off the 50x30 grid"
    )


def test_loop_off_the_grid() -> None:
    text = (
        'layout = "fig2"\n\n[[moving]]\nkind = "loop"\n'
        "top_left = [26, 45]\nbottom_right = [32, 49]\n"
    )
    error = error_of(text)
    assert str(error) == "s.toml:6:16: moving object 0: path cell [32, 49] is off the 50x30 grid"


def test_cells_off_the_grid() -> None:
    text = 'layout = "fig2"\n\n[[moving]]\nkind = "cells"\ncells = [[29, 0], [30, 0]]\n'
    error = error_of(text)
    assert str(error) == "s.toml:5:19: moving object 0: path cell [30, 0] is off the 50x30 grid"


def test_non_adjacent_path_cells() -> None:
    text = 'layout = "fig2"\n\n[[moving]]\nkind = "cells"\ncells = [[3, 3], [3, 4], [3, 6]]\n'
    error = error_of(text)
    assert str(error) == (
        "s.toml:5:26: moving object 0: path cells [3, 4] and [3, 6] are not adjacent"
    )


def test_cells_path_must_close_its_cycle() -> None:
    # The last cell must be adjacent to the first: [3, 5] -> [3, 3] is not.
    text = 'layout = "fig2"\n\n[[moving]]\nkind = "cells"\ncells = [[3, 3], [3, 4], [3, 5]]\n'
    error = error_of(text)
    assert str(error) == (
        "s.toml:5:10: moving object 0: path cells [3, 5] and [3, 3] are not adjacent"
    )


def test_non_straight_patrol() -> None:
    text = 'layout = "fig2"\n\n[[moving]]\nkind = "patrol"\nstart = [3, 3]\nend = [4, 6]\n'
    error = error_of(text)
    assert str(error) == (
        "s.toml:4:8: moving object 0: a patrol must be horizontal, vertical or diagonal"
    )


def test_patrol_of_one_cell() -> None:
    text = 'layout = "fig2"\n\n[[moving]]\nkind = "patrol"\nstart = [3, 3]\nend = [3, 3]\n'
    error = error_of(text)
    assert str(error) == "s.toml:4:8: moving object 0: a patrol needs two different end cells"


@pytest.mark.parametrize(
    ("top_left", "bottom_right"), [("[5, 5]", "[3, 8]"), ("[5, 5]", "[8, 5]"), ("[5, 5]", "[5, 9]")]
)
def test_bad_loop_rectangle(top_left: str, bottom_right: str) -> None:
    text = (
        f'layout = "fig2"\n\n[[moving]]\nkind = "loop"\ntop_left = {top_left}\n'
        f"bottom_right = {bottom_right}\n"
    )
    error = error_of(text)
    assert str(error) == (
        "s.toml:4:8: moving object 0: a loop needs top_left above and left of bottom_right"
    )


def test_both_moving_and_generate() -> None:
    text = (
        'layout = "fig2"\n\n[[moving]]\nkind = "patrol"\nstart = [3, 3]\nend = [3, 6]\n'
        "\n[generate]\ncount = 3\n"
    )
    error = error_of(text)
    assert str(error) == "s.toml:8:1: give [[moving]] objects or [generate], not both"


def test_bad_map_reference() -> None:
    error = error_of('layout = "nosuch"\n')
    assert str(error).startswith("s.toml:1:10: layout 'nosuch': ")
    assert "no such layout file (shipped layouts: fig2)" in str(error)


def test_layout_reference_to_a_bad_layout(tmp_path: Path) -> None:
    (tmp_path / "bad.txt").write_text("A....\n.....\n.....\n.....\nB....\n")
    (tmp_path / "s.toml").write_text('\nlayout = "bad.txt"\n')
    with pytest.raises(InputError) as caught:
        load_scenario(tmp_path / "s.toml")
    assert str(caught.value) == (
        f"{tmp_path / 's.toml'}:2:10: layout 'bad.txt': {tmp_path / 'bad.txt'}: missing terminal C"
    )


def test_duplicate_ids() -> None:
    text = (
        'layout = "fig2"\n\n[[moving]]\nid = 4\nkind = "patrol"\nstart = [3, 3]\nend = [3, 6]\n'
        '\n[[moving]]\nkind = "patrol"\nid = 4\nstart = [2, 3]\nend = [2, 6]\n'
    )
    error = error_of(text)
    assert str(error) == "s.toml:11:6: moving object 1: duplicate id 4"


def test_explicit_id_clashing_with_a_default_id() -> None:
    text = (
        'layout = "fig2"\n\n[[moving]]\nid = 1\nkind = "patrol"\nstart = [3, 3]\nend = [3, 6]\n'
        '\n[[moving]]\nkind = "patrol"\nstart = [2, 3]\nend = [2, 6]\n'
    )
    error = error_of(text)
    assert str(error) == "s.toml:9:1: moving object 1: duplicate id 1"


def test_missing_scenario_file(tmp_path: Path) -> None:
    with pytest.raises(InputError) as caught:
        load_scenario(tmp_path / "none.toml")
    assert str(caught.value) == f"{tmp_path / 'none.toml'}: no such scenario file"


def test_deeply_nested_toml_is_an_input_error() -> None:
    error = error_of('layout = "fig2"\nx = ' + "[" * 5000 + "]" * 5000 + "\n")
    assert str(error) == "s.toml: invalid TOML: arrays or tables nested too deeply"


def test_ids_must_fit_the_observation() -> None:
    text = (
        'layout = "fig2"\n\n[[moving]]\nkind = "patrol"\nstart = [3, 3]\nend = [3, 6]\n'
        "id = 2147483648\n"
    )
    error = error_of(text)
    assert str(error) == (
        "s.toml:7:6: moving.0.id: Input should be less than or equal to 2147483647"
    )


# --- Route changes (SPEC 1.4 v2) ---------------------------------------------------------

PATROL = 'layout = "fig2"\n\n[[moving]]\nkind = "patrol"\nstart = [3, 3]\nend = [3, 6]\n'
"""Lines 3-6: a patrol (3, 3) (3, 4) (3, 5) (3, 6) (3, 5) (3, 4); at (3, 6) after 3 steps."""

LOOP = (
    'layout = "fig2"\n\n[[moving]]\nkind = "loop"\ntop_left = [12, 30]\nbottom_right = [14, 33]\n'
)
"""Lines 3-6: a clockwise loop (12, 30) (12, 31) ... (13, 30); at (12, 31) after 1 step."""


def test_route_changes_load() -> None:
    text = (
        PATROL + "\n[[moving.changes]]\nat = 3\nstart = [3, 3]\nend = [3, 9]\n"
        "\n[[moving.changes]]\nat = 10\nstart = [3, 2]\nend = [3, 8]\n"
        + LOOP.removeprefix('layout = "fig2"\n')
        + "\n[[moving.changes]]\nat = 1\ntop_left = [12, 31]\nbottom_right = [14, 33]\n"
    )
    objects = parse_scenario(text).moving_objects
    assert objects is not None
    patrol, loop = objects
    first, second = patrol.changes
    assert (first.at, first.path[first.entry]) == (3, (3, 6))
    # Heading east from (3, 5): it goes on to (3, 7) instead of turning.
    assert first.path[(first.entry + 1) % len(first.path)] == (3, 7)
    # 7 steps on from (3, 6): (3, 7) (3, 8) (3, 9) (3, 8) (3, 7) (3, 6) (3, 5), heading west.
    assert (second.at, second.path[second.entry]) == (10, (3, 5))
    assert second.path[(second.entry + 1) % len(second.path)] == (3, 4)
    (change,) = loop.changes
    assert change.path[change.entry] == (12, 31)
    assert change.path[:3] == ((12, 31), (12, 32), (12, 33))


CHANGE = "\n[[moving.changes]]\nat = 3\nstart = [3, 3]\nend = [3, 9]\n"
"""Lines 8-11 after PATROL (``at`` on line 9, ``start`` on 10, ``end`` on 11)."""


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        (
            PATROL + CHANGE.replace("at = 3", "at = -1"),
            "s.toml:9:6: moving.0.changes.0.at: Input should be greater than or equal to 0",
        ),
        (
            PATROL + "erratic = true\n" + CHANGE,
            "s.toml:10:6: moving object 0, change 0: route changes are for non-erratic objects"
            " only (where an erratic object is at a given step is not known in advance)",
        ),
        (
            PATROL + CHANGE.replace("end = [3, 9]", "end = [4, 9]"),
            "s.toml:11:7: moving object 0, change 0: [4, 9] is off the patrol's line"
            " through [3, 3] and [3, 6]",
        ),
        (
            PATROL + CHANGE.replace("end = [3, 9]", "end = [3, 60]"),
            "s.toml:11:7: moving object 0, change 0: path cell [3, 60] is off the 50x30 grid",
        ),
        (
            PATROL + CHANGE.replace("at = 3", "at = 2").replace("start = [3, 3]", "start = [3, 6]"),
            "s.toml:9:6: moving object 0, change 0: at step 2 the object is at [3, 5],"
            " which is not on the new route",
        ),
        (
            PATROL + CHANGE + CHANGE,
            "s.toml:14:6: moving object 0, change 1: at = 3: changes go in increasing order"
            " of step (the last is at 3)",
        ),
        (
            LOOP + "\n[[moving.changes]]\nat = 1\ntop_left = [13, 31]\nbottom_right = [14, 33]\n",
            "s.toml:10:12: moving object 0, change 0: [13, 31] is off the loop's rectangle"
            " [12, 30]-[14, 33]",
        ),
        (
            LOOP + "\n[[moving.changes]]\nat = 1\ntop_left = [12, 33]\nbottom_right = [14, 33]\n",
            "s.toml:10:12: moving object 0, change 0: a loop needs top_left above and left"
            " of bottom_right",
        ),
        (
            'layout = "fig2"\n\n[[moving]]\nkind = "cells"\ncells = [[3, 3], [3, 4]]\n'
            "\n[[moving.changes]]\nat = 3\nstart = [3, 3]\nend = [3, 9]\n",
            "s.toml:7:1: moving.0.changes: route changes are for patrols and loops",
        ),
    ],
)
def test_bad_route_changes_name_their_line_and_column(text: str, expected: str) -> None:
    assert str(error_of(text)) == expected


def test_a_route_change_through_a_wall() -> None:
    # fig2's column 20 is a wall in rows 0-3: the patrol (1, 15)-(1, 18) may not grow past it.
    text = (
        'layout = "fig2"\n\n[[moving]]\nkind = "patrol"\nstart = [1, 15]\nend = [1, 18]\n'
        "\n[[moving.changes]]\nat = 3\nstart = [1, 15]\nend = [1, 22]\n"
    )
    assert str(error_of(text)) == (
        "s.toml:10:9: moving object 0, change 0: path cell [1, 20] goes through a wall (SObj)"
    )


def test_a_route_change_into_a_terminal() -> None:
    # A is at (5, 1): the patrol (5, 3)-(5, 6) may not grow to (5, 0).
    text = (
        'layout = "fig2"\n\n[[moving]]\nkind = "patrol"\nstart = [5, 3]\nend = [5, 6]\n'
        "\n[[moving.changes]]\nat = 3\nstart = [5, 0]\nend = [5, 6]\n"
    )
    assert str(error_of(text)) == (
        "s.toml:10:9: moving object 0, change 0: path cell [5, 1] enters terminal A"
    )


def test_generated_objects_with_route_changes() -> None:
    scenario = parse_scenario('layout = "fig2"\n\n[generate]\ncount = 4\nroute_changes = 2\n')
    assert (scenario.generate_count, scenario.route_changes) == (4, 2)
    error = error_of('layout = "fig2"\n\n[generate]\nroute_changes = 101\n')
    assert str(error) == (
        "s.toml:4:17: generate.route_changes: Input should be less than or equal to 100"
    )
