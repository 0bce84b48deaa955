"""A sweep's picture: the main measures of every grid point, with their 95% intervals."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from attentional.viz.figures import level_label, pyplot, save
from attentional.viz.tables import plural

PANELS = (
    ("full_sessions", "full sessions\n(share)"),
    ("deliveries", "deliveries"),
    ("collisions_per_1000_steps", "MObj collisions\nper 1000 steps"),
    ("steps", "steps"),
)
"""The measures drawn, one panel each, top to bottom."""

MAX_POINTS = 60
"""The most grid points drawn (the first ones; all of them are in points.csv)."""


def point_label(entry: dict[str, Any], keys: list[str]) -> str:
    """A grid point's values, one per line: ``decay 0.1`` (the last word of each key)."""
    lines = [f"{key.rsplit('.', 1)[-1]} {entry[key]}" for key in keys]
    return "\n".join([*lines, f"level {level_label(entry['level'])}"])


def sweep(points: list[dict[str, Any]], keys: list[str], path: Path, simulations: int) -> None:
    """Each measure of :data:`PANELS` per grid point, as a dot with its interval.

    Args:
        points: The rows of ``points.csv``, one per grid point.
        keys: The grid keys other than the level, in ``[sweep]`` order.
        path: The PNG to write.
        simulations: Simulations per point (for the title).
    """
    plt = pyplot()
    shown = points[:MAX_POINTS]
    x = np.arange(len(shown))
    width = max(6.5, 0.55 * len(shown) + 1.5)
    figure, panels = plt.subplots(len(PANELS), 1, figsize=(width, 7.5), sharex=True)
    for axes, (name, label) in zip(panels, PANELS, strict=True):
        values = np.array([_number(e[name]) for e in shown])
        low = np.array(
            [_number(e[f"{name}_ci_low"], v) for e, v in zip(shown, values, strict=True)]
        )
        high = np.array(
            [_number(e[f"{name}_ci_high"], v) for e, v in zip(shown, values, strict=True)]
        )
        errors = np.vstack([np.maximum(values - low, 0.0), np.maximum(high - values, 0.0)])
        axes.errorbar(x, values, yerr=errors, fmt="o", color="tab:blue", capsize=3, markersize=4)
        axes.set_ylabel(label, fontsize=8)
        axes.grid(axis="y", alpha=0.3)
    panels[-1].set_xticks(x, [point_label(e, keys) for e in shown], fontsize=7)
    more = f", the first {MAX_POINTS} of {len(points)} points" if len(points) > MAX_POINTS else ""
    per_point = plural(simulations, "simulation")
    panels[0].set_title(f"Sweep: {per_point} per point, 95% intervals{more}")
    figure.align_ylabels(list(panels))
    figure.tight_layout()
    save(figure, path)


def _number(value: float | None, default: float = np.nan) -> float:
    return default if value is None else float(value)
