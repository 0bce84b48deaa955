"""The experiments' summary figures (SPEC 4.4): Fig. 3, collisions, forward models, rules.

The figures of one session (its trajectory, attention, value maps) are
:mod:`attentional.viz.session_plots`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from attentional.summaries.fig3 import Fig3Summary
from attentional.summaries.forward_models import ForwardModelsSummary
from attentional.viz.figures import level_label, pyplot, save
from attentional.viz.tables import plural


def fig3(summary: Fig3Summary, path: Path) -> None:
    """The paper's Fig. 3: ratio of best to current A-B-C-A lengths against training."""
    plt = pyplot()
    rows = summary.fig3
    labels = [level_label(r.iterations) for r in rows]
    x = np.arange(len(rows))
    mean = _values([r.ratio for r in rows])
    low = _values([r.ci_low for r in rows])
    high = _values([r.ci_high for r in rows])
    shortest = _values([r.mean_ratio_shortest for r in rows])
    figure, axes = plt.subplots(figsize=(6, 4))
    axes.fill_between(x, low, high, alpha=0.25, color="tab:blue", label="95% bootstrap interval")
    axes.plot(x, mean, "o-", color="tab:blue", label="best / current (the paper's ratio)")
    axes.plot(x, shortest, "s--", color="tab:gray", label="shortest path / current")
    for i, r in enumerate(rows):
        axes.annotate(
            f"n={r.simulations_with_recharge}",
            (x[i] + 0.12, 0.02),
            xycoords=("data", "axes fraction"),
            ha="center",
            fontsize=8,
        )
    axes.set_xticks(x, labels)
    axes.set_xlabel("training iterations per value map")
    axes.set_ylabel("ratio of path lengths A-B-C-A")
    axes.set_ylim(0, 1.05)
    axes.set_title(f"Fig. 3: {plural(summary.simulations, 'simulation')} on {summary.layout}")
    axes.legend(loc="lower right", bbox_to_anchor=(1.0, 0.07), fontsize=8)
    axes.grid(alpha=0.3)
    figure.tight_layout()
    save(figure, path)


def collisions(summary: Fig3Summary, path: Path) -> None:
    """Collisions per 1000 steps (top) and the share of sessions with one (bottom).

    Two panels on one training axis, so that each level's bars stand one above
    the other and neither scale is read off the wrong side.
    """
    plt = pyplot()
    keys = list(summary.collisions_per_1000_steps)
    labels = [level_label(k) for k in keys]
    rate = np.array([summary.collisions_per_1000_steps[k] or 0.0 for k in keys])
    share = np.array([summary.collision_probability[k] or 0.0 for k in keys])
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
    top.set_title(f"Collisions with moving objects ({plural(summary.simulations, 'simulation')})")
    figure.align_ylabels([top, bottom])
    figure.tight_layout()
    save(figure, path)


def forward_models(summary: ForwardModelsSummary, path: Path) -> None:
    """One-step prediction error and collisions against experience, a panel per world.

    Top row: the mean one-step error of the objects in range during the counted
    session (cells); bottom row: MObj collisions per 1000 steps; one line per
    learning mode, with its 95% interval shaded.
    """
    plt = pyplot()
    table = summary.forward_models
    world_names = list(table)
    figure, axes = plt.subplots(
        2, len(world_names), figsize=(5.5 * len(world_names), 6.5), squeeze=False, sharex=True
    )
    colours = {
        "attention": "tab:blue",
        "random": "tab:orange",
        "uniform": "tab:brown",
        "far": "tab:purple",
        "novelty": "tab:red",
        "everything": "tab:green",
    }
    for column, world in enumerate(world_names):
        for mode, entries in table[world].items():
            x = np.arange(len(entries))
            colour = colours.get(mode, "tab:grey")
            panels: tuple[tuple[list[float | None], list[tuple[float | None, ...]]], ...] = (
                ([e.one_step_error for e in entries], [e.error_ci for e in entries]),
                (
                    [e.collisions_per_1000_steps for e in entries],
                    [e.collisions_ci for e in entries],
                ),
            )
            for row, (measured, intervals) in enumerate(panels):
                axis = axes[row][column]
                values = _values(measured)
                low = _values([interval[0] for interval in intervals])
                high = _values([interval[1] for interval in intervals])
                axis.plot(x, values, "o-", color=colour, label=mode, lw=1.2, ms=3)
                axis.fill_between(x, low, high, color=colour, alpha=0.15, lw=0)
        labels = [str(e.experience) for e in next(iter(table[world].values()))]
        for row in range(2):
            axis = axes[row][column]
            axis.set_xticks(range(len(labels)), labels)
            axis.set_ylim(bottom=0)
            axis.grid(alpha=0.3)
        axes[0][column].set_title(f"{world} ({plural(summary.simulations, 'simulation')})")
        axes[0][column].set_ylabel("one-step error of objects in range (cells)")
        axes[1][column].set_ylabel("MObj collisions per 1000 steps")
        axes[1][column].set_xlabel("experience before the counted session (steps)")
    axes[0][0].legend(title="forward-model learning", fontsize=8, loc="upper right")
    figure.tight_layout()
    save(figure, path)


def _values(numbers: list[float | None]) -> np.ndarray:
    """The numbers as floats, NaN for a number not defined (drawn as a gap)."""
    return np.array([np.nan if n is None else n for n in numbers], dtype=np.float64)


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
    plt = pyplot()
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
    save(figure, path)
