"""Negotiated W-learning: the goal that would lose most by not acting takes the motor.

Humphrys, "Action Selection methods using Reinforcement Learning" (Cambridge
PhD thesis 1997, TR-426), ch. 11, Negotiated W-learning; SPEC 5. A first
leader k is drawn from the agent's stream with W = 0; every other candidate i
proposes its own best move ``a_i`` and says how much it would lose if the
leader's move were taken, ``W_i = Q_i(s, a_i) - Q_i(s, a_k)`` (Power
Monitor's times its drive). The candidate with the highest W strictly above
the leader's becomes leader and keeps the W it won with; when nobody beats
the leader's W, the leader acts with its move. The leader's W only rises and
W is one of finitely many differences, so the loop ends within ``n (n - 1)``
rounds.
"""

from __future__ import annotations

import numpy as np

from attentional.agent.context import StepContext
from attentional.arbitration.base import guide_of
from attentional.arbitration.candidates import Candidate, CandidateRule, Choice


def negotiate(
    candidates: list[Candidate], proposals: list[int], first_leader: int
) -> tuple[int, float, int]:
    """The leader loop of Negotiated W-learning.

    Args:
        candidates: The candidates, in tie order (a tie in W goes to the earlier one).
        proposals: Each candidate's proposed move ``a_i``.
        first_leader: The index of the first leader (its W is 0).

    Returns:
        The final leader's index, its W, and the number of leader changes.
    """
    leader, leader_w, changes = first_leader, 0.0, 0
    limit = len(candidates) * (len(candidates) - 1)
    while changes < limit:
        leader_action = proposals[leader]
        best, best_w = -1, leader_w
        for i, candidate in enumerate(candidates):
            if i == leader:
                continue
            values = candidate.values
            w = candidate.drive * float(values[proposals[i]] - values[leader_action])
            if w > best_w:
                best, best_w = i, w
        if best < 0:
            break
        leader, leader_w, changes = best, best_w, changes + 1
    return leader, leader_w, changes


class NegotiatedWRule(CandidateRule):
    """Negotiated W-learning over the candidates' value maps (SPEC 5)."""

    name = "negotiated_w"

    def choose(
        self, candidates: list[Candidate], ctx: StepContext, guide: np.ndarray | None
    ) -> Choice:
        """Draw the first leader, negotiate, and let the leader act with its proposal."""
        proposals = [candidate.propose(ctx, guide) for candidate in candidates]
        first = int(ctx.rng.integers(len(candidates))) if len(candidates) > 1 else 0
        leader, w, changes = negotiate(candidates, proposals, first)
        winner = candidates[leader]
        action = proposals[leader]
        guide = guide_of(winner.map_values, action, len(ctx.moves))
        return Choice(winner, action, guide, f"leader after {changes} changes (W {w:.3g})")
