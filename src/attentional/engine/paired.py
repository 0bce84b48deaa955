"""Paired differences of a table's rows from its reference row, block by block.

A table is its rows' sessions in simulation order, block by block (the records of
:func:`~attentional.engine.records.read_blocks`). Row and reference at the same
level were run on the same seeds, so each pair of sessions shares its world and
value maps (:func:`~attentional.sessions.metrics.paired_difference`).
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from attentional.sessions.metrics import PAIRED_MEASURES, PairedMeasure, paired_difference
from attentional.summaries.paired import Difference, PairedRow

Sessions = list[list[dict[str, Any]]]
"""A row's session rows, one list per block of seeds."""

PAIRED_CSV = "paired.csv"
"""The paired differences of a results folder, one line per row, measure and block."""

PAIRED_COLUMNS = (
    *("row", "level", "reference", "measure", "block"),
    *("difference", "low", "high", "pairs"),
)
"""The columns of :data:`PAIRED_CSV`."""


def paired_rows(
    table: dict[tuple[str, str], Sessions],
    reference: str | Callable[[str], str],
    seed: int,
    stream: int | tuple[int, ...],
    resamples: int,
    measures: Sequence[PairedMeasure] = PAIRED_MEASURES,
) -> tuple[PairedRow, ...]:
    """Every row's differences from its reference row at its level, in table order.

    Args:
        table: ``{(row, level): sessions}`` in table order.
        reference: The reference row's name, or a row's reference by its name; a row
            whose reference lacks its level (or is the row itself) is left out.
        seed: The experiment seed: the bootstrap streams are spawned from it.
        stream: The experiment's spawn key (or its start) for these streams, one per
            row's place in ``table``, measure and block: the same table gives the same
            intervals (a table with a row more or less draws other streams for the rows
            after it).
        resamples: Bootstrap resamples.
        measures: The measures compared.
    """
    start = (stream,) if isinstance(stream, int) else stream
    paired = []
    for position, ((row, level), sessions) in enumerate(table.items()):
        against = reference(row) if callable(reference) else reference
        base = table.get((against, level))
        if row == against or base is None:
            continue
        differences: dict[str, tuple[Difference, ...]] = {}
        for m, measure in enumerate(measures):
            blocks = []
            for b, (mine, theirs) in enumerate(zip(sessions, base, strict=True)):
                rng = np.random.default_rng(
                    np.random.SeedSequence(seed, spawn_key=(*start, position, m, b))
                )
                value, low, high, pairs = paired_difference(
                    measure, theirs, mine, rng, resamples
                )
                blocks.append(
                    Difference(
                        value=_finite(value), low=_finite(low), high=_finite(high), pairs=pairs
                    )
                )
            differences[measure.name] = tuple(blocks)
        paired.append(PairedRow(row=row, level=level, reference=against, differences=differences))
    return tuple(paired)


def _finite(value: float) -> float | None:
    return None if math.isnan(value) else value


def paired_csv(rows: Sequence[PairedRow]) -> str:
    """``paired.csv``: a line per row, measure and block (block 1: the first seeds)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(PAIRED_COLUMNS)
    for row in rows:
        for measure, blocks in row.differences.items():
            for block, d in enumerate(blocks, start=1):
                cells = [d.value, d.low, d.high]
                numbers = ["" if v is None else repr(round(v, 10)) for v in cells]
                names = [row.row, row.level, row.reference, measure, block]
                writer.writerow([*names, *numbers, d.pairs])
    return buffer.getvalue()
