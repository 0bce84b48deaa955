"""One simulation of the Fig. 3 experiment (SPEC 4.1, 4.2): its own value maps, world and sessions.

Simulation ``i`` uses seed ``seed + i`` for everything: the generated moving
objects, the training of every value map (snapshots at each checkpoint), the
agent's tie-breaking and the world's pauses. It runs one session per level,
the exact value maps included (the paper's "best" policy of its ratio).
"""

from __future__ import annotations

import hashlib
import re
from functools import cache
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from attentional import ENV_ID
from attentional.agent.tree import TreeSpec, load_tree, parse_tree
from attentional.attentional_agent import AttentionalAgent
from attentional.baselines.policy import PolicyFiles, load_policy, policy_digest, read_policy_files
from attentional.errors import InputError, known_names
from attentional.inputs import read_text
from attentional.learning.config import TrainingConfig
from attentional.learning.files import EXACT
from attentional.learning.joint import JOINT
from attentional.learning.joint_space import joint_refusal
from attentional.learning.mdp import SubProblem
from attentional.learning.subproblems import build_subproblem, goal_names
from attentional.learning.training import (
    ExactValueMapCache,
    ValueMaps,
    exact_value_maps,
    learned_value_maps,
)
from attentional.sessions.config import ExperimentConfig
from attentional.sessions.metrics import (
    cycles_of,
    dodging_steps,
    mean_recharge_cycle_length,
    mean_recharge_cycle_steps,
    shortest_totals,
    stays,
    steps_per_delivery,
    switching_measures,
)
from attentional.sessions.session import ExperienceChain, run_session
from attentional.world.config import WorldConfig
from attentional.world.layout import (
    FAMILY_NAME,
    GENERATED_PREFIX,
    Layout,
    check_stations,
    load_layout,
    parse_layout,
    shipped_layouts,
)

Level = int | str

FULL_SHARE = 0.9
"""A Power Monitor episode closed "full" at this share of the battery or more (SPEC 4.2)."""

ROW_MEASURES = (
    "switch_success",
    "power_episodes",
    "episodes_succeeded",
    "episodes_uncounted",
    "episodes_full",
    "handovers",
    "cycles",
    "recharge_cycles",
    "mean_recharge_cycle_length",
    "shortest_length_sum",
    "recharge_cycle_length_sum",
    "mean_recharge_cycle_steps",
    "steps_per_delivery",
    "dodging_steps",
    "stays_with_move",
    "stays_boxed_in",
)
"""What :func:`run_level` adds to a session's summary: switching (SPEC 4.2), the cycles,
then the measures that see time (waiting counts: SPEC 4.1, 4.2 v2)."""


Stamp = tuple[int, int] | str | None
"""A cache key of a file named by a config: when and how big it is, or its given text."""

InputFiles = dict[str, str | PolicyFiles]
"""The files a config names, by the path it names them with: a text, or a policy's two files."""

_PROVIDED: InputFiles = {}
"""The layout, goals and PPO policy files named by this process's jobs, given with them."""


def input_files(config: ExperimentConfig) -> InputFiles:
    """The layout, goals-tree and PPO policy files ``config`` names, read here, by path.

    A shipped name or a generated layout is no file and is left out. A worker on
    another machine is given them (:func:`provide_inputs`), so it acts on what this
    process checked, whether or not the files are there.
    """
    files: InputFiles = {}
    layout = config.experiment.layout
    if layout not in shipped_layouts() and not layout.startswith(GENERATED_PREFIX):
        files[layout] = read_text(layout, "layout")
    if config.experiment.goals is not None:
        files[config.experiment.goals] = read_text(config.experiment.goals, "goals tree")
    if config.experiment.ppo_policy is not None:
        files[config.experiment.ppo_policy] = read_policy_files(config.experiment.ppo_policy)
    return files


def provide_inputs(files: InputFiles) -> None:
    """Use these contents for these paths in this process, instead of reading the files."""
    _PROVIDED.update(files)


def _stamp(ref: str | None) -> Stamp:
    """A cache key of a named file that sees edits: its given text, or its time and size."""
    if ref is None:
        return None
    given = _PROVIDED.get(ref)
    if isinstance(given, str):
        return given
    try:
        status = Path(ref).stat()
    except OSError:
        return None
    return status.st_mtime_ns, status.st_size


@cache
def _cached_layout(layout_ref: str, stamp: Stamp) -> Layout:
    if isinstance(stamp, str):
        return parse_layout(stamp, Path(layout_ref))
    return load_layout(layout_ref)


@cache
def _cached_tree(path: str | None, stamp: Stamp) -> TreeSpec:
    if isinstance(stamp, str) and path is not None:
        return parse_tree(stamp, path)
    return load_tree(path)


def _layout(layout_ref: str) -> Layout:
    return _cached_layout(layout_ref, _stamp(layout_ref))


def _tree(path: str | None) -> TreeSpec:
    return _cached_tree(path, _stamp(path))


@cache
def _cached_session_tree(path: str | None, stamp: Stamp, without: tuple[str, ...]) -> TreeSpec:
    tree = _cached_tree(path, stamp)
    for goal_id in without:
        try:
            tree = tree.without(goal_id)
        except ValueError as error:
            raise InputError("experiment.without_goals", f"cannot leave out: {error}") from None
    return tree


def session_tree(config: ExperimentConfig) -> TreeSpec:
    """The goals tree a session acts with: ``experiment.goals`` less ``experiment.without_goals``.

    Raises:
        InputError: If a goal left out cannot be (:meth:`~attentional.agent.tree.TreeSpec.without`).
    """
    goals = config.experiment.goals
    return _cached_session_tree(goals, _stamp(goals), config.experiment.without_goals)


SEEDED_LAYOUT = "generated:seed"
"""``experiment.layout`` for a generated layout per simulation: ``generated:(seed + i)``."""

_SEEDED = re.compile(rf"^generated:(?:seed(?P<size>:\d+x\d+)?|(?P<family>{FAMILY_NAME}):seed)$")


def layout_at_seed(layout_ref: str, seed: int) -> str:
    """The layout a simulation with ``seed`` runs on.

    ``generated:seed`` (or ``generated:seed:RxC``) is ``generated:SEED`` (``:RxC``),
    ``generated:FAMILY:seed`` the world family's ``generated:FAMILY:SEED``; any other
    reference is itself.
    """
    match = _SEEDED.match(layout_ref)
    if match is None:
        return layout_ref
    if match["family"] is not None:
        return f"generated:{match['family']}:{seed}"
    return f"generated:{seed}{match['size'] or ''}"


def at_seed(config: ExperimentConfig, seed: int) -> ExperimentConfig:
    """The config of the simulation with ``seed``: its layout named (:func:`layout_at_seed`)."""
    layout_ref = layout_at_seed(config.experiment.layout, seed)
    if layout_ref == config.experiment.layout:
        return config
    experiment = config.experiment.model_copy(update={"layout": layout_ref})
    return config.model_copy(update={"experiment": experiment})


def input_digest(config: ExperimentConfig) -> dict[str, str]:
    """What the records depend on beyond the config's text: the layout's and the tree's contents.

    A layout per seed (``generated:seed``, ``generated:FAMILY:seed``) is named: its
    layouts follow from the seeds and the package's version. A PPO policy's files are in it too.
    """
    tree = _tree(config.experiment.goals)
    ref = config.experiment.layout
    digest = {
        "layout": ref if _SEEDED.match(ref) else _layout(ref).content_hash(),
        "goals": hashlib.sha256(tree.model_dump_json().encode("utf-8")).hexdigest(),
    }
    if config.experiment.ppo_policy is not None:
        digest["ppo_policy"] = policy_digest(config.experiment.ppo_policy)
    return digest


_SUBPROBLEMS: dict[tuple[str, int, TrainingConfig, WorldConfig], tuple[Layout, SubProblem]] = {}
_MAX_SUBPROBLEMS = 256


def _subproblem(
    goal: str, layout: Layout, training: TrainingConfig, world: WorldConfig
) -> SubProblem:
    """:func:`build_subproblem`, made once per process for each goal, layout and settings.

    A sub-problem does not depend on the seed, and building one takes about a third
    of a simulation's training time on fig2. Its arrays are made read-only, so that
    nothing can change the copy every later simulation reads.
    """
    key = (goal, id(layout), training, world)
    kept = _SUBPROBLEMS.get(key)
    if kept is None or kept[0] is not layout:
        if len(_SUBPROBLEMS) >= _MAX_SUBPROBLEMS:
            _SUBPROBLEMS.clear()
        problem = build_subproblem(goal, layout, training, world)
        for array in (
            problem.next_state,
            problem.reward,
            problem.is_terminal,
            problem.probability,
            problem.start_states,
            problem.cumulative,
        ):
            array.setflags(write=False)
        kept = (layout, problem)
        _SUBPROBLEMS[key] = kept
    return kept[1]


def trained_value_maps(
    layout: Layout, training: TrainingConfig, world: WorldConfig, seed: int
) -> dict[int, ValueMaps]:
    """Every value map learned with ``seed``, by checkpoint: ``{iterations: {goal: Q}}``."""
    by_level: dict[int, ValueMaps] = {}
    for goal in goal_names(layout, world):
        problem = _subproblem(goal, layout, training, world)
        for value_map in learned_value_maps(problem, layout, training, seed):
            assert value_map.iterations is not None
            by_level.setdefault(value_map.iterations, {})[goal] = value_map.q
    return by_level


def level_value_maps(
    config: ExperimentConfig, seed: int, exact: ExactValueMapCache | None = None
) -> dict[Level, ValueMaps]:
    """The value maps of every level for one simulation seed, ``"exact"`` last.

    Args:
        config: The experiment.
        seed: The simulation's seed (of its learned maps).
        exact: Where the exact maps are kept (they are the same for every seed).
    """
    layout = _layout(config.experiment.layout)
    value_maps: dict[Level, ValueMaps] = {}
    for count, learned in trained_value_maps(layout, config.training, config.world, seed).items():
        value_maps[count] = learned
    value_maps[EXACT] = exact_value_maps(layout, config.training, config.world, exact)
    return value_maps


def session_env(config: ExperimentConfig, experience: bool = False) -> gym.Env[Any, Any]:
    """The world of a session: the layout, moving objects and route changes of ``config``.

    Args:
        config: The experiment.
        experience: The world of the experience before a counted session: without the
            route changes when ``experiment.route_changes_in`` is ``"counted_session"``
            (the same objects: their changes are drawn from a stream of their own).
    """
    changes = config.experiment.route_changes
    if experience and config.experiment.route_changes_in == "counted_session":
        changes = 0
    return gym.make(
        ENV_ID,
        layout=_layout(config.experiment.layout),
        moving=config.experiment.moving,
        config=config.world,
        route_changes=changes,
    )


def run_level(
    config: ExperimentConfig,
    seed: int,
    value_maps: ValueMaps,
    pretrain_steps: int | None = None,
    keep_trace: bool = False,
    agent: AttentionalAgent | None = None,
) -> tuple[dict[str, Any], dict[str, np.ndarray] | None]:
    """One session at one level: its summary with the cycle measures, and its trace if asked.

    The cycle measures always need a light trace (steps and events); ``keep_trace``
    records the detailed one (every goal's indices, the moving objects) and returns it.
    Without an ``agent``, a new one is made, which first gains
    ``experiment.experience_steps`` steps of experience in the same world (SPEC 3.5), with
    or without its route changes (``experiment.route_changes_in``).
    The layout is the seed's (:func:`at_seed`); the maps of ``experiment.value_map_factors``
    are scaled first; with ``experiment.ppo_policy``, the agent is that policy's.
    """
    config = at_seed(config, seed)
    layout = _layout(config.experiment.layout)
    tree = session_tree(config)
    env = session_env(config)
    if agent is None:
        value_maps = scaled_value_maps(config, value_maps)
        agent = _agent(config, layout, value_maps, tree, seed)
        if config.experiment.experience_steps:
            chain = ExperienceChain(session_env(config, experience=True), agent, seed)
            chain.advance(config.experiment.experience_steps)
    result = run_session(
        env,
        agent,
        seed=seed,
        pretrain_steps=pretrain_steps,
        detailed_trace=keep_trace,
    )
    # Switching is measured of the tree's first commitment (Power Monitor's, shipped).
    commitment = next(iter(agent.tree_spec.commitments().values()), None)
    assert result.trace is not None
    trace = result.trace.arrays()
    cycles = cycles_of(trace)
    shortest, actual = shortest_totals(cycles, layout, config.world.connectivity)
    mean_length = mean_recharge_cycle_length(cycles)
    with_move, boxed_in = stays(trace)
    avoiding = [agent.tree.index(goal.id) for goal in agent.tree.avoiding]
    row = {
        **result.summary,
        "moving_objects": len(env.unwrapped.moving_objects),  # type: ignore[attr-defined]
        "cycles": len(cycles),
        "recharge_cycles": sum(c.has_recharge for c in cycles),
        "mean_recharge_cycle_length": mean_length,
        "shortest_length_sum": shortest,
        "recharge_cycle_length_sum": actual,
        "mean_recharge_cycle_steps": mean_recharge_cycle_steps(cycles),
        "steps_per_delivery": steps_per_delivery(
            result.summary["steps"], result.summary["deliveries"]
        ),
        "dodging_steps": dodging_steps(trace, avoiding),
        "stays_with_move": with_move,
        "stays_boxed_in": boxed_in,
        **switching_measures(
            trace,
            transport=agent.tree.index(commitment.suspends if commitment else None),
            power=agent.tree.index(commitment.goal if commitment else None),
            outcome=result.summary["outcome"],
            full_energy=FULL_SHARE * config.world.max_energy,
        ),
    }
    return row, (trace if keep_trace else None)


def scaled_value_maps(config: ExperimentConfig, value_maps: ValueMaps) -> ValueMaps:
    """The value maps with each of ``experiment.value_map_factors`` times its factor."""
    scale = config.experiment.value_map_factors
    if not scale:
        return value_maps
    for name in scale:
        if name not in value_maps:
            layout = config.experiment.layout
            raise InputError("experiment.value_map_factors", f"no value map {name!r} on {layout}")
    return {**value_maps, **{name: value_maps[name] * factor for name, factor in scale.items()}}


def _agent(
    config: ExperimentConfig, layout: Layout, value_maps: ValueMaps, tree: TreeSpec, seed: int
) -> AttentionalAgent:
    """A session's agent: the rule's, or ``experiment.ppo_policy``'s."""
    kwargs: dict[str, Any] = {"tree": tree, "config": config.agent, "world": config.world}
    if config.experiment.ppo_policy is None:
        return AttentionalAgent(layout, value_maps, seed=seed, **kwargs)
    from attentional.baselines.agent import PpoAgent

    path = config.experiment.ppo_policy
    given = _PROVIDED.get(path)
    files = given if isinstance(given, PolicyFiles) else None
    policy = load_policy(path, layout, config.world, files)
    return PpoAgent(layout, value_maps, policy, seed=seed, **kwargs)


def check_one_layout(config: ExperimentConfig, why: str) -> None:
    """Refuse a layout per seed (``generated:seed``) where a run needs one layout.

    ``generated:FAMILY:seed``, a world family's layout per seed, is refused too.

    Raises:
        InputError: Naming ``experiment.layout`` and ``why``.
    """
    if _SEEDED.match(config.experiment.layout):
        raise InputError("experiment.layout", f"{config.experiment.layout} is refused here: {why}")


def check_inputs(config: ExperimentConfig) -> None:
    """Load the layout, goals tree and PPO policy here, so that a bad one is one clear error.

    In a worker process the same error would break the process pool instead. A layout
    per seed is checked on simulation 0's.

    Raises:
        InputError: If the layout, the goals tree file or the policy is missing or invalid,
            the layout lacks the station of a need of ``world.needs``, the ``joint`` rule's
            table would be too large to make (the needs multiply its states),
            ``experiment.without_goals`` names a goal the tree cannot do without, or
            ``experiment.value_map_factors`` a value map the layout has not.
    """
    layout = _layout(layout_at_seed(config.experiment.layout, config.experiment.seed))
    check_stations(layout, tuple(need.station for need in config.world.needs))
    if config.agent.rule == JOINT:
        refusal = joint_refusal(layout, config.world)
        if refusal is not None:
            raise InputError("agent.rule", refusal)
    session_tree(config)
    names = goal_names(layout, config.world)
    for name in config.experiment.value_map_factors:
        if name not in names:
            raise InputError(
                "experiment.value_map_factors", f"no value map {name!r}{known_names(name, names)}"
            )
    if config.experiment.ppo_policy is not None:
        load_policy(config.experiment.ppo_policy, layout, config.world)
