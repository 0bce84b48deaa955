"""W = Q: the candidate with the highest action value takes the motor.

Humphrys, "Action Selection methods using Reinforcement Learning" (1996 SAB
paper; 1997 Cambridge PhD thesis, TR-426), the W = Q method; SPEC 5. Each
candidate's strength is ``max_a Q(s, a)`` over the moves the Move primitive
allows it (Power Monitor's times its drive); the strongest acts with its own
best move.

Read literally, an avoid leaf can never win (its best Q is 0: a hazard only
lowers some moves) and Collect Obj+ (worth +1) rarely does; the values are
raw, so a map whose rewards are larger wins more often whatever the situation.
"""

from __future__ import annotations

import numpy as np

from attentional.agent.context import StepContext
from attentional.arbitration.base import guide_of
from attentional.arbitration.candidates import Candidate, CandidateRule, Choice


class TopQRule(CandidateRule):
    """The candidate of highest ``drive * max_a Q(s, a)`` acts (ties: tree tie order)."""

    name = "top_q"

    def choose(
        self, candidates: list[Candidate], ctx: StepContext, guide: np.ndarray | None
    ) -> Choice:
        """The strongest candidate and its own best allowed move."""
        best = candidates[0]
        best_value = best.best_value()
        for candidate in candidates[1:]:
            value = candidate.best_value()
            if value > best_value:
                best, best_value = candidate, value
        action = best.propose(ctx, guide)
        guide = guide_of(best.map_values, action, len(ctx.moves))
        return Choice(best, action, guide, f"highest max Q ({best_value:.3g})")
