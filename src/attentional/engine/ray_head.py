"""A local Ray head of its own: on loopback, token-protected, gone with the process that started it.

:func:`start_head` makes a private folder (mode 0700) with a random token in it (0600)
and starts, in a session of its own, a small keeper process::

    python -m attentional.engine.ray_head FOLDER -- ray start --head --block ...

with Ray's own variables set for the head, ``RAY_AUTH_MODE=token`` and
``RAY_AUTH_TOKEN_PATH=FOLDER/token``. Linux sends the keeper SIGTERM when its
parent dies, however it dies (``kill -9`` included); the keeper then ends ``ray
start`` (which shuts down every process of that Ray) and removes the folder. So no
token outlives its run, and nothing of the head listens beyond this machine.
"""

from __future__ import annotations

import collections
import contextlib
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from attentional.engine.ray_auth import head_environment, new_token
from attentional.engine.workers import set_parent_death_signal

LOOPBACK = "127.0.0.1"
"""The address of a local Ray head: nothing of it listens beyond this machine."""

HEAD_START_SECONDS = 120.0
"""How long a local Ray head may take to start."""

RAY_STOP_SECONDS = 30.0
"""How long ``ray start --block`` may take to stop its Ray after SIGTERM."""

FOLDER_PREFIX = "attentional-ray-"
"""The name of a local head's private folder (in the temporary folder) begins so."""

_STOPPING = (signal.SIGTERM, signal.SIGINT, signal.SIGHUP)


HEAD_LINES = 1000
"""The last lines of a local head's output kept, to say what died when it ends."""

DRAIN_SECONDS = 2.0
"""How long the last lines of a head that ended are waited for."""

_DIED = re.compile(r"END (?P<name>[A-Za-z_]+)\.(?:out|err) tail \(exit code")
"""``ray start --block``'s line after the log of a process of it that died."""


@dataclass(frozen=True)
class LocalHead:
    """A running local head: its keeper process, address and token file.

    Attributes:
        keeper: The keeper process (:func:`keep`).
        address: ``HOST:PORT`` of its GCS.
        token_path: Its token file.
        lines: The last lines ``ray start --block`` printed (it names a process that died).
        drained: Set once its output has ended.
    """

    keeper: subprocess.Popen[str]
    address: str
    token_path: Path
    lines: collections.deque[str] = field(
        default_factory=lambda: collections.deque(maxlen=HEAD_LINES)
    )
    drained: threading.Event = field(default_factory=threading.Event)

    def is_alive(self) -> bool:
        """Whether its keeper (and so ``ray start --block``, which ends with its Ray) runs."""
        return self.keeper.poll() is None

    def what_died(self) -> str:
        """The processes of the head that ``ray start`` saw die (``"the raylet"``), or a guess.

        ``ray start`` names them as it ends; its last lines are waited for a moment.
        """
        self.drained.wait(DRAIN_SECONDS)
        names = []
        for line in list(self.lines):
            found = _DIED.search(line)
            if found and found["name"] not in names:
                names.append(found["name"])
        words = {"raylet": "the raylet", "gcs_server": "the GCS", "dashboard": "the dashboard"}
        named = [words.get(name, name) for name in names]
        return " and ".join(named) if named else "a process"

    @property
    def folder(self) -> Path:
        """The private folder of the token, removed when the head stops."""
        return self.token_path.parent

    def stop(self) -> None:
        """End the keeper (it stops its Ray), then anything left in its session, then the folder."""
        keeper = self.keeper
        with contextlib.suppress(OSError):
            keeper.terminate()
        with contextlib.suppress(subprocess.TimeoutExpired):
            keeper.wait(timeout=RAY_STOP_SECONDS + 10)
        with contextlib.suppress(OSError):
            os.killpg(keeper.pid, signal.SIGKILL)
        with contextlib.suppress(subprocess.TimeoutExpired):
            keeper.wait(timeout=5)
        shutil.rmtree(self.folder, ignore_errors=True)


def start_head(cpus: int) -> LocalHead:
    """A local Ray head with ``cpus`` CPUs on a free loopback port, with a token of its own.

    Raises:
        RuntimeError: ``ray start`` ended before its runtime started (its last line).
    """
    folder = Path(tempfile.mkdtemp(prefix=FOLDER_PREFIX))  # 0700: this user's only
    try:
        token_path = new_token(folder)
        with socket.socket() as probe:
            probe.bind((LOOPBACK, 0))
            port = probe.getsockname()[1]
        ray = [sys.executable, "-m", "ray.scripts.scripts", "start", "--head", "--block"]
        ray += ["--node-ip-address", LOOPBACK, "--port", str(port), "--num-cpus", str(cpus)]
        ray += ["--include-dashboard", "false", "--disable-usage-stats"]
        keeper = subprocess.Popen(
            [sys.executable, "-m", __name__, str(folder), "--", *ray],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            env=head_environment(os.environ, token_path),
            start_new_session=True,  # Ctrl-C at the terminal is the driver's to handle
            preexec_fn=_dies_with_parent,
        )
    except BaseException:
        shutil.rmtree(folder, ignore_errors=True)
        raise
    head = LocalHead(keeper, f"{LOOPBACK}:{port}", token_path)
    try:
        _wait_started(keeper, head)
    except BaseException:
        head.stop()
        raise
    return head


def _wait_started(keeper: subprocess.Popen[str], head: LocalHead) -> None:
    assert keeper.stdout is not None
    deadline = time.monotonic() + HEAD_START_SECONDS
    lines = []
    for line in keeper.stdout:
        lines.append(line.strip())
        if "Ray runtime started" in line:
            break
        if time.monotonic() > deadline:
            raise RuntimeError(f"ray start did not start in {HEAD_START_SECONDS:.0f} s")
    else:
        raise RuntimeError(next((t for t in reversed(lines) if t), "ray start ended"))
    threading.Thread(target=_drain, args=(keeper.stdout, head), daemon=True).start()


def _dies_with_parent() -> None:
    """In a child, before it runs its program: SIGTERM when its parent dies."""
    set_parent_death_signal(signal.SIGTERM)


def _drain(stream: Any, head: LocalHead) -> None:
    """Read the head's output to its end (a full pipe would stop it), keeping its last lines."""
    try:
        for line in stream:
            head.lines.append(line.rstrip("\n"))
    finally:
        head.drained.set()


def keep(folder: Path, command: list[str]) -> int:
    """The keeper: run ``command`` (``ray start --block``) to its end, then remove ``folder``.

    SIGTERM, SIGINT or SIGHUP (its parent's death among them) ends the command first,
    with SIGTERM, and SIGKILL after :data:`RAY_STOP_SECONDS`.
    """

    def stop(signum: int, frame: object) -> None:
        raise SystemExit(128 + signum)

    for signum in _STOPPING:
        signal.signal(signum, stop)
    child: subprocess.Popen[bytes] | None = None
    try:
        child = subprocess.Popen(command, stdin=subprocess.DEVNULL, preexec_fn=_dies_with_parent)
        return child.wait()
    finally:
        for signum in _STOPPING:  # the clean-up runs to its end
            signal.signal(signum, signal.SIG_IGN)
        if child is not None and child.poll() is None:
            child.terminate()
            try:
                child.wait(timeout=RAY_STOP_SECONDS)
            except subprocess.TimeoutExpired:
                child.kill()
                child.wait()
        shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    if len(sys.argv) < 4 or sys.argv[2] != "--":
        sys.exit(f"usage: python -m {__spec__.name if __spec__ else 'ray_head'} FOLDER -- COMMAND")
    sys.exit(keep(Path(sys.argv[1]), sys.argv[3:]))
