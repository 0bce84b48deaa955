"""The joint table beside the value maps of a folder (SPEC 5): written by ``train --joint``.

A folder of value maps (:mod:`.levels`) may hold the joint policy's tables
too, ``joint-{updates}.npz`` and ``joint-exact.npz`` with their sidecars.
The joint table that goes with the separate maps at ``N`` iterations is the
one trained for their total, ``N`` times their number (11 on fig2: ``goto_A-1000000``
goes with ``joint-11000000``); the exact ones go together. The joint's files
are not levels of the folder: a folder's levels are those of its separate maps.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from attentional.errors import InputError
from attentional.learning.config import TrainingConfig
from attentional.learning.files import EXACT, ValueMap, load_value_map, save_value_map
from attentional.learning.joint import JOINT, JointConfig, separate_budget
from attentional.learning.joint_space import JOINT_MAX_BYTES
from attentional.learning.joint_training import (
    check_joint_settings,
    exact_joint_map,
    learned_joint_maps,
)
from attentional.learning.qlearning import ProgressCallback
from attentional.world.config import WorldConfig
from attentional.world.layout import Layout

Level = int | str
"""An iteration count of the separate maps, or ``"exact"``."""


def joint_level(layout: Layout, level: Level, world: WorldConfig | None = None) -> Level:
    """The joint table's level that goes with the separate maps' ``level``.

    ``"exact"`` for ``"exact"``; else the separate maps' total updates at that level (the
    maps of ``world``'s needs counted).
    """
    return EXACT if level == EXACT else separate_budget(layout, int(level), world)


def save_joint_tables(
    out: str | Path,
    layout: Layout,
    training: TrainingConfig,
    world: WorldConfig,
    seed: int,
    exact: bool = False,
    config: JointConfig | None = None,
    on_progress: ProgressCallback | None = None,
    max_bytes: int | None = JOINT_MAX_BYTES,
) -> list[ValueMap]:
    """Train (or solve exactly) the joint table and write it into ``out``.

    Learned: one table per checkpoint of ``training`` (each at the separate maps'
    total for it, :func:`joint_level`), all from one run of the kernel.

    Args:
        out: The folder of value maps (made ready by :func:`~.levels.prepare_folder`).
        layout: The layout.
        training: The separate maps' settings: their iterations and snapshots.
        world: The world's settings.
        seed: The training seed.
        exact: Solve its exact table by value iteration instead.
        config: The joint's settings.
        on_progress: Called with the updates done (learned only).
        max_bytes: The most making its MDP may take (None: no limit, the caller has
            checked the memory it has).

    Returns:
        The tables written, in increasing order of updates.

    Raises:
        InputError: If its MDP would take more than ``max_bytes`` to make.
        RuntimeError: If value iteration does not converge (``vi_max_sweeps``).
        OSError: If a file cannot be written.
    """
    config = config if config is not None else JointConfig()
    if exact:
        made = [exact_joint_map(layout, training, world, config, max_bytes)]
    else:
        counts = tuple(int(joint_level(layout, c, world)) for c in training.checkpoints())
        made = learned_joint_maps(
            layout, training, world, seed, config, counts, on_progress, max_bytes
        )
    for value_map in made:
        save_value_map(value_map, out)
    return made


def load_joint_table(
    directory: str | Path,
    layout: Layout,
    level: Level,
    config: JointConfig | None = None,
    world: WorldConfig | None = None,
) -> np.ndarray:
    """The joint table that goes with the folder's separate maps at ``level`` (in ``world``).

    Raises:
        InputError: If it is missing (the line says how to make it) or wrong.
    """
    config = config if config is not None else JointConfig()
    wanted = joint_level(layout, level, world)
    path = Path(directory) / f"{JOINT}-{wanted}.npz"
    if not path.exists():
        how = "--exact" if wanted == EXACT else f"--iterations {level}"
        raise InputError(
            path,
            f"no joint table for level {level}: make it with `attentional train --joint"
            f" {how} --out {directory}` (same --layout and --config)",
        )
    value_map = load_value_map(path, layout=layout, goal=JOINT)
    check_joint_settings(value_map, path, None, config)
    return value_map.q
