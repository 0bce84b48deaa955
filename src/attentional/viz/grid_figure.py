"""Pictures of the grid: the layout under them, and a layout measured so that nothing is cut.

:func:`draw_layout` draws a layout's cells in the palette's colours, A, B, C and
the needs' stations W, F, H lettered above whatever is drawn on them;
:func:`layout_legend` names the kinds of cell it has.

:func:`grid_figure` and :func:`arrange` lay out one or more pictures of the
grid (in one column, or two), a title above and one legend: below them, or in
the free slot beside the last one. The layout is worked out in inches from what
the parts measure (tick labels, axis labels, titles, the legend), not left to a
layout engine: matplotlib's constrained layout settles a fixed-aspect picture
only over several draws, so that a title came out cut at the top of the first.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from attentional.viz.figures import DPI, pyplot, rgb_float
from attentional.viz.palette import KIND_RGB
from attentional.world.layout import Layout
from attentional.world.objects import CELL_OBJECTS, CellKind

SYMBOLS: tuple[tuple[CellKind, str], ...] = (
    (CellKind.SOBJ, "# SObj (static obstacle)"),
    (CellKind.PLUS, "+ Obj+ (+10 energy)"),
    (CellKind.MINUS, "- Obj- (-10 energy)"),
    (CellKind.TERMINAL_A, "A: pick-up, the start"),
    (CellKind.TERMINAL_B, "B: drop-off"),
    (CellKind.TERMINAL_C, "C: charger"),
    (CellKind.STATION_W, "W: a need's station"),
    (CellKind.STATION_F, "F: a need's station"),
    (CellKind.STATION_H, "H: a need's station"),
)
"""The legend of each kind of cell a layout may have (free cells are the background); a
station's names its need when it is known (:func:`layout_legend`)."""

LETTERED: tuple[CellKind, ...] = tuple(obj.kind for obj in CELL_OBJECTS if obj.is_terminal)
"""The cells lettered with their symbol: the terminals A, B, C and the stations W, F, H."""

LETTER_ZORDER = 10
"""The letters are drawn above the path, the robot and every marker."""

PAD = 0.12
"""Inches around the figure and between its parts."""

MAX_GRID_HEIGHT = 9.0
"""Inches: a tall layout's picture is narrowed to this height."""


def draw_layout(axes: Any, layout: Layout) -> None:
    """The layout's cells on ``axes``, A, B, C and the stations lettered above everything else."""
    import matplotlib.patheffects as patheffects

    palette = np.array(KIND_RGB, dtype=np.uint8)
    axes.imshow(palette[layout.cells], interpolation="nearest")
    letter_cells(axes, layout.cells, 9.0, [patheffects.withStroke(linewidth=2, foreground="black")])


def letter_cells(
    axes: Any, cells: np.ndarray, fontsize: float, path_effects: list[Any] | None = None
) -> None:
    """Letter every cell of :data:`LETTERED` kind in ``cells`` (kinds) with its symbol.

    The layout pictures, the trajectory and the GIF's frames letter them alike, above
    everything else drawn.
    """
    for kind in LETTERED:
        for row, col in zip(*np.nonzero(cells == kind), strict=True):
            axes.text(
                col,
                row,
                CELL_OBJECTS[kind].symbol,
                ha="center",
                va="center",
                color="white",
                fontweight="bold",
                fontsize=fontsize,
                path_effects=path_effects,
                zorder=LETTER_ZORDER,
            )


def layout_legend(layout: Layout, stations: Mapping[str, str] | None = None) -> list[Any]:
    """Legend handles of the kinds of cell ``layout`` has, in :data:`SYMBOLS` order.

    Args:
        layout: The layout drawn.
        stations: The need of each station symbol, when known (``{"W": "water"}``): its
            entry then says whose station it is.
    """
    import matplotlib.patches as mpatches

    present = set(np.unique(layout.cells).tolist())
    named = stations or {}
    handles = []
    for kind, label in SYMBOLS:
        if kind not in present:
            continue
        symbol = CELL_OBJECTS[kind].symbol
        if symbol in named:
            label = f"{symbol}: {named[symbol]}'s station"
        handles.append(mpatches.Patch(color=rgb_float(KIND_RGB[kind]), label=label))
    return handles


@dataclass(frozen=True)
class GridSize:
    """The inches of one picture of a grid.

    Attributes:
        width: The grid's width.
        height: Its height (the layout's aspect: a cell is square).
    """

    width: float
    height: float

    @classmethod
    def of(cls, shape: tuple[int, int], width: float) -> GridSize:
        """A grid of ``shape`` (rows, cols) ``width`` inches wide, narrowed when too tall."""
        rows, cols = shape
        height = width * rows / cols
        if height > MAX_GRID_HEIGHT:
            return cls(MAX_GRID_HEIGHT * cols / rows, MAX_GRID_HEIGHT)
        return cls(width, height)


def grid_figure(panels: int) -> tuple[Any, list[Any]]:
    """A figure with ``panels`` axes, to draw on and then :func:`arrange`."""
    figure = pyplot().figure(figsize=(8.0, 6.0), dpi=DPI)
    return figure, [figure.add_axes((0.1, 0.1, 0.8, 0.8)) for _ in range(panels)]


def arrange(
    figure: Any,
    grids: Sequence[Any],
    size: GridSize,
    handles: Sequence[Any],
    legend_columns: int,
    title: str = "",
) -> None:
    """Size ``figure`` and place its grids, title and legend so that each is whole.

    The grids stand in one column (one grid) or two, each with room for what
    its axes draw around it (measured); the title above them; the legend below
    them in as many of ``legend_columns`` as fit the width, or in the free slot
    beside the last grid when it fits there.
    """
    renderer = figure.canvas.get_renderer()
    columns = 1 if len(grids) == 1 else 2
    panel_rows = math.ceil(len(grids) / columns)
    left = right = top = bottom = 0.0  # inches around a grid: ticks, labels, titles
    for axes in grids:
        box, tight = axes.get_window_extent(renderer), axes.get_tightbbox(renderer)
        left = max(left, (box.x0 - tight.x0) / DPI)
        right = max(right, (tight.x1 - box.x1) / DPI)
        top = max(top, (tight.y1 - box.y1) / DPI)
        bottom = max(bottom, (box.y0 - tight.y0) / DPI)
    cell_width = left + size.width + right + PAD
    cell_height = top + size.height + bottom + PAD
    heading = figure.suptitle(title, fontsize=11, va="top") if title else None
    title_height = heading.get_window_extent(renderer).height / DPI + PAD if heading else 0.0
    grids_width = columns * cell_width
    beside = False
    if len(grids) % columns:  # a free slot beside the last grid: the legend there, if it fits
        legend, (legend_width, legend_height) = _fitted_legend(
            figure, handles, legend_columns, cell_width - PAD, renderer
        )
        beside = legend_width <= cell_width - PAD and legend_height <= cell_height - PAD
        if not beside:
            legend.remove()
    if not beside:
        legend, (legend_width, legend_height) = _fitted_legend(
            figure, handles, legend_columns, grids_width - PAD, renderer
        )
    width = PAD + max(grids_width, legend_width + PAD)
    height = PAD + title_height + panel_rows * cell_height + (0 if beside else legend_height + PAD)
    figure.set_size_inches(width, height)
    shift = (width - PAD - grids_width) / 2  # grids centred under a wider legend
    for index, axes in enumerate(grids):
        row, col = divmod(index, columns)
        x0 = PAD + shift + col * cell_width + left
        y0 = height - PAD - title_height - row * cell_height - top - size.height
        axes.set_position((x0 / width, y0 / height, size.width / width, size.height / height))
    if heading is not None:
        heading.set_y(1 - PAD / height)
    if beside:
        row, col = divmod(len(grids), columns)
        x = PAD + shift + (col + 0.5) * cell_width
        y = height - PAD - title_height - (row + 0.5) * cell_height
        legend.set_bbox_to_anchor((x / width, y / height), transform=figure.transFigure)
        legend.set_loc("center")
    else:
        legend.set_bbox_to_anchor((0.5, PAD / height), transform=figure.transFigure)
        legend.set_loc("lower center")


def _fitted_legend(
    figure: Any, handles: Sequence[Any], columns: int, width: float, renderer: Any
) -> tuple[Any, tuple[float, float]]:
    """The figure's legend in ``columns`` columns, or fewer until it fits ``width`` inches.

    Returns:
        The legend and its width and height in inches.
    """
    for ncol in range(columns, 0, -1):
        legend = figure.legend(handles=handles, ncol=ncol, fontsize=8, frameon=False)
        box = legend.get_window_extent(renderer)
        if box.width / DPI <= width or ncol == 1:
            break
        legend.remove()
    return legend, (box.width / DPI, box.height / DPI)
