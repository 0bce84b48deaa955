"""The experiments' figures (SPEC 4.4), drawn with matplotlib from results and traces."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from attentional.io import atomic_path
from attentional.viz.palette import RGB
from attentional.world.layout import Layout
from attentional.world.objects import ObservedClass


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(figure: Any, path: Path) -> None:
    with atomic_path(path, suffix=".png") as tmp:
        figure.savefig(tmp, dpi=110, metadata={"Software": None})
    _pyplot().close(figure)


def _level_label(level: Any) -> str:
    if level == "exact":
        return "exact"
    count = int(level)
    return f"{count // 1000}K" if count < 1_000_000 else f"{count / 1e6:g}M"


def fig3(summary: dict[str, Any], path: Path) -> None:
    """The paper's Fig. 3: ratio of best to current A-B-C-A lengths against training."""
    plt = _pyplot()
    rows = summary["fig3"]
    labels = [_level_label(r["iterations"]) for r in rows]
    x = np.arange(len(rows))
    mean = np.array([np.nan if r["ratio"] is None else r["ratio"] for r in rows])
    low = np.array([np.nan if r["ci_low"] is None else r["ci_low"] for r in rows])
    high = np.array([np.nan if r["ci_high"] is None else r["ci_high"] for r in rows])
    shortest = np.array(
        [np.nan if r["mean_ratio_shortest"] is None else r["mean_ratio_shortest"] for r in rows]
    )
    figure, axes = plt.subplots(figsize=(6, 4))
    axes.fill_between(x, low, high, alpha=0.25, color="tab:blue", label="95% bootstrap interval")
    axes.plot(x, mean, "o-", color="tab:blue", label="best / current (the paper's ratio)")
    axes.plot(x, shortest, "s--", color="tab:gray", label="shortest path / current")
    for i, r in enumerate(rows):
        axes.annotate(
            f"n={r['simulations_with_recharge']}",
            (x[i] + 0.12, 0.02),
            xycoords=("data", "axes fraction"),
            ha="center",
            fontsize=8,
        )
    axes.set_xticks(x, labels)
    axes.set_xlabel("training iterations per value map")
    axes.set_ylabel("ratio of path lengths A-B-C-A")
    axes.set_ylim(0, 1.05)
    axes.set_title(f"Fig. 3: {summary['simulations']} simulations on {summary['layout']}")
    axes.legend(loc="lower right", bbox_to_anchor=(1.0, 0.07), fontsize=8)
    axes.grid(alpha=0.3)
    figure.tight_layout()
    _save(figure, path)


def collisions(summary: dict[str, Any], path: Path) -> None:
    """Collisions per 1000 steps (top) and the share of sessions with one (bottom).

    Two panels on one training axis, so that each level's bars stand one above
    the other and neither scale is read off the wrong side.
    """
    plt = _pyplot()
    keys = list(summary["collisions_per_1000_steps"])
    labels = [_level_label(k) for k in keys]
    rate = np.array([summary["collisions_per_1000_steps"][k] or 0.0 for k in keys])
    share = np.array([summary["collision_probability"][k] or 0.0 for k in keys])
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(6.5, 5.2), sharex=True)
    x = np.arange(len(keys))
    top.bar(x, rate, 0.6, color="tab:red", label="mean over sessions")
    top.set_ylabel("MObj collisions\nper 1000 steps")
    top.set_ylim(0, max(1.0, float(rate.max(initial=0.0)) * 1.4))  # room for the legend
    bottom.bar(x, share, 0.6, color="tab:orange", label="share of sessions")
    bottom.set_ylabel("share of sessions\nwith a collision")
    bottom.set_ylim(0, 1.4)
    bottom.set_yticks([0.0, 0.25, 0.5, 0.75, 1.0], ["0", "25%", "50%", "75%", "100%"])
    for axes, values, text in ((top, rate, "{:.2f}"), (bottom, share, "{:.0%}")):
        axes.grid(axis="y", alpha=0.3)
        axes.legend(loc="upper right", fontsize=8)
        for i, value in enumerate(values):
            axes.annotate(
                text.format(value),
                (x[i], value),
                ha="center",
                va="bottom",
                fontsize=7,
                xytext=(0, 2),
                textcoords="offset points",
            )
    bottom.set_xticks(x, labels)
    bottom.set_xlabel("training iterations per value map")
    top.set_title(f"Collisions with moving objects ({summary['simulations']} simulations)")
    figure.align_ylabels([top, bottom])
    figure.tight_layout()
    _save(figure, path)


def forward_models(summary: dict[str, Any], path: Path) -> None:
    """One-step prediction error and collisions against experience, a panel per world.

    Top row: the mean one-step error of the objects in range during the counted
    session (cells); bottom row: MObj collisions per 1000 steps; one line per
    learning mode, with its 95% interval shaded.
    """
    plt = _pyplot()
    table = summary["forward_models"]
    world_names = list(table)
    figure, axes = plt.subplots(
        2, len(world_names), figsize=(5.5 * len(world_names), 6.5), squeeze=False, sharex=True
    )
    colours = {"attention": "tab:blue", "random": "tab:orange", "everything": "tab:green"}
    for column, world in enumerate(world_names):
        for mode, entries in table[world].items():
            x = np.arange(len(entries))
            colour = colours.get(mode, "tab:grey")
            for row, key, interval in (
                (0, "one_step_error", "error_ci"),
                (1, "collisions_per_1000_steps", "collisions_ci"),
            ):
                axis = axes[row][column]
                values = np.array([np.nan if e[key] is None else e[key] for e in entries])
                low = np.array(
                    [np.nan if e[interval][0] is None else e[interval][0] for e in entries]
                )
                high = np.array(
                    [np.nan if e[interval][1] is None else e[interval][1] for e in entries]
                )
                axis.plot(x, values, "o-", color=colour, label=mode, lw=1.2, ms=3)
                axis.fill_between(x, low, high, color=colour, alpha=0.15, lw=0)
        labels = [str(e["experience"]) for e in next(iter(table[world].values()))]
        for row in range(2):
            axis = axes[row][column]
            axis.set_xticks(range(len(labels)), labels)
            axis.set_ylim(bottom=0)
            axis.grid(alpha=0.3)
        axes[0][column].set_title(f"{world} ({summary['simulations']} simulations)")
        axes[0][column].set_ylabel("one-step error of objects in range (cells)")
        axes[1][column].set_ylabel("MObj collisions per 1000 steps")
        axes[1][column].set_xlabel("experience before the counted session (steps)")
    axes[0][0].legend(title="forward-model learning", fontsize=8, loc="upper right")
    figure.tight_layout()
    _save(figure, path)


def _layout_image(layout: Layout) -> np.ndarray:
    palette = np.array([RGB[k] for k in range(len(ObservedClass))], dtype=np.uint8)
    return palette[layout.cells]


def trajectory(
    layout: Layout,
    trace: dict[str, np.ndarray],
    path: Path,
    title: str = "",
    moving_paths: list[tuple[tuple[int, int], ...]] | None = None,
) -> None:
    """One session's path over the layout, with where collisions, recharges and Obj+ happened.

    ``moving_paths`` (the cycles of the session's moving objects) are drawn too.
    """
    import matplotlib.patches as mpatches

    plt = _pyplot()
    figure, axes = plt.subplots(figsize=(9, 6.4))
    axes.imshow(_layout_image(layout), interpolation="nearest")
    for letter, cell in (
        ("A", layout.terminal_a),
        ("B", layout.terminal_b),
        ("C", layout.terminal_c),
    ):
        axes.text(
            cell[1], cell[0], letter, ha="center", va="center", color="white", fontweight="bold"
        )
    for cycle in moving_paths or []:
        cells = np.array([*cycle, cycle[0]])
        axes.plot(
            cells[:, 1], cells[:, 0], "-", color=_rgb_float(ObservedClass.MOBJ), lw=2.5, alpha=0.45
        )
    before = trace["position"]
    # An event of step i happened where the agent stood after it: the cell recorded at i + 1.
    after = np.vstack([before[1:], before[-1:]]) if len(before) else before
    axes.plot(before[:, 1], before[:, 0], "-", color="tab:blue", lw=0.8, alpha=0.7)
    events = (
        (trace["collisions_mobj"] > 0, "X", "red", "MObj collisions"),
        (trace["recharge"] > 0, "*", "gold", "recharges at C"),
        (trace["touched_plus"] > 0, "P", "green", "Obj+ collected"),
    )
    handles = [
        mpatches.Patch(color="tab:blue", label=f"the robot's path ({len(before)} steps)"),
        mpatches.Patch(color=_rgb_float(ObservedClass.MOBJ), alpha=0.45, label="MObj paths"),
    ]
    for flags, marker, colour, label in events:
        steps = np.flatnonzero(flags)
        (line,) = axes.plot(
            after[steps, 1],
            after[steps, 0],
            marker,
            color=colour,
            ms=9,
            mec="k",
            label=f"{label} ({len(steps)})",
            linestyle="none",
        )
        handles.append(line)
    for kind, label in (
        (ObservedClass.SOBJ, "# SObj"),
        (ObservedClass.PLUS, "+ Obj+"),
        (ObservedClass.MINUS, "- Obj-"),
        (ObservedClass.TERMINAL_A, "A pick-up"),
        (ObservedClass.TERMINAL_B, "B drop-off"),
        (ObservedClass.TERMINAL_C, "C charger"),
    ):
        handles.append(mpatches.Patch(color=_rgb_float(kind), label=label))
    axes.set_title(title or "trajectory")
    axes.legend(
        handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=4, fontsize=8
    )
    _cell_ticks(axes, layout.shape)
    figure.tight_layout()
    _save(figure, path)


def _cell_ticks(axes: Any, shape: tuple[int, int]) -> None:
    """Row and column numbers on a picture of the grid: scenarios are written in (row, col)."""
    rows, cols = shape
    every = 1 if max(rows, cols) <= 12 else 5 if max(rows, cols) <= 80 else 20
    axes.set_xticks(range(0, cols, every))
    axes.set_yticks(range(0, rows, every))
    axes.tick_params(labelsize=7, top=True, labeltop=True, bottom=False, labelbottom=False)
    axes.xaxis.set_label_position("top")
    axes.set_xlabel("column", fontsize=8)
    axes.set_ylabel("row", fontsize=8)


def _rgb_float(kind: int) -> tuple[float, float, float]:
    """A palette colour as matplotlib's floats."""
    red, green, blue = RGB[kind]
    return red / 255, green / 255, blue / 255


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

    plt = _pyplot()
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
    _save(figure, path)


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

    plt = _pyplot()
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
                axes.set_title(_level_label(level), fontsize=9)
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
    _save(figure, path)


def rule_comparison(
    rules: list[str],
    series: list[str],
    panels: list[tuple[str, np.ndarray]],
    not_run: np.ndarray,
    title: str,
    path: Path,
) -> None:
    """Bars per rule with their intervals, one panel per measure (the comparison, SPEC 5.1).

    Args:
        rules: The rules, left to right.
        series: The label of each bar of a rule (a study and level), in the legend.
        panels: ``(title, values)`` per panel (at most four); ``values`` has shape
            ``(3, len(series), len(rules))``: mean, low and high (NaN: no bar).
        not_run: ``(len(series), len(rules))`` bool: where a bar is marked "not run".
        title: The figure's title.
        path: The ``.png`` written.
    """
    plt = _pyplot()
    figure, axes = plt.subplots(2, 2, figsize=(11, 7))
    x = np.arange(len(rules))
    width = 0.8 / max(1, len(series))
    for axis, (label, values) in zip(axes.flat, panels, strict=False):
        for k, name in enumerate(series):
            value, low, high = values[0, k], values[1, k], values[2, k]
            where = x + (k - (len(series) - 1) / 2) * width
            axis.bar(
                where,
                value,
                width,
                yerr=np.vstack([value - low, high - value]),
                capsize=2,
                label=name,
            )
            for position in where[not_run[k]]:
                axis.annotate(
                    "not run",
                    (position, 0.0),
                    xytext=(0, 2),
                    textcoords="offset points",
                    rotation=90,
                    ha="center",
                    va="bottom",
                    fontsize=6,
                    color="0.4",
                )
        axis.set_xticks(x, rules, rotation=20, fontsize=8)
        axis.set_title(label, fontsize=10)
        axis.grid(axis="y", alpha=0.3)
    for axis in list(axes.flat)[len(panels) :]:
        axis.set_visible(False)
    handles, labels = axes.flat[0].get_legend_handles_labels()
    figure.legend(handles, labels, loc="lower center", ncol=len(series), fontsize=8)
    figure.suptitle(title)
    figure.tight_layout(rect=(0, 0.05, 1, 1))
    _save(figure, path)
