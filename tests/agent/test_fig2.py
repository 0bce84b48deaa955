"""Whole sessions on the shipped fig2 with exact maps (issue 4): 20 seeds, generated MObjs."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from attentional import ENV_ID
from attentional.agent.agent import AttentionalAgent
from attentional.experiments.session import SUMMARY_KEYS, run_session
from attentional.world.layout import load_map
from tests.agent.conftest import maps_of

SEEDS = range(20)


@pytest.fixture(scope="module")
def sessions() -> list[tuple[dict, dict[str, np.ndarray]]]:
    layout = load_map("fig2")
    maps = maps_of(layout)
    runs = []
    for seed in SEEDS:
        env = gym.make(ENV_ID, map=layout)  # 5-15 generated moving objects by seed
        agent = AttentionalAgent(layout, maps, seed=seed)
        result = run_session(env, agent, seed=seed)
        assert result.trace is not None
        runs.append((result.summary, result.trace.arrays()))
    return runs


def test_ten_deliveries_and_no_depletion_in_every_run(sessions: list) -> None:
    for summary, _ in sessions:
        assert set(SUMMARY_KEYS) <= set(summary)
        assert summary["outcome"] == "success"
        assert summary["deliveries"] == 10
        assert not summary["depleted"]
        assert summary["min_energy"] > 0


def test_at_least_one_recharge_in_19_of_20_runs(sessions: list) -> None:
    recharged = [summary["recharges"] >= 1 for summary, _ in sessions]
    assert sum(recharged) >= 19


def test_every_switch_to_power_monitor_ends_docked_and_full(sessions: list) -> None:
    layout = load_map("fig2")
    for summary, trace in sessions:
        switches = np.nonzero(trace["switched"])[0]
        assert len(switches) == summary["switches_to_power"] >= 1
        positions = [tuple(p) for p in trace["position"].tolist()]
        for start in switches:
            # Transport stays suspended until the robot stands on C with a full battery.
            end = start + int(np.argmin(trace["suspended"][start:]))
            assert end > start
            assert positions[end] == layout.terminal_c
            assert trace["energy"][end] == 1000
            assert trace["charged"][start:end].sum() > 0
