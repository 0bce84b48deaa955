"""One run at a time in an output folder: an exclusive lock on ``DIR/.attentional.lock``.

A run takes an exclusive ``flock`` on the lock file for as long as it reads and
writes the folder, and writes its process id into it. A second run into the same
folder is refused with one line naming the folder and that process. The lock
belongs to the open file, so the kernel drops it when the holder dies, however it
dies (``kill -9`` included): a lock left by a dead run is never mistaken for a live
one, and the next run simply takes it. The lock file itself is never removed
(removing it would let two runs lock two different files).

Every command that writes a folder holds it this way: the experiments' and
``simulate``'s results folders (:mod:`attentional.engine.folder`) and
``train``'s folder of value maps, so that no two of them write one folder at once.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import time
from pathlib import Path
from types import TracebackType

from attentional.errors import InputError
from attentional.io import check_output

LOCK_FILE = ".attentional.lock"
"""The lock file's name inside a folder."""


class FolderInUse(InputError):
    """Another live run holds the folder."""


class FolderLock:
    """The lock of one folder, held while the ``with`` block lasts.

    ``with FolderLock(out):`` makes the folder (and its parents) if needed, takes the
    lock and writes this process's id into the lock file; leaving the block empties
    the lock file and lets the lock go.

    Args:
        path: The folder.

    Raises:
        InputError: If the folder cannot be made or locked (a file in the way, no
            permission).
        FolderInUse: If another live process holds it.
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self._handle: int | None = None

    @property
    def is_held(self) -> bool:
        """Whether this object holds the lock now."""
        return self._handle is not None

    def __enter__(self) -> FolderLock:
        self.acquire()
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.release()

    def acquire(self) -> None:
        """Take the lock (see the class); a second call while held does nothing."""
        if self._handle is not None:
            return
        check_output(self.path, folder=True)
        try:
            self.path.mkdir(parents=True, exist_ok=True)
            handle = os.open(self.path / LOCK_FILE, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
        except OSError as error:
            raise InputError(self.path, f"cannot write here: {error.strerror or error}") from None
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _holder(handle)
            os.close(handle)
            raise FolderInUse(
                self.path,
                f"in use by another run (process {holder}); wait for it to end or use"
                " another --out",
            ) from None
        except OSError as error:
            os.close(handle)
            raise InputError(
                self.path, f"cannot lock the folder: {error.strerror or error}"
            ) from None
        try:
            os.ftruncate(handle, 0)
            os.pwrite(handle, f"{os.getpid()}\n".encode("ascii"), 0)
        except OSError as error:
            os.close(handle)
            raise InputError(self.path, f"cannot write here: {error.strerror or error}") from None
        self._handle = handle

    def release(self) -> None:
        """Let the lock go (nothing if not held)."""
        if self._handle is None:
            return
        with contextlib.suppress(OSError):  # the id may stay; the lock goes all the same
            os.ftruncate(self._handle, 0)
        # Unlock before closing: forked workers may still share the open file.
        fcntl.flock(self._handle, fcntl.LOCK_UN)
        os.close(self._handle)
        self._handle = None


def _holder(handle: int) -> str:
    """The process id in a lock file held by another run ("unknown" if it has not written it)."""
    for _ in range(20):  # the holder writes its id just after it takes the lock
        text = os.pread(handle, 32, 0).decode("ascii", "replace").strip()
        if text.isdigit():
            return text
        time.sleep(0.025)
    return "unknown"
