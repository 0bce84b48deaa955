"""Worker processes that never outlive the run that started them.

A run's simulations go to a pool of forked processes. Each worker, as it
starts:

- asks Linux to kill it when its parent dies (``prctl(PR_SET_PDEATHSIG,
  SIGKILL)``, through ctypes), so that ``kill -9`` of the run takes its workers
  along;
- starts a thread that watches its parent's process id and ends the worker
  when it changes (the parent died and the worker was handed to another
  process): the same on systems without ``prctl``, and a second net on Linux;
- ignores SIGINT (a Ctrl-C at the terminal reaches every process of the
  group: the run decides for all of them) and dies on SIGTERM.

When anything interrupts the run while the pool works (Ctrl-C, SIGTERM, an
error), the run kills its workers before it goes on, instead of waiting for
their simulations to finish: the finished ones are already saved.

SIGINT and SIGTERM are held back while the workers are forked
(:func:`signals_held`): Python runs the code of a signal handler where it
happens to be, and the exception of an interrupt raised inside the fork hooks
of the standard library is printed and dropped, not raised, so the run would
go on as if not stopped. Held back, the signal arrives a moment later, in the
run's own code.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from multiprocessing.process import BaseProcess

PARENT_POLL_SECONDS = 0.5
"""How often a worker's watching thread looks at its parent's process id."""

_PR_SET_PDEATHSIG = 1  # from <linux/prctl.h>

_STOPS = frozenset({signal.SIGINT, signal.SIGTERM})


def default_workers() -> int:
    """All cores."""
    return max(1, os.cpu_count() or 1)


@contextlib.contextmanager
def signals_held() -> Iterator[None]:
    """Hold SIGINT and SIGTERM back while the block runs (around the forks of the workers)."""
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, _STOPS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


@contextlib.contextmanager
def worker_pool(workers: int) -> Iterator[ProcessPoolExecutor]:
    """A pool of ``workers`` forked processes that die with this one.

    On leaving the block normally the pool is shut down (its work is done); on
    an exception (``KeyboardInterrupt`` included) its processes are killed
    first, then the exception goes on.
    """
    context = multiprocessing.get_context("fork")
    before = set(multiprocessing.active_children())
    pool = ProcessPoolExecutor(
        max_workers=workers,
        mp_context=context,
        initializer=_die_with_parent,
        initargs=(os.getpid(),),
    )
    try:
        yield pool
    except BaseException:
        _kill_workers(pool, before)
        raise
    pool.shutdown(wait=True)


def _kill_workers(pool: ProcessPoolExecutor, before: set[BaseProcess]) -> None:
    mine = [child for child in multiprocessing.active_children() if child not in before]
    for child in mine:
        with contextlib.suppress(OSError):
            child.kill()
    for child in mine:
        child.join(timeout=5.0)
    pool.shutdown(wait=False, cancel_futures=True)


def _die_with_parent(parent: int) -> None:
    """A worker's initializer: the signals it takes, and its end when ``parent`` ends."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    # Forked while the run held them back (signals_held): a SIGTERM waiting ends the worker now.
    signal.pthread_sigmask(signal.SIG_UNBLOCK, _STOPS)
    _set_parent_death_signal(signal.SIGKILL)
    if os.getppid() != parent:  # the parent died before the signal was asked for
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent,), name="watch-parent", daemon=True).start()


def set_parent_death_signal(signum: int) -> None:
    """Ask Linux to send ``signum`` to this process when its parent dies (elsewhere: nothing)."""
    _set_parent_death_signal(signum)


def _set_parent_death_signal(signum: int) -> None:
    if not sys.platform.startswith("linux"):
        return
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signum, 0, 0, 0)
    except (OSError, AttributeError):
        pass  # the watching thread ends the worker all the same, a little later


def _watch_parent(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(PARENT_POLL_SECONDS)
    os._exit(1)
