"""The summary of the ablations (SPEC 4.5): a row per variant and level."""

from __future__ import annotations

from typing import Any, ClassVar

from pydantic import SerializationInfo, SerializerFunctionWrapHandler, model_serializer

from attentional.summaries.files import SummaryModel
from attentional.summaries.paired import PairedRow

NOT_RUN = "not_run"
"""The key of a row that was not run, in ``summary.json``: why (absent from rows that ran)."""


class AblationRow(SummaryModel):
    """One variant at one level (means per simulation where not said otherwise).

    A row not run has ``n`` 0, no numbers and the reason in :attr:`not_run`.

    Attributes:
        variant: The variant's name (``default``, ``commitment = false``, ...).
        level: Its value maps' level: training iterations as a string, or ``"exact"``.
        ratio: The paper's ratio, against the default's exact run, pooled.
        ratio_ci_low: Lower end of its 95% bootstrap interval.
        ratio_ci_high: Upper end of its 95% bootstrap interval.
        n: Simulations with a recharge cycle in both runs.
        deliveries: Mean deliveries.
        depleted: Share of sessions depleted.
        switching_success: Share of sessions whose switching succeeded (SPEC 4.2).
        handovers_per_recharge: Handovers per recharge (None: no recharge).
        collisions_per_1000_steps: MObj collisions per 1000 steps, pooled.
        bumps_sobj: Mean bumps into static objects.
        touches_minus: Mean touches of Obj-.
        steps: Mean steps.
        ratio_steps: The paper's ratio with every step of a cycle counted (waiting and
            docking included, SPEC 4.1 v2), against the default's exact run, pooled.
        ratio_steps_ci_low: Lower end of its 95% bootstrap interval.
        ratio_steps_ci_high: Upper end of its 95% bootstrap interval.
        steps_per_delivery: Steps per delivery, pooled (None: no delivery).
        dodging_steps: Mean steps whose motor an avoid goal held (SPEC 4.2 v2).
        stays_with_move: Mean steps the robot stayed with a move open (SPEC 4.2 v2).
        not_run: Why the variant was not run (None: it ran; then absent from the file).
    """

    variant: str
    level: str
    ratio: float | None
    ratio_ci_low: float | None
    ratio_ci_high: float | None
    n: int
    deliveries: float | None
    depleted: float | None
    switching_success: float | None
    handovers_per_recharge: float | None
    collisions_per_1000_steps: float | None
    bumps_sobj: float | None
    touches_minus: float | None
    steps: float | None
    ratio_steps: float | None
    ratio_steps_ci_low: float | None
    ratio_steps_ci_high: float | None
    steps_per_delivery: float | None
    dodging_steps: float | None
    stays_with_move: float | None
    not_run: str | None = None

    @property
    def is_run(self) -> bool:
        """Whether the variant ran (its row has numbers)."""
        return self.not_run is None

    @model_serializer(mode="wrap")
    def _without_not_run(
        self, handler: SerializerFunctionWrapHandler, info: SerializationInfo
    ) -> dict[str, Any]:
        document: dict[str, Any] = handler(self)
        if self.not_run is None:
            document.pop(NOT_RUN, None)
        return document


class AblationsSummary(SummaryModel):
    """What ``summary.json`` of an ablations folder holds.

    Attributes:
        simulations: Simulations per row (and block).
        ablations: The rows, in the table's order (variant by variant, learned level first).
        replicate: The same rows on the second block of seeds
            (``experiment.replicate_seed``; None: one block).
        paired: Each variant's paired differences from the default at its level.
    """

    KIND: ClassVar[str] = "ablations"
    LEFT_OUT_EMPTY: ClassVar[tuple[str, ...]] = ("replicate", "paired")

    simulations: int
    ablations: tuple[AblationRow, ...]
    replicate: tuple[AblationRow, ...] | None = None
    paired: tuple[PairedRow, ...] = ()
