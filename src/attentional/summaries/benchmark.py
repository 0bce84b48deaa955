"""The summary of the benchmark (SPEC 5.2): per world family, rule and level, on two blocks."""

from __future__ import annotations

from typing import ClassVar

from pydantic import Field

from attentional.summaries.compare import Estimate, Measures
from attentional.summaries.files import SummaryModel
from attentional.summaries.paired import PairedRow


class Standing(Measures):
    """The leaderboard's measures of one family, rule and level on one block of seeds.

    Attributes:
        simulations: Sessions measured.
        survived: Share of sessions that no need's depletion ended.
        deliveries: Deliveries per session.
        steps: Steps per session (time to the end: success, depletion or the step limit).
        homeostatic_deviation: Per session, the mean over its steps and needs of the
            squared shortfall below each need's capacity, as a share of it.
        collisions_per_1000_steps: MObj collisions per 1000 steps, pooled.
    """

    simulations: int
    survived: Estimate
    deliveries: Estimate
    steps: Estimate
    homeostatic_deviation: Estimate
    collisions_per_1000_steps: Estimate


class FamilyTable(SummaryModel):
    """One family's rows on one block of seeds.

    Attributes:
        family: The family's name.
        simulations: Simulations (worlds) of each row.
        rows: ``{row: {level: standing}}``: the rules, the tuned rule's chosen candidate
            as ``priority (tuned)``, in leaderboard order.
        skipped: The rows that sat this family (or one of its levels) out, with why.
    """

    family: str
    simulations: int
    rows: dict[str, dict[str, Standing]]
    skipped: dict[str, str]


class BenchmarkSummary(SummaryModel):
    """What ``summary.json`` of a benchmark folder holds.

    Attributes:
        families: The families, in table order.
        hypotheses: Each family's hypothesis, as its generator states it.
        rules: The rules, in table order (attention, the reference, first when run).
        levels: The value maps' levels (``"200000"``, ``"exact"``).
        tables: Per family, its rows on the first block of seeds.
        replicate: The same on the second block (``experiment.replicate_seed``).
        paired: Per family, each row's paired differences from attention at its level.
        tuned: Per family, ``{level: candidate}``: the tuned priority's candidate chosen
            on the first block (``priority@0.3``, with the needs' order when it has some).
        candidates: Per family, ``{candidate: {level: standing}}`` on the first block.
    """

    KIND: ClassVar[str] = "benchmark"
    LEFT_OUT_EMPTY: ClassVar[tuple[str, ...]] = ("replicate",)

    families: tuple[str, ...]
    hypotheses: dict[str, str]
    rules: tuple[str, ...]
    levels: tuple[str, ...]
    tables: dict[str, FamilyTable]
    replicate: dict[str, FamilyTable] | None = None
    paired: dict[str, tuple[PairedRow, ...]] = Field(default_factory=dict)
    tuned: dict[str, dict[str, str]] = Field(default_factory=dict)
    candidates: dict[str, dict[str, dict[str, Standing]]] = Field(default_factory=dict)
