"""Greatest mass: the move with the largest weighted sum of every candidate's values.

Russell & Zimdars, "Q-Decomposition for Reinforcement Learning Agents" (ICML
2003): the arbitrator takes ``argmax_a sum_j Q_j(s, a)``; van Seijen et al.,
"Hybrid Reward Architecture for Reinforcement Learning" (NeurIPS 2017): the
aggregator ``Q_HRA(s, a) = sum_k w_k Q_k(s, a)``; SPEC 5. Here
``argmax_a sum_g W_g * Q_g(s, a)`` over the candidates, ``W_g`` the intrinsic
weights of SPEC 3.1 and Power Monitor's terms times its drive, over the moves
the Move primitive allows every candidate that is not an avoid leaf (the avoid
leaves' maps weigh their hazards through the sum).

``greatest_mass`` sums raw values, so a map with larger rewards outweighs the
others; ``greatest_mass_norm`` first divides each map by its largest
``|Q|`` over the whole table (a map-less offer by its reward), which makes
the sum blind to reward scale by construction.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from attentional.agent.context import StepContext
from attentional.agent.goals import GoalsTree
from attentional.agent.route_planning import STAY, best_action
from attentional.arbitration.candidates import Candidate, CandidateRule, Choice
from attentional.world.config import WorldConfig


class GreatestMassRule(CandidateRule):
    """``argmax_a sum_g W_g * drive_g * Q_g(s, a)`` over the candidates, raw values (SPEC 5)."""

    name = "greatest_mass"

    def scale(self, candidate: Candidate, ctx: StepContext) -> float:
        """The factor on a candidate's values besides its weight and drive (1: raw)."""
        return 1.0

    def choose(
        self, candidates: list[Candidate], ctx: StepContext, guide: np.ndarray | None
    ) -> Choice:
        """The move of greatest weighted sum; ties by ``guide`` (the sum without avoid leaves)."""
        terms = [
            candidate.leaf.weight * candidate.drive * self.scale(candidate, ctx) * candidate.values
            for candidate in candidates
        ]
        total = np.sum(terms, axis=0)
        actions = _common_moves(candidates)
        action = best_action(total, actions, ctx.rng, ctx.config.tie_tolerance, guide)
        # The candidate recorded as acting: the one whose term pulls hardest toward the move.
        pulls = [float(term[action]) for term in terms]
        acting = candidates[int(np.argmax(pulls))]
        return Choice(acting, action, total, f"greatest weighted sum ({float(total[action]):.3g})")


class GreatestMassNormRule(GreatestMassRule):
    """``greatest_mass`` with each value map divided by its largest ``|Q|`` (SPEC 5)."""

    name = "greatest_mass_norm"

    def __init__(self) -> None:
        super().__init__()
        self._largest: dict[str, float] = {}
        """``max |Q|`` of each of the agent's value maps (:meth:`bind`)."""

    def bind(
        self, tree: GoalsTree, value_maps: Mapping[str, np.ndarray], world: WorldConfig
    ) -> None:
        """Keep each value map's largest ``|Q|``: the agent's maps do not change."""
        self._largest = {name: float(np.abs(table).max()) for name, table in value_maps.items()}

    def scale(self, candidate: Candidate, ctx: StepContext) -> float:
        """``1 / max |Q|`` of the candidate's map (of its offer for a map-less leaf; 1 if 0)."""
        if candidate.value_map is None:
            largest = float(np.abs(candidate.values).max())
        else:
            largest = self._largest[candidate.value_map]
        return 1.0 / largest if largest > 0.0 else 1.0


def _common_moves(candidates: list[Candidate]) -> list[int]:
    """The moves the Move primitive allows every candidate that is not an avoid leaf."""
    acting = [c for c in candidates if not c.is_avoidance] or candidates
    common = set(acting[0].allowed)
    for candidate in acting[1:]:
        common &= set(candidate.allowed)
    return sorted(common) if common else [STAY]
