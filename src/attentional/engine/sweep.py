"""The sweep engine: list a sweep's simulations, run them on a backend, keep each as it lands.

``run_sweep(sweep, out, backend)``:

1. holds the results folder (:class:`~attentional.engine.folder.ResultsFolder`,
   kind ``sweep``); refuses one that holds another sweep, naming the first setting
   that differs (more simulations per point is the same sweep, resumed);
2. reads the records already there (:mod:`.records`: ``simulations/sim-POINT-SIM.json``),
   each checked against its grid point's fingerprint; the rest are to run;
3. makes the value-map sets those need, each once (:mod:`.tasks`), or takes
   those the caller made already;
4. runs them on the backend and writes each record atomically as it lands (the
   driver keeps none of them);
5. when all are there, writes the tables from the records, one by one
   (:mod:`.table`), ``sweep.png``, ``provenance.json``, ``config.toml`` and
   ``summary.json`` last.

The files depend only on the sweep: not on the backend, the number of workers,
or how often the run was interrupted.
"""

from __future__ import annotations

import contextlib
from collections import Counter
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from attentional.engine.folder import RECORDS, ResultsFolder, final_writes
from attentional.engine.grid import LEVEL, GridPoint, SimulationTask, Sweep, baseline_of
from attentional.engine.jobs import Backend, Job
from attentional.engine.paired import PAIRED_CSV, paired_csv, paired_rows
from attentional.engine.progress import RunProgress
from attentional.engine.provenance import (
    PROVENANCE,
    Invocation,
    Provenance,
    inputs_of,
    write_provenance,
)
from attentional.engine.records import (
    KIND,
    check_same_sweep,
    fingerprints,
    has_record,
    read_blocks,
    read_records,
    record_path,
)
from attentional.engine.table import write_tables
from attentional.engine.tasks import (
    VALUE_MAPS,
    FlatValueMaps,
    ValueMapSet,
    save_set,
    set_path,
    value_map_set,
)
from attentional.errors import RunFailed
from attentional.io import is_temporary_of, write_json_atomic, write_text_atomic
from attentional.learning.files import EXACT
from attentional.learning.joint import JOINT
from attentional.sessions.config import ExperimentConfig
from attentional.sessions.simulation import at_seed, check_inputs, layout_at_seed
from attentional.summaries.paired import PairedRow
from attentional.summaries.sweep import SweepSummary
from attentional.viz.paired import markdown as paired_markdown

PAIRED_MD = "paired.md"
"""A sweep's paired differences from its baseline points, as Markdown."""

PAIRED_STREAM = 161
"""Spawn key of a sweep's paired differences' bootstrap streams."""

OUTPUTS = (
    "config.toml",
    PROVENANCE,
    "sweep.csv",
    "sweep.parquet",
    "points.csv",
    "sweep.png",
    PAIRED_CSV,
    PAIRED_MD,
    "summary.json",
    RECORDS,
)
"""What a sweep writes into its results folder (and ``value_maps/``, the local backend's;
the paired differences only with ``compare.baseline``)."""


@dataclass(frozen=True)
class SweepResult:
    """What a sweep run did.

    Attributes:
        finished: Every simulation of the sweep has its record.
        ran: Simulations run by this call.
        reused: Simulations whose records were there already.
        value_map_sets: Sets of value maps made by this call (not those the caller made).
        summary: ``summary.json`` of a finished sweep run by :func:`run_sweep` (None
            otherwise: stopped early by ``limit``, or an experiment's records only).
    """

    finished: bool
    ran: int
    reused: int
    value_map_sets: int
    summary: SweepSummary | None = None


def has_parquet() -> bool:
    """Whether pyarrow is installed (``sweep.parquet`` is written only then)."""
    try:
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        return False
    return True


def run_sweep(
    sweep: Sweep,
    out: Path,
    backend: Callable[[], Backend],
    invocation: Invocation | None = None,
    show_progress: bool = True,
    limit: int | None = None,
) -> SweepResult:
    """Run (or resume) a sweep into ``out``; see the module's description.

    Args:
        sweep: The checked sweep (:func:`~.grid.load_sweep`).
        out: The results folder.
        backend: Opens the backend (called only if something is left to run).
        invocation: The command line, for ``provenance.json``.
        show_progress: Draw a progress bar.
        limit: Stop after this many new simulations (for tests of resuming).

    Raises:
        InputError: For a folder of another sweep, or a record there this sweep cannot use.
        FolderInUse: If another run holds the folder.
        RunFailed: If workers kept dying.
    """
    for point in sweep.points:
        check_inputs(point.config)
    with ResultsFolder(out, KIND, OUTPUTS) as folder:
        provenance = _provenance(sweep, invocation)

        def started() -> None:
            with folder.writing([PROVENANCE]):
                write_provenance(out, provenance)

        result = run_records(sweep, folder, backend, show_progress, limit, started)
        if not result.finished:
            return result
        summary = _finish(sweep, folder, provenance)
    return SweepResult(True, result.ran, result.reused, result.value_map_sets, summary)


def run_records(
    sweep: Sweep,
    folder: ResultsFolder,
    backend: Callable[[], Backend],
    show_progress: bool = True,
    limit: int | None = None,
    started: Callable[[], None] | None = None,
    keep: Callable[[SimulationTask], bool] | None = None,
    made: dict[str, FlatValueMaps] | None = None,
    kind: str = KIND,
) -> SweepResult:
    """Steps 1 to 4 on a folder this run holds: every record there, checked, or run now.

    An experiment with a fixed grid (Fig. 3's levels) runs on this, then writes
    its own files from :func:`read_records`.

    Args:
        sweep: The sweep.
        folder: The results folder, held.
        backend: Opens the backend (called only if something is left to run).
        show_progress: Draw a progress bar.
        limit: Stop after this many new simulations.
        started: Called once the records there are known to be this sweep's, before
            anything runs (to write ``provenance.json``).
        keep: The tasks whose value-map sets the caller reads afterwards: the local
            backend leaves them in ``OUT/value_maps/`` (:func:`kept_set`), for the
            caller to remove.
        made: Sets of value maps the caller has made already, by key
            (:meth:`ValueMapSets.of`): handed to the simulations that use them, not
            made again (read after ``started``, which may add to it).
        kind: The run's name on its progress rows (:mod:`.progress`), which the
            folder closes when it is let go (after the files written with
            :func:`~.folder.final_writes`).

    Returns:
        Its ``summary`` is ``{}`` when every record is there, None if some are not.
    """
    out = folder.path
    check_same_sweep(folder, sweep)
    prints = fingerprints(sweep)
    points = {p.index: p for p in sweep.points}
    done = {t.index for t in sweep.tasks() if has_record(out, points[t.point], t, prints)}
    todo = [task for task in sweep.tasks() if task.index not in done]
    if limit is not None:
        todo = todo[:limit]
    # The backend starts (a Ray head, a pool) before the folder is claimed: one that
    # cannot start leaves no records' settings and no provenance.json behind.
    opened = backend() if todo else None
    try:
        folder.claim_records(sweep.settings())
        if started is not None:
            started()
        kept = [task for task in sweep.tasks() if keep(task)] if keep is not None else []
        shown = folder.display
        if not isinstance(shown, RunProgress):
            shown = RunProgress(kind, show_progress)
            folder.display = shown
        count = 0
        if opened is not None:
            given = made or {}
            count = _run(sweep, out, opened, todo, prints, shown, len(done), kept, given)
        else:
            shown.sessions(sweep.size, len(done))
    finally:
        if opened is not None:
            opened.close()
    finished = len(done) + len(todo) == sweep.size
    return SweepResult(finished, len(todo), len(done), count)


class ValueMapSets:
    """Which set of value maps each simulation of a sweep takes: one per training and seed.

    A set holds the learned levels that the points of its training use, and the
    ``joint`` rule's tables when one of them runs that rule at its kind of level
    (learned or exact). A layout per seed (``generated:seed``) is named first, so
    that each of its layouts has exact maps of its own.
    """

    def __init__(self, sweep: Sweep) -> None:
        self.points = {point.index: point for point in sweep.points}
        self.levels = _learned_levels(sweep)
        self.joint = {
            (_training_of(point.config), point.level == EXACT)
            for point in sweep.points
            if point.config.agent.rule == JOINT
        }
        self.specs: dict[tuple[str, int | None, bool], ValueMapSet] = {}

    def of(self, task: SimulationTask) -> ValueMapSet:
        """The task's set (made once per training, seed and joint: its key is costly)."""
        point = self.points[task.point]
        training = _training_of(point.config)
        exact = point.level == EXACT
        joint = (training, exact) in self.joint
        config = at_seed(point.config, task.seed)
        key = (_training_of(config), None if exact else task.seed, joint)
        if key not in self.specs:
            self.specs[key] = value_map_set(
                config, point.level, task.seed, self.levels[training], joint
            )
        return self.specs[key]


def layouts_of(sweep: Sweep) -> list[str]:
    """Every layout the sweep's simulations run on, by name, sorted (a layout per seed named)."""
    names: set[str] = set()
    for point in sweep.points:
        layout = point.config.experiment.layout
        if layout_at_seed(layout, 0) == layout:
            names.add(layout)
        else:
            names.update(layout_at_seed(layout, seed) for seed in point.seeds.values())
    return sorted(names)


def _run(
    sweep: Sweep,
    out: Path,
    opened: Backend,
    todo: list[SimulationTask],
    prints: dict[int, str],
    progress: RunProgress,
    already: int,
    kept: list[SimulationTask],
    made: dict[str, FlatValueMaps],
) -> int:
    points = {point.index: point for point in sweep.points}
    sets = ValueMapSets(sweep)
    todo = sorted(todo, key=lambda t: (t.simulation, t.point))  # seed by seed
    uses = Counter(sets.of(task).key for task in todo)
    keep = frozenset(sets.of(task).key for task in kept)
    _remove_unused_sets(out, set(uses) | keep)
    handed = {key for key in made if key in uses}
    for key in handed:  # made by the caller: handed over as a file
        if not set_path(out, key).is_file():
            save_set(made[key], set_path(out, key))
    jobs = (
        Job(at_seed(points[t.point].config, t.seed), points[t.point].level, t, sets.of(t))
        for t in todo
    )
    progress.value_maps(sum(1 for key in uses if not set_path(out, key).is_file()))
    progress.sessions(sweep.size, already)
    try:
        for job, record in opened.run(jobs, dict(uses), out, keep, progress):
            record = {"fingerprint": prints[job.task.point], **record}
            write_json_atomic(record_path(out, job.task.point, job.task.simulation), record)
            progress.session_done()
    except RunFailed as error:
        raise RunFailed(f"{out}: {error}") from None
    with contextlib.suppress(OSError):
        (out / VALUE_MAPS).rmdir()  # empty once every set has been used
    return len(set(uses) - handed)


def kept_set(out: Path, point: GridPoint, task: SimulationTask, sweep: Sweep) -> Path:
    """Where the set of value maps a kept task (of ``point``) used is, if the backend left it."""
    assert task.point == point.index
    return set_path(out, ValueMapSets(sweep).of(task).key)


def _training_of(config: ExperimentConfig) -> str:
    return (
        config.experiment.layout
        + config.training.model_dump_json()
        + config.world.model_dump_json()
    )


def _learned_levels(sweep: Sweep) -> dict[str, tuple[int, ...]]:
    """The learned levels that the points of each training use (a set keeps only those)."""
    levels: dict[str, set[int]] = {}
    for point in sweep.points:
        found = levels.setdefault(_training_of(point.config), set())
        if isinstance(point.level, int):
            found.add(point.level)
    return {key: tuple(sorted(found)) for key, found in levels.items()}


def _remove_unused_sets(out: Path, keys: set[str]) -> None:
    """Sets left by an interrupted run that no simulation left to run needs, and leftovers."""
    folder = out / VALUE_MAPS
    if not folder.is_dir():
        return
    for entry in folder.iterdir():
        if entry.name.endswith(".npz") and entry.name[: -len(".npz")] not in keys:
            entry.unlink(missing_ok=True)
        elif entry.name.startswith("."):
            stem = entry.name[1:].split(".npz.", 1)[0] + ".npz"
            if is_temporary_of(entry.name, stem):
                entry.unlink(missing_ok=True)


def _finish(sweep: Sweep, folder: ResultsFolder, provenance: Provenance) -> SweepSummary:
    out = folder.path
    sets: dict[str, str] = {}

    def records(point: GridPoint) -> Iterator[dict[str, Any]]:
        for record in read_records(out, sweep, point):
            used = record["value_maps"]
            sets[used["set"]] = used["sha256"]
            yield record

    parquet = has_parquet()
    left_out = set() if parquet else {"sweep.parquet"}
    if not sweep.base.compare.baseline:
        left_out |= {PAIRED_CSV, PAIRED_MD}
    outputs = tuple(name for name in OUTPUTS if name not in left_out)
    tables: list[list[dict[str, Any]]] = []
    pairs: list[PairedRow] = []

    def summary() -> SweepSummary:  # once the tables are written
        return SweepSummary(
            simulations=sweep.size,
            points=len(sweep.points),
            grid=sweep.grid(),
            point_summaries=tables[0],
            paired=tuple(pairs),
        )

    with final_writes(folder, outputs, sweep.to_toml(), summary) as written:
        table = write_tables(sweep, records, out, parquet)
        tables.append(table)
        if sweep.base.compare.baseline:
            pairs.extend(sweep_paired(sweep, out))
            write_text_atomic(out / PAIRED_CSV, paired_csv(pairs))
            title = "Paired differences of each grid point from its baseline (same seeds):"
            write_text_atomic(out / PAIRED_MD, paired_markdown(pairs, title, "point"))
        from attentional.viz.sweep_plot import sweep as draw

        keys = [key for key in sweep.grid_keys() if key != LEVEL]
        draw(table, keys, out / "sweep.png", sweep.simulations)
        provenance.value_maps = sets
        write_provenance(out, provenance)
    assert isinstance(written.summary, SweepSummary)
    return written.summary


def point_label(point: GridPoint) -> str:
    """A grid point as its values: ``agent.rule=priority, level=exact``."""
    return ", ".join(f"{key}={value}" for key, value in point.values)


def sweep_paired(sweep: Sweep, out: Path) -> tuple[PairedRow, ...]:
    """Each grid point's paired differences from its baseline point (``compare.baseline``)."""
    table = {
        (point_label(point), ""): [
            [record["session"] for record in block] for block in read_blocks(out, sweep, point)
        ]
        for point in sweep.points
    }
    references = {point_label(p): point_label(baseline_of(sweep, p)) for p in sweep.points}
    run = sweep.base.experiment
    return paired_rows(
        table, references.__getitem__, run.seed, PAIRED_STREAM, run.bootstrap_resamples
    )


def _provenance(sweep: Sweep, invocation: Invocation | None) -> Provenance:
    layouts, goals = inputs_of(
        layouts_of(sweep),
        list(dict.fromkeys(p.config.experiment.goals for p in sweep.points)),
    )
    return Provenance(
        KIND,
        sweep.base.model_dump(mode="json", exclude_none=True),
        invocation or Invocation(),
        layouts,
        goals,
        extra={"sweep": sweep.grid()},
    )


