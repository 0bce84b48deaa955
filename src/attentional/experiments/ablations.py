"""Ablations (SPEC 4.5): what each mechanism contributes, one change from the default at a time.

Every variant runs the default simulations at the last learned level and with
the exact value maps; each changes one thing: the two paper-literal switches
(random ties in avoid maps, the prediction filter on the Goto leaves only or on
none), commitment, the goals tree without Collision-Avoidance (the other goals'
weights unchanged), forward models that never learn or learn at random, a fixed
forward-model rate, and no pause before a Collect Obj+ retries. Four more
separate the Move primitive's filter from the Avoid MObj goal: the goal left
out (with the filter on every leaf, then on the Goto leaves only) and the
k-step ``avoid_mobj`` map (with the filter, then without it). The paper's
ratio of each row is against the default's exact run.

The experiment is a sweep of listed cases
(:func:`~attentional.engine.grid.sweep_of_cases`): one case per
variant and level, in the table's order, each the config fields it sets. It
runs on the sweep engine: every session is a job of its own, recorded as it
lands (``simulations/sim-POINT-SIM.json``, the case by its place in the
table), and the value maps are made once per
seed (the exact ones once) and shared by every variant. A variant that the
goals tree cannot carry out (a tree without Collision-Avoidance) is not run:
its rows say why.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console

from attentional.engine.folder import RECORDS, ResultsFolder, final_writes
from attentional.engine.grid import LEVEL, Sweep, sweep_of_cases
from attentional.engine.paired import PAIRED_CSV, Sessions, paired_csv, paired_rows
from attentional.engine.provenance import (
    PROVENANCE,
    provenance_of,
    write_provenance,
)
from attentional.engine.records import read_blocks
from attentional.engine.run import DEFAULT_RUN, EngineRun
from attentional.experiments.registry import Experiment, register
from attentional.io import write_text_atomic
from attentional.learning.files import EXACT
from attentional.sessions.config import ExperimentConfig
from attentional.sessions.metrics import bootstrap_pooled_ratio, pooled_ratio
from attentional.sessions.simulation import check_inputs, session_tree
from attentional.summaries.ablations import AblationRow, AblationsSummary
from attentional.summaries.files import read_summary
from attentional.summaries.paired import PairedRow
from attentional.viz.paired import markdown as paired_markdown
from attentional.viz.paired import print_paired
from attentional.viz.tables import Column, level_text, number, plural, print_rows

BOOTSTRAP_STREAM = 45
"""Spawn key of this experiment's bootstrap streams of the experiment seed."""

PAIRED_STREAM = 145
"""Spawn key of its paired differences' bootstrap streams."""

WITHOUT_GOALS = "experiment.without_goals"
"""The field of the goals a variant leaves out (added to those the config leaves out)."""


@dataclass(frozen=True)
class Variant:
    """One variant of the ablation table (a row per level).

    Attributes:
        name: How the table names it.
        fields: The config fields it changes, as ``section.field``; its
            ``experiment.without_goals`` are left out besides the config's own.
    """

    name: str
    fields: dict[str, Any] = field(default_factory=dict)


DEFAULT = "default"
AHEAD = 3
"""The horizon of the ablations' k-step ``avoid_mobj`` map (``training.avoid_mobj_horizon``)."""
VARIANTS = (
    Variant(DEFAULT),
    Variant("avoid_ties = random", {"agent.avoid_ties": "random"}),
    Variant("move_filter = goto", {"agent.move_filter": "goto"}),
    Variant("move_filter = none", {"agent.move_filter": "none"}),
    Variant("commitment = false", {"agent.commitment": False}),
    Variant("without Collision-Avoidance", {WITHOUT_GOALS: ["collision_avoidance"]}),
    Variant("fm_learning = none", {"agent.fm_learning": "none"}),
    Variant("fm_learning = random", {"agent.fm_learning": "random"}),
    Variant("fm_rate = fixed", {"agent.fm_rate": "fixed"}),
    Variant("collect_retry_steps = 0", {"agent.collect_retry_steps": 0}),
    Variant("without Avoid MObj", {WITHOUT_GOALS: ["avoid_mobj"]}),
    Variant(
        "move_filter = goto, without Avoid MObj",
        {"agent.move_filter": "goto", WITHOUT_GOALS: ["avoid_mobj"]},
    ),
    Variant(
        f"avoid_mobj_horizon = {AHEAD}",
        {"training.avoid_mobj_horizon": AHEAD, "agent.avoid_mobj_horizon": AHEAD},
    ),
    Variant(
        f"avoid_mobj_horizon = {AHEAD}, move_filter = none",
        {
            "training.avoid_mobj_horizon": AHEAD,
            "agent.avoid_mobj_horizon": AHEAD,
            "agent.move_filter": "none",
        },
    ),
)
"""The rows of SPEC 4.5, the default first; the last four separate the Move primitive's
filter from the Avoid MObj goal (the filter on the Goto leaves alone, or on none, with the
goal gone or with its k-step map)."""


def levels(config: ExperimentConfig) -> list[int | str]:
    """The last learned level and the exact one."""
    return [config.training.iterations, EXACT]


def case_name(variant: Variant, level: int | str) -> str:
    """The name of a variant's case at a level: ``NAME / learned`` or ``NAME / exact``.

    The learned level is not in the name, so that a folder of another training is
    refused naming ``training.iterations``, not the cases.
    """
    return f"{variant.name} / {EXACT if level == EXACT else 'learned'}"


def not_run(config: ExperimentConfig) -> dict[str, str]:
    """The variants that the config's goals tree cannot carry out, each with the reason.

    Raises:
        InputError: If the config's own goals tree (or ``experiment.without_goals``) is bad.
    """
    tree = session_tree(config)
    goals = config.experiment.goals
    name = f"the goals tree {goals}" if goals else "the shipped goals tree"
    if config.experiment.without_goals:
        name += " less experiment.without_goals"
    reasons: dict[str, str] = {}
    for variant in VARIANTS:
        kept = tree
        for goal in variant.fields.get(WITHOUT_GOALS, ()):
            if goal in config.experiment.without_goals:
                reasons[variant.name] = f"experiment.without_goals leaves {goal!r} out of every row"
                break
            try:
                kept = kept.without(goal)
            except ValueError as error:
                reasons[variant.name] = f"not possible with {name}: {error}"
                break
    return reasons


def case_fields(config: ExperimentConfig, variant: Variant, level: int | str) -> dict[str, Any]:
    """The fields of a variant's case at a level (the goals it leaves out added to the config's)."""
    fields = dict(variant.fields)
    if WITHOUT_GOALS in fields:
        fields[WITHOUT_GOALS] = [*config.experiment.without_goals, *fields[WITHOUT_GOALS]]
    return {**fields, LEVEL: level}


def ablations_sweep(config: ExperimentConfig) -> tuple[Sweep, dict[str, str]]:
    """The ablations as a sweep of cases, and the variants left out of it with the reason.

    Simulation ``i`` of every case has seed ``experiment.seed + i`` (and, in a second
    block, ``experiment.replicate_seed + i``): the same worlds and value maps for every
    variant, so that rows compare pair by pair.

    Raises:
        InputError: If the config's layout or goals tree is bad.
    """
    skipped = not_run(config)
    cases = [
        (case_name(variant, level), case_fields(config, variant, level))
        for variant in VARIANTS
        if variant.name not in skipped
        for level in levels(config)
    ]
    document = config.model_dump(mode="json", exclude_none=True)
    return sweep_of_cases(document, cases, "ablations"), skipped


def ablation_sessions(out: Path, sweep: Sweep) -> tuple[dict[str, Sessions], dict[str, str]]:
    """Each case's session rows, block by block in simulation order; the maps' checksums."""
    sessions: dict[str, Sessions] = {}
    sums: dict[str, str] = {}
    for (name, _), point in zip(sweep.cases, sweep.points, strict=True):
        blocks = read_blocks(out, sweep, point)
        sessions[name] = [[record["session"] for record in block] for block in blocks]
        for record in (record for block in blocks for record in block):
            sums[record["value_maps"]["set"]] = record["value_maps"]["sha256"]
    return sessions, sums


def paired(config: ExperimentConfig, sessions: dict[str, Sessions]) -> tuple[PairedRow, ...]:
    """Each variant's paired differences from the default at its level, block by block."""
    table = {
        (variant.name, str(level)): sessions[case_name(variant, level)]
        for variant in VARIANTS
        for level in levels(config)
        if case_name(variant, level) in sessions
    }
    run = config.experiment
    return paired_rows(table, DEFAULT, run.seed, PAIRED_STREAM, run.bootstrap_resamples)


COLUMNS = (
    "variant",
    "level",
    "ratio",
    "ratio_ci_low",
    "ratio_ci_high",
    "n",
    "deliveries",
    "depleted",
    "switching_success",
    "handovers_per_recharge",
    "collisions_per_1000_steps",
    "bumps_sobj",
    "touches_minus",
    "steps",
    "ratio_steps",
    "ratio_steps_ci_low",
    "ratio_steps_ci_high",
    "steps_per_delivery",
    "dodging_steps",
    "stays_with_move",
)
"""The columns of the ablation table (means per simulation where not said otherwise)."""


def summarise(
    config: ExperimentConfig,
    sessions: dict[str, list[dict[str, Any]]],
    skipped: dict[str, str] | None = None,
    block: int = 0,
) -> list[AblationRow]:
    """One row per variant and level (SPEC 4.5), on one block of seeds.

    Args:
        config: The experiment.
        sessions: Each case's session rows of the block, in simulation order.
        skipped: The variants not run, with the reason (:func:`not_run`): their rows
            have no numbers, ``n`` 0 and the reason under ``not_run``.
        block: The block (0: the first; its intervals' streams are those of one block).
    """
    skipped = skipped or {}
    reference = sessions[case_name(VARIANTS[0], EXACT)]
    table = []
    for position, (variant, level) in enumerate((v, lv) for v in VARIANTS for lv in levels(config)):
        if variant.name in skipped:
            row: dict[str, Any] = dict.fromkeys(COLUMNS)
            row.update(variant=variant.name, level=str(level), n=0)
            table.append(AblationRow(**row, not_run=skipped[variant.name]))
            continue
        rows = sessions[case_name(variant, level)]
        # Each row has its own streams: a row not run changes no other row's interval.
        # A second block's streams end in its number (the first block's are as before).
        moves, steps_of = (
            ((position, 0, block), (position, 1, block))
            if block
            else (
                (position,),
                (position, 1),
            )
        )
        in_moves = _ratio(config, moves, reference, rows, "mean_recharge_cycle_length")
        in_steps = _ratio(config, steps_of, reference, rows, "mean_recharge_cycle_steps")
        (ratio, low, high, n), (ratio_steps, steps_low, steps_high, _) = in_moves, in_steps
        steps = sum(r["steps"] for r in rows)
        deliveries = sum(r["deliveries"] for r in rows)
        recharges = sum(r["recharges"] for r in rows)
        table.append(
            AblationRow(
                variant=variant.name,
                level=str(level),
                ratio=ratio,
                ratio_ci_low=low,
                ratio_ci_high=high,
                n=n,
                deliveries=float(np.mean([r["deliveries"] for r in rows])),
                depleted=float(np.mean([r["depleted"] for r in rows])),
                switching_success=float(np.mean([r["switch_success"] for r in rows])),
                handovers_per_recharge=sum(r["handovers"] for r in rows) / recharges
                if recharges
                else None,
                collisions_per_1000_steps=1000.0 * sum(r["collisions_mobj"] for r in rows) / steps,
                bumps_sobj=float(np.mean([r["bumps_sobj"] for r in rows])),
                touches_minus=float(np.mean([r["touches_minus"] for r in rows])),
                steps=float(np.mean([r["steps"] for r in rows])),
                ratio_steps=ratio_steps,
                ratio_steps_ci_low=steps_low,
                ratio_steps_ci_high=steps_high,
                steps_per_delivery=steps / deliveries if deliveries else None,
                dodging_steps=float(np.mean([r["dodging_steps"] for r in rows])),
                stays_with_move=float(np.mean([r["stays_with_move"] for r in rows])),
            )
        )
    return table


def _ratio(
    config: ExperimentConfig,
    stream: tuple[int, ...],
    reference: list[dict[str, Any]],
    rows: list[dict[str, Any]],
    key: str,
) -> tuple[float | None, float | None, float | None, int]:
    """A row's pooled ratio of the sessions' ``key``, its interval and its ``n``.

    Over the simulations with a recharge cycle in both runs: the default's exact one
    (``reference``) and this row's; the interval drawn from the ``stream`` of this
    experiment's :data:`BOOTSTRAP_STREAM` (the row's place, then 1 for the ratio in steps).
    """
    spawn_key = (BOOTSTRAP_STREAM, *stream)
    rng = np.random.default_rng(np.random.SeedSequence(config.experiment.seed, spawn_key=spawn_key))
    pairs = np.array(
        [
            (best[key], row[key])
            for best, row in zip(reference, rows, strict=True)
            if best[key] is not None and row[key] is not None
        ],
        dtype=np.float64,
    ).reshape(-1, 2)
    best, mine = pairs[:, 0], pairs[:, 1]
    low, high = bootstrap_pooled_ratio(best, mine, rng, config.experiment.bootstrap_resamples)
    ratio = pooled_ratio(best, mine) if len(mine) else None
    return ratio, None if np.isnan(low) else low, None if np.isnan(high) else high, len(mine)


def csv_table(table: Sequence[AblationRow]) -> str:
    """The ablation table as CSV (a row not run: its variant and level, ``n`` 0, no numbers)."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=COLUMNS, lineterminator="\n")
    writer.writeheader()
    for row in table:
        cells = row.model_dump(include=set(COLUMNS))
        writer.writerow({k: "" if cells[k] is None else _cell(cells[k]) for k in COLUMNS})
    return buffer.getvalue()


def _cell(value: Any) -> Any:
    return repr(round(value, 10)) if isinstance(value, float) else value


def markdown_table(table: Sequence[AblationRow]) -> str:
    """The ablation table as Markdown (a row not run says why)."""
    lines = [
        "| variant | level | ratio | 95% CI | n | deliveries | depleted | switching"
        " | handovers / recharge | coll / 1000 steps | SObj bumps | Obj- touches | steps"
        " | ratio in steps (95% CI) | steps / delivery | dodging steps | stays, move open |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in table:
        if r.not_run is not None:
            why = f"| {r.variant} | {r.level} | not run: {r.not_run} |"
            lines.append(why + " |" * 14)  # the fourteen columns after the ratio, empty
            continue
        interval = _interval(r.ratio_ci_low, r.ratio_ci_high)
        steps_interval = _interval(r.ratio_steps_ci_low, r.ratio_steps_ci_high)
        lines.append(
            f"| {r.variant} | {r.level} | {number(r.ratio)} | {interval} | {r.n}"
            f" | {number(r.deliveries, 2)} | {number(r.depleted, 2)}"
            f" | {number(r.switching_success, 2)} | {number(r.handovers_per_recharge, 2)}"
            f" | {number(r.collisions_per_1000_steps, 2)} | {number(r.bumps_sobj, 2)}"
            f" | {number(r.touches_minus, 2)} | {number(r.steps, 0)}"
            f" | {number(r.ratio_steps)} ({steps_interval}) | {number(r.steps_per_delivery, 1)}"
            f" | {number(r.dodging_steps, 1)} | {number(r.stays_with_move, 1)} |"
        )
    return "\n".join(lines) + "\n"


def _interval(low: float | None, high: float | None) -> str:
    return f"{low:.3f}-{high:.3f}" if low is not None and high is not None else "-"


OUTPUTS = (
    "config.toml",
    "summary.json",
    "ablations.csv",
    "ablations.md",
    PAIRED_CSV,
    PROVENANCE,
    RECORDS,
)
"""What the ablations write into their results folder."""


def run_ablations(
    config: ExperimentConfig,
    out: Path,
    run: EngineRun = DEFAULT_RUN,
) -> AblationsSummary | None:
    """Run (or resume) the ablations of SPEC 4.5 and write their folder.

    The sessions run on the sweep engine (:mod:`~attentional.engine`),
    each recorded as it lands. The folder is held for the whole run: a second run
    into it is refused.

    Args:
        config: The experiment (its own settings are the default row's).
        out: The results folder.
        run: Where and how the sessions run (workers, backend, progress, ``limit``).

    Returns:
        The summary written to ``summary.json``, its rows those of ``ablations.csv``
        (None if stopped by ``limit``).

    Raises:
        InputError: For a bad layout or goals tree, or a folder of another run.
    """
    check_inputs(config)
    sweep, skipped = ablations_sweep(config)
    grid = {"sweep": sweep.grid()}
    with ResultsFolder(out, "ablations", OUTPUTS) as folder:
        result = run.records("ablations", config, sweep, folder, grid)
        if not result.finished:
            return None
        sessions, sums = ablation_sessions(out, sweep)
        tables = [
            summarise(config, {name: blocks[b] for name, blocks in sessions.items()}, skipped, b)
            for b in range(sweep.blocks)
        ]
        summary = AblationsSummary(
            simulations=config.experiment.simulations,
            ablations=tuple(tables[0]),
            replicate=tuple(tables[1]) if len(tables) > 1 else None,
            paired=paired(config, sessions),
        )
        with final_writes(folder, OUTPUTS, config.to_toml(), summary):
            write_provenance(
                out, provenance_of("ablations", config, run.invocation, sums, extra=grid)
            )
            write_text_atomic(out / "ablations.csv", csv_table(tables[0]))
            write_text_atomic(out / "ablations.md", ablations_markdown(summary, config))
            write_text_atomic(out / PAIRED_CSV, paired_csv(summary.paired))
    return summary


def ablations_markdown(summary: AblationsSummary, config: ExperimentConfig) -> str:
    """``ablations.md``: the table of each block of seeds, then the paired differences."""
    text = markdown_table(summary.ablations)
    if summary.replicate is not None:
        seeds = _seeds_text(config, 1)
        text += f"\nThe same on the second block of seeds ({seeds}):\n\n"
        text += markdown_table(summary.replicate)
    title = "\nPaired differences from the default at the same level (same seeds):"
    return text + paired_markdown(summary.paired, title, "variant")


def _seeds_text(config: ExperimentConfig, block: int) -> str:
    seeds = config.experiment.blocks()[block]
    return f"seeds {seeds[0]} to {seeds[-1]}"


def print_ablations(summary: AblationsSummary, config: ExperimentConfig, console: Console) -> None:
    """The console's table of the ablations: one change from the default a row.

    It fits :data:`~attentional.viz.tables.MAX_WIDTH` columns, in two parts
    when it must (``ablations.md`` has it whole).
    """
    headers = {
        "variant": "variant",
        "level": "level",
        "ratio": "ratio",
        "ratio_steps": "in steps",
        "n": "n",
        "deliveries": "deliv.",
        "depleted": "depleted",
        "switching_success": "switching",
        "handovers_per_recharge": "handovers/rech.",
        "collisions_per_1000_steps": "coll/1k",
        "bumps_sobj": "SObj",
        "touches_minus": "Obj-",
        "steps": "steps",
        "steps_per_delivery": "steps/deliv.",
        "dodging_steps": "dodging",
        "stays_with_move": "stays",
    }
    digits = {  # decimals shown; 2 for the others
        "ratio": 3,
        "ratio_steps": 3,
        "steps": 0,
        "steps_per_delivery": 1,
        "dodging_steps": 1,
        "stays_with_move": 1,
    }
    columns = [
        Column(heading, justify="left" if key == "variant" else "right")
        for key, heading in headers.items()
    ]
    blocks = [summary.ablations] + ([summary.replicate] if summary.replicate else [])
    for block, table in enumerate(blocks):
        title = f"Ablations: {plural(summary.simulations, 'simulation')}"
        if len(blocks) > 1:
            title += f", {_seeds_text(config, block)}"
        print_rows(console, title, columns, _console_rows(table, headers, digits), keys=2)
    title = "Paired differences from the default (same seeds)"
    print_paired(console, summary.paired, title, "variant")
    skipped = {row.variant: row.not_run for row in summary.ablations if row.not_run is not None}
    for variant, why in skipped.items():
        console.print(f"variant {variant} not run: {why}")
    console.print(
        "ratio: against the default's exact run, in moves; in steps: the same with every step"
        " counted (waiting and docking too); dodging: steps an avoid goal held the motor;"
        f" stays: with a move open; columns of {len(COLUMNS)} in ablations.csv."
    )


def _console_rows(
    table: Sequence[AblationRow], headers: dict[str, str], digits: dict[str, int]
) -> list[list[str]]:
    rows = []
    for row in table:
        values = row.model_dump(include=set(headers))
        cells = []
        for key in headers:
            value = values[key]
            if key in ("variant", "level", "n"):
                cells.append(level_text(value) if key == "level" else str(value))
            elif not row.is_run:
                cells.append("not run" if key == "ratio" else "-")
            else:
                cells.append(number(value, digits.get(key, 2)))
        rows.append(cells)
    return rows


ABLATIONS = register(
    Experiment(
        name="ablations",
        short_help="What each mechanism contributes: one change a row.",
        help="What each mechanism contributes: one change from the default per row (SPEC 4.5).",
        run=run_ablations,
        report=print_ablations,
        read=lambda out: read_summary(out / "summary.json", AblationsSummary),
    )
)
