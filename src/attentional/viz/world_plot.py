"""A layout and its moving objects as a picture: ``attentional world show --png``.

The layout's cells with A, B, C and the needs' stations W, F, H lettered above
the robot (which starts on A; a station's legend entry names its need when the
world has it), each moving object where it starts and the cells of its path tinted, row
and column numbers (scenarios are written in ``(row, col)``), a title with the
layout's name and size (``50x30``: columns by rows) and a legend of every
symbol drawn, outside the grid.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from attentional.viz.figures import cell_ticks, rgb_float, save
from attentional.viz.grid_figure import GridSize, arrange, draw_layout, grid_figure, layout_legend
from attentional.viz.palette import AGENT_RGB, RGB
from attentional.viz.tables import plural
from attentional.world.dynamics import World
from attentional.world.objects import ObservedClass

PATH_ALPHA = 0.35
"""How strongly a moving object's path tints its cells."""

GRID_WIDTH = 8.2
"""Inches of the grid's width."""


def world_title(world: World) -> str:
    """``fig2: 50x30, 14 moving objects``."""
    layout = world.layout
    moving = plural(len(world.moving_objects), "moving object")
    return f"{layout.name}: {layout.num_cols}x{layout.num_rows}, {moving}"


def world_picture(world: World, path: Path, title: str = "") -> None:
    """Draw ``world`` as it starts and save the PNG.

    Args:
        world: The world, reset.
        path: The PNG to write.
        title: The figure's title (default :func:`world_title`).
    """
    import matplotlib.patches as mpatches
    from matplotlib.lines import Line2D

    layout = world.layout
    rows, cols = layout.shape
    figure, (axes,) = grid_figure(1)
    draw_layout(axes, layout)
    axes.set_xticks(np.arange(-0.5, cols), minor=True)
    axes.set_yticks(np.arange(-0.5, rows), minor=True)
    axes.grid(which="minor", color="black", alpha=0.08, linewidth=0.5)
    axes.tick_params(which="minor", length=0)
    mobj = rgb_float(RGB[ObservedClass.MOBJ])
    tint = np.zeros((rows, cols, 4))
    for obj in world.moving_objects:
        for row, col in obj.path:
            tint[row, col] = (*mobj, PATH_ALPHA)
    axes.imshow(tint, interpolation="nearest", zorder=2)
    handles: list[Any] = layout_legend(layout, {need.station: need.name for need in world.needs})
    if world.moving_objects:
        cells = np.array(world.mobj_cells)
        axes.plot(cells[:, 1], cells[:, 0], "o", ms=7, color=mobj, mec="white", zorder=3)
        handles += [
            Line2D([], [], marker="o", ms=7, color=mobj, mec="white", linestyle="none",
                   label="a moving object, where it starts"),
            mpatches.Patch(color=mobj, alpha=PATH_ALPHA, label="the cells of its path"),
        ]  # fmt: skip
    robot = rgb_float(AGENT_RGB)
    row, col = world.agent
    axes.plot(col, row, "o", ms=11, color=robot, zorder=4)
    handles.append(
        Line2D([], [], marker="o", ms=9, color=robot, linestyle="none", label="the robot")
    )
    cell_ticks(axes, layout.shape)
    axes.set_title(title or world_title(world), fontsize=11)
    arrange(figure, [axes], GridSize.of(layout.shape, GRID_WIDTH), handles, legend_columns=3)
    save(figure, path)
