"""The world as coloured text for a terminal."""

from __future__ import annotations

from attentional.viz.palette import (
    AGENT_CARRYING_GLYPH,
    AGENT_GLYPH,
    ANSI_GLYPH,
    SPENT_PLUS_GLYPH,
)
from attentional.world.dynamics import World
from attentional.world.objects import ObservedClass

BAR_WIDTH = 30


def render_ansi(world: World, side_lines: list[str] | None = None) -> str:
    """One frame: the grid with the agent and moving objects, then a status line.

    Args:
        world: The state to draw.
        side_lines: Optional text shown to the right of the grid, one line per row.

    Returns:
        The frame, ending in a newline.
    """
    glyphs = [[ANSI_GLYPH[k] for k in row] for row in world.layout.cells.tolist()]
    for row, col in world.ready_at:
        if not world.is_charged((row, col)):
            glyphs[row][col] = SPENT_PLUS_GLYPH
    for row, col in world.mobj_cells:
        glyphs[row][col] = ANSI_GLYPH[ObservedClass.MOBJ]
    row, col = world.agent
    glyphs[row][col] = AGENT_CARRYING_GLYPH if world.carrying else AGENT_GLYPH
    lines = ["".join(line) for line in glyphs]
    if side_lines:
        lines = [
            line + "  " + (side_lines[i] if i < len(side_lines) else "")
            for i, line in enumerate(lines)
        ]
    filled = round(BAR_WIDTH * world.energy / world.config.max_energy)
    bar = "█" * filled + "░" * (BAR_WIDTH - filled)
    lines.append(
        f"step {world.steps:5d}  energy {world.energy:4d} {bar}  "
        f"deliveries {world.deliveries}/{world.config.transport_commands}  "
        f"item {'yes' if world.carrying else 'no'}"
    )
    return "\n".join(lines) + "\n"
