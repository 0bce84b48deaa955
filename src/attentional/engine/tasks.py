"""What a sweep's workers do: make a set of value maps, run one simulation with them.

Value maps depend on the layout, the training and world settings and, for the
learned ones, the seed; not on the agent's settings, the moving objects or the
level a session picks. A sweep makes each :class:`ValueMapSet` it needs once
and hands it to every simulation that uses it: through the results folder
(``OUT/value_maps/KEY.npz``) on the local backend, through the object store on
Ray. A set holds every level of its training (``{level}/{goal}`` arrays) and,
when a simulation using it runs the ``joint`` rule, the joint table of each
level (``{level}/joint``: at a learned level, the table trained with the set's
seed for the separate maps' total, the level times their number; at ``exact``,
the exact joint table), so that it too is made once per seed or layout.
"""

from __future__ import annotations

import functools
import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from attentional.engine.grid import SimulationTask
from attentional.engine.provenance import checksum
from attentional.io import atomic_path
from attentional.learning.config import TrainingConfig
from attentional.learning.files import EXACT
from attentional.learning.joint import JOINT, JointConfig, separate_budget
from attentional.learning.joint_training import exact_joint_table, learned_joint_maps
from attentional.learning.training import ValueMaps, exact_value_maps
from attentional.sessions.config import ExperimentConfig
from attentional.sessions.simulation import _layout, run_level, trained_value_maps
from attentional.world.config import WorldConfig

FlatValueMaps = dict[str, np.ndarray]
"""Every level of a set: ``{"LEVEL/GOAL": Q}``."""

VALUE_MAPS = "value_maps"
"""The folder of a sweep's value-map sets inside its results folder."""


@dataclass(frozen=True)
class ValueMapSet:
    """One training's value maps (or a layout's exact ones), shared by the simulations using it.

    Attributes:
        layout: The layout's name or file.
        training: The training settings.
        world: The world settings.
        seed: The training seed (None: the exact maps, which have none).
        levels: The learned levels kept (the others are not needed by the sweep).
        joint: Whether the set holds the ``joint`` rule's table of each level too.
    """

    layout: str
    training: TrainingConfig
    world: WorldConfig
    seed: int | None
    levels: tuple[int, ...] = ()
    joint: bool = False

    @functools.cached_property
    def key(self) -> str:
        """A name for the set that changes with anything its maps depend on."""
        from attentional import __version__

        identity = {
            "layout": _layout(self.layout).content_hash(),
            "training": self.training.model_dump(mode="json"),
            "world": self.world.model_dump(mode="json"),
            "seed": self.seed,
            "levels": list(self.levels),
            "version": __version__,
        }
        if self.joint:
            identity["joint"] = JointConfig().model_dump(mode="json")
        digest = hashlib.sha256(json.dumps(identity, sort_keys=True).encode("utf-8"))
        kind = EXACT if self.seed is None else f"seed{self.seed}"
        return f"{kind}-{digest.hexdigest()[:16]}"

    def make(self) -> FlatValueMaps:
        """Train (or solve exactly) every map of the set."""
        layout = _layout(self.layout)
        if self.seed is None:
            exact = exact_value_maps(layout, self.training, self.world)
            made = {f"{EXACT}/{goal}": q for goal, q in exact.items()}
            if self.joint:
                made[f"{EXACT}/{JOINT}"] = exact_joint_table(layout, self.training, self.world)
            return made
        learned = trained_value_maps(layout, self.training, self.world, self.seed)
        made = {
            f"{level}/{goal}": q
            for level, by_goal in learned.items()
            if level in self.levels
            for goal, q in by_goal.items()
        }
        if self.joint and self.levels:
            budgets = {separate_budget(layout, level, self.world): level for level in self.levels}
            tables = learned_joint_maps(
                layout, self.training, self.world, self.seed, checkpoints=tuple(sorted(budgets))
            )
            for table in tables:
                assert table.iterations is not None
                made[f"{budgets[table.iterations]}/{JOINT}"] = table.q
        return made


def value_map_set(
    config: ExperimentConfig,
    level: int | str,
    seed: int,
    levels: tuple[int, ...],
    joint: bool = False,
) -> ValueMapSet:
    """The set that a simulation with ``seed`` at ``level`` takes its value maps from.

    ``levels``: the learned levels that the sweep's points of this training use;
    ``joint``: whether one of them runs the ``joint`` rule (the set holds its tables).
    ``config``'s layout is the simulation's (:func:`~..simulation.at_seed`).
    """
    layout, training, world = config.experiment.layout, config.training, config.world
    if level == EXACT:
        return ValueMapSet(layout, training, world, None, (), joint)
    return ValueMapSet(layout, training, world, seed, levels, joint)


def at_level(value_maps: FlatValueMaps, level: int | str) -> ValueMaps:
    """The maps of one level: ``{goal: Q}``."""
    prefix = f"{level}/"
    return {name[len(prefix) :]: q for name, q in value_maps.items() if name.startswith(prefix)}


def set_path(out: Path, key: str) -> Path:
    """Where the local backend keeps a set."""
    return out / VALUE_MAPS / f"{key}.npz"


def save_set(value_maps: FlatValueMaps, path: Path) -> None:
    """Write a set atomically (plain arrays: read back with ``allow_pickle=False``)."""
    with atomic_path(path, suffix=".npz") as tmp, tmp.open("wb") as handle:
        np.savez(handle, **value_maps)  # type: ignore[arg-type]


@functools.lru_cache(maxsize=4)
def load_set(path: Path) -> tuple[FlatValueMaps, str]:
    """A set written by :func:`save_set` and its checksum (the last few kept, read-only)."""
    with np.load(path, allow_pickle=False) as loaded:
        arrays = {name: loaded[name] for name in loaded.files}
    for array in arrays.values():
        array.setflags(write=False)
    return arrays, checksum(arrays)


def make_set_file(spec: ValueMapSet, path: Path) -> None:
    """A worker's job: make a set and write it to ``path``."""
    save_set(spec.make(), path)


def simulate(
    config: ExperimentConfig,
    level: int | str,
    task: SimulationTask,
    set_key: str,
    value_maps: FlatValueMaps,
    sha256: str | None = None,
) -> dict[str, Any]:
    """A worker's job: one session at one grid point with one seed; its record.

    The record names the set of value maps it used and their checksum.
    """
    row, _ = run_level(config, task.seed, at_level(value_maps, level))
    return {
        "point": task.point,
        "simulation": task.simulation,
        "seed": task.seed,
        "value_maps": {"set": set_key, "sha256": sha256 or checksum(value_maps)},
        "session": row,
    }


def simulate_from_file(
    config: ExperimentConfig, level: int | str, task: SimulationTask, set_key: str, path: Path
) -> dict[str, Any]:
    """:func:`simulate` with the set read from the results folder (the local backend)."""
    value_maps, sha256 = load_set(path)
    return simulate(config, level, task, set_key, value_maps, sha256)
