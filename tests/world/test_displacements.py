"""The chain of a generated moving object's moves, against hand-worked shapes and the generator."""

from __future__ import annotations

import numpy as np
import pytest

from attentional.world.displacements import (
    DISPLACEMENTS,
    DisplacementChain,
    cycle_displacements,
    displacement_chain,
    generated_shapes,
)
from attentional.world.layout import parse_layout
from attentional.world.moving import generate_moving_objects, patrol_path

STILL, E, W = (0, 0), (0, 1), (0, -1)
TWO_CELL_PATROL = ((1.0, cycle_displacements(patrol_path((0, 0), (0, 2)))),)
"""One shape: a patrol of 2 moves east and back, E E W W."""


def _following(chain: DisplacementChain, move: tuple[int, int]) -> dict[tuple[int, int], float]:
    return dict(chain.following(move))


def test_a_patrol_of_two_moves_without_pauses() -> None:
    assert TWO_CELL_PATROL[0][1] == (E, E, W, W)
    chain = displacement_chain(0.1, 0.0, TWO_CELL_PATROL)
    # Each cell of the cycle a quarter of the steps: E->E, E->W, W->W, W->E.
    assert _following(chain, E) == pytest.approx({E: 0.5, W: 0.5})
    assert _following(chain, W) == pytest.approx({E: 0.5, W: 0.5})
    assert chain.shares[DISPLACEMENTS.index(E)] == pytest.approx(0.5)
    assert _following(chain, (1, 0)) == {(1, 0): 1.0}  # a move it never makes: kept


def test_the_same_patrol_erratic_by_hand() -> None:
    # p = 0.1: per cell (1/4), advance-advance 0.81, advance-pause 0.09, pause-advance 0.09,
    # pause-pause 0.01. E->E = E->W = 0.2025, E->still = 0.045 (two cells start with E),
    # still->E = still->W = 0.045, still->still = 4 x 0.0025 = 0.01.
    chain = displacement_chain(0.1, 1.0, TWO_CELL_PATROL)
    i = {d: DISPLACEMENTS.index(d) for d in (STILL, E, W)}
    assert chain.joint[i[E], i[E]] == pytest.approx(0.2025)
    assert chain.joint[i[E], i[STILL]] == pytest.approx(0.045)
    assert chain.joint[i[STILL], i[W]] == pytest.approx(0.045)
    assert chain.joint[i[STILL], i[STILL]] == pytest.approx(0.01)
    assert _following(chain, E) == pytest.approx({STILL: 0.1, E: 0.45, W: 0.45})
    assert _following(chain, STILL) == pytest.approx({STILL: 0.1, E: 0.45, W: 0.45})
    assert chain.joint.sum() == pytest.approx(1.0)


def test_the_generator_s_shapes_add_up() -> None:
    shapes = generated_shapes()
    assert len(shapes) == 4 * 10 + 5 * 5 * 2  # patrols: 4 directions x 10 lengths; loops
    assert sum(p for p, _ in shapes) == pytest.approx(1.0)
    chain = displacement_chain(0.05, 0.2)
    for move in DISPLACEMENTS:
        assert sum(p for _, p in chain.following(move)) == pytest.approx(1.0)
    # A diagonal move only ever comes from a patrol: it keeps on or reverses (or pauses).
    assert set(_following(chain, (1, 1))) == {STILL, (1, 1), (-1, -1)}
    # A patrol of L moves reverses once in L: 1 - E[1/L] over L = 2..11 keep on.
    keep = 1.0 - np.mean([1.0 / length for length in range(2, 12)])
    no_pause = displacement_chain(0.0, 0.0)
    assert _following(no_pause, (1, 1))[(1, 1)] == pytest.approx(keep)


def test_the_chain_is_what_the_generator_draws() -> None:
    """Objects generated on an open layout move, cell after cell, as the chain says."""
    rows = ["." * 60 for _ in range(60)]
    rows[0] = "A" + "." * 58 + "B"
    rows[59] = "C" + "." * 59
    layout = parse_layout("\n".join(rows) + "\n")
    objects = generate_moving_objects(
        layout, np.random.default_rng(7), count=3000, erratic_fraction=0.0
    )
    joint = np.zeros((9, 9))
    for obj in objects:
        cycle = cycle_displacements(obj.path)
        for i, move in enumerate(cycle):
            following = cycle[(i + 1) % len(cycle)]
            joint[DISPLACEMENTS.index(move), DISPLACEMENTS.index(following)] += 1 / len(cycle)
    drawn = DisplacementChain(joint / joint.sum())
    expected = displacement_chain(0.0, 0.0)
    assert np.abs(drawn.joint - expected.joint).max() < 0.01
    for move in DISPLACEMENTS[1:]:
        for following, p in expected.following(move):
            assert _following(drawn, move).get(following, 0.0) == pytest.approx(p, abs=0.03)


def test_a_bad_joint_is_refused() -> None:
    with pytest.raises(ValueError, match="9 x 9"):
        DisplacementChain(np.ones((3, 3)) / 9)
    with pytest.raises(ValueError, match="sums to"):
        DisplacementChain(np.ones((9, 9)))
