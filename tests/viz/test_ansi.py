"""The terminal view: numbered rows and columns, a legend, colour only on a terminal."""

from __future__ import annotations

import io

import pytest

from attentional.viz.ansi import LEGEND, column_header, goal_table, is_colour_wanted, render_ansi
from attentional.world.config import NeedConfig
from tests.conftest import STATIONS_5X5, WALLED_7X7, mobj


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_column_numbers_stand_above_their_columns():
    assert column_header(7, 2) == ["  0123456"]
    tens, units = column_header(23, 3)
    assert units == "   01234567890123456789012"
    assert tens == "   0         1         2"
    assert tens.index("2") == units.index("0", 3 + 20)  # "2" above column 20
    hundreds = column_header(112, 0)[0]
    assert hundreds[100:102] == "10" and hundreds[110:112] == "11"


def test_grid_is_numbered_and_the_robot_is_where_it_stands(make_world):
    world = make_world(WALLED_7X7, [mobj(1, (3, 5), (3, 6))], agent=(4, 1))
    lines = render_ansi(world, colour=False).splitlines()
    assert lines[0] == "  0123456"
    assert lines[1 + 4] == "4 ·@·-···"  # header line, then row 4
    assert lines[1 + 3][2 + 5] == "o"  # the moving object at (3, 5)
    assert lines[1 + 1] == "1 ·A#····"
    assert lines[-2].startswith("step     0  energy 1000")
    assert lines[-1] == LEGEND


def test_carrying_shows_without_colour(make_world):
    world = make_world(WALLED_7X7, agent=(0, 0), carrying=True)
    assert render_ansi(world, colour=False).splitlines()[1].startswith("0 &")


def test_no_escape_codes_unless_asked(make_world):
    world = make_world(WALLED_7X7)
    assert "\x1b" not in render_ansi(world, colour=False)
    coloured = render_ansi(world, colour=True)
    assert "\x1b[1;7m@\x1b[0m" in coloured
    assert "\x1b[90m#\x1b[0m" in coloured


def test_colour_only_on_a_terminal_without_no_color(monkeypatch: pytest.MonkeyPatch):
    monkeypatch.delenv("NO_COLOR", raising=False)
    assert is_colour_wanted(_Terminal())
    assert not is_colour_wanted(io.StringIO())
    monkeypatch.setenv("NO_COLOR", "1")
    assert not is_colour_wanted(_Terminal())
    monkeypatch.setenv("NO_COLOR", "")  # empty: not set (no-color.org)
    assert is_colour_wanted(_Terminal())


def test_default_follows_stdout(make_world, monkeypatch: pytest.MonkeyPatch):
    monkeypatch.delenv("NO_COLOR", raising=False)
    monkeypatch.setattr("sys.stdout", _Terminal())
    world = make_world(WALLED_7X7)
    assert "\x1b[" in render_ansi(world)
    monkeypatch.setenv("NO_COLOR", "1")
    assert "\x1b" not in render_ansi(world)


def test_side_table_has_a_header_beside_the_column_numbers(make_world):
    world = make_world(WALLED_7X7)
    table = goal_table(
        [(0, "Transport", 0.096, 0.0, 0.0, 0.0, "motor"), (1, "Goto A", 0.096, 0.0, 0.0, 0.0, "")]
    )
    lines = render_ansi(world, table, colour=True).splitlines()
    assert lines[0].endswith("goal                    prio     S    M    B  holds")
    assert lines[1].endswith("Transport              0.096  0.00 0.00 0.00  motor")
    assert lines[2].endswith("  Goto A               0.096  0.00 0.00 0.00  ")
    # The table starts in the same column on every line, escape codes or not.
    plain = render_ansi(world, table, colour=False).splitlines()
    assert {line.index("goal") if i == 0 else line.index(("Transport", "  Goto A")[i - 1])
            for i, line in enumerate(plain[:3])} == {11}  # fmt: skip


def test_stations_are_lettered_and_each_need_is_in_the_status_line(make_world):
    water = NeedConfig(name="water", station="W", capacity=30)
    world = make_world(STATIONS_5X5, needs=(water,))
    world.levels = [12]
    lines = render_ansi(world, colour=False).splitlines()
    assert lines[1] == "0 @···W"  # a station's kind is 7, drawn W, not the moving object's o
    assert lines[3] == "2 ··F··"  # a station without a need of this world is drawn too
    assert lines[-2].endswith("item no  water 12/30")
    assert lines[-1] == LEGEND.replace(
        "C charger  ", "C charger  W water's station  F a need's station  "
    )
    assert "\x1b[1;36mW\x1b[0m" in render_ansi(world, colour=True)


def test_a_one_need_frame_is_as_it_was(make_world):
    world = make_world(WALLED_7X7)
    status, legend = render_ansi(world, colour=False).splitlines()[-2:]
    assert status.endswith("item no") and legend == LEGEND
