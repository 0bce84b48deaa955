"""A table is printed whole: on a console narrower than it, no cell is cut."""

from __future__ import annotations

import io

from rich.console import Console
from rich.table import Table

from attentional.viz.tables import print_table


def _table() -> Table:
    table = Table(title="levels")
    for column in ("level", "95% CI", "deliveries", "switching"):
        table.add_column(column, justify="right")
    table.add_row("1,000,000", "0.860-0.910", "10.00", "1.00")
    return table


def test_a_table_wider_than_its_console_is_printed_at_its_own_width() -> None:
    cut = io.StringIO()
    Console(file=cut, width=30).print(_table())
    assert "…" in cut.getvalue()  # what rich does on its own
    whole = io.StringIO()
    print_table(Console(file=whole, width=30), _table())
    text = whole.getvalue()
    assert "…" not in text
    assert "1,000,000" in text and "0.860-0.910" in text and "deliveries" in text
    assert max(len(line) for line in text.splitlines()) > 30


def test_a_table_that_fits_is_printed_as_rich_prints_it() -> None:
    plain, ours = io.StringIO(), io.StringIO()
    Console(file=plain, width=120).print(_table())
    print_table(Console(file=ours, width=120), _table())
    assert ours.getvalue() == plain.getvalue()
