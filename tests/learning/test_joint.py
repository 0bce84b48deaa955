"""The joint policy's MDP (SPEC 5): its states, transitions and rewards by hand, and the world's."""

from __future__ import annotations

import numpy as np
import pytest

from attentional.learning.joint import (
    JointConfig,
    joint_action,
    joint_checkpoints,
    separate_budget,
    split_action,
)
from attentional.learning.joint_mdp import joint_subproblem
from attentional.learning.joint_space import energy_outcomes, joint_state, num_joint_states
from attentional.world.config import WorldConfig
from attentional.world.dynamics import World
from attentional.world.grid import Gripper, Motor
from attentional.world.layout import load_layout
from tests.learning.conftest import TINY_5X5, layout_of

# TINY_5X5: A (0, 0), C (4, 0), B (4, 4); walls (0, 2), (1, 2), (4, 2); Obj- (3, 1).
# A 200-unit battery in bins of 50: bin 0 = 1..49, 1 = 50..99, 2 = 100..149, 3 = 150..200.
WORLD = WorldConfig(max_energy=200, charge_rate=100)
CONFIG = JointConfig(num_bins=4, charge_reward_below=120)
NONE, PICK, DROP = int(Gripper.NONE), int(Gripper.PICK), int(Gripper.DROP)


@pytest.fixture(scope="module")
def tiny():
    return layout_of(TINY_5X5, "tiny")


@pytest.fixture(scope="module")
def problem(tiny):
    return joint_subproblem(tiny, WORLD, CONFIG)


def outcomes(problem, tiny, cell, carrying, energy, docked, motor, gripper):
    """{(next state, reward, terminal): probability} of one state and action."""
    s = joint_state(cell, carrying, energy, docked, tiny, CONFIG)
    a = joint_action(int(motor), gripper)
    found: dict[tuple[int, float, bool], float] = {}
    for k in range(problem.num_outcomes):
        p = float(problem.probability[s, a, k])
        if p > 0:
            key = (
                int(problem.next_state[s, a, k]),
                round(float(problem.reward[s, a, k]), 9),
                bool(problem.is_terminal[s, a, k]),
            )
            found[key] = found.get(key, 0.0) + p
    return found


def state(tiny, cell, carrying, energy, docked=False):
    return joint_state(cell, carrying, energy, docked, tiny, CONFIG)


def test_numbering_by_hand(tiny):
    assert num_joint_states(tiny, CONFIG) == (25 + 1) * 2 * 4
    # Undocked: (bin * 2 + carrying) * 25 + cell; docked: 200 + bin * 2 + carrying.
    assert state(tiny, (0, 0), False, 200) == (3 * 2 + 0) * 25 + 0
    assert state(tiny, (4, 4), True, 49) == (0 * 2 + 1) * 25 + 24
    assert state(tiny, (4, 0), True, 75, docked=True) == 200 + 1 * 2 + 1
    assert state(tiny, (3, 3), False, 75, docked=True) == state(tiny, (3, 3), False, 75)
    assert CONFIG.energy_bin(200) == 3 and CONFIG.energy_bin(150) == 3
    assert JointConfig().energy_bin(1000) == 19 and JointConfig().energy_bin(949) == 18
    assert split_action(joint_action(int(Motor.SW), DROP)) == (int(Motor.SW), DROP)
    assert joint_action(int(Motor.NW), DROP) == 26


def test_energy_bins_by_hand():
    # A move (cost 1) from bin 2 (100..149): only 100 leaves, for bin 1.
    assert energy_outcomes(2, 0, False, 1, WORLD, CONFIG) == (
        (1, False, 1 / 50),
        (2, False, 49 / 50),
    )
    # Bin 0 holds 1..49: 1 is depleted by a move.
    assert energy_outcomes(0, 0, False, 1, WORLD, CONFIG) == (
        (-1, False, 1 / 49),
        (0, False, 48 / 49),
    )
    # The last bin holds 150..200 (51 values).
    assert energy_outcomes(3, 0, False, 1, WORLD, CONFIG) == (
        (2, False, 1 / 51),
        (3, False, 50 / 51),
    )
    # Entering an Obj- (-10) then the move (-1): 100..110 fall to bin 1.
    assert energy_outcomes(2, -10, False, 1, WORLD, CONFIG) == (
        (1, False, 11 / 50),
        (2, False, 39 / 50),
    )
    # STAY costs nothing (idle_cost 0): the bin stays.
    assert energy_outcomes(1, 0, False, 0, WORLD, CONFIG) == ((1, False, 1.0),)
    # Docked STAY from bin 2: +100 capped at 200; 100..119 started below 120.
    assert energy_outcomes(2, 0, True, 0, WORLD, CONFIG) == (
        (3, False, 30 / 50),
        (3, True, 20 / 50),
    )


def test_moves_bumps_and_obj_minus_by_hand(problem, tiny):
    east = outcomes(problem, tiny, (0, 0), False, 120, False, Motor.E, NONE)
    assert east == {
        (state(tiny, (0, 1), False, 99), 0.0, False): pytest.approx(1 / 50),
        (state(tiny, (0, 1), False, 120), 0.0, False): pytest.approx(49 / 50),
    }
    # Into the wall at (0, 2): -5, stays, still pays the move.
    bump = outcomes(problem, tiny, (0, 1), False, 120, False, Motor.E, NONE)
    assert bump == {
        (state(tiny, (0, 1), False, 99), -5.0, False): pytest.approx(1 / 50),
        (state(tiny, (0, 1), False, 120), -5.0, False): pytest.approx(49 / 50),
    }
    # Off the grid at A, in bin 0: -5, and depletion (-10, terminal) for E = 1.
    border = outcomes(problem, tiny, (0, 0), False, 30, False, Motor.N, NONE)
    assert border == {
        (state(tiny, (0, 0), False, 30), -15.0, True): pytest.approx(1 / 49),
        (state(tiny, (0, 0), False, 30), -5.0, False): pytest.approx(48 / 49),
    }
    # Entering the Obj- at (3, 1): -1 and 11 units.
    minus = outcomes(problem, tiny, (2, 1), True, 120, False, Motor.S, NONE)
    assert minus == {
        (state(tiny, (3, 1), True, 99), -1.0, False): pytest.approx(11 / 50),
        (state(tiny, (3, 1), True, 120), -1.0, False): pytest.approx(39 / 50),
    }
    # STAY anywhere off C: nothing at all.
    assert outcomes(problem, tiny, (2, 2), False, 60, False, Motor.STAY, DROP) == {
        (state(tiny, (2, 2), False, 60), 0.0, False): 1.0
    }


def test_gripper_by_hand(problem, tiny):
    full = 200
    pick = outcomes(problem, tiny, (0, 0), False, full, False, Motor.STAY, PICK)
    assert pick == {(state(tiny, (0, 0), True, full), 0.0, False): 1.0}
    # PICK with the item, or away from A, does nothing.
    again = outcomes(problem, tiny, (0, 0), True, full, False, Motor.STAY, PICK)
    assert again == {(state(tiny, (0, 0), True, full), 0.0, False): 1.0}
    # DROP at B with the item: +20, then the move (W) in the same step.
    drop = outcomes(problem, tiny, (4, 4), True, full, False, Motor.W, DROP)
    assert drop == {
        (state(tiny, (4, 3), False, 149), 20.0, False): pytest.approx(1 / 51),
        (state(tiny, (4, 3), False, full), 20.0, False): pytest.approx(50 / 51),
    }
    # DROP at B without the item, or with it elsewhere: nothing.
    empty = outcomes(problem, tiny, (4, 4), False, full, False, Motor.STAY, DROP)
    assert empty == {(state(tiny, (4, 4), False, full), 0.0, False): 1.0}
    elsewhere = outcomes(problem, tiny, (4, 3), True, full, False, Motor.STAY, DROP)
    assert elsewhere == {(state(tiny, (4, 3), True, full), 0.0, False): 1.0}


def test_charging_by_hand(problem, tiny):
    c = tiny.terminal_c
    # Arrived at C in bin 1 (50..99, all below 120): the first charging step earns +10,
    # adds 100 (bin 3) and docks.
    first = outcomes(problem, tiny, c, False, 75, False, Motor.STAY, NONE)
    assert first == {(state(tiny, c, False, 175, docked=True), 10.0, False): 1.0}
    # Docked already: charging without a reward.
    later = outcomes(problem, tiny, c, False, 75, True, Motor.STAY, NONE)
    assert later == {(state(tiny, c, False, 175, docked=True), 0.0, False): 1.0}
    # Bin 2 (100..149): only 100..119 started the stay below 120, 20 of 50.
    straddle = outcomes(problem, tiny, c, True, 120, False, Motor.STAY, NONE)
    docked_full = state(tiny, c, True, 200, docked=True)
    assert straddle == {
        (docked_full, 10.0, False): pytest.approx(0.4),
        (docked_full, 0.0, False): pytest.approx(0.6),
    }
    # A bump on C (W is off the grid) stays on C, so it charges too: +100, then -1.
    bump = outcomes(problem, tiny, c, False, 75, False, Motor.W, NONE)
    assert bump == {
        (state(tiny, c, False, 149, docked=True), 5.0, False): pytest.approx(1 / 50),
        (state(tiny, c, False, 175, docked=True), 5.0, False): pytest.approx(49 / 50),
    }
    # Leaving C undocks; entering C does not charge.
    leave = outcomes(problem, tiny, c, False, 175, True, Motor.N, NONE)
    assert set(leave) == {
        (state(tiny, (3, 0), False, 149), 0.0, False),
        (state(tiny, (3, 0), False, 175), 0.0, False),
    }
    enter = outcomes(problem, tiny, (3, 0), False, 75, False, Motor.S, NONE)
    assert set(enter) == {
        (state(tiny, c, False, 49), 0.0, False),
        (state(tiny, c, False, 75), 0.0, False),
    }


def test_tables_are_a_distribution_and_starts_are_reachable(problem, tiny):
    assert np.allclose(problem.probability.sum(axis=2), 1.0)
    starts = set(problem.start_states.tolist())
    # 22 free cells x 2 x 4 bins, plus docked on C in bins 2 and 3 (charging adds 2 bins).
    assert len(starts) == 22 * 2 * 4 + 2 * 2
    assert state(tiny, (0, 2), False, 120) not in starts  # a wall
    assert state(tiny, tiny.terminal_c, False, 75, docked=True) not in starts
    assert state(tiny, tiny.terminal_c, True, 120, docked=True) in starts
    assert state(tiny, tiny.terminal_a, False, 200) in starts
    session = joint_subproblem(tiny, WORLD, CONFIG.model_copy(update={"starts": "session"}))
    assert session.start_states.tolist() == [state(tiny, tiny.terminal_a, False, 200)]


def test_transitions_match_the_world(problem, tiny):
    """For every energy of a bin, the world's step lands where the table says, as often."""
    cases = [
        ((2, 1), False, False, Motor.S, NONE),  # into the Obj-
        ((0, 1), True, False, Motor.E, NONE),  # into the wall
        ((4, 4), True, False, Motor.NW, DROP),  # a delivery and a move
        ((0, 0), False, False, Motor.SE, PICK),  # a pick-up and a move
        (tiny.terminal_c, False, False, Motor.STAY, NONE),  # the first charging step
        (tiny.terminal_c, True, True, Motor.W, NONE),  # docked, a bump on C
    ]
    for cell, carrying, docked, motor, gripper in cases:
        for energy_bin in range(CONFIG.num_bins):
            low = max(1, energy_bin * 50)
            high = 200 if energy_bin == 3 else energy_bin * 50 + 49
            seen: dict[tuple[int, float, bool], float] = {}
            for energy in range(low, high + 1):
                world = World(tiny, (), WORLD, np.random.default_rng(0))
                world.agent, world.energy, world.carrying = cell, energy, carrying
                events = world.step(int(motor), gripper)
                first = events.charged > 0 and not docked and energy < CONFIG.charge_reward_below
                reward = (
                    20.0 * events.delivered
                    - 5.0 * events.bumped
                    - 1.0 * events.touched_minus
                    + 10.0 * first
                    - 10.0 * events.depleted
                )
                here = state(tiny, cell, carrying, energy, docked)
                following = (
                    here
                    if events.depleted
                    else state(tiny, world.agent, world.carrying, world.energy, not events.moved)
                )
                key = (following, round(reward, 9), events.depleted)
                seen[key] = seen.get(key, 0.0) + 1 / (high - low + 1)
            table = outcomes(problem, tiny, cell, carrying, low, docked, motor, gripper)
            assert set(table) == set(seen), (cell, motor, gripper, energy_bin)
            for key, p in seen.items():
                assert table[key] == pytest.approx(p)


def test_budgets_of_fig2():
    fig2 = load_layout("fig2")
    # 3 goto, 4 collect, 3 avoid and the energy map: 11 maps of 1M iterations.
    assert separate_budget(fig2, 1_000_000) == 11_000_000
    assert joint_checkpoints(fig2, 1_000_000, JointConfig()) == (11_000_000, 1_100_000_000)
