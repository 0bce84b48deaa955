"""Experiment configs and the training settings `attentional train --config` reads."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from attentional.engine.record import fingerprint
from attentional.errors import InputError
from attentional.sessions.config import load_config, load_training_config


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "config.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_no_file_gives_the_defaults():
    training, world = load_training_config(None)
    assert training.epsilon == 0.1 and world.connectivity == 8


def test_the_training_fields_alone(tmp_path):
    training, world = load_training_config(_write(tmp_path, "epsilon = 0.2\n"))
    assert training.epsilon == 0.2 and world.connectivity == 8


def test_an_experiment_config_gives_its_training_and_world(tmp_path):
    path = _write(tmp_path, "[training]\nepsilon = 0.3\n\n[world]\nconnectivity = 4\n")
    training, world = load_training_config(path)
    assert training.epsilon == 0.3 and world.connectivity == 4


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("epsilon = 2.0\n", "config.toml:1:11: epsilon: Input should be less than or equal to 1"),
        ("[training]\nepsilom = 1\n", "config.toml:2:11: training.epsilom: unknown field"),
        ("[agent]\ncommitmant = false\n", "config.toml:2:14: agent.commitmant: unknown field"),
        ("[world]\nconnectivity = 6\n", "config.toml:2:16: world.connectivity: Input should be"),
    ],
    ids=["bare field", "training section", "agent section is checked too", "world section"],
)
def test_a_bad_field_is_one_line_with_its_place(tmp_path, text, message):
    path = _write(tmp_path, text)
    with pytest.raises(InputError) as caught:
        load_training_config(path)
    assert caught.value.one_line().startswith(f"{tmp_path}/{message}")


@pytest.mark.parametrize(
    "overrides",
    [
        ["agent.attention_range=4"],
        ["training.attention_range=4"],
        ["agent.attention_range=4", "training.attention_range=4"],
    ],
    ids=["agent", "training", "both"],
)
def test_the_attention_range_is_one_setting(overrides):
    config = load_config(None, overrides)
    assert config.agent.attention_range == config.training.attention_range == 4


def test_two_attention_ranges_are_refused_naming_both(tmp_path):
    path = _write(tmp_path, "[training]\nattention_range = 3\n\n[agent]\nattention_range = 4\n")
    with pytest.raises(InputError) as caught:
        load_config(path)
    assert caught.value.one_line() == (
        f"{path}:5:19: agent.attention_range: is 4, but the avoid maps are built for"
        " training.attention_range = 3 (give one of them, or both the same)"
    )


@pytest.mark.parametrize(
    "overrides",
    [
        ["agent.avoid_mobj_horizon=3"],
        ["training.avoid_mobj_horizon=3"],
        ["agent.avoid_mobj_horizon=3", "training.avoid_mobj_horizon=3", "agent.attention_range=4"],
    ],
    ids=["agent", "training", "both"],
)
def test_the_avoid_mobj_horizon_is_one_setting(overrides):
    config = load_config(None, overrides)
    assert config.agent.avoid_mobj_horizon == config.training.avoid_mobj_horizon == 3
    written = tomllib.loads(config.to_toml())
    assert written["agent"]["avoid_mobj_horizon"] == written["training"]["avoid_mobj_horizon"] == 3


def test_a_one_step_horizon_is_left_out_of_what_is_written_and_hashed():
    """Runs at the default keep the configs and fingerprints they had before the option."""
    default, given = load_config(None, []), load_config(None, ["agent.avoid_mobj_horizon=1"])
    assert given == default and given.to_toml() == default.to_toml()
    assert "avoid_mobj_horizon" not in default.model_dump_json()
    assert fingerprint(given, "sweep/exact") == fingerprint(default, "sweep/exact")


def test_two_horizons_are_refused_naming_both(tmp_path):
    path = _write(
        tmp_path, "[training]\navoid_mobj_horizon = 2\n\n[agent]\navoid_mobj_horizon = 3\n"
    )
    with pytest.raises(InputError) as caught:
        load_config(path)
    assert caught.value.one_line() == (
        f"{path}:5:22: agent.avoid_mobj_horizon: is 3, but the avoid_mobj map is trained for"
        " training.avoid_mobj_horizon = 2 (give one of them, or both the same)"
    )
    with pytest.raises(InputError, match=r"training.avoid_mobj_horizon: Input should be less"):
        load_config(None, ["training.avoid_mobj_horizon=9"])


def test_an_attention_range_outside_1_to_10_is_refused():
    with pytest.raises(InputError, match=r"--set agent.attention_range=11: agent.attention_range"):
        load_config(None, ["agent.attention_range=11"])


def test_without_goals_leaves_a_top_level_goal_out_of_the_session_tree() -> None:
    from attentional.agent.tree import load_tree
    from attentional.sessions.config import load_config
    from attentional.sessions.simulation import check_inputs, session_tree

    config = load_config(None, ['experiment.without_goals=["collision_avoidance"]'])
    full, less = load_tree(), session_tree(config)
    assert "collision_avoidance" in {g.id for g in full.goal}
    gone = {"collision_avoidance"} | {g.id for g in full.goal if g.parent == "collision_avoidance"}
    assert gone >= {"collision_avoidance", "avoid_mobj", "avoid_sobj"}
    assert {g.id for g in less.goal} == {g.id for g in full.goal} - gone
    assert session_tree(load_config(None, [])) == full
    bad = load_config(None, ['experiment.without_goals=["transport"]'])  # commitment names it
    with pytest.raises(InputError, match=r"experiment\.without_goals: cannot leave out"):
        check_inputs(bad)
