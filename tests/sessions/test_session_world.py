"""The world of every session: ``experiment.route_changes`` (SPEC 1.4 v2), which sessions have
them (``experiment.route_changes_in``) and a generated ``experiment.layout`` (SPEC 1.6 v2)."""

from __future__ import annotations

from dataclasses import replace

import pytest

from attentional.errors import InputError
from attentional.learning.training import exact_value_maps
from attentional.sessions.config import ExperimentConfig, load_config
from attentional.sessions.simulation import input_digest, run_level, session_env
from attentional.world.layout import generated_layout, load_layout
from attentional.world.moving import MovingObject


def test_route_changes_default_to_a_stationary_world() -> None:
    assert load_config().experiment.route_changes == 0
    assert load_config(overrides=["experiment.route_changes=3"]).experiment.route_changes == 3
    with pytest.raises(InputError, match=r"experiment\.route_changes"):
        load_config(overrides=["experiment.route_changes=101"])


@pytest.mark.parametrize("count", [0, 2])
def test_the_session_world_gets_the_route_changes(count: int) -> None:
    config = load_config(
        overrides=[f"experiment.route_changes={count}", "experiment.moving=6",
                   "world.erratic_fraction=0.0"]
    )
    env = session_env(config)
    env.reset(seed=0)
    changes = [len(obj.changes) for obj in env.unwrapped.moving_objects]  # type: ignore[attr-defined]
    assert len(changes) == 6
    assert max(changes) == count


def test_a_generated_experiment_layout() -> None:
    config = load_config(overrides=['experiment.layout="generated:3:20x30"'])
    env = session_env(config)
    assert env.unwrapped.layout == generated_layout(3, 20, 30)  # type: ignore[attr-defined]
    assert input_digest(config)["layout"] == generated_layout(3, 20, 30).content_hash()


def _objects(config: ExperimentConfig, experience: bool) -> tuple[MovingObject, ...]:
    env = session_env(config, experience=experience)
    env.reset(seed=4)
    return env.unwrapped.moving_objects  # type: ignore[attr-defined, no-any-return]


@pytest.mark.parametrize("when", ["every_session", "counted_session"])
def test_the_experience_has_the_route_changes_of_its_setting(when: str) -> None:
    config = load_config(
        overrides=[
            "experiment.route_changes=2",
            f'experiment.route_changes_in="{when}"',
            "experiment.moving=6",
            "world.erratic_fraction=0.0",
        ]
    )
    counted, experience = _objects(config, False), _objects(config, True)
    assert all(len(obj.changes) == 2 for obj in counted)
    assert all(200 <= change.at <= 800 for obj in counted for change in obj.changes)
    # The same objects, on the same routes: only their changes differ.
    assert [replace(obj, changes=()) for obj in experience] == [
        replace(obj, changes=()) for obj in counted
    ]
    if when == "every_session":
        assert experience == counted
    else:
        assert all(obj.changes == () for obj in experience)


def test_unseen_route_changes_fall_inside_the_counted_session() -> None:
    # A robot with 1000 steps of experience in the world whose changes the counted session
    # alone has: its counted session is longer than the last change, and differs from the
    # one whose experience met the changes (every change falls in [200, 800]).
    base = [
        "experiment.route_changes=2",
        "experiment.experience_steps=1000",
        "experiment.moving=8",
        "world.erratic_fraction=0.0",
    ]
    unseen = load_config(overrides=[*base, 'experiment.route_changes_in="counted_session"'])
    seen = load_config(overrides=base)
    layout = load_layout("fig2")
    value_maps = exact_value_maps(layout, unseen.training, unseen.world)
    last_change = max(change.at for obj in _objects(unseen, False) for change in obj.changes)
    row = run_level(unseen, 4, value_maps)[0]
    assert row["steps"] > last_change
    assert row != run_level(seen, 4, value_maps)[0]
    stationary = load_config(overrides=[*base[1:], "experiment.route_changes=0"])
    assert row != run_level(stationary, 4, value_maps)[0]


def test_route_changes_in_is_checked() -> None:
    assert load_config().experiment.route_changes_in == "every_session"
    with pytest.raises(InputError, match=r"experiment\.route_changes_in"):
        load_config(overrides=['experiment.route_changes_in="experience"'])
