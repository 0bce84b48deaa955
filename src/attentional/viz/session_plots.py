"""The figures of one session, from its trace: what it attended, its value maps.

Where it went is :mod:`attentional.viz.trajectory`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from attentional.viz.figures import level_label, pyplot, save
from attentional.world.layout import Layout


def _motor_holders(trace: dict[str, np.ndarray], goals: int) -> np.ndarray:
    """``(steps, goals)`` bool: the goal is on the path from the motor winner to its leaf."""
    steps = len(trace["energy"])
    holds = np.zeros((steps, goals), dtype=bool)
    parents = trace.get("goal_parents")
    for key in ("motor_goal", "motor_leaf"):
        if key in trace:
            winners = trace[key]
            seen = winners >= 0
            holds[np.flatnonzero(seen), winners[seen]] = True
    if parents is not None and "motor_leaf" in trace:
        # Every ancestor of the leaf holds it too.
        current = trace["motor_leaf"].copy()
        while np.any(current >= 0):
            seen = current >= 0
            holds[np.flatnonzero(seen), current[seen]] = True
            current = np.where(seen, parents[np.maximum(current, 0)], -1)
    return holds


MAX_POINTS = 1000
"""Points of a line in the attention plot; longer sessions are shown by the maximum per bin."""


def _runs(flags: np.ndarray) -> list[tuple[int, int]]:
    """``(start, length)`` of each run of True: step ``t`` covers ``[t, t + 1)``."""
    edges = np.diff(np.concatenate([[0], flags.astype(np.int8), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    return [(int(a), int(b - a)) for a, b in zip(starts, ends, strict=True)]


def attention(trace: dict[str, np.ndarray], path: Path) -> None:
    """Each goal's priority (eq. 1) and S, M, B attention over the session: one panel a goal.

    Goals in tree order, children indented under their parents; shaded where the
    goal holds the motor (the winning top-level goal and the goals down to the
    acting leaf). Every panel has the same step axis and its own value axis.
    """
    import matplotlib.patches as mpatches
    from matplotlib.lines import Line2D

    plt = pyplot()
    names = [str(n) for n in trace["goal_names"]]
    goals = len(names)
    parents = trace.get("goal_parents", np.full(goals, -1))
    depth = np.zeros(goals, dtype=int)
    for goal, parent in enumerate(parents):
        depth[goal] = 0 if parent < 0 else depth[parent] + 1
    steps = np.arange(len(trace["energy"]))
    holds = _motor_holders(trace, goals)
    series = (
        ("priority", "black", 1.0, "priority (eq. 1)"),
        ("sensory_attention", "tab:blue", 0.7, "S: sensory attention"),
        ("motor_attention", "tab:red", 0.7, "M: motor attention"),
        ("boundary_attention", "tab:purple", 0.7, "B: boundary attention (eq. 2)"),
    )
    # Over more steps than a picture has pixels, one line point per bin of steps.
    per_bin = max(1, -(-len(steps) // MAX_POINTS))
    binned = per_bin > 1
    starts = np.arange(0, len(steps), per_bin)
    x = starts if binned else steps
    height = 0.62 * goals + 1.3  # inches: a panel a goal, the legend and title above
    figure, panels = plt.subplots(goals, 1, figsize=(11, height), sharex=True, squeeze=False)
    for goal in range(goals):
        axes = panels[goal][0]
        top = 0.0
        for key, colour, width, _ in series:
            values = trace[key][:, goal]
            if key != "priority" and not np.any(values):
                continue  # an index this goal never has stays off its panel
            if binned:  # the largest value of each bin, so that no spike is lost
                values = np.maximum.reduceat(values, starts)
            axes.plot(x, values, lw=width, color=colour, drawstyle="steps-post")
            top = max(top, float(values.max(initial=0.0)))
        axes.broken_barh(
            _runs(holds[:, goal]),
            (0, 1),
            color="tab:orange",
            alpha=0.25,
            linewidth=0,
            transform=axes.get_xaxis_transform(),
        )
        axes.set_ylim(0, max(0.05, top * 1.15))
        axes.yaxis.set_major_locator(plt.MaxNLocator(2))
        axes.tick_params(labelsize=7)
        axes.set_ylabel(
            "  " * int(depth[goal]) + names[goal],
            rotation=0,
            ha="right",
            va="center",
            fontsize=8,
            fontweight="bold" if depth[goal] == 0 else "normal",
        )
        axes.grid(axis="x", alpha=0.3)
    last = panels[-1][0]
    last.set_xlim(0, max(1, len(steps)))
    last.set_xlabel("step")
    handles = [
        *(Line2D([], [], color=c, lw=w * 1.5, label=label) for _, c, w, label in series),
        mpatches.Patch(color="tab:orange", alpha=0.25, label="holds the motor"),
    ]
    figure.suptitle(
        "Each goal's indices over the session (values from 0 to 1; each panel has its own scale)"
        + (f"; the largest of every {per_bin} steps" if binned else ""),
        fontsize=10,
        y=1 - 0.1 / height,
    )
    figure.legend(
        handles=handles,
        loc="upper center",
        bbox_to_anchor=(0.5, 1 - 0.35 / height),
        ncol=5,
        fontsize=8,
        frameon=False,
    )
    figure.subplots_adjust(
        left=0.17, right=0.98, top=1 - 0.8 / height, bottom=0.5 / height, hspace=0.15
    )
    save(figure, path)


def value_maps(
    layout: Layout,
    by_level: dict[Any, dict[str, np.ndarray]],
    path: Path,
    goals: tuple[str, ...] = ("goto_A", "goto_B", "goto_C"),
) -> None:
    """Heatmaps of ``max_a Q`` of the goto maps at every level (rows: goals, columns: levels).

    Walls are white; cells with no positive value yet (``max_a Q <= 0``: the
    map knows no way to the target from there) are grey, so the coverage of a
    partly trained map shows. A power scale keeps the small values far from
    the target visible.
    """
    import matplotlib.colors as colors

    plt = pyplot()
    levels = list(by_level)
    figure, grid = plt.subplots(
        len(goals), len(levels), figsize=(2.6 * len(levels), 1.7 * len(goals)), squeeze=False
    )
    blocked = layout.cells == 1
    cmap = plt.get_cmap("viridis").with_extremes(bad="white")
    for row, goal in enumerate(goals):
        for col, level in enumerate(levels):
            axes = grid[row][col]
            table = by_level[level][goal]
            values = np.clip(table.max(axis=1).reshape(layout.shape), 0.0, None)
            untouched = (table.max(axis=1) <= 0.0).reshape(layout.shape) & ~blocked
            axes.imshow(
                np.ma.masked_where(blocked | untouched, values),
                cmap=cmap,
                norm=colors.PowerNorm(0.25, vmin=0.0, vmax=max(float(values.max()), 1e-9)),
                interpolation="nearest",
            )
            grey = np.zeros((*layout.shape, 4))
            grey[untouched] = (0.6, 0.6, 0.6, 1.0)
            axes.imshow(grey, interpolation="nearest")
            axes.set_xticks([])
            axes.set_yticks([])
            if row == 0:
                axes.set_title(level_label(level), fontsize=9)
            if col == 0:
                axes.set_ylabel(goal, fontsize=9)
            axes.set_xlabel(f"{untouched.sum() / (~blocked).sum():.0%} with no value", fontsize=7)
            if untouched[~blocked].all():
                axes.text(
                    0.5,
                    0.5,
                    "no value anywhere:\nnot trained yet",
                    transform=axes.transAxes,
                    ha="center",
                    va="center",
                    fontsize=8,
                    bbox={"facecolor": "white", "alpha": 0.85, "linewidth": 0},
                )
    figure.suptitle(
        "max_a Q(s, a) of the goto maps (power scale; white: walls, grey: no value yet)",
        fontsize=10,
    )
    figure.tight_layout()
    save(figure, path)
