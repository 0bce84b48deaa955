"""State encoders: how each value map sees the world (the states of SPEC 2's table).

Training and acting must agree on these numbers, so both use the functions
here: the sub-problem builders to lay out their tables, the agent's State
Evaluation modules to look up a value map at the current situation.

- goto / collect maps: the agent's cell, ``row * num_cols + col``.
- ``avoid_sobj``: an 8-bit mask, bit ``i`` set when the ``i``-th neighbour in
  move order N, NE, E, SE, S, SW, W, NW is a static object or off the grid.
- ``avoid_minus``: the offset of the nearest Obj- closer than the attention
  range R (Chebyshev distance at most R - 1), an index of the
  ``(2R - 1) x (2R - 1)`` window, or the window's "none" state.
- ``avoid_mobj``: the window offset of the nearest moving object closer than
  R, times 9, plus its displacement (an index of the king moves, 0 =
  standing still), or the window's "none" state. A k-step map is read at
  each object closer than R in the same numbering (:meth:`Window.mobj_states`).
- ``energy``: the energy level itself, 0 .. max.
- ``level``: a need's level itself, 0 .. its capacity (the boundary map of a need
  beside energy, named by the need).

The two window encodings depend on R: :class:`Window` lays them out for one
R (:func:`window`; R = 3, the paper's, gives a 5x5 window and the constants
below). "Nearest" is by Chebyshev distance, ties broken by the row-major
order of the offsets (:attr:`Window.order`).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from functools import cache

from attentional.world.grid import Cell, distance, moves
from attentional.world.layout import Layout

DEFAULT_ATTENTION_RANGE = 3
"""R: objects closer than this (Chebyshev) are "in range" [paper: R = 3]."""
MAX_ATTENTION_RANGE = 10
"""The largest R the window encodings are built for (a 19 x 19 window)."""
ORIGIN: Cell = (0, 0)
"""The agent's own offset."""

NEIGHBOURS: tuple[Cell, ...] = moves(8)[1:]
"""The 8 neighbour offsets in move order N, NE, E, SE, S, SW, W, NW (mask bits 0..7)."""
NUM_SOBJ_STATES = 1 << len(NEIGHBOURS)

DISPLACEMENTS: tuple[Cell, ...] = moves(8)
"""A moving object's one-step displacement, indexed like the king moves (0 = still)."""
NUM_DISPLACEMENTS = len(DISPLACEMENTS)

MOBJ_ENCODING = "mobj_offset_displacement"
"""The state encoding of ``avoid_mobj`` maps, one-step and k-step alike."""
WINDOW_ENCODINGS = ("minus_offset", MOBJ_ENCODING)
"""The state encodings that depend on R (of ``avoid_minus`` and ``avoid_mobj``)."""


@dataclass(frozen=True)
class Window:
    """The offsets closer than R to the agent, and the two encodings over them.

    Args:
        attention_range: R, from 1 to :data:`MAX_ATTENTION_RANGE`.

    Attributes:
        radius: R - 1: offsets run from ``-radius`` to ``+radius``.
        side: ``2R - 1``.
        num_offsets: ``side ** 2``, the agent's own cell included.
        order: Every offset from nearest to farthest; among equals, row-major.
        no_minus: ``avoid_minus`` state when no Obj- is in range (``num_offsets``).
        num_minus_states: ``num_offsets + 1``.
        no_mobj: ``avoid_mobj`` state when no moving object is in range.
        num_mobj_states: ``num_offsets * 9 + 1``.
    """

    attention_range: int
    radius: int = field(init=False)
    side: int = field(init=False)
    num_offsets: int = field(init=False)
    order: tuple[Cell, ...] = field(init=False, repr=False)
    no_minus: int = field(init=False)
    num_minus_states: int = field(init=False)
    no_mobj: int = field(init=False)
    num_mobj_states: int = field(init=False)
    _index: dict[Cell, int] = field(init=False, repr=False, compare=False)
    _rank: dict[Cell, int] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not 1 <= self.attention_range <= MAX_ATTENTION_RANGE:
            raise ValueError(
                f"attention range R must be 1 .. {MAX_ATTENTION_RANGE}, not {self.attention_range}"
            )
        radius = self.attention_range - 1
        side = 2 * radius + 1
        values = {
            "radius": radius,
            "side": side,
            "num_offsets": side * side,
            "no_minus": side * side,
            "num_minus_states": side * side + 1,
            "no_mobj": side * side * NUM_DISPLACEMENTS,
            "num_mobj_states": side * side * NUM_DISPLACEMENTS + 1,
        }
        for name, value in values.items():
            object.__setattr__(self, name, value)
        offsets = [self.index_offset(i) for i in range(side * side)]
        object.__setattr__(self, "_index", {offset: i for i, offset in enumerate(offsets)})
        order = sorted(offsets, key=lambda o: (distance(ORIGIN, o), self.offset_index(o)))
        object.__setattr__(self, "order", tuple(order))
        # Place of each offset in the order: "nearer" is one comparison of ints.
        object.__setattr__(self, "_rank", {offset: i for i, offset in enumerate(order)})

    def contains(self, offset: Cell) -> bool:
        """Whether an offset is in the window (closer than R)."""
        return distance(ORIGIN, offset) <= self.radius

    def offset_index(self, offset: Cell) -> int:
        """Index of an offset in the window, row-major from ``(-radius, -radius)``.

        Raises:
            ValueError: If the offset lies outside the window.
        """
        index = self._index.get((offset[0], offset[1]))
        if index is None:
            raise ValueError(f"offset {offset} is outside the {self.side}x{self.side} window")
        return index

    def index_offset(self, index: int) -> Cell:
        """The offset ``(d_row, d_col)`` of a window index (inverse of :meth:`offset_index`)."""
        return index // self.side - self.radius, index % self.side - self.radius

    def nearest_offset(self, agent: Cell, cells: Iterable[Cell]) -> Cell | None:
        """The offset from ``agent`` of the nearest of ``cells`` closer than R, or None."""
        rank = self._rank
        best = len(rank)
        found: Cell | None = None
        for cell in cells:
            offset = (cell[0] - agent[0], cell[1] - agent[1])
            place = rank.get(offset, best)  # outside the window: never nearer
            if place < best:
                best, found = place, offset
        return found

    def minus_state(self, agent: Cell, minus_cells: Iterable[Cell]) -> int:
        """State of ``avoid_minus``: the window index of the nearest Obj-, or :attr:`no_minus`."""
        offset = self.nearest_offset(agent, minus_cells)
        return self.no_minus if offset is None else self.offset_index(offset)

    def mobj_state(self, agent: Cell, mobjs: Iterable[tuple[Cell, Cell]]) -> int:
        """State of ``avoid_mobj`` from ``(cell, displacement)`` pairs of the moving objects.

        The displacement is the object's next move: predicted by the forward
        model when acting, the true one in training (SPEC 2).

        Returns:
            ``offset_index * 9 + displacement_index`` of the nearest object closer
            than R, or :attr:`no_mobj`.
        """
        rank = self._rank
        best = len(rank)
        nearest: tuple[Cell, Cell] | None = None
        for cell, move in mobjs:
            offset = (cell[0] - agent[0], cell[1] - agent[1])
            place = rank.get(offset, best)  # as nearest_offset: the first of the nearest
            if place < best:
                best, nearest = place, (offset, move)
        if nearest is None:
            return self.no_mobj
        return self.mobj_state_of(*nearest)

    def mobj_states(self, agent: Cell, mobjs: Iterable[tuple[Cell, Cell]]) -> list[int]:
        """The ``avoid_mobj`` state of each moving object closer than R, in the order given.

        What a k-step map is read at, one object at a time (:meth:`mobj_state` is the
        nearest one's).
        """
        states = []
        for cell, move in mobjs:
            offset = (cell[0] - agent[0], cell[1] - agent[1])
            if offset in self._rank:
                states.append(self.mobj_state_of(offset, move))
        return states

    def mobj_state_of(self, offset: Cell, displacement: Cell) -> int:
        """``avoid_mobj`` state of an object at ``offset`` (in range) moving by ``displacement``."""
        return self.offset_index(offset) * NUM_DISPLACEMENTS + displacement_index(displacement)


@cache
def window(attention_range: int = DEFAULT_ATTENTION_RANGE) -> Window:
    """The :class:`Window` of an attention range R (one per R and process).

    Raises:
        ValueError: For an R outside 1 .. :data:`MAX_ATTENTION_RANGE`.
    """
    return Window(attention_range)


DEFAULT_WINDOW = window(DEFAULT_ATTENTION_RANGE)
"""The paper's window, R = 3: 5x5 offsets."""
WINDOW_RADIUS = DEFAULT_WINDOW.radius
"""Half-width of the paper's window: offsets -2 .. +2."""
WINDOW_SIDE = DEFAULT_WINDOW.side
NUM_OFFSETS = DEFAULT_WINDOW.num_offsets
"""25 offsets in the paper's window, the agent's own cell included."""
OFFSET_ORDER = DEFAULT_WINDOW.order
NO_MINUS = DEFAULT_WINDOW.no_minus
"""``avoid_minus`` state when no Obj- is in range (R = 3)."""
NUM_MINUS_STATES = DEFAULT_WINDOW.num_minus_states
NO_MOBJ = DEFAULT_WINDOW.no_mobj
"""``avoid_mobj`` state when no moving object is in range (R = 3)."""
NUM_MOBJ_STATES = DEFAULT_WINDOW.num_mobj_states


def offset_index(offset: Cell) -> int:
    """:meth:`Window.offset_index` of the paper's window (R = 3)."""
    return DEFAULT_WINDOW.offset_index(offset)


def index_offset(index: int) -> Cell:
    """:meth:`Window.index_offset` of the paper's window (R = 3)."""
    return DEFAULT_WINDOW.index_offset(index)


def mobj_state_of(offset: Cell, displacement: Cell) -> int:
    """:meth:`Window.mobj_state_of` of the paper's window (R = 3)."""
    return DEFAULT_WINDOW.mobj_state_of(offset, displacement)


def cell_state(cell: Cell, num_cols: int) -> int:
    """State of a goto or collect map: ``row * num_cols + col``."""
    return cell[0] * num_cols + cell[1]


def state_cell(state: int, num_cols: int) -> Cell:
    """The cell of a goto or collect state (inverse of :func:`cell_state`)."""
    return state // num_cols, state % num_cols


def sobj_mask_state(layout: Layout, cell: Cell) -> int:
    """State of ``avoid_sobj``: bit ``i`` set when neighbour ``i`` is a static object or border."""
    mask = 0
    for bit, (d_row, d_col) in enumerate(NEIGHBOURS):
        if layout.is_blocked((cell[0] + d_row, cell[1] + d_col)):
            mask |= 1 << bit
    return mask


def minus_state(agent: Cell, minus_cells: Iterable[Cell], attention_range: int) -> int:
    """State of ``avoid_minus`` for an attention range R (:meth:`Window.minus_state`)."""
    return window(attention_range).minus_state(agent, minus_cells)


def mobj_state(agent: Cell, mobjs: Iterable[tuple[Cell, Cell]], attention_range: int) -> int:
    """State of ``avoid_mobj`` for an attention range R (:meth:`Window.mobj_state`)."""
    return window(attention_range).mobj_state(agent, mobjs)


def num_minus_states(attention_range: int) -> int:
    """Rows of an ``avoid_minus`` map built for an attention range R."""
    return window(attention_range).num_minus_states


def num_mobj_states(attention_range: int) -> int:
    """Rows of an ``avoid_mobj`` map built for an attention range R."""
    return window(attention_range).num_mobj_states


def displacement_index(displacement: Cell) -> int:
    """Index of a one-step displacement among the king moves (0 = still).

    Raises:
        ValueError: If it is not a king move.
    """
    index = _DISPLACEMENT_INDEX.get((displacement[0], displacement[1]))
    if index is None:
        raise ValueError(f"displacement {displacement} is not a king move")
    return index


_DISPLACEMENT_INDEX = {move: i for i, move in enumerate(DISPLACEMENTS)}


def energy_state(energy: int, max_energy: int) -> int:
    """State of the ``energy`` map: the energy level, clamped to ``0 .. max_energy``."""
    return min(max(int(energy), 0), max_energy)
