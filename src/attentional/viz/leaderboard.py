"""The benchmark's leaderboard (SPEC 5.2): per family, its rows ranked, paired with attention.

A family's table ranks its rows at each level of the value maps by sessions
survived, then deliveries, then fewest steps, over both blocks of seeds; a cell is
``first block / second block``. The paired table after it gives each row's
difference from attention over the same seeds, block by block, and whether it is
*shown* (both intervals exclude 0 with the same sign).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rich.console import Console

from attentional.sessions.metrics import BENCHMARK_MEASURES
from attentional.summaries.benchmark import BenchmarkSummary, FamilyTable, Standing
from attentional.viz.figures import level_label, pyplot, save
from attentional.viz.paired import markdown as paired_markdown
from attentional.viz.paired import print_paired
from attentional.viz.tables import Column, level_text, plural, print_rows

if TYPE_CHECKING:
    from attentional.sessions.config import ExperimentConfig

MEASURES: tuple[tuple[str, str, int], ...] = (
    ("survived", "survived", 2),
    ("deliveries", "deliveries", 2),
    ("steps", "steps", 0),
    ("homeostatic_deviation", "homeo. dev.", 4),
    ("collisions_per_1000_steps", "coll / 1000 steps", 2),
)
"""The leaderboard's columns: the measure, its heading and its decimals."""


def ranked(summary: BenchmarkSummary, name: str) -> list[tuple[int, str, str]]:
    """``(rank, row, level)`` of a family's rows, level by level, best first.

    Best: most sessions survived, then most deliveries, then fewest steps, each the
    mean over both blocks (a row without a value ranks last).
    """
    tables = _blocks(summary, name)
    out = []
    for level in summary.levels:
        rows = [row for row, by_level in tables[0].rows.items() if level in by_level]

        def score(row: str, level: str = level) -> tuple[float, float, float]:
            means = [
                _mean([t.rows[row][level].estimate(m).value for t in tables])
                for m in ("survived", "deliveries", "steps")
            ]
            survived, deliveries, steps = (-math.inf if v is None else v for v in means)
            return survived, deliveries, -steps

        ordered = sorted(rows, key=score, reverse=True)
        out += [(rank, row, level) for rank, row in enumerate(ordered, start=1)]
    return out


def _blocks(summary: BenchmarkSummary, name: str) -> list[FamilyTable]:
    replicate = summary.replicate or {}
    return [summary.tables[name], *([replicate[name]] if name in replicate else [])]


def _mean(values: list[float | None]) -> float | None:
    known = [v for v in values if v is not None]
    return sum(known) / len(known) if known else None


def _cell(standings: list[Standing], measure: str, digits: int) -> str:
    values = [s.estimate(measure).value for s in standings]
    return " / ".join("-" if v is None else f"{v:.{digits}f}" for v in values)


def family_rows(summary: BenchmarkSummary, name: str) -> tuple[list[str], list[list[str]]]:
    """A family's leaderboard: its headings and cells, rows ranked level by level."""
    tables = _blocks(summary, name)
    headings = ["rank", "row", "maps", *(label for _, label, _ in MEASURES)]
    rows = []
    for rank, row, level in ranked(summary, name):
        standings = [t.rows[row][level] for t in tables]
        cells = [_cell(standings, measure, digits) for measure, _, digits in MEASURES]
        rows.append([str(rank), row, level_text(level), *cells])
    return headings, rows


def leaderboard_markdown(summary: BenchmarkSummary, config: ExperimentConfig) -> str:
    """``leaderboard.md``: per family its hypothesis, its ranked rows and their pairs."""
    seeds = config.experiment.blocks()
    parts = [
        "# Benchmark: where the competition decides\n",
        f"Each family: {plural(config.experiment.simulations, 'world')} per block, seeds"
        f" {seeds[0][0]} to {seeds[0][-1]} and {seeds[1][0]} to {seeds[1][-1]}; a cell is"
        " `first block / second block`. Rows ranked at each level by sessions survived,"
        " then deliveries, then fewest steps (means over both blocks). A difference is"
        " **shown** when both blocks' 95% intervals exclude 0 with the same sign.\n",
    ]
    for name in summary.families:
        table = summary.tables[name]
        headings, rows = family_rows(summary, name)
        parts.append(f"## {name}\n")
        parts.append(f"{summary.hypotheses[name]}\n")
        lines = ["| " + " | ".join(headings) + " |", "|" + "---|" * len(headings)]
        lines += ["| " + " | ".join(row) + " |" for row in rows]
        parts.append("\n".join(lines) + "\n")
        for row, why in table.skipped.items():
            parts.append(f"- `{row}` sat this family out: {why}.")
        if table.skipped:
            parts.append("")
        for level, row in summary.tuned.get(name, {}).items():
            parts.append(
                f"- `priority (tuned)` at {level_text(level)}: `{row}`, chosen on the first block."
            )
        if name in summary.tuned:
            parts.append("")
        pairs = summary.paired.get(name, ())
        parts.append(
            paired_markdown(
                pairs,
                f"{name}: each row less attention (same seeds)",
                "row",
                BENCHMARK_MEASURES,
                "maps",
            )
        )
    return "\n".join(parts).rstrip("\n") + "\n"


def print_leaderboard(summary: BenchmarkSummary, console: Console) -> None:
    """The leaderboard on the console, family by family, in parts that fit its width."""
    for name in summary.families:
        headings, rows = family_rows(summary, name)
        columns = [
            Column(headings[0]),
            Column(headings[1], justify="left"),
            *(Column(h) for h in headings[2:]),
        ]
        title = f"{name} ({plural(summary.tables[name].simulations, 'world')} per block)"
        print_rows(console, title, columns, rows, keys=3)
        pairs = summary.paired.get(name, ())
        print_paired(
            console,
            pairs,
            f"{name}: each row less attention (same seeds)",
            "row",
            BENCHMARK_MEASURES,
            "maps",
        )
        for row, why in summary.tables[name].skipped.items():
            console.print(f"{name}: {row} sat out: {why}")
    console.print(
        "a cell is first block / second block; shown: both blocks' 95% intervals exclude 0"
        " (leaderboard.md has the intervals and the hypotheses)."
    )


def leaderboard_png(summary: BenchmarkSummary, path: Path) -> None:
    """``leaderboard.png``: a panel per family, each row's sessions survived and deliveries.

    Each row and level is a line of the panel: its share of sessions survived (bar)
    and its deliveries per session over the commands (dot), first block filled,
    second hollow, with their 95% intervals.
    """
    plt = pyplot()
    names = list(summary.families)
    columns = min(3, len(names))
    lines = math.ceil(len(names) / columns)
    figure, axes_grid = plt.subplots(
        lines, columns, figsize=(4.6 * columns, 0.9 + 3.4 * lines), squeeze=False
    )
    for index, name in enumerate(names):
        axes = axes_grid[index // columns][index % columns]
        _panel(axes, summary, name)
    for index in range(len(names), lines * columns):
        axes_grid[index // columns][index % columns].set_visible(False)
    figure.suptitle("Benchmark: sessions survived per family (filled: first block, hollow: second)")
    figure.tight_layout()
    save(figure, path)


def _panel(axes: Any, summary: BenchmarkSummary, name: str) -> None:
    tables = _blocks(summary, name)
    order = ranked(summary, name)
    labels = [f"{row} ({level_label(level)})" for _, row, level in order]
    for y, (_, row, level) in enumerate(order):
        for b, table in enumerate(tables):
            e = table.rows[row][level].estimate("survived")
            if e.value is None:
                continue
            offset = -0.18 if b == 0 else 0.18
            low = e.value - (e.low if e.low is not None else e.value)
            high = (e.high if e.high is not None else e.value) - e.value
            axes.errorbar(
                e.value,
                y + offset,
                xerr=[[low], [high]],
                fmt="o",
                color="tab:blue",
                mfc="tab:blue" if b == 0 else "white",
                ms=4,
                lw=1,
            )
    axes.set_yticks(range(len(order)), labels, fontsize=7)
    axes.invert_yaxis()
    axes.set_xlim(-0.05, 1.05)
    axes.set_xlabel("sessions survived (share)")
    axes.set_title(name, fontsize=10)
    axes.grid(alpha=0.3, axis="x")
