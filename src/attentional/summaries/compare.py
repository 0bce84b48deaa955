"""The summary of the comparison of arbitration rules (SPEC 5.1): per study, rule and level."""

from __future__ import annotations

from typing import ClassVar

from pydantic import Field

from attentional.summaries.files import SummaryModel
from attentional.summaries.paired import PairedRow


class Estimate(SummaryModel):
    """A measure over simulations with its 95% bootstrap interval (None: not defined).

    Attributes:
        value: The mean over simulations (or the pooled ratio, for collisions and steps
            per delivery).
        low: Lower end of the interval.
        high: Upper end of the interval.
    """

    value: float | None
    low: float | None
    high: float | None


class Measures(SummaryModel):
    """A row of measures, each an :class:`Estimate` field, looked up by name."""

    def estimate(self, name: str) -> Estimate:
        """The measure called ``name`` (one of the fields holding an :class:`Estimate`).

        Raises:
            KeyError: If no measure has that name.
        """
        value = getattr(self, name, None) if name in type(self).model_fields else None
        if not isinstance(value, Estimate):
            raise KeyError(name)
        return value


class RuleMeasures(Measures):
    """Every measure of SPEC 5.1 (decision time apart) of one study, rule and level.

    Attributes:
        simulations: Sessions measured.
        with_recharge_cycle: Sessions with at least one recharge cycle.
        full_sessions: Share of sessions with every delivery and no depletion.
        deliveries: Deliveries per session.
        depleted: Share of sessions depleted.
        collisions_per_1000_steps: MObj collisions per 1000 steps, pooled.
        bumps_sobj: Bumps into static objects per session.
        touches_minus: Touches of Obj- per session.
        mean_recharge_cycle_length: Mean recharge-cycle length (moves), over the
            sessions with one.
        steps: Steps per session.
        mean_recharge_cycle_steps: Mean recharge-cycle steps (waiting and docking
            included), over the sessions with one.
        steps_per_delivery: Steps per delivery, pooled.
        dodging_steps: Steps per session whose motor an avoid goal held.
        stays_with_move: Steps per session the robot stayed with a move open.
    """

    simulations: int
    with_recharge_cycle: int
    full_sessions: Estimate
    deliveries: Estimate
    depleted: Estimate
    collisions_per_1000_steps: Estimate
    bumps_sobj: Estimate
    touches_minus: Estimate
    mean_recharge_cycle_length: Estimate
    steps: Estimate
    mean_recharge_cycle_steps: Estimate
    steps_per_delivery: Estimate
    dodging_steps: Estimate
    stays_with_move: Estimate


class Study(SummaryModel):
    """One study of the comparison.

    Attributes:
        title: The study's title in the tables.
        simulations: Simulations of each rule and level.
        levels: Its levels, in table order (``"1000000"``, ``"exact"``, ``"trained"``).
        rules: ``{rule: {level: measures}}`` of the rules that ran.
        skipped_rules: The rules left out of this study, with why.
    """

    title: str
    simulations: int
    levels: tuple[str, ...]
    rules: dict[str, dict[str, RuleMeasures]]
    skipped_rules: dict[str, str]


class CompareSummary(SummaryModel):
    """What ``summary.json`` of a compare folder holds (decision times apart: ``timing.*``).

    Attributes:
        layout: The layout's name (but for the generated study).
        rules: The rules compared, in table order.
        studies: The studies that ran, by name.
        skipped: The studies switched off, with why.
        joint_updates: ``{level: updates}``: the updates the joint table is trained for
            at each learned level of the separate maps (their total: the level times
            their number); empty without the joint rule.
        replicate: The studies on the second block of seeds
            (``experiment.replicate_seed``; None: one block).
        paired: Per study, each rule's paired differences from the reference rule
            (attention, or the first rule compared) at its level.
        tuned: ``{level: row}``: the tuned rule's candidate chosen on the first block at
            each level of the default study (``compare.tune_priority``; empty: no tuning).
    """

    KIND: ClassVar[str] = "compare"
    LEFT_OUT_EMPTY: ClassVar[tuple[str, ...]] = ("replicate", "paired", "tuned")

    layout: str
    rules: tuple[str, ...]
    studies: dict[str, Study]
    skipped: dict[str, str]
    joint_updates: dict[str, int] = Field(default_factory=dict)
    replicate: dict[str, Study] | None = None
    paired: dict[str, tuple[PairedRow, ...]] = Field(default_factory=dict)
    tuned: dict[str, str] = Field(default_factory=dict)


class DecisionTiming(SummaryModel):
    """One rule's wall-clock decision time (``timing.csv``; not in ``summary.json``).

    Attributes:
        rule: The rule.
        decisions: Decisions timed.
        us_per_decision: Mean microseconds per decision (None: none timed).
        low: Lower end of its 95% bootstrap interval over decisions.
        high: Upper end of that interval.
    """

    rule: str
    decisions: int
    us_per_decision: float | None
    low: float | None
    high: float | None


class CompareResults(SummaryModel):
    """What a comparison run gives: its summary and its decision times.

    Attributes:
        summary: What ``summary.json`` holds.
        timing: Each rule's decision time, in rule order (empty: none timed).
    """

    summary: CompareSummary
    timing: tuple[DecisionTiming, ...] = ()
