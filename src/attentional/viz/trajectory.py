"""Where a session went: its path over the layout, coloured by the goal that held the motor.

Every step's move is a segment in the colour of the top-level goal whose action
won the motor (:func:`~attentional.viz.palette.goal_rgb`, the replay page's
colours); an arrow every so many steps gives the direction, and every fifth
arrow its step number, so that a long session's tangle still tells which way
and when. The start, the end, the collisions with moving objects, the recharges
and the Obj+ collected are marked. A folder of several sessions (one per
training level) gets one panel each, on the same layout, one legend for all,
outside the grids.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from attentional.viz.figures import cell_ticks, rgb_float, save
from attentional.viz.grid_figure import GridSize, arrange, draw_layout, grid_figure, layout_legend
from attentional.viz.palette import NO_GOAL_RGB, RGB, goal_rgb
from attentional.viz.tables import plural
from attentional.world.grid import Cell
from attentional.world.layout import Layout
from attentional.world.objects import ObservedClass

Trace = dict[str, np.ndarray]

ARROWS = 40
"""About how many direction arrows the longest path gets."""

NUMBERED = 5
"""Every so many arrows carries its step number."""

SPACING = 4
"""Cells between two arrows of the same direction."""

GRID_WIDTH = 8.2
PANEL_WIDTH = 5.4
"""Inches of the grid's width: one session's picture, and each of several side by side."""

EVENTS = (
    ("collisions_mobj", "X", "red", 9, "MObj collision"),
    ("recharge", "*", "gold", 17, "recharge at C"),  # large: its points show around the C
    ("touched_plus", "P", "green", 9, "Obj+ collected"),
)
"""Per-step counters marked where they happened: trace key, marker, colour, size, legend word."""

_RING: dict[str, Any] = {"ms": 12, "mfc": "none", "mec": "black", "mew": 2, "ls": "none"}
START: dict[str, Any] = {"marker": "o", **_RING}
END: dict[str, Any] = {"marker": "s", **_RING}
"""The start's and the end's marks: rings, so that A, C and an event there still show."""


def arrow_step(steps: int) -> int:
    """Steps between two arrows: 1, 2 or 5 times a power of ten, for about :data:`ARROWS`."""
    wanted = max(1.0, steps / ARROWS)
    base = 10 ** math.floor(math.log10(wanted))
    return next(m * base for m in (1, 2, 5, 10) if m * base >= wanted)


def arrow_steps(position: np.ndarray, every: int, spacing: int = SPACING) -> np.ndarray:
    """The steps that carry an arrow: moves at least ``every`` steps apart.

    A move like one already arrowed (the same direction, within ``spacing``
    cells, Chebyshev) is passed over for the next: a route walked ten times gets
    its arrows spread along it rather than piled on the same cells.
    """
    chosen: list[int] = []
    last = -every
    for step in np.flatnonzero(np.any(position[1:] != position[:-1], axis=1)):
        if step - last < every:
            continue
        cell, move = position[step], position[step + 1] - position[step]
        if any(
            np.abs(cell - position[other]).max() < spacing
            and np.array_equal(move, position[other + 1] - position[other])
            for other in chosen
        ):
            continue
        chosen.append(int(step))
        last = int(step)
    return np.array(chosen, dtype=np.int64)


def trajectory(
    layout: Layout,
    sessions: Mapping[str, Trace],
    path: Path,
    title: str = "",
    moving_paths: Sequence[Sequence[Cell]] = (),
) -> None:
    """Draw each of ``sessions`` (panel heading: its key) over ``layout`` and save the PNG.

    Args:
        layout: The sessions' layout.
        sessions: Session traces (version 2) by panel heading ("" for none), in order.
        path: The PNG to write.
        title: The figure's title.
        moving_paths: The cycles of the sessions' moving objects, drawn under the path.
    """
    traces = list(sessions.values())
    every = arrow_step(max(len(trace["position"]) for trace in traces))
    figure, grids = grid_figure(len(traces))
    for (heading, trace), axes in zip(sessions.items(), grids, strict=True):
        _panel(axes, layout, trace, heading, every, moving_paths)
    width = GRID_WIDTH if len(traces) == 1 else PANEL_WIDTH
    arrange(
        figure,
        grids,
        GridSize.of(layout.shape, width),
        _legend_handles(layout, traces, every, bool(moving_paths)),
        legend_columns=3 if len(traces) == 1 else 4,
        title=title or "the robot's path",
    )
    save(figure, path)


def _panel(
    axes: Any,
    layout: Layout,
    trace: Trace,
    heading: str,
    every: int,
    moving_paths: Sequence[Sequence[Cell]],
) -> None:
    """One session over the layout, its counts in the panel's title."""
    from matplotlib.collections import LineCollection

    draw_layout(axes, layout)
    for cycle in moving_paths:
        cells = np.array([*cycle, cycle[0]])
        axes.plot(
            cells[:, 1], cells[:, 0], "-", color=rgb_float(RGB[ObservedClass.MOBJ]), lw=2.5,
            alpha=0.4, zorder=2,
        )  # fmt: skip
    position = trace["position"]
    colours = _step_colours(trace)
    xy = position[:, ::-1].astype(float)  # (col, row): matplotlib's (x, y)
    segments = np.stack([xy[:-1], xy[1:]], axis=1)
    axes.add_collection(
        LineCollection(list(segments), colors=colours[:-1], linewidths=1.4, zorder=3)
    )
    arrows = arrow_steps(position, every)
    if arrows.size:
        start, end = xy[arrows], xy[arrows + 1]
        middle, delta = (start + end) / 2, end - start
        axes.quiver(
            middle[:, 0], middle[:, 1], delta[:, 0], delta[:, 1], color=colours[arrows],
            angles="xy", scale_units="xy", scale=0.7, pivot="mid", width=0.006,
            headwidth=3.5, headlength=4, headaxislength=3.5, zorder=5,
        )  # fmt: skip
        for step, (x, y) in zip(arrows[::NUMBERED], middle[::NUMBERED], strict=True):
            axes.annotate(
                str(step), (x, y), xytext=(4, 4), textcoords="offset points", fontsize=6.5,
                bbox={"boxstyle": "square,pad=0.1", "facecolor": "white", "alpha": 0.75,
                      "linewidth": 0}, zorder=6,
            )  # fmt: skip
    # An event of step i happened where the robot stood after it: the cell recorded at i + 1.
    after = np.vstack([position[1:], position[-1:]])
    for key, marker, colour, size, _ in EVENTS:
        steps = np.flatnonzero(trace[key] > 0)
        axes.plot(
            after[steps, 1], after[steps, 0], marker, color=colour, ms=size, mec="k",
            linestyle="none", zorder=7,
        )  # fmt: skip
    axes.plot(*xy[0], **START, zorder=6)
    axes.plot(*xy[-1], **END, zorder=6)
    cell_ticks(axes, layout.shape)
    axes.set_title((f"{heading}\n" if heading else "") + _counts(trace), fontsize=9, loc="left")


def _step_colours(trace: Trace) -> np.ndarray:
    """``(steps, 3)``: each step in the colour of the goal that won the motor."""
    table = np.array([*goal_rgb([int(p) for p in trace["goal_parents"]]), NO_GOAL_RGB], dtype=float)
    return table[trace["motor_goal"]] / 255  # -1, no winner, is the last row


def _counts(trace: Trace) -> str:
    """What happened in the session, in words."""
    return ", ".join(
        (
            plural(len(trace["position"]), "step"),
            plural(int(np.count_nonzero(trace["delivered"])), "delivery", "deliveries"),
            plural(int(np.count_nonzero(trace["collisions_mobj"])), "MObj collision"),
            plural(int(np.count_nonzero(trace["recharge"])), "recharge"),
        )
    )


def _legend_handles(
    layout: Layout, traces: Sequence[Trace], every: int, has_moving: bool
) -> list[Any]:
    """The legend of every panel: goals, direction, start and end, events, the layout's cells."""
    import matplotlib.patches as mpatches
    from matplotlib.lines import Line2D

    first = traces[0]
    parents = [int(p) for p in first["goal_parents"]]
    colours = goal_rgb(parents)
    held = set(np.concatenate([trace["motor_goal"] for trace in traces]).tolist())
    handles: list[Any] = [
        Line2D([], [], color=rgb_float(colours[goal]), lw=2.5,
               label=f"{first['goal_names'][goal]} holds the motor")
        for goal, parent in enumerate(parents)
        if parent < 0 and goal in held
    ]  # fmt: skip
    if -1 in held:
        handles.append(Line2D([], [], color=rgb_float(NO_GOAL_RGB), lw=2.5, label="no goal moves"))
    handles += [
        Line2D([], [], color="0.25", marker=r"$\rightarrow$", ms=12, linestyle="none",
               label=f"direction (arrows {every:,}+ steps apart; numbers: the step)"),
        Line2D([], [], **START, label="start"),
        Line2D([], [], **END, label="end"),
    ]  # fmt: skip
    for key, marker, colour, _, word in EVENTS:
        if any(np.any(trace[key] > 0) for trace in traces):
            handles.append(
                Line2D([], [], marker=marker, color=colour, ms=8, mec="k", linestyle="none",
                       label=word)
            )  # fmt: skip
    if has_moving:
        handles.append(
            mpatches.Patch(color=rgb_float(RGB[ObservedClass.MOBJ]), alpha=0.4,
                           label="a moving object's path")
        )  # fmt: skip
    stations = {}
    if "need_stations" in first:  # a world with needs beside energy: whose each station is
        names = (str(name) for name in first["need_names"])
        stations = dict(zip((str(s) for s in first["need_stations"]), names, strict=True))
    return handles + layout_legend(layout, stations)
