"""The k-step ``avoid_mobj`` map: an avoid map that looks ahead (SPEC 2, [ours]).

SPEC 2's one-step map (:func:`.avoidance.avoid_mobj`) moves its one object at
constant velocity. With king moves the robot can then always step out of the
way at the last moment, so value iteration finds no value in stepping aside
earlier: its only negative entries are the moves onto the object's next cell
(and the swaps), which the Move primitive's prediction filter already
refuses. This map, chosen by ``training.avoid_mobj_horizon = k`` (k >= 2),
knows more:

- the object's moves are drawn as the world draws them: after the move the
  state shows, each next one follows :func:`~attentional.world.displacements.displacement_chain`
  (it keeps its direction, turns or reverses where generated paths do, pauses
  when erratic);
- a move onto a cell that the object reaches within ``k`` steps costs: the
  step's reward adds ``-10`` (the moving-collision reward) times the
  probability that the object, moving on as the world draws it, enters the
  robot's new cell in the next ``k - 1`` steps should the robot stay there
  (:func:`reach_probability`, averaged over the object's next move, so that
  the reward is one of the state and the move alone, as in every other map,
  and Q-learning does not chase the noise of a drawn outcome). A collision
  itself costs -10 as before.

The state is the one-step map's (the nearest object's offset and next
displacement, or "none"), so the agent reads it the same way; the agent adds
the map's values over every object in range (SPEC 3.4). Outcomes are the
object's next displacement, with its probability: Q-learning samples them,
value iteration sums them, as for every map.
"""

from __future__ import annotations

from attentional.learning.avoidance import Outcome, mobj_step, pack_outcomes
from attentional.learning.config import TrainingConfig
from attentional.learning.mdp import SubProblem
from attentional.learning.states import DISPLACEMENTS, MOBJ_ENCODING, NUM_DISPLACEMENTS, window
from attentional.world.config import WorldConfig
from attentional.world.displacements import DisplacementChain, displacement_chain
from attentional.world.grid import Cell, moves
from attentional.world.objects import MOVING_COLLISION_REWARD


class ReachProbability:
    """Chances that an object reaches a standing robot, memoised for one chain.

    Call it as :func:`reach_probability` without the chain.
    """

    def __init__(self, chain: DisplacementChain) -> None:
        self.chain = chain
        self._known: dict[tuple[Cell, Cell, int], float] = {}

    def __call__(self, relative: Cell, displacement: Cell, steps: int) -> float:
        """See :func:`reach_probability`."""
        if steps <= 0:
            return 0.0
        key = (relative, displacement, steps)
        known = self._known.get(key)
        if known is not None:
            return known
        after = (relative[0] + displacement[0], relative[1] + displacement[1])
        if after == (0, 0):
            chance = 1.0
        else:
            chance = sum(
                p * self(after, following, steps - 1)
                for following, p in self.chain.following(displacement)
            )
        self._known[key] = chance
        return chance


def reach_probability(
    relative: Cell, displacement: Cell, steps: int, chain: DisplacementChain
) -> float:
    """Probability that an object enters a standing robot's cell within ``steps`` moves.

    Args:
        relative: The object's cell minus the robot's.
        displacement: The object's next move; each later one is drawn from ``chain``
            given the one before.
        steps: How many moves to look at (0: none, probability 0).
        chain: How one move follows another.
    """
    return ReachProbability(chain)(relative, displacement, steps)


def avoid_mobj_ahead(
    config: TrainingConfig, world: WorldConfig, chain: DisplacementChain | None = None
) -> SubProblem:
    """The k-step ``avoid_mobj`` map, ``k = config.avoid_mobj_horizon`` (module docstring).

    Args:
        config: Training settings: the horizon k, the attention range R, the episode cap.
        world: World settings: connectivity, and the pauses the chain is drawn from.
        chain: The objects' moves (the world's generated ones, :func:`displacement_chain`
            of ``world.p_pause`` and ``world.erratic_fraction``, if None).

    Raises:
        ValueError: For a horizon below 2 (the one-step map is :func:`.avoidance.avoid_mobj`).
    """
    horizon = config.avoid_mobj_horizon
    if horizon < 2:
        raise ValueError(f"a k-step avoid_mobj map needs k >= 2, not {horizon}")
    if chain is None:
        chain = displacement_chain(world.p_pause, world.erratic_fraction)
    reach = ReachProbability(chain)
    steps = moves(world.connectivity)
    seen = window(config.attention_range)
    outcomes: list[list[list[Outcome]]] = [[] for _ in range(seen.num_mobj_states)]
    for index in range(seen.num_offsets):
        offset = seen.index_offset(index)
        for d_index, displacement in enumerate(DISPLACEMENTS):
            row: list[list[Outcome]] = []
            for move in steps:
                relative, collided = mobj_step(offset, displacement, move)
                nexts = chain.following(displacement)
                # The move's cost is its expectation over the object's next moves, the same
                # in every outcome: a reward of the state and move alone, as in every map.
                threat = sum(p * reach(relative, following, horizon - 1) for following, p in nexts)
                reward = (MOVING_COLLISION_REWARD if collided else 0.0) + (
                    MOVING_COLLISION_REWARD * threat
                )
                is_seen = seen.contains(relative)
                row.append(
                    [
                        (
                            seen.mobj_state_of(relative, following) if is_seen else seen.no_mobj,
                            reward,
                            p,
                        )
                        for following, p in nexts
                    ]
                )
            outcomes[index * NUM_DISPLACEMENTS + d_index] = row
    outcomes[seen.no_mobj] = [[(seen.no_mobj, 0.0, 1.0)] for _ in steps]
    return pack_outcomes(
        "avoid_mobj",
        MOBJ_ENCODING,
        outcomes,
        config.avoid_episode_cap,
        "value_iteration",
    )
