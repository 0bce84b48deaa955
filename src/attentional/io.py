"""Atomic file writes: a temporary file in the same folder, then a rename.

The temporary file of ``DIR/NAME`` is ``DIR/.NAME.XXXXXXXX.SUFFIX`` (eight
random characters): a process killed mid-write leaves it behind, and
:func:`is_temporary_of` tells it apart so that the next writer can remove it.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import stat
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from attentional.errors import InputError


@contextlib.contextmanager
def atomic_path(path: str | Path, suffix: str = "") -> Iterator[Path]:
    """Yield a temporary path next to ``path``; rename it onto ``path`` on success.

    On an exception the temporary file is removed and ``path`` is untouched.

    Raises:
        InputError: If the folder cannot be made or written (a file in the way, no
            permission, a full disk), in the block too: one line naming the path, as
            for any bad output argument.
    """
    path = Path(path)
    check_output(path, folder=False)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        handle, name = tempfile.mkstemp(
            prefix=f".{path.name}.", suffix=suffix or ".tmp", dir=path.parent
        )
    except OSError as error:
        raise InputError(path, f"cannot write here: {error.strerror or error}") from None
    os.close(handle)
    tmp = Path(name)
    try:
        try:
            yield tmp
        except OSError as error:  # the writing itself: a full disk, a file too large
            raise InputError(path, f"cannot write it: {error.strerror or error}") from None
        # mkstemp makes the file private (0600); give it the mode a plain open() would.
        try:
            os.chmod(tmp, 0o666 & ~_umask())
            os.replace(tmp, path)
        except OSError as error:
            raise InputError(path, f"cannot write here: {error.strerror or error}") from None
    finally:
        with contextlib.suppress(OSError):
            tmp.unlink()


def _kind_of(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "a regular file"


def check_output(path: str | Path, folder: bool) -> None:
    """Refuse an output that is not what it is to be written as.

    Outputs are regular files in real folders.
    A symbolic link, a device (``/dev/null``, ``/dev/full``), a FIFO or a socket is
    never written through nor replaced; an empty path is no output at all.

    Args:
        path: The output file, or the output folder.
        folder: Whether ``path`` is to be a folder (else a regular file).

    Raises:
        InputError: One line naming the path and what it is.
    """
    if str(path) == "":
        raise InputError("--out", "an empty path names no output")
    try:
        status = os.lstat(path)
    except (FileNotFoundError, NotADirectoryError):  # the write says what is in the way
        return
    except OSError as error:
        raise InputError(path, f"cannot look at it: {error.strerror or error}") from None
    if stat.S_ISLNK(status.st_mode):
        raise InputError(
            path,
            "is a symbolic link: outputs are written as regular files in real folders"
            " (name the target itself)",
        )
    wanted = "a folder" if folder else "a regular file"
    found = _kind_of(status.st_mode)
    if folder and found == "a regular file":
        raise InputError(path, "--out is not a folder")
    if not folder and found == "a folder":
        return  # the write itself says so ("Is a directory"), as it always has
    if found != wanted:
        raise InputError(path, f"is {found}, not {wanted}: outputs are regular files in folders")


def is_temporary_of(file_name: str, name: str) -> bool:
    """Whether ``file_name`` is the temporary file of an atomic write of ``name``."""
    pattern = rf"\.{re.escape(name)}\.[a-z0-9_]{{8}}\.[A-Za-z0-9]+"
    return re.fullmatch(pattern, file_name) is not None


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_text_atomic(path: str | Path, text: str) -> None:
    """Write text to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def write_json_atomic(path: str | Path, data: Any) -> None:
    """Write ``data`` as indented, key-sorted JSON to ``path`` atomically."""
    write_text_atomic(path, json.dumps(data, indent=2, sort_keys=True) + "\n")
