"""The summary of the forward-model experiment (SPEC 4.3): per world, mode and experience."""

from __future__ import annotations

from typing import ClassVar

from attentional.summaries.files import SummaryModel
from attentional.summaries.paired import PairedRow


class ForwardModelEntry(SummaryModel):
    """One world, learning mode and experience: the counted sessions' pooled measures.

    Attributes:
        experience: Steps of experience before the counted session.
        one_step_error: Mean one-step prediction error of the objects in range (cells;
            NaN when no object was predicted).
        error_ci: Its 95% bootstrap interval (None ends: not defined).
        predictions: Predictions counted.
        collisions_per_1000_steps: MObj collisions per 1000 steps, pooled.
        collisions_ci: Its 95% bootstrap interval.
        collision_probability: Share of sessions with a collision.
        mean_deliveries: Mean deliveries per session.
        learned: Mean transitions the forward models learned per counted session (the
            mode's budget).
        in_range: Mean transitions of objects in range seen per counted session: what
            ``attention`` would have learned on the same path.
        learned_in_range: Mean learned transitions of objects in range per counted
            session (those attention would have learned too).
    """

    experience: int
    one_step_error: float
    error_ci: tuple[float | None, float | None]
    predictions: int
    collisions_per_1000_steps: float
    collisions_ci: tuple[float, float]
    collision_probability: float
    mean_deliveries: float
    learned: float
    in_range: float
    learned_in_range: float


class ForwardModelsSummary(SummaryModel):
    """What ``summary.json`` of a forward-models folder holds.

    Attributes:
        simulations: Simulations per cell.
        layout: The layout's name.
        value_maps_level: Training iterations of the value maps every session uses.
        worlds: Each world's route changes per moving object, by world name.
        forward_models: ``{world: {mode: entries}}``, the entries by growing experience.
        replicate: The same on the second block of seeds (``experiment.replicate_seed``;
            None: one block).
        paired: Each mode's paired differences from attention's in its world, at each
            experience (its ``level``).
    """

    KIND: ClassVar[str] = "forward-models"
    LEFT_OUT_EMPTY: ClassVar[tuple[str, ...]] = ("replicate", "paired")

    simulations: int
    layout: str
    value_maps_level: int
    worlds: dict[str, int]
    forward_models: dict[str, dict[str, tuple[ForwardModelEntry, ...]]]
    replicate: dict[str, dict[str, tuple[ForwardModelEntry, ...]]] | None = None
    paired: tuple[PairedRow, ...] = ()
