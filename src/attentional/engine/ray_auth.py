"""Ray's token authentication, spoken by the sweep's driver: never switched off here.

A local head gets a random token of its own (:func:`new_token`), given to the head
and the driver through Ray's own variables, ``RAY_AUTH_MODE=token`` and
``RAY_AUTH_TOKEN_PATH``. With ``--address`` the token is the user's, found where Ray
users keep it (:func:`cluster_token`): ``RAY_AUTH_TOKEN``, the file
``RAY_AUTH_TOKEN_PATH`` names, or ``~/.ray/auth_token``. Ray's faults of
authentication become one line each that says what to do (:func:`refused`).
"""

from __future__ import annotations

import contextlib
import os
import secrets
from collections.abc import Iterator, Mapping
from pathlib import Path

from attentional.errors import InputError, quoted

MODE = "RAY_AUTH_MODE"
TOKEN = "RAY_AUTH_TOKEN"
TOKEN_PATH = "RAY_AUTH_TOKEN_PATH"
DEFAULT_TOKEN_FILE = Path("~/.ray/auth_token")
"""Where Ray looks for a token when neither variable is set (``~`` is the user's home)."""

FIRST_RAY_WITH_TOKENS = (2, 52)
"""The first Ray release with token authentication."""

TOKEN_BYTES = 32
"""A token's randomness: 256 bits, written as 64 hexadecimal digits (as Ray makes its own)."""

HOW_TO_GET_ONE = (
    "copy the output of 'ray get-auth-token' on the cluster's head to ~/.ray/auth_token"
    " (or to a file RAY_AUTH_TOKEN_PATH names); a new cluster's token is made by"
    " 'ray get-auth-token --generate' before 'ray start'"
)


def new_token(folder: Path) -> Path:
    """A random token in a new file ``folder/token``, readable by its owner only (0600)."""
    path = folder / "token"
    descriptor = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(descriptor, "w", encoding="ascii") as file:
        file.write(secrets.token_hex(TOKEN_BYTES))
    return path


def head_environment(base: Mapping[str, str], token_path: Path) -> dict[str, str]:
    """``base`` for a Ray head (and so its workers) that wants the token in ``token_path``."""
    environment = {name: value for name, value in base.items() if name != TOKEN}
    environment[MODE] = "token"
    environment[TOKEN_PATH] = str(token_path)
    return environment


@contextlib.contextmanager
def driver_environment(changes: Mapping[str, str | None]) -> Iterator[None]:
    """This process's environment with ``changes`` (``None`` unsets), as it was afterwards.

    Ray's driver reads its mode and token from the environment when it connects, and
    keeps the token it read: the cache is emptied on the way in, so that a second run in
    the same process uses its own token.
    """
    kept = {name: os.environ.get(name) for name in changes}
    try:
        _set(changes)
        _forget_cached_token()
        yield
    finally:
        _set(kept)


def local_driver_changes(token_path: Path) -> dict[str, str | None]:
    """The driver's environment for a local head whose token is in ``token_path``."""
    return {MODE: "token", TOKEN_PATH: str(token_path), TOKEN: None}


def cluster_token(address: str) -> tuple[str, dict[str, str | None]]:
    """Where the token for the cluster at ``address`` comes from, and the driver's changes.

    The driver always speaks token mode: a ``RAY_AUTH_MODE`` other than ``token`` is
    refused, never followed. The token must be there: ``RAY_AUTH_TOKEN``, the file of
    ``RAY_AUTH_TOKEN_PATH`` (readable and not empty: Ray would abort on it), or
    ``~/.ray/auth_token``.

    Returns:
        The token's source as the error lines name it, and the changes for
        :func:`driver_environment`.

    Raises:
        InputError: another mode is asked for, no token is to be found, or the file
            named cannot be read.
    """
    where = f"--address {address}"
    mode = os.environ.get(MODE, "").strip()
    if mode and mode.lower() != "token":
        raise InputError(
            where,
            f"{MODE} is {quoted(mode)} here, and this package connects to Ray only with token"
            f" authentication: unset {MODE}, and {HOW_TO_GET_ONE}",
        )
    changes: dict[str, str | None] = {MODE: "token"}
    if os.environ.get(TOKEN, "").strip():
        return TOKEN, changes
    named = os.environ.get(TOKEN_PATH)
    if named:
        problem = _unreadable(Path(named))
        if problem:
            raise InputError(where, f"{TOKEN_PATH}={named}: {problem}; {HOW_TO_GET_ONE}")
        return f"{TOKEN_PATH}={named}", changes
    default = DEFAULT_TOKEN_FILE.expanduser()
    if default.is_file() and not _unreadable(default):
        return str(DEFAULT_TOKEN_FILE), changes
    raise InputError(
        where, f"no Ray token found ({TOKEN}, {TOKEN_PATH}, {DEFAULT_TOKEN_FILE}): {HOW_TO_GET_ONE}"
    )


def refused(source: str, error: BaseException) -> str:
    """The one line for Ray's ``AuthenticationError`` on connecting with ``source``'s token."""
    if "InvalidAuthToken" in str(error):
        return f"the cluster refused the token of {source}: {HOW_TO_GET_ONE}"
    text = str(error).strip().splitlines()
    return f"Ray's token authentication failed ({text[0] if text else type(error).__name__})"


def check_version(version: str) -> str | None:
    """Why Ray ``version`` cannot run a sweep here (it has no token authentication), or None."""
    numbers = []
    for part in version.split(".")[:2]:
        digits = "".join(c for c in part if c.isdigit()) or "0"
        numbers.append(int(digits))
    if tuple(numbers) >= FIRST_RAY_WITH_TOKENS:
        return None
    first = ".".join(map(str, FIRST_RAY_WITH_TOKENS))
    return (
        f"Ray {version} has no token authentication, which this package always uses:"
        f" install Ray {first} or newer (pip install -e '.[ray]')"
    )


def _unreadable(path: Path) -> str | None:
    """Why ``path`` holds no token (cannot be read, or is empty), or None."""
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as error:
        return f"cannot read a token there ({error.strerror or type(error).__name__})"
    return None if text.strip() else "the file is empty"


def _set(changes: Mapping[str, str | None]) -> None:
    for name, value in changes.items():
        if value is None:
            os.environ.pop(name, None)
        else:
            os.environ[name] = value


def _forget_cached_token() -> None:
    """Empty the token cache of Ray's driver (it reads the token once per process)."""
    try:
        from ray import _raylet
    except ImportError:  # no Ray here: nothing is cached
        return
    loader = getattr(_raylet, "AuthenticationTokenLoader", None)  # Ray 2.52 and newer
    if loader is not None:
        loader.instance().reset_cache()
