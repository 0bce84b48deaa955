"""What can be in a cell, described by capabilities (SPEC 1.2).

The dynamics never ask which kind an object is; they ask what it does:
whether it blocks movement, what entering it does to energy and reward,
whether it is used up, and which terminal role it plays. Every number of
SPEC table 1.2 lives here and nowhere else.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum


class CellKind(IntEnum):
    """The static contents of a cell, as stored in a layout's array."""

    FREE = 0
    """Empty floor."""
    SOBJ = 1
    """A static object: blocks the agent, a bump costs -5."""
    PLUS = 2
    """Obj+: +10 energy and +1 reward on entry, then empty for a while."""
    MINUS = 3
    """Obj-: -10 energy and -1 reward on every entry."""
    TERMINAL_A = 4
    """Where the item is picked up; the session starts here."""
    TERMINAL_B = 5
    """Where the item is delivered (+20)."""
    TERMINAL_C = 6
    """The recharge station."""
    STATION_W = 7
    """The station of a need other than energy (``world.needs``, symbol W)."""
    STATION_F = 8
    """The station of a need other than energy (symbol F)."""
    STATION_H = 9
    """The station of a need other than energy (symbol H)."""


STATION_KINDS: tuple[CellKind, ...] = (CellKind.STATION_W, CellKind.STATION_F, CellKind.STATION_H)
"""The stations a need other than energy may have, in the order of their symbols."""


class ObservedClass(IntEnum):
    """Classes in the observation window: the cell kinds plus what moves or lies outside."""

    FREE = 0
    """Empty floor, or an Obj+ that is regenerating."""
    SOBJ = 1
    """A static object."""
    PLUS = 2
    """A charged Obj+."""
    MINUS = 3
    """An Obj-."""
    TERMINAL_A = 4
    """Terminal A."""
    TERMINAL_B = 5
    """Terminal B."""
    TERMINAL_C = 6
    """Terminal C."""
    MOBJ = 7
    """A moving object (drawn over whatever lies beneath it)."""
    OUTSIDE = 8
    """Beyond the grid border."""
    STATION_W = 9
    """The W station (numbered after the classes of a one-need world, which keep theirs)."""
    STATION_F = 10
    """The F station."""
    STATION_H = 11
    """The H station."""


NUM_OBSERVED_CLASSES = len(ObservedClass)

OBSERVED_OF_KIND: tuple[ObservedClass, ...] = (
    *(ObservedClass(kind) for kind in range(CellKind.TERMINAL_C + 1)),
    ObservedClass.STATION_W,
    ObservedClass.STATION_F,
    ObservedClass.STATION_H,
)
"""The class a cell kind is seen as, indexed by :class:`CellKind` (A to C keep their codes)."""

# Rewards of the events that are not tied to entering a cell [paper].
MOVING_COLLISION_REWARD = -10.0
"""A collision with a moving object [paper: -10]."""
BUMP_REWARD = -5.0
"""A bump into a static object or the grid border [paper: -5; border ours]."""
DELIVERY_REWARD = 20.0
"""DROP at B while carrying the item [paper: +20]."""
CHARGE_REWARD = 10.0
"""The first charging step of a stay on C [paper: +10 for point C]."""


@dataclass(frozen=True)
class CellObject:
    """A kind of cell content and what it does to an agent.

    Attributes:
        kind: The code stored in layout arrays.
        symbol: Its character in ASCII layout files.
        name: A readable name.
        blocks_movement: Entering is refused and counts as a bump.
        energy_on_enter: Energy change when the agent enters the cell.
        reward_on_enter: Reward when the agent enters the cell.
        is_consumed_on_enter: The object is used up on entry and regenerates later.
        is_pickup: PICK here loads the item (terminal A).
        is_dropoff: DROP here with the item is a delivery (terminal B).
        is_charger: Staying here charges the battery (terminal C).
        is_terminal: One of A, B, C or a need's station (moving objects never enter it).
    """

    kind: CellKind
    symbol: str
    name: str
    blocks_movement: bool = False
    energy_on_enter: int = 0
    reward_on_enter: float = 0.0
    is_consumed_on_enter: bool = False
    is_pickup: bool = False
    is_dropoff: bool = False
    is_charger: bool = False
    is_terminal: bool = False


CELL_OBJECTS: tuple[CellObject, ...] = (
    CellObject(CellKind.FREE, ".", "free"),
    CellObject(CellKind.SOBJ, "#", "SObj", blocks_movement=True),
    CellObject(
        CellKind.PLUS,
        "+",
        "Obj+",
        energy_on_enter=10,
        reward_on_enter=1.0,
        is_consumed_on_enter=True,
    ),
    CellObject(CellKind.MINUS, "-", "Obj-", energy_on_enter=-10, reward_on_enter=-1.0),
    CellObject(CellKind.TERMINAL_A, "A", "terminal A", is_pickup=True, is_terminal=True),
    CellObject(CellKind.TERMINAL_B, "B", "terminal B", is_dropoff=True, is_terminal=True),
    CellObject(CellKind.TERMINAL_C, "C", "terminal C", is_charger=True, is_terminal=True),
    CellObject(CellKind.STATION_W, "W", "station W", is_terminal=True),
    CellObject(CellKind.STATION_F, "F", "station F", is_terminal=True),
    CellObject(CellKind.STATION_H, "H", "station H", is_terminal=True),
)
"""Indexed by :class:`CellKind`."""

SYMBOL_TO_KIND: dict[str, CellKind] = {obj.symbol: obj.kind for obj in CELL_OBJECTS}
