"""How an experiment with a fixed grid runs on the sweep engine (fig3, forward-models, ...).

Each experiment builds its sweep, holds its results folder, has its sessions run
by :meth:`EngineRun.records` (``provenance.json`` first, then every record there
or run now), and writes its own files from the records.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from attentional.engine.folder import ResultsFolder
from attentional.engine.grid import SimulationTask, Sweep
from attentional.engine.jobs import BackendName, open_backend
from attentional.engine.provenance import Invocation, record_provenance
from attentional.engine.sweep import SweepResult, run_records
from attentional.engine.tasks import FlatValueMaps
from attentional.sessions.config import ExperimentConfig


@dataclass(frozen=True)
class EngineRun:
    """Where and how an experiment's sessions run; the same for every experiment.

    Attributes:
        workers: Worker processes (Ray: CPUs of the local Ray).
        show_progress: Draw a progress bar.
        invocation: The command line, for ``provenance.json``.
        backend: ``"local"`` or ``"ray"``.
        address: With Ray, an existing cluster's address.
        limit: Stop after this many new sessions (for tests of resuming).
    """

    workers: int = 1
    show_progress: bool = True
    invocation: Invocation | None = None
    backend: BackendName = "local"
    address: str | None = None
    limit: int | None = None

    def records(
        self,
        kind: str,
        config: ExperimentConfig,
        sweep: Sweep,
        folder: ResultsFolder,
        extra: dict[str, Any],
        keep: Callable[[SimulationTask], bool] | None = None,
        made: dict[str, FlatValueMaps] | None = None,
        prepare: Callable[[], None] | None = None,
    ) -> SweepResult:
        """Every session of ``sweep`` recorded in the held ``folder``, run now if not there.

        Args:
            kind: The experiment, for ``provenance.json`` and its progress rows.
            config: Its configuration.
            sweep: Its fixed grid.
            folder: Its results folder, held.
            extra: What ``provenance.json`` says of the grid (``{"sweep": ...}``).
            keep: See :func:`~.engine.run_records`.
            made: See :func:`~.engine.run_records`.
            prepare: Called once the folder is known to be this run's, after
                ``provenance.json`` is written and before anything runs.
        """

        def started() -> None:
            record_provenance(folder, kind, config, self.invocation, extra=extra)
            if prepare is not None:
                prepare()

        return run_records(
            sweep,
            folder,
            lambda: open_backend(self.backend, self.workers, self.address),
            self.show_progress,
            self.limit,
            started,
            keep=keep,
            made=made,
            kind=kind,
        )


DEFAULT_RUN = EngineRun()
"""In this process, one worker, a progress bar: the run of a call that gives none."""
