"""Tables of paired differences: a row's difference from the reference, block by block.

A cell is ``+0.24 [+0.02, +0.50]``: the difference on one block of seeds and its
95% interval. With two blocks a measure's last column says whether the difference
is *shown*: both intervals exclude 0 with the same sign (``shown +``, ``shown -``).
"""

from __future__ import annotations

from collections.abc import Sequence

from rich.console import Console

from attentional.sessions.metrics import PAIRED_MEASURES, PairedMeasure
from attentional.summaries.paired import Difference, PairedRow, shown
from attentional.viz.tables import Column, level_text, print_rows

DIGITS = {"collisions_per_1000_steps": 2, "steps": 0, "deliveries": 2, "one_step_error": 3}
"""Decimals of each measure's differences (2 for a measure not listed)."""

BLOCK_NAMES = ("seeds", "replicate")
"""The blocks' names in headings: the first block, then experiment.replicate_seed's."""


def difference_text(difference: Difference, digits: int = 2) -> str:
    """``+0.24 [+0.02, +0.50]``; ``-`` for no pair."""
    if difference.value is None:
        return "-"
    value = f"{difference.value + 0.0:+.{digits}f}"  # + 0.0: no "-0.00" for -0.0
    if difference.low is None or difference.high is None:
        return value
    low, high = difference.low + 0.0, difference.high + 0.0
    return f"{value} [{low:+.{digits}f}, {high:+.{digits}f}]"


def shown_text(blocks: Sequence[Difference]) -> str:
    """``shown +``, ``shown -`` or ``no`` (two blocks); ``-`` with one."""
    if len(blocks) < 2:
        return "-"
    sign = shown(blocks)
    return "shown +" if sign > 0 else "shown -" if sign < 0 else "no"


def headings(
    rows: Sequence[PairedRow], measures: Sequence[PairedMeasure] = PAIRED_MEASURES
) -> list[str]:
    """The columns after the row and level: a difference per block, then shown."""
    blocks = _blocks(rows)
    names = []
    for measure in measures:
        for block in range(blocks):
            names.append(f"Δ {measure.label} ({BLOCK_NAMES[block]})")
        if blocks > 1:
            names.append(f"{measure.label}: shown")
    return names


def cells(row: PairedRow, measures: Sequence[PairedMeasure] = PAIRED_MEASURES) -> list[str]:
    """A row's cells after its name and level, as :func:`headings` names them."""
    out: list[str] = []
    for measure in measures:
        blocks = row.differences[measure.name]
        digits = DIGITS.get(measure.name, 2)
        out.extend(difference_text(block, digits) for block in blocks)
        if len(blocks) > 1:
            out.append(shown_text(blocks))
    return out


def _table(
    rows: Sequence[PairedRow],
    row_heading: str,
    measures: Sequence[PairedMeasure],
    level_heading: str,
    against: bool,
) -> tuple[list[str], list[list[str]], int]:
    """Headings, cells and the number of columns that name a row (its name, its level).

    The level column is left out when no row has one (a sweep's points carry theirs
    in their names); ``against`` adds the reference row's name after them.
    """
    levels = _has_levels(rows)
    keys = [row_heading, *([level_heading] if levels else [])]
    heads = [*keys, *(["against"] if against else []), *headings(rows, measures)]
    table = [
        [
            row.row,
            *([_level(row.level)] if levels else []),
            *([row.reference] if against else []),
            *cells(row, measures),
        ]
        for row in rows
    ]
    return heads, table, len(keys)


def markdown(
    rows: Sequence[PairedRow],
    title: str,
    row_heading: str,
    measures: Sequence[PairedMeasure] = PAIRED_MEASURES,
    level_heading: str = "level",
) -> str:
    """The paired differences as a Markdown section: a title line, then the table."""
    if not rows:
        return ""
    heads, table, _ = _table(rows, row_heading, measures, level_heading, against=True)
    lines = [f"{title}\n", "| " + " | ".join(heads) + " |", "|" + "---|" * len(heads)]
    lines += ["| " + " | ".join(line) + " |" for line in table]
    return "\n".join(lines) + "\n"


def print_paired(
    console: Console,
    rows: Sequence[PairedRow],
    title: str,
    row_heading: str,
    measures: Sequence[PairedMeasure] = PAIRED_MEASURES,
    level_heading: str = "level",
) -> None:
    """The paired differences on the console, in parts that fit its width."""
    if not rows:
        return
    heads, table, keys = _table(rows, row_heading, measures, level_heading, against=False)
    columns = [Column(heads[0], justify="left"), *(Column(heading) for heading in heads[1:])]
    print_rows(console, title, columns, table, keys=keys)


def _level(level: str) -> str:
    """A level as tables print it (``1,000,000``, ``exact``), or the row's own word."""
    return level_text(level) if level.isdigit() or level == "exact" else level or "-"


def _has_levels(rows: Sequence[PairedRow]) -> bool:
    """Whether the rows have levels (a sweep's points carry theirs in their names)."""
    return any(row.level for row in rows)


def _blocks(rows: Sequence[PairedRow]) -> int:
    return max(len(blocks) for row in rows for blocks in row.differences.values())
