"""Static layouts: the ASCII layout format, its checks and the shipped layouts (SPEC 1.6).

A layout file is a rectangle of the symbols of SPEC table 1.2 (``.``, ``#``,
``+``, ``-``, ``A``, ``B``, ``C``, and the stations ``W``, ``F``, ``H`` of the needs
beside energy, at most one of each), one text line per grid row. Blank lines
at the end and lines starting with ``;`` (comments, anywhere) are ignored.

A layout is named by a shipped name (``"fig2"``), a file path,
``"generated:S"`` / ``"generated:S:RxC"``: the layout drawn from seed ``S``
(R rows and C columns, 30 x 50 by default; :mod:`attentional.world.generated`), or
``"generated:FAMILY:S"``: world family FAMILY's layout of seed ``S``
(:mod:`attentional.world.families`).
"""

from __future__ import annotations

import functools
import hashlib
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from attentional.errors import InputError, close_match
from attentional.inputs import read_text_prefix
from attentional.world.generated import DEFAULT_COLS, DEFAULT_ROWS, generate_cells
from attentional.world.grid import Cell, move_counts
from attentional.world.objects import CELL_OBJECTS, STATION_KINDS, SYMBOL_TO_KIND, CellKind

MIN_SIZE = 5
"""The shortest side of a layout, cells."""
MAX_SIZE = 200
"""The longest side of a layout, cells: rows and columns are checked as a file is read."""
MAX_LAYOUT_BYTES = 1 << 20
"""The largest layout file read, bytes (a 200x200 grid is about 40 kB; the rest for comments)."""
COMMENT = ";"


@dataclass(frozen=True)
class Layout:
    """A static layout: what lies in every cell, and where the terminals are.

    Attributes:
        name: The layout's name (file stem or shipped name).
        cells: ``(num_rows, num_cols)`` int8 array of :class:`CellKind`, read-only.
        source: Where it was read from, for messages.

    Its sizes, terminals and cell lists are worked out once, on first use, and
    then read as plain attributes (the agent reads them every step).
    """

    name: str
    cells: np.ndarray
    source: str = "<memory>"
    _positions: dict[CellKind, tuple[Cell, ...]] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )
    _sight: dict[int, tuple[np.ndarray, np.ndarray]] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )

    def __post_init__(self) -> None:
        cells = np.array(self.cells, dtype=np.int8)
        cells.setflags(write=False)
        object.__setattr__(self, "cells", cells)
        for kind in CellKind:
            rows, cols = np.nonzero(cells == kind)
            self._positions[kind] = tuple(zip(rows.tolist(), cols.tolist(), strict=True))

    def __eq__(self, other: object) -> bool:
        # Compares the grid by value (the dataclass default compared arrays and raised);
        # ``source`` only serves messages.
        if not isinstance(other, Layout):
            return NotImplemented
        return self.name == other.name and np.array_equal(self.cells, other.cells)

    def __hash__(self) -> int:
        return hash((self.name, self.shape, self.cells.tobytes()))

    @functools.cached_property
    def num_rows(self) -> int:
        """Number of grid rows."""
        return int(self.cells.shape[0])

    @functools.cached_property
    def num_cols(self) -> int:
        """Number of grid columns."""
        return int(self.cells.shape[1])

    @functools.cached_property
    def shape(self) -> tuple[int, int]:
        """``(num_rows, num_cols)``."""
        return self.num_rows, self.num_cols

    def cells_of(self, kind: CellKind) -> tuple[Cell, ...]:
        """Every cell holding ``kind``, in row-major order."""
        return self._positions[kind]

    def terminal(self, kind: CellKind) -> Cell:
        """The single cell of terminal ``kind`` (A, B or C)."""
        return self._positions[kind][0]

    @functools.cached_property
    def terminal_a(self) -> Cell:
        """Terminal A, the pick-up point and start."""
        return self.terminal(CellKind.TERMINAL_A)

    @functools.cached_property
    def terminal_b(self) -> Cell:
        """Terminal B, the delivery point."""
        return self.terminal(CellKind.TERMINAL_B)

    @functools.cached_property
    def terminal_c(self) -> Cell:
        """Terminal C, the recharge station."""
        return self.terminal(CellKind.TERMINAL_C)

    @functools.cached_property
    def terminals(self) -> tuple[Cell, Cell, Cell]:
        """Terminals A, B and C."""
        return self.terminal_a, self.terminal_b, self.terminal_c

    def station(self, symbol: str) -> Cell | None:
        """The cell of the station with ``symbol`` (W, F or H; C is :attr:`terminal_c`), if any."""
        found = self._positions[SYMBOL_TO_KIND[symbol]]
        return found[0] if found else None

    @functools.cached_property
    def plus_cells(self) -> tuple[Cell, ...]:
        """Every Obj+ cell."""
        return self._positions[CellKind.PLUS]

    @functools.cached_property
    def minus_cells(self) -> tuple[Cell, ...]:
        """Every Obj- cell."""
        return self._positions[CellKind.MINUS]

    def in_bounds(self, cell: Cell) -> bool:
        """Whether ``cell`` lies on the grid."""
        return 0 <= cell[0] < self.num_rows and 0 <= cell[1] < self.num_cols

    def kind_at(self, cell: Cell) -> CellKind:
        """What lies at ``cell`` (which must be on the grid)."""
        return self._kinds[cell[0]][cell[1]]

    def is_blocked(self, cell: Cell) -> bool:
        """Whether ``cell`` is off the grid or a static object."""
        return not self.in_bounds(cell) or self._blocks[cell[0]][cell[1]]

    @functools.cached_property
    def _kinds(self) -> tuple[tuple[CellKind, ...], ...]:
        """The grid as rows of :class:`CellKind` (plain Python: read every step by the agent)."""
        return tuple(tuple(CellKind(k) for k in row) for row in self.cells.tolist())

    @functools.cached_property
    def _blocks(self) -> tuple[tuple[bool, ...], ...]:
        """Per cell, whether its object blocks movement."""
        return tuple(tuple(CELL_OBJECTS[k].blocks_movement for k in row) for row in self._kinds)

    def blocked_cells(self, avoid_minus: bool = False) -> np.ndarray:
        """A bool array of the grid's shape: True where a move may not enter.

        Static objects block; with ``avoid_minus`` Obj- cells count as blocked too
        (the reachability rule of SPEC 1.6).
        """
        blocked = np.array([obj.blocks_movement for obj in CELL_OBJECTS])[self.cells]
        if avoid_minus:
            blocked |= self.cells == CellKind.MINUS
        return blocked

    def sight_masks(self, radius: int) -> tuple[np.ndarray, np.ndarray]:
        """Per cell: an SObj or the border, and an Obj-, within the window around it.

        The window is the ``(2 * radius + 1)`` square centred on the cell (the agent's
        sensor window). Worked out once per radius, on first use (the layout is static).

        Returns:
            Two read-only bool arrays of the grid's shape: SObj or border seen, Obj- seen.
        """
        known = self._sight.get(radius)
        if known is None:
            known = self._sight[radius] = self._sight_of(radius)
        return known

    def _sight_of(self, radius: int) -> tuple[np.ndarray, np.ndarray]:
        rows, cols = self.shape
        # The grid with a frame of border cells as wide as the window's half-width.
        blocked = np.ones((rows + 2 * radius, cols + 2 * radius), dtype=bool)
        blocked[radius:-radius, radius:-radius] = self.cells == int(CellKind.SOBJ)
        minus = np.zeros_like(blocked)
        minus[radius:-radius, radius:-radius] = self.cells == int(CellKind.MINUS)
        side = 2 * radius + 1
        sobj_seen = np.zeros((rows, cols), dtype=bool)
        minus_seen = np.zeros((rows, cols), dtype=bool)
        for d_row in range(side):
            for d_col in range(side):
                sobj_seen |= blocked[d_row : d_row + rows, d_col : d_col + cols]
                minus_seen |= minus[d_row : d_row + rows, d_col : d_col + cols]
        sobj_seen.setflags(write=False)
        minus_seen.setflags(write=False)
        return sobj_seen, minus_seen

    def content_hash(self) -> str:
        """A SHA-256 of the grid's shape and contents (not its name)."""
        digest = hashlib.sha256()
        digest.update(np.asarray(self.shape, dtype=np.int64).tobytes())
        digest.update(self.cells.tobytes())
        return digest.hexdigest()

    def to_text(self) -> str:
        """The layout in the ASCII format, one line per row."""
        symbols = [obj.symbol for obj in CELL_OBJECTS]
        return "\n".join("".join(symbols[k] for k in row) for row in self.cells.tolist()) + "\n"


def parse_layout(text: str, source: str | Path = "<string>", name: str | None = None) -> Layout:
    """Parse and check an ASCII layout.

    Args:
        text: The layout text.
        source: The file it came from, for error messages.
        name: The layout's name; the file stem by default.

    Returns:
        The layout, checked as :func:`check_layout` does.

    Raises:
        InputError: With file, line and column of the first fault.
    """
    source = str(source)
    rows, line_numbers = _grid_rows(text, source)
    if not rows or not rows[0]:
        raise InputError(source, "the layout is empty")
    num_rows, num_cols = len(rows), len(rows[0])
    if not (MIN_SIZE <= num_rows <= MAX_SIZE and MIN_SIZE <= num_cols <= MAX_SIZE):
        raise InputError(
            source,
            f"the layout is {num_cols}x{num_rows} (columns x rows); "
            f"each side must be {MIN_SIZE} to {MAX_SIZE}",
        )
    layout_name = name if name is not None else Path(source).stem
    layout = Layout(layout_name, np.array(rows, dtype=np.int8), source)
    check_layout(layout, line_numbers)
    return layout


def _grid_rows(text: str, source: str) -> tuple[list[list[int]], list[int]]:
    """The grid's rows of cell kinds and the file line of each, checked line by line.

    A row longer than :data:`MAX_SIZE` cells or a row after the :data:`MAX_SIZE`-th is
    refused where it is found, before anything after it is read.
    """
    rows: list[list[int]] = []
    line_numbers: list[int] = []
    lines = text.split("\n")
    while lines and not lines[-1].strip():
        lines.pop()
    limit = f"a layout is at most {MAX_SIZE}x{MAX_SIZE} cells"
    for line_no, raw in enumerate(lines, start=1):
        line = raw.removesuffix("\r")
        if line.startswith(COMMENT) or (not rows and not line.strip()):
            continue  # comments, and blank lines before the first row
        if len(line) > MAX_SIZE:
            raise InputError(
                source, f"this row has more than {MAX_SIZE} cells ({limit})", line_no, MAX_SIZE + 1
            )
        if len(rows) == MAX_SIZE:
            raise InputError(source, f"more than {MAX_SIZE} rows ({limit})", line_no, 1)
        row: list[int] = []
        for col_no, symbol in enumerate(line, start=1):
            kind = SYMBOL_TO_KIND.get(symbol)
            if kind is None:
                known = " ".join(repr(obj.symbol) for obj in CELL_OBJECTS)
                raise InputError(
                    source, f"unknown symbol {symbol!r} (known: {known})", line_no, col_no
                )
            row.append(int(kind))
        if rows and len(row) != len(rows[0]):
            col = min(len(row), len(rows[0])) + 1
            raise InputError(
                source,
                f"ragged rows: this row has {len(row)} cells, the first has {len(rows[0])}",
                line_no,
                col,
            )
        rows.append(row)
        line_numbers.append(line_no)
    return rows, line_numbers


def check_layout(layout: Layout, line_numbers: list[int] | None = None) -> None:
    """Check the rules every layout must meet (SPEC 1.6).

    Exactly one A, B and C; each terminal reaches the others without entering
    an Obj- or a static object. Reachability uses 4-connected moves, so that a
    valid layout serves both connectivities (a gap passable only diagonally does
    not count).

    Args:
        layout: The layout to check.
        line_numbers: The file line of each grid row (for messages); row + 1 by default.

    Raises:
        InputError: Naming the first fault.
    """

    def line_of(row: int) -> int:
        return line_numbers[row] if line_numbers is not None else row + 1

    source = layout.source
    for kind, label in (
        (CellKind.TERMINAL_A, "A"),
        (CellKind.TERMINAL_B, "B"),
        (CellKind.TERMINAL_C, "C"),
    ):
        found = layout.cells_of(kind)
        if not found:
            raise InputError(source, f"missing terminal {label}")
        if len(found) > 1:
            row, col = found[1]
            raise InputError(
                source,
                f"duplicate terminal {label} (the first is at line {line_of(found[0][0])}, "
                f"column {found[0][1] + 1})",
                line_of(row),
                col + 1,
            )
    _check_terminals_connected(layout, line_of)
    _check_stations(layout, line_of)


def _check_stations(layout: Layout, line_of: Callable[[int], int]) -> None:
    """At most one of each need's station, each reaching A as the terminals do."""
    safe = layout.blocked_cells(avoid_minus=True)
    from_a = move_counts(safe, layout.terminal_a, connectivity=4) >= 0
    for kind in STATION_KINDS:
        found = layout.cells_of(kind)
        symbol = CELL_OBJECTS[kind].symbol
        if len(found) > 1:
            row, col = found[1]
            raise InputError(
                layout.source,
                f"duplicate station {symbol} (the first is at line {line_of(found[0][0])}, "
                f"column {found[0][1] + 1})",
                line_of(row),
                col + 1,
            )
        if found and not from_a[found[0]]:
            row, col = found[0]
            raise InputError(
                layout.source,
                f"station {symbol} cannot reach A without entering Obj- or SObj"
                " (4-connected moves)",
                line_of(row),
                col + 1,
            )


def check_stations(layout: Layout, stations: tuple[str, ...], where: str = "world.needs") -> None:
    """Every need's station (``stations``: symbols) is in ``layout``.

    Raises:
        InputError: Naming the first need whose station the layout lacks.
    """
    for index, symbol in enumerate(stations):
        if layout.station(symbol) is None:
            raise InputError(
                layout.source,
                f"{where}[{index}] has its station at {symbol}, and the layout has no {symbol}",
            )


def _check_terminals_connected(layout: Layout, line_of: Callable[[int], int]) -> None:
    """Each terminal reaches the others without entering Obj- or SObj (4-connected moves).

    The message names the terminal that is cut off (A walled in names A, not B) and what
    cuts it off: Obj- when it would be reachable through them, else SObj.
    """
    labels = ("A", "B", "C")
    cells = [layout.terminal(kind) for kind in _TERMINALS]
    safe = layout.blocked_cells(avoid_minus=True)
    reach = [move_counts(safe, cell, connectivity=4) >= 0 for cell in cells]
    linked = [[bool(reach[i][cells[j]]) for j in range(3)] for i in range(3)]
    if all(all(row) for row in linked):
        return
    alone = [i for i in range(3) if not any(linked[i][j] for j in range(3) if j != i)]
    # One terminal cut off from the two others, or all three apart (then A is named).
    cut = alone[0] if len(alone) == 1 else 0
    others = [labels[j] for j in range(3) if j != cut]
    walls = move_counts(layout.blocked_cells(), cells[cut], connectivity=4) >= 0
    through_minus = all(walls[cells[j]] for j in range(3) if j != cut)
    how = "without entering Obj-" if through_minus else "past the static objects"
    if len(alone) == 3:
        message = f"terminals A, B and C cannot reach one another {how}"
    else:
        message = f"terminal {labels[cut]} cannot reach {' or '.join(others)} {how}"
    row, col = cells[cut]
    raise InputError(layout.source, f"{message} (4-connected moves)", line_of(row), col + 1)


_TERMINALS = (CellKind.TERMINAL_A, CellKind.TERMINAL_B, CellKind.TERMINAL_C)


def shipped_layouts() -> list[str]:
    """Names of the layouts that ship with the package."""
    folder = resources.files("attentional.data").joinpath("layouts")
    return sorted(p.name.removesuffix(".txt") for p in folder.iterdir() if p.name.endswith(".txt"))


GENERATED_PREFIX = "generated:"
_GENERATED = re.compile(r"^generated:(?P<seed>\d+)(?::(?P<rows>\d+)x(?P<cols>\d+))?$")
FAMILY_NAME = r"[a-z][a-z0-9]*(?:-[a-z0-9]+)*"
"""A world family's name: lower-case words of letters and digits joined by hyphens."""
_FAMILY_MEMBER = re.compile(rf"^generated:(?P<family>{FAMILY_NAME}):(?P<seed>\d+)$")

FamilyLayouts = Callable[[str, int], Layout]
"""``family_layout(family, seed)``: a world family's layout of a seed (``generated:FAMILY:S``)."""

_family_layouts: list[FamilyLayouts] = []
"""Where ``generated:FAMILY:S`` names are made: the one function given to :func:`use_families`."""


def use_families(family_layout: FamilyLayouts) -> None:
    """Make ``generated:FAMILY:S`` name ``family_layout(FAMILY, S)`` in :func:`load_layout`.

    :mod:`attentional.world.families` gives its registry's here when it is imported
    (the package :mod:`attentional.world` imports it): it builds on this module, which
    therefore does not import it.
    """
    _family_layouts[:] = [family_layout]


def generated_name(seed: int, num_rows: int, num_cols: int) -> str:
    """The name of a generated layout: ``generated:S``, with ``:RxC`` when not 30 x 50."""
    if (num_rows, num_cols) == (DEFAULT_ROWS, DEFAULT_COLS):
        return f"{GENERATED_PREFIX}{seed}"
    return f"{GENERATED_PREFIX}{seed}:{num_rows}x{num_cols}"


def generated_layout(
    seed: int, num_rows: int = DEFAULT_ROWS, num_cols: int = DEFAULT_COLS
) -> Layout:
    """The layout drawn from ``seed`` (SPEC 1.6 v2), checked like every layout.

    Its name is :func:`generated_name`'s, so that ``load_layout(layout.name)`` gives it back.

    Raises:
        InputError: For a seed or a size out of range.
    """
    name = generated_name(seed, num_rows, num_cols)
    try:
        cells = generate_cells(seed, num_rows, num_cols)
    except ValueError as error:
        raise InputError(name, str(error)) from None
    layout = Layout(name, cells, name)
    check_layout(layout)
    return layout


def _generated_reference(text_name: str) -> Layout:
    member = _FAMILY_MEMBER.match(text_name)
    if member is not None and _family_layouts:
        return _family_layouts[0](member["family"], int(member["seed"]))
    match = _GENERATED.match(text_name)
    if match is None:
        shown = text_name if len(text_name) <= 80 else text_name[:77] + "..."
        raise InputError(
            shown,
            "a generated layout is named generated:SEED, generated:SEED:ROWSxCOLS"
            " or generated:FAMILY:SEED",
        )
    rows, cols = match["rows"], match["cols"]
    size = (int(rows), int(cols)) if rows is not None and cols is not None else ()
    return generated_layout(int(match["seed"]), *size)


def load_layout(name_or_path: str | Path) -> Layout:
    """Load a layout: shipped (``"fig2"``), generated (``"generated:S[:RxC]"``) or a file.

    ``"generated:FAMILY:S"`` is world family FAMILY's layout of seed ``S``.

    Raises:
        InputError: If the file cannot be read or is not a valid layout, or a generated
            layout's name is malformed or names an unknown family.
    """
    text_name = str(name_or_path)
    if text_name in shipped_layouts():
        resource = resources.files("attentional.data").joinpath("layouts", f"{text_name}.txt")
        return parse_layout(resource.read_text(encoding="utf-8"), f"{text_name}", name=text_name)
    if text_name.startswith(GENERATED_PREFIX):
        return _generated_reference(text_name)
    path = Path(name_or_path)
    shipped = shipped_layouts()
    match = close_match(text_name, shipped)
    hint = f"did you mean {match}? " if match is not None else ""
    missing = f"no such layout file ({hint}shipped layouts: {', '.join(shipped)})"
    text, is_complete = read_text_prefix(path, "layout", missing, MAX_LAYOUT_BYTES)
    if not is_complete:
        _grid_rows(text, str(path))  # a row too long or too many rows, named where it is
        raise InputError(
            path,
            f"the layout file is larger than {MAX_LAYOUT_BYTES} bytes"
            f" (a layout is at most {MAX_SIZE}x{MAX_SIZE} cells)",
        )
    return parse_layout(text, path)
