"""Pictures of value maps: values over the grid with greedy arrows, and the non-grid maps.

- goto / collect maps: ``max_a Q`` over the layout and one arrow per cell
  along the mean of its greedy moves (all moves within the tie tolerance of
  the best), a ring where STAY is greedy, a grey dot where more than three
  moves tie (undecided, e.g. an untrained cell).
- ``energy``: the value against the energy, with B-AI (eq. 2) beside it.
- ``avoid_minus``: the 5x5 window, each cell being "the nearest Obj- is
  here", coloured by the mean Q of the moves, with red arrows for the moves
  the map refuses (worse than its best).
- ``avoid_mobj``: one such window per displacement of the object.
- ``avoid_sobj``: the Q table itself (256 masks x moves).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from attentional.io import atomic_path
from attentional.learning.files import ValueMap
from attentional.learning.policy import TIE_TOLERANCE, best_actions
from attentional.learning.states import (
    DISPLACEMENTS,
    NO_MINUS,
    NO_MOBJ,
    NUM_DISPLACEMENTS,
    NUM_OFFSETS,
    WINDOW_RADIUS,
    WINDOW_SIDE,
    index_offset,
)
from attentional.viz.tables import plural
from attentional.world.grid import MOVE_NAMES, moves
from attentional.world.layout import Layout
from attentional.world.objects import CELL_OBJECTS, CellKind


def _moves_of(num_actions: int) -> tuple[tuple[int, int], ...]:
    return moves(8 if num_actions == 9 else 4)


MAX_ARROWS = 3
"""Cells where more greedy moves tie than this get a dot instead of arrows (undecided)."""


def _greedy_sets(q: np.ndarray, tolerance: float) -> list[np.ndarray]:
    """Per state, the greedy actions; empty when more than :data:`MAX_ARROWS` tie."""
    sets = [best_actions(row, tolerance) for row in q]
    return [ties if len(ties) <= MAX_ARROWS else np.array([], int) for ties in sets]


def _worse_sets(q: np.ndarray, tolerance: float) -> list[np.ndarray]:
    """Per state, the actions worse than the best (the moves an avoidance map refuses)."""
    best = q.max(axis=1, keepdims=True)
    return [np.flatnonzero(row) for row in q < best - tolerance]


def _draw_arrows(
    ax: Any,
    cells: list[tuple[int, int]],
    actions: list[np.ndarray],
    steps: Any,
    colour: str = "white",
) -> None:
    xs, ys, us, vs, stay_x, stay_y = [], [], [], [], [], []
    for (row, col), chosen in zip(cells, actions, strict=True):
        for action in chosen:
            d_row, d_col = steps[action]
            if (d_row, d_col) == (0, 0):
                stay_x.append(col)
                stay_y.append(row)
            else:
                xs.append(col)
                ys.append(row)
                us.append(d_col * 0.4)
                vs.append(d_row * 0.4)
    if xs:
        ax.quiver(
            xs,
            ys,
            us,
            vs,
            angles="xy",
            scale_units="xy",
            scale=1,
            width=0.003,
            headwidth=4,
            color=colour,
            edgecolor="black",
            linewidth=0.3,
        )
    if stay_x:
        ax.scatter(stay_x, stay_y, s=14, facecolors="none", edgecolors=colour, linewidths=0.8)


def _draw_flow(ax: Any, q: np.ndarray, blocked: np.ndarray, tolerance: float) -> None:
    """One arrow per cell along the mean of its greedy moves; rings for STAY, dots if undecided."""
    num_rows, num_cols = blocked.shape
    steps = np.array(_moves_of(q.shape[1]), dtype=np.float64)
    greedy = _greedy_sets(q, tolerance)
    arrows: list[tuple[int, int, float, float]] = []
    stays: list[tuple[int, int]] = []
    undecided: list[tuple[int, int]] = []
    for r in range(num_rows):
        for c in range(num_cols):
            chosen = greedy[r * num_cols + c]
            if blocked[r, c]:
                continue
            direction = steps[chosen].mean(axis=0) if len(chosen) else np.zeros(2)
            length = float(np.hypot(*direction))
            if not len(chosen) or (length < 1e-9 and 0 not in chosen):
                undecided.append((r, c))
            elif length < 1e-9:
                stays.append((r, c))
            else:
                arrows.append((r, c, direction[1] / length * 0.4, direction[0] / length * 0.4))
    if arrows:
        rows, cols, us, vs = zip(*arrows, strict=True)
        ax.quiver(
            cols,
            rows,
            us,
            vs,
            angles="xy",
            scale_units="xy",
            scale=1,
            width=0.0025,
            headwidth=4,
            color="white",
        )
    if stays:
        ax.scatter(
            [c for _, c in stays],
            [r for r, _ in stays],
            s=10,
            facecolors="none",
            edgecolors="white",
            linewidths=0.7,
        )
    if undecided:
        ax.scatter([c for _, c in undecided], [r for r, _ in undecided], s=2, color="grey")


def _cell_figure(figure: Any, value_map: ValueMap, layout: Layout, tolerance: float) -> None:
    ax = figure.add_subplot()
    num_rows, num_cols = layout.shape
    q = value_map.q
    blocked = np.array([obj.blocks_movement for obj in CELL_OBJECTS])[layout.cells]
    values = np.ma.masked_array(q.max(axis=1).reshape(num_rows, num_cols), mask=blocked)
    image = ax.imshow(values, cmap="viridis", interpolation="nearest")
    ax.imshow(np.ma.masked_array(blocked, mask=~blocked), cmap="Greys", vmin=0, vmax=1.2)
    figure.colorbar(image, ax=ax, shrink=0.8, label="max_a Q")
    _draw_flow(ax, q, blocked, tolerance)
    for kind, colour in ((CellKind.PLUS, "lime"), (CellKind.MINUS, "red")):
        for r, c in layout.cells_of(kind):
            ax.text(
                c,
                r,
                CELL_OBJECTS[kind].symbol,
                ha="center",
                va="center",
                color=colour,
                fontsize=9,
                fontweight="bold",
            )
    for kind in (CellKind.TERMINAL_A, CellKind.TERMINAL_B, CellKind.TERMINAL_C):
        r, c = layout.terminal(kind)
        ax.text(
            c,
            r,
            CELL_OBJECTS[kind].symbol,
            ha="center",
            va="center",
            color="orange",
            fontsize=10,
            fontweight="bold",
        )
    ax.set_xticks([])
    ax.set_yticks([])


def _energy_figure(
    figure: Any, value_map: ValueMap, boundary: Callable[[float], float] | None
) -> None:
    ax = figure.add_subplot()
    # State 0 is the terminal "depleted" state; its row carries no value.
    values = value_map.q.max(axis=1)[1:]
    energy = np.arange(1, len(values) + 1)
    ax.plot(energy, values, color="tab:blue")
    ax.axhline(0.0, color="grey", linewidth=0.5)
    ax.set_xlabel("energy E")
    ax.set_ylabel("Val(E)", color="tab:blue")
    if boundary is not None:
        twin = ax.twinx()
        twin.plot(energy, [boundary(float(v)) for v in values], color="tab:red")
        twin.set_ylabel("B-AI (eq. 2)", color="tab:red")
        twin.set_ylim(-0.02, 1.02)


def _window(
    ax: Any,
    q: np.ndarray,
    states: list[int],
    steps: Any,
    tolerance: float,
    vmin: float,
    vmax: float,
) -> Any:
    """One 5x5 window: each cell is "the hazard is at this offset", the agent in the middle.

    Coloured by the mean Q over the moves; red arrows are the moves the map refuses.
    """
    values = np.full((WINDOW_SIDE, WINDOW_SIDE), np.nan)
    cells = []
    for index, state in enumerate(states):
        d_row, d_col = index_offset(index)
        values[d_row + WINDOW_RADIUS, d_col + WINDOW_RADIUS] = q[state].mean()
        cells.append((d_row + WINDOW_RADIUS, d_col + WINDOW_RADIUS))
    image = ax.imshow(values, cmap="viridis", vmin=vmin, vmax=vmax, interpolation="nearest")
    worse = _worse_sets(q, tolerance)
    _draw_arrows(ax, cells, [worse[s] for s in states], steps, colour="red")
    ax.plot(WINDOW_RADIUS, WINDOW_RADIUS, marker="s", markersize=4, color="orange")
    ax.set_xlim(-0.5, WINDOW_SIDE - 0.5)
    ax.set_ylim(WINDOW_SIDE - 0.5, -0.5)
    ax.set_xticks([])
    ax.set_yticks([])
    return image


def _mean_range(q: np.ndarray) -> tuple[float, float]:
    means = q.mean(axis=1)
    low, high = float(means.min()), float(means.max())
    return (low, high) if high > low else (low - 1.0, high + 1.0)


def _minus_figure(figure: Any, value_map: ValueMap, tolerance: float) -> None:
    q = value_map.q
    ax = figure.add_subplot()
    image = _window(
        ax,
        q,
        list(range(NUM_OFFSETS)),
        _moves_of(q.shape[1]),
        tolerance,
        float(q.max(axis=1).min()),
        float(q.max(axis=1).max()),
    )
    figure.colorbar(image, ax=ax, label="max_a Q")
    ax.set_xlabel(f"cell = offset of the nearest Obj-; none: {q[NO_MINUS].max():.3f}")


def _mobj_figure(figure: Any, value_map: ValueMap, tolerance: float) -> None:
    q = value_map.q
    steps = _moves_of(q.shape[1])
    vmin, vmax = _mean_range(q)
    axes = figure.subplots(3, 3)
    image = None
    for d_index, (d_row, d_col) in enumerate(DISPLACEMENTS):
        ax = axes[d_row + 1, d_col + 1]
        states = [i * NUM_DISPLACEMENTS + d_index for i in range(NUM_OFFSETS)]
        image = _window(ax, q, states, steps, tolerance, vmin, vmax)
        ax.set_title(f"object moves {MOVE_NAMES[8][d_index]}", fontsize=8)
    figure.colorbar(image, ax=axes, shrink=0.6, label="mean over moves of Q")
    figure.text(
        0.01,
        0.01,
        f"cell = the object's offset; red = refused moves; none: {q[NO_MOBJ].max():.3f}",
        fontsize=8,
    )


def _table_figure(figure: Any, value_map: ValueMap) -> None:
    ax = figure.add_subplot()
    q = value_map.q
    image = ax.imshow(q, aspect="auto", cmap="viridis", interpolation="nearest")
    names = MOVE_NAMES[8 if q.shape[1] == 9 else 4]
    ax.set_xticks(range(q.shape[1]), names[: q.shape[1]], fontsize=7)
    ax.set_xlabel("action")
    ax.set_ylabel("state")
    figure.colorbar(image, ax=ax, label="Q")


def flat_map_note(q: np.ndarray) -> str:
    """What a map whose every Q value is the same means; empty for any other map."""
    if q.size == 0 or not np.all(q == q.flat[0]):
        return ""
    if q.flat[0] == 0.0:
        return (
            "Every Q value is 0: this map has learned nothing yet (no training\n"
            "episode reached its reward), so all moves tie and none is preferred."
        )
    return f"Every Q value is {q.flat[0]:.4g}: all moves tie everywhere and none is preferred."


def draw_value_map(
    value_map: ValueMap,
    path: str | Path,
    layout: Layout | None = None,
    tolerance: float = TIE_TOLERANCE,
    boundary: Callable[[float], float] | None = None,
) -> None:
    """Draw a value map to a PNG file (atomically).

    Args:
        value_map: The map.
        path: The PNG to write.
        layout: The layout of a goto or collect map (required for those).
        tolerance: Greedy ties within this of the best are all drawn.
        boundary: For the energy map, eq. (2)'s B-AI of a value, drawn beside it (the
            caller passes :func:`attentional.agent.attention.boundary_attention`: viz
            reads the agent's formulas, it does not import them).

    Raises:
        ValueError: For a goto or collect map without its layout.
    """
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    if value_map.encoding == "cell" and layout is None:
        raise ValueError(f"drawing {value_map.goal} needs its layout")
    size = (11, 7) if value_map.encoding in ("cell", "mobj_offset_displacement") else (7, 5)
    figure = Figure(figsize=size, layout="constrained")
    if value_map.encoding == "cell" and layout is not None:
        _cell_figure(figure, value_map, layout, tolerance)
    elif value_map.encoding == "energy":
        _energy_figure(figure, value_map, boundary)
    elif value_map.encoding == "minus_offset":
        _minus_figure(figure, value_map, tolerance)
    elif value_map.encoding == "mobj_offset_displacement":
        _mobj_figure(figure, value_map, tolerance)
    else:
        _table_figure(figure, value_map)
    level = "exact" if value_map.iterations is None else plural(value_map.iterations, "iteration")
    figure.suptitle(f"{value_map.goal} on {value_map.layout_name}: {level} ({value_map.method})")
    note = flat_map_note(value_map.q)
    if note:
        figure.text(
            0.5,
            0.5,
            note,
            ha="center",
            va="center",
            fontsize=11,
            color="darkred",
            bbox={"facecolor": "white", "alpha": 0.9, "edgecolor": "darkred"},
        )
    with atomic_path(path, suffix=".png") as tmp:
        figure.savefig(tmp, format="png", dpi=110)
