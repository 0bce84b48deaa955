"""What the sweep engine hands a backend, and how a backend is found by its name.

A backend runs :class:`Job` s, one simulation each, and gives each job's record back
as it finishes (:data:`Done`). The local pool (:mod:`~attentional.engine.backends`)
and Ray (:mod:`~attentional.engine.ray_backend`) are found by name in
:data:`BACKENDS`, so that neither imports the other, and Ray is imported only
when it is asked for.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, Protocol

from attentional.engine.grid import SimulationTask
from attentional.engine.tasks import ValueMapSet
from attentional.errors import InputError
from attentional.sessions.config import ExperimentConfig

BackendName = Literal["local", "ray"]

IN_FLIGHT_PER_WORKER = 2
"""Calls submitted ahead per worker: enough to keep it busy, few enough to bound memory."""


@dataclass(frozen=True)
class Job:
    """One simulation to run: its point's config and level, the task, its value-map set."""

    config: ExperimentConfig
    level: int | str
    task: SimulationTask
    value_maps: ValueMapSet


Done = Iterator[tuple[Job, dict[str, Any]]]
"""Each job with its record, as it finishes (in any order)."""


class SetWatch(Protocol):
    """Told when a backend starts and finishes making a set of value maps (for the display)."""

    def making(self, key: str) -> None:
        """The set ``key`` is being made."""
        ...

    def made(self, key: str) -> None:
        """The set ``key`` is made (told also of sets it was not told were being made)."""
        ...


class Backend(Protocol):
    """What the sweep engine runs its jobs on."""

    def run(
        self,
        jobs: Iterator[Job],
        uses: dict[str, int],
        out: Path,
        keep: frozenset[str] = frozenset(),
        watch: SetWatch | None = None,
    ) -> Done:
        """Run the jobs; ``uses``: how many of them use each set (to let it go after).

        ``keep``: sets to leave in ``OUT/value_maps/`` after their last use, for the
        caller to read (a backend that keeps its sets elsewhere may ignore it).
        ``watch``: told of the sets being made, if given.
        """
        ...

    def close(self) -> None:
        """Stop the workers."""
        ...


BACKENDS: dict[str, str] = {
    "local": "attentional.engine.backends:LocalBackend",
    "ray": "attentional.engine.ray_backend:RayBackend",
}
"""Each backend's class, as ``module:name``: imported when it is opened."""


def open_backend(name: BackendName, workers: int, address: str | None = None) -> Backend:
    """The backend ``name`` with ``workers`` workers (Ray: on ``address``, if given).

    Raises:
        InputError: If Ray is asked for and is not installed, or its cluster cannot be reached.
    """
    if name != "ray" and address is not None:
        raise InputError("--address", "is for --backend ray")
    module, _, attribute = BACKENDS[name].partition(":")
    backend: Any = getattr(importlib.import_module(module), attribute)
    opened: Backend = backend(workers, address) if name == "ray" else backend(workers)
    return opened
