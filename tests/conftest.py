"""Shared fixtures: tiny hand-made layouts and a helper to build a World on them."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import pytest

from attentional.world.config import WorldConfig
from attentional.world.dynamics import World
from attentional.world.grid import Cell
from attentional.world.layout import Layout, parse_layout
from attentional.world.moving import MovingObject

# Every map below is drawn with row 0 on top; cells are (row, col).

OPEN_5X5 = """\
A....
.....
.....
.....
B...C
"""
"""Nothing but the terminals: A (0, 0), B (4, 0), C (4, 4)."""

WALLED_7X7 = """\
.......
.A#....
.......
...+...
...-...
.B...C.
.......
"""
"""A (1, 1) with a wall east of it (1, 2); Obj+ (3, 3), Obj- (4, 3), B (5, 1), C (5, 5)."""

STATIONS_5X5 = """\
A...W
.....
..F..
.....
B...C
"""
"""The terminals of OPEN_5X5 and two needs' stations: W (0, 4) and F (2, 2)."""

TERMINALS_ROW = """\
.......
.ABC...
.......
.+.-...
.......
"""
"""A (1, 1), B (1, 2), C (1, 3) side by side; Obj+ (3, 1), Obj- (3, 3)."""

CORNER_B = """\
B....
.....
..A..
.....
....C
"""
"""B in the top-left corner (0, 0), A in the middle (2, 2), C (4, 4)."""


def layout_of(text: str, name: str = "tiny") -> Layout:
    """Parse a layout given as text (checked like any layout file)."""
    return parse_layout(text, f"<{name}>", name=name)


def mobj(object_id: int, *cells: Cell, start: int = 0, erratic: bool = False) -> MovingObject:
    """A moving object on the cycle ``cells``, at ``cells[start]`` on reset."""
    return MovingObject(object_id, tuple(cells), start=start, erratic=erratic)


WorldFactory = Callable[..., World]


@pytest.fixture
def make_world() -> WorldFactory:
    """Build a World from map text, moving objects and config fields.

    Keyword arguments ``agent``, ``energy`` and ``carrying`` set the starting state
    (the World's public attributes); the rest are :class:`WorldConfig` fields.
    """

    def build(
        text: str,
        objects: Sequence[MovingObject] = (),
        *,
        agent: Cell | None = None,
        energy: int | None = None,
        carrying: bool = False,
        seed: int = 0,
        **config: Any,
    ) -> World:
        world = World(layout_of(text), objects, WorldConfig(**config), np.random.default_rng(seed))
        if agent is not None:
            world.agent = agent
        if energy is not None:
            world.energy = energy
        world.carrying = carrying
        return world

    return build


@pytest.fixture
def open_layout() -> Layout:
    """The 5x5 map with only the terminals."""
    return layout_of(OPEN_5X5, "open")


@pytest.fixture
def walled_layout() -> Layout:
    """The 7x7 map with a wall, an Obj+ and an Obj-."""
    return layout_of(WALLED_7X7, "walled")
