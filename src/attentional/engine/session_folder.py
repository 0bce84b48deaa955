"""The results folder of one session (``attentional simulate --out``), as an experiment's.

The folder holds what an experiment's holds for its traced simulation: the
session's ``summary.json`` and ``trace.npz``, its path over the layout
(``trajectory.png``) and each goal's indices over time (``attention.png``), drawn
by the experiments' own plots, the resolved ``config.toml`` (the ``[world]`` and
``[agent]`` sections the session ran with: ``simulate --config`` reads it back),
and the replay page (``replay.html``). It is held and checked by
:class:`~attentional.engine.folder.ResultsFolder`; every file is written
atomically, ``config.toml`` and then ``summary.json`` last, so a folder with a
summary is finished and its files are one session's.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w

from attentional.agent.config import AgentConfig
from attentional.engine.folder import ResultsFolder, final_writes
from attentional.errors import InputError
from attentional.sessions.trace import save_trace
from attentional.world.config import WorldConfig
from attentional.world.grid import Cell
from attentional.world.layout import Layout

PLOTS = ("trajectory.png", "attention.png")
"""The session's pictures (``--no-plots`` leaves them out)."""

REPLAY = "replay.html"
"""The replay page (``--no-html`` leaves it out)."""

SESSION_OUTPUTS = ("config.toml", "summary.json", "trace.npz", *PLOTS, REPLAY)
"""Everything a session may write into its results folder."""

_CONFIG_HEADER = (
    "# The [world] and [agent] settings of one `attentional simulate` session\n"
    "# (`simulate --config` reads this file; layout, seed, level and moving\n"
    "# objects are the command's flags, recorded in summary.json).\n\n"
)


def session_config_toml(world: WorldConfig, agent: AgentConfig) -> str:
    """The resolved ``[world]`` and ``[agent]`` sections of a session, as TOML."""
    document = {
        "world": world.model_dump(mode="json", exclude_none=True),
        "agent": agent.model_dump(mode="json", exclude_none=True),
    }
    return _CONFIG_HEADER + tomli_w.dumps(document)


def outputs(html: bool = True, plots: bool = True) -> tuple[str, ...]:
    """The files a session writes, in :data:`SESSION_OUTPUTS` order."""
    return tuple(
        name
        for name in SESSION_OUTPUTS
        if (html or name != REPLAY) and (plots or name not in PLOTS)
    )


def write_session_folder(
    folder: ResultsFolder,
    trace: dict[str, np.ndarray],
    summary: dict[str, Any],
    config_toml: str,
    layout: Layout,
    moving_paths: Sequence[Sequence[Cell]] = (),
    title: str = "",
    html: bool = True,
    plots: bool = True,
) -> tuple[str, ...]:
    """Write a session's files into its held folder; ``summary.json`` last.

    A file of an earlier session that this one does not write (``replay.html``
    after ``--no-html``) is removed, so that the folder holds one session.

    Args:
        folder: The held folder (made with ``outputs=SESSION_OUTPUTS``).
        trace: The session's trace arrays (detailed: every goal's indices).
        summary: What ``summary.json`` holds.
        config_toml: What ``config.toml`` holds (:func:`session_config_toml`).
        layout: The session's layout.
        moving_paths: The cycles of the session's moving objects (drawn on the path).
        title: The trajectory picture's title.
        html: Write ``replay.html``.
        plots: Write ``trajectory.png`` and ``attention.png``.

    Returns:
        The names written, in :data:`SESSION_OUTPUTS` order.

    Raises:
        InputError: If a file cannot be written (one line naming it).
    """
    out = folder.path
    written = outputs(html=html, plots=plots)
    with final_writes(folder, SESSION_OUTPUTS, config_toml, summary):
        for name in SESSION_OUTPUTS:
            if name not in written:
                _remove(out / name)
        save_trace(trace, out / "trace.npz")
        if plots:
            from attentional.viz.session_plots import attention
            from attentional.viz.trajectory import trajectory

            trajectory(layout, {"": trace}, out / "trajectory.png", title, moving_paths)
            attention(trace, out / "attention.png")
        if html:
            from attentional.viz.replay import write_replay_html

            write_replay_html(trace, out / REPLAY)
    return written


def _remove(path: Path) -> None:
    try:
        path.unlink(missing_ok=True)
    except OSError as error:
        raise InputError(path, f"cannot remove it: {error.strerror or error}") from None
