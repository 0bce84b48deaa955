"""The value maps of the needs beside energy (``world.needs``): each need's boundary map and
the goto map to its station, by hand, in every list of a layout's maps, and in their files."""

from __future__ import annotations

import json

import numpy as np
import pytest

from attentional.cli import main
from attentional.errors import InputError
from attentional.learning.config import TrainingConfig
from attentional.learning.files import load_value_map, value_map_paths
from attentional.learning.levels import load_level
from attentional.learning.subproblems import build_subproblem, goal_names, goal_target
from attentional.learning.training import exact_value_maps
from attentional.learning.value_iteration import exact_q
from attentional.world.config import NeedConfig, WorldConfig
from attentional.world.layout import parse_layout
from attentional.world.objects import CHARGE_REWARD

BAY = """\
A.#..W
..#...
......
.-....
C.#..B
"""
"""A (0, 0), W (0, 5), C (4, 0), B (4, 5); walls (0, 2), (1, 2), (4, 2); Obj- (3, 1)."""
WATER = NeedConfig(name="water", station="W", capacity=5, step_cost=1, move_cost=1, reward=7.0)
WORLD = WorldConfig(needs=(WATER,))
ONE_NEED = ["goto_A", "goto_B", "goto_C", "avoid_mobj", "avoid_sobj", "avoid_minus", "energy"]


@pytest.fixture(scope="module")
def bay():
    return parse_layout(BAY, "<bay>", name="bay")


def test_a_need_adds_its_goto_map_and_its_boundary_map_to_the_list(bay):
    assert goal_names(bay) == ONE_NEED
    assert goal_names(bay, WorldConfig()) == ONE_NEED
    assert goal_names(bay, WORLD) == [*ONE_NEED[:3], "goto_W", *ONE_NEED[3:], "water"]
    assert goal_target("goto_W", bay) == (0, 5)


def test_a_need_named_like_another_map_is_refused_in_one_line(bay):
    joint = WorldConfig(needs=(WATER.model_copy(update={"name": "joint"}),))
    with pytest.raises(InputError, match=r"world.needs\[0\].name: 'joint' is the name of"):
        goal_names(bay, joint)


def test_the_boundary_map_of_a_need_by_hand():
    """Capacity 5, 2 a step (step_cost 1 + move_cost 1): from L to max(L - 2, 0)."""
    problem = build_subproblem("water", parse_layout(BAY), TrainingConfig(), WORLD)
    assert (problem.num_states, problem.num_actions, problem.encoding) == (6, 1, "level")
    assert problem.next_state[:, 0, 0].tolist() == [0, 0, 0, 1, 2, 3]
    # (L - 2.5) / 2.5 a step, and -10 more on the step that ends at 0 (from 1 and 2).
    assert problem.reward[:, 0, 0].tolist() == pytest.approx([0.0, -10.6, -10.2, 0.2, 0.6, 1.0])
    assert problem.is_terminal[:, 0, 0].tolist() == [True, True, True, False, False, False]
    assert problem.start_states.tolist() == [1, 2, 3, 4, 5]
    assert problem.episode_cap == TrainingConfig().energy_episode_cap
    # V(1) = -10.6, V(2) = -10.2, V(3) = 0.2 + 0.9 V(1), V(4) = 0.6 + 0.9 V(2), V(5) = 1 + 0.9 V(3).
    q = exact_q(problem, TrainingConfig())
    assert q[1:, 0].tolist() == pytest.approx([-10.6, -10.2, -9.34, -8.58, -7.406])


def test_the_goto_map_to_a_station_earns_the_needs_reward(bay):
    goto_w = build_subproblem("goto_W", bay, TrainingConfig(), WORLD)
    goto_c = build_subproblem("goto_C", bay, TrainingConfig(), WORLD)
    w = bay.station("W")
    target = w[0] * bay.num_cols + w[1]
    entering = goto_w.next_state[:, :, 0] == target
    entering[target] = False  # the target itself is absorbing
    assert set(goto_w.reward[:, :, 0][entering].tolist()) == {7.0}
    assert goto_w.is_terminal[:, :, 0][entering].all()
    assert goto_w.target == w and goto_c.reward.max() == CHARGE_REWARD
    # Without the need in the world, there is no goto_W map.
    with pytest.raises(ValueError, match="unknown value map 'goto_W'"):
        build_subproblem("goto_W", bay, TrainingConfig(), WorldConfig())


def test_exact_maps_of_a_world_with_a_need_hold_its_maps_and_leave_the_others_alone(bay):
    alone = exact_value_maps(bay)
    both = exact_value_maps(bay, world=WORLD)
    assert list(both) == goal_names(bay, WORLD)
    for name, q in alone.items():
        assert np.array_equal(both[name], q), name
    assert both["water"].shape == (6, 1) and both["goto_W"].shape == (30, 9)


def _train(tmp_path, *extra: str) -> int:
    layout = tmp_path / "bay.txt"
    layout.write_text(BAY)
    config = tmp_path / "needs.toml"
    config.write_text(
        "[world]\nneeds = [{name = 'water', station = 'W', capacity = 5, step_cost = 1,"
        " move_cost = 1, reward = 7.0}]\n"
    )
    return main(
        ["train", "--layout", str(layout), "--config", str(config), "--out", str(tmp_path / "maps"),
         *extra]
    )  # fmt: skip


def test_train_writes_the_needs_maps_with_their_need_in_the_sidecar(tmp_path, bay):
    assert _train(tmp_path, "--exact") == 0
    out = tmp_path / "maps"
    for goal in goal_names(bay, WORLD):
        assert value_map_paths(out, goal, "exact")[0].exists(), goal
    sidecar = json.loads((out / "water-exact.json").read_text())
    assert sidecar["need"] == WATER.model_dump(mode="json") and sidecar["encoding"] == "level"
    assert "need" not in json.loads((out / "goto_C-exact.json").read_text())
    assert load_value_map(out / "goto_W-exact.npz").need == WATER.model_dump(mode="json")
    loaded = load_level(out, bay, "exact", world=WORLD)
    assert list(loaded) == goal_names(bay, WORLD)
    assert np.array_equal(loaded["water"].q, exact_value_maps(bay, world=WORLD)["water"])
    # A world whose water holds more is refused the map made for 5 units, in one line.
    bigger = WorldConfig(needs=(WATER.model_copy(update={"capacity": 9}),))
    with pytest.raises(InputError, match=r"capacity = 5, but world.needs\[0\].capacity is 9"):
        load_level(out, bay, "exact", world=bigger)
    # The goto map does not depend on the capacity: asked alone, it loads.
    assert load_level(out, bay, "exact", goals=["goto_W"], world=bigger)["goto_W"].need


def test_train_refuses_a_layout_without_the_needs_station(tmp_path, capsys):
    (tmp_path / "bay.txt").write_text(BAY.replace("W", "."))
    config = tmp_path / "needs.toml"
    config.write_text("[world]\nneeds = [{name = 'water', station = 'W'}]\n")
    layout = str(tmp_path / "bay.txt")
    code = main(
        ["train", "--layout", layout, "--config", str(config), "--out", str(tmp_path / "m")]
    )
    assert code == 2
    err = capsys.readouterr().err
    assert "world.needs[0] has its station at W, and the layout has no W" in err
    assert len(err.strip().splitlines()) == 1


def test_value_maps_show_judges_a_goto_map_to_a_station(tmp_path, capsys):
    assert _train(tmp_path, "--exact", "--value-maps", "goto_W") == 0
    capsys.readouterr()
    path = tmp_path / "maps" / "goto_W-exact.npz"
    assert main(["value-maps", "show", str(path), "--layout", str(tmp_path / "bay.txt")]) == 0
    assert "greedy success 1.0000" in capsys.readouterr().out


def test_train_joint_counts_the_needs_bins_in_its_plan(tmp_path, capsys):
    """(30 cells + C and W) x 2 x 20 x 20 states; the energy's at most 3 outcomes (a charging
    bump on C from 550..599 ends in bin 12 or 13, and 580 splits those that earn the +10) times
    the water's 1 (its 5 units in bins of ceil(5 / 20) = 1: a step leads to one bin)."""
    assert _train(tmp_path, "--joint", "--exact", "--dry-run") == 0
    assert "  joint: 25,600 states x 27 actions x 3 outcomes;" in capsys.readouterr().out
