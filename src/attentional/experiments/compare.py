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
import time
from functools import partial
from pathlib import Path
from typing import Any

from attentional.agent.agent import AttentionalAgent
from attentional.arbitration import RULES, check_rule
from attentional.errors import InputError
from attentional.experiments.compare_report import (
    session_key,
    study_levels,
    summarise,
    write_report,
    write_timing,
)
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
from attentional.experiments.session import run_session
from attentional.experiments.simulation import (
    ValueMaps,
    _layout,
    _tree,
    check_inputs,
    run_level,
    session_env,
    trained_value_maps,
)
from attentional.io import write_text_atomic
from attentional.learning.files import EXACT
from attentional.learning.subproblems import goal_names
from attentional.learning.training import ExactValueMapCache, exact_value_maps
from attentional.world.layout import load_layout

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
        check_rule(rule, "compare.rules")
    return config.compare.rules or tuple(RULES)


def with_rule(config: ExperimentConfig, rule: str) -> ExperimentConfig:
    """The same configuration with another arbitration rule."""
    return config.model_copy(update={"agent": config.agent.model_copy(update={"rule": rule})})


def scaled_maps(config: ExperimentConfig, value_maps: ValueMaps) -> ValueMaps:
    """The value maps with ``compare.scaled_value_map`` times ``compare.value_map_scale``."""
    name = config.compare.scaled_value_map
    return {**value_maps, name: value_maps[name] * config.compare.value_map_scale}


def _run_rules(
    config: ExperimentConfig, seed: int, study: str, levels: dict[str, ValueMaps]
) -> Sessions:
    rows: Sessions = {}
    for rule in config.compare.rules:
        ruled = with_rule(config, rule)
        for level, maps in levels.items():
            rows[session_key(study, rule, level)] = run_level(ruled, seed, maps)[0]
    return rows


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
    return {
        "simulation": index,
        "seed": seed,
        "sessions": {
            **_run_rules(config, seed, "default", {str(iterations): learned, EXACT: exact_maps}),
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
    return {
        "simulation": index,
        "seed": seed,
        "sessions": _run_rules(config, seed, "route_changes", {EXACT: exact_maps}),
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
    exact_maps = exact_value_maps(_layout(name), config.training, config.world)
    return {
        "simulation": index,
        "seed": seed,
        "layout": name,
        "sessions": _run_rules(on_layout, seed, "generated", {EXACT: exact_maps}),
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
        for rule in config.compare.rules
        for level in study_levels(config, study)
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
    # The exact value maps of the layout are the same for every simulation: made once, here.
    exact = ExactValueMapCache()
    exact_maps = exact_value_maps(
        _layout(config.experiment.layout), config.training, config.world, exact
    )
    sums = {EXACT: checksum(exact_maps)}
    if folder.settings is None:  # a new folder: say what it is before any record lands
        record_provenance(folder, "compare", config, invocation, sums)
    main = run_all(
        config,
        folder,
        "compare",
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
            "compare-route-changes",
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


class TimedAgent(AttentionalAgent):
    """The agent, with the wall-clock time of each decision (observe, evaluate, decide) kept."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.decision_seconds: list[float] = []

    def act(self, observation: dict[str, Any]) -> Any:
        """The agent's :meth:`~AttentionalAgent.act`, timed."""
        started = time.perf_counter()
        result = super().act(observation)
        self.decision_seconds.append(time.perf_counter() - started)
        return result


def time_decisions(
    config: ExperimentConfig, exact: ExactValueMapCache | None = None
) -> dict[str, list[float]]:
    """Seconds per decision of every rule on the first ``compare.timing_simulations`` simulations.

    Exact value maps, in this process, the rules taking turns simulation by
    simulation so that a change in the machine's load falls on all of them.
    """
    count = min(config.compare.timing_simulations, config.experiment.simulations)
    if count == 0:
        return {}
    layout = _layout(config.experiment.layout)
    tree = _tree(config.experiment.goals)
    exact_maps = exact_value_maps(layout, config.training, config.world, exact)
    times: dict[str, list[float]] = {rule: [] for rule in config.compare.rules}
    for index in range(count):
        seed = config.experiment.seed + index
        for rule in config.compare.rules:
            env = session_env(config)
            agent = TimedAgent(
                layout,
                exact_maps,
                tree=tree,
                config=with_rule(config, rule).agent,
                world=config.world,
                seed=seed,
            )
            run_session(env, agent, seed=seed, record_trace=False)
            times[rule].extend(agent.decision_seconds)
    return times
