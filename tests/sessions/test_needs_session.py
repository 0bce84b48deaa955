"""A session in a world with needs beside energy (SPEC 1.8): its measures and its trace, by hand.

The layout puts W, C and B out of reach of the first steps, energy and water cost
1 a step whatever the robot does (``world.idle_cost = world.move_cost = 1``, water
``step_cost = 1, move_cost = 0``), and no moving object is about: the levels of
every step follow from the step number alone, whatever the agent chooses.
"""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from attentional import ENV_ID
from attentional.attentional_agent import AttentionalAgent
from attentional.learning.config import TrainingConfig
from attentional.learning.training import exact_value_maps
from attentional.sessions.session import SessionResult, run_session
from attentional.sessions.trace import load_trace, save_trace
from attentional.trace_file import NEED_FIELDS
from attentional.world.config import NeedConfig, WorldConfig
from attentional.world.layout import parse_layout

LAYOUT = """\
A.......B
.........
.........
.........
.........
W.......C
"""
WATER = NeedConfig(name="water", station="W", capacity=4, step_cost=1, move_cost=0)


def _session(world: WorldConfig, seed: int = 0) -> SessionResult:
    layout = parse_layout(LAYOUT)
    value_maps = exact_value_maps(layout, TrainingConfig(), world)
    env = gym.make(ENV_ID, layout=layout, moving=0, config=world)
    agent = AttentionalAgent(layout, value_maps, world=world, seed=seed)
    return run_session(env, agent, seed=seed)


@pytest.fixture(scope="module")
def water_session() -> SessionResult:
    world = WorldConfig(max_energy=10, move_cost=1, idle_cost=1, needs=(WATER,), max_steps=10)
    return _session(world)


def test_water_running_out_ends_the_session_and_is_named(water_session: SessionResult) -> None:
    summary = water_session.summary
    assert summary["steps"] == 4  # water 4, 3, 2, 1, 0: empty after the 4th step
    assert summary["outcome"] == "depleted" and summary["depleted"]
    assert summary["depleted_need"] == "water"
    assert summary["min_energy"] == 6


def test_the_homeostatic_deviation_of_the_session_by_hand(water_session: SessionResult) -> None:
    # After each step energy 9 8 7 6 of 10, water 3 2 1 0 of 4 (tests/sessions/test_metrics.py
    # works the mean out): 1.0875 / 4.
    assert water_session.summary["homeostatic_deviation"] == pytest.approx(0.271875, abs=1e-15)


def test_the_trace_keeps_every_need_before_each_step_and_round_trips(
    water_session: SessionResult, tmp_path: Path
) -> None:
    assert water_session.trace is not None
    arrays = water_session.trace.arrays()
    assert arrays["energy"].tolist() == [10, 9, 8, 7]
    assert arrays["need_levels"].tolist() == [[4], [3], [2], [1]]
    assert arrays["need_levels"].dtype == np.int64
    assert arrays["need_names"].tolist() == ["water"]
    assert arrays["need_stations"].tolist() == ["W"]
    assert arrays["need_capacities"].tolist() == [4]
    assert int(arrays["max_energy"]) == 10
    save_trace(arrays, tmp_path / "trace.npz")
    loaded = load_trace(tmp_path / "trace.npz")
    assert sorted(loaded) == sorted(arrays)
    for name in NEED_FIELDS:
        np.testing.assert_array_equal(loaded[name], arrays[name])


def test_a_one_need_session_measures_energy_alone_and_its_trace_has_no_need_arrays() -> None:
    result = _session(WorldConfig(max_energy=10, move_cost=1, idle_cost=1, max_steps=3))
    summary = result.summary
    assert (summary["outcome"], summary["depleted_need"]) == ("truncated", "")
    # Energy 9 8 7 of 10 after the steps: (0.01 + 0.04 + 0.09) / 3.
    assert summary["homeostatic_deviation"] == pytest.approx(0.14 / 3, abs=1e-15)
    assert result.trace is not None
    assert not set(NEED_FIELDS) & set(result.trace.arrays())


def test_energy_running_out_is_named_energy() -> None:
    world = WorldConfig(max_energy=3, move_cost=1, idle_cost=1, needs=(WATER,), max_steps=10)
    summary = _session(world).summary
    assert (summary["steps"], summary["depleted_need"]) == (3, "energy")
    # Energy 2 1 0 of 3 and water 3 2 1 of 4: ((1/3)^2 + (1/4)^2) / 2, ((2/3)^2 + (1/2)^2) / 2,
    # (1 + (3/4)^2) / 2, averaged.
    by_hand = ((1 / 9 + 1 / 16) + (4 / 9 + 1 / 4) + (1 + 9 / 16)) / 6
    assert summary["homeostatic_deviation"] == pytest.approx(by_hand, abs=1e-15)
