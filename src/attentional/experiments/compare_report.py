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

from attentional.experiments.compare_plan import (
    PPO,
    STUDIES,
    TRAINED,
    compared_rules,
    session_key,
    skipped_rules,
    study_levels,
    study_sessions,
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
)
"""The measures of SPEC 5.1 (decision time apart), with their table headings."""

BOOTSTRAP_STREAM = 51
"""Spawn key of the comparison's bootstrap streams of the experiment seed."""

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
)
"""The columns of ``simulations.csv``."""


def _rows(records: list[dict[str, Any]], study: str, rule: str, level: str) -> list[dict[str, Any]]:
    key = session_key(study, rule, level)
    return [record["sessions"][key] for record in records]


def _stream(config: ExperimentConfig, study: str, rule: str, level: str, column: int) -> Any:
    # Each interval has its own stream: adding a rule, a study or a level changes no other one.
    key = (BOOTSTRAP_STREAM, STUDIES.index(study), zlib.crc32(rule.encode()), int(level == EXACT))
    return np.random.default_rng(
        np.random.SeedSequence(config.experiment.seed, spawn_key=(*key, column))
    )


def _measure(
    config: ExperimentConfig, rows: list[dict[str, Any]], study: str, rule: str, level: str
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
    }
    estimates: dict[str, Estimate] = {}
    for position, (name, _) in enumerate(COLUMNS):
        rng = _stream(config, study, rule, level, position)
        if name == "collisions_per_1000_steps":
            collisions = np.array([r["collisions_mobj"] for r in rows], dtype=np.float64)
            steps = np.array([r["steps"] for r in rows], dtype=np.float64)
            # Pooled over every step of the simulations (resampled whole).
            value = 1000.0 * pooled_ratio(collisions, steps) if rows else None
            low, high = bootstrap_pooled_ratio(collisions, steps, rng, resamples)
            low, high = 1000.0 * low, 1000.0 * high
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
    config: ExperimentConfig, records: dict[str, list[dict[str, Any]]], skipped: dict[str, str]
) -> CompareSummary:
    """The numbers of SPEC 5.1 from the simulation records of every study that ran."""
    studies: dict[str, Study] = {}
    for study in STUDIES:
        if study not in records:
            continue
        studies[study] = Study(
            title=_title(config, study),
            simulations=len(records[study]),
            levels=tuple(study_levels(config, study)),
            rules=_measures(config, records[study], study),
            skipped_rules=skipped_rules(config, study),
        )
    rules = compared_rules(config)
    return CompareSummary(
        layout=config.experiment.layout,
        rules=rules,
        studies=studies,
        skipped=skipped,
        joint_updates=_joint_updates(config, studies) if JOINT in rules else {},
    )


def _joint_updates(config: ExperimentConfig, studies: dict[str, Study]) -> dict[str, int]:
    """``{level: updates}`` of the joint table at the learned levels of the studies."""
    learned = {level for entry in studies.values() for level in entry.levels if level.isdigit()}
    if not learned:
        return {}
    layout = load_layout(config.experiment.layout)  # the learned levels are the default study's
    return {level: separate_budget(layout, int(level)) for level in sorted(learned, key=int)}


def _measures(
    config: ExperimentConfig, records: list[dict[str, Any]], study: str
) -> dict[str, dict[str, RuleMeasures]]:
    """``{rule: {level: measures}}`` of the sessions a study ran."""
    measures: dict[str, dict[str, RuleMeasures]] = {}
    for rule, level in study_sessions(config, study):
        rows = _rows(records, study, rule, level)
        measures.setdefault(rule, {})[level] = _measure(config, rows, study, rule, level)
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
    return {"full_sessions": 2, "depleted": 2, "mean_recharge_cycle_length": 1, "steps": 0}.get(
        name, 2
    )


def cell_text(cell: Estimate, name: str) -> str:
    """A measure and its interval as ``value (low-high)``."""
    digits = digits_of(name)
    text = number(cell.value, digits)
    if cell.low is not None:
        text += f" ({number(cell.low, digits)}-{number(cell.high, digits)})"
    return text


def _in_order(summary: CompareSummary) -> list[tuple[str, Study]]:
    """The studies of a summary in table order (a summary read from JSON has sorted keys)."""
    return [(study, summary.studies[study]) for study in STUDIES if study in summary.studies]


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


def markdown(summary: CompareSummary) -> str:
    """The comparison as Markdown: one table per study, 95% intervals in brackets."""
    lines = [f"# Arbitration rules compared (layout {summary.layout} unless said)", ""]
    for _, entry in _in_order(summary):
        lines += [f"## {entry.title} ({plural(entry.simulations, 'simulation')})", ""]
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
                cells[-2] += f" n={measures.with_recharge_cycle}"
                label = maps_label(summary, rule, level)
                lines.append("| " + " | ".join([rule, label, *cells]) + " |")
        lines.append("")
    for study, why in summary.skipped.items():
        lines.append(f"Study {study} skipped: {why}.")
    lines += [
        "",
        "Values are means over simulations (shares for full sessions and depleted;"
        " collisions pooled over all steps); 95% bootstrap intervals in brackets;"
        " recharge cycle: mean length over the n simulations that have one.",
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
