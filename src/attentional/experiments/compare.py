"""The comparison of arbitration rules (SPEC 5.1): every rule on the same simulations.

Each simulation runs every rule on the same world, seed, value maps, Observer
and forward models; only the rule (``agent.rule``) changes. The studies:

- ``default``: the default simulations (``experiment.layout``), with the value
  maps of the last learned level (1M by default) and the exact ones;
- ``scaled``: the same simulations with the exact maps, ``compare.scaled_value_map``
  (goto_B) multiplied by ``compare.value_map_scale`` (10): a reward-scale mismatch;
- ``route_changes``: the same simulations with the exact maps in worlds whose
  moving objects change their routes (``experiment.route_changes``, SPEC 1.4);
- ``generated``: exact maps on ``compare.generated_layouts`` generated layouts,
  simulation i on ``generated:(seed + i)`` (SPEC 1.6).

The ``joint`` rule acts from a table of its own (:mod:`attentional.learning.joint`):
at the learned level, the one trained with the simulation's seed for the
separate maps' total updates (11M on fig2: 11 maps of 1M); at the exact
level, its exact table, solved once per layout and settings and shared like
the exact maps. Its table at 100 times that budget (about 5 minutes of CPU
per seed on fig2) is left to ``benchmarks/joint_deliveries.py``. It sits out
the ``scaled`` study (it has no goto_B map to scale) and, unless
``compare.joint_on_generated``, the ``generated`` one (its exact table is
solved per layout); the table says so
(:func:`~attentional.experiments.compare_plan.skipped_rules`). With
``compare.ppo_model``, a trained PPO policy (:mod:`attentional.baselines`)
gets a row of its own, level ``trained``, in ``default`` and ``route_changes``;
the policy file's contents are part of the records' fingerprint.

The robustness studies use the exact maps, so that what changes is the world
or the scale, not the training. ``default`` and ``scaled`` share their
simulations' records (``OUT/simulations/``); each other study is a resumable
run of its own in ``OUT/STUDY/``. A study switched off (``compare.route_changes``
or ``compare.generated_layouts`` 0) is listed as skipped, with the reason, in
``summary.json`` and on the console. Same seed, same bytes, whatever the
number of workers, except ``timing.*``: decision times are wall-clock,
measured in this process after the runs.
"""

from __future__ import annotations

import hashlib
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from attentional.arbitration import RULES, check_rule
from attentional.baselines.agent import PpoAgent
from attentional.baselines.policy import load_policy, policy_digest
from attentional.errors import InputError
from attentional.experiments.compare_plan import (
    PPO,
    TRAINED,
    map_levels,
    session_key,
    study_rules,
    study_sessions,
    with_rule,
)
from attentional.experiments.compare_report import summarise, write_report, write_timing
from attentional.experiments.compare_timing import time_decisions
from attentional.experiments.config import ExperimentConfig
from attentional.experiments.executor import RecordCheck, Task, run_all
from attentional.experiments.folder import RECORDS, ResultsFolder, final_writes
from attentional.experiments.provenance import (
    PROVENANCE,
    Invocation,
    checksum,
    learned_checksums,
    provenance_of,
    record_provenance,
    write_provenance,
)
from attentional.experiments.records import check_record
from attentional.experiments.simulation import (
    ValueMaps,
    _layout,
    check_inputs,
    run_level,
    session_tree,
    trained_value_maps,
)
from attentional.io import write_text_atomic
from attentional.learning.files import EXACT
from attentional.learning.joint import JOINT
from attentional.learning.joint_training import exact_joint_table, learned_joint_table
from attentional.learning.subproblems import goal_names
from attentional.learning.training import ExactValueMapCache, exact_value_maps
from attentional.world.layout import Layout, load_layout

Sessions = dict[str, dict[str, Any]]
"""``{"STUDY/RULE/LEVEL": session row}``: a record's sessions (:func:`session_key`)."""

OUTPUTS = (
    "config.toml",
    "simulations.csv",
    "compare.csv",
    "compare.md",
    "summary.json",
    "compare.png",
    "timing.csv",
    "timing.md",
    PROVENANCE,
    RECORDS,
)
"""What the comparison writes into its results folder."""

STUDY_OUTPUTS = ("config.toml", RECORDS)
"""What it writes into the folder of a study run on its own (``OUT/STUDY/``)."""


def resolved_rules(config: ExperimentConfig) -> tuple[str, ...]:
    """The rules compared: ``compare.rules``, or every registered rule when it is empty.

    Raises:
        InputError: If a listed rule is not registered.
    """
    for rule in config.compare.rules:
        if rule == PPO:
            raise InputError(
                "compare.rules", "ppo is not a rule: name its policy in compare.ppo_model"
            )
        check_rule(rule, "compare.rules")
    return config.compare.rules or tuple(RULES)


def scaled_maps(config: ExperimentConfig, value_maps: ValueMaps) -> ValueMaps:
    """The value maps with ``compare.scaled_value_map`` times ``compare.value_map_scale``."""
    name = config.compare.scaled_value_map
    return {**value_maps, name: value_maps[name] * config.compare.value_map_scale}


JointTables = dict[str, np.ndarray]
"""The ``joint`` rule's table at each level of a study, ``{level: Q}``."""


def _run_rules(
    config: ExperimentConfig,
    seed: int,
    study: str,
    levels: dict[str, ValueMaps],
    joint: JointTables | None = None,
) -> Sessions:
    """Every rule of the study at every level; ``joint`` gets its table beside the maps."""
    rows: Sessions = {}
    for rule in study_rules(config, study):
        if rule == PPO:
            agent = ppo_agent(config, seed, levels[EXACT])
            rows[session_key(study, PPO, TRAINED)] = run_level(config, seed, {}, agent=agent)[0]
            continue
        ruled = with_rule(config, rule)
        for level, maps in levels.items():
            if rule == JOINT:
                assert joint is not None
                maps = {**maps, JOINT: joint[level]}
            rows[session_key(study, rule, level)] = run_level(ruled, seed, maps)[0]
    return rows


def ppo_agent(config: ExperimentConfig, seed: int, value_maps: ValueMaps) -> PpoAgent:
    """The agent acting with ``compare.ppo_model``'s policy; ``value_maps`` feed its goals."""
    assert config.compare.ppo_model is not None
    layout = _layout(config.experiment.layout)
    policy = load_policy(config.compare.ppo_model, layout, config.world)
    return PpoAgent(
        layout,
        value_maps,
        policy,
        tree=session_tree(config),
        config=config.agent,
        world=config.world,
        seed=seed,
    )


def _joint_tables(
    config: ExperimentConfig,
    study: str,
    layout: Layout,
    seed: int,
    exact: ExactValueMapCache | None,
) -> JointTables:
    """The joint tables of a study's levels when it runs ``joint`` (none otherwise).

    The learned one is trained here, with ``seed``; the exact one comes from
    ``exact`` when given (solved there once), else is solved here and not kept.
    """
    if JOINT not in study_rules(config, study):
        return {}
    tables: JointTables = {}
    for level in map_levels(config, study):
        if level == EXACT:
            tables[level] = exact_joint_table(layout, config.training, config.world, exact)
        else:
            tables[level] = learned_joint_table(layout, config.training, config.world, seed)
    return tables


def _main_task(
    config: ExperimentConfig, index: int, exact: ExactValueMapCache | None = None
) -> dict[str, Any]:
    """Simulation ``index`` of ``default`` and ``scaled``: train its maps, run every rule.

    ``exact`` holds the exact value maps when they were made before (none: made here).
    """
    seed = config.experiment.seed + index
    layout = _layout(config.experiment.layout)
    iterations = config.training.iterations
    learned = trained_value_maps(layout, config.training, config.world, seed)[iterations]
    exact_maps = exact_value_maps(layout, config.training, config.world, exact)
    joint = _joint_tables(config, "default", layout, seed, exact)
    levels = {str(iterations): learned, EXACT: exact_maps}
    return {
        "simulation": index,
        "seed": seed,
        "sessions": {
            **_run_rules(config, seed, "default", levels, joint),
            **_run_rules(config, seed, "scaled", {EXACT: scaled_maps(config, exact_maps)}),
        },
        "value_maps": checksum(learned),
    }


def _route_changes_task(
    config: ExperimentConfig, index: int, exact: ExactValueMapCache | None = None
) -> dict[str, Any]:
    """Simulation ``index`` of ``route_changes`` (the config carries the route changes)."""
    seed = config.experiment.seed + index
    layout = _layout(config.experiment.layout)
    exact_maps = exact_value_maps(layout, config.training, config.world, exact)
    joint = _joint_tables(config, "route_changes", layout, seed, exact)
    return {
        "simulation": index,
        "seed": seed,
        "sessions": _run_rules(config, seed, "route_changes", {EXACT: exact_maps}, joint),
    }


def generated_layout(config: ExperimentConfig, index: int) -> str:
    """The layout of simulation ``index`` of the generated-layouts study."""
    return f"generated:{config.experiment.seed + index}"


def _generated_task(config: ExperimentConfig, index: int) -> dict[str, Any]:
    """Simulation ``index`` of ``generated``: its own layout, exact maps, every rule."""
    name = generated_layout(config, index)
    on_layout = config.model_copy(
        update={"experiment": config.experiment.model_copy(update={"layout": name})}
    )
    seed = config.experiment.seed + index
    layout = _layout(name)
    exact_maps = exact_value_maps(layout, config.training, config.world)
    joint = _joint_tables(config, "generated", layout, seed, None)
    return {
        "simulation": index,
        "seed": seed,
        "layout": name,
        "sessions": _run_rules(on_layout, seed, "generated", {EXACT: exact_maps}, joint),
    }


def route_changes_config(config: ExperimentConfig) -> tuple[ExperimentConfig | None, str]:
    """The route-changes study's configuration, or None and why it does not run."""
    changes = config.compare.route_changes
    if changes == 0:
        return None, "compare.route_changes is 0"
    experiment = config.experiment.model_copy(update={"route_changes": changes})
    return config.model_copy(update={"experiment": experiment}), ""


def generated_config(config: ExperimentConfig) -> tuple[ExperimentConfig | None, str, str]:
    """The generated-layouts study's configuration and its layouts' digest, or None and why.

    Raises:
        InputError: If a generated layout cannot be made.
    """
    count = config.compare.generated_layouts
    if count == 0:
        return None, "", "compare.generated_layouts is 0"
    count = min(count, config.experiment.simulations)
    study = config.model_copy(
        update={"experiment": config.experiment.model_copy(update={"simulations": count})}
    )
    digest = hashlib.sha256()
    for index in range(count):
        digest.update(load_layout(generated_layout(study, index)).content_hash().encode("utf-8"))
    return study, digest.hexdigest()[:16], ""


def check_compare_inputs(config: ExperimentConfig) -> None:
    """Everything a worker needs, loaded here so that a fault is one clear error.

    Raises:
        InputError: For an unknown rule, a missing scaled value map, a bad layout or tree.
    """
    for rule in config.compare.rules:
        check_rule(rule, "compare.rules")
    name = config.compare.scaled_value_map
    names = goal_names(_layout(config.experiment.layout))
    if name not in names:
        raise InputError(
            "compare.scaled_value_map", f"no value map {name!r} (known: {', '.join(names)})"
        )
    check_inputs(config)
    if config.compare.ppo_model is not None:
        load_policy(config.compare.ppo_model, _layout(config.experiment.layout), config.world)


def _kind(config: ExperimentConfig, kind: str) -> str:
    """A run's kind, with the PPO policy's contents when it has one (the config names it)."""
    if config.compare.ppo_model is None:
        return kind
    return f"{kind}-ppo-{policy_digest(config.compare.ppo_model)}"


def run_compare(
    config: ExperimentConfig,
    out: Path,
    workers: int,
    show_progress: bool = True,
    invocation: Invocation | None = None,
) -> dict[str, Any]:
    """Run (or resume) the comparison and write its results folder.

    Args:
        config: The experiment's configuration; an empty ``compare.rules`` means every
            registered rule (written back explicitly, so that a resumed run compares the
            same rules).
        out: The results folder.
        workers: Processes to use.
        show_progress: Draw progress bars.
        invocation: The command line, for ``provenance.json``.

    Returns:
        The summary written to ``summary.json``.
    """
    config = config.model_copy(
        update={"compare": config.compare.model_copy(update={"rules": resolved_rules(config)})}
    )
    check_compare_inputs(config)
    with ResultsFolder(out, "compare", OUTPUTS) as folder:
        return _compare_folder(config, folder, workers, show_progress, invocation)


def _checker(config: ExperimentConfig, studies: tuple[str, ...]) -> RecordCheck:
    """The check of a record read back: every session this run reads from it."""
    keys = [
        session_key(study, rule, level)
        for study in studies
        for rule, level in study_sessions(config, study)
    ]
    return lambda record, index: check_record(record, config, index, "sessions", keys)


def _compare_folder(
    config: ExperimentConfig,
    folder: ResultsFolder,
    workers: int,
    show_progress: bool,
    invocation: Invocation | None,
) -> dict[str, Any]:
    out = folder.path
    # The exact value maps of the layout are the same for every simulation: made once, here,
    # and so is the joint's exact table (a few tens of seconds on fig2).
    exact = ExactValueMapCache()
    layout = _layout(config.experiment.layout)
    exact_maps = exact_value_maps(layout, config.training, config.world, exact)
    if JOINT in config.compare.rules:
        exact_joint_table(layout, config.training, config.world, exact)
    sums = {EXACT: checksum(exact_maps)}
    if folder.settings is None:  # a new folder: say what it is before any record lands
        record_provenance(folder, "compare", config, invocation, sums)
    main = run_all(
        config,
        folder,
        _kind(config, "compare"),
        partial(_main_task, exact=exact),
        workers,
        show_progress,
        check=_checker(config, ("default", "scaled")),
    )
    records: dict[str, list[dict[str, Any]]] = {"default": main, "scaled": main}
    skipped: dict[str, str] = {}
    route_config, why = route_changes_config(config)
    if route_config is None:
        skipped["route_changes"] = why
    else:
        records["route_changes"] = _study(
            "route_changes",
            route_config,
            out / "route_changes",
            _kind(config, "compare-route-changes"),
            partial(_route_changes_task, exact=exact),
            workers,
            show_progress,
        )
    generated, digest, why = generated_config(config)
    if generated is None:
        skipped["generated"] = why
    else:
        # The layouts are named, not in the config: their contents go into the fingerprint.
        records["generated"] = _study(
            "generated",
            generated,
            out / "generated",
            f"compare-generated-{digest}",
            _generated_task,
            workers,
            show_progress,
        )
    summary = summarise(config, records, skipped)
    timing = time_decisions(config, exact)
    sums.update(learned_checksums(main))
    with final_writes(folder, OUTPUTS, config.to_toml(), summary):
        write_report(config, records, summary, out)
        timing_rows = write_timing(timing, out)
        write_provenance(out, provenance_of("compare", config, invocation, sums))
    return {**summary, "timing": timing_rows}


def _study(
    study: str,
    config: ExperimentConfig,
    out: Path,
    kind: str,
    task: Task,
    workers: int,
    show_progress: bool,
) -> list[dict[str, Any]]:
    """A robustness study run on its own in ``out``: its records, and its ``config.toml``."""
    with ResultsFolder(out, "compare", STUDY_OUTPUTS) as folder:
        records = run_all(
            config, folder, kind, task, workers, show_progress, check=_checker(config, (study,))
        )
        with folder.writing(["config.toml"]):
            write_text_atomic(out / "config.toml", config.to_toml())
    return records
