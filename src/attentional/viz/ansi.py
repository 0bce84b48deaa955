"""The world as text for a terminal: the grid with row and column numbers, a status line, a legend.

Colour (ANSI escape codes) is used only where it shows: on a terminal, and
not when the ``NO_COLOR`` environment variable is set (https://no-color.org).
Without colour every glyph still says what it is: the robot is ``@``, or
``&`` while it carries the item; a regenerating Obj+ is ``,``; the stations of
the needs beside energy are ``W``, ``F`` and ``H``, and the status line gives
each need's level after the energy's.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence
from typing import TextIO

from attentional.viz.palette import (
    AGENT_CARRYING_GLYPH,
    AGENT_CARRYING_STYLE,
    AGENT_GLYPH,
    AGENT_STYLE,
    ANSI_STYLE,
    GLYPH,
    KIND_GLYPH,
    KIND_STYLE,
    SPENT_PLUS_GLYPH,
    SPENT_PLUS_STYLE,
)
from attentional.world.dynamics import World
from attentional.world.objects import CELL_OBJECTS, STATION_KINDS, ObservedClass

BAR_WIDTH = 30

_LEGEND_ITEMS = (
    f"{AGENT_GLYPH} robot ({AGENT_CARRYING_GLYPH} with the item)",
    f"{GLYPH[ObservedClass.MOBJ]} moving object",
    f"{GLYPH[ObservedClass.SOBJ]} SObj",
    f"{GLYPH[ObservedClass.PLUS]} Obj+ ({SPENT_PLUS_GLYPH} regenerating)",
    f"{GLYPH[ObservedClass.MINUS]} Obj-",
    "A pick-up",
    "B drop-off",
    "C charger",
)
LEGEND = "  ".join((*_LEGEND_ITEMS, f"{GLYPH[ObservedClass.FREE]} free"))
"""What every glyph of the grid means (a layout with stations adds theirs: :func:`legend`)."""


def legend(world: World) -> str:
    """:data:`LEGEND`, with the stations of ``world``'s layout after C, each with its need."""
    needs = {need.station: need.name for need in world.needs}
    stations = []
    for kind in STATION_KINDS:
        if world.layout.cells_of(kind):
            symbol = CELL_OBJECTS[kind].symbol
            stations.append(f"{symbol} {needs[symbol]}'s station" if symbol in needs else
                            f"{symbol} a need's station")  # fmt: skip
    if not stations:
        return LEGEND
    return "  ".join((*_LEGEND_ITEMS, *stations, f"{GLYPH[ObservedClass.FREE]} free"))


def is_colour_wanted(stream: TextIO | None = None) -> bool:
    """Whether to colour text for ``stream`` (default stdout): a terminal, and no ``NO_COLOR``."""
    if os.environ.get("NO_COLOR"):
        return False
    stream = sys.stdout if stream is None else stream
    isatty = getattr(stream, "isatty", None)
    return bool(isatty and isatty())


def _paint(glyph: str, style: str, colour: bool) -> str:
    return f"\x1b[{style}m{glyph}\x1b[0m" if colour and style else glyph


def column_header(num_cols: int, indent: int) -> list[str]:
    """Column numbers above a grid, one digit per column: tens on one line, units below."""
    lines = [" " * indent + "".join(str(c % 10) for c in range(num_cols))]
    if num_cols > 10:
        tens = [" "] * num_cols
        for c in range(10, num_cols, 10):
            # The tens of c written from column c on (two digits from 100).
            for offset, digit in enumerate(str(c // 10)):
                if c + offset < num_cols:
                    tens[c + offset] = digit
        tens[0] = "0"
        lines.insert(0, (" " * indent + "".join(tens)).rstrip())
    return lines


def render_ansi(
    world: World,
    side_lines: Sequence[str] | None = None,
    *,
    colour: bool | None = None,
    labels: bool = True,
) -> str:
    """One frame: the grid with the agent and moving objects, then a status line.

    Args:
        world: The state to draw.
        side_lines: Optional text shown to the right of the grid, the first line
            beside the column numbers (a header), the others beside the rows.
        colour: Use ANSI colours (default: :func:`is_colour_wanted` for stdout).
        labels: Number the rows and columns and end with the legend of glyphs.

    Returns:
        The frame, ending in a newline.
    """
    if colour is None:
        colour = is_colour_wanted()
    cells = world.layout.cells.tolist()
    glyphs = [[_paint(KIND_GLYPH[k], KIND_STYLE[k], colour) for k in row] for row in cells]
    for row, col in world.ready_at:
        if not world.is_charged((row, col)):
            glyphs[row][col] = _paint(SPENT_PLUS_GLYPH, SPENT_PLUS_STYLE, colour)
    for row, col in world.mobj_cells:
        glyphs[row][col] = _paint(GLYPH[ObservedClass.MOBJ], ANSI_STYLE[ObservedClass.MOBJ], colour)
    row, col = world.agent
    glyphs[row][col] = (
        _paint(AGENT_CARRYING_GLYPH, AGENT_CARRYING_STYLE, colour)
        if world.carrying
        else _paint(AGENT_GLYPH, AGENT_STYLE, colour)
    )
    num_rows, num_cols = world.layout.shape
    width = len(str(num_rows - 1)) + 1 if labels else 0
    header = column_header(num_cols, width) if labels else []
    lines = [
        (f"{r:>{width - 1}} " if labels else "") + "".join(line) for r, line in enumerate(glyphs)
    ]
    if side_lines:
        # The side text's first line heads its columns: beside the last header line.
        grid = [*header, *lines]
        first = max(0, len(header) - 1) if header else 0
        for i, text in enumerate(side_lines):
            at = first + i
            if at >= len(grid):
                break
            pad = " " * (width + num_cols - _visible_length(grid[at]))
            grid[at] = grid[at] + pad + "  " + text
        header, lines = grid[: len(header)], grid[len(header) :]
    filled = round(BAR_WIDTH * world.energy / world.config.max_energy)
    bar = "█" * filled + "░" * (BAR_WIDTH - filled)
    status = (
        f"step {world.steps:5d}  energy {world.energy:4d} {bar}  "
        f"deliveries {world.deliveries}/{world.config.transport_commands}  "
        f"item {'yes' if world.carrying else 'no'}"
    )
    for need, level in zip(world.needs, world.levels, strict=True):
        status += f"  {need.name} {level}/{need.capacity}"
    return "\n".join([*header, *lines, status, *([legend(world)] if labels else [])]) + "\n"


def _visible_length(text: str) -> int:
    """Characters shown, escape sequences left out."""
    length, inside = 0, False
    for char in text:
        if char == "\x1b":
            inside = True
        elif inside:
            inside = char != "m"
        else:
            length += 1
    return length


def goal_table(
    rows: Sequence[tuple[int, str, float, float, float, float, str]],
) -> list[str]:
    """The goals beside the grid: a header naming the columns, then one line per goal.

    Args:
        rows: Per goal, in tree order: depth in the tree, name, priority (eq. 1),
            sensory, motor and boundary attention, and what it holds this step
            (e.g. ``"motor"``, ``"gripper"``, or ``""``).
    """
    lines = [f"{'goal':<22} {'prio':>5}  {'S':>4} {'M':>4} {'B':>4}  holds"]
    for depth, name, priority, sensory, motor, boundary, holds in rows:
        label = ("  " * depth + name)[:22]
        lines.append(
            f"{label:<22} {priority:5.3f}  {sensory:4.2f} {motor:4.2f} {boundary:4.2f}  {holds}"
        )
    return lines
