"""What every figure shares: matplotlib without a display, atomic PNGs, level names, grid ticks."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from attentional.io import atomic_path

DPI = 110
"""Pixels per inch of every saved picture."""


def pyplot() -> Any:
    """``matplotlib.pyplot`` on the Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save(figure: Any, path: Path) -> None:
    """Write ``figure`` to ``path`` atomically (no software tag: same bytes each run), close it."""
    with atomic_path(path, suffix=".png") as tmp:
        figure.savefig(tmp, dpi=DPI, metadata={"Software": None})
    pyplot().close(figure)


def level_label(level: Any) -> str:
    """A level as a figure names it: ``400``, ``250K``, ``1.5K``, ``1M``, ``11M``, ``exact``."""
    if level == "exact":
        return "exact"
    count = int(level)
    if count < 1000:
        return str(count)
    return f"{count / 1e3:g}K" if count < 1_000_000 else f"{count / 1e6:g}M"


def cell_ticks(axes: Any, shape: tuple[int, int]) -> None:
    """Row and column numbers on a picture of the grid: scenarios are written in (row, col)."""
    rows, cols = shape
    every = 1 if max(rows, cols) <= 12 else 5 if max(rows, cols) <= 80 else 20
    axes.set_xticks(range(0, cols, every))
    axes.set_yticks(range(0, rows, every))
    axes.tick_params(labelsize=7, top=True, labeltop=True, bottom=False, labelbottom=False)
    axes.xaxis.set_label_position("top")
    axes.set_xlabel("column", fontsize=8)
    axes.set_ylabel("row", fontsize=8)


def rgb_float(rgb: Sequence[int]) -> tuple[float, float, float]:
    """An RGB colour of 0-255 as matplotlib's floats."""
    red, green, blue = rgb
    return red / 255, green / 255, blue / 255
