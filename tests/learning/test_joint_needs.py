"""The joint table in a world with a need beside energy: its states, outcomes and size by hand,
its transitions against the world's, and its refusal of a table too large to make."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

from attentional.errors import InputError
from attentional.learning.joint import JointConfig, joint_action
from attentional.learning.joint_mdp import joint_subproblem
from attentional.learning.joint_space import (
    JOINT_BUILD_BYTES_PER_ENTRY,
    JOINT_MAX_BYTES,
    joint_num_outcomes,
    joint_refusal,
    joint_space,
    joint_table_bytes,
)
from attentional.world.config import NeedConfig, WorldConfig
from attentional.world.dynamics import World
from attentional.world.grid import Gripper, Motor
from attentional.world.layout import parse_layout

WELL = """\
A..#W
.....
.....
.....
C...B
"""
"""A (0, 0), W (0, 4), C (4, 0), B (4, 4); a wall at (0, 3); no Obj+ or Obj-."""
WATER = NeedConfig(
    name="water", station="W", capacity=90, step_cost=1, move_cost=1, restore_rate=40, reward=7.0
)
WORLD = WorldConfig(max_energy=200, charge_rate=100, needs=(WATER,))
# Energy in bins of 50 (1..49, 50..99, 100..200); water in bins of ceil(90 / 3) = 30 (1..29,
# 30..59, 60..90). The first restoring step of a stay earns its reward below 120 / 200 = 0.6
# of the capacity: energy below 120, water below 54.
CONFIG = JointConfig(num_bins=3, charge_reward_below=120)
NONE = int(Gripper.NONE)


@pytest.fixture(scope="module")
def well():
    return parse_layout(WELL, "<well>", name="well")


@pytest.fixture(scope="module")
def problem(well):
    return joint_subproblem(well, WORLD, CONFIG)


def state(well, cell, energy, water, docked=False, carrying=False):
    return joint_space(well, WORLD, CONFIG).state(cell, carrying, (energy, water), docked)


def outcomes(problem, s, motor, gripper=NONE):
    found: dict[tuple[int, float, bool], float] = {}
    for k in range(problem.num_outcomes):
        p = float(problem.probability[s, joint_action(int(motor), gripper), k])
        if p > 0:
            key = (
                int(problem.next_state[s, joint_action(int(motor), gripper), k]),
                round(float(problem.reward[s, joint_action(int(motor), gripper), k]), 9),
                bool(problem.is_terminal[s, joint_action(int(motor), gripper), k]),
            )
            found[key] = found.get(key, 0.0) + p
    return found


def test_the_numbering_by_hand(well):
    space = joint_space(well, WORLD, CONFIG)
    # 3 x 3 level indices, energy's bin the first digit; 25 cells and the 2 stations, 2 items.
    assert space.num_levels == 9 and space.num_states == (25 + 2) * 2 * 9 == 486
    assert space.stations == ((4, 0), (0, 4))
    assert space.level_index((200, 90)) == 2 * 3 + 2 and space.level_index((49, 30)) == 1
    assert space.bins_of(7) == (2, 1)
    # Undocked: (L * 2 + carrying) * 25 + cell; docked: 9 * 2 * 25 + (station * 9 + L) * 2 + item.
    assert state(well, (1, 2), 120, 35, carrying=True) == ((2 * 3 + 1) * 2 + 1) * 25 + 7
    assert state(well, (0, 4), 60, 10, docked=True) == 450 + (1 * 9 + 3) * 2
    assert state(well, (4, 0), 60, 10, docked=True) == 450 + (0 * 9 + 3) * 2
    assert state(well, (2, 2), 60, 10, docked=True) == state(well, (2, 2), 60, 10)


def test_a_restoring_step_at_the_station_by_hand(well, problem):
    """Water in bin 1 (30..59) + 40, capped at 90, then 1 for the step: all in bin 2; 30..53
    (24 of 30) started below 54 and earn the 7 of the first restoring step of a stay."""
    w = (0, 4)
    first = outcomes(problem, state(well, w, 150, 40), Motor.STAY)
    docked = state(well, w, 150, 70, docked=True)
    assert first == {
        (docked, 7.0, False): pytest.approx(0.8),
        (docked, 0.0, False): pytest.approx(0.2),
    }
    # Docked already: no reward; the energy pays nothing for a STAY (idle_cost 0).
    assert outcomes(problem, docked, Motor.STAY) == {(docked, 0.0, False): 1.0}


def test_a_move_costs_each_need_its_own_and_the_product_of_outcomes(well, problem):
    """Energy 100..200 (101 values) pays 1, water 60..90 (31 values) pays 1 + 1: energy leaves
    its bin from 100 alone, water from 60 and 61; each combination with the product."""
    moved = outcomes(problem, state(well, (2, 2), 150, 75), Motor.E)
    e_stays, w_stays = 100 / 101, 29 / 31
    assert moved == {
        (state(well, (2, 3), 99, 59), 0.0, False): pytest.approx((1 - e_stays) * (1 - w_stays)),
        (state(well, (2, 3), 99, 75), 0.0, False): pytest.approx((1 - e_stays) * w_stays),
        (state(well, (2, 3), 150, 59), 0.0, False): pytest.approx(e_stays * (1 - w_stays)),
        (state(well, (2, 3), 150, 75), 0.0, False): pytest.approx(e_stays * w_stays),
    }
    # Water in bin 0 (1..29) paying 2: 1 and 2 run out, -10 and the end of the episode.
    dry = outcomes(problem, state(well, (2, 2), 150, 20), Motor.E)
    assert dry[(state(well, (2, 2), 150, 20), -10.0, True)] == pytest.approx(2 / 29)


def test_transitions_match_the_world(well, problem):
    """For every energy and water of a pair of bins, the world's step lands where the table
    says, as often, with the table's reward."""
    cases = [
        ((2, 2), False, Motor.E, NONE),  # a move: both pay
        ((0, 4), False, Motor.STAY, NONE),  # restoring water at W
        ((0, 4), True, Motor.N, NONE),  # docked at W, a bump: restores, pays the move
        ((4, 0), False, Motor.STAY, NONE),  # charging at C: water pays its step
        ((4, 4), False, Motor.W, NONE),  # leaving B
    ]
    space = joint_space(well, WORLD, CONFIG)
    for cell, docked, motor, gripper in cases:
        for index in range(space.num_levels):
            e_bin, w_bin = space.bins_of(index)
            energies = range(max(1, e_bin * 50), 200 + 1 if e_bin == 2 else e_bin * 50 + 50)
            waters = range(max(1, w_bin * 30), 90 + 1 if w_bin == 2 else w_bin * 30 + 30)
            seen: dict[tuple[int, float, bool], float] = {}
            for energy in energies:
                for water in waters:
                    world = World(well, (), WORLD, np.random.default_rng(0))
                    world.agent, world.energy, world.levels = cell, energy, [water]
                    events = world.step(int(motor), gripper)
                    stays = not events.moved
                    reward = (
                        -5.0 * events.bumped
                        + 10.0 * (stays and cell == (4, 0) and not docked and energy < 120)
                        + 7.0 * (stays and cell == (0, 4) and not docked and water < 54)
                        - 10.0 * events.depleted
                    )
                    here = space.state(cell, False, (energy, water), docked)
                    at_station = stays and world.agent in space.stations
                    following = (
                        here
                        if events.depleted
                        else space.state(world.agent, False, (world.energy, *world.levels),
                                         at_station)
                    )  # fmt: skip
                    key = (following, round(reward, 9), events.depleted)
                    seen[key] = seen.get(key, 0.0) + 1 / (len(energies) * len(waters))
            table = outcomes(problem, space.state_at(cell, False, index, docked), motor, gripper)
            assert set(table) == set(seen), (cell, motor, index)
            for key, p in seen.items():
                assert table[key] == pytest.approx(p)


def test_its_size_by_hand(well, problem):
    """486 states x 27 actions x 2 x 2 outcomes (each need stays or leaves its bin, or is
    split by the restoring threshold), at 105 bytes each while it is built."""
    assert joint_num_outcomes(well, WORLD, CONFIG) == 4 == problem.num_outcomes
    assert problem.next_state.shape == (486, 27, 4)
    assert joint_table_bytes(well, WORLD, CONFIG) == 486 * 27 * 4 * JOINT_BUILD_BYTES_PER_ENTRY
    assert np.allclose(problem.probability.sum(axis=2), 1.0)
    assert joint_refusal(well, WORLD, CONFIG) is None


def test_a_table_too_large_is_refused_in_one_line_before_anything_is_allocated():
    """20 x 20 open cells, C and W: (400 + 2) x 2 x 20^2 states x 27 x 6 outcomes x 105 bytes,
    about 5.5 GB: above 2 GiB. Energy alone: 20 times fewer states, 2 times fewer outcomes."""
    rows = ["." * 20 for _ in range(20)]
    rows[0] = "A" + "." * 18 + "B"
    rows[19] = "C" + "." * 18 + "W"
    open_room = parse_layout("\n".join(rows) + "\n", "<room>", name="room")
    world = WorldConfig(needs=(NeedConfig(name="water", station="W"),))
    size = joint_table_bytes(open_room, world)
    assert size == 402 * 2 * 400 * 27 * 6 * 105 > JOINT_MAX_BYTES
    refusal = joint_refusal(open_room, world)
    assert refusal == (
        "the joint table of room with 2 needs (321,600 states x 27 actions x 6 outcomes) would"
        " take 5.1 GiB to make, above its 2 GiB limit"
    )
    assert joint_refusal(open_room, WorldConfig()) is None
    tracemalloc.start()
    with pytest.raises(InputError, match="rule 'joint': the joint table of room with 2 needs"):
        joint_subproblem(open_room, world)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert peak < 1 << 20


def test_the_sizes_of_its_docstring_on_a_30_x_50_layout():
    """Any 30 x 50 layout with an Obj- and the three stations: states (1500 + stations) x 2 x
    20^needs, outcomes 3 x 2^(needs - 1), 105 bytes each while it is built."""
    rows = ["." * 50 for _ in range(30)]
    rows[0], rows[29] = "A" + "." * 48 + "B", "C" + "." * 23 + "W" + "F" + "H" + "." * 23
    rows[15] = "." * 25 + "-" + "." * 24
    layout = parse_layout("\n".join(rows) + "\n", "<g>", name="g")
    needs = tuple(NeedConfig(name=s.lower(), station=s) for s in "WFH")
    found = []
    for count in range(4):
        world = WorldConfig(needs=needs[:count])
        space = joint_space(layout, world)
        size = joint_table_bytes(layout, world)
        found.append((space.num_states, joint_num_outcomes(layout, world, JointConfig()), size))
    assert found == [
        (60_040, 3, 510_640_200),
        (1_201_600, 6, 20_439_216_000),
        (24_048_000, 12, 818_112_960_000),
        (481_280_000, 24, 32_746_291_200_000),
    ]
    assert [round(size / 2**30, 2) for *_, size in found] == [0.48, 19.04, 761.93, 30497.36]
