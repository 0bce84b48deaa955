"""The Gymnasium environment (SPEC 1.7): spaces, observations, info, rendering, seeding."""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pydantic import ValidationError

import attentional
from attentional.errors import InputError
from attentional.viz.palette import AGENT_RGB
from attentional.world.config import WorldConfig
from attentional.world.env import GridWorldEnv
from attentional.world.grid import Gripper, Motor
from attentional.world.objects import ObservedClass
from tests.conftest import CORNER_B, OPEN_5X5, TERMINALS_ROW, WALLED_7X7, layout_of, mobj

STAY, N, NE, E, SE, S, SW, W, NW = (int(m) for m in Motor)
NONE, PICK, DROP = (int(g) for g in Gripper)
X = int(ObservedClass.OUTSIDE)

INFO_KEYS = {
    "collisions_mobj",
    "collided_ids",
    "collisions_sobj",
    "picked",
    "delivered",
    "touched_plus",
    "touched_minus",
    "charged",
    "recharge",
    "moved",
    "depleted",
    "depleted_need",
    "restored",
    "deliveries",
    "steps",
}


def make_env(text: str, objects: Any = (), render_mode: str | None = None, **config: Any) -> Any:
    return GridWorldEnv(
        layout=layout_of(text), moving=list(objects), config=config, render_mode=render_mode
    )


def same_observation(a: dict[str, Any], b: dict[str, Any]) -> bool:
    return a.keys() == b.keys() and all(np.array_equal(a[key], b[key]) for key in a)


def test_import_registers_the_env() -> None:
    assert attentional.ENV_ID == "attentional/GridWorld-v0"
    assert attentional.ENV_ID in gym.registry
    env = gym.make(attentional.ENV_ID, layout="fig2", moving=3)
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    assert len(env.unwrapped.moving_objects) == 3
    env.close()


@pytest.mark.parametrize(("connectivity", "nvec"), [(8, [9, 3]), (4, [5, 3])])
def test_action_space_follows_connectivity(connectivity: int, nvec: list[int]) -> None:
    env = make_env(OPEN_5X5, connectivity=connectivity)
    assert isinstance(env.action_space, gym.spaces.MultiDiscrete)
    assert env.action_space.nvec.tolist() == nvec


def test_observations_stay_in_the_observation_space() -> None:
    env = gym.make(attentional.ENV_ID, layout="fig2", moving=12)
    obs, _ = env.reset(seed=5)
    assert env.observation_space.contains(obs)
    env.action_space.seed(5)
    for _ in range(200):
        obs, reward, terminated, truncated, _ = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs)
        assert isinstance(reward, float)
        assert not terminated
        assert not truncated
    env.close()


def test_observation_reports_the_state() -> None:
    env = make_env(TERMINALS_ROW)  # A (1, 1), B (1, 2)
    obs, info = env.reset(seed=0)
    assert obs["position"].tolist() == [1, 1]
    assert obs["energy"].tolist() == [1000]
    assert int(obs["carrying"]) == 0
    assert int(obs["deliveries"]) == 0
    assert set(info) == INFO_KEYS
    obs, reward, _, _, info = env.step([E, PICK])
    assert obs["position"].tolist() == [1, 2]
    assert obs["energy"].tolist() == [999]
    assert int(obs["carrying"]) == 1
    assert info["picked"] is True
    obs, reward, _, _, info = env.step([STAY, DROP])
    assert reward == 20.0
    assert int(obs["carrying"]) == 0
    assert int(obs["deliveries"]) == 1
    assert info["delivered"] is True
    assert info["deliveries"] == 1
    assert info["steps"] == 2


def test_window_is_agent_centred_with_outside_beyond_the_border() -> None:
    # Agent at A (1, 1), sensor range 2: the window covers rows -1..3 and columns -1..3.
    env = make_env(WALLED_7X7, sensor_range=2)
    obs, _ = env.reset(seed=0)
    expected = [
        [X, X, X, X, X],
        [X, 0, 0, 0, 0],
        [X, 0, 4, 1, 0],  # A at the centre, the wall east of it
        [X, 0, 0, 0, 0],
        [X, 0, 0, 0, 2],  # the Obj+ at (3, 3)
    ]
    assert obs["window"].dtype == np.int8
    assert obs["window"].tolist() == expected


def test_window_at_the_bottom_right_corner() -> None:
    env = make_env(OPEN_5X5, sensor_range=1)
    env.reset(seed=0)
    world = env.world
    world.agent = (4, 4)  # C
    obs, _, _, _, _ = env.step([STAY, NONE])
    assert obs["window"].tolist() == [[0, 0, X], [0, 6, X], [X, X, X]]


def test_moving_objects_in_the_window_and_the_slots() -> None:
    # Two MObjs in range (ids 9 at (0, 3), 2 at (2, 0)), one out of range (id 5 at (6, 6)).
    objects = [mobj(9, (0, 3)), mobj(5, (6, 6)), mobj(2, (2, 0))]
    env = make_env(WALLED_7X7, objects, sensor_range=2, max_observed_mobjs=4)
    obs, _ = env.reset(seed=0)
    window = obs["window"]
    assert window[1, 4] == ObservedClass.MOBJ  # (0, 3) relative to the agent at (1, 1)
    assert window[3, 1] == ObservedClass.MOBJ  # (2, 0)
    assert obs["mobj_mask"].tolist() == [1, 1, 0, 0]
    # The slots are sorted by id (documented in GridWorldEnv).
    assert obs["mobj_ids"].tolist() == [2, 9, 0, 0]
    assert obs["mobj_positions"].tolist() == [[2, 0], [0, 3], [0, 0], [0, 0]]


def test_more_moving_objects_than_slots_are_cut() -> None:
    objects = [mobj(i, (0, 2 + i)) for i in range(3)]
    env = make_env(WALLED_7X7, objects, max_observed_mobjs=2)
    obs, _ = env.reset(seed=0)
    assert obs["mobj_mask"].tolist() == [1, 1]
    assert obs["mobj_ids"].tolist() == [0, 1]
    assert (obs["window"] == ObservedClass.MOBJ).sum() == 3  # the window still shows all


def test_spent_obj_plus_is_shown_free_until_it_regenerates() -> None:
    # A (1, 1) -> SE (2, 2) -> SE onto the Obj+ (3, 3) in step 2, regen 3: it is empty in
    # steps 3, 4, 5 and collectable from step 6 on, so it shows as FREE after steps 2..4.
    env = make_env(WALLED_7X7, sensor_range=2, plus_regen_steps=3)
    obs, _ = env.reset(seed=0)
    assert obs["window"][4, 4] == ObservedClass.PLUS
    env.step([SE, NONE])
    obs, reward, _, _, info = env.step([SE, NONE])
    assert info["touched_plus"] and reward == 1.0
    assert obs["window"][2, 2] == ObservedClass.FREE  # under the agent
    obs, *_ = env.step([N, NONE])  # step 3, agent at (2, 3): the Obj+ is at window (3, 2)
    assert obs["window"][3, 2] == ObservedClass.FREE
    obs, *_ = env.step([STAY, NONE])  # step 4
    assert obs["window"][3, 2] == ObservedClass.FREE
    obs, reward, _, _, info = env.step([S, NONE])  # step 5: shown FREE, so nothing
    assert not info["touched_plus"] and reward == 0.0
    assert obs["window"][2, 2] == ObservedClass.PLUS  # charged again for step 6
    env.step([N, NONE])  # step 6
    _, reward, _, _, info = env.step([S, NONE])  # step 7
    assert info["touched_plus"] and reward == 1.0


def test_info_carries_the_events() -> None:
    objects = [mobj(3, (2, 4), (2, 3))]
    env = make_env(OPEN_5X5, objects)
    env.reset(seed=0)
    env.world.agent = (2, 2)
    _, reward, _, _, info = env.step([E, NONE])
    assert set(info) == INFO_KEYS
    assert info["collisions_mobj"] == 1
    assert info["collided_ids"] == (3,)
    assert info["collisions_sobj"] == 0
    assert info["moved"] is False
    assert reward == -10.0
    env.world.agent = (0, 2)
    _, reward, _, _, info = env.step([N, NONE])
    assert info["collisions_sobj"] == 1
    assert info["collisions_mobj"] == 0
    assert reward == -5.0


def test_delivery_and_bump_through_the_env() -> None:
    env = make_env(CORNER_B)  # B in the top-left corner
    env.reset(seed=0)
    env.world.agent, env.world.carrying = (0, 0), True
    obs, reward, terminated, _, info = env.step([NW, DROP])
    assert reward == 15.0
    assert (info["delivered"], info["collisions_sobj"], info["deliveries"]) == (True, 1, 1)
    assert obs["position"].tolist() == [0, 0]
    assert obs["energy"].tolist() == [999]
    assert not terminated


def test_recharge_in_info() -> None:
    env = make_env(OPEN_5X5)
    env.reset(seed=0)
    env.world.agent, env.world.energy = (4, 4), 500
    _, reward, _, _, info = env.step([STAY, NONE])
    assert (info["charged"], info["recharge"], reward) == (100, True, 10.0)
    _, reward, _, _, info = env.step([STAY, NONE])
    assert (info["charged"], info["recharge"], reward) == (100, False, 0.0)


def test_truncation_at_max_steps() -> None:
    env = make_env(OPEN_5X5, max_steps=3)
    env.reset(seed=0)
    flags = [env.step([STAY, NONE])[2:4] for _ in range(3)]
    assert flags == [(False, False), (False, False), (False, True)]


def test_success_after_transport_commands_deliveries() -> None:
    env = make_env(TERMINALS_ROW, transport_commands=2)  # A (1, 1) next to B (1, 2)
    env.reset(seed=0)
    steps = [([E, PICK], 0.0, False), ([W, DROP], 20.0, False), ([E, PICK], 0.0, False),
             ([STAY, DROP], 20.0, True)]
    for action, reward, terminated in steps:
        _, got_reward, got_terminated, truncated, info = env.step(action)
        assert (got_reward, got_terminated, truncated) == (reward, terminated, False)
    assert info["deliveries"] == 2


def test_depletion_terminates() -> None:
    env = make_env(WALLED_7X7)
    env.reset(seed=0)
    env.world.agent, env.world.energy = (5, 3), 5
    obs, reward, terminated, truncated, info = env.step([N, NONE])  # onto Obj-
    assert obs["energy"].tolist() == [0]
    assert (reward, terminated, truncated, info["depleted"]) == (-1.0, True, False, True)


def test_depletion_on_the_last_step_is_termination_not_truncation() -> None:
    env = make_env(OPEN_5X5, max_steps=1)
    env.reset(seed=0)
    env.world.agent, env.world.energy = (2, 2), 1
    _, _, terminated, truncated, _ = env.step([E, NONE])
    assert (terminated, truncated) == (True, False)


def registered(text: str, render_mode: str | None = None, **kwargs: Any) -> Any:
    """The env as ``gymnasium.make`` builds it (with viz's renderer for ``render_mode``)."""
    return gym.make(
        attentional.ENV_ID, layout=layout_of(text), moving=[], render_mode=render_mode, **kwargs
    ).unwrapped


def test_render_ansi_and_rgb() -> None:
    env = registered(WALLED_7X7, render_mode="ansi")
    env.reset(seed=0)
    frame = env.render()
    assert isinstance(frame, str)
    # Column numbers, the grid, a status line and the legend of glyphs.
    assert len(frame.splitlines()) == 1 + 7 + 1 + 1
    assert "energy 1000" in frame
    env = registered(WALLED_7X7, render_mode="rgb_array")
    env.reset(seed=0)
    image = env.render()
    assert isinstance(image, np.ndarray)
    assert image.dtype == np.uint8
    assert image.ndim == 3 and image.shape[2] == 3
    assert image.shape[1] == 7 * 12
    assert image.shape[0] > 7 * 12  # the energy bar below the grid
    # The agent at (1, 1) is drawn at the centre of its 12-pixel cell.
    assert tuple(image[1 * 12 + 6, 1 * 12 + 6]) == AGENT_RGB


def test_render_without_mode_returns_none() -> None:
    env = make_env(OPEN_5X5)
    env.reset(seed=0)
    assert env.render() is None


def test_unknown_render_mode_is_an_input_error() -> None:
    with pytest.raises(InputError, match="unknown render mode 'human'"):
        make_env(OPEN_5X5, render_mode="human")


def test_the_env_draws_with_the_renderer_it_is_given() -> None:
    drawn: list[tuple[int, int]] = []

    def renderer(world: Any) -> str:
        drawn.append(world.agent)
        return f"agent at {world.agent}"

    env = GridWorldEnv(layout=layout_of(OPEN_5X5), moving=[], render_mode="ansi", renderer=renderer)
    env.reset(seed=0)
    assert env.render() == "agent at (0, 0)"
    assert drawn == [(0, 0)]
    # gymnasium.make passes a renderer through, in place of viz's.
    env = registered(OPEN_5X5, render_mode="ansi", renderer=renderer)
    env.reset(seed=0)
    assert env.render() == "agent at (0, 0)"


def test_a_render_mode_without_a_renderer_is_an_input_error() -> None:
    with pytest.raises(InputError, match="give a renderer with a render mode"):
        GridWorldEnv(layout=layout_of(OPEN_5X5), render_mode="ansi")
    with pytest.raises(InputError, match="a renderer needs a render mode"):
        GridWorldEnv(layout=layout_of(OPEN_5X5), renderer=lambda world: "")


def test_reset_with_a_seed_is_reproducible() -> None:
    env = gym.make(attentional.ENV_ID, layout="fig2", config={"erratic_fraction": 1.0})
    rng = np.random.default_rng(0)
    actions = rng.integers(0, [9, 3], size=(100, 2))

    def rollout(seed: int) -> tuple[list[dict[str, Any]], Any]:
        obs, _ = env.reset(seed=seed)
        stream = [obs]
        for action in actions:
            stream.append(env.step(action)[0])
        return stream, env.unwrapped.moving_objects

    first, objects_first = rollout(11)
    second, objects_second = rollout(11)
    assert objects_first == objects_second
    assert all(same_observation(a, b) for a, b in zip(first, second, strict=True))
    _, objects_other = rollout(12)
    assert objects_other != objects_first


@pytest.mark.parametrize("render_mode", [None, "ansi", "rgb_array"])
@pytest.mark.parametrize("connectivity", [4, 8])
def test_check_env_passes_on_fig2(render_mode: str | None, connectivity: int) -> None:
    env = gym.make(
        attentional.ENV_ID, layout="fig2", render_mode=render_mode,
        config={"connectivity": connectivity},
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    env.close()


def test_config_checks_the_generated_count_range() -> None:
    with pytest.raises(ValidationError, match="moving_count_min"):
        WorldConfig(moving_count_min=9, moving_count_max=3)
    env = make_env(OPEN_5X5, moving_count_min=2, moving_count_max=2)
    assert env.config.moving_count_max == 2


def test_step_before_reset_is_an_error() -> None:
    env = make_env(OPEN_5X5)
    with pytest.raises(RuntimeError, match="reset"):
        env.step([STAY, NONE])


def test_action_outside_the_space_is_an_error() -> None:
    env = make_env(OPEN_5X5, connectivity=4)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="outside"):
        env.step([5, 0])
    with pytest.raises(ValueError, match="outside"):
        env.step([0, 3])


def test_moving_objects_through_walls_are_refused() -> None:
    with pytest.raises(InputError, match="goes through a wall"):
        make_env(WALLED_7X7, [mobj(0, (1, 3), (1, 2))])


def test_moving_object_ids_must_fit_the_observation() -> None:
    with pytest.raises(InputError, match="ids are 0 to 2147483647"):
        make_env(WALLED_7X7, [mobj(2**31, (0, 3))])


def test_layout_is_an_attribute() -> None:
    env = gym.make(attentional.ENV_ID, layout="fig2", moving=0)
    assert env.unwrapped.layout.shape == (30, 50)
    assert env.unwrapped.layout.name == "fig2"


def test_map_file_and_scenario_file(tmp_path: Path) -> None:
    layout_file = tmp_path / "tiny.txt"
    layout_file.write_text(OPEN_5X5)
    env = gym.make(attentional.ENV_ID, layout=str(layout_file), moving=0)
    obs, _ = env.reset(seed=0)
    assert obs["position"].tolist() == [0, 0]
    scenario = tmp_path / "tiny.toml"
    scenario.write_text(
        'layout = "tiny.txt"\n\n[[moving]]\nkind = "patrol"\nstart = [2, 1]\nend = [2, 3]\n'
        "phase = 1\n"
    )
    env = gym.make(attentional.ENV_ID, scenario=str(scenario))
    env.reset(seed=0)
    objects = env.unwrapped.moving_objects
    assert len(objects) == 1
    assert objects[0].path == ((2, 1), (2, 2), (2, 3), (2, 2))
    assert env.unwrapped.world.mobj_cells == [(2, 2)]


def test_moving_objects_with_duplicate_ids_are_refused():
    import pytest

    from attentional.errors import InputError
    from attentional.world.env import GridWorldEnv
    from attentional.world.moving import MovingObject

    cell = (2, 25)
    with pytest.raises(InputError, match="moving object 3: duplicate id"):
        GridWorldEnv(layout="fig2", moving=[MovingObject(3, (cell,)), MovingObject(3, (cell,))])


def test_reset_options_start_the_agent_elsewhere():
    import pytest

    from attentional.world.env import GridWorldEnv

    env = GridWorldEnv(layout="fig2", moving=0)
    obs, _ = env.reset(seed=0, options={"agent": [10, 3], "energy": 575, "carrying": True})
    assert obs["position"].tolist() == [10, 3]
    assert obs["energy"].tolist() == [575]
    assert int(obs["carrying"]) == 1
    obs, _ = env.reset(seed=0)
    assert obs["energy"].tolist() == [1000]
    for bad in ({"agent": [9, 6]}, {"energy": 0}, {"energy": 1001}, {"speed": 2}):
        with pytest.raises(ValueError):
            env.reset(seed=0, options=bad)
