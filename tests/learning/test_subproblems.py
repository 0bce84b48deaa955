"""Sub-problem tables against hand-worked transitions and against the world's own step rules."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from attentional.errors import InputError
from attentional.learning.avoidance import minus_outcomes, mobj_outcome, sobj_outcomes
from attentional.learning.config import TrainingConfig
from attentional.learning.states import (
    DISPLACEMENTS,
    NO_MINUS,
    NO_MOBJ,
    mobj_state_of,
    offset_index,
    state_cell,
    window,
)
from attentional.learning.subproblems import build_subproblem, goal_names, goal_target
from attentional.learning.training import exact_value_map, learned_value_maps
from attentional.world.config import WorldConfig
from attentional.world.dynamics import World
from attentional.world.grid import Gripper, Motor, distance, moves
from attentional.world.layout import Layout, load_layout, parse_layout
from attentional.world.moving import MovingObject
from attentional.world.objects import BUMP_REWARD, MOVING_COLLISION_REWARD
from tests.learning.conftest import layout_of

N, NE, E, SE, S, SW, W, NW = (moves(8)[i] for i in range(1, 9))
P = 0.1


def test_goal_names_of_fig2():
    layout = load_layout("fig2")
    names = goal_names(layout)
    assert names[:3] == ["goto_A", "goto_B", "goto_C"]
    assert names[-4:] == ["avoid_mobj", "avoid_sobj", "avoid_minus", "energy"]
    collect = [n for n in names if n.startswith("collect_plus_")]
    assert len(collect) == len(layout.plus_cells)
    assert goal_target(collect[0], layout) == layout.plus_cells[0]
    with pytest.raises(ValueError):
        build_subproblem("goto_D", layout)


def test_goto_table_by_hand(tiny, config):
    problem = build_subproblem("goto_B", tiny, config)
    cols = tiny.num_cols

    def outcome(cell, motor):
        s = cell[0] * cols + cell[1]
        return (
            state_cell(int(problem.next_state[s, motor, 0]), cols),
            float(problem.reward[s, motor, 0]),
            bool(problem.is_terminal[s, motor, 0]),
        )

    assert outcome((3, 4), Motor.S) == ((4, 4), 20.0, True)  # enters B
    assert outcome((3, 3), Motor.SE) == ((4, 4), 20.0, True)
    assert outcome((0, 1), Motor.E) == ((0, 1), BUMP_REWARD, False)  # wall (0, 2)
    assert outcome((0, 0), Motor.N) == ((0, 0), BUMP_REWARD, False)  # border
    assert outcome((2, 1), Motor.S) == ((3, 1), -1.0, False)  # enters Obj-
    assert outcome((3, 1), Motor.STAY) == ((3, 1), 0.0, False)  # staying on it costs nothing
    assert outcome((3, 1), Motor.E) == ((3, 2), 0.0, False)
    assert outcome((2, 2), Motor.STAY) == ((2, 2), 0.0, False)
    starts = set(problem.start_states.tolist())
    assert 4 * cols + 4 not in starts  # the target
    assert 0 * cols + 2 not in starts  # a wall
    assert len(starts) == 25 - 3 - 1


def test_goto_c_and_collect_rewards(config):
    layout = load_layout("fig2")
    goto_c = build_subproblem("goto_C", layout, config)
    assert goto_c.reward.max() == 10.0
    plus = layout.plus_cells[0]
    collect = build_subproblem(f"collect_plus_{plus[0]}_{plus[1]}", layout, config)
    assert collect.reward.max() == 1.0
    assert collect.target == plus
    # Entering another Obj+ is plain floor for this map.
    other = layout.plus_cells[1]
    entering_other = collect.next_state[:, :, 0] == other[0] * layout.num_cols + other[1]
    assert np.all(collect.reward[:, :, 0][entering_other] <= 0.0)


def test_every_fig2_table_is_a_distribution(config):
    layout = load_layout("fig2")
    for goal in goal_names(layout):
        problem = build_subproblem(goal, layout, config)
        assert np.allclose(problem.probability.sum(axis=2), 1.0, atol=1e-12), goal
        assert np.all(problem.probability >= 0.0)
        assert np.all(problem.cumulative[:, :, -1] == 1.0), goal
        assert np.all(np.diff(problem.cumulative, axis=2) >= 0.0)
        assert problem.next_state.min() >= 0
        assert problem.next_state.max() < problem.num_states
        cap = config.episode_cap if goal.startswith(("goto", "collect")) else 20
        assert problem.episode_cap == cap


# --- the goto tables agree with World.step ------------------------------------------------


def _check_against_world(layout: Layout, goal: str) -> None:
    problem = build_subproblem(goal, layout)
    target = goal_target(goal, layout)
    world = World(layout, [], WorldConfig(), np.random.default_rng(0))
    for state in problem.start_states.tolist():
        cell = state_cell(state, layout.num_cols)
        for motor in range(problem.num_actions):
            world.agent = cell
            world.energy = 500
            events = world.step(motor, Gripper.NONE)
            expected = BUMP_REWARD * events.bumped + min(0.0, events.enter_reward)
            if world.agent == target and events.moved:
                expected += float(problem.reward.max())
            assert (
                state_cell(int(problem.next_state[state, motor, 0]), layout.num_cols) == world.agent
            )
            assert problem.reward[state, motor, 0] == pytest.approx(expected)
            assert bool(problem.is_terminal[state, motor, 0]) == (
                world.agent == target and events.moved
            )


def test_goto_and_collect_tables_follow_the_world_rules_on_fig2():
    layout = load_layout("fig2")
    for goal in ("goto_A", "goto_C", goal_names(layout)[3]):
        _check_against_world(layout, goal)


@st.composite
def small_maps(draw: st.DrawFn) -> str:
    rows = draw(st.integers(5, 7))
    cols = draw(st.integers(5, 7))
    cells = [[draw(st.sampled_from("......#-+")) for _ in range(cols)] for _ in range(rows)]
    spots = draw(
        st.lists(
            st.tuples(st.integers(0, rows - 1), st.integers(0, cols - 1)),
            min_size=3,
            max_size=3,
            unique=True,
        )
    )
    for symbol, (r, c) in zip("ABC", spots, strict=True):
        cells[r][c] = symbol
    return "\n".join("".join(row) for row in cells) + "\n"


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(small_maps(), st.sampled_from(["goto_A", "goto_B", "goto_C"]))
def test_goto_tables_follow_the_world_rules_on_random_maps(text, goal):
    try:
        layout = parse_layout(text, "<random>")
    except InputError:
        assume(False)
    _check_against_world(layout, goal)


# --- energy ----------------------------------------------------------------------------------


def test_energy_transitions_by_hand(config):
    problem = build_subproblem("energy", load_layout("fig2"), config)
    # Outcomes: Obj- (-10), Obj+ (+10), nothing; each after the drain of 1.
    assert problem.next_state[500, 0].tolist() == [489, 509, 499]
    assert problem.probability[500, 0].tolist() == [0.02, 0.02, 0.96]
    assert problem.reward[500, 0].tolist() == [0.0, 0.0, 0.0]
    assert problem.next_state[1000, 0].tolist() == [989, 1000, 999]  # capped at max
    assert problem.reward[1000, 0, 0] == 1.0
    assert problem.reward[750, 0, 2] == 0.5
    # From 5 an Obj- touch empties the battery: terminal, -10 on top of the step's reward.
    assert problem.next_state[5, 0, 0] == 0
    assert problem.is_terminal[5, 0].tolist() == [True, False, False]
    assert problem.reward[5, 0, 0] == pytest.approx((5 - 500) / 500 - 10.0)
    assert problem.next_state[1, 0].tolist() == [0, 10, 0]
    assert problem.start_states[0] == 1 and problem.start_states[-1] == 1000
    assert problem.is_terminal[0, 0].all()


# --- avoid_sobj ------------------------------------------------------------------------------


def _bit(move) -> int:
    return 1 << (moves(8).index(move) - 1)


def test_sobj_bump_and_stay():
    mask = _bit(N) | _bit(E)
    assert sobj_outcomes(mask, N, P) == [(mask, BUMP_REWARD, 1.0)]
    assert sobj_outcomes(mask, (0, 0), P) == [(mask, 0.0, 1.0)]


def test_sobj_move_keeps_what_was_seen_and_draws_the_rest():
    # Moving N from a mask with only E blocked: the old E is now SE, the old cell is S,
    # the old NE/NW are E/W; N, NE and NW of the new cell are unknown (3 cells, 8 outcomes).
    outcomes = sobj_outcomes(_bit(E), N, P)
    assert len(outcomes) == 8
    by_mask = {m: p for m, _, p in outcomes}
    assert by_mask[_bit(SE)] == pytest.approx((1 - P) ** 3)
    assert by_mask[_bit(SE) | _bit(N) | _bit(NE) | _bit(NW)] == pytest.approx(P**3)
    assert by_mask[_bit(SE) | _bit(N)] == pytest.approx(P * (1 - P) ** 2)
    assert all(m & _bit(SE) for m in by_mask)
    assert sum(by_mask.values()) == pytest.approx(1.0)
    # A diagonal move uncovers 5 cells.
    assert len(sobj_outcomes(0, NE, P)) == 32


def test_avoid_sobj_four_connected_has_five_actions():
    problem = build_subproblem("avoid_sobj", load_layout("fig2"), world=WorldConfig(connectivity=4))
    assert problem.num_actions == 5
    assert problem.num_states == 256


# --- avoid_minus -----------------------------------------------------------------------------


def test_minus_from_none_moving_east_uncovers_one_column():
    outcomes = {s: (r, p) for s, r, p in minus_outcomes(NO_MINUS, E, P)}
    # The new column (d_col = +2) in nearest-first order: (-2, 2), (-1, 2), (0, 2), (1, 2), (2, 2).
    column = [(-2, 2), (-1, 2), (0, 2), (1, 2), (2, 2)]
    for i, offset in enumerate(column):
        assert outcomes[offset_index(offset)] == (0.0, pytest.approx(P * (1 - P) ** i))
    assert outcomes[NO_MINUS] == (0.0, pytest.approx((1 - P) ** 5))
    assert len(outcomes) == 6


def test_minus_entering_the_known_obj_minus():
    state = offset_index((0, 1))
    assert minus_outcomes(state, E, P) == [(offset_index((0, 0)), -1.0, 1.0)]
    assert minus_outcomes(state, (0, 0), P) == [(state, 0.0, 1.0)]


def test_minus_leaving_an_obj_minus():
    # Standing on an Obj- (0, 0) and moving W: the new cell (old (0, -1)) and the
    # distance-1 cells before (0, 1) are unknown; (0, 1) is the old Obj-.
    outcomes = minus_outcomes(offset_index((0, 0)), W, P)
    expected = [
        (offset_index((0, 0)), -1.0, P),
        (offset_index((-1, -1)), 0.0, (1 - P) * P),
        (offset_index((-1, 0)), 0.0, (1 - P) ** 2 * P),
        (offset_index((-1, 1)), 0.0, (1 - P) ** 3 * P),
        (offset_index((0, -1)), 0.0, (1 - P) ** 4 * P),
        (offset_index((0, 1)), 0.0, (1 - P) ** 5),
    ]
    assert [(s, r) for s, r, _ in outcomes] == [(s, r) for s, r, _ in expected]
    assert [p for *_, p in outcomes] == pytest.approx([p for *_, p in expected])


def test_minus_known_free_cells_stay_free():
    # Nearest Obj- at (1, 1): the cells before it in order, e.g. (0, 1), are free, so moving
    # E onto (0, 1) never touches an Obj-; the Obj- is then at (1, 0).
    outcomes = minus_outcomes(offset_index((1, 1)), E, P)
    assert all(r == 0.0 for _, r, _ in outcomes)
    assert outcomes[-1] == (offset_index((1, 0)), 0.0, pytest.approx(outcomes[-1][2]))
    assert sum(p for *_, p in outcomes) == pytest.approx(1.0)


# --- avoid_mobj ------------------------------------------------------------------------------


def test_mobj_collisions_by_hand():
    towards = (0, -1)  # an object east of the agent moving W, into the agent's cell
    assert mobj_outcome((0, 1), towards, (0, 0)) == (mobj_state_of((0, 0), towards), -10.0, 1.0)
    assert mobj_outcome((0, 1), towards, E) == (mobj_state_of((0, 0), towards), -10.0, 1.0)  # swap
    assert mobj_outcome((0, 1), towards, N) == (mobj_state_of((1, 0), towards), 0.0, 1.0)
    # Leaving X while the object enters it is no collision.
    assert mobj_outcome((0, 1), towards, W) == (mobj_state_of((0, 1), towards), 0.0, 1.0)
    # Two cells away: moving onto its next cell collides, staying does not.
    assert mobj_outcome((0, 2), towards, E)[1] == MOVING_COLLISION_REWARD
    assert mobj_outcome((0, 2), towards, (0, 0)) == (mobj_state_of((0, 1), towards), 0.0, 1.0)
    # Leaving the window.
    assert mobj_outcome((0, 2), (0, 1), W)[0] == NO_MOBJ


def test_mobj_none_is_absorbing(config):
    problem = build_subproblem("avoid_mobj", load_layout("fig2"), config)
    assert np.all(problem.next_state[NO_MOBJ] == NO_MOBJ)
    assert np.all(problem.reward[NO_MOBJ] == 0.0)
    assert problem.num_states == 226


@pytest.mark.parametrize("attention_range", [3, 4])
def test_mobj_table_follows_the_world_rules(attention_range):
    """Every offset, displacement and move against World.step with one MObj, for R = 3 and 4."""
    layout = layout_of("A.......B\n" + ".........\n" * 7 + "C........\n", "open9")
    agent = (4, 4)
    seen = window(attention_range)
    for index in range(seen.num_offsets):
        offset = seen.index_offset(index)
        for displacement in DISPLACEMENTS:
            start = (agent[0] + offset[0], agent[1] + offset[1])
            following = (start[0] + displacement[0], start[1] + displacement[1])
            path = (start,) if displacement == (0, 0) else (start, following)
            for motor, move in enumerate(moves(8)):
                world = World(
                    layout, [MovingObject(0, path)], WorldConfig(), np.random.default_rng(0)
                )
                world.agent = agent
                events = world.step(motor, Gripper.NONE)
                state, reward, _ = mobj_outcome(offset, displacement, move, seen)
                assert reward == MOVING_COLLISION_REWARD * len(events.mobj_collisions)
                relative = (following[0] - world.agent[0], following[1] - world.agent[1])
                if distance((0, 0), relative) <= attention_range - 1:
                    assert state == seen.mobj_state_of(relative, displacement)
                else:
                    assert state == seen.no_mobj


def test_training_config_forbids_unknown_fields():
    with pytest.raises(ValueError):
        TrainingConfig(epsilonn=0.2)  # type: ignore[call-arg]
    assert TrainingConfig(iterations=1000, snapshots=(500,)).checkpoints() == (500, 1000)


# --- the attention range R ------------------------------------------------------------------


def _digest(q: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(q, dtype=np.float64).tobytes()).hexdigest()


R3_DIGESTS = {
    ("avoid_mobj", "exact"): "a5a6bbdce5f101ac405ec1affdcfbb3e3459f0f4ae16c75dcb05323b66e0e8c5",
    ("avoid_minus", "exact"): "840dbd627621677c9c4558ba78a3d5d78c23d413daf96e5d5e6e92e3c9a0c14d",
    ("avoid_mobj", 50_000): "8f431534e751a6dd107fb1e8fc714ec0a8da58c269d87067c48ed1cd1c2fa438",
    ("avoid_minus", 50_000): "c7fccf6e9870c05a29ec83c99c2cfefe2098f3738c3857fb6ceb9bb12f99b422",
}
"""SHA-256 of the R = 3 maps made before R became a setting (seed 5 for the learned ones)."""


@pytest.mark.parametrize(("goal", "level"), list(R3_DIGESTS), ids=str)
def test_r_3_makes_the_same_avoid_maps_bit_for_bit(goal, level):
    layout = load_layout("fig2")
    config = TrainingConfig(iterations=50_000, snapshots=())
    problem = build_subproblem(goal, layout, config)
    if level == "exact":
        q = exact_value_map(problem, layout, config).q
    else:
        (learned,) = learned_value_maps(problem, layout, config, seed=5)
        q = learned.q
    assert _digest(q) == R3_DIGESTS[goal, level]


@pytest.mark.parametrize(("attention_range", "offsets"), [(1, 1), (3, 25), (4, 49), (10, 361)])
def test_the_avoid_maps_are_as_big_as_the_window_of_r(attention_range, offsets):
    config = TrainingConfig(attention_range=attention_range)
    layout = load_layout("fig2")
    minus = build_subproblem("avoid_minus", layout, config)
    mobj = build_subproblem("avoid_mobj", layout, config)
    assert (minus.num_states, minus.num_actions) == (offsets + 1, 9)
    assert (mobj.num_states, mobj.num_actions) == (offsets * 9 + 1, 9)
    assert np.allclose(minus.probability.sum(axis=2), 1.0)
    assert np.all(mobj.next_state[window(attention_range).no_mobj] == offsets * 9)


def test_with_r_4_moving_east_uncovers_a_column_of_seven():
    seven = window(4)
    outcomes = {s: (r, p) for s, r, p in minus_outcomes(seven.no_minus, E, P, seven)}
    column = [(-3, 3), (-2, 3), (-1, 3), (0, 3), (1, 3), (2, 3), (3, 3)]
    column.sort(key=lambda o: (max(abs(o[0]), abs(o[1])), seven.offset_index(o)))
    for i, offset in enumerate(column):
        assert outcomes[seven.offset_index(offset)] == (0.0, pytest.approx(P * (1 - P) ** i))
    assert outcomes[seven.no_minus] == (0.0, pytest.approx((1 - P) ** 7))


def test_with_r_4_an_object_three_cells_away_is_still_seen():
    seven, away = window(4), (0, 1)  # an object east of the agent, moving E
    assert mobj_outcome((0, 2), away, (0, 0), seven) == (seven.mobj_state_of((0, 3), away), 0, 1)
    assert mobj_outcome((0, 2), away, (0, 0))[0] == NO_MOBJ  # R = 3: gone
    assert mobj_outcome((0, 2), away, W, seven)[0] == seven.no_mobj  # 4 cells apart
    assert mobj_outcome((0, 3), away, (0, 0), seven)[0] == seven.no_mobj


def test_exact_avoid_maps_of_r_4_warn_of_an_object_three_cells_away():
    """An object at (0, 3) coming W at one cell a step: standing still is hit in three steps."""
    config = TrainingConfig(attention_range=4)
    layout = load_layout("fig2")
    seven = window(4)
    q = exact_value_map(build_subproblem("avoid_mobj", layout, config), layout, config).q
    coming = seven.mobj_state_of((0, 3), (0, -1))
    assert q[coming].max() == 0.0  # a step off its line avoids it
    assert q[coming, 0] == 0.0  # staying once still leaves time to step aside
    at_two = seven.mobj_state_of((0, 2), (0, -1))
    assert q[at_two, Motor.E] == MOVING_COLLISION_REWARD  # onto the cell it enters
