"""The joint policy's tables (SPEC 5): the same kernel, its budgets, files like every value map."""

from __future__ import annotations

import json

import numpy as np
import pytest

from attentional.errors import InputError
from attentional.learning.config import TrainingConfig
from attentional.learning.files import load_value_map, save_value_map
from attentional.learning.joint import JOINT, JointConfig
from attentional.learning.joint_files import joint_level, load_joint_table, save_joint_tables
from attentional.learning.joint_space import joint_state
from attentional.learning.joint_training import (
    exact_joint_map,
    exact_joint_table,
    joint_problem,
    joint_value_maps,
    learned_joint_maps,
    learned_joint_table,
)
from attentional.learning.levels import load_level
from attentional.learning.qlearning import q_learning
from attentional.learning.training import ExactValueMapCache, learner_rng
from attentional.world.config import WorldConfig
from tests.learning.conftest import TINY_5X5, layout_of

# TINY_5X5 has 7 value maps (3 goto, 3 avoid, energy): with 1000 iterations each, the
# joint's budgets are 7000 and (multiples 1 and 3) 21000.
TRAINING = TrainingConfig(iterations=1000)
CONFIG = JointConfig(budget_multiples=(1, 3))
WORLD = WorldConfig()


@pytest.fixture(scope="module")
def tiny():
    return layout_of(TINY_5X5, "tiny")


def test_the_value_maps_kernel_and_its_twin_train_it_alike(tiny):
    problem = joint_problem(tiny, WORLD, CONFIG)
    settings = TRAINING.model_copy(update={"gamma": CONFIG.gamma})
    fast = q_learning(problem, settings, learner_rng(0, JOINT), checkpoints=[3000])
    slow = q_learning(problem, settings, learner_rng(0, JOINT), checkpoints=[3000], reference=True)
    assert np.array_equal(fast[3000], slow[3000])
    assert np.count_nonzero(fast[3000]) > 100


def test_learned_tables_at_each_budget_carry_their_settings(tiny, tmp_path):
    maps = learned_joint_maps(tiny, TRAINING, WORLD, seed=4, config=CONFIG)
    assert [m.iterations for m in maps] == [7000, 21000]
    first = maps[0]
    assert (first.goal, first.encoding, first.method, first.seed) == (
        JOINT,
        "joint",
        "q_learning",
        4,
    )
    assert (first.alpha, first.gamma, first.epsilon) == (0.1, 0.99, 0.1)
    assert first.training["gamma"] == 0.99 and first.training["joint"]["episode_cap"] == 50
    # One run gives both budgets: the 7000 table is the start of the 21000 one.
    alone = learned_joint_maps(tiny, TRAINING, WORLD, seed=4, config=CONFIG, checkpoints=(7000,))
    assert np.array_equal(alone[0].q, first.q)
    path = save_value_map(first, tmp_path)
    assert path.name == "joint-7000.npz" and (tmp_path / "joint-7000.json").exists()
    loaded = load_value_map(path, layout=tiny, goal=JOINT)
    assert np.array_equal(loaded.q, first.q) and loaded.training == first.training
    assert np.array_equal(load_level(tmp_path, tiny, 7000, goals=[JOINT])[JOINT].q, first.q)


def test_files_of_another_layout_or_value_map_are_refused(tiny, tmp_path):
    path = save_value_map(exact_joint_map(tiny, TRAINING, WORLD, CONFIG), tmp_path)
    assert path.name == "joint-exact.npz"
    other = layout_of(TINY_5X5.replace("-", "."), "tiny")
    with pytest.raises(InputError, match="made for layout 'tiny'"):
        load_value_map(path, layout=other)
    with pytest.raises(InputError, match="is the map of 'joint', not of 'goto_B'"):
        load_value_map(path, layout=tiny, goal="goto_B")
    sidecar = tmp_path / "joint-exact.json"
    data = json.loads(sidecar.read_text())
    data["num_states"] += 1
    sidecar.write_text(json.dumps(data))
    with pytest.raises(InputError, match="its sidecar says"):
        load_value_map(path, layout=tiny)


def test_the_exact_table_is_its_mdps_fixed_point(tiny):
    problem = joint_problem(tiny, WORLD, CONFIG)
    q = exact_joint_map(tiny, TRAINING, WORLD, CONFIG).q
    value = q.max(axis=1)
    bootstrap = np.where(problem.is_terminal, 0.0, CONFIG.gamma * value[problem.next_state])
    backup = np.sum(problem.probability * (problem.reward + bootstrap), axis=2)
    assert np.max(np.abs(backup - q)) < 1e-9
    # DROP at B with the item at full energy: +20 now, then the empty robot's value.
    carrying = joint_state(tiny.terminal_b, True, 1000, False, tiny, CONFIG)
    empty = joint_state(tiny.terminal_b, False, 1000, False, tiny, CONFIG)
    assert q[carrying, 2] == pytest.approx(20 + CONFIG.gamma * value[empty])


def test_joint_value_maps_writes_then_reads_a_seeds_folder(tiny, tmp_path):
    made = joint_value_maps(tiny, TRAINING, WORLD, seed=2, config=CONFIG, directory=tmp_path)
    assert list(made) == [7000, 21000, "exact"]
    names = sorted(path.name for path in tmp_path.glob("*.npz"))
    assert names == ["joint-21000.npz", "joint-7000.npz", "joint-exact.npz"]
    again = joint_value_maps(tiny, TRAINING, WORLD, seed=2, config=CONFIG, directory=tmp_path)
    assert all(np.array_equal(made[level], again[level]) for level in made)
    in_memory = joint_value_maps(tiny, TRAINING, WORLD, seed=2, config=CONFIG)
    assert all(np.array_equal(made[level], in_memory[level]) for level in made)
    with pytest.raises(InputError, match="trained with seed 2, not 3"):
        joint_value_maps(tiny, TRAINING, WORLD, seed=3, config=CONFIG, directory=tmp_path)
    other = CONFIG.model_copy(update={"episode_cap": 20})
    with pytest.raises(InputError, match=r"other joint settings \(episode_cap\)"):
        joint_value_maps(tiny, TRAINING, WORLD, seed=2, config=other, directory=tmp_path)


def test_the_exact_table_is_solved_once_per_cache_and_equals_the_exact_map(tiny):
    cache = ExactValueMapCache()
    first = exact_joint_table(tiny, TRAINING, WORLD, cache, CONFIG)
    assert len(cache.maps) == 1
    assert exact_joint_table(tiny, TRAINING, WORLD, cache, CONFIG) is first
    assert np.array_equal(first, exact_joint_map(tiny, TRAINING, WORLD, CONFIG).q)
    other = WorldConfig(max_energy=900)
    exact_joint_table(tiny, TRAINING, other, cache, CONFIG)
    assert len(cache.maps) == 2  # another world, another table
    assert np.array_equal(exact_joint_table(tiny, TRAINING, WORLD, None, CONFIG), first)


def test_the_learned_table_gets_the_separate_maps_total(tiny):
    table = learned_joint_table(tiny, TRAINING, WORLD, seed=4, config=CONFIG)
    (expected,) = learned_joint_maps(tiny, TRAINING, WORLD, 4, CONFIG, checkpoints=(7000,))
    assert np.array_equal(table, expected.q)


def test_a_folder_joint_table_goes_with_the_separate_maps_level(tiny, tmp_path):
    assert joint_level(tiny, 1000) == 7000 and joint_level(tiny, "exact") == "exact"
    training = TrainingConfig(iterations=1000, snapshots=(250, 500))
    made = save_joint_tables(tmp_path, tiny, training, WORLD, seed=4, config=CONFIG)
    # The separate maps' levels 250, 500 and 1000: 7x each for the joint, from one run.
    assert [m.iterations for m in made] == [1750, 3500, 7000]
    assert np.array_equal(made[-1].q, learned_joint_table(tiny, training, WORLD, 4, CONFIG))
    assert np.array_equal(load_joint_table(tmp_path, tiny, 1000, CONFIG), made[-1].q)
    with pytest.raises(InputError, match="other joint settings"):
        load_joint_table(tmp_path, tiny, 1000, JointConfig(episode_cap=7))
    with pytest.raises(InputError, match=r"joint-exact\.npz: no joint table for level exact"):
        load_joint_table(tmp_path, tiny, "exact", CONFIG)
