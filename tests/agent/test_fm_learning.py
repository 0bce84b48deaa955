"""The modes of ``agent.fm_learning`` (SPEC 3.5): which transitions each learns, and how many."""

from __future__ import annotations

from collections.abc import Sequence
from typing import get_args

import gymnasium as gym
import numpy as np
import pytest

from attentional import ENV_ID
from attentional.agent.config import AgentConfig, FmLearning
from attentional.agent.fm_learning import (
    MODES,
    LearningCounts,
    StepTransitions,
    Transition,
    learn_far,
    learn_novelty,
    learn_random,
    learn_uniform,
    paced,
    select,
)
from attentional.agent.observer import Observer
from attentional.attentional_agent import AttentionalAgent
from attentional.errors import InputError
from attentional.sessions.config import load_config
from attentional.sessions.session import run_session
from attentional.world.grid import Cell
from attentional.world.moving import MovingObject, patrol_path
from tests.agent.conftest import CROSSING, layout_of, value_maps_of
from tests.agent.test_forward_models import AT_THE_EDGE, _observation, _observer

S, N, STAY = (1, 0), (-1, 0), (0, 0)


def _t(object_id: int, in_range: bool, novelty: float = 0.0) -> Transition:
    return Transition(object_id, (object_id, 0), S, S, novelty, in_range)


def _step(
    near: Sequence[Transition],
    far: Sequence[Transition],
    before: LearningCounts | None = None,
    seed: int = 0,
    threshold: float = 0.0,
) -> StepTransitions:
    counts = before if before is not None else LearningCounts()
    return StepTransitions(list(near), list(far), counts, np.random.default_rng(seed), threshold)


def test_every_mode_has_its_function() -> None:
    assert tuple(MODES) == get_args(FmLearning)
    for function in MODES.values():
        assert function.__doc__ and len(function.__doc__.split()) > 8


# --- the rules, on transitions made by hand ----------------------------------------------------

NEAR = [_t(1, True), _t(2, True)]
FAR = [_t(3, False), _t(4, False), _t(5, False)]


@pytest.mark.parametrize(
    ("mode", "learned"),
    [("attention", [1, 2]), ("everything", [1, 2, 3, 4, 5]), ("none", [])],
)
def test_the_modes_without_draws(mode: FmLearning, learned: list[int]) -> None:
    chosen = MODES[mode](_step(NEAR, FAR))
    assert [t.object_id for t in chosen] == learned


def test_random_is_attentions_count_of_the_step_drawn_from_all() -> None:
    # Two in range: two of the five, without replacement, in the order of the pool.
    chosen = learn_random(_step(NEAR, FAR, seed=4))
    drawn = sorted(np.random.default_rng(4).choice(5, size=2, replace=False).tolist())
    assert [t.object_id for t in chosen] == [drawn[0] + 1, drawn[1] + 1]
    assert learn_random(_step([], FAR)) == []  # nothing in range: nothing learned
    assert learn_random(_step(NEAR, [])) == NEAR  # no other: no draw


def test_the_paced_modes_learn_nothing_before_attentions_first() -> None:
    before = LearningCounts(in_range=0, far=7)
    assert learn_uniform(_step(NEAR, FAR, before)) == []
    assert learn_far(_step(NEAR, FAR, before)) == []


def test_the_paced_modes_learn_all_in_sight_until_they_have_learned() -> None:
    before = LearningCounts(in_range=1, far=6, learned=0)  # chance 1 while none learned
    assert learn_uniform(_step(NEAR, FAR, before)) == NEAR + FAR
    assert learn_far(_step(NEAR, FAR, before)) == FAR


@pytest.mark.parametrize(
    ("before", "pool_seen", "chance"),
    [
        # a = 4 in range seen, s = 16 in sight, l = 4 learned: (4 / 16) (4 / 4) = 0.25.
        (LearningCounts(in_range=4, far=12, learned=4), 16, 0.25),
        # Behind attention's count (l = 2 < a = 4): (4 / 16) (4 / 2) = 0.5.
        (LearningCounts(in_range=4, far=12, learned=2), 16, 0.5),
        # Ahead of it (l = 8): (4 / 16) (4 / 8) = 0.125.
        (LearningCounts(in_range=4, far=12, learned=8), 16, 0.125),
        # Of a pool seen less than attention's count: a chance of 1.
        (LearningCounts(in_range=4, far=2, learned=3), 2, 1.0),
    ],
)
def test_the_chance_of_a_paced_mode(before: LearningCounts, pool_seen: int, chance: float) -> None:
    pool = [_t(i, i % 2 == 0) for i in range(10)]
    chosen = paced(_step([], [], before, seed=7), pool, pool_seen)
    draws = np.random.default_rng(7).random(10)
    expected = list(range(10)) if chance == 1.0 else np.flatnonzero(draws < chance).tolist()
    assert [t.object_id for t in chosen] == expected


def test_far_never_learns_a_transition_in_range() -> None:
    for seed in range(20):
        before = LearningCounts(in_range=5, far=20, learned=5)
        chosen = learn_far(_step(NEAR, FAR, before, seed=seed))
        assert all(not t.in_range for t in chosen)


@pytest.mark.parametrize(
    ("threshold", "learned"),
    [(0.0, [2, 3, 4, 5]), (0.25, [2, 3, 4, 5]), (0.5, [3, 5]), (0.99, [3, 5])],
)
def test_novelty_learns_what_is_above_its_threshold(threshold: float, learned: list[int]) -> None:
    near = [_t(1, True, 0.0), _t(2, True, 0.5), _t(3, True, 1.0)]
    far = [_t(4, False, 0.5), _t(5, False, 1.0), _t(6, False, 0.0)]
    chosen = learn_novelty(_step(near, far, threshold=threshold))
    assert [t.object_id for t in chosen] == learned


def test_select_counts_what_was_seen_and_learned() -> None:
    counts = LearningCounts()
    rng = np.random.default_rng(0)
    select("everything", NEAR, FAR, counts, rng, 0.0)
    assert counts == LearningCounts(in_range=2, far=3, learned=5, learned_in_range=2)
    select("far", NEAR, FAR, counts, rng, 0.0)  # before: a = 2, s = 3, l = 5: chance 4/15
    assert (counts.in_range, counts.far, counts.learned_in_range) == (4, 6, 2)


# --- the Observer: a robot on the open field, objects walking by it ----------------------------

TURNING = patrol_path((5, 2), (5, 6))
"""Row 5, columns 2..6 and back: always in range; turns at observations 4 and 8 (+ 8k)."""

PAUSING: list[Cell] = [(row, 9) for row in (1, 2, 3, 3, 4, 5, 6, 7, 6, 5, 4, 3, 2, 1, 2, 3, 4)]
"""Column 9, out of range, in sight: it pauses at row 3 (observations 2-3), turns at row 7
(observation 7) and row 1 (observation 13)."""


def _run(learning: FmLearning, threshold: float = 0.0, seed: int = 0) -> Observer:
    """The 17 observations 0..16 of TURNING (object 1) and PAUSING (object 2)."""
    observer = _observer(learning, seed=seed)
    observer.novelty_threshold = threshold
    for t, cell in enumerate(PAUSING):
        observer.observe(_observation({1: TURNING[t % len(TURNING)], 2: cell}))
    return observer


def _learned(observer: Observer) -> tuple[int, int]:
    return observer.models.model(1).num_transitions, observer.models.model(2).num_transitions


@pytest.mark.parametrize(
    ("learning", "threshold", "counts"),
    [
        # Observations 2..16 complete a transition of each object: 15 in range, 15 not.
        ("attention", 0.0, (15, 0)),
        ("everything", 0.0, (15, 15)),
        ("none", 0.0, (0, 0)),
        # far: chance (a / f) (a / l) = (k / k) (k / (k - 1)) >= 1 at observation 2 + k for
        # k >= 1, and nothing at observation 2 (before attention's first): 14, of object 2.
        ("far", 0.0, (0, 14)),
        # novelty, above 0: object 1's turns (observations 5 and 9, 2 cells off; learned,
        # the later turns are right); object 2's pause (3: predicted on, 1 cell off), its
        # start again (4: predicted to stay, 1 off), its turns (8 and 14, 2 off), and at 16
        # the key (row 3, south) learned at 3 as a pause, now predicting a stay: 1 off.
        ("novelty", 0.0, (2, 5)),
        # Above 0.5, only the transitions 2 cells off: the turns. The pause is never
        # learned, so at 16 the key still predicts constant velocity, right.
        ("novelty", 0.5, (2, 2)),
        ("novelty", 0.99, (2, 2)),
    ],
)
def test_what_each_mode_learns_of_two_objects(
    learning: FmLearning, threshold: float, counts: tuple[int, int]
) -> None:
    observer = _run(learning, threshold)
    assert _learned(observer) == counts
    assert observer.counts.in_range == 15 and observer.counts.far == 15
    assert observer.counts.learned == sum(counts)
    assert observer.counts.learned_in_range == counts[0]


def test_a_higher_novelty_threshold_never_learns_more() -> None:
    learned = [_run("novelty", threshold).counts.learned for threshold in (0.0, 0.3, 0.5, 0.9)]
    assert learned == sorted(learned, reverse=True)
    assert learned[0] > learned[-1]


def test_uniform_learns_both_objects_from_attentions_first() -> None:
    observer = _observer("uniform")
    for t in range(4):  # observations 0..3: at 3, a = 1, l = 0: chance 1, both learned
        observer.observe(_observation({1: TURNING[t], 2: AT_THE_EDGE[t]}))
    assert _learned(observer) == (1, 1)


@pytest.mark.parametrize("learning", ["uniform", "far"])
def test_the_paced_modes_keep_to_attentions_count(learning: FmLearning) -> None:
    # 400 observations of one object in range and three out of it: attention learns 398.
    paths = {1: TURNING, 2: AT_THE_EDGE, 3: patrol_path((0, 1), (0, 8)), 4: [(8, 9), (8, 8)]}
    for seed in range(3):
        observer = _observer(learning, seed=seed)
        for t in range(400):
            cells = {i: path[t % len(path)] for i, path in paths.items()}
            observer.observe(_observation(cells))
        counts = observer.counts
        assert counts.in_range == 398 and counts.far == 3 * 398
        assert 0.9 * 398 <= counts.learned <= 1.1 * 398
        learned = [observer.models.model(i).num_transitions for i in paths]
        if learning == "far":
            assert learned[0] == counts.learned_in_range == 0
            assert min(learned[1:]) > 0.2 * counts.learned
        else:  # every object in sight about as often: a quarter each
            assert all(0.15 * counts.learned < n < 0.35 * counts.learned for n in learned)


# --- a session's record counts them --------------------------------------------------------------


@pytest.mark.parametrize("learning", get_args(FmLearning))
def test_a_session_counts_its_learning(learning: FmLearning) -> None:
    layout = layout_of(CROSSING, "crossing")
    objects = [
        MovingObject(1, patrol_path((1, 6), (5, 6))),  # across the lane at column 6
        MovingObject(2, patrol_path((0, 1), (0, 10))),
    ]
    config = AgentConfig(fm_learning=learning)
    agent = AttentionalAgent(layout, value_maps_of(layout), config=config, seed=3)
    summary = run_session(gym.make(ENV_ID, layout=layout, moving=objects), agent, seed=3).summary
    seen, learned, of_range = (
        summary["fm_in_range"],
        summary["fm_learned"],
        summary["fm_learned_in_range"],
    )
    assert seen > 0 and learned == agent.observer.counts.learned
    assert of_range <= min(learned, seen)
    if learning in ("attention", "random"):  # attention's count, step by step
        assert learned == seen
    if learning == "attention" or learning == "everything":
        assert of_range == seen
    if learning == "far":
        assert of_range == 0 < learned
    if learning == "none":
        assert learned == 0
    agent.reset()  # a new session counts from 0
    assert agent.observer.counts == LearningCounts()


def test_the_novelty_threshold_is_checked() -> None:
    assert AgentConfig().fm_novelty_threshold == 0.0
    for bad in ("agent.fm_novelty_threshold=1.0", "agent.fm_novelty_threshold=-0.1"):
        with pytest.raises(InputError, match=r"agent\.fm_novelty_threshold"):
            load_config(overrides=[bad])
    agent = AttentionalAgent(
        layout_of(CROSSING, "crossing"),
        value_maps_of(layout_of(CROSSING, "crossing")),
        config=AgentConfig(fm_learning="novelty", fm_novelty_threshold=0.5),
    )
    assert agent.observer.novelty_threshold == 0.5
    agent.reset()
    assert agent.observer.novelty_threshold == 0.5
