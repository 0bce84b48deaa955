"""Route changes of moving objects: the same line or rectangle, moved turning points (SPEC 1.4 v2).

A patrol keeps its line: the end points of a new route lie on the straight line
through the patrol's own ``start`` and ``end`` (beyond them too). A loop keeps its
rectangle: the corners of a new route lie on the perimeter of the loop's own
``top_left``-``bottom_right`` rectangle, so that every route it takes is a rectangle
inside that one, walked in the same direction (clockwise or not). Changes apply at
steps known in advance and to non-erratic objects only, whose cell at any step is
known beforehand: the object's cell at the step of a change must lie on the new route.

How an object continues on its new route (:func:`entry_index`): when the world has
made ``at`` steps the object stands at cell ``p``, having come from ``q``, the cell
before ``p`` on its route. It goes straight on if the new route lets it: it continues
from the place of ``p`` on the new route whose next cell is ``p + (p - q)``. Where the
new route has no such place, ``p`` is a turning point of the new route (a patrol's new
end, a loop's new corner) and it continues from the place of ``p`` (a patrol's end and
every cell of a loop occur once on their cycle). So a patrol passes straight through a
cell where it used to turn once that cell is no longer an end, and turns at a cell it
used to pass once that cell is an end: known situations end differently.

Example: the patrol ``(2, 1)-(2, 5)`` from ``(2, 1)`` is at ``(2, 5)`` after 4 steps,
coming from ``(2, 4)``. With the new ends ``(2, 1)-(2, 6)`` at step 4 it goes on to
``(2, 6)`` in step 5 (it would have turned back to ``(2, 4)``), then back to ``(2, 5)``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from attentional.world.grid import Cell, distance
from attentional.world.layout import Layout
from attentional.world.moving import (
    MAX_PATROL_LENGTH,
    MIN_PATROL_LENGTH,
    MovingObject,
    RouteChange,
    loop_path,
    path_fault,
    patrol_path,
)

CHANGE_STEPS = (200, 800)
"""The inclusive range of steps of generated route changes [ours, SPEC 1.4 v2]."""

MAX_ROUTE_CHANGES = 100
"""The most route changes of one moving object."""


class RouteChangeError(ValueError):
    """A route change that cannot apply; ``change`` is its index in the object's list."""

    def __init__(self, change: int, message: str) -> None:
        super().__init__(message)
        self.change = change


def is_on_line(start: Cell, end: Cell, cell: Cell) -> bool:
    """Whether ``cell`` lies on the straight line through a patrol's ``start`` and ``end``."""
    d_row, d_col = end[0] - start[0], end[1] - start[1]
    length = distance(start, end)
    if length == 0:
        return cell == start
    step = (d_row // length, d_col // length)
    offset = (cell[0] - start[0], cell[1] - start[1])
    # The step is a king move: ``cell`` is on the line when the offset is parallel to it.
    return offset[0] * step[1] == offset[1] * step[0]


def is_on_perimeter(top_left: Cell, bottom_right: Cell, cell: Cell) -> bool:
    """Whether ``cell`` lies on the perimeter of a loop's rectangle."""
    (r0, c0), (r1, c1) = top_left, bottom_right
    inside = r0 <= cell[0] <= r1 and c0 <= cell[1] <= c1
    return inside and (cell[0] in (r0, r1) or cell[1] in (c0, c1))


def entry_index(route: Sequence[Cell], index: int, new_route: Sequence[Cell]) -> int:
    """Where an object at ``route[index]`` continues on ``new_route`` (the module's rule).

    Args:
        route: The cycle the object follows now.
        index: Its place on ``route``; it came from ``route[index - 1]``.
        new_route: The cycle it changes to.

    Returns:
        The index ``i`` of its cell on ``new_route``: its next advance goes to
        ``new_route[(i + 1) % len(new_route)]``.

    Raises:
        ValueError: If its cell is not on ``new_route``.
    """
    here = route[index % len(route)]
    came_from = route[(index - 1) % len(route)]
    ahead = (2 * here[0] - came_from[0], 2 * here[1] - came_from[1])
    places = [i for i, cell in enumerate(new_route) if cell == here]
    if not places:
        raise ValueError(f"the object is at {list(here)}, which is not on the new route")
    for i in places:
        if new_route[(i + 1) % len(new_route)] == ahead:
            return i
    return places[0]


def with_route_changes(
    obj: MovingObject, changes: Sequence[tuple[int, Sequence[Cell]]]
) -> MovingObject:
    """``obj`` with route changes: ``(at, new cycle)`` pairs in increasing order of ``at``.

    Each new cycle is entered by :func:`entry_index` from the object's cell after ``at``
    steps on the route before it.

    Raises:
        RouteChangeError: For an erratic object, a negative ``at``, steps out of
            order, or an object whose cell at ``at`` is not on the new route.
    """
    if obj.erratic and changes:
        raise RouteChangeError(
            0,
            "route changes are for non-erratic objects only (where an erratic object is"
            " at a given step is not known in advance)",
        )
    route, index, done = obj.path, obj.start % len(obj.path), 0
    made: list[RouteChange] = []
    for number, (at, new_route) in enumerate(changes):
        if at < 0:
            raise RouteChangeError(number, f"at = {at}: a change needs a step of 0 or more")
        if made and at <= done:
            raise RouteChangeError(
                number, f"at = {at}: changes go in increasing order of step (the last is at {done})"
            )
        if not new_route:
            raise RouteChangeError(number, "the new route has no cells")
        index = (index + at - done) % len(route)
        try:
            entry = entry_index(route, index, new_route)
        except ValueError as error:
            raise RouteChangeError(number, f"at step {at} {error}") from None
        made.append(RouteChange(at, tuple(new_route), entry))
        route, index, done = made[-1].path, entry, at
    return replace(obj, changes=tuple(made))


def cell_at(obj: MovingObject, steps: int) -> Cell:
    """Where a non-erratic object is after ``steps`` steps, its route changes included."""
    route, index, done = obj.path, obj.start % len(obj.path), 0
    for change in obj.changes:
        if change.at > steps:
            break
        route, index, done = change.path, change.entry, change.at
    return route[(index + steps - done) % len(route)]


def route_fault(layout: Layout, obj: MovingObject) -> str | None:
    """What is wrong with an object's route changes on ``layout``, or None.

    For objects made in code: the rules :func:`with_route_changes` applies, and every
    new route checked like a path (:func:`~attentional.world.moving.path_fault`).
    """
    if not obj.changes:
        return None
    try:
        rebuilt = with_route_changes(obj, [(change.at, change.path) for change in obj.changes])
    except RouteChangeError as error:
        return f"route change {error.change}: {error}"
    for number, (change, expected) in enumerate(zip(obj.changes, rebuilt.changes, strict=True)):
        fault = path_fault(layout, change.path)
        if fault is not None:
            return f"route change {number}: {fault[1]}"
        if change.entry != expected.entry:
            return (
                f"route change {number}: entry {change.entry} is not where the object"
                f" continues ({expected.entry})"
            )
    return None


def draw_route_changes(
    obj: MovingObject,
    layout: Layout,
    count: int,
    rng: np.random.Generator,
    steps: tuple[int, int] = CHANGE_STEPS,
) -> MovingObject:
    """Give a generated patrol or loop ``count`` route changes at random steps (SPEC 1.4 v2).

    The steps are distinct, drawn uniformly from ``steps`` (inclusive). At each, the new
    route is drawn uniformly from every other route through the object's cell there:
    for a patrol, a segment of :data:`MIN_PATROL_LENGTH` to :data:`MAX_PATROL_LENGTH` moves
    on its line (the generator's lengths: one move, two cells, would turn at every step)
    whose cells are free of walls and terminals; for a loop, a rectangle with its corners on
    the loop's own perimeter and none of its cells a wall or a terminal. A step with
    no other route (a 2x2 loop, a patrol walled in at both ends) leaves the route as it
    is. Erratic objects and explicit cycles (``kind = "cells"``) are returned unchanged,
    and ``rng`` is not used for them.

    Args:
        obj: A generated object (its path made by ``patrol_path`` or ``loop_path``).
        layout: The static layout.
        count: Changes to draw (at most the number of steps in ``steps``).
        rng: The generator to draw from.
        steps: Inclusive bounds of the change steps.
    """
    if count <= 0 or obj.erratic or obj.kind not in ("patrol", "loop") or obj.changes:
        return obj
    low, high = steps
    chosen = rng.choice(high - low + 1, size=min(count, high - low + 1), replace=False) + low
    changes: list[tuple[int, tuple[Cell, ...]]] = []
    current = obj
    for at in sorted(int(step) for step in chosen):
        here = cell_at(current, at)
        route = current.changes[-1].path if current.changes else current.path
        options = (
            _patrol_options(obj.path, route, here, layout)
            if obj.kind == "patrol"
            else _loop_options(obj.path, route, here, layout)
        )
        if not options:
            continue
        changes.append((at, options[int(rng.integers(len(options)))]))
        current = with_route_changes(obj, changes)
    return current


def _patrol_options(
    declared: tuple[Cell, ...], route: tuple[Cell, ...], here: Cell, layout: Layout
) -> list[tuple[Cell, ...]]:
    """Every other patrol on the declared line through ``here``, in a fixed order."""
    start, end = declared[0], declared[len(declared) // 2]
    length = distance(start, end)
    step = ((end[0] - start[0]) // length, (end[1] - start[1]) // length)

    def cell(t: int) -> Cell:
        return start[0] + t * step[0], start[1] + t * step[1]

    def usable(t: int) -> bool:
        return path_fault(layout, [cell(t)]) is None

    t_here = distance(start, here) * (1 if _is_ahead(start, step, here) else -1)
    low = t_here
    while low - 1 >= t_here - MAX_PATROL_LENGTH and usable(low - 1):
        low -= 1
    high = t_here
    while high + 1 <= t_here + MAX_PATROL_LENGTH and usable(high + 1):
        high += 1
    cells_now = set(route)
    options = []
    for a in range(low, t_here + 1):
        for b in range(max(t_here, a + MIN_PATROL_LENGTH), min(high, a + MAX_PATROL_LENGTH) + 1):
            path = patrol_path(cell(a), cell(b))
            if set(path) != cells_now:
                options.append(path)
    return options


def _is_ahead(start: Cell, step: Cell, cell: Cell) -> bool:
    """Whether ``cell`` on a line lies at or after ``start`` in the direction ``step``."""
    return (cell[0] - start[0]) * step[0] + (cell[1] - start[1]) * step[1] >= 0


def _loop_options(
    declared: tuple[Cell, ...], route: tuple[Cell, ...], here: Cell, layout: Layout
) -> list[tuple[Cell, ...]]:
    """Every other rectangle with corners on the declared perimeter through ``here``."""
    top_left = declared[0]
    clockwise = declared[1] == (top_left[0], top_left[1] + 1)
    perimeter = sorted(set(declared))
    cells_now = set(route)
    options = []
    for corner in perimeter:
        for other in perimeter:
            if other[0] <= corner[0] or other[1] <= corner[1]:
                continue
            if not is_on_perimeter(corner, other, here):
                continue
            path = loop_path(corner, other, clockwise)
            if set(path) != cells_now and path_fault(layout, path) is None:
                options.append(path)
    return options
