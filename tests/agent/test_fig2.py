"""Whole sessions on the shipped fig2 with exact maps (issue 4): 20 seeds, generated MObjs.

One test, so that the 20 sessions (a few seconds) run once even when pytest-xdist
spreads the tests over workers.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from attentional import ENV_ID
from attentional.attentional_agent import AttentionalAgent
from attentional.sessions.session import SUMMARY_KEYS, run_session
from attentional.world.layout import load_layout
from tests.agent.conftest import value_maps_of


def _assert_switches_end_docked_and_full(summary: dict, trace: dict[str, np.ndarray]) -> None:
    terminal_c = load_layout("fig2").terminal_c
    switches = np.nonzero(trace["switched"])[0]
    assert len(switches) == summary["switches_to_power"] >= 1
    positions = [tuple(p) for p in trace["position"].tolist()]
    for start in switches:
        # Transport stays suspended until the robot stands on C with a full battery.
        end = start + int(np.argmin(trace["suspended"][start:]))
        assert end > start
        assert positions[end] == terminal_c
        assert trace["energy"][end] == 1000
        assert trace["charged"][start:end].sum() > 0


def test_twenty_seeds_deliver_ten_items_never_deplete_and_recharge() -> None:
    layout = load_layout("fig2")
    maps = value_maps_of(layout)
    recharged = 0
    for seed in range(20):
        env = gym.make(ENV_ID, layout=layout)  # 5-15 generated moving objects by seed
        agent = AttentionalAgent(layout, maps, seed=seed)
        result = run_session(env, agent, seed=seed)
        summary = result.summary
        assert set(SUMMARY_KEYS) <= set(summary)
        assert summary["outcome"] == "success", (seed, summary)
        assert summary["deliveries"] == 10
        assert not summary["depleted"]
        assert summary["min_energy"] > 0
        recharged += summary["recharges"] >= 1
        assert result.trace is not None
        _assert_switches_end_docked_and_full(summary, result.trace.arrays())
    assert recharged >= 19
