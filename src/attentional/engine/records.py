"""The records of a sweep's folder: where each lives, whose it is, which are there.

A record is ``simulations/sim-POINT-SIM.json``, with its grid point's fingerprint
(what it depends on: the point's config, level and input files). A folder is
used again only by the same sweep (more simulations per point is the same sweep,
resumed); another is refused naming the first setting that differs.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any, TypeVar

from attentional.engine.folder import RECORDS, ResultsFolder
from attentional.engine.grid import GridPoint, SimulationTask, Sweep
from attentional.engine.record import (
    NOT_IN_RECORDS,
    REDO,
    SWEEP_ONLY,
    RecordError,
    check_session_record,
    fingerprint,
    read_record_file,
)
from attentional.errors import InputError
from attentional.sessions.simulation import input_digest

T = TypeVar("T")

KIND = "sweep"
"""The kind of a sweep's results folder, and of its records' fingerprints."""


def record_path(out: Path, point: int, simulation: int) -> Path:
    """Where a simulation's record lives."""
    return out / RECORDS / f"sim-{point:05d}-{simulation:05d}.json"


def fingerprints(sweep: Sweep) -> dict[int, str]:
    """Each grid point's fingerprint: what its records depend on (its config, level, inputs)."""
    return {
        p.index: fingerprint(p.config, f"{KIND}/{p.level}", input_digest(p.config))
        for p in sweep.points
    }


def read_records(out: Path, sweep: Sweep, point: GridPoint) -> Iterator[dict[str, Any]]:
    """A grid point's records, in simulation order, read one by one."""
    for simulation in point.seeds:
        yield read_record_file(record_path(out, point.index, simulation))


def in_blocks(items: list[T], count: int) -> list[list[T]]:
    """``items`` in simulation order (block by block of seeds), cut into blocks of ``count``."""
    return [items[start : start + count] for start in range(0, len(items), count)]


def read_blocks(out: Path, sweep: Sweep, point: GridPoint) -> list[list[dict[str, Any]]]:
    """A grid point's records, block by block of seeds, each in simulation order."""
    return in_blocks(list(read_records(out, sweep, point)), point.simulations)


def has_record(out: Path, point: GridPoint, task: SimulationTask, prints: dict[int, str]) -> bool:
    """Whether the task's record is there (checked: this sweep's, and whole)."""
    path = record_path(out, task.point, task.simulation)
    if not (path.exists() or path.is_symlink()):
        return False
    record = read_record_file(path)
    if record.get("fingerprint") != prints[point.index]:
        raise InputError(
            path, "was written by a run with another configuration; use another --out or delete it"
        )
    expected = {"point": point.index, "simulation": task.simulation, "seed": task.seed}
    try:
        check_session_record(record, expected)
    except RecordError as error:
        raise InputError(path, f"not a record this run can use ({error}); {REDO}") from None
    return True


def check_same_sweep(folder: ResultsFolder, sweep: Sweep) -> None:
    """Refuse a folder whose records belong to another sweep, naming what differs."""
    before = folder.settings
    if before is None:
        return
    if "sweep" not in before:
        raise InputError(
            folder.path, "holds records of an older version of this run; use another --out"
        )
    now = sweep.settings()
    if sweep.cases:  # listed cases follow from the config: a change there is named first
        _check_same_config(folder, before, now)
    old_grid, new_grid = before.get("sweep", {}), now["sweep"]
    for key in [*old_grid, *(k for k in new_grid if k not in old_grid)]:
        if old_grid.get(key) != new_grid.get(key):
            raise InputError(
                folder.path,
                f"holds the records of another configuration ([sweep] {json.dumps(key)}:"
                f" {_shown(old_grid.get(key))} there, {_shown(new_grid.get(key))} here);"
                " use another --out",
            )
    _check_same_config(folder, before, now)


def _check_same_config(folder: ResultsFolder, before: dict[str, Any], now: dict[str, Any]) -> None:
    """Refuse a folder whose records have another base config, naming the first field."""
    old, new = before.get("config", {}), now["config"]
    for section in sorted(set(old) | set(new)):
        a, b = old.get(section, {}), new.get(section, {})
        for key in sorted(set(a) | set(b)):
            if (section == "experiment" and key in NOT_IN_RECORDS) or (
                section,
                key,
            ) in SWEEP_ONLY:
                continue
            if _normal(a.get(key)) != _normal(b.get(key)):
                raise InputError(
                    folder.path,
                    f"holds the records of another configuration ({section}.{key}:"
                    f" {_shown(a.get(key))} there, {_shown(b.get(key))} here); use another --out",
                )


def _shown(value: Any) -> str:
    return "unset" if value is None else json.dumps(value)


def _normal(value: Any) -> Any:
    return list(value) if isinstance(value, tuple | list) else value
