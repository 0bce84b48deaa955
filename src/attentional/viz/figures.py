"""What every figure shares: matplotlib without a display, atomic PNGs, level names, grid ticks.

And the layout under a picture of the grid (:func:`draw_layout`): its cells in
the palette's colours, A, B and C lettered above whatever is drawn on them.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from attentional.io import atomic_path
from attentional.viz.palette import RGB
from attentional.world.layout import Layout
from attentional.world.objects import CellKind, ObservedClass

SYMBOLS: tuple[tuple[CellKind, str], ...] = (
    (CellKind.SOBJ, "# SObj (static obstacle)"),
    (CellKind.PLUS, "+ Obj+ (+10 energy)"),
    (CellKind.MINUS, "- Obj- (-10 energy)"),
    (CellKind.TERMINAL_A, "A: pick-up, the start"),
    (CellKind.TERMINAL_B, "B: drop-off"),
    (CellKind.TERMINAL_C, "C: charger"),
)
"""The legend of each kind of cell a layout may have (free cells are the background)."""

LETTER_ZORDER = 10
"""A, B and C are drawn above the path, the robot and every marker."""


def pyplot() -> Any:
    """``matplotlib.pyplot`` on the Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save(figure: Any, path: Path) -> None:
    """Write ``figure`` to ``path`` atomically (no software tag: same bytes each run), close it."""
    with atomic_path(path, suffix=".png") as tmp:
        figure.savefig(tmp, dpi=110, metadata={"Software": None})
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


def draw_layout(axes: Any, layout: Layout) -> None:
    """The layout's cells on ``axes``, A, B and C lettered above everything else."""
    import matplotlib.patheffects as patheffects

    palette = np.array([RGB[k] for k in range(len(ObservedClass))], dtype=np.uint8)
    axes.imshow(palette[layout.cells], interpolation="nearest")
    outline = [patheffects.withStroke(linewidth=2, foreground="black")]
    for letter, (row, col) in zip("ABC", layout.terminals, strict=True):
        axes.text(
            col,
            row,
            letter,
            ha="center",
            va="center",
            color="white",
            fontweight="bold",
            fontsize=9,
            path_effects=outline,
            zorder=LETTER_ZORDER,
        )


def layout_legend(layout: Layout) -> list[Any]:
    """Legend handles of the kinds of cell ``layout`` has, in :data:`SYMBOLS` order."""
    import matplotlib.patches as mpatches

    present = set(np.unique(layout.cells).tolist())
    return [
        mpatches.Patch(color=rgb_float(RGB[kind]), label=label)
        for kind, label in SYMBOLS
        if kind in present
    ]
