"""The files of the comparison of rules (SPEC 5.1): its table, per-simulation rows and plot.

``summary.json`` and ``compare.csv`` hold, per study, rule and level, each
measure with its 95% bootstrap interval (resampling simulations); ``compare.md``
is the same table in Markdown, ``simulations.csv`` a row per study, simulation,
rule and level, ``compare.png`` the main measures with their intervals.
Decision times are wall-clock and go to ``timing.csv`` and ``timing.md`` only.
"""

from __future__ import annotations

import csv
import io
import math
import zlib
from pathlib import Path
from typing import Any

import numpy as np

from attentional.engine.paired import PAIRED_CSV, paired_csv, paired_rows
from attentional.experiments.compare_plan import (
    PPO,
    STUDIES,
    TRAINED,
    TUNED_ROW,
    compared_rules,
    map_levels,
    session_key,
    skipped_rules,
    study_levels,
    study_sessions,
    tuning_candidates,
)
from attentional.io import write_text_atomic
from attentional.learning.files import EXACT
from attentional.learning.joint import JOINT, separate_budget
from attentional.sessions.config import ExperimentConfig
from attentional.sessions.metrics import (
    bootstrap_interval,
    bootstrap_pooled_ratio,
    pooled_ratio,
)
from attentional.sessions.session import SUMMARY_KEYS
from attentional.summaries.compare import (
    CompareSummary,
    DecisionTiming,
    Estimate,
    RuleMeasures,
    Study,
)
from attentional.summaries.paired import PairedRow
from attentional.viz.paired import markdown as paired_markdown
from attentional.viz.tables import number, plural
from attentional.world.layout import load_layout

STUDY_TITLES = {
    "default": "default simulations",
    "scaled": "reward-scale mismatch: {name} x {scale:g}, exact maps",
    "route_changes": "moving objects change routes ({changes} per object), exact maps",
    "generated": "generated layouts, exact maps",
}

COLUMNS: tuple[tuple[str, str], ...] = (
    ("full_sessions", "full sessions"),
    ("deliveries", "deliveries"),
    ("depleted", "depleted"),
    ("collisions_per_1000_steps", "MObj coll./1000 steps"),
    ("bumps_sobj", "SObj bumps"),
    ("touches_minus", "Obj- touches"),
    ("mean_recharge_cycle_length", "recharge cycle"),
    ("steps", "steps"),
    ("mean_recharge_cycle_steps", "recharge cycle, steps"),
    ("steps_per_delivery", "steps / delivery"),
    ("dodging_steps", "dodging steps"),
    ("stays_with_move", "stays, move open"),
)
"""The measures of SPEC 5.1 (decision time apart) and those that see time, with their
table headings."""

POOLED = {
    "collisions_per_1000_steps": ("collisions_mobj", "steps", 1000.0),
    "steps_per_delivery": ("steps", "deliveries", 1.0),
}
"""The measures pooled over every session: ``(numerator, denominator, scale)``."""

BOOTSTRAP_STREAM = 51
"""Spawn key of the comparison's bootstrap streams of the experiment seed."""

PAIRED_STREAM = 151
"""Spawn key of the paired differences' bootstrap streams (then the study's place)."""

ATTENTION = "attention"
"""The reference rule of the paired differences, when it is compared."""

CSV_COLUMNS = (
    "study",
    "simulation",
    "seed",
    "rule",
    "level",
    "moving_objects",
    "outcome",
    *SUMMARY_KEYS,
    "cycles",
    "recharge_cycles",
    "mean_recharge_cycle_length",
    "mean_recharge_cycle_steps",
    "steps_per_delivery",
    "dodging_steps",
    "stays_with_move",
    "stays_boxed_in",
)
"""The columns of ``simulations.csv``."""


def _rows(records: list[dict[str, Any]], study: str, rule: str, level: str) -> list[dict[str, Any]]:
    key = session_key(study, rule, level)
    return [record["sessions"][key] for record in records]


def _stream(
    config: ExperimentConfig, study: str, rule: str, level: str, column: int, block: int = 0
) -> Any:
    # Each interval has its own stream: adding a rule, a study or a level changes no other one.
    key = (BOOTSTRAP_STREAM, STUDIES.index(study), zlib.crc32(rule.encode()), int(level == EXACT))
    spawn = (*key, column) if block == 0 else (*key, column, block)
    return np.random.default_rng(np.random.SeedSequence(config.experiment.seed, spawn_key=spawn))


def _measure(
    config: ExperimentConfig,
    rows: list[dict[str, Any]],
    study: str,
    rule: str,
    level: str,
    block: int = 0,
) -> RuleMeasures:
    """Every measure of one study, rule and level, with its interval."""
    resamples = config.experiment.bootstrap_resamples
    commands = config.world.transport_commands
    per_simulation: dict[str, list[float]] = {
        "full_sessions": [float(r["deliveries"] >= commands and not r["depleted"]) for r in rows],
        "deliveries": [float(r["deliveries"]) for r in rows],
        "depleted": [float(r["depleted"]) for r in rows],
        "bumps_sobj": [float(r["bumps_sobj"]) for r in rows],
        "touches_minus": [float(r["touches_minus"]) for r in rows],
        "mean_recharge_cycle_length": [
            float(r["mean_recharge_cycle_length"])
            for r in rows
            if r["mean_recharge_cycle_length"] is not None
        ],
        "steps": [float(r["steps"]) for r in rows],
        "mean_recharge_cycle_steps": [
            float(r["mean_recharge_cycle_steps"])
            for r in rows
            if r["mean_recharge_cycle_steps"] is not None
        ],
        "dodging_steps": [float(r["dodging_steps"]) for r in rows],
        "stays_with_move": [float(r["stays_with_move"]) for r in rows],
    }
    estimates: dict[str, Estimate] = {}
    for position, (name, _) in enumerate(COLUMNS):
        rng = _stream(config, study, rule, level, position, block)
        if name in POOLED:
            numerator, denominator, scale = POOLED[name]
            part = np.array([r[numerator] for r in rows], dtype=np.float64)
            whole = np.array([r[denominator] for r in rows], dtype=np.float64)
            # Pooled over every session (resampled whole).
            value = scale * pooled_ratio(part, whole) if whole.sum() else None
            low, high = bootstrap_pooled_ratio(part, whole, rng, resamples)
            low, high = scale * low, scale * high
        else:
            values = np.array(per_simulation[name])
            value = float(values.mean()) if values.size else None
            low, high = bootstrap_interval(values, rng, resamples)
        estimates[name] = Estimate(value=value, low=_finite(low), high=_finite(high))
    return RuleMeasures(
        simulations=len(rows),
        with_recharge_cycle=len(per_simulation["mean_recharge_cycle_length"]),
        **estimates,
    )


def summarise(
    config: ExperimentConfig,
    blocks: list[dict[str, list[dict[str, Any]]]],
    skipped: dict[str, str],
) -> CompareSummary:
    """The numbers of SPEC 5.1 from the simulation records of every study that ran.

    Args:
        config: The comparison.
        blocks: Per block of seeds, per study, its simulations
            (:func:`~attentional.experiments.compare.compare_records`).
        skipped: The studies switched off, with why.
    """
    per_block = [_studies(config, records, block) for block, records in enumerate(blocks)]
    rules = compared_rules(config)
    studies = per_block[0]
    tuned = _tuned(config, studies)
    return CompareSummary(
        layout=config.experiment.layout,
        rules=rules,
        studies=studies,
        skipped=skipped,
        joint_updates=_joint_updates(config, studies) if JOINT in rules else {},
        replicate=per_block[1] if len(per_block) > 1 else None,
        paired=_paired(config, blocks, tuned),
        tuned=tuned,
    )


def _tuned(config: ExperimentConfig, studies: dict[str, Study]) -> dict[str, str]:
    """At each level of the default study, the tuned rule's best candidate on the first block.

    Best: the most full sessions, then the fewest steps (then the first listed).
    """
    candidates = tuning_candidates(config)
    if not candidates or "default" not in studies:
        return {}
    rules = studies["default"].rules

    def score(row: str, level: str) -> tuple[float, float]:
        measures = rules[row][level]
        full = measures.full_sessions.value
        steps = measures.steps.value
        return (full if full is not None else -1.0, -(steps if steps is not None else math.inf))

    return {
        level: max(candidates, key=lambda row: score(row, level))
        for level in map_levels(config, "default")
    }


def reference_rule(config: ExperimentConfig) -> str:
    """The rule every other is paired with: attention when compared, else the first."""
    rules = compared_rules(config)
    return ATTENTION if ATTENTION in rules else rules[0]


def _paired(
    config: ExperimentConfig,
    blocks: list[dict[str, list[dict[str, Any]]]],
    tuned: dict[str, str],
) -> dict[str, tuple[PairedRow, ...]]:
    """Per study, each rule's paired differences from the reference rule at its level.

    The tuned rule's candidates are left out; the one chosen at a level is the row
    :data:`TUNED_ROW` (chosen on the first block: that block favours it).
    """
    paired = {}
    run = config.experiment
    candidates = tuning_candidates(config)
    for study in blocks[0]:
        table = {
            (rule, level): [_rows(records[study], study, rule, level) for records in blocks]
            for rule, level in study_sessions(config, study)
            if rule not in candidates
        }
        if study == "default":
            for level, row in tuned.items():
                table[(TUNED_ROW, level)] = [
                    _rows(records[study], study, row, level) for records in blocks
                ]
        stream = (PAIRED_STREAM, STUDIES.index(study))
        rows = paired_rows(table, reference_rule(config), run.seed, stream, run.bootstrap_resamples)
        if rows:
            paired[study] = rows
    return paired


def _studies(
    config: ExperimentConfig, records: dict[str, list[dict[str, Any]]], block: int
) -> dict[str, Study]:
    studies: dict[str, Study] = {}
    for study in STUDIES:
        if study not in records:
            continue
        studies[study] = Study(
            title=_title(config, study),
            simulations=len(records[study]),
            levels=tuple(study_levels(config, study)),
            rules=_measures(config, records[study], study, block),
            skipped_rules=skipped_rules(config, study),
        )
    return studies


def _joint_updates(config: ExperimentConfig, studies: dict[str, Study]) -> dict[str, int]:
    """``{level: updates}`` of the joint table at the learned levels of the studies."""
    learned = {level for entry in studies.values() for level in entry.levels if level.isdigit()}
    if not learned:
        return {}
    layout = load_layout(config.experiment.layout)  # the learned levels are the default study's
    return {
        level: separate_budget(layout, int(level), config.world)
        for level in sorted(learned, key=int)
    }


def _measures(
    config: ExperimentConfig, records: list[dict[str, Any]], study: str, block: int = 0
) -> dict[str, dict[str, RuleMeasures]]:
    """``{rule: {level: measures}}`` of the sessions a study ran on one block of seeds."""
    measures: dict[str, dict[str, RuleMeasures]] = {}
    for rule, level in study_sessions(config, study):
        rows = _rows(records, study, rule, level)
        measures.setdefault(rule, {})[level] = _measure(config, rows, study, rule, level, block)
    return measures


def _title(config: ExperimentConfig, study: str) -> str:
    return STUDY_TITLES[study].format(
        name=config.compare.scaled_value_map,
        scale=config.compare.value_map_scale,
        changes=config.compare.route_changes,
    )


def write_report(
    config: ExperimentConfig,
    records: dict[str, list[dict[str, Any]]],
    summary: CompareSummary,
    out: Path,
) -> None:
    """``simulations.csv``, ``compare.csv``, ``compare.md`` and ``compare.png``.

    ``summary.json`` is the results folder's to write, last (:func:`final_writes`).
    """
    rows = []
    for study in summary.studies:
        for record in records[study]:
            for rule, level in study_sessions(config, study):
                row = record["sessions"][session_key(study, rule, level)]
                rows.append(
                    {
                        "study": study,
                        "simulation": record["simulation"],
                        "seed": record["seed"],
                        "rule": rule,
                        "level": level,
                        **row,
                    }
                )
    write_text_atomic(out / "simulations.csv", _csv(CSV_COLUMNS, rows))
    write_text_atomic(out / "compare.csv", _csv(*_table_rows(summary)))
    write_text_atomic(out / "compare.md", markdown(summary))
    write_text_atomic(
        out / PAIRED_CSV,
        paired_csv([row for rows in summary.paired.values() for row in rows]),
    )
    plot(summary, out / "compare.png")


def _table_rows(summary: CompareSummary) -> tuple[tuple[str, ...], list[dict[str, Any]]]:
    names = ["study", "rule", "level", "simulations", "with_recharge_cycle"]
    for name, _ in COLUMNS:
        names += [name, f"{name}_low", f"{name}_high"]
    names.append("not_run")
    rows = []
    for study, entry in _in_order(summary):
        for rule in summary.rules:
            if rule not in entry.rules:
                why = entry.skipped_rules[rule]
                rows.append({"study": study, "rule": rule, "level": "", "not_run": why})
                continue
            for level in _levels_of(entry, rule):
                row: dict[str, Any] = {"study": study, "rule": rule, "level": level}
                measures = entry.rules[rule][level]
                row["simulations"] = measures.simulations
                row["with_recharge_cycle"] = measures.with_recharge_cycle
                for name, _ in COLUMNS:
                    cell = measures.estimate(name)
                    row[name], row[f"{name}_low"] = cell.value, cell.low
                    row[f"{name}_high"] = cell.high
                rows.append(row)
    return tuple(names), rows


def digits_of(name: str) -> int:
    """Decimals shown for a measure."""
    ones = ("mean_recharge_cycle_steps", "steps_per_delivery", "dodging_steps", "stays_with_move")
    digits = {"full_sessions": 2, "depleted": 2, "mean_recharge_cycle_length": 1, "steps": 0}
    return digits.get(name, 1 if name in ones else 2)


def cell_text(cell: Estimate, name: str) -> str:
    """A measure and its interval as ``value (low-high)``."""
    digits = digits_of(name)
    text = number(cell.value, digits)
    if cell.low is not None:
        text += f" ({number(cell.low, digits)}-{number(cell.high, digits)})"
    return text


def _in_order(
    summary: CompareSummary, studies: dict[str, Study] | None = None
) -> list[tuple[str, Study]]:
    """The studies of a summary in table order (a summary read from JSON has sorted keys)."""
    studies = summary.studies if studies is None else studies
    return [(study, studies[study]) for study in STUDIES if study in studies]


def _levels_of(entry: Study, rule: str) -> list[str]:
    """The levels of a rule that ran in a study, in the study's order."""
    return [level for level in entry.levels if level in entry.rules[rule]]


def level_label(level: str) -> str:
    """``1M``, ``250K``, ``exact`` or ``trained``."""
    if not level.isdigit():
        return level
    count = int(level)
    return f"{count // 1000}K" if count < 1_000_000 else f"{count / 1e6:g}M"


def maps_label(summary: CompareSummary, rule: str, level: str) -> str:
    """A row's ``maps`` cell: its level, or for ``joint`` its own table's updates (``11M``)."""
    if rule == JOINT and level in summary.joint_updates:
        return level_label(str(summary.joint_updates[level]))
    return level_label(level)


_RECHARGE_CYCLE = [name for name, _ in COLUMNS].index("mean_recharge_cycle_length")
"""The place of the recharge-cycle column, whose cells also say how many sessions had one."""


def markdown(summary: CompareSummary) -> str:
    """The comparison as Markdown: one table per study, 95% intervals in brackets."""
    lines = [f"# Arbitration rules compared (layout {summary.layout} unless said)", ""]
    lines += _study_tables(summary, summary.studies, "")
    if summary.tuned:
        lines += _tuning_table(summary)
    if summary.replicate is not None:
        lines += _study_tables(summary, summary.replicate, ", the second block of seeds")
    for study in (study for study in STUDIES if study in summary.paired):
        title = f"## {summary.studies[study].title}: paired differences (same seeds)"
        lines += [paired_markdown(summary.paired[study], title, "rule", level_heading="maps")]
    for study, why in summary.skipped.items():
        lines.append(f"Study {study} skipped: {why}.")
    lines += [
        "",
        "Values are means over simulations (shares for full sessions and depleted;"
        " collisions and steps per delivery pooled over all sessions); 95% bootstrap"
        " intervals in brackets; recharge cycle: mean length in moves over the n"
        " simulations that have one, and in steps (waiting and docking included);"
        " dodging steps: steps an avoid goal held the motor; stays, move open: steps the"
        " robot stayed though a move was open. Paired differences: a rule less the"
        " reference rule over the same seeds, with a 95% bootstrap interval over seeds;"
        " shown: both blocks' intervals exclude 0 with the same sign.",
        "",
    ]
    if JOINT in summary.rules:
        lines += [
            "joint at a learned level: its maps column gives the updates of its one table,"
            " the separate maps' total number of updates (the level times the number of"
            " value maps); exact: its exact table.",
            "",
        ]
    return "\n".join(lines)


def _tuning_table(summary: CompareSummary) -> list[str]:
    """The tuned rule's candidates on the first block, each level's choice marked."""
    entry = summary.studies["default"]
    lines = [
        "## Tuning the baseline on the first block of seeds",
        "",
        "Chosen at each level: the most full sessions, then the fewest steps; the"
        f" paired differences call it '{TUNED_ROW}'.",
        "",
    ]
    heads = ["row", "maps", *(label for _, label in COLUMNS), "tuned"]
    lines += ["| " + " | ".join(heads) + " |", "|" + "---|" * len(heads)]
    for rule, levels in entry.rules.items():
        if rule in summary.rules:
            continue
        for level, measures in levels.items():
            cells = [cell_text(measures.estimate(name), name) for name, _ in COLUMNS]
            chosen = "chosen" if summary.tuned.get(level) == rule else ""
            label = maps_label(summary, rule, level)
            lines.append("| " + " | ".join([rule, label, *cells, chosen]) + " |")
    return [*lines, ""]


def _study_tables(summary: CompareSummary, studies: dict[str, Study], block: str) -> list[str]:
    """The Markdown lines of one block's tables, a table per study."""
    lines = []
    for _, entry in _in_order(summary, studies):
        lines += [f"## {entry.title} ({plural(entry.simulations, 'simulation')}{block})", ""]
        heads = ["rule", "maps", *(label for _, label in COLUMNS)]
        lines.append("| " + " | ".join(heads) + " |")
        lines.append("|" + "---|" * len(heads))
        for rule in summary.rules:
            if rule not in entry.rules:
                why = entry.skipped_rules[rule]
                lines.append(f"| {rule} | - | not run: {why} |" + " |" * (len(COLUMNS) - 1))
                continue
            for level in _levels_of(entry, rule):
                measures = entry.rules[rule][level]
                cells = [cell_text(measures.estimate(name), name) for name, _ in COLUMNS]
                cells[_RECHARGE_CYCLE] += f" n={measures.with_recharge_cycle}"
                label = maps_label(summary, rule, level)
                lines.append("| " + " | ".join([rule, label, *cells]) + " |")
        lines.append("")
    return lines


def plot(summary: CompareSummary, path: Path) -> None:
    """Full sessions, deliveries, depleted share and collisions per rule, with intervals.

    One bar per study and value-map level; ``ppo``'s one level stands in its exact bars.
    """
    from attentional.viz.plots import rule_comparison

    series = [
        (study, level)
        for study, entry in _in_order(summary)
        for level in entry.levels
        if level != TRAINED
    ]
    rules = list(summary.rules)
    skipped = [summary.studies[study].skipped_rules for study, _ in series]
    not_run = np.array([[rule in why for rule in rules] for why in skipped], dtype=np.bool_)
    not_run = not_run.reshape(len(series), len(rules))
    panels = []
    for name, label in COLUMNS[:4]:
        values = np.full((3, len(series), len(rules)), np.nan)
        for k, (study, level) in enumerate(series):
            ran = summary.studies[study].rules
            for j, rule in enumerate(rules):
                levels = ran.get(rule, {})
                measures = levels.get(level, levels.get(TRAINED) if level == EXACT else None)
                if measures is not None:
                    cell = measures.estimate(name)
                    for i, bound in enumerate((cell.value, cell.low, cell.high)):
                        values[i, k, j] = np.nan if bound is None else bound
        panels.append((label, values))
    title = f"Arbitration rules (layout {summary.layout} but for the generated study)"
    if PPO in rules:
        title += "; ppo's trained policy in the exact bars"
    rule_comparison(
        rules,
        [f"{study}, {level_label(level)}" for study, level in series],
        panels,
        not_run,
        title + ": means with 95% intervals",
        path,
    )


def timing_summary(
    timing: dict[str, list[float]], resamples: int = 2000, seed: int = 0
) -> list[DecisionTiming]:
    """Mean microseconds per decision of each rule, with a bootstrap interval over decisions."""
    rows = []
    for rule, seconds in timing.items():
        micro = np.array(seconds) * 1e6
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(BOOTSTRAP_STREAM,)))
        low, high = bootstrap_interval(micro, rng, resamples)
        rows.append(
            DecisionTiming(
                rule=rule,
                decisions=int(micro.size),
                us_per_decision=float(micro.mean()) if micro.size else None,
                low=_finite(low),
                high=_finite(high),
            )
        )
    return rows


def write_timing(timing: dict[str, list[float]], out: Path) -> list[DecisionTiming]:
    """``timing.csv`` and ``timing.md``: decision time per step of each rule (wall-clock)."""
    rows = timing_summary(timing)
    names = ("rule", "decisions", "us_per_decision", "low", "high")
    write_text_atomic(out / "timing.csv", _csv(names, [row.model_dump() for row in rows]))
    lines = [
        "| rule | decisions | decision time per step (us) |",
        "|---|---|---|",
        *(
            f"| {r.rule} | {r.decisions} | {number(r.us_per_decision, 0)}"
            f" ({number(r.low, 0)}-{number(r.high, 0)}) |"
            for r in rows
        ),
        "",
        "Wall-clock time of the agent's act() (observe, evaluate the goals, decide), exact"
        " value maps, measured in one process after the runs; 95% bootstrap intervals over"
        " decisions. Machine-dependent: not part of the same-bytes guarantee.",
        "",
    ]
    write_text_atomic(out / "timing.md", "\n".join(lines))
    return rows


def _csv(names: tuple[str, ...], rows: list[dict[str, Any]]) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=names, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({name: _cell(row.get(name)) for name in names})
    return buffer.getvalue()


def _cell(value: Any) -> Any:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(round(value, 10))
    return value


def _finite(value: float) -> float | None:
    return None if math.isnan(value) else value
