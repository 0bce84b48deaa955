"""Colours and glyphs shared by the ANSI and RGB renderers."""

from __future__ import annotations

from attentional.world.objects import ObservedClass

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
}
AGENT_RGB = (20, 20, 20)
ITEM_RGB = (255, 200, 40)
SPENT_PLUS_RGB = (190, 225, 190)

ANSI_GLYPH: dict[int, str] = {
    ObservedClass.FREE: "·",
    ObservedClass.SOBJ: "\x1b[90m█\x1b[0m",
    ObservedClass.PLUS: "\x1b[1;32m+\x1b[0m",
    ObservedClass.MINUS: "\x1b[1;31m-\x1b[0m",
    ObservedClass.TERMINAL_A: "\x1b[1;33mA\x1b[0m",
    ObservedClass.TERMINAL_B: "\x1b[1;34mB\x1b[0m",
    ObservedClass.TERMINAL_C: "\x1b[1;35mC\x1b[0m",
    ObservedClass.MOBJ: "\x1b[1;38;5;208mo\x1b[0m",
}
SPENT_PLUS_GLYPH = "\x1b[2;32m+\x1b[0m"
AGENT_GLYPH = "\x1b[1;7m@\x1b[0m"
AGENT_CARRYING_GLYPH = "\x1b[1;7;33m@\x1b[0m"
