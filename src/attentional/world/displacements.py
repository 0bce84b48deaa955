"""How a generated moving object's next move follows its last one (SPEC 1.4, 2).

The generator (:func:`~attentional.world.moving.generate_moving_objects`)
draws each object's path from a fixed set of shapes: a patrol (a straight
leg in one of :data:`~attentional.world.moving.PATROL_DIRECTIONS`, walked
back and forth) or a loop (a rectangle's perimeter, either way round), and
starts it at a uniformly drawn cell of its cycle; an erratic object pauses
with the world's ``p_pause`` at each step instead of advancing. Seen one
move at a time, such an object keeps its direction, turns where its path
turns, and pauses at random.

:func:`displacement_chain` sums this up exactly, as the probability of each
pair (this move, next move) of a generated object at a step drawn at random:
every shape with the probability the generator gives it, every cell of its
cycle alike (the start is uniform and each step advances one cell, so every
cell is equally likely at every step), erratic pauses included. Its rows,
normalised, are a Markov chain over the nine displacements (king-move order,
0 = standing still): the objects' moves "as the world draws them", which
the k-step ``avoid_mobj`` map (:mod:`attentional.learning.avoidance`) is
trained on. The shapes are those the generator draws before the layout
refuses any (a path through a wall is drawn again); route changes (SPEC 1.4
v2) are not in it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from attentional.world.grid import Cell, moves
from attentional.world.moving import (
    MAX_LOOP_SIDE,
    MAX_PATROL_LENGTH,
    MIN_LOOP_SIDE,
    MIN_PATROL_LENGTH,
    PATROL_DIRECTIONS,
    PATROL_SHARE,
    loop_path,
    patrol_path,
)

DISPLACEMENTS: tuple[Cell, ...] = moves(8)
"""The nine one-step displacements of a moving object, in king-move order (0 = still)."""
_INDEX = {displacement: i for i, displacement in enumerate(DISPLACEMENTS)}

Shape = tuple[float, tuple[Cell, ...]]
"""``(probability, the displacements of one cycle of the path)``."""


def cycle_displacements(path: Sequence[Cell]) -> tuple[Cell, ...]:
    """The displacement from each cell of a cyclic path to the next (the last to the first)."""
    following = [*path[1:], path[0]]
    return tuple((b[0] - a[0], b[1] - a[1]) for a, b in zip(path, following, strict=True))


def generated_shapes() -> tuple[Shape, ...]:
    """Every path shape the generator draws, with the probability it draws it.

    A patrol (:data:`~attentional.world.moving.PATROL_SHARE`): one of the
    directions, a length of ``MIN_PATROL_LENGTH .. MAX_PATROL_LENGTH`` moves, alike.
    A loop (the rest): a height and a width of ``MIN_LOOP_SIDE .. MAX_LOOP_SIDE``,
    clockwise or not, alike.
    """
    lengths = range(MIN_PATROL_LENGTH, MAX_PATROL_LENGTH + 1)
    sides = range(MIN_LOOP_SIDE, MAX_LOOP_SIDE + 1)
    patrol = PATROL_SHARE / (len(PATROL_DIRECTIONS) * len(lengths))
    loop = (1.0 - PATROL_SHARE) / (len(sides) * len(sides) * 2)
    shapes: list[Shape] = []
    for d_row, d_col in PATROL_DIRECTIONS:
        for length in lengths:
            path = patrol_path((0, 0), (length * d_row, length * d_col))
            shapes.append((patrol, cycle_displacements(path)))
    for height in sides:
        for width in sides:
            for clockwise in (True, False):
                path = loop_path((0, 0), (height, width), clockwise)
                shapes.append((loop, cycle_displacements(path)))
    return tuple(shapes)


@dataclass(frozen=True, eq=False)
class DisplacementChain:
    """The moves of a generated object, one after another, as a Markov chain.

    Attributes:
        joint: ``(9, 9)``: the probability that an object's move at a random step is
            ``DISPLACEMENTS[i]`` and its next one ``DISPLACEMENTS[j]``; sums to 1.
    """

    joint: np.ndarray

    def __post_init__(self) -> None:
        joint = np.array(self.joint, dtype=np.float64)
        if joint.shape != (len(DISPLACEMENTS),) * 2 or np.any(joint < 0):
            raise ValueError("a displacement chain's joint is 9 x 9 and not negative")
        if not np.isclose(joint.sum(), 1.0):
            raise ValueError(f"a displacement chain's joint sums to {joint.sum()}, not 1")
        joint.setflags(write=False)
        object.__setattr__(self, "joint", joint)

    @property
    def shares(self) -> np.ndarray:
        """``(9,)``: how often each displacement is an object's move at a random step."""
        return self.joint.sum(axis=1)

    def following(self, displacement: Cell) -> list[tuple[Cell, float]]:
        """The next move after ``displacement``: ``(move, probability)``, in king-move order.

        Only moves that can happen are listed. After a move no generated object
        makes (a standing object, when none pauses), the object keeps it.
        """
        row = self.joint[_INDEX[displacement]]
        total = float(row.sum())
        if total <= 0.0:
            return [(displacement, 1.0)]
        return [(d, float(p) / total) for d, p in zip(DISPLACEMENTS, row, strict=True) if p > 0]


def displacement_chain(
    p_pause: float, erratic_fraction: float, shapes: Sequence[Shape] | None = None
) -> DisplacementChain:
    """The chain of a generated object's moves (the module docstring says how).

    At a step drawn at random, an object of a shape with cycle displacements
    ``d_0 .. d_{L-1}`` is at each cell ``i`` with probability ``1 / L``. Not
    erratic, its move is ``d_i`` and its next ``d_{i+1}``. Erratic (share
    ``erratic_fraction``), with ``p = p_pause``: it advances (``1 - p``, move
    ``d_i``) and then advances again (``1 - p``, ``d_{i+1}``) or pauses (``p``,
    still); or it pauses (``p``, still) and then advances (``1 - p``, ``d_i``)
    or pauses again (``p``).

    Args:
        p_pause: The world's pause probability of an erratic object.
        erratic_fraction: The share of generated objects that are erratic.
        shapes: The path shapes and their probabilities (:func:`generated_shapes` if None).
    """
    shapes = generated_shapes() if shapes is None else shapes
    joint = np.zeros((len(DISPLACEMENTS), len(DISPLACEMENTS)))
    still, p, erratic = _INDEX[(0, 0)], p_pause, erratic_fraction
    for weight, cycle in shapes:
        share = weight / len(cycle)
        for i, move in enumerate(cycle):
            this, following = _INDEX[move], _INDEX[cycle[(i + 1) % len(cycle)]]
            joint[this, following] += share * (1.0 - erratic)
            joint[this, following] += share * erratic * (1.0 - p) * (1.0 - p)
            joint[this, still] += share * erratic * (1.0 - p) * p
            joint[still, this] += share * erratic * p * (1.0 - p)
            joint[still, still] += share * erratic * p * p
    return DisplacementChain(joint / joint.sum())
