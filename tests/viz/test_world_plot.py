"""``world show --png``: title (name and size), legend, ticks, and A drawn above the robot."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from attentional.cli import main
from attentional.viz import world_plot
from attentional.viz.figures import DPI, save
from attentional.world.env import GridWorldEnv
from attentional.world.layout import Layout
from attentional.world.moving import MovingObject
from tests.viz.conftest import assert_inside, assert_white_border, make_layout, read_png

PATROL = ((2, 0), (2, 1), (2, 2), (2, 1))
"""A moving object to and fro on row 2, columns 0 to 2."""


def _world(layout: Layout, moving: tuple[MovingObject, ...] = ()) -> Any:
    env = GridWorldEnv(layout=layout, moving=list(moving))
    env.reset(seed=0)
    return env.world


def _kept(monkeypatch: pytest.MonkeyPatch) -> list[Any]:
    kept: list[Any] = []
    monkeypatch.setattr(world_plot, "save", lambda figure, path: kept.append(figure))
    return kept


def test_title_legend_ticks_and_a_above_the_robot(monkeypatch: pytest.MonkeyPatch) -> None:
    kept = _kept(monkeypatch)
    world = _world(make_layout(), (MovingObject(id=3, path=PATROL, start=1),))
    world_plot.world_picture(world, Path("unused.png"))
    (figure,) = kept
    (axes,) = figure.axes
    assert axes.get_title() == "hand10x8: 8x10, 1 moving object"
    (legend,) = figure.legends
    assert [text.get_text() for text in legend.get_texts()] == [
        "# SObj (static obstacle)",
        "+ Obj+ (+10 energy)",
        "- Obj- (-10 energy)",
        "A: pick-up, the start",
        "B: drop-off",
        "C: charger",
        "a moving object, where it starts",
        "the cells of its path",
        "the robot",
    ]
    assert list(axes.get_xticks()) == list(range(8))
    assert list(axes.get_yticks()) == list(range(10))
    assert (axes.get_xlabel(), axes.get_ylabel()) == ("column", "row")
    robot = next(line for line in axes.lines if line.get_markersize() == 11)
    assert robot.get_xydata().tolist() == [[1.0, 1.0]]  # on A, (row 1, col 1)
    letter_a = next(text for text in axes.texts if text.get_text() == "A")
    assert letter_a.get_position() == (1, 1)
    assert letter_a.get_zorder() > robot.get_zorder()
    mobj = next(line for line in axes.lines if line.get_markersize() == 7)
    assert mobj.get_xydata().tolist() == [[1.0, 2.0]]  # path index 1: (2, 1)
    assert_inside(figure)


def test_the_legend_has_only_the_symbols_drawn(monkeypatch: pytest.MonkeyPatch) -> None:
    kept = _kept(monkeypatch)
    cells = np.zeros((5, 7), dtype=np.int8)
    cells[0, 0], cells[4, 6], cells[2, 3] = 4, 5, 6  # A, B and C on open floor
    world_plot.world_picture(_world(Layout("open", cells)), Path("unused.png"))
    (figure,) = kept
    texts = [text.get_text() for text in figure.legends[0].get_texts()]
    assert texts == ["A: pick-up, the start", "B: drop-off", "C: charger", "the robot"]
    assert figure.axes[0].get_title() == "open: 7x5, 0 moving objects"
    assert_inside(figure)


def test_world_show_png_writes_the_whole_picture(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    sizes: list[Any] = []

    def kept_size(figure: Any, path: Path) -> None:
        sizes.append(figure.get_size_inches())
        save(figure, path)

    monkeypatch.setattr(world_plot, "save", kept_size)
    png = tmp_path / "fig2.png"
    assert main(["world", "show", "--layout", "fig2", "--png", str(png)]) == 0
    assert f"wrote {png}" in capsys.readouterr().out
    image = read_png(png)
    width, height = sizes[0]
    assert np.allclose(image.shape[:2], (height * DPI, width * DPI), atol=1)
    assert_white_border(image)


def test_a_station_is_coloured_lettered_and_named_after_its_need(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from attentional.viz.palette import RGB
    from attentional.world.config import NeedConfig, WorldConfig
    from attentional.world.objects import ObservedClass

    kept = _kept(monkeypatch)
    cells = np.zeros((5, 7), dtype=np.int8)
    cells[0, 0], cells[4, 6], cells[2, 3], cells[4, 0], cells[0, 6] = 4, 5, 6, 7, 9  # A B C W H
    water = NeedConfig(name="water", station="W")
    config = WorldConfig(needs=(water,))
    env = GridWorldEnv(layout=Layout("wells", cells), moving=[], config=config)
    env.reset(seed=0)
    world_plot.world_picture(env.world, Path("unused.png"))  # type: ignore[arg-type]
    (figure,) = kept
    (axes,) = figure.axes
    texts = [text.get_text() for text in figure.legends[0].get_texts()]
    assert texts == [
        "A: pick-up, the start",
        "B: drop-off",
        "C: charger",
        "W: water's station",
        "H: a need's station",
        "the robot",
    ]
    letters = {text.get_text(): text.get_position() for text in axes.texts}
    assert letters["W"] == (0, 4) and letters["H"] == (6, 0)  # (x = col, y = row)
    image = axes.images[0].get_array()
    assert tuple(image[4, 0]) == RGB[ObservedClass.STATION_W]
    assert tuple(image[0, 6]) == RGB[ObservedClass.STATION_H]
    assert_inside(figure)
