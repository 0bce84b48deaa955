"""The Ray backend of a sweep: tasks on a Ray cluster, value maps through its object store.

See :mod:`~attentional.engine.jobs` for what every backend takes and gives, and
:mod:`~attentional.engine.backends` for what both do.
"""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import sys
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from attentional.engine.jobs import IN_FLIGHT_PER_WORKER, Done, Job, SetWatch
from attentional.engine.ray_auth import (
    check_version,
    cluster_token,
    driver_environment,
    local_driver_changes,
    refused,
)
from attentional.engine.ray_head import LOOPBACK, LocalHead, start_head
from attentional.engine.tasks import ValueMapSet, load_set, set_path, simulate
from attentional.errors import AttentionalError, InputError, RunFailed
from attentional.sessions.simulation import InputFiles, input_files, provide_inputs

RAY_RETRIES = 3
"""How often Ray runs a task again whose worker died."""

WATCH_SECONDS = 0.5
"""How often, while tasks run, the driver looks whether its local head is still alive."""

RESUME = "the finished simulations are kept: run the same command again to resume"


class RayBackend:
    """Tasks on a Ray cluster: a local one with ``workers`` CPUs, or ``address``'s.

    Value-map sets go through Ray's object store: each is made by one task, and the
    simulations that use it take it from there. The layout, goals and PPO policy files
    a config names go with its tasks (read once by the driver), so the nodes of an
    existing cluster need only the same version of this package installed.

    Without ``address``, the local Ray is a head of its own, with a token of its own
    (:mod:`.ray_head`: ``ray start --head --block`` on a free loopback port, in a
    session of its own) that Linux stops when this process dies, however it dies:
    its ``ray start`` then shuts down every process of that Ray, and its token is
    removed (a Ray started inside this process by ``ray.init`` would leave its
    agents running after a ``kill -9``). With ``address``, the token is the user's
    (:func:`.ray_auth.cluster_token`). Authentication is never switched off here.
    """

    def __init__(self, workers: int, address: str | None) -> None:
        try:
            import ray
        except ImportError:
            raise InputError(
                "--backend ray", "Ray is not installed (pip install -e '.[ray]')"
            ) from None
        where = f"--address {address}" if address else "--backend ray"
        too_old = check_version(getattr(ray, "__version__", "0"))
        if too_old:
            raise InputError(where, too_old)
        self._ray = ray
        self._head: LocalHead | None = None
        self._head_died = False
        self._quiet: _CoreLogsQuiet | None = None
        self._environment = contextlib.ExitStack()
        options: dict[str, Any] = {"log_to_driver": False, "logging_level": "ERROR"}
        source = "the local head's own token"
        try:
            if address is None:
                self._head = start_head(workers)
                address, changes = self._head.address, local_driver_changes(self._head.token_path)
                options["_node_ip_address"] = LOOPBACK
            else:
                source, changes = check_address(address)
            self._environment.enter_context(driver_environment(changes))
            with _handlers_kept(), _stderr_quiet():
                ray.init(address=address, **options)
        except ray.exceptions.AuthenticationError as error:
            self.close()
            raise InputError(where, refused(source, error)) from None
        except (ConnectionError, RuntimeError, ValueError, OSError) as error:
            self.close()
            raise InputError(where, f"cannot start or reach Ray: {_first_line(error)}") from None
        except BaseException:
            self.close()
            raise
        self._quiet = _CoreLogsQuiet()
        self._cpus = max(1, int(ray.cluster_resources().get("CPU", workers)))
        self._make = ray.remote(max_retries=RAY_RETRIES)(_make_set)
        self._simulate = ray.remote(max_retries=RAY_RETRIES)(simulate_given)

    def run(
        self,
        jobs: Iterator[Job],
        uses: dict[str, int],
        out: Path,
        keep: frozenset[str] = frozenset(),
        watch: SetWatch | None = None,
    ) -> Done:
        """One task per job (and per set), ``IN_FLIGHT_PER_WORKER`` per CPU at a time.

        The sets stay in the object store: ``keep`` is not needed (the caller makes
        what it did not find in ``OUT/value_maps/``). ``watch`` is told a set is made
        when the first simulation that uses it is back.
        """
        window = self._cpus * IN_FLIGHT_PER_WORKER
        left = dict(uses)
        sets: dict[str, Any] = {}
        pending: dict[Any, Job] = {}
        files: dict[tuple[str, str | None, str | None], Any] = {}  # the files named, in the store
        while True:
            while len(pending) < window:
                job = next(jobs, None)
                if job is None:
                    break
                experiment = job.config.experiment
                named = (experiment.layout, experiment.goals, experiment.ppo_policy)
                if named not in files:
                    files[named] = self._ray.put(input_files(job.config))
                given = files[named]
                spec = job.value_maps
                if spec.key not in sets:
                    path = set_path(out, spec.key)
                    if path.is_file():  # made before (by the caller, or a local run)
                        sets[spec.key] = self._ray.put(load_set(path)[0])
                    else:
                        if watch is not None:
                            watch.making(spec.key)
                        sets[spec.key] = self._make.remote(given, spec)
                ref = self._simulate.remote(
                    given, job.config, job.level, job.task, spec.key, sets[spec.key]
                )
                pending[ref] = job
            if not pending:
                return
            done = self._wait(list(pending))
            for ref in done:
                job = pending.pop(ref)
                yield job, self._get(ref)
                key = job.value_maps.key
                if watch is not None:
                    watch.made(key)
                left[key] -= 1
                if left[key] == 0:
                    del sets[key]  # the object store may let it go
                    if key not in keep:  # a file it was read from
                        set_path(out, key).unlink(missing_ok=True)

    def _wait(self, pending: list[Any]) -> list[Any]:
        """The tasks done, at least one, watching the local head while they run.

        Raises:
            RunFailed: If the local head, or a part of it, died; or Ray itself failed.
        """
        ray = self._ray
        while True:
            try:
                done, _ = ray.wait(pending, num_returns=1, timeout=WATCH_SECONDS)
            except ray.exceptions.RayError as error:
                raise RunFailed(f"Ray failed ({_first_line(error)}); {RESUME}") from None
            if done:
                return list(done)
            head = self._head
            if head is not None and not head.is_alive():
                self._head_died = True
                raise RunFailed(f"{head.what_died()} of the local Ray head died; {RESUME}")

    def _get(self, ref: Any) -> Any:
        ray = self._ray
        try:
            return ray.get(ref)
        except ray.exceptions.RayTaskError as error:
            cause = error.as_instanceof_cause()
            if isinstance(cause, AttentionalError):
                raise cause from None
            raise
        except (ray.exceptions.WorkerCrashedError, ray.exceptions.NodeDiedError) as error:
            raise RunFailed(
                f"a Ray worker died {RAY_RETRIES + 1} times ({_first_line(error)}); {RESUME}"
            ) from None
        except ray.exceptions.RayError as error:  # its object store, its raylet, its GCS
            raise RunFailed(f"Ray failed ({_first_line(error)}); {RESUME}") from None

    def close(self) -> None:
        """Disconnect; stop the local Ray head and remove its token if this process started one.

        With its head dead, the driver does not disconnect (it would wait for the head's
        GCS): the head is stopped, and this process ends without Ray's own farewell.
        """
        head, self._head = self._head, None
        if not self._head_died:
            with contextlib.suppress(Exception), _stderr_quiet():
                self._ray.shutdown()
        self._environment.close()
        if head is not None:
            head.stop()
        quiet, self._quiet = self._quiet, None
        if quiet is not None and not self._head_died:
            # A dead head's core threads go on writing until this process ends, soon.
            quiet.close()


class _CoreLogsQuiet:
    """While a run uses Ray: its C++ core's lines to file descriptor 2 go to /dev/null.

    Ray's core writes to the process's stderr directly (``Failed to push error to
    driver``, ``Failed to connect to GCS within 60 seconds``) when a part of it dies,
    where a command writes its one line. Python's own ``sys.stderr`` (the progress,
    the command's error line) is moved to a copy of the real stderr meanwhile.
    """

    def __init__(self) -> None:
        self._saved: int | None = None
        self._stream: Any = None
        self._python: Any = None
        try:
            real = sys.stderr is not None and sys.stderr.fileno() == 2
        except (AttributeError, OSError, ValueError):
            real = False  # a captured stderr (a test's): fd 2 is not what Python writes to
        try:
            self._saved = os.dup(2)
            with open(os.devnull, "wb") as nowhere:
                os.dup2(nowhere.fileno(), 2)
        except OSError:
            self._saved = None
            return
        if real:
            sys.stderr.flush()
            self._python = sys.stderr
            self._stream = os.fdopen(
                os.dup(self._saved), "w", buffering=1, encoding="utf-8", errors="backslashreplace"
            )
            sys.stderr = self._stream

    def close(self) -> None:
        """Give file descriptor 2 (and ``sys.stderr``) back."""
        if self._saved is None:
            return
        if self._python is not None:
            self._stream.flush()
            sys.stderr = self._python
            self._stream.close()
            self._python = None
        os.dup2(self._saved, 2)
        os.close(self._saved)
        self._saved = None


@contextlib.contextmanager
def _stderr_quiet() -> Iterator[None]:
    """Send what is written to file descriptor 2 to /dev/null while the block runs.

    Ray's core logs from C++ straight to the process's stderr (a new token, a
    task it could not report while shutting down), where a command writes its one
    line; its faults reach us as exceptions all the same.
    """
    try:
        saved = os.dup(2)
    except OSError:
        yield
        return
    try:
        with open(os.devnull, "wb") as nowhere:
            os.dup2(nowhere.fileno(), 2)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


@contextlib.contextmanager
def _handlers_kept() -> Iterator[None]:
    """Keep this process's SIGTERM and SIGINT handlers across ``ray.init``.

    Ray installs its own for the driver, which abort the process with a stack dump;
    the command line's own (stop as Ctrl-C does: one line, status 143) stay instead.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    kept = {signum: signal.getsignal(signum) for signum in (signal.SIGTERM, signal.SIGINT)}
    try:
        yield
    finally:
        for signum, handler in kept.items():
            if handler is not None:
                signal.signal(signum, handler)


def check_address(address: str) -> tuple[str, dict[str, str | None]]:
    """What can be checked of ``--address`` before anything runs: a token, and a listener.

    Returns:
        What :func:`~.ray_auth.cluster_token` returns.

    Raises:
        InputError: No token is to be found, or nothing answers at ``HOST:PORT``.
    """
    found = cluster_token(address)
    _check_listening(address)
    return found


PROBE_SECONDS = 5.0
"""How long the driver waits for an answer at ``--address HOST:PORT`` before saying none came."""


def _check_listening(address: str) -> None:
    """Refuse, in one line, a ``HOST:PORT`` where nothing listens (``ray.init`` would wait on).

    ``auto`` and the ``ray://`` client addresses are Ray's to find.
    """
    host, _, port = address.rpartition(":")
    if address == "auto" or "://" in address or not host or not port.isdigit():
        return
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=PROBE_SECONDS).close()
    except OSError as error:
        reason = error.strerror or str(error) or type(error).__name__
        raise InputError(
            f"--address {address}",
            f"nothing answers there ({reason}): start the cluster's head there first"
            f" ('ray start --head --port {port}'), or leave --address out for a head of its own",
        ) from None


def _make_set(files: InputFiles, spec: ValueMapSet) -> Any:
    provide_inputs(files)
    return spec.make()


def simulate_given(files: InputFiles, *args: Any) -> dict[str, Any]:
    """A simulation on a node, with the driver's layout, goals and policy files given to it."""
    provide_inputs(files)
    return simulate(*args)


def _first_line(error: BaseException) -> str:
    text = str(error).strip() or type(error).__name__
    return text.splitlines()[0]
