"""The local pool's scheduler: a pool that breaks at any moment loses no job and runs none twice."""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Iterator
from concurrent.futures import Future
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest

from attentional.engine import backends
from attentional.errors import RunFailed


class _Pool:
    """Runs each call at once; the ``breaks_at``-th submit finds the pool broken.

    Every third call finishes a moment later, so that a break finds it running:
    breaking fails every future still pending, as a killed worker does to a real pool.
    """

    def __init__(self, breaks_at: int | None) -> None:
        self.breaks_at = breaks_at
        self.submits = 0
        self.futures: list[Future[Any]] = []
        self.broken = False
        self.lock = threading.Lock()

    def submit(self, fn: Any, *args: Any) -> Future[Any]:
        self.submits += 1
        if self.broken or self.submits == self.breaks_at:
            with self.lock:
                self.broken = True
                for future in self.futures:
                    if not future.done():
                        future.set_exception(BrokenProcessPool("a worker died"))
            raise BrokenProcessPool("a worker died")
        future: Future[Any] = Future()
        self.futures.append(future)
        result = fn(*args)
        if self.submits % 3 != 0:
            future.set_result(result)
        else:
            threading.Timer(0.002, self.finish, (future, result)).start()
        return future

    def finish(self, future: Future[Any], result: Any) -> None:
        with self.lock:
            if not future.done():
                future.set_result(result)


def _jobs(seeds: int, per_seed: int) -> list[Any]:
    return [
        SimpleNamespace(name=(seed, sim), value_maps=SimpleNamespace(key=f"set{seed}"))
        for seed in range(seeds)
        for sim in range(per_seed)
    ]


def _run(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, breaks: list[int | None]
) -> list[tuple[int, int]]:
    pools = iter(breaks)
    made: list[str] = []

    @contextlib.contextmanager
    def pool(workers: int) -> Iterator[_Pool]:
        fake = _Pool(next(pools, None))
        yield fake

    def make_set(spec: Any, path: Path) -> None:
        made.append(spec.key)

    monkeypatch.setattr(backends, "worker_pool", pool)
    monkeypatch.setattr(backends, "make_set_file", make_set)
    monkeypatch.setattr(backends, "_simulate", lambda out, job: {"ran": job.name})
    jobs = _jobs(3, 4)
    uses = {f"set{seed}": 4 for seed in range(3)}
    done = [record["ran"] for _, record in backends.LocalBackend(2).run(iter(jobs), uses, tmp_path)]
    return done


@pytest.mark.parametrize("breaks_at", range(1, 16))
def test_a_pool_broken_at_any_submit_runs_every_job_once(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, breaks_at: int
) -> None:
    done = _run(tmp_path, monkeypatch, [breaks_at])
    assert sorted(done) == [(seed, sim) for seed in range(3) for sim in range(4)]


def test_a_pool_that_keeps_breaking_stops_the_run(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    with pytest.raises(RunFailed, match="died 4 times"):
        _run(tmp_path, monkeypatch, [2, 2, 2, 2])
