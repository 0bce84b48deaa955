"""The comparison of arbitration rules (SPEC 5.1): every rule on the same simulations.

Each simulation runs every rule on the same world, seed, value maps, Observer
and forward models; only the rule (``agent.rule``) changes. The studies:

- ``default``: the default simulations (``experiment.layout``), with the value
  maps of the last learned level (1M by default) and the exact ones;
- ``scaled``: the same simulations with the exact maps, ``compare.scaled_value_map``
  (goto_B) multiplied by ``compare.value_map_scale`` (10): a reward-scale mismatch
  (``experiment.value_map_factors``);
- ``route_changes``: the same simulations with the exact maps in worlds whose
  moving objects change their routes (``experiment.route_changes``, SPEC 1.4);
- ``generated``: exact maps on ``compare.generated_layouts`` generated layouts,
  simulation i on ``generated:(seed + i)`` (``experiment.layout = "generated:seed"``,
  SPEC 1.6).

The comparison is a sweep of listed cases on the sweep engine
(:mod:`~attentional.engine`): one case per study, rule and level
(``STUDY/RULE/LEVEL``), each session recorded as it lands
(``OUT/simulations/sim-CASE-SIM.json``), on the local pool or on Ray. Each set
of value maps is made once: the learned maps once per seed, the exact ones
once per layout (in this process, for the timing too), and shared by every
case that uses them.

The ``joint`` rule acts from a table of its own (:mod:`attentional.learning.joint`),
made with the value-map sets: at the learned level, the one trained with the
simulation's seed for the separate maps' total updates (11M on fig2: 11 maps
of 1M); at the exact level, its exact table, solved once per layout and
settings. Its table at 100 times that budget (about 5 minutes of CPU per
seed on fig2) is left to ``benchmarks/joint_deliveries.py``. It sits out the
``scaled`` study (it has no goto_B map to scale) and, unless
``compare.joint_on_generated``, the ``generated`` one (its exact table is
solved per layout); the table says so
(:func:`~attentional.experiments.compare_plan.skipped_rules`). With
``compare.ppo_model``, a trained PPO policy (:mod:`attentional.baselines`)
gets a row of its own, level ``trained``, in ``default`` and ``route_changes``:
cases whose sessions it acts (``experiment.ppo_policy``), its goals fed by the
exact maps; the policy file's contents are part of those records' fingerprint.

The robustness studies use the exact maps, so that what changes is the world
or the scale, not the training. A study switched off (``compare.route_changes``
or ``compare.generated_layouts`` 0) is listed as skipped, with the reason, in
``summary.json`` and on the console. Same seed, same bytes, whatever the
backend or the number of workers, except ``timing.*``: decision times are
wall-clock, measured in this process after the runs.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from rich.console import Console

from attentional.arbitration import RULES, check_rule
from attentional.baselines.policy import load_policy
from attentional.engine.folder import RECORDS, ResultsFolder, final_writes
from attentional.engine.grid import CASE, LEVEL, SimulationTask, Sweep, sweep_of_cases
from attentional.engine.paired import PAIRED_CSV
from attentional.engine.provenance import (
    PROVENANCE,
    Invocation,
    inputs_of,
    provenance_of,
    write_provenance,
)
from attentional.engine.record import SWEEP_ONLY
from attentional.engine.records import in_blocks, read_records
from attentional.engine.run import DEFAULT_RUN, EngineRun
from attentional.engine.sweep import ValueMapSets, layouts_of
from attentional.engine.tasks import FlatValueMaps, ValueMapSet, at_level
from attentional.errors import InputError, known_names, quoted
from attentional.experiments.compare_plan import (
    PPO,
    STUDIES,
    TUNED_RULE,
    session_key,
    study_sessions,
    tuning_candidates,
    with_rule,
)
from attentional.experiments.compare_report import (
    COLUMNS,
    digits_of,
    maps_label,
    summarise,
    write_report,
    write_timing,
)
from attentional.experiments.compare_timing import time_decisions
from attentional.experiments.registry import Experiment, Flag, register
from attentional.learning.files import EXACT
from attentional.learning.subproblems import goal_names
from attentional.sessions.config import CompareConfig, ExperimentConfig
from attentional.sessions.simulation import (
    SEEDED_LAYOUT,
    _layout,
    check_inputs,
    check_one_layout,
)
from attentional.summaries.compare import CompareResults, CompareSummary
from attentional.summaries.files import read_summary
from attentional.viz.paired import print_paired
from attentional.viz.tables import Column, number, plural, print_rows

__all__ = [
    "OUTPUTS",
    "compare_cases",
    "compare_sweep",
    "resolved_rules",
    "run_compare",
    "skipped_studies",
    "study_fields",
    "with_rule",
]

OUTPUTS = (
    "config.toml",
    "simulations.csv",
    "compare.csv",
    "compare.md",
    "summary.json",
    "compare.png",
    "timing.csv",
    "timing.md",
    PAIRED_CSV,
    PROVENANCE,
    RECORDS,
)
"""What the comparison writes into its results folder."""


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


def skipped_studies(config: ExperimentConfig) -> dict[str, str]:
    """The studies switched off, with why (``default`` and ``scaled`` always run)."""
    skipped: dict[str, str] = {}
    if config.compare.route_changes == 0:
        skipped["route_changes"] = "compare.route_changes is 0"
    if config.compare.generated_layouts == 0:
        skipped["generated"] = "compare.generated_layouts is 0"
    return skipped


def study_fields(config: ExperimentConfig, study: str) -> dict[str, Any]:
    """The config fields every case of a study sets (``section.field``: value).

    ``scaled``: the scaled value map's factor (beside any the config scales already);
    ``route_changes``: the route changes; ``generated``: a layout per seed, on the
    first ``compare.generated_layouts`` simulations.
    """
    compare = config.compare
    if study == "scaled":
        scale = {**config.experiment.value_map_factors}
        scale[compare.scaled_value_map] = compare.value_map_scale
        return {"experiment.value_map_factors": scale}
    if study == "route_changes":
        return {"experiment.route_changes": compare.route_changes}
    if study == "generated":
        count = min(compare.generated_layouts, config.experiment.simulations)
        return {"experiment.layout": SEEDED_LAYOUT, "experiment.simulations": count}
    return {}


def compare_cases(config: ExperimentConfig) -> list[tuple[str, dict[str, Any]]]:
    """Every case of the comparison, in table order: ``(STUDY/RULE/LEVEL, fields)``.

    A rule's case sets ``agent.rule`` and the level of its value maps; ``ppo``'s
    sets ``experiment.ppo_policy`` and the exact maps (which feed its goals).
    """
    skipped = skipped_studies(config)
    candidates = tuning_candidates(config)
    cases: list[tuple[str, dict[str, Any]]] = []
    for study in STUDIES:
        if study in skipped:
            continue
        fields = study_fields(config, study)
        for rule, level in study_sessions(config, study):
            case = dict(fields)
            if rule == PPO:
                case["experiment.ppo_policy"] = config.compare.ppo_model
                case[LEVEL] = EXACT
            elif rule in candidates:
                case["agent.rule"] = TUNED_RULE
                case["agent.priority_low_energy"] = candidates[rule]
                case[LEVEL] = EXACT if level == EXACT else int(level)
            else:
                case["agent.rule"] = rule
                case[LEVEL] = EXACT if level == EXACT else int(level)
            cases.append((session_key(study, rule, level), case))
    return cases


def compare_sweep(config: ExperimentConfig) -> Sweep:
    """The comparison as a sweep of listed cases (:func:`compare_cases`), seeds shared."""
    document = config.model_dump(mode="json", exclude_none=True)
    return sweep_of_cases(document, compare_cases(config), "compare")


def check_compare_inputs(config: ExperimentConfig) -> None:
    """Everything a worker needs, loaded here so that a fault is one clear error.

    Raises:
        InputError: For an unknown rule, a missing scaled value map, a bad layout, tree
            or policy, or a sweep's baseline (``compare.baseline``).
    """
    if config.compare.baseline:
        raise InputError(
            "compare.baseline",
            "names a sweep's baseline point; the comparison pairs every rule with attention",
        )
    if config.compare.tune_priority:
        if config.experiment.replicate_seed is None:
            raise InputError(
                "compare.tune_priority",
                "needs experiment.replicate_seed: the threshold is chosen on the first block"
                " of seeds and reported on the second",
            )
        if TUNED_RULE not in config.compare.rules:
            raise InputError(
                "compare.tune_priority", f"tunes {TUNED_RULE}, which compare.rules leaves out"
            )
    for rule in config.compare.rules:
        check_rule(rule, "compare.rules")
    check_one_layout(config, "the comparison's layout is one (compare.generated_layouts: others)")
    name = config.compare.scaled_value_map
    names = goal_names(_layout(config.experiment.layout), config.world)
    if name not in names:
        raise InputError(
            "compare.scaled_value_map", f"no value map {name!r}{known_names(name, names)}"
        )
    check_inputs(config)
    if config.compare.ppo_model is not None:
        load_policy(config.compare.ppo_model, _layout(config.experiment.layout), config.world)


def run_compare(
    config: ExperimentConfig,
    out: Path,
    run: EngineRun = DEFAULT_RUN,
) -> CompareResults | None:
    """Run (or resume) the comparison and write its results folder.

    Args:
        config: The experiment's configuration; an empty ``compare.rules`` means every
            registered rule (written back explicitly, so that a resumed run compares the
            same rules).
        out: The results folder.
        run: Where and how the sessions run (workers, backend, progress, ``limit``).

    Returns:
        The summary written to ``summary.json`` and the decision times (None if
        stopped by ``limit``).
    """
    config = config.model_copy(
        update={"compare": config.compare.model_copy(update={"rules": resolved_rules(config)})}
    )
    check_compare_inputs(config)
    sweep = compare_sweep(config)
    with ResultsFolder(out, "compare", OUTPUTS) as folder:
        made: dict[str, FlatValueMaps] = {}

        def prepare() -> None:
            # The folder is this run's: when the decisions are timed after the runs, the
            # exact maps of the layout (and the joint's exact table) are made here, once,
            # and the runs take them from here.
            if min(config.compare.timing_simulations, config.experiment.simulations) > 0:
                exact_set = _exact_set(sweep)
                made[exact_set.key] = exact_set.make()

        result = run.records(
            "compare", config, sweep, folder, _grid(sweep), made=made, prepare=prepare
        )
        if not result.finished:
            return None
        exact = next(iter(made.values()), None)
        return _compare_folder(config, sweep, folder, run.invocation, exact)


def _grid(sweep: Sweep) -> dict[str, Any]:
    """What ``provenance.json`` says of the cases: their names, and the records expected."""
    return {"sweep": sweep.grid(), "records": sweep.size}


def _exact_set(sweep: Sweep) -> ValueMapSet:
    """The set of exact maps of ``experiment.layout`` that the cases take (joint's too)."""
    point = next(
        p
        for p in sweep.points
        if p.level == EXACT and p.config.experiment.layout == sweep.base.experiment.layout
    )
    task = SimulationTask(0, point.index, 0, sweep.base.experiment.seed)
    return ValueMapSets(sweep).of(task)


def compare_records(
    out: Path, sweep: Sweep, config: ExperimentConfig
) -> tuple[list[dict[str, list[dict[str, Any]]]], dict[str, str]]:
    """Per block of seeds, per study, per simulation ``{"simulation", "seed", "sessions"}``.

    Read back from the one-session records of every case, in case order; with the
    maps' checksums.
    """
    skipped = skipped_studies(config)
    records: dict[str, dict[int, dict[str, Any]]] = {}
    counts: dict[str, int] = {}
    for study in STUDIES:
        if study not in skipped:
            fields = study_fields(config, study)
            counts[study] = fields.get("experiment.simulations", config.experiment.simulations)
            records[study] = {
                simulation: {"simulation": simulation, "seed": seed, "sessions": {}}
                for simulation, seed in config.experiment.seeds(counts[study]).items()
            }
    sums: dict[str, str] = {}
    for point in sweep.points:
        name = str(dict(point.values)[CASE])
        study = name.split("/", 1)[0]
        for record in read_records(out, sweep, point):
            records[study][record["simulation"]]["sessions"][name] = record["session"]
            sums[record["value_maps"]["set"]] = record["value_maps"]["sha256"]
    blocks: list[dict[str, list[dict[str, Any]]]] = [{} for _ in range(sweep.blocks)]
    for study, by_number in records.items():
        for block, simulations in enumerate(in_blocks(list(by_number.values()), counts[study])):
            blocks[block][study] = simulations
    return blocks, sums


def _compare_folder(
    config: ExperimentConfig,
    sweep: Sweep,
    folder: ResultsFolder,
    invocation: Invocation | None,
    exact: FlatValueMaps | None,
) -> CompareResults:
    out = folder.path
    blocks, sums = compare_records(out, sweep, config)
    records = blocks[0]
    summary = summarise(config, blocks, skipped_studies(config))
    timing = time_decisions(config, at_level(exact, EXACT)) if exact is not None else {}
    provenance = provenance_of("compare", config, invocation, sums, extra=_grid(sweep))
    provenance.layouts.update(inputs_of(layouts_of(sweep), ())[0])
    with final_writes(folder, OUTPUTS, config.to_toml(), summary):
        write_report(config, records, summary, out)
        timing_rows = write_timing(timing, out)
        write_provenance(out, provenance)
    return CompareResults(summary=summary, timing=tuple(timing_rows))


def print_compare(results: CompareResults, config: ExperimentConfig, console: Console) -> None:
    """The console's tables of a comparison: one per study, the default's with its timing.

    Each fits :data:`~attentional.viz.tables.MAX_WIDTH` columns, in two parts
    when it must (``compare.md`` has the whole of each).
    """
    summary = results.summary
    timing = {row.rule: row for row in results.timing}
    for study, entry in summary.studies.items():
        headings = ["rule", "maps", *(label for _, label in COLUMNS)]
        if study == "default":
            headings.append("us/step")
        rows = []
        for rule, levels in entry.rules.items():
            if rule not in summary.rules:
                continue  # a tuned rule's candidates: their table follows
            for level, measures in levels.items():
                cells = [
                    number(measures.estimate(name).value, digits_of(name)) for name, _ in COLUMNS
                ]
                if study == "default":
                    row = timing.get(rule)
                    cells.append(number(row.us_per_decision, 0) if row else "-")
                rows.append([rule, maps_label(summary, rule, level), *cells])
        title = f"{entry.title} ({plural(entry.simulations, 'simulation')})"
        print_rows(console, title, [Column(heading) for heading in headings], rows, keys=2)
    if summary.tuned:
        print_tuning(summary, console)
    if summary.replicate is not None:
        seeds = config.experiment.blocks()[1]
        for entry in summary.replicate.values():
            title = (
                f"{entry.title} ({plural(entry.simulations, 'simulation')},"
                f" seeds {seeds[0]} to {seeds[0] + entry.simulations - 1})"
            )
            rows = [
                [rule, maps_label(summary, rule, level)]
                + [number(measures.estimate(name).value, digits_of(name)) for name, _ in COLUMNS]
                for rule, levels in entry.rules.items()
                if rule in summary.rules  # the tuned rule's candidates: the first block's
                for level, measures in levels.items()
            ]
            headings = ["rule", "maps", *(label for _, label in COLUMNS)]
            print_rows(console, title, [Column(heading) for heading in headings], rows, keys=2)
    for study, rows_of_study in summary.paired.items():
        title = (
            f"{summary.studies[study].title}: each rule less {rows_of_study[0].reference}"
            " (same seeds)"
        )
        print_paired(console, rows_of_study, title, "rule", level_heading="maps")
    for study, why in summary.skipped.items():
        console.print(f"study {study} skipped: {why}")
    for study, entry in summary.studies.items():
        for rule, why in entry.skipped_rules.items():
            console.print(f"rule {rule} not run in study {study}: {why}")
    console.print(
        "means over simulations (95% bootstrap intervals in compare.md); full sessions: 10"
        " deliveries without depletion; us/step: wall-clock decision time (timing.md)."
    )


def print_tuning(summary: CompareSummary, console: Console) -> None:
    """The tuned rule's candidates on the first block, the chosen one at each level marked."""
    entry = summary.studies["default"]
    rows = []
    for rule, levels in entry.rules.items():
        if rule not in summary.rules and "@" in rule:
            for level, measures in levels.items():
                chosen = "chosen" if summary.tuned.get(level) == rule else ""
                cells = [
                    number(measures.estimate(name).value, digits_of(name)) for name, _ in COLUMNS
                ]
                rows.append([rule, maps_label(summary, rule, level), *cells, chosen])
    headings = ["row", "maps", *(label for _, label in COLUMNS), "tuned"]
    title = (
        f"Tuning {TUNED_RULE} on the first block of seeds (most full sessions, then fewest steps)"
    )
    print_rows(console, title, [Column(heading) for heading in headings], rows, keys=2)


def read_compare(out: Path) -> CompareResults:
    """A finished comparison's summary, read back (its decision times are in timing.csv)."""
    return CompareResults(summary=read_summary(out / "summary.json", CompareSummary))


def rules_overrides(rules: str, key: str = "compare.rules") -> list[str]:
    """``--rules a,b`` as an override of ``key`` (``compare.rules``; every name checked)."""
    from attentional.arbitration import check_rule

    names = [name.strip() for name in rules.split(",")]
    if not all(names):
        raise InputError("--rules", f"expected rule names separated by commas, not {quoted(rules)}")
    for name in names:
        check_rule(name, "--rules")
    return [f"{key}={names!r}".replace("'", '"')]


OWN_SETTINGS = tuple(
    f"compare.{name}" for name in CompareConfig.model_fields if ("compare", name) not in SWEEP_ONLY
)
"""The ``[compare]`` fields but a sweep's (``baseline``, which the comparison refuses)."""

COMPARE = register(
    Experiment(
        name="compare",
        short_help="The arbitration rules side by side (SPEC 5.1).",
        help="The arbitration rules side by side, with robustness studies (SPEC 5.1).",
        run=run_compare,
        report=print_compare,
        read=read_compare,
        flags=(
            Flag(
                "rules",
                "Rules to compare, separated by commas (default: every known rule).",
                rules_overrides,
            ),
        ),
        settings=OWN_SETTINGS,
    )
)
