"""Running simulations in parallel processes, resumably, with a progress bar (SPEC 4.4).

Each finished simulation is written atomically to ``OUT/simulations/NAME.json``
with a fingerprint of the configuration; a later run with the same ``--out``
skips the simulations whose file is there and matches, and refuses to run
(leaving the folder as it was) when one was written with another
configuration. Final files are built from these records in simulation order,
so they do not depend on the number of workers or on interruptions.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, wait
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any

from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from attentional.errors import InputError, RunFailed
from attentional.experiments.config import ExperimentConfig
from attentional.experiments.folder import RECORDS, ResultsFolder
from attentional.experiments.records import REDO, RecordError, read_record_file
from attentional.experiments.workers import signals_held, worker_pool
from attentional.io import write_json_atomic

Task = Callable[[ExperimentConfig, int], dict[str, Any]]
"""``task(config, index) -> record``: one simulation, run in a worker process."""

RecordCheck = Callable[[dict[str, Any], int], None]
"""``check(record, index)``: raises :class:`RecordError` if a record read back is unusable."""


NOT_IN_RECORDS = ("simulations", "trace_simulation", "bootstrap_resamples")
"""Experiment fields that change the final files but no simulation's record: a run with
more simulations, another traced simulation or more resamples reuses the records."""


def fingerprint(config: ExperimentConfig, kind: str, inputs: dict[str, Any] | None = None) -> str:
    """A hash of everything a simulation's record depends on (the worker count excluded).

    ``inputs`` adds what the config only names: the contents of the layout and the
    goals tree, so that editing either file is not mistaken for the same run.
    """
    from attentional import __version__

    settings = config.model_dump(mode="json")
    for name in NOT_IN_RECORDS:
        settings["experiment"].pop(name, None)
    text = json.dumps(
        {"kind": kind, "config": settings, "inputs": inputs or {}, "version": __version__},
        sort_keys=True,
    )
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def default_workers() -> int:
    """All cores."""
    return max(1, os.cpu_count() or 1)


def record_path(out: Path, index: int) -> Path:
    """Where simulation ``index``'s record lives."""
    return out / "simulations" / f"sim-{index:05d}.json"


def _load_record(
    path: Path,
    expected: str,
    config: ExperimentConfig,
    folder: ResultsFolder,
    check: RecordCheck | None,
    index: int,
) -> dict[str, Any] | None:
    """Simulation ``index``'s record, if there is one and this run may use it.

    Raises:
        InputError: If it is there but unreadable, not a record, a record of another
            configuration, or one whose contents are not what this run reads.
    """
    if not (path.exists() or path.is_symlink()):
        return None
    redo = REDO
    record = read_record_file(path)
    if record.get("fingerprint") != expected:
        raise InputError(
            path,
            "was written by a run with another configuration"
            f"{_difference(folder.settings, config)}; "
            "use another --out or delete it",
        )
    if check is not None:
        try:
            check(record, index)
        except RecordError as error:
            raise InputError(path, f"not a record this run can use ({error}); {redo}") from None
    return record


def _difference(before: dict[str, Any] | None, config: ExperimentConfig) -> str:
    """`` (section.key: old there, new here)`` for the first setting that differs, if known."""
    if before is None:
        return ""
    now = config.model_dump(mode="json", exclude_none=True)
    for section in sorted(set(before) | set(now)):
        old, new = before.get(section, {}), now.get(section, {})
        if not (isinstance(old, dict) and isinstance(new, dict)):
            continue
        for key in sorted(set(old) | set(new)):
            if key in NOT_IN_RECORDS:
                continue
            if _normal(old.get(key)) != _normal(new.get(key)):
                return f" ({section}.{key}: {old.get(key)!r} there, {new.get(key)!r} here)"
    return " (the layout or goals tree file changed)"


def _normal(value: Any) -> Any:
    return list(value) if isinstance(value, tuple | list) else value


def run_all(
    config: ExperimentConfig,
    out: Path | ResultsFolder,
    kind: str,
    task: Task,
    workers: int,
    show_progress: bool = True,
    limit: int | None = None,
    check: RecordCheck | None = None,
) -> list[dict[str, Any]]:
    """Run (or resume) every simulation of an experiment; return their records in order.

    Args:
        config: The experiment's configuration.
        out: The results folder: one this run holds, or a path, locked for the call.
        kind: The experiment's name (part of the fingerprint).
        task: ``task(config, index) -> record``; runs in a worker process.
        workers: Processes to use (1: in this process); never more than the simulations
            left to run.
        show_progress: Draw a progress bar.
        limit: Stop after this many new simulations (for tests of resuming).
        check: Checks each record read back (:func:`~attentional.experiments.records.check_record`).

    Raises:
        FolderInUse: If ``out`` is a path that another run holds.
    """
    if not isinstance(out, ResultsFolder):
        with ResultsFolder(out, kind, (RECORDS,)) as folder:
            return run_all(config, folder, kind, task, workers, show_progress, limit, check)
    return _run_all(config, out, kind, task, workers, show_progress, limit, check)


def _run_all(
    config: ExperimentConfig,
    folder: ResultsFolder,
    kind: str,
    task: Task,
    workers: int,
    show_progress: bool,
    limit: int | None,
    check: RecordCheck | None,
) -> list[dict[str, Any]]:
    from attentional.experiments.simulation import input_digest

    out = folder.path
    expected = fingerprint(config, kind, input_digest(config))
    total = config.experiment.simulations
    records: dict[int, dict[str, Any]] = {}
    for index in range(total):
        found = _load_record(record_path(out, index), expected, config, folder, check, index)
        if found is not None:
            records[index] = found
    # Noted only once the records found are known to be this configuration's.
    folder.claim_records(config.model_dump(mode="json", exclude_none=True))
    todo = [index for index in range(total) if index not in records]
    if limit is not None:
        todo = todo[:limit]

    def finish(index: int, record: dict[str, Any]) -> None:
        record = {"fingerprint": expected, **record}
        write_json_atomic(record_path(out, index), record)
        records[index] = record

    progress = Progress(
        TextColumn(f"{kind}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        disable=not show_progress,
        transient=False,
    )
    workers = min(workers, len(todo))  # no process without a simulation to run
    if workers <= 1:
        with progress:
            bar = progress.add_task(kind, total=total, completed=len(records))
            for index in todo:
                finish(index, task(config, index))
                progress.advance(bar)
    else:
        try:
            with worker_pool(workers) as pool:
                # Submitting forks the workers: before the progress bar starts its thread.
                with signals_held():
                    pending: dict[Future[dict[str, Any]], int] = {
                        pool.submit(task, config, index): index for index in todo
                    }
                with progress:
                    bar = progress.add_task(kind, total=total, completed=len(records))
                    while pending:
                        done, _ = wait(pending, return_when=FIRST_COMPLETED)
                        for future in done:
                            finish(pending.pop(future), future.result())
                            progress.advance(bar)
        except BrokenProcessPool:
            raise RunFailed(
                f"{out}: a worker process died (killed, or out of memory?); the"
                f" {len(records)} finished simulations are kept: run the same command again"
                " to resume"
            ) from None
    return [records[index] for index in sorted(records)]
