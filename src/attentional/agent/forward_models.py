"""Forward models of moving objects (SPEC 3.5): one per MObj id, learned under attention.

A model holds weighted counts of an object's next displacement given its
cell and its last displacement, and predicts the displacement with the
largest weight. With no data for a key it assumes constant velocity; for an
object seen only once (no last displacement), it assumes the object stays put.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from attentional.world.grid import Cell, moves

Displacement = tuple[int, int]

KING_DISPLACEMENTS: tuple[Displacement, ...] = moves(8)
"""The nine displacements an MObj can make in one step, in motor-action order."""


def learning_weight(in_range: bool, novelty: float, background: float = 0.1) -> float:
    """Weight of an observed transition (SPEC 3.5).

    ``w_bg + (1 - w_bg) * n_o`` when the object is in range (closer than R),
    ``w_bg`` when it is only in sensor range: surprises are learned strongly,
    confirmations a little.
    """
    return background + (1.0 - background) * novelty if in_range else background


@dataclass
class ForwardModel:
    """The forward model of one moving object.

    Attributes:
        counts: ``(cell, last displacement) -> {next displacement: weight}``.
    """

    counts: dict[tuple[Cell, Displacement], dict[Displacement, float]] = field(default_factory=dict)

    def learn(self, cell: Cell, last: Displacement, following: Displacement, weight: float) -> None:
        """Add ``weight`` to the count of ``following`` after ``last`` at ``cell``."""
        if weight <= 0.0:
            return
        row = self.counts.setdefault((cell, last), {})
        row[following] = row.get(following, 0.0) + weight

    def predict_displacement(self, cell: Cell, last: Displacement | None) -> Displacement:
        """The most likely next displacement from ``cell`` after ``last``.

        Ties go to constant velocity when it is among the best, else to the
        first in :data:`KING_DISPLACEMENTS` order.
        """
        if last is None:
            return (0, 0)
        row = self.counts.get((cell, last))
        if not row:
            return last
        best = max(row.values())
        if row.get(last) == best:
            return last
        return next(d for d in KING_DISPLACEMENTS if row.get(d) == best)

    def predict(self, cell: Cell, last: Displacement | None) -> Cell:
        """The predicted next cell."""
        d_row, d_col = self.predict_displacement(cell, last)
        return cell[0] + d_row, cell[1] + d_col

    @property
    def num_observations(self) -> float:
        """Total weight learned so far."""
        return sum(sum(row.values()) for row in self.counts.values())


@dataclass
class ForwardModelBank:
    """The agent's forward models, one per moving-object id."""

    models: dict[int, ForwardModel] = field(default_factory=dict)

    def model(self, object_id: int) -> ForwardModel:
        """The model of ``object_id`` (created empty on first use)."""
        found = self.models.get(object_id)
        if found is None:
            found = self.models[object_id] = ForwardModel()
        return found

    def pretrain(self, watched: dict[int, list[Cell]], weight: float = 1.0) -> None:
        """Learn from watched trajectories (SPEC 3.5 pre-training, weight 1).

        Args:
            watched: ``{object id: its cell at steps 0, 1, 2, ...}``.
            weight: The weight of each transition.
        """
        for object_id, cells in watched.items():
            model = self.model(object_id)
            for before, here, after in zip(cells[:-2], cells[1:-1], cells[2:], strict=True):
                last = (here[0] - before[0], here[1] - before[1])
                following = (after[0] - here[0], after[1] - here[1])
                model.learn(here, last, following, weight)
