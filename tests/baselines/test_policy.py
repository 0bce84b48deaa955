"""The PPO policy without torch: its input, its file, its greedy action, its place in a session."""

from __future__ import annotations

import dataclasses
import json
import shutil
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from attentional import ENV_ID
from attentional.baselines.agent import PpoAgent
from attentional.baselines.policy import (
    input_space,
    load_policy,
    policy_input,
    read_policy_files,
)
from attentional.errors import InputError
from attentional.sessions.session import run_session
from attentional.world.config import WorldConfig
from attentional.world.objects import ObservedClass
from tests.agent.conftest import LANE, SOBJ_LANE, layout_of, value_maps_of
from tests.baselines.conftest import DROP, PICK, E, W, east_then_west


@pytest.fixture
def lane():
    return layout_of(LANE, "lane")


def test_the_input_is_the_observation_scaled(lane):
    env = gym.make(ENV_ID, layout=lane, moving=0)
    observation, _ = env.reset(seed=0)
    features = policy_input(observation, lane, WorldConfig())
    assert input_space(lane, WorldConfig()).contains(features)
    assert features["position"].tolist() == [0.5, 0.0]  # A (2, 0) of a 5 x 15 layout
    assert features["energy"].tolist() == [1.0] and features["carrying"].tolist() == [0.0]
    window = features["window"]
    assert window.shape == (12, 11, 11) and window.sum() == 121  # one class per cell
    assert window[ObservedClass.TERMINAL_A, 5, 5] == 1.0  # the agent's own cell
    assert window[ObservedClass.OUTSIDE, 5, 4] == 1.0  # left of A: off the grid


def test_the_greedy_action_of_a_hand_made_policy(lane, tmp_path):
    policy = load_policy(east_then_west(tmp_path, lane), lane, WorldConfig())
    assert len(policy.hidden) == 1 and policy.counts == (9, 3)
    env = gym.make(ENV_ID, layout=lane, moving=0)
    observation, _ = env.reset(seed=0)
    empty = policy_input(observation, lane, WorldConfig())
    assert policy.act(empty) == (E, PICK)
    logits = policy.logits(empty)
    assert logits[E] == pytest.approx(np.tanh(1.0)) and logits[W] == 0.0
    carrying = {**empty, "carrying": np.array([1.0], dtype=np.float32)}
    assert policy.act(carrying) == (W, DROP)
    assert policy.logits(carrying)[W] == pytest.approx(5 * np.tanh(10.0), rel=1e-6)


def test_a_session_runs_with_the_policy_in_the_rules_place(lane, tmp_path):
    policy = load_policy(east_then_west(tmp_path, lane), lane)
    world = WorldConfig(max_steps=6)
    agent = PpoAgent(lane, value_maps_of(lane), policy, world=world, seed=0)
    env = gym.make(ENV_ID, layout=lane, moving=0, config=world)
    result = run_session(env, agent, seed=0)
    trace = result.trace.arrays()
    assert str(trace["rule"]) == "ppo"
    # Picks at A while moving east, then heads west with the item, dropping in vain: back
    # to A, then into the border.
    assert trace["action"][:3].tolist() == [[E, PICK], [W, DROP], [W, DROP]]
    assert trace["position"][:3].tolist() == [[2, 0], [2, 1], [2, 0]]
    assert result.summary["bumps_sobj"] == 4 and result.summary["deliveries"] == 0
    assert trace["motor_goal"].tolist() == [-1] * 6  # no goal acts
    assert trace["priority"].shape == (6, len(agent.goals))  # the goals are still evaluated


def test_a_policy_of_another_layout_or_a_bad_file_is_refused(lane, tmp_path):
    path = east_then_west(tmp_path, lane)
    with pytest.raises(InputError, match="was trained on layout 'lane', not on 'other'"):
        load_policy(path, layout_of(SOBJ_LANE, "other"))
    with pytest.raises(InputError, match="was trained with sensor range 5"):
        load_policy(path, lane, WorldConfig(sensor_range=3))
    pickled = tmp_path / "pickled"
    pickled.mkdir()
    (pickled / "ppo.json").write_bytes((tmp_path / "ppo.json").read_bytes())
    np.save(pickled / "ppo.npz", np.array([{"a": 1}], dtype=object), allow_pickle=True)
    (pickled / "ppo.npz.npy").rename(pickled / "ppo.npz")
    with pytest.raises(InputError, match=r"ppo\.npz: not a readable PPO policy"):
        load_policy(pickled, lane)
    sidecar = json.loads((tmp_path / "ppo.json").read_text("utf-8"))
    sidecar["action_counts"] = [9, 4]
    (tmp_path / "ppo.json").write_text(json.dumps(sidecar), "utf-8")
    with pytest.raises(InputError, match="gives 12 logits, not 13"):
        load_policy(path, lane)


def test_no_sidecar_is_one_clear_error(lane, tmp_path):
    path = east_then_west(tmp_path, lane)
    (tmp_path / "ppo.json").unlink()
    with pytest.raises(InputError, match=r"ppo\.json: no such file"):
        load_policy(Path(path))


def test_a_policy_given_as_bytes_is_checked_as_its_files_are(lane, tmp_path):
    path = east_then_west(tmp_path / "driver", lane)
    given = read_policy_files(path.parent)  # the folder names the same two files
    assert given.path == path
    shutil.rmtree(tmp_path / "driver")  # a node has no copy
    from_bytes = load_policy("elsewhere", lane, WorldConfig(), given)
    assert from_bytes.counts == (9, 3) and from_bytes.info["layout"] == "lane"
    with pytest.raises(InputError, match=rf"{path}: was trained on layout 'lane', not on 'other'"):
        load_policy(path, layout_of(SOBJ_LANE, "other"), given=given)
    broken = dataclasses.replace(given, sidecar=b'{"format": 1, "steps": NaN}')
    with pytest.raises(InputError, match=r"driver/ppo\.json: NaN is not a number JSON allows"):
        load_policy(path, lane, given=broken)
    with pytest.raises(InputError, match=r"driver/ppo\.npz: not a readable PPO policy"):
        load_policy(path, lane, given=dataclasses.replace(given, npz=b"PK\x03\x04 cut short"))
