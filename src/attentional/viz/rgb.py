"""The world as an RGB image: terminals and stations lettered, objects coloured, the agent, bars.

Below the grid: the energy bar, then a bar per need beside energy in its station's colour.
"""

from __future__ import annotations

import numpy as np

from attentional.viz.palette import AGENT_RGB, ITEM_RGB, KIND_RGB, RGB, SPENT_PLUS_RGB
from attentional.world.dynamics import World
from attentional.world.objects import SYMBOL_TO_KIND, CellKind, ObservedClass

CELL_PX = 12
BAR_PX = 10

# 5x5 letters for the terminals and the stations, drawn in white on their colour.
_LETTERS = {
    CellKind.TERMINAL_A: ("01110", "10001", "11111", "10001", "10001"),
    CellKind.TERMINAL_B: ("11110", "10001", "11110", "10001", "11110"),
    CellKind.TERMINAL_C: ("01111", "10000", "10000", "10000", "01111"),
    CellKind.STATION_W: ("10001", "10001", "10101", "11011", "10001"),
    CellKind.STATION_F: ("11111", "10000", "11110", "10000", "10000"),
    CellKind.STATION_H: ("10001", "10001", "11111", "10001", "10001"),
}


def _disc(size: int, radius: float) -> np.ndarray:
    centre = (size - 1) / 2
    rows, cols = np.mgrid[0:size, 0:size]
    return np.asarray((rows - centre) ** 2 + (cols - centre) ** 2 <= radius**2)


def render_rgb(world: World, cell_px: int = CELL_PX) -> np.ndarray:
    """Draw the world.

    Args:
        world: The state to draw.
        cell_px: Pixels per cell side.

    Returns:
        A ``(rows * cell_px + bars, cols * cell_px, 3)`` uint8 array: ``bars`` is
        ``BAR_PX + 2`` pixels for energy and as many for each need of ``world.needs``.
    """
    layout = world.layout
    num_rows, num_cols = layout.shape
    palette = np.array(KIND_RGB, dtype=np.uint8)
    image = np.repeat(np.repeat(palette[layout.cells], cell_px, axis=0), cell_px, axis=1)
    bars = (BAR_PX + 2) * (1 + len(world.needs))
    image = np.concatenate(
        [image, np.full((bars, num_cols * cell_px, 3), 255, dtype=np.uint8)], axis=0
    )

    def cell_view(row: int, col: int) -> np.ndarray:
        return image[row * cell_px : (row + 1) * cell_px, col * cell_px : (col + 1) * cell_px]

    # Thin grid lines help count cells.
    image[: num_rows * cell_px : cell_px, :] = (
        image[: num_rows * cell_px : cell_px, :] * 0.9
    ).astype(np.uint8)
    image[: num_rows * cell_px, ::cell_px] = (image[: num_rows * cell_px, ::cell_px] * 0.9).astype(
        np.uint8
    )
    scale = max(1, cell_px // 6)
    for kind, pattern in _LETTERS.items():
        glyph = np.kron(
            np.array([[c == "1" for c in line] for line in pattern]), np.ones((scale, scale))
        )
        offset = (cell_px - glyph.shape[0]) // 2
        for row, col in layout.cells_of(kind):  # a station may be absent
            view = cell_view(row, col)[
                offset : offset + glyph.shape[0], offset : offset + glyph.shape[1]
            ]
            view[glyph.astype(bool)] = 255
    for row, col in world.ready_at:
        if not world.is_charged((row, col)):
            cell_view(row, col)[:] = SPENT_PLUS_RGB
    disc = _disc(cell_px, cell_px * 0.42)
    for row, col in world.mobj_cells:
        cell_view(row, col)[disc] = RGB[ObservedClass.MOBJ]
    row, col = world.agent
    view = cell_view(row, col)
    view[_disc(cell_px, cell_px * 0.45)] = AGENT_RGB
    if world.carrying:
        view[_disc(cell_px, cell_px * 0.2)] = ITEM_RGB
    # Energy bar: green above half, orange above a quarter, red below.
    fraction = world.energy / world.config.max_energy
    colour = (
        (60, 180, 75) if fraction > 0.5 else (240, 160, 20) if fraction > 0.25 else (230, 60, 60)
    )
    top = num_rows * cell_px + 1
    image[top : top + BAR_PX, : round(fraction * num_cols * cell_px)] = colour
    for need, level in zip(world.needs, world.levels, strict=True):
        top += BAR_PX + 2
        share = level / need.capacity
        station = KIND_RGB[SYMBOL_TO_KIND[need.station]]
        image[top : top + BAR_PX, : round(share * num_cols * cell_px)] = station
    return image


def render_rgb_with_paths(world: World, cell_px: int = CELL_PX) -> np.ndarray:
    """:func:`render_rgb` with every moving object's path tinted (to check a scenario by eye)."""
    image = render_rgb(world, cell_px)
    tint = np.array(RGB[ObservedClass.MOBJ], dtype=np.float64)
    occupied = set(world.mobj_cells)
    for obj in world.moving_objects:
        for row, col in sorted(set(obj.path)):
            if (row, col) in occupied or (row, col) == world.agent:
                continue
            view = image[row * cell_px : (row + 1) * cell_px, col * cell_px : (col + 1) * cell_px]
            view[:] = (0.65 * view + 0.35 * tint).astype(np.uint8)
    return image
