"""The trajectory picture: the path in the motor holder's colours, arrows, start and end, whole."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from attentional.viz.figures import DPI, save
from attentional.viz.palette import NO_GOAL_RGB, TOP_GOAL_RGB
from attentional.viz.trajectory import arrow_step, arrow_steps, trajectory
from tests.viz.conftest import (
    COLLISION_STEP,
    STEPS,
    SWITCH_STEP,
    assert_inside,
    assert_white_border,
    make_layout,
    make_trace,
    read_png,
)

TRANSPORT, POWER_MONITOR, COLLISION_AVOIDANCE = (np.array(c) / 255 for c in TOP_GOAL_RGB[:3])


def _legend_texts(figure: Any) -> list[str]:
    legends = [*figure.legends, *(a.get_legend() for a in figure.axes)]
    return [text.get_text() for legend in legends if legend for text in legend.get_texts()]


@pytest.mark.parametrize(
    ("steps", "every"), [(1, 1), (30, 1), (80, 2), (400, 10), (1043, 50), (5000, 200)]
)
def test_arrows_are_one_two_or_five_times_a_power_of_ten_apart(steps, every):
    assert arrow_step(steps) == every


def test_the_hand_made_session_s_arrows():
    # Moves: east 1-5, west 7-8 and 10-13 (9 is the collision), south 14-16,
    # south-east 17-20, east 21-22. An arrow like one within 4 cells is passed over.
    position = make_trace()["position"]
    assert arrow_steps(position, 1).tolist() == [1, 5, 7, 12, 14, 17, 21]
    assert arrow_steps(position, 10).tolist() == [1, 11, 21]


def test_a_route_walked_twice_gets_its_arrows_once():
    # East along row 0 (steps 0-10), south (11), west along row 1 (12-22), north (23).
    loop = [(0, col) for col in range(12)] + [(1, col) for col in range(11, -1, -1)]
    once = np.array([*loop, (0, 0)])
    twice = np.array([*loop, *loop, (0, 0)])
    expected = [0, 4, 8, 11, 12, 16, 20, 23]
    assert arrow_steps(once, 1).tolist() == arrow_steps(twice, 1).tolist() == expected


def test_the_path_is_coloured_by_the_goal_holding_the_motor(figures):
    trajectory(make_layout(), {"": make_trace()}, Path("unused.png"), title="hand-made")
    (figure,) = figures
    (axes,) = figure.axes
    (path,) = axes.collections[:1]
    colours = path.get_colors()[:, :3]
    assert len(colours) == STEPS - 1  # a segment a move, from step t's cell to step t + 1's
    assert np.allclose(colours[0], TRANSPORT)
    assert np.allclose(colours[COLLISION_STEP - 1], COLLISION_AVOIDANCE)
    assert np.allclose(colours[SWITCH_STEP:], POWER_MONITOR)
    legend = _legend_texts(figure)
    for name in ("Transport", "Power Monitor", "Collision-Avoidance"):
        assert f"{name} holds the motor" in legend
    assert {"start", "end", "MObj collision", "recharge at C"} <= set(legend)
    assert {"# SObj (static obstacle)", "+ Obj+ (+10 energy)", "- Obj- (-10 energy)"} <= set(legend)
    assert "Obj+ collected" not in legend  # none was
    assert figure.get_suptitle() == "hand-made"
    assert axes.get_title(loc="left") == "30 steps, 1 delivery, 1 MObj collision, 1 recharge"
    assert (axes.get_xlabel(), axes.get_ylabel()) == ("column", "row")
    assert list(axes.get_xticks()) == list(range(8))
    assert_inside(figure)


def test_arrows_start_end_and_step_numbers(figures):
    trajectory(make_layout(), {"": make_trace()}, Path("unused.png"))
    (axes,) = figures[0].axes
    (arrows,) = [c for c in axes.collections if type(c).__name__ == "Quiver"]
    assert arrows.N == 7  # test_the_hand_made_session_s_arrows
    # Step 21 moves east from (8, 4): its arrow sits half-way, pointing along +x.
    assert arrows.X[-1] == pytest.approx(4.5) and arrows.Y[-1] == pytest.approx(8.0)
    assert (arrows.U[-1], arrows.V[-1]) == (1.0, 0.0)
    numbers = [t.get_text() for t in axes.texts if t.get_text().isdigit()]
    assert numbers == ["1", "17"]  # every fifth arrow
    start, end = ([*line.get_xydata()] for line in axes.lines if line.get_marker() in "os")
    assert start[0].tolist() == [1.0, 1.0]  # (col, row) of A
    assert end[0].tolist() == [6.0, 8.0]  # docked at C
    letters = {t.get_text(): t for t in axes.texts if t.get_text() in "ABC"}
    assert all(t.get_zorder() > line.get_zorder() for t in letters.values() for line in axes.lines)


def test_a_step_no_goal_won_is_grey(figures):
    trace = make_trace()
    trace["motor_goal"][3] = -1
    trajectory(make_layout(), {"": trace}, Path("unused.png"))
    colours = figures[0].axes[0].collections[0].get_colors()[:, :3]
    assert np.allclose(colours[3], np.array(NO_GOAL_RGB) / 255)
    assert "no goal moves" in _legend_texts(figures[0])


@pytest.mark.parametrize("panels", [2, 3, 5])
def test_one_panel_per_level_and_one_legend_for_all(figures, panels):
    levels = ["value maps after 5K iterations", "10K", "15K", "20K", "exact value maps"]
    sessions = {level: make_trace() for level in levels[:panels]}
    trajectory(make_layout(), sessions, Path("unused.png"), title="simulation 0")
    (figure,) = figures
    grids = [axes for axes in figure.axes if axes.get_title(loc="left")]
    assert [axes.get_title(loc="left").split("\n")[0] for axes in grids] == levels[:panels]
    legends = [*figure.legends, *(a.get_legend() for a in figure.axes if a.get_legend())]
    assert len(legends) == 1  # below the grids, or in the free slot beside the last one
    assert_inside(figure)


def test_the_saved_picture_is_whole(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    import attentional.viz.trajectory as module

    kept: list[Any] = []
    monkeypatch.setattr(module, "save", lambda f, p: (kept.append(f.get_size_inches()), save(f, p)))
    path = tmp_path / "trajectory.png"
    trajectory(make_layout(), {"a": make_trace(), "b": make_trace()}, path, title="two levels")
    image = read_png(path)
    width, height = kept[0]
    assert np.allclose(image.shape[:2], (height * DPI, width * DPI), atol=1)
    assert_white_border(image)
