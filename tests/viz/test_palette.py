"""The one colouring of goals: a goal has its top-level goal's colour, tops in tree order."""

from __future__ import annotations

from attentional.viz.palette import TOP_GOAL_RGB, goal_rgb


def test_a_goal_takes_its_top_level_goal_s_colour():
    # Two trees: 0 <- 1 <- 2, and 3 <- 4; then a lone top-level goal 5.
    first, second, third = TOP_GOAL_RGB[:3]
    assert goal_rgb([-1, 0, 1, -1, 3, -1]) == [first, first, first, second, second, third]


def test_more_top_level_goals_than_colours_cycle():
    tops = len(TOP_GOAL_RGB) + 1
    assert goal_rgb([-1] * tops)[-1] == TOP_GOAL_RGB[0]
    assert goal_rgb([]) == []
