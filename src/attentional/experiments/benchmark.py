"""The benchmark (SPEC 5.2): every world family against every rule, on two blocks of seeds.

On fig2 the competition between goals hardly matters (docs/claims.md). The world
families (:mod:`attentional.world.families`) are built so that it does: several
needs, dense traffic, a station far off the route. The benchmark runs every rule
(``benchmark.rules``, every registered one by default) on every family
(``benchmark.families``), with learned and exact value maps, simulation ``i`` of a
family on its world ``generated:FAMILY:SEED`` (``SEED`` the simulation's seed), on
two blocks of seeds (``experiment.replicate_seed``), and pairs every row with
attention's over the same seeds. A difference is **shown** when both blocks'
intervals exclude 0 with the same sign.

Two rows are more than a rule:

- ``priority (tuned)``: the fixed order at its best setting. Its candidates are a
  threshold (``benchmark.tune_shares``, a share of every need's capacity) with each
  rotation of the needs' order; the best on the first block (most sessions
  survived, then most deliveries, then fewest steps) is the row, reported on both
  blocks (the first favours it; the second is the test);
- ``joint`` acts from one table over the whole task, which grows by a dimension per
  need: where it would not fit (:func:`~attentional.learning.joint.joint_refusal`)
  it sits the family out, and its exact table (solved per layout) only runs with
  ``benchmark.joint_exact``; the leaderboard says why.

It is a sweep of listed cases on the sweep engine: one case per family, row and
level (``FAMILY/ROW/LEVEL``), each session recorded as it lands, resumable, on the
local pool or Ray, the same bytes whatever the number of workers. It writes
``leaderboard.md``, ``leaderboard.png``, ``leaderboard.csv``, ``paired.csv``,
``simulations.csv`` and ``summary.json`` beside the engine's files.
"""

from __future__ import annotations

import csv
import io
import math
import zlib
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console

from attentional.arbitration import RULES, check_rule
from attentional.engine.folder import RECORDS, ResultsFolder, final_writes
from attentional.engine.grid import CASE, LEVEL, Sweep, sweep_of_cases
from attentional.engine.paired import PAIRED_CSV, paired_csv, paired_rows
from attentional.engine.provenance import (
    PROVENANCE,
    Invocation,
    inputs_of,
    provenance_of,
    write_provenance,
)
from attentional.engine.records import in_blocks, read_records
from attentional.engine.run import DEFAULT_RUN, EngineRun
from attentional.engine.sweep import layouts_of
from attentional.errors import InputError, known_names, quoted
from attentional.experiments.compare import rules_overrides as compare_rules_overrides
from attentional.experiments.registry import Experiment, Flag, register
from attentional.io import write_text_atomic
from attentional.learning.files import EXACT
from attentional.learning.joint import JOINT
from attentional.learning.joint_space import joint_refusal
from attentional.sessions.config import ExperimentConfig, validate_document
from attentional.sessions.metrics import (
    BENCHMARK_MEASURES,
    bootstrap_interval,
    bootstrap_pooled_ratio,
    pooled_ratio,
)
from attentional.sessions.simulation import at_seed
from attentional.summaries.benchmark import BenchmarkSummary, FamilyTable, Standing
from attentional.summaries.compare import Estimate
from attentional.summaries.files import read_summary
from attentional.viz.leaderboard import leaderboard_markdown, leaderboard_png, print_leaderboard
from attentional.world.families import FAMILIES, family, family_overrides
from attentional.world.layout import load_layout

__all__ = [
    "BENCHMARK_MEASURES",
    "OUTPUTS",
    "benchmark_cases",
    "run_benchmark",
]

OUTPUTS = (
    "config.toml",
    "simulations.csv",
    "leaderboard.csv",
    "leaderboard.md",
    "leaderboard.png",
    "summary.json",
    PAIRED_CSV,
    PROVENANCE,
    RECORDS,
)
"""What the benchmark writes into its results folder."""

ATTENTION = "attention"
"""The reference row of the paired differences."""
TUNED_RULE = "priority"
"""The rule tuned on the first block."""
TUNED_ROW = "priority (tuned)"
"""The tuned rule's chosen candidate, as a row."""

BOOTSTRAP_STREAM = 52
"""Spawn key of the leaderboard's bootstrap streams of the experiment seed."""
PAIRED_STREAM = 152
"""Spawn key of the paired differences' streams (then the family's crc32)."""

JOINT_TOO_COSTLY = (
    "benchmark.joint_exact is false: its exact table is solved on each layout (about 25 s"
    " of CPU per 50x30 layout)"
)

DEFAULTS: dict[str, dict[str, Any]] = {
    "experiment": {"simulations": 20, "replicate_seed": 1000},
    "training": {"iterations": 1_000_000, "snapshots": ()},
}
"""The benchmark's own defaults: 20 worlds per block and family, two blocks, maps learned
for the paper's 1M updates each (a config file, the flags and ``--set`` override them)."""


def seeded_family_layout(name: str) -> str:
    """``experiment.layout`` for a world of family ``name`` per simulation (its seed's)."""
    return f"generated:{name}:seed"


def resolved(config: ExperimentConfig) -> ExperimentConfig:
    """The config with its families and rules listed (every registered one when empty).

    Raises:
        InputError: For an unknown family or rule, or a run of one block of seeds.
    """
    bench = config.benchmark
    for name in bench.families:
        family(name, "benchmark.families")
    for rule in bench.rules:
        check_rule(rule, "benchmark.rules")
    if config.experiment.replicate_seed is None:
        raise InputError(
            "experiment.replicate_seed",
            "the benchmark runs two blocks of seeds (a difference is shown only on both):"
            " give the second block's first seed",
        )
    if config.experiment.layout != "fig2" or config.world.needs:
        raise InputError(
            "experiment.layout" if config.experiment.layout != "fig2" else "world.needs",
            "each family names its own worlds and needs (benchmark.families)",
        )
    families = bench.families or tuple(FAMILIES)
    rules = bench.rules or tuple(RULES)
    update = {"families": families, "rules": rules}
    return config.model_copy(update={"benchmark": bench.model_copy(update=update)})


def family_config(config: ExperimentConfig, name: str) -> ExperimentConfig:
    """The config every world of family ``name`` shares: its overrides, its seeded layout."""
    document = config.model_dump(mode="json", exclude_none=True)
    overrides = [*family_overrides(name), f'experiment.layout="{seeded_family_layout(name)}"']
    return validate_document(document, "", f"family {name}", overrides)


def levels(config: ExperimentConfig) -> tuple[str, ...]:
    """The value maps' levels: the learned one (``training.iterations``), then exact."""
    learned = (str(config.training.iterations),) if config.benchmark.learned else ()
    return (*learned, EXACT)


def needs_orders(config: ExperimentConfig) -> list[tuple[str, ...]]:
    """Every rotation of the needs' order (energy first, then ``world.needs``)."""
    names = config.world.need_names
    return [names[i:] + names[:i] for i in range(len(names))]


def candidates(config: ExperimentConfig) -> dict[str, dict[str, Any]]:
    """The tuned rule's candidates of a family's config: ``{row: fields}``.

    A candidate is a share of every need's capacity and an order of the needs; its
    row is ``priority@0.3`` (one need) or ``priority@0.3/water>energy`` (several).
    """
    if TUNED_RULE not in config.benchmark.rules:
        return {}
    rows: dict[str, dict[str, Any]] = {}
    extra = len(config.world.needs)
    for share in config.benchmark.tune_shares:
        for order in needs_orders(config):
            name = f"{TUNED_RULE}@{share:g}" + (f"/{'>'.join(order)}" if extra else "")
            fields: dict[str, Any] = {
                "agent.rule": TUNED_RULE,
                "agent.priority_low_energy": share,
            }
            if extra:
                fields["agent.priority_low_needs"] = (share,) * extra
                fields["agent.priority_order"] = order
            rows[name] = fields
    return rows


def skipped_rows(config: ExperimentConfig) -> dict[str, str]:
    """The rows (``RULE`` or ``RULE/LEVEL``) a family's config sits out, with why."""
    if JOINT not in config.benchmark.rules:
        return {}
    layout = load_layout(at_seed(config, config.experiment.seed).experiment.layout)
    why = joint_refusal(layout, config.world)
    if why is not None:
        return {JOINT: why}
    return {} if config.benchmark.joint_exact else {f"{JOINT}/{EXACT}": JOINT_TOO_COSTLY}


def family_sessions(config: ExperimentConfig) -> list[tuple[str, str, dict[str, Any]]]:
    """``(row, level, fields)`` of every session a family's config runs per world, in order."""
    skipped = skipped_rows(config)
    sessions = []
    for rule in config.benchmark.rules:
        for level in levels(config):
            if rule in skipped or f"{rule}/{level}" in skipped:
                continue
            sessions.append((rule, level, {"agent.rule": rule}))
    for row, fields in candidates(config).items():
        sessions += [(row, level, fields) for level in levels(config)]
    return sessions


def benchmark_cases(config: ExperimentConfig) -> list[tuple[str, dict[str, Any]]]:
    """Every case, in table order: ``(FAMILY/ROW/LEVEL, fields)``."""
    cases = []
    for name in config.benchmark.families:
        shared = family_config(config, name)
        base = _family_fields(name)
        for row, level, fields in family_sessions(shared):
            case = {**base, **fields, LEVEL: EXACT if level == EXACT else int(level)}
            cases.append((f"{name}/{row}/{level}", case))
    return cases


def _family_fields(name: str) -> dict[str, Any]:
    """A family's overrides as a case's fields (``section.field``: value)."""
    fields = dict(family(name).overrides)
    fields["experiment.layout"] = seeded_family_layout(name)
    return fields


def benchmark_sweep(config: ExperimentConfig) -> Sweep:
    """The benchmark as a sweep of listed cases (:func:`benchmark_cases`), seeds shared."""
    document = config.model_dump(mode="json", exclude_none=True)
    return sweep_of_cases(document, benchmark_cases(config), "benchmark")


def run_benchmark(
    config: ExperimentConfig, out: Path, run: EngineRun = DEFAULT_RUN
) -> BenchmarkSummary | None:
    """Run (or resume) the benchmark and write its results folder.

    Returns:
        The summary written to ``summary.json`` (None if stopped by ``limit``).
    """
    config = resolved(config)
    sweep = benchmark_sweep(config)
    with ResultsFolder(out, "benchmark", OUTPUTS) as folder:
        extra = {"sweep": sweep.grid(), "records": sweep.size}
        result = run.records("benchmark", config, sweep, folder, extra)
        if not result.finished:
            return None
        return _benchmark_folder(config, sweep, folder, run.invocation)


def benchmark_records(
    out: Path, sweep: Sweep, config: ExperimentConfig
) -> tuple[list[dict[str, list[dict[str, Any]]]], dict[str, str]]:
    """Per block of seeds, per family, per world ``{"simulation", "seed", "sessions"}``.

    A session row gains ``survived`` (1 when no need's depletion ended it).
    """
    records: dict[str, dict[int, dict[str, Any]]] = {
        name: {
            number: {"simulation": number, "seed": seed, "sessions": {}}
            for number, seed in config.experiment.seeds().items()
        }
        for name in config.benchmark.families
    }
    sums: dict[str, str] = {}
    for point in sweep.points:
        case = str(dict(point.values)[CASE])
        name, rest = case.split("/", 1)
        for record in read_records(out, sweep, point):
            session = dict(record["session"])
            session["survived"] = float(not session["depleted"])
            records[name][record["simulation"]]["sessions"][rest] = session
            sums[record["value_maps"]["set"]] = record["value_maps"]["sha256"]
    blocks: list[dict[str, list[dict[str, Any]]]] = [{} for _ in range(sweep.blocks)]
    count = config.experiment.simulations
    for name, by_number in records.items():
        for block, worlds in enumerate(in_blocks(list(by_number.values()), count)):
            blocks[block][name] = worlds
    return blocks, sums


def _benchmark_folder(
    config: ExperimentConfig, sweep: Sweep, folder: ResultsFolder, invocation: Invocation | None
) -> BenchmarkSummary:
    out = folder.path
    blocks, sums = benchmark_records(out, sweep, config)
    summary = summarise(config, blocks)
    provenance = provenance_of("benchmark", config, invocation, sums, extra={"records": sweep.size})
    provenance.layouts.update(inputs_of(layouts_of(sweep), ())[0])
    with final_writes(folder, OUTPUTS, config.to_toml(), summary):
        write_text_atomic(out / "simulations.csv", simulations_csv(config, blocks))
        write_text_atomic(out / "leaderboard.csv", leaderboard_csv(summary))
        write_text_atomic(out / "leaderboard.md", leaderboard_markdown(summary, config))
        write_text_atomic(out / PAIRED_CSV, paired_csv(_all_paired(summary)))
        leaderboard_png(summary, out / "leaderboard.png")
        write_provenance(out, provenance)
    return summary


def summarise(
    config: ExperimentConfig, blocks: list[dict[str, list[dict[str, Any]]]]
) -> BenchmarkSummary:
    """The leaderboard from the records of every family, block by block."""
    tables: list[dict[str, FamilyTable]] = [{} for _ in blocks]
    tuned: dict[str, dict[str, str]] = {}
    all_candidates: dict[str, dict[str, dict[str, Standing]]] = {}
    paired = {}
    run = config.experiment
    for name in config.benchmark.families:
        shared = family_config(config, name)
        sessions = family_sessions(shared)
        rows = {(row, level) for row, level, _ in sessions}
        tried = candidates(shared)
        standings = [
            {
                (row, level): _standing(
                    config, _sessions(records[name], row, level), name, row, level, b
                )
                for row, level in rows
            }
            for b, records in enumerate(blocks)
        ]
        chosen = _tuned(shared, standings[0], tried)
        if chosen:
            tuned[name] = chosen
            all_candidates[name] = {
                row: {level: standings[0][(row, level)] for level in levels(config)}
                for row in tried
            }
        for b in range(len(blocks)):
            table: dict[str, dict[str, Standing]] = {}
            for row, level, _ in sessions:
                if row in tried:
                    continue
                table.setdefault(row, {})[level] = standings[b][(row, level)]
            for level, row in chosen.items():
                table.setdefault(TUNED_ROW, {})[level] = standings[b][(row, level)]
            tables[b][name] = FamilyTable(
                family=name,
                simulations=len(blocks[b][name]),
                rows=table,
                skipped=skipped_rows(shared),
            )
        pairs = {
            (row, level): [_sessions(records[name], row, level) for records in blocks]
            for row, level, _ in sessions
            if row not in tried
        }
        for level, row in chosen.items():
            pairs[(TUNED_ROW, level)] = [_sessions(records[name], row, level) for records in blocks]
        stream = (PAIRED_STREAM, zlib.crc32(name.encode()))
        paired[name] = paired_rows(
            pairs, ATTENTION, run.seed, stream, run.bootstrap_resamples, BENCHMARK_MEASURES
        )
    return BenchmarkSummary(
        families=config.benchmark.families,
        hypotheses={name: family(name).hypothesis for name in config.benchmark.families},
        rules=config.benchmark.rules,
        levels=levels(config),
        tables=tables[0],
        replicate=tables[1] if len(tables) > 1 else None,
        paired=paired,
        tuned=tuned,
        candidates=all_candidates,
    )


def _sessions(records: list[dict[str, Any]], row: str, level: str) -> list[dict[str, Any]]:
    key = f"{row}/{level}"
    return [record["sessions"][key] for record in records]


def _tuned(
    config: ExperimentConfig,
    standings: dict[tuple[str, str], Standing],
    tried: dict[str, dict[str, Any]],
) -> dict[str, str]:
    """At each level, the candidate with the most sessions survived, deliveries, fewest steps."""
    if not tried:
        return {}

    def score(row: str, level: str) -> tuple[float, float, float]:
        standing = standings[(row, level)]
        values = [standing.estimate(name).value for name in ("survived", "deliveries", "steps")]
        survived, deliveries, steps = (-math.inf if v is None else v for v in values)
        return survived, deliveries, -steps

    return {level: max(tried, key=lambda row: score(row, level)) for level in levels(config)}


def _standing(
    config: ExperimentConfig,
    sessions: list[dict[str, Any]],
    name: str,
    row: str,
    level: str,
    block: int,
) -> Standing:
    """One row's measures on one block, each with its 95% bootstrap interval over worlds."""
    resamples = config.experiment.bootstrap_resamples
    estimates = {}
    for position, measure in enumerate(BENCHMARK_MEASURES):
        key = (BOOTSTRAP_STREAM, zlib.crc32(f"{name}/{row}/{level}".encode()), position, block)
        rng = np.random.default_rng(np.random.SeedSequence(config.experiment.seed, spawn_key=key))
        part = np.array([s[measure.numerator] for s in sessions], dtype=np.float64)
        if measure.denominator is not None:
            whole = np.array([s[measure.denominator] for s in sessions], dtype=np.float64)
            value = measure.scale * pooled_ratio(part, whole) if whole.sum() else None
            low, high = bootstrap_pooled_ratio(part, whole, rng, resamples)
            low, high = measure.scale * low, measure.scale * high
        else:
            value = float(part.mean()) if part.size else None
            low, high = bootstrap_interval(part, rng, resamples)
        estimates[measure.name] = Estimate(value=value, low=_finite(low), high=_finite(high))
    return Standing(simulations=len(sessions), **estimates)


def _finite(value: float) -> float | None:
    return None if math.isnan(value) else float(value)


def _all_paired(summary: BenchmarkSummary) -> list[Any]:
    """Every family's paired rows, each row named ``FAMILY/ROW``."""
    return [
        row.model_copy(update={"row": f"{name}/{row.row}"})
        for name, rows in summary.paired.items()
        for row in rows
    ]


SIMULATION_COLUMNS = (
    "family",
    "block",
    "simulation",
    "seed",
    "row",
    "level",
    "outcome",
    "depleted_need",
    "survived",
    "deliveries",
    "steps",
    "homeostatic_deviation",
    "collisions_mobj",
    "bumps_sobj",
)
"""The columns of ``simulations.csv``: a line per family, world, row and level."""


def simulations_csv(config: ExperimentConfig, blocks: list[dict[str, list[dict[str, Any]]]]) -> str:
    """``simulations.csv``: every session, block by block."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(SIMULATION_COLUMNS)
    for b, records in enumerate(blocks, start=1):
        for name, worlds in records.items():
            for world in worlds:
                for key, session in world["sessions"].items():
                    row, level = key.rsplit("/", 1)
                    cells = [session.get(column, "") for column in SIMULATION_COLUMNS[6:]]
                    writer.writerow(
                        [name, b, world["simulation"], world["seed"], row, level, *cells]
                    )
    return buffer.getvalue()


def leaderboard_csv(summary: BenchmarkSummary) -> str:
    """``leaderboard.csv``: a line per family, block, row, level and measure."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(("family", "block", "row", "level", "measure", "value", "low", "high", "n"))
    blocks = [summary.tables, *([summary.replicate] if summary.replicate else [])]
    for b, tables in enumerate(blocks, start=1):
        for name, table in tables.items():
            for row, by_level in table.rows.items():
                for level, standing in by_level.items():
                    for measure in BENCHMARK_MEASURES:
                        e = standing.estimate(measure.name)
                        numbers = [
                            "" if v is None else repr(round(v, 10))
                            for v in (e.value, e.low, e.high)
                        ]
                        writer.writerow(
                            [name, b, row, level, measure.name, *numbers, standing.simulations]
                        )
    return buffer.getvalue()


def print_benchmark(summary: BenchmarkSummary, config: ExperimentConfig, console: Console) -> None:
    """The leaderboard on the console: per family, its rows and their paired differences."""
    print_leaderboard(summary, console)


def read_benchmark(out: Path) -> BenchmarkSummary:
    """A finished benchmark's summary, read back."""
    return read_summary(out / "summary.json", BenchmarkSummary)


def families_overrides(families: str) -> list[str]:
    """``--families a,b`` as a ``benchmark.families`` override (every name checked)."""
    names = [name.strip() for name in families.split(",")]
    if not all(names):
        raise InputError(
            "--families", f"expected family names separated by commas, not {quoted(families)}"
        )
    for name in names:
        if name not in FAMILIES:
            raise InputError("--families", f"unknown family {name!r}{known_names(name, FAMILIES)}")
    return ["benchmark.families=[" + ", ".join(f'"{name}"' for name in names) + "]"]


def rules_overrides(rules: str) -> list[str]:
    """``--rules a,b`` as a ``benchmark.rules`` override (every name checked)."""
    return compare_rules_overrides(rules, "benchmark.rules")


BENCHMARK = register(
    Experiment(
        name="benchmark",
        short_help="Every rule on every world family: a leaderboard (SPEC 5.2).",
        help=(
            "Every world family (several needs, dense traffic, a far station) against every"
            " rule, learned and exact maps, on two blocks of seeds, each row paired with"
            " attention: leaderboard.md and leaderboard.png (SPEC 5.2)."
        ),
        run=run_benchmark,
        report=print_benchmark,
        read=read_benchmark,
        flags=(
            Flag(
                "families",
                "Families, separated by commas (default: every one).",
                families_overrides,
            ),
            Flag(
                "rules", "Rules, separated by commas (default: every known rule).", rules_overrides
            ),
        ),
        settings=("benchmark",),
        defaults=DEFAULTS,
    )
)
