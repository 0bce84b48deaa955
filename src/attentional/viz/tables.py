"""How the commands print a table: whole, whatever the terminal's width.

rich fits a table to the console and cuts what does not fit with an ellipsis;
printed to a pipe or a file (``make demo | tee log``) its console is 80
columns, and a cut cell loses its number. A table wider than the console is
printed at its own width instead. A table of many columns is printed in parts
of at most :data:`MAX_WIDTH` columns (:func:`print_rows`), each part with the
columns that name its rows.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from rich.console import Console, JustifyMethod
from rich.measure import Measurement
from rich.table import Table

_UNBOUNDED = 10_000
"""Columns to measure a table in (more than any table of the project needs)."""

MAX_WIDTH = 100
"""Terminal columns a printed table fits in: a wider one is split into parts."""


@dataclass(frozen=True)
class Column:
    """One column of a printed table.

    Attributes:
        heading: Its heading.
        justify: How its cells line up.
    """

    heading: str
    justify: JustifyMethod = "right"


def print_table(console: Console, table: Table) -> None:
    """Print ``table`` on ``console``, wider than the console when it needs to be."""
    needed = _width(console, table)
    if needed > console.width:
        console = Console(width=needed, file=console.file)
    console.print(table)


def _width(console: Console, table: Table) -> int:
    """The columns ``table`` takes when nothing cuts it (a measure is capped by the width)."""
    return Measurement.get(console, console.options.update_width(_UNBOUNDED), table).maximum


def _table(
    title: str, columns: Sequence[Column], rows: Sequence[Sequence[str]], picked: Sequence[int]
) -> Table:
    table = Table(title=title)
    for index in picked:
        table.add_column(columns[index].heading, justify=columns[index].justify)
    for row in rows:
        table.add_row(*(row[index] for index in picked))
    return table


def print_rows(
    console: Console,
    title: str,
    columns: Sequence[Column],
    rows: Sequence[Sequence[str]],
    keys: int = 1,
    width: int = MAX_WIDTH,
) -> None:
    """Print a table whole, or in parts of at most ``width`` columns when it is wider.

    Each part repeats the first ``keys`` columns (those that name a row) and
    takes as many of the others, in order, as fit; its title says which part
    it is. A single column too wide on its own still gets a part.

    Args:
        console: Where to print.
        title: The table's title.
        columns: Its columns, the ``keys`` naming ones first.
        rows: Its rows, one cell a column.
        keys: How many leading columns every part repeats.
        width: The widest a part may be, in terminal columns.
    """
    named = list(range(keys))
    parts: list[list[int]] = []
    part: list[int] = []
    for index in range(keys, len(columns)):
        wider = _width(console, _table(title, columns, rows, named + part + [index])) > width
        if wider and part:
            parts.append(part)
            part = []
        part.append(index)
    parts.append(part)
    for number_of, picked in enumerate(parts, start=1):
        heading = title if len(parts) == 1 else f"{title}, part {number_of} of {len(parts)}"
        print_table(console, _table(heading, columns, rows, named + picked))


def plural(count: int, word: str, words: str | None = None) -> str:
    """``count`` and ``word``, plural unless ``count`` is 1: ``1 simulation``, ``2 simulations``.

    Args:
        count: How many.
        word: The word for one.
        words: The word for several, when it is not ``word`` with an ``s``.
    """
    return f"{count} {word if count == 1 else words or word + 's'}"


def number(value: float | None, digits: int = 3) -> str:
    """A table cell of ``value`` with ``digits`` decimals; ``-`` for none."""
    return "-" if value is None else f"{value:.{digits}f}"


def level_text(level: object) -> str:
    """A training level as the tables print it: ``1,000,000``, or ``exact``."""
    return "exact" if level == "exact" else f"{int(str(level)):,}"
