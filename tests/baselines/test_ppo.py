"""PPO trained by Stable-Baselines3 (the extra ``baselines``): a smoke test, skipped without it.

A few dozen steps on the lane: the saved arrays, read back without torch, act
as SB3's own policy does (greedy), observation after observation.
"""

from __future__ import annotations

import json
import sys

import numpy as np
import pytest

from attentional.baselines.ppo import PpoSettings, train_ppo, training_env
from attentional.cli import main
from attentional.world.config import WorldConfig
from tests.agent.conftest import LANE, layout_of

TINY = PpoSettings(steps=64, n_steps=32, batch_size=32, n_epochs=1, hidden=(16, 16))


def test_a_tiny_ppo_trains_and_its_saved_arrays_act_as_sb3s_policy(tmp_path):
    sb3 = pytest.importorskip("stable_baselines3")
    torch = pytest.importorskip("torch")
    layout, world = layout_of(LANE, "lane"), WorldConfig(max_steps=100)
    trained = train_ppo(layout, world, TINY, tmp_path)
    assert trained.steps == 64 and trained.path == tmp_path / "ppo.npz"
    info = json.loads((tmp_path / "ppo.json").read_text("utf-8"))
    assert info["layout_hash"] == layout.content_hash() and info["settings"]["steps"] == 64
    # SB3's own policy with the saved arrays loaded into it.
    env = training_env(layout, world)
    model = sb3.PPO(
        "MultiInputPolicy",
        env,
        policy_kwargs={"net_arch": {"pi": [16, 16], "vf": [16, 16]}},
        device="cpu",
    )
    with np.load(trained.path, allow_pickle=False) as data:
        model.policy.load_state_dict({name: torch.from_numpy(data[name]) for name in data.files})
    observation, _ = env.reset(seed=3)
    for _ in range(60):
        action, _ = model.predict(observation, deterministic=True)
        assert trained.policy.act(observation) == (int(action[0]), int(action[1]))
        observation, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            observation, _ = env.reset()


def test_without_the_extra_the_command_is_one_line(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "stable_baselines3", None)  # as if not installed
    capsys.readouterr()
    assert main(["baseline", "ppo", "--steps", "10", "--out", str(tmp_path / "p")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith("stable-baselines3: not installed: pip install -e '.[baselines]'")
    assert not (tmp_path / "p").exists()
