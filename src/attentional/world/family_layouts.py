"""The layouts of the shipped world families: spread stations, a far charger, traffic (SPEC 1.6.1).

A family's layout of a seed is drawn from a stream of its own (:func:`family_stream`),
never the one of ``generated:S`` or of a simulation with the same seed. Each generator
starts from a draw of :func:`~attentional.world.generated.draw_cells` (obstacles, A and
B far apart, 3-5 Obj+ and 3-5 Obj-), moves what its family is about, and draws again
when one of the family's rules fails, so that a seed always gives one layout: same
seed, same bytes. The layout is named ``generated:FAMILY:SEED`` and checked like every
layout (:func:`~attentional.world.layout.check_layout`).

Distances here are shortest-path move counts (:func:`~attentional.world.grid.move_counts`):
"plain" ones go around static objects only (those of :mod:`attentional.world.shortest`),
"safe" ones around Obj- too.
"""

from __future__ import annotations

import zlib
from collections.abc import Callable

import numpy as np

from attentional.errors import InputError
from attentional.world.generated import (
    DEFAULT_COLS,
    DEFAULT_ROWS,
    DETOUR,
    MAX_DRAWS,
    MAX_SEED,
    draw_cells,
)
from attentional.world.grid import Cell, move_counts
from attentional.world.layout import GENERATED_PREFIX, Layout, check_layout
from attentional.world.objects import SYMBOL_TO_KIND, CellKind

CellDraw = Callable[[np.random.Generator], np.ndarray | None]
"""One draw of a family's cells from its stream; None when one of its rules fails."""

STATION_SYMBOLS = ("C", "W", "F", "H")
"""The stations of a needs family, in the order of its needs: energy's C, then W, F, H."""
STATION_GAP = 10
"""Fewest plain 8-connected moves between two stations of a needs family [ours]."""

FAR_ENERGY = 90
"""The battery of the far-station family (``world.max_energy``), in moves [ours]."""
FAR_SHARE = 0.95
"""The battery is at most this share of the cycle A->B->C->A (plain 8-connected moves) [ours]."""
FAR_DETOUR = 10
"""Going by C is at least this many plain 8-connected moves longer than A->B [ours]."""
FAR_LEG = 0.7
"""The longest leg C -> a cell of the route -> C (safe moves), as a share of the battery [ours]."""
OFF_ROUTE = 6
"""An Obj+ off the route costs at least this many moves more than A->B going by it [ours]."""
ROUTE_PLUS = 2
"""Obj+ of the far-station family on a shortest A->B path."""
OFF_ROUTE_PLUS = 2
"""Obj+ of the far-station family off the route."""
C_TRIES = 20
"""Places of C tried per draw of the far-station family before drawing again."""

_FAMILY_STREAM = 0xFA11
"""The first spawn key of every family's stream (``generated:S``'s is another)."""


def family_stream(name: str, seed: int) -> np.random.Generator:
    """The generator of family ``name``'s layout of ``seed``: a stream of its own.

    The family's name (its CRC-32) is part of the spawn key, so that two families
    draw different layouts from one seed.
    """
    key = zlib.crc32(name.encode("utf-8"))
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(_FAMILY_STREAM, key)))


def family_layout_name(name: str, seed: int) -> str:
    """``generated:NAME:SEED``: what ``load_layout`` reads back as that layout."""
    return f"{GENERATED_PREFIX}{name}:{seed}"


def drawn_layout(name: str, seed: int, draw: CellDraw) -> Layout:
    """Family ``name``'s layout of ``seed``: ``draw`` on its stream until it gives cells.

    Args:
        name: The family.
        seed: 0 to :data:`~attentional.world.generated.MAX_SEED`.
        draw: One draw of the cells (:data:`CellDraw`).

    Returns:
        The layout, named :func:`family_layout_name` and checked like every layout.

    Raises:
        InputError: For a seed out of range, or when :data:`MAX_DRAWS` draws all fail.
    """
    label = family_layout_name(name, seed)
    if not 0 <= seed <= MAX_SEED:
        raise InputError(label, f"the seed must be 0 to {MAX_SEED}, not {seed}")
    rng = family_stream(name, seed)
    for _ in range(MAX_DRAWS):
        cells = draw(rng)
        if cells is not None:
            layout = Layout(label, cells, label)
            check_layout(layout)
            return layout
    raise InputError(label, f"no layout met the family's rules in {MAX_DRAWS} draws")


def _only(cells: np.ndarray, kind: CellKind) -> Cell:
    rows, cols = np.nonzero(cells == kind)
    return int(rows[0]), int(cols[0])


def _choose(rng: np.random.Generator, mask: np.ndarray) -> Cell | None:
    """A cell of ``mask`` drawn uniformly (row-major order), or None when it has none."""
    found = np.argwhere(mask)
    if len(found) == 0:
        return None
    row, col = found[int(rng.integers(len(found)))]
    return int(row), int(col)


def _safe_reach(cells: np.ndarray, start: Cell) -> np.ndarray:
    """Cells that ``start`` reaches without entering SObj or Obj- (4-connected, as the checks)."""
    blocked = (cells == CellKind.SOBJ) | (cells == CellKind.MINUS)
    return move_counts(blocked, start, connectivity=4) >= 0


def needs_cells(rng: np.random.Generator, count: int) -> np.ndarray | None:
    """One draw of a needs family's cells: ``count`` stations of :data:`STATION_SYMBOLS`.

    The draw's C is taken away; then each station in turn (C first) goes on a free cell
    that A reaches without entering SObj or Obj-, off the A-B corridor as C of a
    generated layout is (``d(A, S) + d(S, B) >= d(A, B) + DETOUR`` with 8- and
    4-connected moves) and at least :data:`STATION_GAP` moves from every station
    placed before it; None when one has no such cell.
    """
    cells = draw_cells(rng, DEFAULT_ROWS, DEFAULT_COLS)
    if cells is None:
        return None
    a, b = _only(cells, CellKind.TERMINAL_A), _only(cells, CellKind.TERMINAL_B)
    cells[cells == CellKind.TERMINAL_C] = CellKind.FREE
    walls = cells == CellKind.SOBJ
    allowed = (cells == CellKind.FREE) & _safe_reach(cells, a)
    for connectivity in (8, 4):
        from_a = move_counts(walls, a, connectivity)
        from_b = move_counts(walls, b, connectivity)
        allowed &= from_a + from_b >= from_a[b] + DETOUR
    for symbol in STATION_SYMBOLS[:count]:
        station = _choose(rng, allowed)
        if station is None:
            return None
        cells[station] = SYMBOL_TO_KIND[symbol]
        allowed &= move_counts(walls, station, 8) >= STATION_GAP
    return cells


def traffic_cells(rng: np.random.Generator) -> np.ndarray | None:
    """One draw of the traffic family's cells: a generated layout's, as drawn."""
    return draw_cells(rng, DEFAULT_ROWS, DEFAULT_COLS)


def moves_to(cells: np.ndarray, target: Cell) -> np.ndarray:
    """Safe 8-connected moves from every cell to ``target``; -1 where there is no way.

    A cell's moves avoid SObj and Obj-, but a robot standing on an Obj- steps off it:
    its count is one more than its best neighbour's (one that is not an Obj- itself).
    """
    minus = cells == CellKind.MINUS
    counts = move_counts((cells == CellKind.SOBJ) | minus, target, connectivity=8)
    safe = counts.copy()
    for row, col in np.argwhere(minus).tolist():
        around = safe[max(row - 1, 0) : row + 2, max(col - 1, 0) : col + 2]
        reached = around[around >= 0]
        if reached.size:
            counts[row, col] = int(reached.min()) + 1
    return counts


def far_leg_moves() -> int:
    """The most safe moves from C to a cell of the far-station route: half of :data:`FAR_LEG`.

    Going there and back then takes at most ``FAR_LEG`` of :data:`FAR_ENERGY`: 31 moves of 90.
    """
    return int(FAR_LEG * FAR_ENERGY) // 2


def far_station_cells(rng: np.random.Generator) -> np.ndarray | None:
    """One draw of the far-station family's cells: C off the route, Obj+ on and off it.

    The route is every cell of a shortest A-B path (plain 8-connected moves). None when
    no free cell that A reaches safely (4-connected, past SObj and Obj-) makes going by
    C :data:`FAR_DETOUR` moves longer, makes :data:`FAR_ENERGY` at most
    :data:`FAR_SHARE` of the cycle A->B->C->A (so that no delivery fits between two
    visits to C: the robot recharges on its way, at C or from an Obj+) and has every
    cell of the route (on an Obj- or not) within :func:`far_leg_moves` safe moves of it
    (:func:`moves_to`), so that the leg from C to any cell of the route and back takes
    at most :data:`FAR_LEG` of the battery (tried on :data:`C_TRIES` of them), or the
    Obj+ find no room. The draw's
    own C and Obj+ are taken away first; :data:`ROUTE_PLUS` Obj+ go on the route and
    :data:`OFF_ROUTE_PLUS` where going by them costs :data:`OFF_ROUTE` moves or more.
    """
    cells = draw_cells(rng, DEFAULT_ROWS, DEFAULT_COLS)
    if cells is None:
        return None
    a, b = _only(cells, CellKind.TERMINAL_A), _only(cells, CellKind.TERMINAL_B)
    cells[(cells == CellKind.TERMINAL_C) | (cells == CellKind.PLUS)] = CellKind.FREE
    walls = cells == CellKind.SOBJ
    from_a, from_b = move_counts(walls, a, 8), move_counts(walls, b, 8)
    a_to_b = int(from_a[b])
    reachable = (from_a >= 0) & (from_b >= 0)
    detour = np.where(reachable, from_a + from_b - a_to_b, -1)
    route = reachable & (detour == 0)
    floor = (cells == CellKind.FREE) & _safe_reach(cells, a)
    leg = far_leg_moves()
    near_ends = (moves_to(cells, a) <= leg) & (moves_to(cells, b) <= leg)
    # The cycle A->B->C->A is 2 * a_to_b + detour(C) moves: the battery must fall short.
    short = FAR_SHARE * (2 * a_to_b + detour) >= FAR_ENERGY
    places = np.argwhere(floor & (detour >= FAR_DETOUR) & near_ends & short)
    for index in rng.permutation(len(places))[:C_TRIES].tolist():
        c = (int(places[index][0]), int(places[index][1]))
        to_c = moves_to(cells, c)
        if (to_c[route] >= 0).all() and to_c[route].max() <= leg:
            break
    else:
        return None
    cells[c] = CellKind.TERMINAL_C
    for mask, count in ((route, ROUTE_PLUS), (detour >= OFF_ROUTE, OFF_ROUTE_PLUS)):
        for _ in range(count):
            plus = _choose(rng, floor & mask & (cells == CellKind.FREE))
            if plus is None:
                return None
            cells[plus] = CellKind.PLUS
    return cells
