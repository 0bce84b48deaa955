"""Colours and glyphs shared by the renderers, the pictures and the replay page.

:data:`RGB`, :data:`GLYPH` and :data:`ANSI_STYLE` are indexed by the class a cell is
*seen* as (:class:`~attentional.world.objects.ObservedClass`); a layout's cells hold
its *kinds* (:class:`~attentional.world.objects.CellKind`), whose codes differ from
the classes for the stations W, F and H. Whatever colours or letters a layout's
cells reads :data:`KIND_RGB`, :data:`KIND_GLYPH` and :data:`KIND_STYLE`, which go
through :data:`~attentional.world.objects.OBSERVED_OF_KIND` once, here.
"""

from __future__ import annotations

from collections.abc import Sequence

from attentional.world.objects import OBSERVED_OF_KIND, ObservedClass

RGB: dict[int, tuple[int, int, int]] = {
    ObservedClass.FREE: (245, 245, 240),
    ObservedClass.SOBJ: (70, 70, 80),
    ObservedClass.PLUS: (60, 180, 75),
    ObservedClass.MINUS: (230, 60, 60),
    ObservedClass.TERMINAL_A: (255, 200, 40),
    ObservedClass.TERMINAL_B: (60, 150, 240),
    ObservedClass.TERMINAL_C: (180, 90, 220),
    ObservedClass.MOBJ: (240, 120, 20),
    ObservedClass.OUTSIDE: (0, 0, 0),
    ObservedClass.STATION_W: (0, 170, 190),
    ObservedClass.STATION_F: (150, 110, 40),
    ObservedClass.STATION_H: (220, 60, 150),
}
AGENT_RGB = (20, 20, 20)
ITEM_RGB = (255, 200, 40)
SPENT_PLUS_RGB = (190, 225, 190)

TOP_GOAL_RGB: tuple[tuple[int, int, int], ...] = (
    (47, 125, 225),
    (142, 68, 173),
    (224, 84, 46),
    (60, 180, 75),
    (120, 120, 120),
    (200, 160, 0),
)
"""The colours of the top-level goals, in the tree's order (cycled when there are more)."""
NO_GOAL_RGB = (170, 170, 170)
"""A step that no goal's action won (the motor idle)."""


def goal_rgb(parents: Sequence[int]) -> list[tuple[int, int, int]]:
    """Each goal's colour: its top-level goal's (:data:`TOP_GOAL_RGB` in tree order).

    The one colouring of "the goal that holds the motor": the replay page's
    timeline and the trajectory picture both read it.

    Args:
        parents: Each goal's parent index, -1 for a top-level goal (parents first).
    """
    colours: list[tuple[int, int, int]] = []
    tops = 0
    for parent in parents:
        if parent < 0:
            colours.append(TOP_GOAL_RGB[tops % len(TOP_GOAL_RGB)])
            tops += 1
        else:
            colours.append(colours[parent])
    return colours


GLYPH: dict[int, str] = {
    ObservedClass.FREE: "·",
    ObservedClass.SOBJ: "#",
    ObservedClass.PLUS: "+",
    ObservedClass.MINUS: "-",
    ObservedClass.TERMINAL_A: "A",
    ObservedClass.TERMINAL_B: "B",
    ObservedClass.TERMINAL_C: "C",
    ObservedClass.MOBJ: "o",
    ObservedClass.STATION_W: "W",
    ObservedClass.STATION_F: "F",
    ObservedClass.STATION_H: "H",
}
"""The character of each class in the terminal (the symbols of layout files, "o" moving)."""
SPENT_PLUS_GLYPH = ","
"""An Obj+ that is regenerating."""
AGENT_GLYPH = "@"
AGENT_CARRYING_GLYPH = "&"
"""The robot, and the robot carrying the item (told apart without colour)."""

ANSI_STYLE: dict[int, str] = {
    ObservedClass.FREE: "",
    ObservedClass.SOBJ: "90",
    ObservedClass.PLUS: "1;32",
    ObservedClass.MINUS: "1;31",
    ObservedClass.TERMINAL_A: "1;33",
    ObservedClass.TERMINAL_B: "1;34",
    ObservedClass.TERMINAL_C: "1;35",
    ObservedClass.MOBJ: "1;38;5;208",
    ObservedClass.STATION_W: "1;36",
    ObservedClass.STATION_F: "1;33",
    ObservedClass.STATION_H: "1;35",
}
"""The SGR parameters of each class's glyph when colour is on."""
SPENT_PLUS_STYLE = "2;32"
AGENT_STYLE = "1;7"
AGENT_CARRYING_STYLE = "1;7;33"

KIND_RGB: tuple[tuple[int, int, int], ...] = tuple(RGB[seen] for seen in OBSERVED_OF_KIND)
"""The colour of each cell kind, indexed by :class:`~attentional.world.objects.CellKind`."""
KIND_GLYPH: tuple[str, ...] = tuple(GLYPH[seen] for seen in OBSERVED_OF_KIND)
"""The terminal character of each cell kind, indexed by its code."""
KIND_STYLE: tuple[str, ...] = tuple(ANSI_STYLE[seen] for seen in OBSERVED_OF_KIND)
"""The SGR parameters of each cell kind's glyph, indexed by its code."""
