"""Quality of an ``avoid_mobj`` map: collisions when the prediction is wrong (SPEC 2, [ours]).

In its own sub-problem an ``avoid_mobj`` map always knows the object's next
move, and any map worth the name then never collides: king moves always
leave a way out. What tells maps apart is what the robot meets: a prediction
that can be wrong. So a map is judged in an arena where the object moves as
the world draws its moves (:func:`~attentional.world.displacements.displacement_chain`:
turns, reversals, erratic pauses) while the map is read at the object's
*last* move, the prediction of a forward model without data (constant
velocity, SPEC 3.5).

An episode starts with the object at an offset of the window drawn
uniformly, its last move drawn as often as objects make it
(:attr:`~attentional.world.displacements.DisplacementChain.shares`), and
runs ``avoid_episode_cap`` steps (20); at each step the robot takes the
map's greedy move at that state (ties shared alike, the expectation of the
seeded random tie rule), the object moves, SPEC 1.5's collision rules
apply, and an object that leaves the window is gone. Everything is summed
exactly over the outcomes (no sampling):

- ``collision_free``: the probability of an episode without a collision
  (the analogue of a goto map's greedy success);
- ``collisions_per_episode``: the expected number of collisions in one.

The same figures judge every horizon, so the one-step map and a k-step one
compare on one scale.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from attentional.learning.avoidance import mobj_step
from attentional.learning.policy import TIE_TOLERANCE, tie_mask
from attentional.learning.states import DISPLACEMENTS, NUM_DISPLACEMENTS, Window, window
from attentional.world.displacements import DisplacementChain
from attentional.world.grid import moves


@dataclass(frozen=True)
class MobjQuality:
    """How often an ``avoid_mobj`` map's greedy policy collides when the prediction is wrong.

    Attributes:
        collision_free: Probability of an episode without a moving collision.
        collisions_per_episode: Expected moving collisions in one episode.
    """

    collision_free: float
    collisions_per_episode: float

    def as_json(self) -> dict[str, float | None]:
        """The two figures of ``quality.json``."""
        return {
            "collision_free": self.collision_free,
            "collisions_per_episode": self.collisions_per_episode,
        }


def predicted_arena(
    seen: Window, chain: DisplacementChain, connectivity: int = 8
) -> tuple[np.ndarray, np.ndarray]:
    """The arena of the quality figures as two ``(S, A, S)`` tables over ``avoid_mobj`` states.

    A state is an object's offset and its *last* move (or "none"); the object's
    next move follows ``chain`` from it.

    Returns:
        ``(moving, colliding)``: the probability of each next state after each action,
        and the part of it that comes with a collision.
    """
    steps = moves(connectivity)
    num_states = seen.num_mobj_states
    moving = np.zeros((num_states, len(steps), num_states))
    colliding = np.zeros_like(moving)
    for index in range(seen.num_offsets):
        offset = seen.index_offset(index)
        for d_index, last in enumerate(DISPLACEMENTS):
            state = index * NUM_DISPLACEMENTS + d_index
            for action, move in enumerate(steps):
                for displacement, p in chain.following(last):
                    relative, collided = mobj_step(offset, displacement, move)
                    following = (
                        seen.mobj_state_of(relative, displacement)
                        if seen.contains(relative)
                        else seen.no_mobj
                    )
                    moving[state, action, following] += p
                    if collided:
                        colliding[state, action, following] += p
    moving[seen.no_mobj, :, seen.no_mobj] = 1.0
    return moving, colliding


def mobj_quality(
    q: np.ndarray,
    chain: DisplacementChain,
    attention_range: int = 3,
    episode_steps: int = 20,
    connectivity: int = 8,
    tolerance: float = TIE_TOLERANCE,
) -> MobjQuality:
    """The two figures of an ``avoid_mobj`` map (the module docstring says how).

    Args:
        q: The map, ``(S, A)`` over the ``avoid_mobj`` states of ``attention_range``.
        chain: How the object's moves follow one another.
        attention_range: R the map is built for.
        episode_steps: Steps of an episode.
        connectivity: The robot's moves.
        tolerance: Tie tolerance of the greedy choice.

    Raises:
        ValueError: If ``q`` is not a map of ``avoid_mobj`` states of R.
    """
    seen = window(attention_range)
    if q.shape != (seen.num_mobj_states, len(moves(connectivity))):
        raise ValueError(
            f"a Q table of shape {q.shape} is not an avoid_mobj map of R = {attention_range}"
        )
    moving, colliding = predicted_arena(seen, chain, connectivity)
    ties = tie_mask(q, tolerance)
    policy = ties / ties.sum(axis=1, keepdims=True)
    step = np.einsum("sa,sat->st", policy, moving)
    hit = np.einsum("sa,sat->st", policy, colliding)
    start = np.zeros(seen.num_mobj_states)
    start[: seen.no_mobj] = np.tile(chain.shares, seen.num_offsets) / seen.num_offsets
    anywhere, unhurt, collisions = start, start, 0.0
    for _ in range(episode_steps):
        collisions += float(anywhere @ hit.sum(axis=1))
        anywhere, unhurt = anywhere @ step, unhurt @ (step - hit)
    return MobjQuality(collision_free=float(unhurt.sum()), collisions_per_episode=collisions)
