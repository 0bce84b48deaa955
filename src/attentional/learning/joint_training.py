"""The joint policy's tables: learned at each budget, exact, saved like every value map (SPEC 5).

The joint table trains with the Q-learning kernel of every value map, with
the same alpha, epsilon, tie-breaking and iteration unit
(:class:`~attentional.learning.config.TrainingConfig`) and its own gamma
(:class:`~attentional.learning.joint.JointConfig`). Its budgets are
multiples of the separate maps' total iterations: on fig2 (11 value maps,
1M iterations each) 11M and 1,100M. One run per seed gives every budget
(the kernel's stream does not depend on where it stops for a snapshot).

Files: ``joint-{iterations}.npz`` and ``joint-exact.npz`` with their JSON
sidecars, written by :func:`~attentional.learning.files.save_value_map`
and read back by ``load_value_map(path, layout=layout, goal="joint")``
(refused for another layout). The sidecar's ``training`` holds the training
settings with the joint's gamma and, under ``"joint"``, its own settings.

What Q-learning makes of it on fig2 (5 seeds, ``benchmarks/joint_deliveries.py``):
deliveries per 3000 steps 0.4 at 11M updates, 11.8 at 1,100M (two seeds
near the exact table's 27, three stuck), 27.2 exact. The stuck ones stand
still: STAY changes nothing (no energy cost, so not even the bin), so where
the table's remaining error ranks STAY first the greedy robot stays forever
(seed 0 at 1,100M: STAY ranks first in 0.2% of the states, and 47% of the
greedy moves at 550 units and above are optimal in the exact table).
"""

from __future__ import annotations

import dataclasses
from functools import cache
from pathlib import Path

import numpy as np

from attentional.errors import InputError
from attentional.learning.config import TrainingConfig
from attentional.learning.files import EXACT, Method, ValueMap, load_value_map, save_value_map
from attentional.learning.joint import JOINT, JointConfig, joint_checkpoints, separate_budget
from attentional.learning.joint_mdp import joint_subproblem
from attentional.learning.joint_space import JOINT_MAX_BYTES
from attentional.learning.mdp import SubProblem
from attentional.learning.qlearning import ProgressCallback, q_learning
from attentional.learning.training import ExactValueMapCache, learner_rng, make_value_map
from attentional.learning.value_iteration import value_iteration
from attentional.world.config import WorldConfig
from attentional.world.layout import Layout

Level = int | str
"""An iteration count, or ``"exact"``."""


def joint_training(training: TrainingConfig, config: JointConfig) -> TrainingConfig:
    """The settings the joint table learns with: the value maps' own, with the joint's gamma."""
    return training.model_copy(update={"gamma": config.gamma})


@cache
def _problem(
    layout: Layout, world: WorldConfig, config: JointConfig, max_bytes: int | None
) -> SubProblem:
    return joint_subproblem(layout, world, config, max_bytes)


def joint_problem(
    layout: Layout,
    world: WorldConfig | None = None,
    config: JointConfig | None = None,
    max_bytes: int | None = JOINT_MAX_BYTES,
) -> SubProblem:
    """The joint MDP of a layout (built once per process and settings: it takes seconds).

    ``max_bytes``: the most its making may take (refused above it, before anything is
    allocated; None: no limit, the caller has checked the memory it has).
    """
    return _problem(
        layout,
        world if world is not None else WorldConfig(),
        config if config is not None else JointConfig(),
        max_bytes,
    )


def _wrap(
    q: np.ndarray,
    layout: Layout,
    training: TrainingConfig,
    config: JointConfig,
    iterations: int | None,
    seed: int | None,
    problem: SubProblem,
) -> ValueMap:
    method: Method = "q_learning" if iterations is not None else "value_iteration"
    settings = joint_training(training, config)
    value_map = make_value_map(problem, q, layout, settings, iterations, seed, method)
    recorded = {**value_map.training, "joint": config.model_dump(mode="json")}
    return dataclasses.replace(value_map, training=recorded)


def learned_joint_maps(
    layout: Layout,
    training: TrainingConfig,
    world: WorldConfig,
    seed: int,
    config: JointConfig | None = None,
    checkpoints: tuple[int, ...] | None = None,
    on_progress: ProgressCallback | None = None,
    max_bytes: int | None = JOINT_MAX_BYTES,
) -> list[ValueMap]:
    """Train the joint table with ``seed``; one :class:`ValueMap` per budget.

    Args:
        layout: The static layout.
        training: alpha, epsilon, ties, iteration unit and the separate maps' iterations.
        world: The world's settings (connectivity, battery, costs).
        seed: The training seed (the learner's stream of "joint" for that seed).
        config: The joint's settings (budget multiples, gamma, starts, cap).
        checkpoints: Iteration counts to keep instead of :func:`joint_checkpoints`.
        on_progress: Called with the iterations done.
        max_bytes: The most making its MDP may take (:func:`joint_problem`).

    Raises:
        InputError: If its MDP would take more than ``max_bytes`` to make.
    """
    config = config if config is not None else JointConfig()
    problem = joint_problem(layout, world, config, max_bytes)
    counts = checkpoints or joint_checkpoints(layout, training.iterations, config, world)
    snapshots = q_learning(
        problem,
        joint_training(training, config),
        learner_rng(seed, JOINT),
        checkpoints=counts,
        on_progress=on_progress,
    )
    return [
        _wrap(q, layout, training, config, count, seed, problem)
        for count, q in sorted(snapshots.items())
    ]


def exact_joint_map(
    layout: Layout,
    training: TrainingConfig,
    world: WorldConfig,
    config: JointConfig | None = None,
    max_bytes: int | None = JOINT_MAX_BYTES,
) -> ValueMap:
    """The joint table by value iteration on its own MDP (gamma of ``config``).

    The same for every seed: solved once per process and settings (a minute on fig2).
    ``max_bytes``: the most making its MDP may take (:func:`joint_problem`).

    Raises:
        InputError: If its MDP would take more than ``max_bytes`` to make.
    """
    config = config if config is not None else JointConfig()
    return _exact(layout, training, world, config, max_bytes)


@cache
def _exact(
    layout: Layout,
    training: TrainingConfig,
    world: WorldConfig,
    config: JointConfig,
    max_bytes: int | None,
) -> ValueMap:
    problem = joint_problem(layout, world, config, max_bytes)
    return _solve(layout, training, world, config, problem)


def _solve(
    layout: Layout,
    training: TrainingConfig,
    world: WorldConfig,
    config: JointConfig,
    problem: SubProblem,
) -> ValueMap:
    q = value_iteration(problem, config.gamma, training.vi_tolerance, training.vi_max_sweeps)
    return _wrap(q, layout, training, config, None, None, problem)


def exact_joint_table(
    layout: Layout,
    training: TrainingConfig,
    world: WorldConfig,
    cache: ExactValueMapCache | None = None,
    config: JointConfig | None = None,
) -> np.ndarray:
    """The exact joint table of a layout, kept in ``cache`` like the exact value maps.

    With a cache, the table is solved once per layout and settings and handed
    to every simulation with it; without one it is solved here and kept
    nowhere, for a layout seen once. Its MDP (about 80 MB on a 30 x 50 layout)
    is never kept.
    """
    config = config if config is not None else JointConfig()
    key = "/".join(
        (JOINT, layout.content_hash(), training.model_dump_json(), world.model_dump_json(),
         config.model_dump_json())
    )  # fmt: skip
    if cache is not None and key in cache.maps:
        return cache.maps[key][JOINT]
    q = _solve(layout, training, world, config, joint_subproblem(layout, world, config)).q
    if cache is not None:
        cache.maps[key] = {JOINT: q}
    return q


def learned_joint_table(
    layout: Layout,
    training: TrainingConfig,
    world: WorldConfig,
    seed: int,
    config: JointConfig | None = None,
) -> np.ndarray:
    """The joint table of ``seed`` at the separate maps' total budget, trained in memory.

    The separate maps' total is ``training.iterations`` times their number
    (:func:`~attentional.learning.joint.separate_budget`); the table is the
    one :func:`joint_value_maps` keeps at that budget (multiple 1).
    """
    config = config if config is not None else JointConfig()
    total = separate_budget(layout, training.iterations, world)
    return learned_joint_maps(layout, training, world, seed, config, checkpoints=(total,))[0].q


def joint_value_maps(
    layout: Layout,
    training: TrainingConfig,
    world: WorldConfig,
    seed: int,
    config: JointConfig | None = None,
    directory: str | Path | None = None,
    exact: bool = True,
) -> dict[Level, np.ndarray]:
    """The joint tables of one seed, ``{iterations: Q, ..., "exact": Q}``, for an agent's maps.

    With ``directory``, the tables are read from its ``joint-*.npz`` files
    (checked against the layout; missing ones are trained and written there);
    without it they are trained in memory. Give the agent one of them as the
    ``"joint"`` value map beside the separate maps.

    Args:
        layout: The static layout.
        training: The value maps' training settings.
        world: The world's settings.
        seed: The training seed.
        config: The joint's settings.
        directory: Where the tables of this seed are kept (one folder per seed).
        exact: Include the exact table.
    """
    config = config if config is not None else JointConfig()
    counts = joint_checkpoints(layout, training.iterations, config, world)
    tables: dict[Level, np.ndarray] = {}
    folder = Path(directory) if directory is not None else None
    wanted: list[Level] = [*counts, EXACT] if exact else list(counts)
    missing: list[Level] = []
    for level in wanted:
        path = folder / f"{JOINT}-{level}.npz" if folder is not None else None
        if path is not None and path.exists():
            value_map = load_value_map(path, layout=layout, goal=JOINT)
            check_joint_settings(value_map, path, seed, config)
            tables[level] = value_map.q
        else:
            missing.append(level)
    made: list[ValueMap] = []
    learned = tuple(level for level in missing if isinstance(level, int))
    if learned:
        made += learned_joint_maps(layout, training, world, seed, config, checkpoints=learned)
    if EXACT in missing:
        made.append(exact_joint_map(layout, training, world, config))
    for value_map in made:
        tables[value_map.level if value_map.iterations is None else value_map.iterations] = (
            value_map.q
        )
        if folder is not None:
            folder.mkdir(parents=True, exist_ok=True)
            save_value_map(value_map, folder)
    return {level: tables[level] for level in wanted}


MDP_FIELDS = ("gamma", "bin_width", "num_bins", "charge_reward_below", "depletion_reward",
              "plus_energy")  # fmt: skip
"""The joint settings that change the exact table; the learned one also depends on the rest."""


def check_joint_settings(
    value_map: ValueMap, path: Path, seed: int | None, config: JointConfig
) -> None:
    """Refuse a joint table made with another seed (None: any) or other joint settings.

    Raises:
        InputError: One line naming the file and what differs.
    """
    if value_map.iterations is not None and seed is not None and value_map.seed != seed:
        raise InputError(path, f"was trained with seed {value_map.seed}, not {seed}")
    made = value_map.training.get("joint")
    wanted = config.model_dump(mode="json")
    names = (
        MDP_FIELDS if value_map.iterations is None else tuple(set(wanted) - {"budget_multiples"})
    )
    if not isinstance(made, dict) or any(made.get(name) != wanted[name] for name in names):
        differ = sorted(n for n in names if not isinstance(made, dict) or made.get(n) != wanted[n])
        raise InputError(
            path, f"was made with other joint settings ({', '.join(differ)}); train it again"
        )
