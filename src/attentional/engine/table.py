"""A sweep's tidy table and its summary per grid point, written from the records one by one.

``sweep.csv`` (and ``sweep.parquet``, with pyarrow installed) holds a row per
simulation: ``point``, every grid key, ``level``, ``simulation``, ``seed``,
then every measure of the session (:data:`MEASURES`). ``points.csv`` holds a
row per grid point: its keys and, for each of :data:`POINT_MEASURES`, the
value over its simulations and a 95% bootstrap interval that resamples
simulations (each point and measure with its own stream of the experiment
seed). Rows are built one record at a time, a grid point at a time: the
driver never holds the whole sweep.
"""

from __future__ import annotations

import contextlib
import csv
import json
import math
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

from attentional.engine.grid import LEVEL, GridPoint, Sweep
from attentional.io import atomic_path
from attentional.sessions.metrics import bootstrap_interval, bootstrap_pooled_ratio
from attentional.sessions.session import SUMMARY_KEYS
from attentional.sessions.simulation import ROW_MEASURES

MEASURES = (
    "outcome",
    "moving_objects",
    *SUMMARY_KEYS,
    *ROW_MEASURES,
)
"""A session's measures, the columns after the grid's in ``sweep.csv``."""

FLOAT_MEASURES = (
    "homeostatic_deviation",
    "mean_recharge_cycle_length",
    "mean_recharge_cycle_steps",
    "steps_per_delivery",
    "prediction_error_sum",
)
BOOL_MEASURES = ("depleted", "switch_success")
STR_MEASURES = ("outcome", "depleted_need")

POINT_MEASURES = (
    "full_sessions",
    "deliveries",
    "depleted",
    "collisions_per_1000_steps",
    "switching_success",
    "mean_recharge_cycle_length",
    "one_step_error",
    "steps",
    "homeostatic_deviation",
)
"""The measures of a grid point: shares, means, or pooled ratios (collisions, error). Each
has its own bootstrap stream by its place here: a measure added goes last."""

BOOTSTRAP_STREAM = 61
"""Spawn key of the sweep's bootstrap streams of the experiment seed."""

PARQUET_BATCH = 1024
"""Rows per Parquet row group."""


def columns(sweep: Sweep) -> list[str]:
    """The columns of ``sweep.csv``."""
    keys = [key for key in sweep.grid_keys() if key != LEVEL]
    return ["point", *keys, LEVEL, "simulation", "seed", *MEASURES]


def row_of(point: GridPoint, record: dict[str, Any]) -> dict[str, Any]:
    """A simulation's row: its grid point's values, then its session's measures."""
    session = record["session"]
    row: dict[str, Any] = {"point": point.index}
    row.update((key, value) for key, value in point.values if key != LEVEL)
    row.update(level=str(point.level), simulation=record["simulation"], seed=record["seed"])
    row.update((name, session[name]) for name in MEASURES)
    for name in FLOAT_MEASURES:
        if row[name] is not None:
            row[name] = float(row[name])
    return row


def csv_cell(value: Any) -> Any:
    """A value as ``sweep.csv`` writes it (``""`` for none, floats to 10 places)."""
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(round(value, 10))
    if isinstance(value, list | dict):
        return json.dumps(value)
    return value


def write_tables(
    sweep: Sweep,
    records: Callable[[GridPoint], Iterator[dict[str, Any]]],
    out: Path,
    parquet: bool,
) -> list[dict[str, Any]]:
    """Write ``sweep.csv``, ``sweep.parquet`` (if ``parquet``) and ``points.csv``.

    Args:
        sweep: The sweep.
        records: A grid point's records, in simulation order (read from disk one by one).
        out: The results folder.
        parquet: Write the Parquet table too (pyarrow is installed).

    Returns:
        The summary of every grid point (the rows of ``points.csv``).
    """
    names = columns(sweep)
    points = []
    with contextlib.ExitStack() as stack:
        csv_tmp = stack.enter_context(atomic_path(out / "sweep.csv"))
        handle = stack.enter_context(csv_tmp.open("w", encoding="utf-8", newline=""))
        writer = csv.DictWriter(handle, fieldnames=names, lineterminator="\n")
        writer.writeheader()
        sink = None
        if parquet:
            parquet_tmp = stack.enter_context(atomic_path(out / "sweep.parquet", suffix=".parquet"))
            sink = stack.enter_context(_ParquetSink(parquet_tmp, sweep, names))
        for point in sweep.points:
            rows = []
            for record in records(point):
                row = row_of(point, record)
                writer.writerow({name: csv_cell(row[name]) for name in names})
                if sink is not None:
                    sink.add(row)
                rows.append({name: row[name] for name in _SUMMARY_INPUTS})
            points.append(summarise_point(sweep, point, rows))
    with atomic_path(out / "points.csv") as tmp, tmp.open("w", encoding="utf-8", newline="") as f:
        heads = point_columns(sweep)
        writer = csv.DictWriter(f, fieldnames=heads, lineterminator="\n")
        writer.writeheader()
        for entry in points:
            writer.writerow({name: csv_cell(entry.get(name)) for name in heads})
    return points


_SUMMARY_INPUTS = (
    "outcome",
    "deliveries",
    "depleted",
    "collisions_mobj",
    "steps",
    "switch_success",
    "mean_recharge_cycle_length",
    "prediction_error_sum",
    "predictions",
    "homeostatic_deviation",
)


def point_columns(sweep: Sweep) -> list[str]:
    """The columns of ``points.csv``."""
    keys = [key for key in sweep.grid_keys() if key != LEVEL]
    heads = ["point", *keys, LEVEL, "simulations"]
    for name in POINT_MEASURES:
        heads += [name, f"{name}_ci_low", f"{name}_ci_high"]
    return heads


def summarise_point(sweep: Sweep, point: GridPoint, rows: list[dict[str, Any]]) -> dict[str, Any]:
    """A grid point's measures with 95% bootstrap intervals (SPEC 4.4's intervals)."""
    resamples = sweep.base.experiment.bootstrap_resamples
    entry: dict[str, Any] = {"point": point.index}
    entry.update((key, value) for key, value in point.values if key != LEVEL)
    entry.update(level=str(point.level), simulations=len(rows))

    def column(name: str) -> np.ndarray:
        return np.array([float(row[name]) for row in rows], dtype=np.float64)

    steps = column("steps")
    lengths = np.array(
        [
            r["mean_recharge_cycle_length"]
            for r in rows
            if r["mean_recharge_cycle_length"] is not None
        ],
        dtype=np.float64,
    )
    measures: dict[str, tuple[str, np.ndarray, np.ndarray | None]] = {
        "full_sessions": ("mean", np.array([r["outcome"] == "success" for r in rows], float), None),
        "deliveries": ("mean", column("deliveries"), None),
        "depleted": ("mean", column("depleted"), None),
        "collisions_per_1000_steps": ("ratio", 1000.0 * column("collisions_mobj"), steps),
        "switching_success": ("mean", column("switch_success"), None),
        "mean_recharge_cycle_length": ("mean", lengths, None),
        "one_step_error": ("ratio", column("prediction_error_sum"), column("predictions")),
        "steps": ("mean", steps, None),
        "homeostatic_deviation": ("mean", column("homeostatic_deviation"), None),
    }
    for position, name in enumerate(POINT_MEASURES):
        how, values, whole = measures[name]
        rng = np.random.default_rng(
            np.random.SeedSequence(
                sweep.base.experiment.seed, spawn_key=(BOOTSTRAP_STREAM, point.index, position)
            )
        )
        if how == "mean":
            value = float(values.mean()) if values.size else math.nan
            low, high = bootstrap_interval(values, rng, resamples)
        else:
            assert whole is not None
            value = float(values.sum() / whole.sum()) if whole.sum() else math.nan
            with np.errstate(invalid="ignore", divide="ignore"):  # a resample of no predictions
                low, high = (
                    bootstrap_pooled_ratio(values, whole, rng, resamples)
                    if whole.sum()
                    else (math.nan, math.nan)
                )
        entry[name], entry[f"{name}_ci_low"], entry[f"{name}_ci_high"] = (
            _finite(value),
            _finite(low),
            _finite(high),
        )
    return entry


def _finite(value: float) -> float | None:
    return None if math.isnan(value) else value


class _ParquetSink:
    """Rows into a Parquet file, a row group at a time (the column types fixed up front)."""

    def __init__(self, path: Path, sweep: Sweep, names: list[str]) -> None:
        import pyarrow as pa

        self._pa = pa
        self.path = path
        types = {"point": pa.int64(), LEVEL: pa.string(), "simulation": pa.int64()}
        types["seed"] = pa.int64()
        for key, values in sweep.axes:
            if key != LEVEL:
                types[key] = _arrow_type(pa, values)
        for name in MEASURES:
            if name in STR_MEASURES:
                types[name] = pa.string()
            elif name in FLOAT_MEASURES:
                types[name] = pa.float64()
            elif name in BOOL_MEASURES:
                types[name] = pa.bool_()
            else:
                types[name] = pa.int64()
        self.schema = pa.schema([(name, types[name]) for name in names])
        self._json = {key for key, values in sweep.axes if _needs_json(values)}
        self._rows: list[dict[str, Any]] = []
        self._writer: Any = None

    def __enter__(self) -> _ParquetSink:
        import pyarrow.parquet as pq

        self._writer = pq.ParquetWriter(str(self.path), self.schema)
        return self

    def add(self, row: dict[str, Any]) -> None:
        self._rows.append(row)
        if len(self._rows) >= PARQUET_BATCH:
            self._flush()

    def _flush(self) -> None:
        if not self._rows:
            return
        data = {
            name: [json.dumps(row[name]) if name in self._json else row[name] for row in self._rows]
            for name in self.schema.names
        }
        self._writer.write_table(self._pa.table(data, schema=self.schema))
        self._rows = []

    def __exit__(self, *exc: object) -> None:
        if exc[0] is None:
            self._flush()
        self._writer.close()


def _needs_json(values: Iterable[Any]) -> bool:
    kinds = {type(value) for value in values}
    return not (kinds <= {bool} or kinds <= {int} or kinds <= {int, float} or kinds <= {str})


def _arrow_type(pa: Any, values: tuple[Any, ...]) -> Any:
    kinds = {type(value) for value in values}
    if kinds <= {bool}:
        return pa.bool_()
    if kinds <= {int}:
        return pa.int64()
    if kinds <= {int, float}:
        return pa.float64()
    return pa.string()
