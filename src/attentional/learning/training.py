"""From a layout to value maps: training, exact references and their quality (SPEC 2).

Seeds become generators here, at the boundary. Each goal's learner gets its
own stream, keyed by the goal's name (so a goal's maps do not depend on
which other goals are trained with it), and each quality measurement gets
another, keyed by goal and level.
"""

from __future__ import annotations

import zlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from attentional import __version__
from attentional.learning.config import TrainingConfig
from attentional.learning.files import EXACT, Method, ValueMap, save_value_map
from attentional.learning.levels import QualityFile
from attentional.learning.mdp import SubProblem
from attentional.learning.mobj_quality import MobjQuality, mobj_quality
from attentional.learning.qlearning import ProgressCallback, q_learning
from attentional.learning.quality import MapQuality, map_quality, optimal_lengths
from attentional.learning.states import MOBJ_ENCODING, WINDOW_ENCODINGS
from attentional.learning.subproblems import build_subproblem, goal_names, is_cell_goal, need_of
from attentional.learning.value_iteration import exact_q
from attentional.world.config import NeedConfig, WorldConfig
from attentional.world.displacements import displacement_chain
from attentional.world.layout import Layout


def _key(text: str) -> int:
    return zlib.crc32(text.encode("utf-8"))


def learner_rng(seed: int, goal: str) -> np.random.Generator:
    """The generator that trains ``goal``'s map for a seed."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(_key(goal),)))


def quality_rng(seed: int, goal: str, level: str) -> np.random.Generator:
    """The generator that breaks greedy ties when judging ``goal``'s map at ``level``."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(_key(goal), _key(level))))


def make_value_map(
    problem: SubProblem,
    q: np.ndarray,
    layout: Layout,
    config: TrainingConfig,
    iterations: int | None,
    seed: int | None,
    method: Method,
    need: NeedConfig | None = None,
) -> ValueMap:
    """Wrap a Q table with its provenance (``need``: the need of a need's map, if it is one)."""
    return ValueMap(
        goal=problem.goal,
        q=q,
        encoding=problem.encoding,
        layout_name=layout.name,
        layout_hash=layout.content_hash(),
        iterations=iterations,
        seed=seed,
        method=method,
        alpha=config.alpha,
        gamma=config.gamma,
        epsilon=config.epsilon,
        version=__version__,
        layout_source=layout.source,
        training=config.model_dump(mode="json"),
        attention_range=config.attention_range if problem.encoding in WINDOW_ENCODINGS else None,
        avoid_mobj_horizon=config.avoid_mobj_horizon if problem.encoding == MOBJ_ENCODING else None,
        need=need.model_dump(mode="json") if need is not None else None,
    )


def learned_value_maps(
    problem: SubProblem,
    layout: Layout,
    config: TrainingConfig,
    seed: int,
    on_progress: ProgressCallback | None = None,
    need: NeedConfig | None = None,
) -> list[ValueMap]:
    """Train a goal's map by Q-learning; one :class:`ValueMap` per checkpoint of ``config``.

    ``need``: the need of a need's map (recorded in its sidecars), if it is one.
    """
    snapshots = q_learning(
        problem, config, learner_rng(seed, problem.goal), on_progress=on_progress
    )
    return [
        make_value_map(problem, q, layout, config, count, seed, "q_learning", need)
        for count, q in sorted(snapshots.items())
    ]


def exact_value_map(
    problem: SubProblem, layout: Layout, config: TrainingConfig, need: NeedConfig | None = None
) -> ValueMap:
    """A goal's exact reference map (value iteration or immediate reward, SPEC 2).

    ``need``: the need of a need's map (recorded in its sidecar), if it is one.
    """
    method: Method = (
        "immediate_reward" if problem.exact_method == "immediate_reward" else "value_iteration"
    )
    q = exact_q(problem, config)
    return make_value_map(problem, q, layout, config, None, None, method, need)


ValueMaps = dict[str, np.ndarray]
"""Q tables by value-map name (what the agent takes)."""


@dataclass
class ExactValueMapCache:
    """Exact value maps already made, by layout and settings: each set is made once.

    Exact maps do not depend on a seed, so an experiment makes them once and
    hands this cache to every simulation; it is plain data (it pickles, with
    the maps it holds, into a worker process). Its tables are read-only.

    Attributes:
        maps: ``{key: {goal: Q}}``; the key names the layout's contents and the settings.
    """

    maps: dict[str, ValueMaps] = field(default_factory=dict)


def exact_value_maps(
    layout: Layout,
    training: TrainingConfig | None = None,
    world: WorldConfig | None = None,
    cache: ExactValueMapCache | None = None,
) -> ValueMaps:
    """Every exact value map of a layout and world (:func:`~.subproblems.goal_names`), by name.

    Args:
        layout: The layout.
        training: The training settings (the defaults if None).
        world: The world settings (the defaults if None).
        cache: Where to find them if they were made before, and to keep them (none: made
            here and not kept).
    """
    training = training if training is not None else TrainingConfig()
    world = world if world is not None else WorldConfig()
    key = layout.content_hash() + training.model_dump_json() + world.model_dump_json()
    if cache is not None and key in cache.maps:
        return dict(cache.maps[key])
    value_maps = {
        goal: exact_value_map(build_subproblem(goal, layout, training, world), layout, training).q
        for goal in goal_names(layout, world)
    }
    if cache is not None:
        cache.maps[key] = value_maps
    return dict(value_maps)


def judge(
    value_map: ValueMap,
    problem: SubProblem,
    layout: Layout,
    config: TrainingConfig,
    world: WorldConfig,
    seed: int,
) -> MapQuality:
    """Greedy success and path ratio of a goto or collect map (its own tie-breaking stream)."""
    level = EXACT if value_map.iterations is None else str(value_map.iterations)
    reference = None
    if config.quality_reference == "exact":
        reference = optimal_lengths(
            problem, exact_q(problem, config), config.tie_tolerance, config.quality_max_steps
        )
    return map_quality(
        problem,
        value_map.q,
        layout,
        quality_rng(seed, value_map.goal, level),
        max_steps=config.quality_max_steps,
        connectivity=world.connectivity,
        tolerance=config.tie_tolerance,
        reference=reference,
    )


def judge_avoid_mobj(
    value_map: ValueMap, config: TrainingConfig, world: WorldConfig
) -> MobjQuality:
    """An ``avoid_mobj`` map's collisions when the prediction is wrong (:mod:`.mobj_quality`).

    The objects move as the world's generated ones do (its ``p_pause`` and
    ``erratic_fraction``); every horizon is judged the same way.
    """
    return mobj_quality(
        value_map.q,
        displacement_chain(world.p_pause, world.erratic_fraction),
        attention_range=config.attention_range,
        episode_steps=config.avoid_episode_cap,
        connectivity=world.connectivity,
        tolerance=config.tie_tolerance,
    )


def _figures(
    value_map: ValueMap,
    problem: SubProblem,
    layout: Layout,
    config: TrainingConfig,
    world: WorldConfig,
    seed: int,
) -> dict[str, float | None] | None:
    """The quality figures of a map for ``quality.json`` (None for a map without any)."""
    if is_cell_goal(problem.goal):
        return judge(value_map, problem, layout, config, world, seed).as_json()
    if problem.encoding == MOBJ_ENCODING:
        return judge_avoid_mobj(value_map, config, world).as_json()
    return None


QualityRow = tuple[str, str, dict[str, float | None]]
"""``(goal, level, figures)`` of one judged map."""
GoalProgress = Callable[[str, int, int], None]
"""Called with ``(goal, done, total)`` while a goal's maps are made."""


def save_value_maps(
    out: str | Path,
    quality: QualityFile,
    layout: Layout,
    goals: Sequence[str],
    training: TrainingConfig,
    world: WorldConfig,
    seed: int,
    exact: bool = False,
    on_progress: GoalProgress | None = None,
) -> list[QualityRow]:
    """Train (or solve exactly) each goal's value map and save it, with its quality (SPEC 2).

    A learned goal gets one pair of files per checkpoint of ``training``, an
    exact one a single pair; the goto, collect and ``avoid_mobj`` maps are judged
    and their figures merged into ``quality`` (saved after each goal, so that a
    run stopped half-way keeps what it finished).

    Args:
        out: The folder (see :func:`~.levels.prepare_folder`).
        quality: Its ``quality.json``.
        layout: The layout.
        goals: Names of :func:`~.subproblems.goal_names`.
        training: The training settings.
        world: The world settings.
        seed: The training seed (and of the quality walks).
        exact: Make the exact value maps instead of learning.
        on_progress: Told how far each goal is.

    Returns:
        The figures of every judged map, in the order made.

    Raises:
        RuntimeError: If value iteration does not converge (``vi_max_sweeps``).
        OSError: If a file cannot be written.
    """
    rows: list[QualityRow] = []
    for goal in goals:
        problem = build_subproblem(goal, layout, training, world)
        need = need_of(goal, world)
        if exact:
            if on_progress is not None:
                on_progress(goal, 0, 1)
            made = [exact_value_map(problem, layout, training, need)]
            if on_progress is not None:
                on_progress(goal, 1, 1)
        else:

            def advance(done: int, goal: str = goal) -> None:
                if on_progress is not None:
                    on_progress(goal, done, training.iterations)

            made = learned_value_maps(problem, layout, training, seed, advance, need)
        judged = False
        for value_map in made:
            save_value_map(value_map, out)
            figures = _figures(value_map, problem, layout, training, world, seed)
            if figures is not None:
                quality.record(goal, value_map.level, figures)
                rows.append((goal, value_map.level, figures))
                judged = True
        if judged:
            quality.save()
    return rows


__all__ = [
    "ExactValueMapCache",
    "ValueMaps",
    "build_subproblem",
    "exact_value_map",
    "exact_value_maps",
    "judge",
    "judge_avoid_mobj",
    "learned_value_maps",
    "learner_rng",
    "make_value_map",
    "quality_rng",
    "save_value_maps",
]
