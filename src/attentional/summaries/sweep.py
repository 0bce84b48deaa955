"""A sweep's ``summary.json``: its size, its grid, and the summary of each grid point.

A point's summary is keyed by the sweep's own grid keys (``agent.decay``) beside the
measures of ``points.csv``, so it stays a mapping: the columns are the sweep's, not
this model's.
"""

from __future__ import annotations

from typing import Any, ClassVar

from attentional.summaries.files import SummaryModel
from attentional.summaries.paired import PairedRow


class SweepSummary(SummaryModel):
    """What ``summary.json`` of a finished sweep holds.

    Attributes:
        simulations: Simulations in all (grid points times simulations per point).
        points: Grid points.
        grid: Each grid key's values, in the sweep file's order.
        point_summaries: Each grid point's row of ``points.csv``: its grid values, its
            level, and each measure's mean with its 95% bootstrap interval.
        paired: Each grid point's paired differences from its baseline point
            (``compare.baseline``; empty without one).
    """

    KIND: ClassVar[str] = "a sweep"
    LEFT_OUT_EMPTY: ClassVar[tuple[str, ...]] = ("paired",)

    simulations: int
    points: int
    grid: dict[str, list[Any]]
    point_summaries: list[dict[str, Any]]
    paired: tuple[PairedRow, ...] = ()
