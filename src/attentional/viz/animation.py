"""A session trace as an animation (GIF through Pillow, MP4 through ffmpeg) for papers and slides.

Each frame shows the layout (its terminals and the needs' stations lettered)
with the moving objects, their predicted next cells and the robot, beside every
goal's priority (eq. 1) as a bar; the goals holding the motor are orange, those
holding the gripper outlined in blue. The title gives the step, the energy and,
in a world with needs beside energy, each one's level.
The frames are drawn from the trace's arrays (version 2, SPEC 3.6), one every
``stride`` steps.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from attentional.errors import InputError
from attentional.io import atomic_path
from attentional.viz.figures import cell_ticks
from attentional.viz.grid_figure import letter_cells
from attentional.viz.palette import AGENT_RGB, ITEM_RGB, KIND_RGB, RGB
from attentional.viz.replay import GOAL_VALUE_KEYS, check_trace
from attentional.world.objects import ObservedClass

MAX_FRAMES = 300
"""Frames of an animation when no stride is given: the stride is chosen to stay below."""

_DPI = 90
_MOTOR_COLOUR = "#f5a623"
_GRIPPER_COLOUR = "#2f7de1"
_IDLE_COLOUR = "#9a9a9a"


def can_write_mp4() -> bool:
    """Whether matplotlib finds ffmpeg, which writes MP4."""
    from matplotlib import animation

    return bool(animation.writers.is_available("ffmpeg"))


def default_stride(steps: int, max_frames: int = MAX_FRAMES) -> int:
    """The smallest stride that shows ``steps`` steps in at most ``max_frames`` frames."""
    return max(1, math.ceil(steps / max_frames))


def frame_steps(steps: int, stride: int, start: int = 0, stop: int | None = None) -> np.ndarray:
    """The steps shown: ``start, start + stride, ...`` before ``stop`` (default: the end).

    Raises:
        InputError: If the range is empty or the stride is not positive.
    """
    stop = steps if stop is None else min(stop, steps)
    if stride < 1:
        raise InputError("--stride", f"must be at least 1, not {stride}")
    if not 0 <= start < stop:
        raise InputError("--start", f"no steps in {start}..{stop} (the trace has {steps})")
    return np.arange(start, stop, stride)


def _disc(size: int, radius: float) -> np.ndarray:
    centre = (size - 1) / 2
    rows, cols = np.mgrid[0:size, 0:size]
    return np.asarray((rows - centre) ** 2 + (cols - centre) ** 2 <= radius**2)


class FrameRenderer:
    """Draws the grid of one step of a trace as an RGB array (``cell_px`` pixels a cell)."""

    def __init__(self, trace: dict[str, np.ndarray], cell_px: int) -> None:
        self.trace = trace
        self.cell_px = cell_px
        cells = trace["layout_cells"]
        palette = np.array(KIND_RGB, dtype=np.uint8)
        base = np.repeat(np.repeat(palette[cells], cell_px, axis=0), cell_px, axis=1)
        if cell_px >= 6:  # thin grid lines help count cells
            base[::cell_px] = (base[::cell_px] * 0.9).astype(np.uint8)
            base[:, ::cell_px] = (base[:, ::cell_px] * 0.9).astype(np.uint8)
        self.base = base
        self.robot = _disc(cell_px, cell_px * 0.44)
        self.item = _disc(cell_px, cell_px * 0.17)
        self.mobj = _disc(cell_px, cell_px * 0.4)
        ring = np.zeros((cell_px, cell_px), dtype=bool)
        width = max(1, cell_px // 8)
        ring[:width] = ring[-width:] = True
        ring[:, :width] = ring[:, -width:] = True
        self.outline = ring

    def _cell(self, image: np.ndarray, row: int, col: int) -> np.ndarray:
        px = self.cell_px
        return image[row * px : (row + 1) * px, col * px : (col + 1) * px]

    def render(self, step: int) -> np.ndarray:
        """The grid at the start of ``step``."""
        trace = self.trace
        image = self.base.copy()
        mobj = RGB[ObservedClass.MOBJ]
        if "mobj_cells" in trace:  # a light trace has no moving objects
            for row, col in trace["mobj_predicted"][step]:
                if row >= 0:
                    self._cell(image, int(row), int(col))[self.outline] = mobj
            for row, col in trace["mobj_cells"][step]:
                self._cell(image, int(row), int(col))[self.mobj] = mobj
        row, col = (int(v) for v in trace["position"][step])
        view = self._cell(image, row, col)
        view[self.robot] = AGENT_RGB
        if trace["carrying"][step]:
            view[self.item] = ITEM_RGB
        return image


def _events_of(trace: dict[str, np.ndarray], step: int) -> str:
    names = (
        ("switched", "switch to Power Monitor"),
        ("picked", "pick"),
        ("delivered", "delivery"),
        ("collisions_mobj", "MObj collision"),
        ("collisions_sobj", "bump"),
        ("recharge", "docking"),
        ("touched_plus", "Obj+"),
        ("touched_minus", "Obj-"),
    )
    return ", ".join(label for key, label in names if trace[key][step] > 0)


def _needs_of(trace: dict[str, np.ndarray]) -> list[tuple[str, np.ndarray]]:
    """Each need beside energy with its levels by step (none in a one-need world's trace)."""
    if "need_levels" not in trace:
        return []
    names = [str(name) for name in trace["need_names"]]
    return [(name, trace["need_levels"][:, i]) for i, name in enumerate(names)]


def _path(trace: dict[str, np.ndarray], leaf: int, top: int) -> set[int]:
    parents = trace["goal_parents"]
    path = {top} if top >= 0 else set()
    while leaf >= 0:
        path.add(leaf)
        leaf = int(parents[leaf])
    return path


def write_animation(
    trace: dict[str, np.ndarray],
    path: str | Path,
    *,
    fps: int = 10,
    stride: int | None = None,
    start: int = 0,
    stop: int | None = None,
    cell_px: int | None = None,
    on_frame: Callable[[int, int], None] | None = None,
) -> int:
    """Write the animation of ``trace`` to ``path``: a GIF, or an MP4 when it ends in ``.mp4``.

    Args:
        trace: A version-2 session trace.
        path: The file to write (atomically); its suffix picks the writer.
        fps: Frames per second of the file.
        stride: Steps from one frame to the next (default: :func:`default_stride`).
        start: The first step shown.
        stop: The step before which the frames end (default: the last).
        cell_px: Pixels per cell side (default: about 480 pixels across the layout).
        on_frame: Called with ``(frames written, frames in all)`` after each frame (a display).

    Returns:
        The number of frames written.

    Raises:
        InputError: If the trace is inconsistent, the range empty, or MP4 asked for
            without ffmpeg.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib import animation

    check_trace(trace)
    path = Path(path)
    is_mp4 = path.suffix.lower() == ".mp4"
    if is_mp4 and not can_write_mp4():
        raise InputError(path, "writing MP4 needs ffmpeg, which is not installed (try --gif)")
    steps = len(trace["energy"])
    end = steps if stop is None else min(stop, steps)
    shown = frame_steps(steps, stride or default_stride(max(1, end - start)), start, stop)
    rows, cols = trace["layout_cells"].shape
    cell_in = min(3.6 / rows, 6.4 / cols)
    # One image pixel per screen pixel unless asked otherwise.
    renderer = FrameRenderer(trace, cell_px or max(2, round(cell_in * _DPI)))

    goals = len(trace["goal_ids"])
    has_values = all(key in trace for key in GOAL_VALUE_KEYS)
    priority = trace["priority"] if has_values else np.zeros((steps, goals))
    top = max(0.15, float(priority.max(initial=0.0)) * 1.05)
    depth = np.zeros(goals, dtype=int)
    for goal, parent in enumerate(trace["goal_parents"]):
        depth[goal] = 0 if parent < 0 else depth[parent] + 1
    labels = [str(name) for name in trace["goal_names"]]

    # Placed by hand in inches: the grid at its aspect, then the goals' names and bars.
    world_w, world_h = cols * cell_in, rows * cell_in
    left, top_margin, bottom, gap, names_w, bars_w, right = 0.5, 0.8, 0.5, 0.3, 1.45, 2.4, 0.2
    body_h = max(world_h, 0.2 * goals + 0.3)
    fig_w = left + world_w + gap + names_w + bars_w + right
    fig_h = top_margin + body_h + bottom
    figure = plt.figure(figsize=(fig_w, fig_h), dpi=_DPI)
    world_axes = figure.add_axes(
        (left / fig_w, (bottom + body_h - world_h) / fig_h, world_w / fig_w, world_h / fig_h)
    )
    goals_axes = figure.add_axes(
        (
            (left + world_w + gap + names_w) / fig_w,
            bottom / fig_h,
            bars_w / fig_w,
            body_h / fig_h,
        )
    )
    image = world_axes.imshow(
        renderer.render(int(shown[0])),
        interpolation="nearest",
        extent=(-0.5, cols - 0.5, rows - 0.5, -0.5),
    )
    # Points: within the cell.
    letter_cells(world_axes, trace["layout_cells"], min(10.0, max(4.0, 0.7 * cell_in * 72)))
    cell_ticks(world_axes, (rows, cols))

    bars = goals_axes.barh(range(goals), np.zeros(goals), color=_IDLE_COLOUR, height=0.7)
    goals_axes.set_yticks([])
    goals_axes.set_ylim(goals - 0.5, -0.5)
    for goal, label in enumerate(labels):
        goals_axes.text(
            -(names_w - 0.05 - 0.14 * depth[goal]) / bars_w,
            goal,
            label,
            transform=goals_axes.get_yaxis_transform(),
            ha="left",
            va="center",
            fontsize=7,
            fontweight="bold" if depth[goal] == 0 else "normal",
        )
    goals_axes.set_xlim(0, top)
    goals_axes.set_xlabel(
        "priority, eq. (1)" if has_values else "(saved without the goals' indices)", fontsize=8
    )
    goals_axes.tick_params(axis="x", labelsize=7)
    goals_axes.grid(axis="x", alpha=0.3)
    from matplotlib.patches import Patch

    goals_axes.legend(
        handles=[
            Patch(color=_MOTOR_COLOUR, label="holds the motor"),
            Patch(facecolor="white", edgecolor=_GRIPPER_COLOUR, lw=2, label="holds the gripper"),
        ],
        loc="lower right",
        fontsize=7,
    )
    title = figure.text(0.1 / fig_w, 1 - 0.12 / fig_h, "", fontsize=9, va="top")
    needs = _needs_of(trace)

    def update(step: int) -> None:
        image.set_data(renderer.render(step))
        motor = _path(trace, int(trace["motor_leaf"][step]), int(trace["motor_goal"][step]))
        gripper = _path(trace, int(trace["gripper_leaf"][step]), int(trace["gripper_goal"][step]))
        for goal, bar in enumerate(bars):
            bar.set_width(float(priority[step, goal]) if has_values else 0.0)
            bar.set_facecolor(_MOTOR_COLOUR if goal in motor else _IDLE_COLOUR)
            bar.set_edgecolor(_GRIPPER_COLOUR if goal in gripper else "none")
            bar.set_linewidth(2.0 if goal in gripper else 0.0)
        events = _events_of(trace, step)
        title.set_text(
            f"step {step} of {steps - 1}   energy {int(trace['energy'][step])}"
            + "".join(f"   {name} {int(levels[step])}" for name, levels in needs)
            + f"   {'carrying the item' if trace['carrying'][step] else ''}"
            f"{'   ' + events if events else ''}"
        )

    writer: Any
    if is_mp4:
        writer = animation.FFMpegWriter(fps=fps, metadata={"title": str(path.name)})
    else:
        writer = animation.PillowWriter(fps=fps)
    try:
        with atomic_path(path, suffix=path.suffix or ".gif") as tmp:
            _write_frames(writer, figure, tmp, shown, update, on_frame)
    finally:
        plt.close(figure)
    return len(shown)


def _write_frames(
    writer: Any,
    figure: Any,
    tmp: Path,
    shown: np.ndarray,
    update: Any,
    on_frame: Callable[[int, int], None] | None = None,
) -> None:
    """Draw each step of ``shown`` into ``writer``'s file ``tmp``; finish it only when all are in.

    Not matplotlib's ``writer.saving``: on an exception (Ctrl-C, SIGTERM) that
    finishes the file anyway, which with no frame yet raises its own
    ``IndexError`` over the interruption, and with some encodes them all
    before the interruption is seen. Here an unfinished writer is dropped, its
    ffmpeg ended; :func:`~attentional.io.atomic_path` then removes the file.
    """
    from matplotlib import rc_context

    writer.setup(figure, str(tmp), dpi=_DPI)
    is_complete = False
    try:
        with rc_context({"savefig.bbox": None}):  # as writer.saving draws: fixed frame sizes
            for done, step in enumerate(shown, start=1):
                update(int(step))
                writer.grab_frame()
                if on_frame is not None:
                    on_frame(done, len(shown))
        is_complete = True
    finally:
        if is_complete:
            writer.finish()
        else:
            process = getattr(writer, "_proc", None)  # the ffmpeg of matplotlib's MovieWriter
            if process is not None:
                process.kill()
                process.communicate()
