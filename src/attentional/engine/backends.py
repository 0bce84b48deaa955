"""The local backend: a pool of forked worker processes on this machine (the default).

What every backend takes and gives is :mod:`~attentional.engine.jobs`'s; the other
backend is Ray's (:mod:`~attentional.engine.ray_backend`).

Both take the same jobs and give the same records, so the files a sweep writes
do not depend on the backend or the number of workers. Both keep only a few
jobs per worker in flight (the driver never holds the whole sweep), make each
set of value maps once, when the first simulation that needs it comes up, hand
it to every simulation that uses it, and let it go after the last one: the
local pool through ``OUT/value_maps/KEY.npz`` (removed then; one worker keeps
them in memory instead), Ray through its object store. A set whose file is
there already (made by the caller, or left by an interrupted run) is taken
from it. Jobs come seed by seed, so only a few sets live at a time.

**Faults.** A worker killed (``kill -9``, out of memory) costs only the
simulations it was running: the local pool is started again and those
simulations are submitted again (at most :data:`RESTARTS` times in a run, then
the run stops with one line, its finished simulations kept); Ray reruns the
task itself (``max_retries``). The driver dying takes its workers along: the
local pool's workers die with their parent (:mod:`~attentional.engine.workers`);
a Ray instance the driver started shares its fate (Ray starts its processes
so), and on an existing cluster Ray ends the tasks of a driver that is gone.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any

from attentional.engine.jobs import IN_FLIGHT_PER_WORKER, Done, Job, SetWatch
from attentional.engine.provenance import checksum
from attentional.engine.tasks import (
    FlatValueMaps,
    ValueMapSet,
    load_set,
    make_set_file,
    save_set,
    set_path,
    simulate,
    simulate_from_file,
)
from attentional.engine.workers import signals_held, worker_pool
from attentional.errors import InputError, RunFailed

RESTARTS = 3
"""How often the local pool is started again after a worker was killed, in one run."""

PARKED_PER_WORKER = 8
"""Jobs per worker that may wait for their set of value maps while it is made.

While one worker makes a seed's set, the jobs that need it wait; the next jobs
are taken meanwhile (their own sets started), so that the other workers have
something to do. A job waiting is small (its config and task): this bounds them.
"""


Call = tuple[str, Any]
"""``("set", ValueMapSet)`` or ``("sim", Job)``: one call to a worker."""


class LocalBackend:
    """Forked worker processes on this machine (one worker: everything in this process)."""

    def __init__(self, workers: int) -> None:
        self.workers = workers

    def run(
        self,
        jobs: Iterator[Job],
        uses: dict[str, int],
        out: Path,
        keep: frozenset[str] = frozenset(),
        watch: SetWatch | None = None,
    ) -> Done:
        """Each job in a worker; its value maps made first if no worker made them yet."""
        state = _Sets(out, uses, keep)
        told = watch if watch is not None else _Unwatched()
        workers = min(self.workers, sum(uses.values()))  # no process without a job to run
        if workers <= 1:  # in this process: the sets stay in memory, no file
            held: dict[str, tuple[FlatValueMaps, str]] = {}
            for job in jobs:
                spec = job.value_maps
                if spec.key not in held:
                    if spec.key in state.made:  # left by an interrupted run of a pool
                        held[spec.key] = load_set(state.path(spec))
                    else:
                        told.making(spec.key)
                        made = spec.make()
                        told.made(spec.key)
                        held[spec.key] = made, checksum(made)
                        if spec.key in keep:
                            # For the caller to read back; without room it makes them again.
                            with contextlib.suppress(OSError, InputError):
                                save_set(made, state.path(spec))
                maps, sha256 = held[spec.key]
                yield job, simulate(job.config, job.level, job.task, spec.key, maps, sha256)
                if state.used(spec):
                    del held[spec.key]
            return
        scheduler = _Scheduler(
            state, jobs, workers * IN_FLIGHT_PER_WORKER, workers * PARKED_PER_WORKER, told
        )
        restarts = 0
        while True:
            try:
                with worker_pool(workers) as pool:
                    yield from scheduler.run(pool)
                return
            except BrokenProcessPool:
                restarts += 1
                if restarts > RESTARTS:
                    raise RunFailed(
                        f"a worker process died {restarts} times (killed, or out of memory?);"
                        " the finished simulations are kept: run the same command again to"
                        " resume"
                    ) from None

    def close(self) -> None:
        """Nothing left running: each run's pool ends with it."""


def _simulate(out: Path, job: Job) -> dict[str, Any]:
    key = job.value_maps.key
    return simulate_from_file(job.config, job.level, job.task, key, set_path(out, key))


class _Unwatched:
    """A watch that is told nothing."""

    def making(self, key: str) -> None:
        """Nothing."""

    def made(self, key: str) -> None:
        """Nothing."""


class _Sets:
    """The value-map sets of a local run: made, or to be removed after their last use."""

    def __init__(self, out: Path, uses: dict[str, int], keep: frozenset[str]) -> None:
        self.out = out
        self.left = dict(uses)
        self.keep = keep
        self.made = {key for key in uses if set_path(out, key).is_file()}

    def path(self, spec: ValueMapSet) -> Path:
        return set_path(self.out, spec.key)

    def used(self, spec: ValueMapSet) -> bool:
        """Note one use; after the last one, remove the set's file (unless kept) and say so."""
        self.left[spec.key] -= 1
        if self.left[spec.key] == 0:
            if spec.key not in self.keep:
                self.path(spec).unlink(missing_ok=True)
            return True
        return False


class _Scheduler:
    """Jobs into a pool, a window at a time; a set made before the jobs that need it.

    Survives a broken pool: what was in flight is submitted again to the next pool.
    """

    def __init__(
        self, sets: _Sets, jobs: Iterator[Job], window: int, parking: int, watch: SetWatch
    ) -> None:
        self.sets = sets
        self.watch = watch
        self.jobs = jobs
        self.window = window
        self.parking = parking
        self.making: set[str] = set()
        self.parked: dict[str, list[Job]] = {}
        self.again: list[Call] = []

    def run(self, pool: ProcessPoolExecutor) -> Done:
        pending: dict[Future[Any], Call] = {}

        def submit(call: Call) -> None:
            """Into the pool; a pool found broken keeps the call for the next one."""
            kind, item = call
            future: Future[Any]
            try:
                if kind == "set":
                    self.watch.making(item.key)
                    future = pool.submit(make_set_file, item, self.sets.path(item))
                else:
                    future = pool.submit(_simulate, self.sets.out, item)
            except BrokenProcessPool:
                self.again.append(call)
                return
            pending[future] = call

        try:
            with signals_held():  # the first submit forks the workers
                again, self.again = self.again, []
                for call in again:
                    submit(call)
                self._pull(submit, pending)
            if self.again:
                raise BrokenProcessPool
            while pending:
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for future in done:
                    call = pending.pop(future)
                    try:
                        result = future.result()
                    except BrokenProcessPool:
                        self.again.append(call)
                        continue
                    kind, item = call
                    if kind == "set":
                        self.making.discard(item.key)
                        self.sets.made.add(item.key)
                        self.watch.made(item.key)
                        for job in self.parked.pop(item.key, []):
                            submit(("sim", job))
                    else:
                        yield item, result
                        self.sets.used(item.value_maps)
                self._pull(submit, pending)
                if self.again:
                    raise BrokenProcessPool
        except BrokenProcessPool:
            self.again.extend(pending.values())
            raise

    def _pull(self, submit: Callable[[Call], None], pending: dict[Future[Any], Call]) -> None:
        """Take jobs while the window has room: run now, or wait for their set.

        The window counts the calls in flight; jobs waiting for a set count apart
        (``parking``), so that a worker making a set does not keep the others idle.
        """
        while (
            not self.again  # a broken pool: no more jobs into it
            and len(pending) < self.window
            and sum(map(len, self.parked.values())) < self.parking
        ):
            job = next(self.jobs, None)
            if job is None:
                return
            spec = job.value_maps
            if spec.key in self.sets.made:
                submit(("sim", job))
                continue
            self.parked.setdefault(spec.key, []).append(job)
            if spec.key not in self.making:
                self.making.add(spec.key)
                submit(("set", spec))
