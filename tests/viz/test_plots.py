"""The experiments' pictures say what they show: legends, axis labels, one panel per goal."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from attentional.summaries.fig3 import Fig3Summary
from attentional.summaries.forward_models import ForwardModelEntry, ForwardModelsSummary
from attentional.viz import plots, session_plots
from attentional.viz.figures import level_label
from attentional.viz.valuemap import flat_map_note
from tests.viz.conftest import (
    COLLISION_STEP,
    GOAL_INDEX,
    GOALS,
    STEPS,
    SWITCH_STEP,
    make_layout,
    make_trace,
)


def _legend_texts(owner: Any) -> list[str]:
    legends = owner.legends if hasattr(owner, "legends") else []
    legend = owner.get_legend() if hasattr(owner, "get_legend") else None
    return [t.get_text() for leg in [*legends, legend] if leg for t in leg.get_texts()]


def test_runs_of_steps():
    assert session_plots._runs(np.array([0, 1, 1, 0, 1], dtype=bool)) == [(1, 2), (4, 1)]
    assert session_plots._runs(np.zeros(3, dtype=bool)) == []


def test_motor_holders_are_the_winner_down_to_its_leaf():
    trace = make_trace()
    holds = session_plots._motor_holders(trace, len(GOALS))

    def held(step: int) -> set[str]:
        return {GOALS[g][0] for g in np.flatnonzero(holds[step])}

    assert held(COLLISION_STEP - 1) == {"collision_avoidance", "avoid_mobj"}
    assert held(COLLISION_STEP) == {"transport", "goto_A"}
    assert held(SWITCH_STEP) == {"power_monitor", "recharge", "goto_C"}


def test_attention_is_one_panel_per_goal_in_tree_order(figures):
    session_plots.attention(make_trace(), Path("unused.png"))
    (figure,) = figures
    assert len(figure.axes) == len(GOALS)
    labels = [axes.get_ylabel() for axes in figure.axes]
    assert labels[GOAL_INDEX["transport"]] == "Transport"
    assert labels[GOAL_INDEX["goto_C"]] == "    Goto C"  # a grandchild, indented twice
    assert figure.axes[-1].get_xlabel() == "step"
    assert figure.axes[-1].get_xlim() == (0, STEPS)
    assert "holds the motor" in _legend_texts(figure)
    assert "priority (eq. 1)" in _legend_texts(figure)


def test_attention_of_a_long_session_keeps_its_spikes(figures):
    trace = make_trace()
    steps = 5_000
    repeat = {k: np.resize(v, (steps, *v.shape[1:])) for k, v in trace.items() if v.ndim and
              len(v) == STEPS}  # fmt: skip
    trace.update(repeat)
    trace["motor_attention"][:] = 0.0
    trace["motor_attention"][4321, GOAL_INDEX["avoid_mobj"]] = 0.9  # one step in 5,000
    session_plots.attention(trace, Path("unused.png"))
    (figure,) = figures
    lines = figure.axes[GOAL_INDEX["avoid_mobj"]].get_lines()
    assert max(line.get_ydata().max() for line in lines) == pytest.approx(0.9)
    assert max(len(line.get_xdata()) for line in lines) <= session_plots.MAX_POINTS
    assert "the largest of every 5 steps" in figure._suptitle.get_text()


def test_collisions_stand_in_two_aligned_panels(figures):
    summary = Fig3Summary.model_construct(  # only what the picture reads
        simulations=3,
        collisions_per_1000_steps={"5000": 2.5, "exact": 0.4},
        collision_probability={"5000": 1.0, "exact": 1 / 3},
    )
    plots.collisions(summary, Path("unused.png"))
    (figure,) = figures
    top, bottom = figure.axes
    assert top.get_shared_x_axes().joined(top, bottom)
    assert "per 1000 steps" in top.get_ylabel()
    assert "share of sessions" in bottom.get_ylabel()
    assert [t.get_text() for t in bottom.get_xticklabels()] == ["5K", "exact"]
    assert [t.get_text() for t in bottom.get_yticklabels()][-1] == "100%"
    assert [t.get_text() for t in bottom.texts] == ["100%", "33%"]


def test_the_titles_of_one_simulation_say_simulation(figures):
    summary = Fig3Summary.model_construct(  # only what the picture reads
        simulations=1,
        collisions_per_1000_steps={"5000": 2.5, "exact": 0.4},
        collision_probability={"5000": 1.0, "exact": 0.0},
    )
    plots.collisions(summary, Path("unused.png"))
    assert figures[0].axes[0].get_title() == "Collisions with moving objects (1 simulation)"


def _fm_entry(experience, error, collisions):
    return ForwardModelEntry(
        experience=experience,
        one_step_error=error,
        error_ci=(error - 0.05, error + 0.05),
        predictions=10,
        collisions_per_1000_steps=collisions,
        collisions_ci=(0.0, collisions + 1.0),
        collision_probability=0.5,
        mean_deliveries=1.0,
        learned=20.0,
        in_range=20.0,
        learned_in_range=20.0,
    )


def test_forward_models_has_a_panel_per_world_a_legend_and_units(figures):
    modes = {
        "attention": [_fm_entry(0, 0.4, 3.0), _fm_entry(50, 0.2, 1.0)],
        "none": [_fm_entry(0, 0.5, 4.0), _fm_entry(50, 0.5, 4.0)],
    }
    summary = ForwardModelsSummary(
        simulations=2,
        layout="fig2",
        value_maps_level=400,
        worlds={"stationary": 0, "route changes": 2},
        forward_models={"stationary": modes, "route changes": modes},
    )
    plots.forward_models(summary, Path("unused.png"))
    axes = figures[0].axes
    assert len(axes) == 4  # error and collisions, for each of two worlds
    assert _legend_texts(axes[0]) == ["attention", "none"]
    assert "cells" in axes[0].get_ylabel() and "per 1000 steps" in axes[2].get_ylabel()
    assert "steps" in axes[2].get_xlabel()
    assert [a.get_title() for a in axes[:2]] == [
        "stationary (2 simulations)",
        "route changes (2 simulations)",
    ]


def test_value_maps_say_when_a_map_has_no_value_at_all(figures):
    layout = make_layout()
    states = layout.cells.size
    trained = np.zeros((states, 9))
    trained[:, 0] = np.linspace(0.1, 1.0, states)
    maps = {5000: {"goto_A": np.zeros((states, 9))}, "exact": {"goto_A": trained}}
    session_plots.value_maps(layout, maps, Path("unused.png"), goals=("goto_A",))
    untrained, exact = figures[0].axes[:2]
    assert any("not trained yet" in t.get_text() for t in untrained.texts)
    assert not any("not trained yet" in t.get_text() for t in exact.texts)
    assert untrained.get_xlabel() == "100% with no value"


def test_flat_map_note():
    assert "learned nothing yet" in flat_map_note(np.zeros((4, 9)))
    assert flat_map_note(np.full((4, 9), 2.0)).startswith("Every Q value is 2: all moves tie")
    assert flat_map_note(np.eye(3)) == ""


@pytest.mark.parametrize(
    ("level", "label"),
    [
        (400, "400"),
        (5_000, "5K"),
        (1_500, "1.5K"),
        (250_000, "250K"),
        (1_000_000, "1M"),
        (11_000_000, "11M"),
        ("750000", "750K"),
        ("exact", "exact"),
    ],
)
def test_levels_are_named_in_thousands_and_millions(level, label):
    assert level_label(level) == label
