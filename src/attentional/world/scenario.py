"""Scenario files: a layout plus its moving objects, in TOML (SPEC 1.6).

```toml
layout = "fig2"              # a shipped layout, "generated:S", or a path from this file

[[moving]]                   # a straight segment walked back and forth
kind = "patrol"
start = [5, 10]              # (row, col)
end = [5, 20]
phase = 0                    # index of the starting cell on the cycle
erratic = false              # pauses with probability p_pause per step

[[moving]]                   # a rectangle's perimeter
kind = "loop"
top_left = [12, 30]
bottom_right = [15, 36]
clockwise = true

[[moving]]                   # any cycle of adjacent (or equal) cells
kind = "cells"
cells = [[3, 3], [3, 4], [4, 4]]

[[moving]]                   # a patrol whose turning points move (SPEC 1.4 v2)
kind = "patrol"
start = [20, 10]
end = [20, 16]

[[moving.changes]]           # from step 300 on: the same line, new ends
at = 300                     # steps the world has made when the change applies
start = [20, 8]
end = [20, 13]
```

Route changes (``[[moving.changes]]`` after a patrol or a loop, in increasing order
of ``at``) give new ends on the patrol's line (``start``, ``end``) or new corners on
the loop's perimeter (``top_left``, ``bottom_right``); the object must not be erratic,
and its cell at ``at`` must lie on the new route, where it continues as
:mod:`attentional.world.routes` says.

Instead of ``[[moving]]`` entries a scenario may ask for generated objects:
``[generate]`` with ``count = N`` (omit ``count`` for 5-15 drawn from the seed) and
``route_changes = K`` (each generated object's changes at random steps in [200, 800];
default 0).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from attentional.errors import InputError, quoted
from attentional.inputs import fault_message, field_hint, load_toml, locate_toml_key, read_text
from attentional.world.config import MAX_MOVING_OBJECTS
from attentional.world.grid import Cell
from attentional.world.layout import (
    GENERATED_PREFIX,
    MAX_LAYOUT_BYTES,
    Layout,
    load_layout,
    shipped_layouts,
)
from attentional.world.moving import (
    MAX_MOBJ_ID,
    MovingObject,
    loop_path,
    path_fault,
    patrol_path,
)
from attentional.world.routes import (
    MAX_ROUTE_CHANGES,
    RouteChangeError,
    is_on_line,
    is_on_perimeter,
    with_route_changes,
)

CellField = Annotated[list[int], Field(min_length=2, max_length=2)]

MAX_STEP = 10**9
"""The latest step of a route change, and the largest ``phase``."""

MAX_CYCLE_CELLS = 10_000
"""The most cells of an explicit cycle (``kind = "cells"``)."""


class _Strict(BaseModel):
    # Strict: ``erratic = "yes"`` or ``start = [1.0, 2]`` is refused, not coerced.
    model_config = ConfigDict(extra="forbid", strict=True)


class PatrolChangeSpec(_Strict):
    """A patrol's new ends on its line, from step ``at`` on."""

    at: int = Field(ge=0, le=MAX_STEP)
    start: CellField
    end: CellField


class LoopChangeSpec(_Strict):
    """A loop's new corners on its perimeter, from step ``at`` on."""

    at: int = Field(ge=0, le=MAX_STEP)
    top_left: CellField
    bottom_right: CellField


class PatrolSpec(_Strict):
    """A patrol: a straight segment walked back and forth."""

    kind: Literal["patrol"]
    id: int | None = Field(None, ge=0, le=MAX_MOBJ_ID)
    start: CellField
    end: CellField
    phase: int = Field(0, ge=0, le=MAX_STEP)
    erratic: bool = False
    changes: list[PatrolChangeSpec] = Field([], max_length=MAX_ROUTE_CHANGES)


class LoopSpec(_Strict):
    """A loop: a rectangle's perimeter."""

    kind: Literal["loop"]
    id: int | None = Field(None, ge=0, le=MAX_MOBJ_ID)
    top_left: CellField
    bottom_right: CellField
    clockwise: bool = True
    phase: int = Field(0, ge=0, le=MAX_STEP)
    erratic: bool = False
    changes: list[LoopChangeSpec] = Field([], max_length=MAX_ROUTE_CHANGES)


class CellsSpec(_Strict):
    """An explicit cycle of cells."""

    kind: Literal["cells"]
    id: int | None = Field(None, ge=0, le=MAX_MOBJ_ID)
    cells: list[CellField] = Field(min_length=1, max_length=MAX_CYCLE_CELLS)
    phase: int = Field(0, ge=0, le=MAX_STEP)
    erratic: bool = False


class GenerateSpec(_Strict):
    """Ask for generated moving objects."""

    count: int | None = Field(None, ge=0, le=MAX_MOVING_OBJECTS)
    route_changes: int = Field(0, ge=0, le=MAX_ROUTE_CHANGES)


class ScenarioSpec(_Strict):
    """The TOML document of a scenario."""

    layout: str
    moving: list[Annotated[PatrolSpec | LoopSpec | CellsSpec, Field(discriminator="kind")]] = Field(
        [], max_length=MAX_MOVING_OBJECTS
    )
    generate: GenerateSpec | None = None


@dataclass(frozen=True)
class Scenario:
    """A checked scenario.

    Attributes:
        layout: The static layout.
        moving_objects: The listed objects, or None when they are generated.
        generate_count: With generated objects: how many (None: drawn 5-15 from the seed).
        source: The file it came from.
        route_changes: With generated objects: route changes of each (SPEC 1.4 v2).
    """

    layout: Layout
    moving_objects: tuple[MovingObject, ...] | None
    generate_count: int | None = None
    source: str = "<memory>"
    route_changes: int = 0


def load_scenario(path: str | Path) -> Scenario:
    """Read and check a scenario file.

    Raises:
        InputError: ``FILE:LINE:COL: what is wrong`` for the first fault.
    """
    path = Path(path)
    return parse_scenario(read_text(path, "scenario", max_bytes=MAX_LAYOUT_BYTES), path)


def parse_scenario(text: str, source: str | Path = "<string>") -> Scenario:
    """Parse and check a scenario from its TOML text.

    Layout paths are resolved relative to the scenario file's folder.

    Raises:
        InputError: Naming file, line and column of the first fault.
    """
    source = str(source)
    document = load_toml(text, source)
    if "map" in document:
        line, col = locate_toml_key(text, ("map",))
        raise InputError(source, "'map' is now 'layout'", line, col)
    try:
        spec = ScenarioSpec.model_validate(document)
    except ValidationError as error:
        first = error.errors()[0]
        loc = _without_union_tag(first["loc"])
        where = ".".join(str(part) for part in loc) or "document"
        message = fault_message(first)
        if first["type"] == "extra_forbidden" and len(loc) == 3 and loc[2] == "changes":
            message = "route changes are for patrols and loops"
        elif first["type"] == "extra_forbidden":
            message += field_hint(ScenarioSpec, first["loc"])
        if first["type"] == "union_tag_invalid":
            loc = (*loc, "kind")  # point at the bad kind, not at the table header
        line, col = locate_toml_key(text, loc)
        raise InputError(source, f"{where}: {message}", line, col) from None
    if spec.moving and spec.generate is not None:
        raise InputError(
            source,
            "give [[moving]] objects or [generate], not both",
            *locate_toml_key(text, ("generate",)),
        )
    layout_ref = spec.layout
    # A shipped or generated name, else a path relative to the scenario's folder (never to
    # the working folder).
    is_named = layout_ref in shipped_layouts() or layout_ref.startswith(GENERATED_PREFIX)
    try:
        layout = load_layout(layout_ref if is_named else Path(source).parent / layout_ref)
    except InputError as error:
        line, col = locate_toml_key(text, ("layout",))
        # The file looked up stays whole in the inner message: it says where the layout was sought.
        why = f"layout {quoted(layout_ref)}: {error.one_line()}"
        raise InputError(source, why, line, col) from None
    if spec.generate is not None or not spec.moving:
        count = spec.generate.count if spec.generate is not None else None
        changes = spec.generate.route_changes if spec.generate is not None else 0
        return Scenario(layout, None, count, source, changes)
    objects: list[MovingObject] = []
    seen_ids: set[int] = set()
    for index, item in enumerate(spec.moving):
        _check_ends_on_grid(item, layout, source, text, index)
        path, key = _path_of(item, source, text, index)
        fault = path_fault(layout, path)
        if fault is not None:
            cell_index, message = fault
            fault_loc: tuple[Any, ...] = ("moving", index, key)
            if key == "cells":
                fault_loc = (*fault_loc, cell_index)
            raise InputError(
                source, f"moving object {index}: {message}", *locate_toml_key(text, fault_loc)
            )
        object_id = item.id if item.id is not None else index
        if object_id in seen_ids:
            raise InputError(
                source,
                f"moving object {index}: duplicate id {object_id}",
                *locate_toml_key(text, ("moving", index, "id")),
            )
        seen_ids.add(object_id)
        obj = MovingObject(object_id, path, item.phase % len(path), item.erratic, item.kind)
        if not isinstance(item, CellsSpec) and item.changes:
            obj = _with_changes(obj, item, layout, source, text, index)
        objects.append(obj)
    return Scenario(layout, tuple(objects), None, source)


def _with_changes(
    obj: MovingObject,
    item: PatrolSpec | LoopSpec,
    layout: Layout,
    source: str,
    text: str,
    index: int,
) -> MovingObject:
    """The object with its ``[[moving.changes]]``, each checked where it is written."""

    def fail(number: int, key: str, message: str) -> InputError:
        where = locate_toml_key(text, ("moving", index, "changes", number, key))
        return InputError(source, f"moving object {index}, change {number}: {message}", *where)

    ends: list[tuple[int, tuple[tuple[str, list[int]], tuple[str, list[int]]]]]
    if isinstance(item, PatrolSpec):
        first, last = _cell(item.start), _cell(item.end)
        ends = [(c.at, (("start", c.start), ("end", c.end))) for c in item.changes]
        shape = f"the patrol's line through {item.start} and {item.end}"

        def is_on(cell: Cell) -> bool:
            return is_on_line(first, last, cell)

        def route(one: Cell, other: Cell) -> tuple[Cell, ...]:
            return patrol_path(one, other)
    else:
        corners = _cell(item.top_left), _cell(item.bottom_right)
        clockwise = item.clockwise
        ends = [
            (c.at, (("top_left", c.top_left), ("bottom_right", c.bottom_right)))
            for c in item.changes
        ]
        shape = f"the loop's rectangle {item.top_left}-{item.bottom_right}"

        def is_on(cell: Cell) -> bool:
            return is_on_perimeter(*corners, cell)

        def route(one: Cell, other: Cell) -> tuple[Cell, ...]:
            return loop_path(one, other, clockwise)

    routes: list[tuple[int, tuple[Cell, ...]]] = []
    for number, (at, pairs) in enumerate(ends):
        for key, pair in pairs:
            if not layout.in_bounds(_cell(pair)):
                size = f"{layout.num_cols}x{layout.num_rows}"
                raise fail(number, key, f"path cell {pair} is off the {size} grid")
            if not is_on(_cell(pair)):
                raise fail(number, key, f"{pair} is off {shape}")
        key = pairs[0][0]
        try:
            path = route(_cell(pairs[0][1]), _cell(pairs[1][1]))
        except ValueError as error:
            raise fail(number, key, str(error)) from None
        fault = path_fault(layout, path)
        if fault is not None:
            raise fail(number, key, fault[1])
        routes.append((at, path))
    try:
        return with_route_changes(obj, routes)
    except RouteChangeError as error:
        raise fail(error.change, "at", str(error)) from None


def _check_ends_on_grid(
    item: PatrolSpec | LoopSpec | CellsSpec, layout: Layout, source: str, text: str, index: int
) -> None:
    # A patrol or loop lies on the grid when its two end cells do; checking them first also
    # keeps a far-off end (``end = [0, 10000000000]``) from building a huge path.
    if isinstance(item, PatrolSpec):
        ends = (("start", item.start), ("end", item.end))
    elif isinstance(item, LoopSpec):
        ends = (("top_left", item.top_left), ("bottom_right", item.bottom_right))
    else:
        return
    for key, pair in ends:
        if not layout.in_bounds(_cell(pair)):
            raise InputError(
                source,
                f"moving object {index}: path cell {pair} is off the "
                f"{layout.num_cols}x{layout.num_rows} grid",
                *locate_toml_key(text, ("moving", index, key)),
            )


def _path_of(
    item: PatrolSpec | LoopSpec | CellsSpec, source: str, text: str, index: int
) -> tuple[tuple[Cell, ...], str]:
    try:
        if isinstance(item, PatrolSpec):
            return patrol_path(_cell(item.start), _cell(item.end)), "start"
        if isinstance(item, LoopSpec):
            corners = _cell(item.top_left), _cell(item.bottom_right)
            return loop_path(*corners, item.clockwise), "top_left"
        return tuple(_cell(cell) for cell in item.cells), "cells"
    except ValueError as error:
        raise InputError(
            source,
            f"moving object {index}: {error}",
            *locate_toml_key(text, ("moving", index, "kind")),
        ) from None


def _cell(pair: list[int]) -> Cell:
    return int(pair[0]), int(pair[1])


def _without_union_tag(loc: tuple[int | str, ...]) -> tuple[int | str, ...]:
    # Pydantic puts the kind of a [[moving]] entry after its index: ("moving", 0, "cells",
    # "cells", 1). Drop only that tag, not a field of the same name.
    return tuple(
        part
        for i, part in enumerate(loc)
        if not (i > 0 and isinstance(loc[i - 1], int) and part in {"patrol", "loop", "cells"})
    )
