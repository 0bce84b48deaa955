"""The world of every session: ``experiment.route_changes`` (SPEC 1.4 v2) and a generated
``experiment.layout`` (SPEC 1.6 v2)."""

from __future__ import annotations

import pytest

from attentional.errors import InputError
from attentional.sessions.config import load_config
from attentional.sessions.simulation import input_digest, session_env
from attentional.world.layout import generated_layout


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
