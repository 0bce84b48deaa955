"""A table is printed whole: on a console narrower than it, no cell is cut."""

from __future__ import annotations

import io

from rich.console import Console
from rich.table import Table

from attentional.viz.tables import MAX_WIDTH, Column, plural, print_rows, print_table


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


def _wide() -> tuple[list[Column], list[list[str]]]:
    columns = [Column("rule"), *(Column(f"a measure of {n}") for n in range(8))]
    rows = [["paper", *(f"{n}.00" for n in range(8))], ["threshold", *("-" for _ in range(8))]]
    return columns, rows


def test_a_wide_table_is_printed_in_parts_that_fit_each_naming_its_rows() -> None:
    columns, rows = _wide()
    out = io.StringIO()
    print_rows(Console(file=out, width=200), "rules", columns, rows, keys=1)
    text = out.getvalue()
    assert max(len(line) for line in text.splitlines()) <= MAX_WIDTH
    assert "rules, part 1 of 2" in text and "rules, part 2 of 2" in text
    assert text.count("threshold") == 2  # each part names the rows
    for column in columns:
        assert text.count(column.heading) >= 1
    assert all(f"{n}.00" in text for n in range(8))


def test_a_table_that_fits_is_one_table() -> None:
    columns, rows = _wide()
    out = io.StringIO()
    print_rows(Console(file=out, width=80), "rules", columns[:3], rows, keys=1)
    assert "part" not in out.getvalue() and out.getvalue().count("threshold") == 1


def test_a_count_of_one_takes_the_singular() -> None:
    assert plural(1, "simulation") == "1 simulation"
    assert plural(0, "simulation") == "0 simulations"
    assert plural(2, "set") == "2 sets"
    assert plural(3, "grid point") == "3 grid points"
    assert plural(2, "mouse", "mice") == "2 mice"
