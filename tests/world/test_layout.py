"""The ASCII map format and its checks (SPEC 1.6): one error class per test, with its position."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from attentional.errors import InputError
from attentional.world.layout import load_layout, parse_layout, shipped_layouts
from attentional.world.objects import CellKind
from tests.conftest import OPEN_5X5, WALLED_7X7


def error_of(text: str, source: str = "m.txt") -> InputError:
    with pytest.raises(InputError) as caught:
        parse_layout(text, source)
    return caught.value


def test_a_good_map_parses() -> None:
    layout = parse_layout(WALLED_7X7, "walled.txt")
    assert layout.name == "walled"
    assert layout.shape == (7, 7)
    assert layout.terminal_a == (1, 1)
    assert layout.terminal_b == (5, 1)
    assert layout.terminal_c == (5, 5)
    assert layout.plus_cells == ((3, 3),)
    assert layout.minus_cells == ((4, 3),)
    assert layout.kind_at((1, 2)) == CellKind.SOBJ
    assert layout.is_blocked((1, 2))
    assert layout.is_blocked((-1, 0))
    assert layout.is_blocked((0, 7))
    assert not layout.is_blocked((0, 6))
    assert layout.to_text() == WALLED_7X7


def test_layouts_compare_and_hash_by_name_and_grid() -> None:
    one, again = parse_layout(OPEN_5X5, "a.txt"), parse_layout(OPEN_5X5, "b/a.txt")
    assert one == again
    assert hash(one) == hash(again)
    assert {one: 1}[again] == 1
    assert one != parse_layout(OPEN_5X5, "other.txt")
    assert one != parse_layout(OPEN_5X5.replace("A....", "A..#."), "a.txt")


def test_comments_trailing_blank_lines_and_crlf_are_accepted() -> None:
    text = "; a comment\r\nA....\r\n; another\r\n.....\r\n.....\r\n.....\r\nB...C\r\n\r\n\n"
    layout = parse_layout(text)
    assert layout.to_text() == OPEN_5X5


def test_the_content_hash_ignores_the_name() -> None:
    assert parse_layout(OPEN_5X5, name="x").content_hash() == parse_layout(OPEN_5X5).content_hash()
    assert parse_layout(OPEN_5X5).content_hash() != parse_layout(WALLED_7X7).content_hash()


@pytest.mark.parametrize("size", [(5, 5), (200, 200), (5, 200), (200, 5)])
def test_sizes_from_5_to_200_work(size: tuple[int, int]) -> None:
    rows, cols = size
    grid = np.full(size, ".")
    grid[0, 0], grid[rows - 1, 0], grid[rows - 1, cols - 1] = "A", "B", "C"
    layout = parse_layout("\n".join("".join(row) for row in grid))
    assert layout.shape == size
    # The env works on it too: generated moving objects, a few steps.
    from attentional.world.env import GridWorldEnv

    env = GridWorldEnv(layout=layout)
    observation, _ = env.reset(seed=0)
    for _ in range(5):
        observation, *_ = env.step([0, 0])
    assert env.observation_space.contains(observation)


def test_unknown_symbol() -> None:
    error = error_of("A....\n..x..\n.....\n.....\nB...C\n")
    assert str(error).startswith("m.txt:2:3: unknown symbol 'x'")
    assert (error.line, error.col) == (2, 3)


def test_unknown_symbol_line_counts_comment_lines() -> None:
    error = error_of("; header\nA....\n.....\n....?\n.....\nB...C\n")
    assert str(error).startswith("m.txt:4:5: unknown symbol '?'")


def test_tab_is_an_unknown_symbol() -> None:
    error = error_of("A....\n.....\n\t....\n.....\nB...C\n")
    assert str(error).startswith("m.txt:3:1: unknown symbol '\\t'")


def test_ragged_row_shorter() -> None:
    error = error_of("A....\n.....\n...\n.....\nB...C\n")
    assert str(error) == "m.txt:3:4: ragged rows: this row has 3 cells, the first has 5"


def test_ragged_row_longer() -> None:
    error = error_of("A....\n.....\n.....\n.......\nB...C\n")
    assert str(error) == "m.txt:4:6: ragged rows: this row has 7 cells, the first has 5"


def test_blank_line_inside_the_map_is_a_ragged_row() -> None:
    error = error_of("A....\n.....\n\n.....\n.....\nB...C\n")
    assert str(error) == "m.txt:3:1: ragged rows: this row has 0 cells, the first has 5"


@pytest.mark.parametrize("missing", ["A", "B", "C"])
def test_missing_terminal_has_no_position(missing: str) -> None:
    error = error_of(OPEN_5X5.replace(missing, "."))
    assert str(error) == f"m.txt: missing terminal {missing}"
    assert error.line is None and error.col is None


def test_duplicate_terminal() -> None:
    error = error_of("A....\n.....\n.....\n.A...\nB...C\n")
    assert str(error) == "m.txt:4:2: duplicate terminal A (the first is at line 1, column 1)"


def test_duplicate_terminal_after_a_comment() -> None:
    error = error_of("; two Cs\nA....\n....C\n.....\n.....\nB...C\n")
    assert str(error) == "m.txt:6:5: duplicate terminal C (the first is at line 3, column 5)"


def test_unreachable_terminal() -> None:
    # B (4, 0) is walled in by (3, 0), (3, 1) and (4, 1).
    error = error_of("A....\n.....\n.....\n##...\nB#..C\n")
    assert str(error) == (
        "m.txt:5:1: terminal B cannot reach A or C past the static objects (4-connected moves)"
    )
    assert (error.line, error.col) == (5, 1)


def test_terminal_reachable_only_through_obj_minus() -> None:
    # The only way to B (4, 0) is through the Obj- at (3, 0).
    error = error_of("A....\n.....\n.....\n-#...\nB#..C\n")
    assert str(error) == (
        "m.txt:5:1: terminal B cannot reach A or C without entering Obj- (4-connected moves)"
    )


def test_unreachable_c() -> None:
    error = error_of("A....\n.....\n.....\n...##\nB..#C\n")
    assert str(error).startswith("m.txt:5:5: terminal C cannot reach A or B past the static")


def test_a_diagonal_only_gap_does_not_count() -> None:
    # B (4, 0) -> (3, 0) -> (2, 1) needs a diagonal move: the check uses 4-connected moves
    # so that a map serves both connectivities (documented in check_layout).
    error = error_of("A....\n.....\n#....\n.#...\nB#..C\n")
    assert "terminal B cannot reach A or C" in str(error)
    assert "4-connected" in str(error)


def test_obj_minus_beside_the_route_is_fine() -> None:
    layout = parse_layout("A....\n.....\n.....\n-....\nB.-.C\n")
    assert layout.minus_cells == ((3, 0), (4, 2))


@pytest.mark.parametrize(("rows", "cols"), [(4, 5), (5, 4), (1, 3)])
def test_map_too_small(rows: int, cols: int) -> None:
    grid = np.full((rows, cols), ".")
    grid[0, 0], grid[0, cols - 1], grid[rows - 1, cols - 1] = "A", "B", "C"
    error = error_of("\n".join("".join(row) for row in grid))
    assert str(error) == (
        f"m.txt: the layout is {cols}x{rows} (columns x rows); each side must be 5 to 200"
    )


def test_a_row_too_long_is_refused_where_it_is() -> None:
    # The check comes as the row is read: nothing after line 2 is looked at.
    error = error_of("A....\n" + "." * 201 + "\n" + "x" * 10**6 + "\n")
    assert str(error) == (
        "m.txt:2:201: this row has more than 200 cells (a layout is at most 200x200 cells)"
    )


def test_a_row_after_the_200th_is_refused_where_it_is() -> None:
    error = error_of("; a comment\n" + "A....\n" + ".....\n" * 199 + "B...C\n")
    assert str(error) == "m.txt:202:1: more than 200 rows (a layout is at most 200x200 cells)"


def test_a_200_by_200_layout_is_fine() -> None:
    rows = ["." * 200 for _ in range(200)]
    rows[0], rows[-1] = "A" + "." * 199, "B" + "." * 198 + "C"
    assert parse_layout("\n".join(rows) + "\n").shape == (200, 200)


def test_a_walled_in_a_is_named() -> None:
    # A (1, 1) is ringed by Obj- (4-connected): A, not B, is the terminal cut off.
    error = error_of(".-...\n-A-..\n.-...\n.....\nB...C\n")
    assert str(error) == (
        "m.txt:2:2: terminal A cannot reach B or C without entering Obj- (4-connected moves)"
    )


def test_three_terminals_apart_name_them_all() -> None:
    error = error_of("A#B#C\n.#.#.\n.#.#.\n.#.#.\n.#.#.\n")
    assert str(error) == (
        "m.txt:1:1: terminals A, B and C cannot reach one another past the static objects"
        " (4-connected moves)"
    )


@pytest.mark.parametrize("text", ["", "\n\n", "; only a comment\n", "   \n"])
def test_empty_layout(text: str) -> None:
    error = error_of(text)
    assert str(error) == "m.txt: the layout is empty"


def test_load_layout_by_path_names_the_file(tmp_path: Path) -> None:
    path = tmp_path / "bad.txt"
    path.write_text("A....\n.....\n..x..\n.....\nB...C\n")
    with pytest.raises(InputError) as caught:
        load_layout(path)
    assert str(caught.value).startswith(f"{path}:3:3: unknown symbol 'x'")
    good = tmp_path / "good.txt"
    good.write_text(OPEN_5X5)
    assert load_layout(good).name == "good"
    assert load_layout(str(good)).shape == (5, 5)


def test_load_layout_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "nope.txt"
    with pytest.raises(InputError) as caught:
        load_layout(path)
    assert str(caught.value) == f"{path}: no such layout file (shipped layouts: fig2)"


def test_load_layout_not_utf8(tmp_path: Path) -> None:
    path = tmp_path / "binary.txt"
    path.write_bytes(b"A\xff\xfe..\n")
    with pytest.raises(InputError, match="cannot read the layout"):
        load_layout(path)


def test_fig2_is_shipped() -> None:
    assert "fig2" in shipped_layouts()
    assert load_layout("fig2").name == "fig2"


def test_leading_blank_lines_are_skipped_and_a_tab_is_an_unknown_symbol():
    from attentional.world.layout import parse_layout

    layout = parse_layout("\n\nA...B\n.....\n.....\n.....\n....C\n", "lead.txt")
    assert layout.shape == (5, 5)
    with pytest.raises(InputError) as caught:
        parse_layout("A...B\n.....\n..\t..\n.....\n....C\n", "tab.txt")
    assert str(caught.value).startswith("tab.txt:3:3: unknown symbol '\\t'")


def test_sight_masks_see_the_wall_the_border_and_the_obj_minus_within_the_window() -> None:
    layout = parse_layout(WALLED_7X7, "walled.txt")  # wall (1, 2), Obj- (4, 3)
    sobj_seen, minus_seen = layout.sight_masks(1)
    # Radius 1: the wall is seen from its 8 neighbours, the border from rows/cols 0 and 6.
    expected_sobj = np.zeros((7, 7), dtype=bool)
    expected_sobj[0, :] = expected_sobj[6, :] = expected_sobj[:, 0] = expected_sobj[:, 6] = True
    expected_sobj[0:3, 1:4] = True
    assert np.array_equal(sobj_seen, expected_sobj)
    expected_minus = np.zeros((7, 7), dtype=bool)
    expected_minus[3:6, 2:5] = True
    assert np.array_equal(minus_seen, expected_minus)
    assert not layout.sight_masks(2)[1][1, 3] and layout.sight_masks(2)[1][2, 1]  # 3, 2 away
    # Worked out once per radius and kept on the layout, read-only.
    assert layout.sight_masks(1)[0] is sobj_seen
    assert not sobj_seen.flags.writeable
