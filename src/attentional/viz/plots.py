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
    if level == "optimal":
        return "exact"
    count = int(level)
    return f"{count // 1000}K" if count < 1_000_000 else f"{count / 1e6:g}M"


def fig3(summary: dict[str, Any], path: Path) -> None:
    """The paper's Fig. 3: ratio of best to current A-B-C-A lengths against training."""
    plt = _pyplot()
    rows = summary["fig3"]
    labels = [_level_label(r["iterations"]) for r in rows]
    x = np.arange(len(rows))
    mean = np.array([np.nan if r["mean_ratio"] is None else r["mean_ratio"] for r in rows])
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
            (x[i], 0.02),
            xycoords=("data", "axes fraction"),
            ha="center",
            fontsize=8,
        )
    axes.set_xticks(x, labels)
    axes.set_xlabel("training iterations per value map")
    axes.set_ylabel("ratio of path lengths A-B-C-A")
    axes.set_ylim(0, 1.05)
    axes.set_title(f"Fig. 3: {summary['simulations']} simulations on {summary['map']}")
    axes.legend(loc="lower right", bbox_to_anchor=(1.0, 0.07), fontsize=8)
    axes.grid(alpha=0.3)
    figure.tight_layout()
    _save(figure, path)


def collisions(summary: dict[str, Any], path: Path) -> None:
    """Collisions with moving objects per 1000 steps and the share of sessions with one."""
    plt = _pyplot()
    keys = list(summary["collisions_per_1000_steps"])
    labels = [_level_label(k) for k in keys]
    rate = [summary["collisions_per_1000_steps"][k] or 0.0 for k in keys]
    share = [summary["collision_probability"][k] or 0.0 for k in keys]
    figure, left = plt.subplots(figsize=(6, 4))
    x = np.arange(len(keys))
    left.bar(x - 0.2, rate, 0.4, color="tab:red", label="collisions per 1000 steps")
    left.set_ylabel("MObj collisions per 1000 steps")
    right = left.twinx()
    right.bar(x + 0.2, share, 0.4, color="tab:orange", label="share of sessions with one")
    right.set_ylim(0, 1.05)
    right.set_ylabel("collision probability")
    left.set_xticks(x, labels)
    left.set_xlabel("training iterations per value map")
    left.set_title("Collisions with moving objects")
    figure.legend(loc="upper right", fontsize=8)
    figure.tight_layout()
    _save(figure, path)


def forward_models(summary: dict[str, Any], path: Path) -> None:
    """Collisions per 1000 steps against forward-model pre-training."""
    plt = _pyplot()
    keys = list(summary["collisions_per_1000_steps"])
    figure, axes = plt.subplots(figsize=(6, 4))
    axes.plot(
        range(len(keys)),
        [summary["collisions_per_1000_steps"][k] for k in keys],
        "o-",
        color="tab:red",
    )
    axes.set_xticks(range(len(keys)), keys)
    axes.set_xlabel("forward-model pre-training steps")
    axes.set_ylabel("MObj collisions per 1000 steps")
    axes.set_title(f"Forward-model training ({summary['simulations']} simulations)")
    axes.grid(alpha=0.3)
    figure.tight_layout()
    _save(figure, path)


def _layout_image(layout: Layout) -> np.ndarray:
    palette = np.array([RGB[k] for k in range(len(ObservedClass))], dtype=np.uint8)
    return palette[layout.cells]


def trajectory(layout: Layout, trace: dict[str, np.ndarray], path: Path, title: str = "") -> None:
    """One session's path over the map, with where collisions and recharges happened."""
    plt = _pyplot()
    figure, axes = plt.subplots(figsize=(9, 6))
    axes.imshow(_layout_image(layout), interpolation="nearest")
    for letter, cell in (
        ("A", layout.terminal_a),
        ("B", layout.terminal_b),
        ("C", layout.terminal_c),
    ):
        axes.text(
            cell[1], cell[0], letter, ha="center", va="center", color="white", fontweight="bold"
        )
    position = trace["position"]
    axes.plot(
        position[:, 1], position[:, 0], "-", color="tab:blue", lw=0.8, alpha=0.6, label="path"
    )
    hit = np.flatnonzero(trace["collisions_mobj"] > 0)
    axes.plot(
        position[hit, 1],
        position[hit, 0],
        "X",
        color="red",
        ms=8,
        label=f"MObj collisions ({len(hit)})",
    )
    docks = np.flatnonzero(trace["recharge"] > 0)
    axes.plot(
        position[docks, 1],
        position[docks, 0],
        "*",
        color="gold",
        ms=14,
        mec="k",
        label=f"recharges ({len(docks)})",
    )
    plus = np.flatnonzero(trace["touched_plus"] > 0)
    axes.plot(
        position[plus, 1],
        position[plus, 0],
        "P",
        color="green",
        ms=8,
        mec="k",
        label=f"Obj+ collected ({len(plus)})",
    )
    axes.set_title(title or "trajectory")
    axes.legend(loc="upper center", bbox_to_anchor=(0.5, -0.04), ncol=4, fontsize=8)
    axes.set_xticks([])
    axes.set_yticks([])
    figure.tight_layout()
    _save(figure, path)


def attention(trace: dict[str, np.ndarray], path: Path) -> None:
    """The action index of each top-level goal over time, the motor winner shaded."""
    plt = _pyplot()
    ids = [str(g) for g in trace["goal_ids"]]
    names = [str(n) for n in trace["goal_names"]]
    parents = _top_level(trace)
    figure, axes = plt.subplots(figsize=(10, 4))
    steps = np.arange(len(trace["energy"]))
    colours = ["tab:blue", "tab:green", "tab:red", "tab:purple", "tab:brown"]
    for rank, column in enumerate(parents):
        colour = colours[rank % len(colours)]
        axes.plot(
            steps, trace["action_index"][:, column], lw=0.8, color=colour, label=names[column]
        )
        winning = trace["motor_goal"] == column
        axes.fill_between(
            steps,
            0,
            1,
            where=winning,
            color=colour,
            alpha=0.12,
            step="mid",
            transform=axes.get_xaxis_transform(),
        )
    axes.set_xlabel("step")
    axes.set_ylabel("action index (eq. 1)")
    axes.set_xlim(0, max(1, len(steps) - 1))
    axes.set_title("Action indices of the top-level goals (shaded: holds the motor)")
    axes.legend(loc="upper right", fontsize=8)
    figure.tight_layout()
    _save(figure, path)
    del ids


def _top_level(trace: dict[str, np.ndarray]) -> list[int]:
    winners = set(int(w) for w in np.unique(trace["motor_goal"]) if w >= 0)
    known = {str(g): i for i, g in enumerate(trace["goal_ids"])}
    tops = [known[g] for g in ("transport", "power_monitor", "collision_avoidance") if g in known]
    return tops or sorted(winners)


def value_maps(
    layout: Layout,
    maps: dict[Any, dict[str, np.ndarray]],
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
    levels = list(maps)
    figure, grid = plt.subplots(
        len(goals), len(levels), figsize=(2.6 * len(levels), 1.7 * len(goals)), squeeze=False
    )
    blocked = layout.cells == 1
    cmap = plt.get_cmap("viridis").with_extremes(bad="white")
    for row, goal in enumerate(goals):
        for col, level in enumerate(levels):
            axes = grid[row][col]
            table = maps[level][goal]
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
    figure.suptitle(
        "max_a Q(s, a) of the goto maps (power scale; white: walls, grey: no value yet)",
        fontsize=10,
    )
    figure.tight_layout()
    _save(figure, path)
