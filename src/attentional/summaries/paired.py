"""Paired differences between the rows of a table, on one or two blocks of seeds.

Every comparison table gives, beside each row, its difference from the table's
reference row over the same seeds (the same worlds and value maps), with a 95%
bootstrap interval that resamples seeds. With ``experiment.replicate_seed`` the run
has a second block of as many seeds; a difference is **shown** only when both
blocks' intervals exclude 0 with the same sign.
"""

from __future__ import annotations

from collections.abc import Sequence

from attentional.summaries.files import SummaryModel


class Difference(SummaryModel):
    """A row's measure less the reference row's on one block of seeds.

    Attributes:
        value: The difference (None: no pair of sessions with a value).
        low: Lower end of its 95% bootstrap interval.
        high: Upper end of its 95% bootstrap interval.
        pairs: Pairs of sessions (same seed) it is over.
    """

    value: float | None
    low: float | None
    high: float | None
    pairs: int

    @property
    def sign(self) -> int:
        """+1 or -1 when the interval excludes 0 on that side, else 0."""
        if self.low is None or self.high is None:
            return 0
        return 1 if self.low > 0.0 else -1 if self.high < 0.0 else 0


def shown(blocks: Sequence[Difference]) -> int:
    """+1 or -1 when two blocks' intervals both exclude 0 on that side; 0 otherwise.

    One block never shows a difference: its interval is one look at the seeds.
    """
    if len(blocks) < 2:
        return 0
    signs = {block.sign for block in blocks}
    return signs.pop() if len(signs) == 1 else 0


class PairedRow(SummaryModel):
    """One row's differences from the reference row, measure by measure, block by block.

    Attributes:
        row: The row's name in its table (``move_filter = none``, a rule).
        level: Its value maps' level (``"1000000"``, ``"exact"``; ``""`` when the table
            has none).
        reference: The row it is compared with (same level).
        differences: ``{measure: [block 1, block 2]}``.
    """

    row: str
    level: str
    reference: str
    differences: dict[str, tuple[Difference, ...]]

    def shown(self, measure: str) -> int:
        """:func:`shown` of one measure."""
        return shown(self.differences[measure])
