"""Forward models, their learning rule and what the Observer lets them learn (SPEC 3.5), by hand.

The Observer is fed hand-made observations (the env's format: the agent's cell
and the moving objects within sensor range, masked and sorted by id), so every
object's distance to the robot is set by the test.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

from attentional import ENV_ID
from attentional.agent.config import AgentConfig, FmLearning
from attentional.agent.forward_models import (
    KING_DISPLACEMENTS,
    ForwardModel,
    ForwardModelBank,
    KeyModel,
    LearningRule,
    adapted,
    associability,
    associative_rate,
)
from attentional.agent.observer import Observer, Percept
from attentional.attentional_agent import AttentionalAgent
from attentional.sessions.session import run_session
from attentional.world.config import WorldConfig
from attentional.world.grid import Cell
from attentional.world.moving import MovingObject, patrol_path
from tests.agent.conftest import LANE, layout_of, value_maps_of

ASSOCIABILITY = LearningRule()
FIXED = LearningRule(rate="fixed")


def _rule_id(value: object) -> str | None:
    """Test ids that name a rule by its rate (and a zero fixed rate as such)."""
    if isinstance(value, LearningRule):
        return value.rate if value.fixed_rate else f"{value.rate}-0"
    return None


E, W, S, STAY_PUT = (0, 1), (0, -1), (1, 0), (0, 0)


def _p(**weights: float) -> tuple[float, ...]:
    """Probabilities by displacement name (N, NE, E, ... as in KING_DISPLACEMENTS)."""
    names = ("STAY", "N", "NE", "E", "SE", "S", "SW", "W", "NW")
    return tuple(weights.get(name, 0.0) for name in names)


# --- predictions -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("last", "expected"), [((0, 1), (3, 4)), ((-1, -1), (2, 2)), ((0, 0), (3, 3)), ((1, 0), (4, 3))]
)
def test_without_data_an_object_keeps_its_velocity(last: Cell, expected: Cell) -> None:
    assert ForwardModel().predict((3, 3), last) == expected


def test_an_object_without_a_last_displacement_stays_put() -> None:
    model = ForwardModel()
    model.learn((3, 3), E, S, ASSOCIABILITY)
    assert model.predict((3, 3), None) == (3, 3)


@pytest.mark.parametrize(
    ("p", "expected"),
    [
        (_p(S=0.6, E=0.4), (4, 3)),  # the argmax
        (_p(S=0.5, E=0.5), (3, 4)),  # a tie with constant velocity (E): constant velocity
        (_p(S=0.5, N=0.5), (2, 3)),  # a tie without it: N comes first in motor order
        (_p(S=0.4, N=0.3, E=0.3), (4, 3)),
    ],
)
def test_the_prediction_is_the_argmax_with_ties_to_constant_velocity_then_motor_order(
    p: tuple[float, ...], expected: Cell
) -> None:
    model = ForwardModel({((3, 3), E): KeyModel(p)})
    assert model.predict((3, 3), E) == expected
    # Another key is untouched: constant velocity there.
    assert model.predict((3, 3), S) == (4, 3)


# --- the learning rule, by hand ----------------------------------------------------------------


@pytest.mark.parametrize(
    ("previous", "novelty", "gain", "expected"),
    [
        (1.0, 1.0, 0.3, 1.0),
        (1.0, 0.0, 0.3, 0.7),
        (0.7, 0.0, 0.3, 0.49),
        (0.343, 1.0, 0.3, 0.5401),  # right three times, then a full surprise
        (0.343, 0.5, 0.3, 0.3901),  # right three times, then a pause
        (0.0, 0.5, 0.3, 0.15),
        (0.2, 1.0, 0.5, 0.6),
    ],
)
def test_associability(previous: float, novelty: float, gain: float, expected: float) -> None:
    assert associability(previous, novelty, gain) == pytest.approx(expected)


@pytest.mark.parametrize(
    ("alpha", "min_rate", "expected"),
    [(1.0, 0.05, 1.0), (0.0, 0.05, 0.05), (0.3, 0.05, 0.335), (0.5401, 0.05, 0.563095)],
)
def test_associative_rate(alpha: float, min_rate: float, expected: float) -> None:
    assert associative_rate(alpha, min_rate) == pytest.approx(expected)


def test_adapting_moves_p_toward_what_was_seen() -> None:
    east, south = KING_DISPLACEMENTS.index(E), KING_DISPLACEMENTS.index(S)
    p = adapted(_p(E=1.0), south, 0.335)
    assert p[east] == pytest.approx(0.665)
    assert p[south] == pytest.approx(0.335)
    assert sum(p) == pytest.approx(1.0)


@pytest.mark.parametrize(
    "rule", [ASSOCIABILITY, FIXED, LearningRule("fixed", fixed_rate=0.0)], ids=_rule_id
)
def test_the_first_transition_at_a_key_is_learned_at_once(rule: LearningRule) -> None:
    model = ForwardModel()
    novelty = model.learn((3, 3), E, S, rule)
    assert novelty == 0.5  # constant velocity said (3, 4); it went to (4, 3)
    known = model.keys[((3, 3), E)]
    assert known.p == _p(S=1.0)
    assert known.associability == 1.0
    assert model.predict((3, 3), E) == (4, 3)
    assert model.num_transitions == 1


@pytest.mark.parametrize(
    ("rule", "alphas", "p_east", "prediction"),
    [
        # S (new key), S (n = 0): alpha 0.7, eta 0.715; E (n = 0.5): alpha 0.15 + 0.49
        # = 0.64, eta 0.05 + 0.95 * 0.64 = 0.658.
        (ASSOCIABILITY, [1.0, 0.7, 0.64], 0.658, (3, 4)),
        # The fixed rule: eta 0.2 whatever the surprise; the associability is unused.
        (FIXED, [1.0, 1.0, 1.0], 0.2, (4, 3)),
    ],
    ids=_rule_id,
)
def test_adaptation_of_a_known_key(
    rule: LearningRule, alphas: list[float], p_east: float, prediction: Cell
) -> None:
    model = ForwardModel()
    seen = []
    for following in (S, S, E):
        model.learn((3, 3), E, following, rule)
        seen.append(model.keys[((3, 3), E)].associability)
    assert seen == pytest.approx(alphas)
    p = model.keys[((3, 3), E)].p
    assert p == pytest.approx(_p(S=1.0 - p_east, E=p_east))
    assert model.predict((3, 3), E) == prediction
    assert model.num_transitions == 3


def _visits_to_relearn(rule: LearningRule, confirmations: int) -> int:
    """An eastbound object at (0, 5) that used to go on east now turns back west."""
    model = ForwardModel()
    for _ in range(1 + confirmations):  # learned, then right this many times
        model.learn((0, 5), E, E, rule)
    for visit in range(1, 100):
        model.learn((0, 5), E, W, rule)
        if model.predict((0, 5), E) == (0, 4):
            return visit
    raise AssertionError("never relearned")


@pytest.mark.parametrize(
    ("rule", "confirmations", "visits"),
    [
        (ASSOCIABILITY, 0, 1),
        (ASSOCIABILITY, 1, 1),
        # alpha 0.7^3 = 0.343 -> 0.5401, eta 0.563 > 0.5: flipped at once.
        (ASSOCIABILITY, 3, 1),
        # alpha 0.7^4 = 0.2401 -> 0.468, eta 0.495: not yet; then alpha 0.628, eta 0.646.
        (ASSOCIABILITY, 4, 2),
        (ASSOCIABILITY, 20, 2),
        # 1 - 0.8^m > 0.5 first at m = 4 (0.8^3 = 0.512).
        (FIXED, 0, 4),
        (FIXED, 3, 4),
        (FIXED, 20, 4),
    ],
    ids=_rule_id,
)
def test_surprising_visits_needed_to_relearn_a_moved_turn(
    rule: LearningRule, confirmations: int, visits: int
) -> None:
    assert _visits_to_relearn(rule, confirmations) == visits


@pytest.mark.parametrize(
    ("rule", "confirmations", "p_stay", "prediction"),
    [
        # alpha 0.343 -> 0.15 + 0.7 * 0.343 = 0.3901, eta 0.420595: still east.
        (ASSOCIABILITY, 3, 0.420595, (0, 6)),
        # alpha 0.7^10 = 0.0282 -> 0.1698, eta 0.2113.
        (ASSOCIABILITY, 10, 0.05 + 0.95 * (0.15 + 0.7 * 0.7**10), (0, 6)),
        (FIXED, 3, 0.2, (0, 6)),
        (FIXED, 10, 0.2, (0, 6)),
        # Right only twice since it was learned: alpha 0.49 -> 0.493, eta 0.518 flips it.
        (ASSOCIABILITY, 2, 0.05 + 0.95 * (0.15 + 0.7 * 0.49), (0, 5)),
    ],
    ids=_rule_id,
)
def test_a_single_pause_on_a_key_right_for_a_while_flips_neither_rule(
    rule: LearningRule, confirmations: int, p_stay: float, prediction: Cell
) -> None:
    model = ForwardModel()
    for _ in range(1 + confirmations):
        model.learn((0, 5), E, E, rule)
    assert model.learn((0, 5), E, STAY_PUT, rule) == 0.5
    p = model.keys[((0, 5), E)].p
    assert p == pytest.approx(_p(STAY=p_stay, E=1.0 - p_stay))
    assert model.predict((0, 5), E) == prediction


def test_a_move_no_object_can_make_is_refused() -> None:
    with pytest.raises(ValueError, match=r"\(0, 2\) is not a one-step move"):
        ForwardModel().learn((3, 3), E, (0, 2), ASSOCIABILITY)


# --- pre-training, the labelled option ---------------------------------------------------------


def test_pretraining_learns_every_watched_transition_once() -> None:
    bank = ForwardModelBank()
    bank.pretrain({7: [(0, 0), (0, 1), (0, 2), (0, 1), (0, 0)]})
    model = bank.model(7)
    assert {key: known.p for key, known in model.keys.items()} == {
        ((0, 1), E): _p(E=1.0),
        ((0, 2), E): _p(W=1.0),
        ((0, 1), W): _p(W=1.0),
    }
    assert model.num_transitions == bank.num_transitions == 3
    assert model.predict((0, 2), E) == (0, 1)  # the turn at the end


@pytest.mark.parametrize(("rule", "p_east"), [(ASSOCIABILITY, 1.0), (FIXED, 0.2)], ids=_rule_id)
def test_pretraining_adapts_by_the_banks_rule(rule: LearningRule, p_east: float) -> None:
    # At (0, 2) after E it first turned W; the second time it went on E: a full
    # surprise (2 cells off), so alpha = 0.3 + 0.7 * 1 = 1 and eta = 1; fixed: 0.2.
    bank = ForwardModelBank(rule=rule)
    bank.pretrain({7: [(0, 0), (0, 1), (0, 2), (0, 1), (0, 2), (0, 3)]})
    assert bank.model(7).keys[((0, 2), E)].p == pytest.approx(_p(E=p_east, W=1.0 - p_east))


FAR_EAST = """\
....................
....................
A.....B.............
....................
......C.............
"""


@pytest.mark.parametrize(
    ("config_steps", "argument", "expected"),
    [(0, None, 0), (30, None, 29), (30, 10, 9), (0, 12, 11)],
)
def test_a_session_pretrains_for_the_agents_setting_unless_told(
    config_steps: int, argument: int | None, expected: int
) -> None:
    # An object 9 or more cells east of A (2, 0) and B (2, 6), never in sensor range: only
    # pre-training teaches its model. Watching n steps gives n + 1 cells and n - 1
    # transitions with a known last move.
    layout = layout_of(FAR_EAST, "far-east")
    far = MovingObject(1, patrol_path((0, 15), (2, 15)), start=0)
    world = WorldConfig(transport_commands=1)
    env = gym.make(ENV_ID, layout=layout, moving=[far], config=world)
    agent = AttentionalAgent(
        layout,
        value_maps_of(layout),
        config=AgentConfig(forward_model_pretrain_steps=config_steps),
        world=world,
        seed=0,
    )
    run_session(env, agent, seed=0, pretrain_steps=argument, record_trace=False)
    assert agent.forward_models.model(1).num_transitions == expected


# --- what the Observer lets the models learn ---------------------------------------------------

FIELD = """\
...............
...............
...............
...............
A..............
...............
...............
...............
.............BC
"""
"""Open 9x15. The robot stands at ROBOT (4, 4) in every observation below."""

ROBOT = (4, 4)
SENSOR_RANGE = 5


def _observation(objects: dict[int, Cell], robot: Cell = ROBOT) -> dict[str, Any]:
    """An observation in the env's format with the objects within sensor range."""
    slots = 32
    mask = np.zeros(slots, dtype=np.int8)
    ids = np.zeros(slots, dtype=np.int64)
    positions = np.zeros((slots, 2), dtype=np.int64)
    visible = [
        (object_id, cell)
        for object_id, cell in sorted(objects.items())
        if max(abs(cell[0] - robot[0]), abs(cell[1] - robot[1])) <= SENSOR_RANGE
    ]
    for slot, (object_id, cell) in enumerate(visible):
        mask[slot], ids[slot], positions[slot] = 1, object_id, cell
    return {
        "position": np.array(robot, dtype=np.int64),
        "energy": np.array([1000], dtype=np.int64),
        "carrying": np.int64(0),
        "deliveries": np.int64(0),
        "window": np.zeros((2 * SENSOR_RANGE + 1,) * 2, dtype=np.int8),
        "mobj_mask": mask,
        "mobj_ids": ids,
        "mobj_positions": positions,
    }


def _observer(
    learning: FmLearning = "attention",
    rule: LearningRule = ASSOCIABILITY,
    seed: int = 0,
    bank: ForwardModelBank | None = None,
) -> Observer:
    models = bank if bank is not None else ForwardModelBank(rule=rule)
    return Observer(
        layout_of(FIELD, "field"), models, np.random.default_rng(seed), learning=learning
    )


def _watch(observer: Observer, paths: dict[int, Sequence[Cell]], steps: int) -> list[Percept]:
    """Observations 0..steps of objects walking their cyclic paths from their first cell."""
    return [
        observer.observe(_observation({i: path[t % len(path)] for i, path in paths.items()}))
        for t in range(steps + 1)
    ]


PASSING = patrol_path((5, 1), (5, 7))
"""Row 5, columns 1..7 and back (period 12): in range (closer than R = 3) at columns 2..6."""
AT_THE_EDGE = patrol_path((1, 9), (7, 9))
"""Column 9, five columns from the robot: always in sensor range, never in range."""


def test_percepts_say_which_objects_are_in_range() -> None:
    percepts = _watch(_observer(), {1: PASSING, 2: AT_THE_EDGE}, steps=12)
    columns = [1, 2, 3, 4, 5, 6, 7, 6, 5, 4, 3, 2, 1]
    assert [p.moving[0].in_range for p in percepts] == [c in range(2, 7) for c in columns]
    assert not any(p.moving[1].in_range for p in percepts)


@pytest.mark.parametrize(
    ("learning", "passing", "at_the_edge"),
    [
        # Observations 2..16 complete a transition of each object (15 each); the passing
        # one is out of range at observations 6 and 12 (columns 7 and 1).
        ("attention", 13, 0),
        ("everything", 15, 15),
        ("none", 0, 0),
    ],
)
def test_what_each_mode_learns(learning: FmLearning, passing: int, at_the_edge: int) -> None:
    observer = _observer(learning)
    _watch(observer, {1: PASSING, 2: AT_THE_EDGE}, steps=16)
    assert observer.models.model(1).num_transitions == passing
    assert observer.models.model(2).num_transitions == at_the_edge


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_learns_as_many_transitions_as_attention_but_not_the_same(seed: int) -> None:
    observer = _observer("random", seed=seed)
    _watch(observer, {1: PASSING, 2: AT_THE_EDGE}, steps=16)
    passing = observer.models.model(1).num_transitions
    at_the_edge = observer.models.model(2).num_transitions
    assert passing + at_the_edge == 13  # attention's budget
    assert at_the_edge > 0  # ... spent partly on an object attention never watched
    assert passing < 13


def test_random_draws_from_the_generator_it_is_given() -> None:
    def learned(seed: int) -> tuple[int, ...]:
        observer = _observer("random", seed=seed)
        counts = []
        for t in range(17):
            observer.observe(_observation({1: PASSING[t % 12], 2: AT_THE_EDGE[t % 12]}))
            counts.append(observer.models.model(2).num_transitions)
        return tuple(counts)

    assert learned(5) == learned(5)
    assert len({learned(seed) for seed in range(6)}) > 1


def test_the_observer_needs_the_agents_generator() -> None:
    with pytest.raises(TypeError, match="Generator"):
        Observer(layout_of(FIELD, "field"), ForwardModelBank(), None)  # type: ignore[arg-type]


def test_an_unknown_learning_mode_is_refused() -> None:
    with pytest.raises(ValueError, match="fm_learning"):
        _observer("sometimes")  # type: ignore[arg-type]


TURNING = patrol_path((5, 2), (5, 6))
"""Row 5, columns 2..6 and back (period 8), always in range; it turns at observations
4 and 8 (+ 8k), so the errors of those turns show at observations 5 and 9 (+ 8k)."""


@pytest.mark.parametrize(
    ("learning", "turn_errors"),
    [
        ("none", [2.0, 2.0, 2.0, 2.0, 2.0]),  # constant velocity at every turn
        ("attention", [2.0, 2.0, 0.0, 0.0, 0.0]),  # each turn is learned the first time
    ],
)
def test_a_patrol_that_turns(learning: FmLearning, turn_errors: list[float]) -> None:
    percepts = _watch(_observer(learning), {1: TURNING}, steps=24)
    errors = [p.prediction_errors for p in percepts]
    assert errors[0] == ()  # never seen before: no prediction
    assert errors[1] == (1.0,)  # just seen: "stays put" missed by one cell
    turns = [5, 9, 13, 17, 21]
    assert [errors[t] for t in turns] == [(error,) for error in turn_errors]
    assert all(errors[t] == (0.0,) for t in range(2, 25) if t not in turns)


def test_prediction_errors_are_of_the_objects_in_range_that_had_a_prediction() -> None:
    observer = _observer()
    observer.observe(_observation({1: (4, 6), 2: (4, 8)}))
    percept = observer.observe(_observation({1: (4, 5), 2: (4, 8), 3: (3, 3)}))
    # 1: in range, predicted to stay at (4, 6), at (4, 5): 1. 2: not in range.
    # 3: in range but just seen, no prediction.
    assert percept.prediction_errors == (1.0,)
    assert [obj.prediction_error for obj in percept.moving] == [1, 0, None]
    assert [obj.novelty for obj in percept.moving] == [0.5, 0.0, 1.0]


def _route_change(rule: LearningRule, before: int, after: int) -> list[float]:
    """TURNING for ``before`` periods, then turning at column 5 instead of 6.

    The key (column 5, eastward) was learned at observation 4 and confirmed at 12, 20
    and 28. Returns the errors at the new turn's arrivals (observations 36, 42, ...).
    """
    observer = _observer(rule=rule)
    _watch(observer, {1: TURNING}, steps=8 * before - 1)
    changed = patrol_path((5, 2), (5, 5))  # period 6, from column 2 as TURNING is now
    percepts = [
        observer.observe(_observation({1: changed[t % len(changed)]})) for t in range(6 * after)
    ]
    return [percepts[t].prediction_errors[0] for t in range(4, 6 * after, 6)]


@pytest.mark.parametrize(
    ("rule", "errors"),
    [
        # alpha 0.343 -> 0.5401, eta 0.563: the new turn is predicted from its second visit.
        (ASSOCIABILITY, [2.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
        # p of the turn 0.2, 0.36, 0.488, 0.59: four surprising visits.
        (FIXED, [2.0, 2.0, 2.0, 2.0, 0.0, 0.0]),
    ],
    ids=_rule_id,
)
def test_after_a_route_change_that_moves_a_turning_point(
    rule: LearningRule, errors: list[float]
) -> None:
    assert _route_change(rule, before=4, after=6) == errors


@pytest.mark.parametrize("rule", [ASSOCIABILITY, FIXED], ids=_rule_id)
def test_a_single_erratic_pause_flips_neither_rule(rule: LearningRule) -> None:
    # TURNING for four periods: the key (column 4, eastward) was learned at
    # observation 3 and confirmed at 11, 19 and 27. Then it pauses there (34 -> 35),
    # goes on, and comes back to that key at the last observation.
    observer = _observer(rule=rule)
    _watch(observer, {1: TURNING}, steps=31)
    columns = [2, 3, 4, 4, 5, 6, 5, 4, 3, 2, 3, 4]
    percepts = [observer.observe(_observation({1: (5, column)})) for column in columns]
    assert percepts[3].prediction_errors == (1.0,)  # the pause: predicted (5, 5)
    assert percepts[-1].moving[0].last_displacement == E
    assert percepts[-1].moving[0].predicted_next == (5, 5)  # still eastward
    p_stay = {ASSOCIABILITY: 0.420595, FIXED: 0.2}[rule]
    p = observer.models.model(1).keys[((5, 4), E)].p
    assert p == pytest.approx(_p(STAY=p_stay, E=1.0 - p_stay))


# --- the agent keeps its models across sessions ------------------------------------------------


def _agent(config: AgentConfig | None = None) -> AttentionalAgent:
    layout = layout_of(LANE, "lane")
    return AttentionalAgent(layout, value_maps_of(layout), config=config, seed=0)


def test_models_and_associabilities_persist_across_reset() -> None:
    agent = _agent()
    # In range of the robot on A (2, 0): four new keys, then two of them confirmed.
    for column in [0, 1, 2, 1, 0, 1, 2, 1]:
        agent.observer.observe(_observation({1: (1, column)}, robot=(2, 0)))
    model = agent.forward_models.model(1)
    assert model.num_transitions == 6
    assert model.keys[((1, 1), E)].associability == pytest.approx(0.7)
    agent.reset()
    assert agent.observer.models is agent.forward_models
    assert agent.forward_models.model(1) is model
    assert model.num_transitions == 6
    assert model.keys[((1, 1), E)].associability == pytest.approx(0.7)
    assert _agent().forward_models.num_transitions == 0  # a new agent starts empty


def test_the_agents_settings_reach_its_observer_and_models() -> None:
    config = AgentConfig(
        fm_learning="random",
        fm_rate="fixed",
        fm_fixed_rate=0.3,
        fm_associability_gain=0.4,
        fm_min_rate=0.1,
    )
    agent = _agent(config)
    assert agent.observer.learning == "random"
    # Random learning has a stream of its own: it never shifts the agent's tie-breaking.
    learning_rng = agent.observer.rng
    assert learning_rng is not agent.rng
    assert agent.forward_models.rule == LearningRule("fixed", 0.4, 0.1, 0.3)
    agent.reset()
    assert agent.observer.learning == "random"
    assert agent.observer.rng is learning_rng


# --- settings ----------------------------------------------------------------------------------


def test_the_defaults_are_the_specs() -> None:
    config = AgentConfig()
    assert config.fm_learning == "attention"
    assert LearningRule.of(config) == LearningRule("associability", 0.3, 0.05, 0.2)
