"""How the commands print a table: whole, whatever the terminal's width.

rich fits a table to the console and cuts what does not fit with an ellipsis;
printed to a pipe or a file (``make demo | tee log``) its console is 80
columns, and a cut cell loses its number. A table wider than the console is
printed at its own width instead.
"""

from __future__ import annotations

from rich.console import Console
from rich.measure import Measurement
from rich.table import Table

_UNBOUNDED = 10_000
"""Columns to measure a table in (more than any table of the project needs)."""


def print_table(console: Console, table: Table) -> None:
    """Print ``table`` on ``console``, wider than the console when it needs to be."""
    unbounded = console.options.update_width(_UNBOUNDED)  # a measure is capped by the width
    needed = Measurement.get(console, unbounded, table).maximum
    if needed > console.width:
        console = Console(width=needed, file=console.file)
    console.print(table)


def number(value: float | None, digits: int = 3) -> str:
    """A table cell of ``value`` with ``digits`` decimals; ``-`` for none."""
    return "-" if value is None else f"{value:.{digits}f}"


def level_text(level: object) -> str:
    """A training level as the tables print it: ``1,000,000``, or ``exact``."""
    return "exact" if level == "exact" else f"{int(str(level)):,}"
